//! Deep results of masked inputs. A merge (no holdouts) keeps each sample's mask: the
//! samples of a pixel are grouped by mask and flags, each group composited by the engine
//! alone (tidied: coincident samples combined, overlaps split) and the groups' samples put
//! side by side in depth order, so that two half-covering hard surfaces stay two samples
//! covering their own halves. Additive groups are kept as they are (summing them belongs to
//! compositing). A cutout (holdouts) is re-expressed per class of subpixels: each class's
//! samples composited as a deep cutout, its samples given the class as their mask.

use super::gather::{class_images, classes, image_of, Masked, Sample};
use crate::channel::{Channel, ChannelData, SampleType};
use crate::engine::{self, Part, Route};
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::subpixel::{Flags, SpMask, FLAGS, SP1, SP2};

/// One pixel's output samples, a column per output channel.
struct Block {
    n: usize,
    floats: Vec<Vec<f32>>,
    uints: Vec<Vec<u32>>,
    volumes: bool,
}

/// The output's channels: names and types, float ones first then UINT, as `DeepImage`
/// channels are listed by the engine's deep output, with the mask and flags channels added
/// when missing.
struct Columns {
    floats: Vec<(String, SampleType)>,
    uints: Vec<String>,
    /// Where the mask halves and the flags are among `uints`.
    meta: [usize; 3],
    /// True when the image linear-flagged samples are read in records the linear model.
    linear_image: bool,
}

impl Columns {
    fn block(&self) -> Block {
        Block {
            n: 0,
            floats: vec![Vec::new(); self.floats.len()],
            uints: vec![Vec::new(); self.uints.len()],
            volumes: false,
        }
    }

    fn of(image: &DeepImage) -> Columns {
        let mut floats = Vec::new();
        let mut uints: Vec<String> = Vec::new();
        for c in image.channels() {
            match c.data {
                ChannelData::Float(_) => floats.push((c.name.clone(), c.sample_type)),
                ChannelData::Uint(_) => uints.push(c.name.clone()),
            }
        }
        let mut meta = [0; 3];
        for (k, name) in [SP1, SP2, FLAGS].into_iter().enumerate() {
            meta[k] = match uints.iter().position(|n| n == name) {
                Some(i) => i,
                None => {
                    uints.push(name.to_string());
                    uints.len() - 1
                }
            };
        }
        Columns {
            floats,
            uints,
            meta,
            linear_image: image.volume_model() == Some(Model::Linear),
        }
    }

    /// Appends `sub`'s samples to `block`, channel by channel by name (a coloured alpha `sub`
    /// lacks is its `A`, a missing `ZBack` its `Z`, other missing channels 0), with `mask`
    /// and `flags` (a hard-surface flag added where `sub` records the linear model and the
    /// output does not).
    fn append(&self, block: &mut Block, sub: &DeepImage, mask: SpMask, flags: Flags) {
        let n = sub.total_samples();
        let alpha = sub.float("A");
        for ((name, _), out) in self.floats.iter().zip(&mut block.floats) {
            let fallback = match name.as_str() {
                "ZBack" => sub.float("Z"),
                "AR" | "AG" | "AB" | "RA" | "GA" | "BA" => alpha,
                _ => None,
            };
            match sub.float(name).or(fallback) {
                Some(v) => out.extend_from_slice(v),
                None => out.extend(std::iter::repeat_n(0.0, n)),
            }
        }
        let linear = sub.volume_model() == Some(Model::Linear);
        let flags = if linear && !self.linear_image {
            Flags(flags.0 | Flags::LINEAR_INTERP)
        } else if !linear {
            Flags(flags.0 & !Flags::LINEAR_INTERP)
        } else {
            flags
        };
        let (sp1, sp2) = mask.halves();
        for (k, (name, out)) in self.uints.iter().zip(&mut block.uints).enumerate() {
            let fixed = [sp1, sp2, flags.0];
            if let Some(m) = self.meta.iter().position(|&i| i == k) {
                out.extend(std::iter::repeat_n(fixed[m], n));
                continue;
            }
            match sub.channel(name).and_then(|c| c.data.as_uint()) {
                Some(v) => out.extend_from_slice(v),
                None => out.extend(std::iter::repeat_n(0, n)),
            }
        }
        block.n += n;
        block.volumes |= sub.has_volumes();
    }
}

