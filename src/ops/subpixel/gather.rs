//! A pixel's samples with their masks and flags, the classes of subpixels that the same
//! samples cover, and the one-pixel images each class composites through the engine: the
//! samples that cover it, each in an image of its input's part (a matte sample a holdout)
//! and of its model (a hard surface linear), additive samples summed into runs first.

use crate::channel::{Channel, ChannelData};
use crate::engine::Part;
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::subpixel::{Flags, Meta};
use crate::window::Window;

/// One sample of a pixel: where it is, the subpixels it covers and its flags.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    pub input: usize,
    pub index: usize,
    /// The subpixels covered, as bits (every bit for a full mask).
    pub covers: u64,
    pub flags: Flags,
    pub z: f32,
    pub zback: f32,
}

/// The inputs of a composite with their masks, flags and models.
pub(super) struct Masked<'a> {
    pub inputs: &'a [(&'a DeepImage, Part)],
    metas: Vec<Meta<'a>>,
    pub models: Vec<Model>,
}

impl<'a> Masked<'a> {
    /// The inputs' masks and flags, or `None` when no input has any (or none are asked for).
    pub fn new(inputs: &'a [(&'a DeepImage, Part)], options: &Options) -> Option<Masked<'a>> {
        if options.subpixel == crate::options::Subpixel::Off {
            return None;
        }
        let metas: Vec<Meta> = inputs.iter().map(|(i, _)| Meta::of(i)).collect();
        if !metas.iter().any(Meta::present) {
            return None;
        }
        Some(Masked {
            inputs,
            metas,
            models: inputs.iter().map(|(i, _)| i.model_under(options)).collect(),
        })
    }

    /// True when a sample at pixel (`x`, `y`) has a partial mask or flags: the pixel is
    /// composited per subpixel.
    pub fn special(&self, x: i32, y: i32) -> bool {
        self.inputs
            .iter()
            .zip(&self.metas)
            .any(|((img, _), m)| m.present() && !m.plain(img.samples_at(x, y)))
    }

    /// The union of the inputs' windows: where special pixels can be.
    pub fn window(&self) -> Window {
        self.inputs
            .iter()
            .fold(Window::EMPTY, |w, (img, _)| w.union(&img.window()))
    }

    /// True when some input is a holdout.
    pub fn holdouts(&self) -> bool {
        self.inputs.iter().any(|(_, p)| *p == Part::Holdout)
    }

    /// The samples of pixel (`x`, `y`), input by input in stored order.
    pub fn gather(&self, x: i32, y: i32, out: &mut Vec<Sample>) {
        out.clear();
        for (k, ((img, _), meta)) in self.inputs.iter().zip(&self.metas).enumerate() {
            let l = img.layout();
            let z = img.float_at(l.z);
            let zb = img.float_at(l.zback.unwrap_or(l.z));
            for i in img.samples_at(x, y) {
                out.push(Sample {
                    input: k,
                    index: i,
                    covers: meta.mask(i).coverage(),
                    flags: meta.flags(i),
                    z: z[i],
                    zback: zb[i].max(z[i]),
                });
            }
        }
    }

    /// The model sample `s` is read under: linear for a hard surface, else its input's.
    pub fn model_of(&self, s: &Sample) -> Model {
        if s.flags.linear() {
            Model::Linear
        } else {
            self.models[s.input]
        }
    }

    /// The part sample `s` plays: a holdout when its input is one or it is a matte.
    pub fn part_of(&self, s: &Sample) -> Part {
        if self.inputs[s.input].1 == Part::Holdout || s.flags.matte() {
            Part::Holdout
        } else {
            Part::Element
        }
    }
}

