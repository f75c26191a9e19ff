//! OpenDCX's per-sample subpixel masks and surface flags: the masks ([`SpMask`]), the flags
//! ([`Flags`]), the channels that hold them and a view of them in an image ([`Meta`]).
//!
//! Files hold them in FLOAT channels: `deepabuf.sp1` and `deepabuf.sp2`, the mask's bits as
//! the floats' bit patterns, and `deepmeta.flags`, the flags as the float's value (OpenDCX
//! 2.2.2; 2.2.1 called them `spmask.1`, `spmask.2` and `spmask.3`). Mask bit patterns are
//! often NaNs as floats, which the value policy would refuse or repair as colour, so the
//! reader (`crate::exr`) gives them as UINT channels of the 2.2.2 names, masks bit for bit
//! and flags as their integer, and the writer stores UINT channels of these names back as
//! FLOAT channels. In between they are ids to every operation: carried, never blended.
//! Where a pixel's samples have partial masks or flags, flatten, merge and cutouts composite
//! each subpixel (`crate::ops`, [`crate::options::Subpixel`]).

mod flags;
mod mask;

pub use flags::Flags;
pub use mask::{centre, SpMask, COUNT, SIDE};

use crate::channel::{ChannelData, SampleType};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::options::{Options, Subpixel};

/// The channel of mask bits 0–31.
pub const SP1: &str = "deepabuf.sp1";
/// The channel of mask bits 32–63.
pub const SP2: &str = "deepabuf.sp2";
/// The channel of the flags.
pub const FLAGS: &str = "deepmeta.flags";

/// The names OpenDCX 2.2.1 used, each with the 2.2.2 name it is read as.
pub const OLD_NAMES: [(&str, &str); 4] = [
    ("spmask.1", SP1),
    ("spmask.2", SP2),
    ("spmask.3", FLAGS),
    ("spmask.flags", FLAGS),
];

/// The 2.2.2 name of a mask or flags channel called `name` (either naming), if it is one.
pub fn canonical(name: &str) -> Option<&'static str> {
    [SP1, SP2, FLAGS]
        .into_iter()
        .find(|n| *n == name)
        .or_else(|| OLD_NAMES.iter().find(|(o, _)| *o == name).map(|(_, n)| *n))
}

/// True for the three channels of this module (2.2.2 names): ids to the engine, but never
/// ids of a flat result.
pub fn is_meta_channel(name: &str) -> bool {
    name == SP1 || name == SP2 || name == FLAGS
}

/// The masks and flags of an image's samples, where it has them.
#[derive(Clone, Copy, Debug)]
pub struct Meta<'a> {
    sp1: Option<&'a [u32]>,
    sp2: Option<&'a [u32]>,
    flags: Option<&'a [u32]>,
}

impl<'a> Meta<'a> {
    /// The masks and flags of `image`: its UINT channels of the three names (none: every
    /// sample covers its pixel, with no flags).
    pub fn of(image: &'a DeepImage) -> Meta<'a> {
        let get = |name: &str| match image.channel(name).map(|c| &c.data) {
            Some(ChannelData::Uint(v)) => Some(v.as_slice()),
            _ => None,
        };
        Meta {
            sp1: get(SP1),
            sp2: get(SP2),
            flags: get(FLAGS),
        }
    }

    /// True when the image has a mask or flags channel.
    pub fn present(&self) -> bool {
        self.sp1.is_some() || self.sp2.is_some() || self.flags.is_some()
    }

    /// The mask of sample `i` (full without mask channels; a missing half reads 0).
    #[inline]
    pub fn mask(&self, i: usize) -> SpMask {
        let half = |c: Option<&[u32]>| c.map_or(0, |v| v[i]);
        SpMask::from_halves(half(self.sp1), half(self.sp2))
    }

    /// The flags of sample `i` (none without a flags channel).
    #[inline]
    pub fn flags(&self, i: usize) -> Flags {
        Flags(self.flags.map_or(0, |v| v[i]))
    }

    /// True when every sample in `range` covers its whole pixel and has no flags: the pixel
    /// composites as it would without masks.
    pub fn plain(&self, range: std::ops::Range<usize>) -> bool {
        range
            .into_iter()
            .all(|i| self.mask(i).is_full() && self.flags(i).is_plain())
    }
}

/// The type a channel is stored as in a file: FLOAT for UINT mask and flags channels (the
/// writer in `crate::exr` stores them so).
pub(crate) fn file_type(name: &str, sample_type: SampleType) -> SampleType {
    match sample_type {
        SampleType::Uint if canonical(name).is_some() => SampleType::Float,
        t => t,
    }
}

/// True when a UINT channel of this name is written as the float values of its integers
/// (the flags), not as its bits (the masks, and every other UINT channel).
pub(crate) fn writes_values(name: &str) -> bool {
    canonical(name) == Some(FLAGS)
}

/// Refuses `image` for `operation`, which takes every sample to cover its pixel, when a
/// sample has a partial mask or flags and `options` composite them per subpixel: its result
/// would silently lose them.
pub(crate) fn refuse_masks(image: &DeepImage, options: &Options, operation: &str) -> Result<()> {
    if options.subpixel == Subpixel::Off {
        return Ok(());
    }
    let meta = Meta::of(image);
    if meta.present() && !meta.plain(0..image.total_samples()) {
        return Err(Error::unsupported(format!(
            "{operation} takes every sample to cover its whole pixel, and this image's samples \
             have subpixel masks or flags (deepabuf.sp1, deepabuf.sp2, deepmeta.flags) it would \
             lose; with subpixel compositing off (--no-subpixel, Subpixel::Off) every sample \
             is taken to cover its pixel"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_namings_map_to_the_new_names() {
        assert_eq!(canonical("spmask.1"), Some(SP1));
        assert_eq!(canonical("spmask.3"), Some(FLAGS));
        assert_eq!(canonical("spmask.flags"), Some(FLAGS));
        assert_eq!(canonical(SP2), Some(SP2));
        assert_eq!(canonical("R"), None);
        assert!(is_meta_channel(FLAGS) && !is_meta_channel("spmask.1"));
    }

    #[test]
    fn writing_types() {
        assert_eq!(file_type(FLAGS, SampleType::Uint), SampleType::Float);
        assert_eq!(file_type(SP1, SampleType::Uint), SampleType::Float);
        assert_eq!(file_type("id", SampleType::Uint), SampleType::Uint);
        assert!(writes_values(FLAGS) && !writes_values(SP2));
    }
}
