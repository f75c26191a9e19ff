//! Which pixels of an image are already separate layers in front-to-back order: depths
//! strictly increasing, and every sample ending at or before the next one begins. Such a
//! pixel needs no sort and no grouping: the engine would walk its samples one at a time,
//! whole. Known once, when an image is made, so operations choose a path per pixel from a bit;
//! with them, which pixels hold samples at all, so that a row's columns are classed 64 at a
//! time.

/// Two bits per pixel, row-major over the image's window: layered, and holding samples.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Layered {
    bits: Vec<u64>,
    occupied: Vec<u64>,
}

impl Layered {
    /// The flags of an image with cumulative `offsets` (one per pixel plus the total) and
    /// depths `z` (and `zback`, when the image has it), found in parallel, 64 pixels a word.
    pub fn of(offsets: &[usize], z: &[f32], zback: Option<&[f32]>) -> Layered {
        let pixels = offsets.len().saturating_sub(1);
        // Each word's pair: (layered, occupied).
        let mut words = vec![(0u64, 0u64); pixels.div_ceil(64)];
        const WORDS: usize = 256;
        crate::parallel::for_each_row(
            0,
            &mut words,
            WORDS,
            || (),
            |_, chunk, words| {
                for (k, (word, full)) in words.iter_mut().enumerate() {
                    let first = (chunk * WORDS + k) * 64;
                    let last = (first + 64).min(pixels);
                    let o = &offsets[first..=last];
                    // Pixels with samples, and those that need a look: two samples or more
                    // (one, when volumes must have finite ends); the others are layered.
                    let need = if zback.is_some() { 1 } else { 2 };
                    let mut look = 0u64;
                    for (j, w) in o.windows(2).enumerate() {
                        let n = w[1] - w[0];
                        *full |= u64::from(n > 0) << j;
                        look |= u64::from(n >= need) << j;
                    }
                    let mut not = 0u64;
                    while look != 0 {
                        let j = look.trailing_zeros() as usize;
                        look &= look - 1;
                        let samples = o[j]..o[j + 1];
                        let layered = match zback {
                            None => z[samples].windows(2).all(|d| d[0] < d[1]),
                            Some(zb) => layered_volumes(&z[samples.clone()], &zb[samples]),
                        };
                        not |= u64::from(!layered) << j;
                    }
                    let n = last - first;
                    *word = if n < 64 { (1u64 << n) - 1 } else { u64::MAX } & !not;
                }
            },
        );
        let (bits, occupied) = words.into_iter().unzip();
        Layered { bits, occupied }
    }

    /// Whether pixels `p..p + n` (`n` at most 64, all in the image) hold samples: bit `j` for
    /// pixel `p + j`.
    #[inline]
    pub fn occupied(&self, p: usize, n: usize) -> u64 {
        window(&self.occupied, p, n)
    }

    /// Pixels `p..p + n` (`n` at most 64, all in the image) as two words: which hold
    /// samples ([`Layered::occupied`]) and which are layered, bit `j` for pixel `p + j`.
    #[inline]
    pub fn words(&self, p: usize, n: usize) -> (u64, u64) {
        (self.occupied(p, n), window(&self.bits, p, n))
    }

    /// True when each of the first `pixels` pixels is layered.
    pub fn all(&self, pixels: usize) -> bool {
        let (whole, rest) = (pixels / 64, pixels % 64);
        self.bits.len() >= pixels.div_ceil(64)
            && self.bits[..whole].iter().all(|&w| w == u64::MAX)
            && (rest == 0 || self.bits[whole] & ((1u64 << rest) - 1) == (1u64 << rest) - 1)
    }

    /// True when pixel `p` (row-major index) is layered.
    #[inline]
    pub fn at(&self, p: usize) -> bool {
        self.bits[p / 64] >> (p % 64) & 1 == 1
    }
}

/// Bits `p..p + n` of `words` (`n` at most 64), bit `j` for bit `p + j`.
#[inline]
fn window(words: &[u64], p: usize, n: usize) -> u64 {
    let (w, shift) = (p / 64, p % 64);
    let mut v = words[w] >> shift;
    if shift > 0 && shift + n > 64 {
        v |= words[w + 1] << (64 - shift);
    }
    if n < 64 {
        v &= (1u64 << n) - 1;
    }
    v
}

/// True when samples with depths `z` and back depths `zb` are separate, in order, and every
/// volume among them has finite ends.
#[inline]
fn layered_volumes(z: &[f32], zb: &[f32]) -> bool {
    z.iter()
        .zip(zb)
        .all(|(f, b)| b <= f || (f.is_finite() && b.is_finite()))
        && z.windows(2).zip(zb).all(|(d, b)| d[0] < d[1] && *b <= d[1])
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
        assert_eq!(f.occupied(0, 5), 0b11110);
        assert_eq!(f.occupied(1, 3), 0b111);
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

    #[test]
    fn every_word_of_a_large_image_is_found() {
        // 70,000 pixels (several parallel chunks): pixel p holds p % 3 samples, unsorted
        // where p % 7 == 0.
        let mut offsets = vec![0];
        let mut z = Vec::new();
        for p in 0..70_000usize {
            for s in 0..p % 3 {
                z.push(if p % 7 == 0 { -(s as f32) } else { s as f32 });
            }
            offsets.push(z.len());
        }
        let f = Layered::of(&offsets, &z, None);
        for p in 0..70_000 {
            assert_eq!(f.at(p), p % 3 < 2 || p % 7 != 0, "pixel {p}");
        }
        // Occupied pixels read back at every alignment and length, across words.
        for p in (0..70_000 - 64).step_by(97) {
            for n in [1, 5, 63, 64] {
                let want = (0..n).fold(0u64, |v, j| v | u64::from((p + j) % 3 != 0) << j);
                assert_eq!(f.occupied(p, n), want, "pixels {p}..+{n}");
            }
        }
    }
}
