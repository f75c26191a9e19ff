//! Recolouring: a deep image given the colour of a flat image, so that its flatten is the flat
//! image to float rounding. Colour is attenuated exactly as alpha is, so colours proportional
//! to each sample's alpha in its lane, `c_i = α_i · C / A` with `A` the pixel's flattened alpha,
//! flatten to `C` under either model and every coincidence policy. Where `A` is 0 every
//! sample is seen in full, and the first one takes `C`.
//!
//! With `match_alpha`, the alphas are first raised to a common power per pixel and lane,
//! `1 - (1 - α_i)^k` with `k = ln(1 - A_target) / ln(1 - A)`: a pixel's transmittance is the
//! product of its samples' (1 - α_i) under either model, so it becomes `1 - A_target` exactly,
//! and each sample keeps its share of the optical depth (a target of 1 makes every sample
//! with alpha opaque). A pixel with no alpha to scale
//! (A = 0 but a target above 0, or A = 1 but a target below 1) keeps its alphas and counts as
//! unmatched.
//!
//! The channels given new values are FLOAT (held as f32 either way), so that a file written
//! from the result keeps the match to float rounding.

use super::flatten;
use crate::channel::{colour_lane, Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;
use crate::validate::ValuePolicy;

/// What recolouring did: the image, and the pixels it could not match (alpha, or colour
/// where a pixel has no sample).
#[derive(Clone, Debug)]
pub struct Recoloured {
    /// The deep image with the flat image's colour (and, with `match_alpha`, its alpha).
    pub image: DeepImage,
    /// Pixels left unmatched: alphas with nothing to scale, plus pixels with no sample where
    /// the flat colour is not 0 (a pixel can count once for each).
    pub unmatched: usize,
}

/// Names a flat image's alpha and depth channels have (not colours to take).
const NOT_COLOUR: &[&str] = &["A", "AR", "AG", "AB", "RA", "GA", "BA", "Z", "ZBack"];

/// `deep` with the colour of `flat` (see the module docs); `flat`'s pixels outside its window
/// leave the deep pixels as they are.
pub fn recolour(
    deep: &DeepImage,
    flat: &FlatImage,
    match_alpha: bool,
    options: &Options,
) -> Result<Recoloured> {
    crate::subpixel::refuse_masks(deep, options, "recolour")?;
    if flat.channel_index("A").is_none() && match_alpha {
        return Err(Error::invalid_argument(
            "matching alpha needs an A channel in the flat image",
        ));
    }
    let mut unmatched = 0usize;
    let mut image = deep.clone();
    if match_alpha {
        let (scaled, missed) = scale_alphas(deep, flat, options)?;
        image = scaled;
        unmatched += missed;
    }
    let current = flatten(&image, options)?;
    let l = image.layout().clone();
    let lanes = if l.coloured_alpha.is_some() { 4 } else { 1 };
    let lane_names = ["A", "AR", "AG", "AB"];
    let values = |i: usize| -> &[f32] {
        match &image.channels()[i].data {
            ChannelData::Float(v) => v,
            ChannelData::Uint(_) => &[],
        }
    };
    // Each sample's alpha in lane k.
    let alpha_of = |k: usize, s: usize| -> f64 {
        match (k, l.alpha, l.coloured_alpha) {
            (0, Some(a), _) => f64::from(values(a)[s]),
            (0, None, Some(c)) => c.iter().map(|&j| f64::from(values(j)[s])).sum::<f64>() / 3.0,
            (k, _, Some(c)) => f64::from(values(c[k - 1])[s]),
            _ => 0.0,
        }
    };
    // The colour names to give: the deep image's colours and the flat image's others.
    let mut names: Vec<String> = l
        .colours
        .iter()
        .map(|&i| image.channels()[i].name.clone())
        .collect();
    for n in flat.channel_names() {
        if !NOT_COLOUR.contains(&n.as_str()) && !names.contains(n) {
            names.push(n.clone());
        }
    }
    let w = image.window();
    let mut channels: Vec<Channel> = image
        .channels()
        .iter()
        .filter(|c| !names.contains(&c.name))
        .cloned()
        .collect();
    let mut no_sample = vec![false; w.width() * w.height()];
    for name in &names {
        let old = image.channel(name);
        let lane = if lanes == 4 { colour_lane(name) } else { 0 };
        let mut data = match old.map(|c| &c.data) {
            Some(ChannelData::Float(v)) => v.clone(),
            _ => vec![0.0; image.total_samples()],
        };
        let Some(target_c) = flat.channel_index(name) else {
            // No such colour in the flat image: the deep one's as it is.
            channels.push(Channel {
                name: name.clone(),
                sample_type: crate::channel::SampleType::Float,
                data: ChannelData::Float(data),
            });
            continue;
        };
        let total_c = current.channel_index(lane_names[lane]);
        for (p, range) in image.offsets().windows(2).enumerate() {
            let (x, y) = (
                w.x_min + (p % w.width()) as i32,
                w.y_min + (p / w.width()) as i32,
            );
            let Some(target) = flat.get(x, y, target_c) else {
                continue;
            };
            let target = f64::from(target);
            let (a0, a1) = (range[0], range[1]);
            if a0 == a1 {
                no_sample[p] |= target != 0.0;
                continue;
            }
            let total = f64::from(total_c.and_then(|c| current.get(x, y, c)).unwrap_or(0.0));
            if total > 0.0 {
                let s = target / total;
                for (i, v) in data[a0..a1].iter_mut().enumerate() {
                    *v = (alpha_of(lane, a0 + i) * s) as f32;
                }
            } else {
                // Nothing occludes: every sample is seen in full, the first takes it all.
                data[a0..a1].iter_mut().for_each(|v| *v = 0.0);
                data[a0] = target as f32;
            }
        }
        // FLOAT, so that a file keeps the match to float rounding (HALF would not).
        channels.push(Channel {
            name: name.clone(),
            sample_type: crate::channel::SampleType::Float,
            data: ChannelData::Float(data),
        });
    }
    unmatched += no_sample.iter().filter(|&&b| b).count();
    let (image, _) =
        DeepImage::from_offsets(w, image.offsets().to_vec(), channels, ValuePolicy::Reject)?;
    let image = image.with_volume_model(deep.volume_model());
    Ok(Recoloured { image, unmatched })
}

/// `deep` with every alpha lane raised to the power that makes its flatten `flat`'s alpha.
fn scale_alphas(
    deep: &DeepImage,
    flat: &FlatImage,
    options: &Options,
) -> Result<(DeepImage, usize)> {
    let now = flatten(deep, options)?;
    let l = deep.layout();
    let w = deep.window();
    let mut lanes: Vec<(usize, &str)> = Vec::new();
    if let Some(a) = l.alpha {
        lanes.push((a, "A"));
    }
    if let Some(c) = l.coloured_alpha {
        for (k, j) in c.into_iter().enumerate() {
            lanes.push((j, ["AR", "AG", "AB"][k]));
        }
    }
    let mut channels = deep.channels().to_vec();
    let mut missed = vec![false; w.width() * w.height()];
    for (index, lane) in lanes {
        // FLOAT, as the colours (see `recolour`).
        channels[index].sample_type = crate::channel::SampleType::Float;
        let ChannelData::Float(v) = &mut channels[index].data else {
            continue;
        };
        // The flat image's lane, else its A (which `recolour` checked is there).
        let Some(target_c) = flat.channel_index(lane).or_else(|| flat.channel_index("A")) else {
            continue;
        };
        let total_c = now.channel_index(lane);
        for (p, range) in deep.offsets().windows(2).enumerate() {
            let (x, y) = (
                w.x_min + (p % w.width()) as i32,
                w.y_min + (p / w.width()) as i32,
            );
            let (Some(target), Some(total)) = (
                flat.get(x, y, target_c),
                total_c.and_then(|c| now.get(x, y, c)),
            ) else {
                continue;
            };
            let (target, total) = (f64::from(target).clamp(0.0, 1.0), f64::from(total));
            if target == total {
                continue;
            }
            if total <= 0.0 || total >= 1.0 {
                missed[p] = true;
                continue;
            }
            let samples = &mut v[range[0]..range[1]];
            if target >= 1.0 {
                // k = ∞: every sample with alpha becomes opaque.
                samples
                    .iter_mut()
                    .filter(|a| **a > 0.0)
                    .for_each(|a| *a = 1.0);
                continue;
            }
            let k = (-target).ln_1p() / (-total).ln_1p();
            for a in samples {
                *a = (-(k * (-f64::from(*a)).ln_1p()).exp_m1()).clamp(0.0, 1.0) as f32;
            }
        }
    }
    let (img, _) =
        DeepImage::from_offsets(w, deep.offsets().to_vec(), channels, ValuePolicy::Reject)?;
    Ok((img, missed.iter().filter(|&&b| b).count()))
}