/// The classes of subpixels covered by the same samples: a partition of the 64 subpixels,
/// each class as bits, refined by every distinct coverage of `samples` (in the order of the
/// lowest subpixel of each class, so the same for any order of the samples).
pub(super) fn classes(samples: &[Sample]) -> Vec<u64> {
    let mut classes = vec![u64::MAX];
    let mut seen: Vec<u64> = Vec::new();
    for s in samples {
        if s.covers == u64::MAX || seen.contains(&s.covers) {
            continue;
        }
        seen.push(s.covers);
        let mut next = Vec::with_capacity(classes.len() + 1);
        for c in classes {
            for part in [c & s.covers, c & !s.covers] {
                if part != 0 {
                    next.push(part);
                }
            }
        }
        classes = next;
    }
    classes.sort_by_key(|c| c.trailing_zeros());
    classes
}

/// What one image of a class holds: samples of its input as stored, or additive runs summed.
enum Row {
    Stored(usize),
    /// The members (sample indices of the input) of one input's share of an additive run.
    Run(Vec<usize>),
}

/// One one-pixel image to build: its input, part, model and rows.
struct Build {
    input: usize,
    part: Part,
    model: Model,
    rows: Vec<Row>,
}

/// The one-pixel images (at (0, 0)) that composite the samples of `samples` covering
/// `class` (a class of [`classes`]): per input, part and model, in input order. Additive
/// samples (flagged so, or with a partial coverage) that follow each other in depth form runs,
/// each closed when its members' coverage counts reach 256 or a sample that is not additive
/// comes; a run's members of one input and part are side by side, so they are summed into one
/// sample at the run's front (a linear volume to the furthest back when some member is a
/// volume), its values scaled down when the sum's alpha passes 1.
pub(super) fn class_images(
    masked: &Masked,
    samples: &[Sample],
    class: u64,
) -> Result<Vec<(DeepImage, Part)>> {
    let mut covering: Vec<&Sample> = samples.iter().filter(|s| s.covers & class != 0).collect();
    let mut builds: Vec<Build> = Vec::new();
    let mut put = |input: usize, part: Part, model: Model, row: Row| match builds
        .iter_mut()
        .find(|b| b.input == input && b.part == part && b.model == model)
    {
        Some(b) => b.rows.push(row),
        None => builds.push(Build {
            input,
            part,
            model,
            rows: vec![row],
        }),
    };
    if covering.iter().any(|s| s.flags.additive()) {
        covering.sort_by(|a, b| {
            a.z.total_cmp(&b.z)
                .then(a.zback.total_cmp(&b.zback))
                .then(a.input.cmp(&b.input))
                .then(a.index.cmp(&b.index))
        });
        let mut k = 0;
        while k < covering.len() {
            let s = covering[k];
            if !s.flags.additive() {
                put(
                    s.input,
                    masked.part_of(s),
                    masked.model_of(s),
                    Row::Stored(s.index),
                );
                k += 1;
                continue;
            }
            let mut count = 0u32;
            let start = k;
            while k < covering.len() && covering[k].flags.additive() && count < 256 {
                count += covering[k].flags.coverage_count();
                k += 1;
            }
            let run = &covering[start..k];
            let volume = run.iter().any(|m| m.zback > m.z);
            let mut shares: Vec<(usize, Part, Vec<usize>)> = Vec::new();
            for m in run {
                let part = masked.part_of(m);
                match shares
                    .iter_mut()
                    .find(|(i, p, _)| *i == m.input && *p == part)
                {
                    Some((_, _, members)) => members.push(m.index),
                    None => shares.push((m.input, part, vec![m.index])),
                }
            }
            for (input, part, members) in shares {
                let model = if volume {
                    Model::Linear
                } else {
                    masked.models[input]
                };
                put(input, part, model, Row::Run(members));
            }
        }
    } else {
        for s in covering {
            put(
                s.input,
                masked.part_of(s),
                masked.model_of(s),
                Row::Stored(s.index),
            );
        }
    }
    builds.sort_by_key(|b| b.input);
    builds
        .into_iter()
        .map(|b| {
            let img = masked.inputs[b.input].0;
            Ok((build(img, &b.rows, b.model)?, b.part))
        })
        .collect()
}