/// The samples of one special pixel: merged by mask and flags groups (no holdouts) or cut out
/// per class of subpixels; with the largest interior-error bound of their spans.
fn pixel(
    masked: &Masked,
    x: i32,
    y: i32,
    options: &Options,
    columns: &Columns,
    samples: &mut Vec<Sample>,
) -> Result<(Block, f64)> {
    masked.gather(x, y, samples);
    let mut block = columns.block();
    let mut bound = 0.0f64;
    let mut add = |images: Vec<(DeepImage, Part)>, mask: SpMask, flags: Flags| -> Result<()> {
        if !images.iter().any(|(_, p)| *p == Part::Element) {
            return Ok(());
        }
        let refs: Vec<(&DeepImage, Part)> = images.iter().map(|(i, p)| (i, *p)).collect();
        let (sub, b) = engine::deep_out::composite(&refs, options, Route::Auto)?;
        bound = bound.max(b);
        columns.append(&mut block, &sub, mask, flags);
        Ok(())
    };
    if masked.holdouts() {
        for class in classes(samples) {
            add(
                class_images(masked, samples, class)?,
                SpMask(class),
                Flags(0),
            )?;
        }
    } else {
        let mut groups: Vec<(u64, Flags)> = samples.iter().map(|s| (s.covers, s.flags)).collect();
        groups.sort();
        groups.dedup();
        for (covers, flags) in groups {
            let members = samples
                .iter()
                .filter(|s| s.covers == covers && s.flags == flags);
            if flags.additive() {
                // Kept sample by sample: each alone in its image, as stored.
                for s in members {
                    let img = image_of(masked.inputs[s.input].0, &[s.index], masked.model_of(s))?;
                    add(vec![(img, Part::Element)], SpMask(covers), flags)?;
                }
                continue;
            }
            let mut by_input: Vec<(usize, Vec<usize>)> = Vec::new();
            for s in members {
                match by_input.iter_mut().find(|(i, _)| *i == s.input) {
                    Some((_, v)) => v.push(s.index),
                    None => by_input.push((s.input, vec![s.index])),
                }
            }
            let images = by_input
                .into_iter()
                .map(|(input, indices)| {
                    let model = if flags.linear() {
                        Model::Linear
                    } else {
                        masked.models[input]
                    };
                    Ok((
                        image_of(masked.inputs[input].0, &indices, model)?,
                        Part::Element,
                    ))
                })
                .collect::<Result<Vec<_>>>()?;
            add(images, SpMask(covers), flags)?;
        }
    }
    sort_block(&mut block, columns);
    Ok((block, bound))
}

/// Orders a pixel's samples by depth, then back depth (stably).
fn sort_block(block: &mut Block, columns: &Columns) {
    if block.n < 2 {
        return;
    }
    let at = |name: &str| columns.floats.iter().position(|(n, _)| n == name);
    let z = &block.floats[at("Z").expect("deep outputs have Z")];
    let zb = columns
        .floats
        .iter()
        .position(|(n, _)| n == "ZBack")
        .map(|i| &block.floats[i]);
    let mut order: Vec<usize> = (0..block.n).collect();
    order.sort_by(|&a, &b| {
        z[a].total_cmp(&z[b])
            .then_with(|| zb.map_or(std::cmp::Ordering::Equal, |zb| zb[a].total_cmp(&zb[b])))
    });
    for col in &mut block.floats {
        *col = order.iter().map(|&i| col[i]).collect();
    }
    for col in &mut block.uints {
        *col = order.iter().map(|&i| col[i]).collect();
    }
}

