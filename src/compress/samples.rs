//! A fitted polyline as linear-model samples in f32. Under the linear model a sample over `[Z, ZBack]` of alpha `α` and colour `c`,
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