/// A one-pixel image (at (0, 0)) of `img`'s samples `indices`, read under `model`.
pub(super) fn image_of(img: &DeepImage, indices: &[usize], model: Model) -> Result<DeepImage> {
    let rows: Vec<Row> = indices.iter().map(|&i| Row::Stored(i)).collect();
    build(img, &rows, model)
}

/// A one-pixel image of `img`'s channels holding `rows`, read under `model`.
fn build(img: &DeepImage, rows: &[Row], model: Model) -> Result<DeepImage> {
    let l = img.layout();
    let (zc, zbc) = (l.z, l.zback);
    let mut alphas: Vec<usize> = l.alpha.into_iter().collect();
    alphas.extend(l.coloured_alpha.into_iter().flatten());
    let channels: Vec<Channel> = img
        .channels()
        .iter()
        .enumerate()
        .map(|(c, ch)| Channel {
            name: ch.name.clone(),
            sample_type: ch.sample_type,
            data: match &ch.data {
                ChannelData::Uint(v) => ChannelData::Uint(
                    rows.iter()
                        .map(|r| match r {
                            Row::Stored(i) => v[*i],
                            Row::Run(m) => v[m[0]],
                        })
                        .collect(),
                ),
                ChannelData::Float(_) => ChannelData::Float(
                    rows.iter()
                        .map(|r| match r {
                            Row::Stored(i) => img.float_at(c)[*i],
                            Row::Run(m) => run_value(img, m, c, zc, zbc, &alphas),
                        })
                        .collect(),
                ),
            },
        })
        .collect();
    let z = img.float_at(zc);
    let zb = zbc.map(|c| img.float_at(c));
    let volumes = rows.iter().any(|r| match r {
        Row::Stored(i) => zb.is_some_and(|zb| zb[*i] > z[*i]),
        Row::Run(m) => m.iter().any(|&i| zb.is_some_and(|zb| zb[i] > z[i])),
    });
    let window = Window::new(0, 0, 0, 0);
    let offsets = vec![0, rows.len()];
    Ok(DeepImage::from_parts(window, offsets, channels, volumes)?.with_volume_model(Some(model)))
}

/// Channel `c` of the sum of `members`: the front depth, the furthest back, and otherwise the
/// sum, scaled so that no alpha of the sum passes 1. OpenDCX instead scales down the one
/// sample whose contribution overshoots, so that its result depends on the samples' order;
/// scaling the sum keeps the run's members symmetric.
fn run_value(
    img: &DeepImage,
    members: &[usize],
    c: usize,
    z: usize,
    zback: Option<usize>,
    alphas: &[usize],
) -> f32 {
    let v = img.float_at(c);
    if c == z {
        return members.iter().map(|&i| v[i]).fold(f32::INFINITY, f32::min);
    }
    if Some(c) == zback {
        let zs = img.float_at(z);
        return members
            .iter()
            .map(|&i| v[i].max(zs[i]))
            .fold(f32::NEG_INFINITY, f32::max);
    }
    let sum = |ch: usize| -> f64 {
        let v = img.float_at(ch);
        members.iter().map(|&i| f64::from(v[i])).sum()
    };
    let most = alphas.iter().map(|&a| sum(a)).fold(1.0f64, f64::max);
    (sum(c) / most) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(covers: u64) -> Sample {
        Sample {
            input: 0,
            index: 0,
            covers,
            flags: Flags(0),
            z: 0.0,
            zback: 0.0,
        }
    }

    #[test]
    fn classes_partition_the_subpixels_by_coverage() {
        let left = 0x0f0f_0f0f_0f0f_0f0f;
        let bottom = 0x0000_0000_ffff_ffff;
        let c = classes(&[sample(left), sample(u64::MAX), sample(bottom), sample(left)]);
        assert_eq!(c.len(), 4);
        assert_eq!(c.iter().fold(0, |a, b| a | b), u64::MAX);
        assert!(c.contains(&(left & bottom)) && c.contains(&(!left & !bottom)));
        assert_eq!(classes(&[sample(u64::MAX)]), vec![u64::MAX]);
    }
}
