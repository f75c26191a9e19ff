//! A fitted polyline as linear-model samples in f32, and the exact distance between two
//! polylines. Under the linear model a sample over `[Z, ZBack]` of alpha `α` and colour `c`,
//! seen through transmittance `T`, raises `A` by `T·α` and `C` by `T·c` linearly across it
//! (a point steps), so the fit's increments give `α = ΔA / T`, `c = ΔC / T`.

use super::fit::Fit;

/// Samples of one pixel: `lanes` alphas and `colours` colours per sample.
#[derive(Default, Debug)]
pub(crate) struct Samples {
    pub z: Vec<f32>,
    pub zback: Vec<f32>,
    pub alpha: Vec<f32>,
    pub colour: Vec<f32>,
    /// The input vertices each sample covers, `(first, last]`, for choosing its ids.
    pub covers: Vec<(usize, usize)>,
    /// The samples read back under the linear model, as a polyline (f64).
    pub depth: Vec<f64>,
    pub values: Vec<f64>,
    trans: Vec<f64>,
    acc: Vec<f64>,
}

impl Samples {
    /// The samples of `fit` over input depths `depth`. Each sample aims at the fit's absolute
    /// values from what the samples before it read back as (not at the fit's increments), so
    /// f32 rounding does not accumulate from sample to sample. A lane already opaque takes no
    /// more (nothing behind it is seen).
    // One channel indexes the fit, the transmittances and the sums at once.
    #[allow(clippy::needless_range_loop)]
    pub fn write(&mut self, fit: &Fit, depth: &[f64], lanes: usize, lane_of: &[usize]) {
        let m = lane_of.len();
        self.z.clear();
        self.zback.clear();
        self.alpha.clear();
        self.colour.clear();
        self.covers.clear();
        self.depth.clear();
        self.values.clear();
        self.trans.clear();
        self.trans.resize(lanes, 1.0);
        self.acc.clear();
        self.acc.resize(m - lanes, 0.0);
        for k in 1..fit.at.len() {
            let (i0, i1) = (fit.at[k - 1], fit.at[k]);
            let g0 = &fit.values[(k - 1) * m..k * m];
            let g1 = &fit.values[k * m..(k + 1) * m];
            if g0 == g1 {
                continue;
            }
            let (z0, z1) = (depth[i0] as f32, depth[i1] as f32);
            self.push_readback(f64::from(z0), lanes);
            for l in 0..lanes {
                let t = self.trans[l];
                let a = if t > 0.0 {
                    ((g1[l] - (1.0 - t)) / t).clamp(0.0, 1.0) as f32
                } else {
                    0.0
                };
                self.alpha.push(a);
            }
            for c in lanes..m {
                let t = self.trans[lane_of[c]];
                let v = if t > 0.0 {
                    ((g1[c] - self.acc[c - lanes]) / t)
                        .clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32
                } else {
                    0.0
                };
                self.colour.push(v);
                self.acc[c - lanes] += t * f64::from(v);
            }
            let first = self.alpha.len() - lanes;
            for l in 0..lanes {
                self.trans[l] *= 1.0 - f64::from(self.alpha[first + l]);
            }
            self.push_readback(f64::from(z1), lanes);
            self.z.push(z0);
            self.zback.push(z1);
            self.covers.push((i0, i1));
        }
    }

    fn push_readback(&mut self, z: f64, lanes: usize) {
        self.depth.push(z);
        self.values
            .extend(self.trans[..lanes].iter().map(|t| 1.0 - t));
        self.values.extend_from_slice(&self.acc);
    }
}

/// The value of channel `c` of a polyline at depth `d`, from below (`right` false: the left
/// limit) or at and beyond it (`right` true). Before the first vertex every channel is 0;
/// after the last, it keeps its last value.
fn value_at(depth: &[f64], values: &[f64], m: usize, c: usize, d: f64, right: bool) -> f64 {
    let n = depth.len();
    let i = if right {
        depth.partition_point(|&z| z <= d)
    } else {
        depth.partition_point(|&z| z < d)
    };
    let v = |k: usize| values[k * m + c];
    if right && i > 0 && depth[i - 1] == d {
        return v(i - 1);
    }
    if !right && i < n && depth[i] == d {
        return v(i);
    }
    if i == 0 {
        return 0.0;
    }
    if i == n {
        return v(n - 1);
    }
    let (z0, z1) = (depth[i - 1], depth[i]);
    v(i - 1) + (v(i) - v(i - 1)) * ((d - z0) / (z1 - z0))
}

/// `max |p - q| / scale[c]` over every channel: two piecewise-linear functions differ most at
/// a vertex of one of them, so both one-sided limits at every vertex of either are enough.
pub(crate) fn max_gap(p: (&[f64], &[f64]), q: (&[f64], &[f64]), scale: &[f64]) -> f64 {
    let m = scale.len();
    let mut worst = 0.0f64;
    for &d in p.0.iter().chain(q.0) {
        for right in [false, true] {
            for (c, s) in scale.iter().enumerate() {
                let a = value_at(p.0, p.1, m, c, d, right);
                let b = value_at(q.0, q.1, m, c, d, right);
                worst = worst.max((a - b).abs() / s);
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sided_limits_of_a_step() {
        let depth = [1.0, 1.0, 3.0];
        let values = [0.0, 0.5, 0.7];
        assert_eq!(value_at(&depth, &values, 1, 0, 1.0, false), 0.0);
        assert_eq!(value_at(&depth, &values, 1, 0, 1.0, true), 0.5);
        assert!((value_at(&depth, &values, 1, 0, 2.0, true) - 0.6).abs() < 1e-15);
        assert_eq!(value_at(&depth, &values, 1, 0, 0.5, true), 0.0);
        assert_eq!(value_at(&depth, &values, 1, 0, 9.0, false), 0.7);
    }

    #[test]
    fn the_gap_peaks_at_a_vertex() {
        let p = ([0.0, 2.0].as_slice(), [0.0, 1.0].as_slice());
        let q = ([0.0, 1.0, 2.0].as_slice(), [0.0, 0.6, 1.0].as_slice());
        assert!((max_gap(p, q, &[1.0]) - 0.1).abs() < 1e-15);
    }
}
