//! Depth slices: what of an image lies in `[near, far)`. A point sample is kept when
//! `near <= Z < far` (a point at `far` belongs to the next slice); a volume `[Z, ZBack)` is cut
//! at `near` and `far` under the volume model and the piece inside kept, with the alpha of
//! that piece relative to what of the sample lies in front of it and its colour scaled with
//! its alpha (the splits the merge engine makes, [`crate::math::split`]), so the slices of a
//! partition of depth composite back to the image. A sample flagged a hard surface (OpenDCX's
//! `LINEAR_INTERP`) is cut under the linear model; masks and flags are kept as they are.

use super::pieces::Pieces;
use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::options::Options;
use crate::validate::ValuePolicy;

/// The samples of `image` in `[near, far)` (see the module docs), under its volume model.
pub fn slice(image: &DeepImage, near: f32, far: f32, options: &Options) -> Result<DeepImage> {
    if near.is_nan() || far.is_nan() || near >= far {
        return Err(Error::invalid_argument(format!(
            "a slice needs near < far (got [{near}, {far}))"
        )));
    }
    let pieces = Pieces::new(image, image.model_under(options), options);
    let mut offsets = crate::alloc::with_capacity(image.offsets().len())?;
    offsets.push(0usize);
    let mut out: Vec<Channel> = image.channels().iter().map(Channel::empty_like).collect();
    let mut kept = 0usize;
    for w in image.offsets().windows(2) {
        for s in w[0]..w[1] {
            let (front, back) = pieces.depths(s);
            if back <= front {
                if near <= front && front < far {
                    pieces.copy(&mut out, s);
                    kept += 1;
                }
                continue;
            }
            let (lo, hi) = (front.max(near), back.min(far));
            if lo >= hi {
                continue;
            }
            pieces.cut(&mut out, s, lo, hi);
            kept += 1;
        }
        offsets.push(kept);
    }
    let (img, _) = DeepImage::from_offsets(image.window(), offsets, out, ValuePolicy::Reject)?;
    Ok(img.with_volume_model(image.volume_model()))
}
