//! Summation of a pixel's contributions: plain f64 where its rounding cannot matter to an f32
//! result, compensated (Neumaier) where a pixel is long enough to need it.
//!
//! Plain recursive summation of n terms errs by at most `(n-1)·2⁻⁵³·Σ|x|`. Up to
//! `PLAIN_MAX` (4096) terms that is below `2⁻⁴¹·Σ|x|`, 2¹⁷ times below the half-ulp of an f32
//! result (`2⁻²⁵` relative), and of the same order as the rounding of the terms themselves
//! (each is a product of up to n transmittance factors). Compensation keeps f64 accuracy whatever n, for a
//! few extra additions per term: the f64 results (`composite_pixel_f64`) always use it.

/// The largest number of samples a pixel of an f32 result is summed for without compensation.
pub(crate) const PLAIN_MAX: usize = 4096;

/// A running sum: [`Sum`] (compensated) or [`Plain`].
pub trait Accumulate: Copy + Default {
    /// Adds `x`.
    fn add(&mut self, x: f64);
    /// The sum.
    fn value(&self) -> f64;
}

/// A plain f64 running sum.
#[derive(Clone, Copy, Debug, Default)]
pub struct Plain(pub f64);

impl Accumulate for Plain {
    #[inline]
    fn add(&mut self, x: f64) {
        self.0 += x;
    }

    #[inline]
    fn value(&self) -> f64 {
        self.0
    }
}

/// A running sum with its rounding error carried alongside (Neumaier's compensated sum).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sum {
    sum: f64,
    carry: f64,
}

impl Sum {
    /// Adds `x`, carrying the exact rounding error of the addition. Neumaier takes it as
    /// `(big - t) + small` after comparing magnitudes; Knuth's TwoSum gives the same value
    /// (the exact error, +0 when the addition is exact, NaN once the sum overflows) without
    /// the comparison, so no branch depends on the data.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        let x_part = t - self.sum;
        let sum_part = t - x_part;
        self.carry += (self.sum - sum_part) + (x - x_part);
        self.sum = t;
    }

    /// The sum.
    #[inline]
    pub fn value(&self) -> f64 {
        self.sum + self.carry
    }
}

impl Accumulate for Sum {
    #[inline]
    fn add(&mut self, x: f64) {
        Sum::add(self, x);
    }

    #[inline]
    fn value(&self) -> f64 {
        Sum::value(self)
    }
}

#[cfg(test)]
mod tests {
    use super::Sum;

    /// Neumaier's running sum, as this module first computed it: (sum, carry).
    fn neumaier(s: &mut (f64, f64), x: f64) {
        let t = s.0 + x;
        let (big, small) = if s.0.abs() >= x.abs() {
            (s.0, x)
        } else {
            (x, s.0)
        };
        s.1 += (big - t) + small;
        s.0 = t;
    }

    #[test]
    fn sums_are_neumaiers_bit_for_bit() {
        // Runs of terms of every magnitude and sign, with zeros of both signs, subnormals,
        // exact cancellations (a term and its negation) and overflow; every partial sum must
        // read the same.
        let mut next = crate::test_rng::uniform(7);
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            5e-324,
            1e300,
            f64::MAX,
            f64::MIN,
        ];
        for run in 0..3000 {
            let (mut ours, mut theirs) = (Sum::default(), (0.0, 0.0));
            let mut terms: Vec<f64> = Vec::new();
            for _ in 0..1 + run % 40 {
                let pick = next();
                let x = if pick < 0.15 {
                    special[(next() * special.len() as f32) as usize]
                } else if pick < 0.3 && !terms.is_empty() {
                    -terms[(next() * terms.len() as f32) as usize]
                } else {
                    let e = (next() * 120.0) as i32 - 60;
                    (f64::from(next()) - 0.3) * 2f64.powi(e)
                };
                terms.push(x);
                ours.add(x);
                neumaier(&mut theirs, x);
                let want = theirs.0 + theirs.1;
                assert!(
                    ours.value().to_bits() == want.to_bits()
                        || (ours.value().is_nan() && want.is_nan()),
                    "{terms:?}: {:e}, Neumaier {want:e}",
                    ours.value()
                );
            }
        }
    }

    #[test]
    fn small_terms_survive_a_large_one() {
        let mut s = Sum::default();
        s.add(1.0);
        for _ in 0..1000 {
            s.add(1e-17);
        }
        assert_eq!(s.value(), 1.0 + 1e-14);
    }
}
