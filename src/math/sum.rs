//! Summation of a pixel's contributions: plain f64 where its rounding cannot matter to an f32
//! result, compensated (Neumaier) where a pixel is long enough to need it.
//!
//! Plain recursive summation of n terms errs by at most `(n-1)·2⁻⁵³·Σ|x|`. Up to
//! [`PLAIN_MAX`] terms that is below `2⁻⁴¹·Σ|x|`, 2¹⁷ times below the half-ulp of an f32 result
//! (`2⁻²⁵` relative), and of the same order as the rounding of the terms themselves (each is a
//! product of up to n transmittance factors). Compensation keeps f64 accuracy whatever n, for a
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

/// A running sum with its rounding error carried alongside.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sum {
    sum: f64,
    carry: f64,
}

impl Sum {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        // The larger operand first; chosen by a select, not a branch the data would mislead.
        let (big, small) = if self.sum.abs() >= x.abs() {
            (self.sum, x)
        } else {
            (x, self.sum)
        };
        self.carry += (big - t) + small;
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
