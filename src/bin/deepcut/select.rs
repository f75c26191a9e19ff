//! The select, slice, recolour and resize commands: the matte of objects by id (library `ops::select`) and the
//! samples of a depth range (`ops::slice`), flat and deep, streamed block by block as the
//! other file commands are; and the manifests a header carries (the `objectID` string
//! vector, OpenEXR's `idManifest`), for `select --name` and `info`.

use crate::args::{Failure, Parsed};
use crate::blocks::{self, Outputs};
use crate::commands::{done, in_file, need_output};
use deepcut::exr::{
    read_part_headers, Attribute, IdManifest, PartHeader, PartSelector, Storage,
    ID_MANIFEST_ATTRIBUTE, ID_MANIFEST_TYPE,
};
use deepcut::ops::{manifest_ids, IdSet};
use deepcut::SampleType;
use std::time::Instant;

/// The entries of a string-vector attribute (each an int length, then that many bytes).
fn string_vector(a: &Attribute) -> Option<Vec<String>> {
    let mut v = &a.value[..];
    let mut out = Vec::new();
    while !v.is_empty() {
        let n = usize::try_from(i32::from_le_bytes(v.get(..4)?.try_into().ok()?)).ok()?;
        out.push(String::from_utf8_lossy(v.get(4..4 + n)?).into_owned());
        v = &v[4 + n..];
    }
    Some(out)
}

/// The `objectID` manifest of `h` (OpenEXR's string-vector convention, `NAME,ID`), if any.
pub(crate) fn manifest(h: &PartHeader) -> Option<Vec<String>> {
    h.attributes
        .iter()
        .find(|a| a.name == "objectID" && a.type_name == "stringvector")
        .and_then(string_vector)
}

/// The `idManifest` of `h` (OpenEXR 3's ID manifest), decoded, if it has one.
pub(crate) fn id_manifest(h: &PartHeader) -> Option<deepcut::Result<IdManifest>> {
    h.attributes
        .iter()
        .find(|a| a.name == ID_MANIFEST_ATTRIBUTE && a.type_name == ID_MANIFEST_TYPE)
        .map(|a| IdManifest::from_attribute(&a.value))
}

/// The lines `info` prints for a header's manifests: one per object, id then name.
pub(crate) fn manifest_text(h: &PartHeader) -> String {
    let mut s = String::new();
    if let Some(entries) = manifest(h) {
        let objects = manifest_ids(&entries, "*");
        s += &format!("    objects (objectID manifest): {}\n", objects.len());
        for (name, id) in objects {
            s += &format!("      {id:>10}  {name}\n");
        }
    }
    match id_manifest(h) {
        None => {}
        Some(Err(e)) => s += &format!("    idManifest: unreadable ({e})\n"),
        Some(Ok(m)) => {
            for g in &m.groups {
                s += &format!(
                    "    objects (idManifest, channels {}; {}; hash {}, encoding {}, lifetime {}): {}\n",
                    g.channels.join(","),
                    g.components.join(","),
                    g.hash_scheme,
                    g.encoding_scheme,
                    match g.lifetime {
                        0 => "frame",
                        1 => "shot",
                        2 => "stable",
                        _ => "unknown",
                    },
                    g.entries.len()
                );
                for e in &g.entries {
                    s += &format!("      {:>10}  {}\n", e.id, e.text());
                }
            }
        }
    }
    s
}

/// The ids of channel `channel` the header's manifests give objects matching `pattern`:
/// from the `idManifest` when it has a group of that channel, else from `objectID`.
fn named_ids(
    h: &PartHeader,
    input: &str,
    channel: &str,
    pattern: &str,
) -> Result<Vec<u32>, Failure> {
    if let Some(m) = id_manifest(h) {
        let m = m.map_err(in_file(input))?;
        if let Some(g) = m
            .groups
            .iter()
            .find(|g| g.channels.iter().any(|c| c == channel))
        {
            if g.channels.len() != 1 {
                return Err(Failure::Run(format!(
                    "{input}: the idManifest's ids of {channel} span channels {} \
                     (encoding {}); select takes ids of one channel",
                    g.channels.join(","),
                    g.encoding_scheme
                )));
            }
            return m
                .ids(channel, pattern)
                .into_iter()
                .map(|(name, id)| {
                    u32::try_from(id).map_err(|_| {
                        Failure::Run(format!(
                            "{input}: the idManifest's id {id} of {name:?} does not fit the \
                             32-bit channel {channel}"
                        ))
                    })
                })
                .collect();
        }
    }
    let entries = manifest(h).ok_or_else(|| {
        Failure::Run(format!(
            "{input}: no objectID manifest or idManifest of channel {channel} to look --name up in"
        ))
    })?;
    Ok(manifest_ids(&entries, pattern)
        .into_iter()
        .map(|e| e.1)
        .collect())
}

