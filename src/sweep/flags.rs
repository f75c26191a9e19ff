//! Which pixels of an image are already separate layers in front-to-back order: depths
//! strictly increasing, and every sample ending at or before the next one begins. Such a
//! pixel needs no sort and no grouping: the engine would walk its samples one at a time,
//! whole. Known once, when an image is made, so operations choose a path per pixel from a bit.

/// One bit per pixel, row-major over the image's window.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Layered {
    bits: Vec<u64>,
}

impl Layered {
    /// The flags of an image with cumulative `offsets` (one per pixel plus the total) and
    /// depths `z` (and `zback`, when the image has it).
    pub fn of(offsets: &[usize], z: &[f32], zback: Option<&[f32]>) -> Layered {
        let pixels = offsets.len().saturating_sub(1);
        let mut bits = vec![0u64; pixels.div_ceil(64)];
        for (p, w) in offsets.windows(2).enumerate() {
            let (z, zb) = (&z[w[0]..w[1]], zback.map(|zb| &zb[w[0]..w[1]]));
            let layered = match zb {
                None => z.windows(2).all(|d| d[0] < d[1]),
                Some(zb) => {
                    z.iter()
                        .zip(zb)
                        .all(|(f, b)| b <= f || (f.is_finite() && b.is_finite()))
                        && z.windows(2).zip(zb).all(|(d, b)| d[0] < d[1] && *b <= d[1])
                }
            };
            if layered {
                bits[p / 64] |= 1 << (p % 64);
            }
        }
        Layered { bits }
    }

    /// True when pixel `p` (row-major index) is layered.
    #[inline]
    pub fn at(&self, p: usize) -> bool {
        self.bits[p / 64] >> (p % 64) & 1 == 1
    }
}

#[cfg(test)]
mod tests {
    use super::Layered;

    #[test]
    fn sorted_distinct_separate_samples_are_layered() {
        // Pixels: empty, one point, sorted points, equal depths, unsorted.
        let offsets = [0, 0, 1, 3, 5, 7];
        let z = [1.0, 1.0, 2.0, 3.0, 3.0, 5.0, 4.0];
        let f = Layered::of(&offsets, &z, None);
        let got: Vec<bool> = (0..5).map(|p| f.at(p)).collect();
        assert_eq!(got, [true, true, true, false, false]);
        // -0 and +0 are one depth, and a volume reaching into the next sample overlaps it.
        let f = Layered::of(&[0, 2], &[-0.0, 0.0], None);
        assert!(!f.at(0));
        let f = Layered::of(
            &[0, 2, 4],
            &[1.0, 2.0, 1.0, 2.0],
            Some(&[2.0, 3.0, 2.5, 3.0]),
        );
        assert_eq!((f.at(0), f.at(1)), (true, false));
        assert!(Layered::of(&[0, 0], &[], None).at(0));
    }
}
