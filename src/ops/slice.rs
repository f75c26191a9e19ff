//! Depth slices: what of an image lies in `[near, far)`. A point sample is kept when
//! `near <= Z < far` (a point at `far` belongs to the next slice); a volume `[Z, ZBack)` is cut
//! at `near` and `far` under the volume model and the piece inside kept, with the alpha of
//! that piece relative to what of the sample lies in front of it and its colour scaled with
//! its alpha (the splits the merge engine makes, [`crate::math::split`]), so the slices of a
//! partition of depth composite back to the image. A sample flagged a hard surface (OpenDCX's
//! `LINEAR_INTERP`) is cut under the linear model; masks and flags are kept as they are.

use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::math::split::{colour_scale, piece_alpha};
use crate::options::{Model, Options};
use crate::validate::ValuePolicy;

/// The samples of `image` in `[near, far)` (see the module docs), under its volume model.
pub fn slice(image: &DeepImage, near: f32, far: f32, options: &Options) -> Result<DeepImage> {
    if near.is_nan() || far.is_nan() || near >= far {
        return Err(Error::invalid_argument(format!(
            "a slice needs near < far (got [{near}, {far}))"
        )));
    }
    let l = image.layout();
    let floats = |i: usize| match &image.channels()[i].data {
        ChannelData::Float(v) => v.as_slice(),
        ChannelData::Uint(_) => &[],
    };
    let z = floats(l.z);
    let zb = l.zback.map(floats);
    // Each channel's alpha lane (0: A, 1..3: AR, AG, AB) and the lanes' alpha channels.
    let lane_of: Vec<Option<usize>> = (0..image.channels().len())
        .map(|i| {
            if Some(i) == l.alpha {
                Some(0)
            } else if let Some(k) = l
                .coloured_alpha
                .and_then(|c| c.iter().position(|&j| j == i))
            {
                Some(k + 1)
            } else if l.colours.contains(&i) {
                let lane = crate::channel::colour_lane(&image.channels()[i].name);
                Some(if l.coloured_alpha.is_some() { lane } else { 0 })
            } else {
                None
            }
        })
        .collect();
    let lane_alpha = |lane: usize, s: usize| -> f64 {
        let at = |i: usize| f64::from(floats(i)[s]);
        match (lane, l.alpha, l.coloured_alpha) {
            (0, Some(a), _) => at(a),
            (0, None, Some(c)) => (at(c[0]) + at(c[1]) + at(c[2])) / 3.0,
            (k, _, Some(c)) if k > 0 => at(c[k - 1]),
            (_, Some(a), None) => at(a),
            _ => 0.0,
        }
    };
    let model: Model = image.model_under(options);
    // A hard-surface sample (OpenDCX's flag) is cut under the linear model.
    let meta = crate::subpixel::Meta::of(image);
    let per_sample = options.subpixel != crate::options::Subpixel::Off;
    let (near64, far64) = (f64::from(near), f64::from(far));
    let mut offsets = crate::alloc::with_capacity(image.offsets().len())?;
    offsets.push(0usize);
    let mut out: Vec<Channel> = image.channels().iter().map(Channel::empty_like).collect();
    let mut kept = 0usize;
    for w in image.offsets().windows(2) {
        for s in w[0]..w[1] {
            let front = z[s];
            let back = zb.map_or(front, |b| b[s]);
            if back <= front {
                if near <= front && front < far {
                    copy(image, &mut out, s);
                    kept += 1;
                }
                continue;
            }
            let (lo, hi) = (front.max(near), back.min(far));
            if lo >= hi {
                continue;
            }
            copy(image, &mut out, s);
            kept += 1;
            if lo == front && hi == back {
                continue;
            }
            // The piece [lo, hi) of [front, back): its alphas and its colours' scale.
            let len = f64::from(back) - f64::from(front);
            let offset = f64::from(lo) - f64::from(front);
            let width = f64::from(hi) - f64::from(lo);
            debug_assert!(near64 <= f64::from(lo) && f64::from(hi) <= far64);
            for (i, c) in out.iter_mut().enumerate() {
                let ChannelData::Float(v) = &mut c.data else {
                    continue;
                };
                let last = v.last_mut().expect("copied above");
                if i == l.z {
                    *last = lo;
                } else if Some(i) == l.zback {
                    *last = hi;
                } else if let Some(lane) = lane_of[i] {
                    let a = lane_alpha(lane, s);
                    let model = match per_sample && meta.flags(s).linear() {
                        true => Model::Linear,
                        false => model,
                    };
                    let piece = piece_alpha(model, a, len, offset, width);
                    let is_alpha =
                        Some(i) == l.alpha || l.coloured_alpha.is_some_and(|c| c.contains(&i));
                    *last = if is_alpha {
                        piece as f32
                    } else {
                        (f64::from(*last) * colour_scale(a, piece, len, width)) as f32
                    };
                }
            }
        }
        offsets.push(kept);
    }
    let (img, _) = DeepImage::from_offsets(image.window(), offsets, out, ValuePolicy::Reject)?;
    Ok(img.with_volume_model(image.volume_model()))
}

/// Appends sample `s` of `image` to `out`, every channel.
fn copy(image: &DeepImage, out: &mut [Channel], s: usize) {
    for (o, c) in out.iter_mut().zip(image.channels()) {
        match (&mut o.data, &c.data) {
            (ChannelData::Float(a), ChannelData::Float(b)) => a.push(b[s]),
            (ChannelData::Uint(a), ChannelData::Uint(b)) => a.push(b[s]),
            _ => unreachable!("same channels"),
        }
    }
}