/// The header of the part of `path` that `selector` names (the first deep one by default).
fn part_header(path: &str, selector: &PartSelector) -> Result<PartHeader, Failure> {
    let headers = read_part_headers(path).map_err(in_file(path))?;
    let found = match selector {
        PartSelector::FirstDeep => headers.iter().find(|h| h.storage != Storage::Flat),
        PartSelector::Index(i) => headers.get(*i),
        PartSelector::Name(n) => headers.iter().find(|h| h.name.as_deref() == Some(n)),
    };
    found
        .cloned()
        .ok_or_else(|| Failure::Run(format!("{path}: no such deep part")))
}

pub fn select(p: &Parsed) -> Result<(), Failure> {
    let usage = |m: &str| Failure::Usage(format!("select: {m} (see deepcut select --help)"));
    if p.inputs.len() != 1 {
        return Err(usage("expected one input file"));
    }
    if p.ids.is_empty() && p.names.is_empty() {
        return Err(usage("give the objects with --id or --name"));
    }
    let out = need_output(p, "select")?;
    let t = Instant::now();
    let input = &p.inputs[0];
    let header = part_header(input, &p.common.part)?;
    let is_uint = |name: &str| {
        header
            .channels
            .iter()
            .any(|c| c.name == name && c.sample_type == SampleType::Uint)
    };
    // With --name and no --id-channel, the first channel the idManifest names ids of.
    let manifest_channel = match (p.names.is_empty(), id_manifest(&header)) {
        (false, Some(Ok(m))) => m
            .groups
            .iter()
            .flat_map(|g| &g.channels)
            .find(|c| is_uint(c))
            .cloned(),
        _ => None,
    };
    let channel = match (&p.id_channel, manifest_channel) {
        (Some(c), _) => c.clone(),
        (None, Some(c)) => c,
        (None, None) if header.channels.iter().any(|c| c.name == "id") => "id".into(),
        (None, None) => header
            .channels
            .iter()
            .find(|c| c.sample_type == SampleType::Uint)
            .map(|c| c.name.clone())
            .ok_or_else(|| Failure::Run(format!("{input}: no UINT (id) channel")))?,
    };
    let mut ids = IdSet::new();
    for r in &p.ids {
        ids.add(r.clone());
    }
    let mut named = 0;
    for pattern in &p.names {
        let found = named_ids(&header, input, &channel, pattern)?;
        if found.is_empty() {
            return Err(Failure::Run(format!(
                "{input}: no object of the manifest matches {pattern:?}"
            )));
        }
        for id in found {
            ids.add(id..=id);
            named += 1;
        }
    }
    let paths: Vec<String> = std::iter::once(input.clone())
        .chain(p.by.iter().cloned())
        .collect();
    let outputs = Outputs {
        deep: p.deep.as_deref(),
        model: None,
        flat: Some(&out),
    };
    let with_deep = p.deep.is_some();
    blocks::run(p, &paths, "selecting", outputs, |images, o, _probe| {
        let by: Vec<_> = images[1..].iter().collect();
        // The deep matte flattens to the flat one; both from one split.
        let (chosen, rest) = deepcut::ops::split_by_id(&images[0], &channel, &ids)?;
        let all: Vec<_> = std::iter::once(&rest).chain(by.iter().copied()).collect();
        let flat = deepcut::cutout(&chosen, &all, o)?;
        let deep = if with_deep {
            Some(deepcut::cutout_deep(&chosen, &all, o)?)
        } else {
            None
        };
        Ok((deep, Some(flat)))
    })?;
    let what = if named > 0 {
        format!(" ({named} named in the manifest)")
    } else {
        String::new()
    };
    done(
        &p.common,
        t,
        format!("selected by {channel}{what} from {input} into {out}"),
    )
}

pub fn slice(p: &Parsed) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "slice: expected one input file (see deepcut slice --help)".into(),
        ));
    }
    let out = need_output(p, "slice")?;
    let (near, far) = (
        p.near.unwrap_or(f32::NEG_INFINITY),
        p.far.unwrap_or(f32::INFINITY),
    );
    if near >= far {
        return Err(Failure::Usage(format!(
            "slice: --near {near} must be below --far {far} (see deepcut slice --help)"
        )));
    }
    let t = Instant::now();
    let outputs = Outputs {
        deep: Some(&out),
        model: None,
        flat: p.flat.as_deref(),
    };
    let with_flat = p.flat.is_some();
    let ran = blocks::run(p, &p.inputs, "slicing", outputs, |images, o, _probe| {
        let kept = deepcut::ops::slice(&images[0], near, far, o)?;
        let flat = if with_flat {
            Some(deepcut::flatten(&kept, o)?)
        } else {
            None
        };
        Ok((Some(kept), flat))
    })?;
    done(
        &p.common,
        t,
        format!(
            "kept {} of {} samples in [{near}, {far}) into {out}",
            ran.output_samples, ran.input_samples[0]
        ),
    )
}