/// `deep`, the composite of `inputs` (through the engine, without regard to masks), with
/// every pixel whose samples have partial masks or flags replaced as the module docs say.
pub(crate) fn refine(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    (deep, bound): (DeepImage, f64),
) -> Result<(DeepImage, f64)> {
    let Some(masked) = Masked::new(inputs, options) else {
        return Ok((deep, bound));
    };
    let window = deep.window();
    let columns = Columns::of(&deep);
    let rows: Vec<i32> = (window.y_min..=window.y_max).collect();
    let found = crate::parallel::try_map(options.threads, rows, Vec::new, |samples, y| {
        let mut out = Vec::new();
        for x in window.x_min..=window.x_max {
            if masked.special(x, y) {
                let p = pixel(&masked, x, y, options, &columns, samples)?;
                out.push((window.index(x, y).expect("inside"), p));
            }
        }
        Ok::<_, crate::Error>(out)
    })?;
    let found: Vec<(usize, (Block, f64))> = found.into_iter().flatten().collect();
    if found.is_empty() {
        return Ok((deep, bound));
    }
    let bound = found.iter().fold(bound, |b, (_, (_, pb))| b.max(*pb));
    assemble(&deep, &columns, found).map(|image| (image, bound))
}

/// The image of `deep`'s pixels with `found`'s (pixel index, samples) in place of theirs.
fn assemble(
    deep: &DeepImage,
    columns: &Columns,
    found: Vec<(usize, (Block, f64))>,
) -> Result<DeepImage> {
    let old = deep.offsets();
    let pixels = old.len() - 1;
    let mut offsets = crate::alloc::with_capacity(pixels + 1)?;
    offsets.push(0usize);
    let mut next = found.iter().peekable();
    let mut total = 0usize;
    for p in 0..pixels {
        let n = match next.peek() {
            Some((q, (b, _))) if *q == p => {
                next.next();
                b.n
            }
            _ => old[p + 1] - old[p],
        };
        total += n;
        offsets.push(total);
    }
    let copy = |get: &dyn Fn(&Block) -> &[f32], src: Option<&[f32]>| -> Result<Vec<f32>> {
        let mut v = crate::alloc::with_capacity(total)?;
        let mut next = found.iter().peekable();
        for p in 0..pixels {
            match next.peek() {
                Some((q, (b, _))) if *q == p => {
                    v.extend_from_slice(get(b));
                    next.next();
                }
                _ => match src {
                    Some(s) => v.extend_from_slice(&s[old[p]..old[p + 1]]),
                    None => v.extend(std::iter::repeat_n(0.0, old[p + 1] - old[p])),
                },
            }
        }
        Ok(v)
    };
    let mut channels = Vec::with_capacity(columns.floats.len() + columns.uints.len());
    for (k, (name, t)) in columns.floats.iter().enumerate() {
        let data = copy(&|b: &Block| &b.floats[k], deep.float(name))?;
        channels.push(Channel {
            name: name.clone(),
            sample_type: *t,
            data: ChannelData::Float(data),
        });
    }
    for (k, name) in columns.uints.iter().enumerate() {
        let src = deep.channel(name).and_then(|c| c.data.as_uint());
        let mut v = crate::alloc::with_capacity(total)?;
        let mut next = found.iter().peekable();
        for p in 0..pixels {
            match next.peek() {
                Some((q, (b, _))) if *q == p => {
                    v.extend_from_slice(&b.uints[k]);
                    next.next();
                }
                _ => match src {
                    Some(s) => v.extend_from_slice(&s[old[p]..old[p + 1]]),
                    None => v.extend(std::iter::repeat_n(0, old[p + 1] - old[p])),
                },
            }
        }
        channels.push(Channel::uint(name.clone(), v));
    }
    let volumes = deep.has_volumes() || found.iter().any(|(_, (b, _))| b.volumes);
    Ok(
        DeepImage::from_parts(deep.window(), offsets, channels, volumes)?
            .with_volume_model(deep.volume_model()),
    )
}
