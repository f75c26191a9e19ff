//! `select`: the matte of objects by id (or by the names of the file's manifests), cut out by
//! every other sample and by holdout files, flat and deep.

use super::flat_result::Flat;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{self, in_file, named, Named};
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::{Error, Result};
use crate::exr::PartHeader;
use crate::ops::{manifest_ids, IdSet};
use crate::SampleType;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

/// Which objects to select: ids, and patterns of names (`*` any run of characters) looked
/// up in the input's `idManifest` (of the id channel) or `objectID` manifest.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Selection {
    /// Ranges of ids.
    pub ids: Vec<RangeInclusive<u32>>,
    /// Name patterns; each must match at least one object.
    pub names: Vec<String>,
    /// The UINT channel holding ids; `None`: with names, the first UINT channel the
    /// idManifest names, else `id`, else the first UINT channel.
    pub channel: Option<String>,
}

/// What a selection did: the summary, the id channel used and the ids the names gave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SelectSummary {
    /// The call's summary.
    pub summary: Summary,
    /// The channel the ids were read from.
    pub channel: String,
    /// How many distinct ids the names matched.
    pub named: usize,
}

/// Writes the matte of the objects `selection` names in `input`, cut out by every other
/// sample and by `holdouts`, to `outputs` (flat, deep, or both). The mattes of a partition of
/// the ids add up to the flattened input.
pub fn select<P: AsRef<Path>>(
    input: impl AsRef<Path>,
    selection: &Selection,
    holdouts: &[P],
    outputs: &Outputs,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<SelectSummary> {
    if selection.ids.is_empty() && selection.names.is_empty() {
        return Err(Error::invalid_argument("select: no ids or names to select"));
    }
    if outputs.deep.is_none() && outputs.flat.is_none() {
        return Err(Error::invalid_argument("select: no output file"));
    }
    let input = Named::new(input.as_ref());
    let header = parts::part_header(&input, &options.part)?;
    let channel = id_channel(&header, &input.name, selection)?;
    let mut ids = IdSet::new();
    for r in &selection.ids {
        ids.add(r.clone());
    }
    let mut named_ids = std::collections::BTreeSet::new();
    for pattern in &selection.names {
        let found = ids_named(&header, &input.name, &channel, pattern)?;
        if found.is_empty() {
            return Err(Error::invalid_argument(format!(
                "{}: no object of the manifest matches {pattern:?}",
                input.name
            )));
        }
        for id in found {
            ids.add(id..=id);
            named_ids.insert(id);
        }
    }
    // Each range of --id must be some sample's, as each name must be some object's: a
    // selection of nothing is a mistake, not a black matte.
    let seen: Vec<std::cell::Cell<bool>> =
        selection.ids.iter().map(|_| Default::default()).collect();
    let verify = || match selection.ids.iter().zip(&seen).find(|(_, s)| !s.get()) {
        Some((r, _)) => {
            let which = if r.start() == r.end() {
                format!("id {}", r.start())
            } else {
                format!("an id in {}-{}", r.start(), r.end())
            };
            Err(Error::invalid_argument(format!(
                "{}: no sample has {which} (channel {channel})",
                input.name
            )))
        }
        None => Ok(()),
    };
    let paths: Vec<PathBuf> = std::iter::once(input.path.clone())
        .chain(holdouts.iter().map(|h| h.as_ref().to_path_buf()))
        .collect();
    let names = named(&paths);
    let mut report = Reporter::new(monitor);
    let (with_deep, with_flat) = (outputs.deep.is_some(), outputs.flat.is_some());
    let mut targets = Targets::of(outputs);
    targets.verify = Some(&verify);
    let summary = pipeline::run(
        &names,
        "selecting",
        targets,
        None,
        options,
        &mut report,
        |images, o, probe| {
            if !probe {
                if let Some(found) = images[0].channel(&channel).and_then(|c| c.data.as_uint()) {
                    for &id in found {
                        for (r, s) in selection.ids.iter().zip(&seen) {
                            if r.contains(&id) {
                                s.set(true);
                            }
                        }
                    }
                }
            }
            let by: Vec<_> = images[1..].iter().collect();
            // The deep matte flattens to the flat one; both from one split.
            let (chosen, rest) = crate::ops::split_by_id(&images[0], &channel, &ids)?;
            let all: Vec<_> = std::iter::once(&rest).chain(by.iter().copied()).collect();
            let flat = with_flat
                .then(|| crate::ops::cutout(&chosen, &all, o))
                .transpose()?;
            let deep = with_deep
                .then(|| crate::ops::cutout_deep(&chosen, &all, o))
                .transpose()?;
            Ok((deep.map(Deep::Image), flat.map(Flat::Image)))
        },
    )?;
    Ok(SelectSummary {
        summary,
        channel,
        named: named_ids.len(),
    })
}

/// The channel ids are read from (see [`Selection::channel`]).
fn id_channel(header: &PartHeader, input: &str, selection: &Selection) -> Result<String> {
    let is_uint = |name: &str| {
        header
            .channels
            .iter()
            .any(|c| c.name == name && c.sample_type == SampleType::Uint)
    };
    // With names and no channel given, the first channel the idManifest names ids of.
    let manifest_channel = match (selection.names.is_empty(), header.id_manifest()) {
        (false, Some(Ok(m))) => m
            .groups
            .iter()
            .flat_map(|g| &g.channels)
            .find(|c| is_uint(c))
            .cloned(),
        _ => None,
    };
    Ok(match (&selection.channel, manifest_channel) {
        (Some(c), _) => c.clone(),
        (None, Some(c)) => c,
        (None, None) if header.channels.iter().any(|c| c.name == "id") => "id".into(),
        // Never a subpixel mask or flags channel stored as UINT: those qualify samples.
        (None, None) => header
            .channels
            .iter()
            .find(|c| {
                c.sample_type == SampleType::Uint && crate::subpixel::canonical(&c.name).is_none()
            })
            .map(|c| c.name.clone())
            .ok_or_else(|| Error::invalid_argument(format!("{input}: no UINT (id) channel")))?,
    })
}

/// The ids of channel `channel` the header's manifests give objects matching `pattern`:
/// from the `idManifest` when it has a group of that channel, else from `objectID`.
fn ids_named(h: &PartHeader, input: &str, channel: &str, pattern: &str) -> Result<Vec<u32>> {
    if let Some(m) = h.id_manifest() {
        let m = m.map_err(in_file(input))?;
        if let Some(g) = m
            .groups
            .iter()
            .find(|g| g.channels.iter().any(|c| c == channel))
        {
            if g.channels.len() != 1 {
                return Err(Error::unsupported(format!(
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
                        Error::unsupported(format!(
                            "{input}: the idManifest's id {id} of {name:?} does not fit the \
                             32-bit channel {channel}"
                        ))
                    })
                })
                .collect();
        }
    }
    let entries = h.object_id_manifest().ok_or_else(|| {
        Error::invalid_argument(format!(
            "{input}: no objectID manifest or idManifest of channel {channel} to look --name up in"
        ))
    })?;
    Ok(manifest_ids(&entries, pattern)
        .into_iter()
        .map(|e| e.1)
        .collect())
}