/// The first flat part of the file at `path`, every channel as f32, over its data window.
fn read_flat(path: &str) -> Result<deepcut::FlatImage, Failure> {
    let img = ::exr::prelude::read_first_flat_layer_from_file(path)
        .map_err(|e| Failure::Run(format!("{path}: {e}")))?;
    let layer = img.layer_data;
    let (x, y) = (
        layer.attributes.layer_position.x(),
        layer.attributes.layer_position.y(),
    );
    let (w, h) = (layer.size.width(), layer.size.height());
    let window = deepcut::Window::new(x, y, x + w as i32 - 1, y + h as i32 - 1);
    let list = &layer.channel_data.list;
    let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
    let n = names.len();
    let mut data = vec![0f32; w * h * n];
    for (k, c) in list.iter().enumerate() {
        for p in 0..w * h {
            data[p * n + k] = c.sample_data.value_by_flat_index(p).to_f32();
        }
    }
    deepcut::FlatImage::new(window, names, data).map_err(in_file(path))
}

pub fn recolour(p: &Parsed) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "recolour: expected one deep input file (see deepcut recolour --help)".into(),
        ));
    }
    let from = p.from.as_ref().ok_or_else(|| {
        Failure::Usage("recolour: --from FLAT.exr is required (see deepcut recolour --help)".into())
    })?;
    let out = need_output(p, "recolour")?;
    let t = Instant::now();
    let flat = read_flat(from)?;
    let outputs = Outputs {
        deep: Some(&out),
        model: None,
        flat: None,
    };
    let mut unmatched = 0;
    blocks::run(p, &p.inputs, "recolouring", outputs, |images, o, probe| {
        let r = deepcut::ops::recolour(&images[0], &flat, p.match_alpha, o)?;
        if !probe {
            unmatched += r.unmatched;
        }
        Ok((Some(r.image), None))
    })?;
    done(
        &p.common,
        t,
        format!(
            "recoloured {} from {from} into {out}{}",
            p.inputs[0],
            if unmatched > 0 {
                format!(" ({unmatched} pixels could not be matched)")
            } else {
                String::new()
            }
        ),
    )
}

pub fn resize(p: &Parsed) -> Result<(), Failure> {
    use deepcut::exr::{read_deep_part, write_deep, Carried, DeepImageState, WriteOptions};
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "resize: expected one input file (see deepcut resize --help)".into(),
        ));
    }
    let out = need_output(p, "resize")?;
    let t = Instant::now();
    let input = &p.inputs[0];
    let part = read_deep_part(input, p.common.part.clone()).map_err(in_file(input))?;
    let header = part.header().clone();
    let policy = if p.common.sanitise {
        deepcut::ValuePolicy::Sanitise
    } else {
        deepcut::ValuePolicy::Reject
    };
    let (image, _) = part.to_image_with(policy).map_err(in_file(input))?;
    let image = crate::commands::under_model(&p.common, image);
    let w = image.window();
    let (width, height) = match (p.width, p.height, p.scale) {
        (Some(a), Some(b), None) => (a, b),
        (None, None, Some(s)) => (
            ((w.width() as f64 * s).round() as usize).max(1),
            ((w.height() as f64 * s).round() as usize).max(1),
        ),
        _ => {
            return Err(Failure::Usage(
                "resize: give --width and --height, or --scale (see deepcut resize --help)".into(),
            ))
        }
    };
    let o = crate::commands::options_from(&p.common, [(&header, input.as_str())])?;
    let filter = p.filter.unwrap_or(deepcut::ops::Filter::Triangle);
    let report = deepcut::ops::resize_with_report(&image, width, height, filter, &o)
        .map_err(in_file(input))?;
    let mut resized = report.image;
    // A wide filter multiplies the samples; --tolerance compresses them as `compress` does.
    let mut compressed = String::new();
    if let Some(tolerance) = p.tolerance {
        let before = resized.total_samples();
        let (small, r) = deepcut::compress(&resized, tolerance, &o).map_err(in_file(input))?;
        compressed = format!(
            ", compressed from {before} within {:.3e} (recorded as the linear model)",
            r.max_error
        );
        resized = small;
    }
    let tile_size = match (p.tiles, header.storage) {
        (Some(t), _) => t,
        (None, Storage::DeepTiled(t)) => Some((t.x_size, t.y_size)),
        (None, _) => None,
    };
    let options = WriteOptions {
        compression: p.common.compression,
        display_window: None,
        deep_image_state: Some(DeepImageState::Tidy),
        volume_model: (resized.model_under(&o) == deepcut::Model::Linear)
            .then_some(deepcut::Model::Linear),
        threads: o.threads,
        tile_size,
        carried: Carried::from_header(&header),
    };
    write_deep(&out, &resized, &options).map_err(in_file(&out))?;
    if filter.has_negative_lobes() && !p.common.quiet {
        crate::output::outln!(
            "negative lobes clamped: max error {:.3e} (flattened, against the true filter)",
            report.clamp_error
        )?;
    }
    done(
        &p.common,
        t,
        format!(
            "resized {input} ({} x {}, {} samples) to {width} x {height} ({} samples{compressed}) into {out}",
            w.width(),
            w.height(),
            image.total_samples(),
            resized.total_samples()
        ),
    )
}
