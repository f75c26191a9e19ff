//! The 8×8 subpixel coverage mask of a sample (OpenDCX's `SpMask8`, facts from
//! `DcxSpMask.h`): bit `sy·8 + sx` is subpixel column `sx`, row `sy` counted from the pixel's
//! bottom (Y up, whatever OpenEXR's rows do), and a mask of no bits or of every bit covers
//! the whole pixel, so a sample written without a mask covers its pixel.

/// Subpixels per row and per column of a mask.
pub const SIDE: usize = 8;

/// Subpixels of a pixel.
pub const COUNT: usize = SIDE * SIDE;

/// Which of a pixel's 64 subpixels a sample covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SpMask(pub u64);

impl SpMask {
    /// Every subpixel: what OpenDCX writes for full coverage.
    pub const FULL: SpMask = SpMask(u64::MAX);

    /// The mask stored in the two channels: `sp1` holds bits 0–31, `sp2` bits 32–63 (the
    /// order `SpMask8::fromFloat` reads the two floats' bit patterns in).
    pub fn from_halves(sp1: u32, sp2: u32) -> SpMask {
        SpMask(u64::from(sp1) | (u64::from(sp2) << 32))
    }

    /// The values of the two channels (see [`SpMask::from_halves`]).
    pub fn halves(self) -> (u32, u32) {
        (self.0 as u32, (self.0 >> 32) as u32)
    }

    /// The mask of subpixel (`sx`, `sy`), `sy` counted from the bottom.
    pub fn subpixel(sx: usize, sy: usize) -> SpMask {
        debug_assert!(sx < SIDE && sy < SIDE);
        SpMask(1u64 << (sy * SIDE + sx))
    }

    /// True when the sample covers the whole pixel: no bits (no mask) or every bit.
    pub fn is_full(self) -> bool {
        self.0 == 0 || self.0 == u64::MAX
    }

    /// The subpixels covered, as bits: every bit for a full mask (also the empty one).
    pub fn coverage(self) -> u64 {
        if self.0 == 0 {
            u64::MAX
        } else {
            self.0
        }
    }

    /// True when subpixel bit `s` (0..64) is covered.
    pub fn covers(self, s: usize) -> bool {
        self.coverage() >> s & 1 == 1
    }

    /// How many subpixels are covered (64 for a full mask).
    pub fn count(self) -> u32 {
        self.coverage().count_ones()
    }
}

/// The centre of subpixel bit `s` as an offset from the pixel's centre, in pixels, in
/// OpenEXR's frame (x right, y down): `sy` counts up from the bottom, so its row is
/// `7 - sy` from the top.
pub fn centre(s: usize) -> (f64, f64) {
    let (sx, sy) = (s % SIDE, s / SIDE);
    let at = |k: usize| (k as f64 + 0.5) / SIDE as f64 - 0.5;
    (at(sx), at(SIDE - 1 - sy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_and_bits_follow_opendcx() {
        let m = SpMask::from_halves(0x0000_00ff, 0x8000_0000);
        assert_eq!(m.0, 0x8000_0000_0000_00ff);
        assert_eq!(m.halves(), (0xff, 0x8000_0000));
        // Row 0 (the bottom) is bits 0..8; bit 63 is the top right.
        assert!(m.covers(SpMask::subpixel(7, 0).0.trailing_zeros() as usize));
        assert!(m.covers(63));
        assert!(!m.covers(8));
        assert_eq!(m.count(), 9);
        assert_eq!(SpMask::subpixel(3, 2).0, 1 << 19);
    }

    #[test]
    fn no_bits_and_every_bit_cover_the_pixel() {
        for m in [SpMask(0), SpMask::FULL] {
            assert!(m.is_full());
            assert_eq!(m.count(), 64);
            assert!((0..64).all(|s| m.covers(s)));
        }
        assert!(!SpMask(1).is_full());
    }

    #[test]
    fn centres_are_y_up() {
        assert_eq!(centre(0), (-0.4375, 0.4375));
        assert_eq!(centre(63), (0.4375, -0.4375));
        assert_eq!(centre(7), (0.4375, 0.4375));
    }
}
