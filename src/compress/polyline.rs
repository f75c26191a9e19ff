//! The exact accumulated functions of one tidy pixel as a polyline in depth: per alpha lane the
//! accumulated alpha `A(z)`, per colour channel the accumulated premultiplied colour `C(z)`.
//! Points are steps (two vertices at one depth) and linear pieces are exact; an exponential
//! piece, `A = A0 + T(1 - e^{-σx})`, is densified until every chord is within a proven bound.

/// How one lane's share of a rise grows across it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Shape {
    /// All at the front (points, and opaque exponential media).
    Step,
    /// Straight across (the linear model, and alpha-0 exponential media).
    Linear,
    /// `(1 - e^{-u x}) / (1 - e^{-u})` of the whole at fraction `x` (exponential media of
    /// optical depth `u`).
    Exp(f64),
}

impl Shape {
    /// The fraction of the rise reached at fraction `x` of the span (`0 < x <= 1`).
    fn at(self, x: f64) -> f64 {
        match self {
            Shape::Step => 1.0,
            Shape::Linear => x,
            Shape::Exp(u) => (-u * x).exp_m1() / (-u).exp_m1(),
        }
    }

    /// `max |s''|` on `[x, 1]`: `u² e^{-u x} / (1 - e^{-u})` for exponential rises.
    fn curvature(self, x: f64) -> f64 {
        match self {
            Shape::Exp(u) => u * u * (-u * x).exp() / -(-u).exp_m1(),
            _ => 0.0,
        }
    }
}

/// The rises of one pixel, front to back: one per group of coincident points or span of open
/// volumes, with what it adds to every channel (already attenuated by what is in front).
#[derive(Default, Debug)]
pub(crate) struct Rises {
    pub z: Vec<f64>,
    pub zback: Vec<f64>,
    /// `lanes` shapes per rise.
    pub shape: Vec<Shape>,
    /// `channels` absolute increments per rise: alpha lanes, then colours.
    pub amount: Vec<f64>,
    /// Absolute visible alpha (lane 0) of the member the ids come from, and its ids.
    pub weight: Vec<f64>,
    pub ids: Vec<u32>,
}

impl Rises {
    pub fn clear(&mut self) {
        self.z.clear();
        self.zback.clear();
        self.shape.clear();
        self.amount.clear();
        self.weight.clear();
        self.ids.clear();
    }

    pub fn len(&self) -> usize {
        self.z.len()
    }
}

/// The accumulated polyline: `channels` values per vertex; the rise each vertex ends (for ids).
#[derive(Default, Debug)]
pub(crate) struct Polyline {
    pub depth: Vec<f64>,
    pub values: Vec<f64>,
    pub rise: Vec<usize>,
    /// The largest chord error of a densified piece, over the channel's scale, at f32 depths.
    pub chord: f64,
    cur: Vec<f64>,
    base: Vec<f64>,
}

/// At most this many sub-vertices per exponential rise: the chord bound needs about
/// `sqrt(|rise| / (2ε))` of them, so this is reached only by colours far above their scale.
const MAX_SUB: usize = 1 << 14;

impl Polyline {
    fn push(&mut self, z: f64, rise: usize) {
        self.depth.push(z);
        self.values.extend_from_slice(&self.cur);
        self.rise.push(rise);
    }

    /// Builds the polyline of `rises` (`lanes` alpha lanes; `lane_of[c]` the lane of channel
    /// `c`), densifying exponential rises so that each chord is within `eps · scale[c]`
    /// wherever an f32 depth lies strictly inside it.
    pub fn build(
        &mut self,
        rises: &Rises,
        lanes: usize,
        lane_of: &[usize],
        scale: &[f64],
        eps: f64,
    ) {
        let m = lane_of.len();
        self.depth.clear();
        self.values.clear();
        self.rise.clear();
        self.chord = 0.0;
        self.cur.clear();
        self.cur.resize(m, 0.0);
        for r in 0..rises.len() {
            let (a, b) = (rises.z[r], rises.zback[r]);
            let amount = &rises.amount[r * m..(r + 1) * m];
            let shape = &rises.shape[r * lanes..(r + 1) * lanes];
            let before = r.saturating_sub(1);
            if self.depth.last() != Some(&a) {
                self.push(a, before);
            }
            if b <= a {
                for (c, d) in self.cur.iter_mut().zip(amount) {
                    *c += d;
                }
                self.push(a, r);
                continue;
            }
            // Opaque lanes step at the front; the rest rise across [a, b].
            let mut stepped = false;
            for c in 0..m {
                if shape[lane_of[c]] == Shape::Step && amount[c] != 0.0 {
                    self.cur[c] += amount[c];
                    stepped = true;
                }
            }
            if stepped {
                self.push(a, r);
            }
            self.base.clone_from(&self.cur);
            self.densify(a, b, amount, shape, lane_of, scale, eps, r);
        }
    }

    /// Sub-vertices of one rise over [a, b] at f32 depths: from fraction `x`, the next is
    /// `h = sqrt(8 ε s_c / (|d_c| max|s''|))` on, the interpolation bound `h² max|f''| / 8`.
    #[allow(clippy::too_many_arguments)]
    fn densify(
        &mut self,
        a: f64,
        b: f64,
        amount: &[f64],
        shape: &[Shape],
        lane_of: &[usize],
        scale: &[f64],
        eps: f64,
        r: usize,
    ) {
        let m = lane_of.len();
        let len = b - a;
        let curved = (0..m).any(|c| amount[c] != 0.0 && matches!(shape[lane_of[c]], Shape::Exp(_)));
        let mut x = 0.0f64;
        let mut z = a;
        let mut count = 0;
        while x < 1.0 {
            // Worst normalised curvature over the channels at x: |d_c| max|s''| / s_c.
            let mut k = 0.0f64;
            if curved {
                for c in 0..m {
                    let s = shape[lane_of[c]];
                    if s != Shape::Step {
                        k = k.max(amount[c].abs() * s.curvature(x) / scale[c]);
                    }
                }
            }
            count += 1;
            let (next_z, next_x) = if k <= 0.0 || count >= MAX_SUB {
                (b, 1.0)
            } else {
                // A hair under ε, so that the f64 arithmetic cannot lift the bound above it.
                let h = (8.0 * eps * (1.0 - 1e-9) / k).sqrt();
                let want = x + h;
                if want >= 1.0 {
                    (b, 1.0)
                } else {
                    // The f32 depth at or before the planned one, but past the last.
                    let target = a + want * len;
                    let mut zf = f64::from(target as f32);
                    if zf > target {
                        zf = f64::from(before(zf as f32));
                    }
                    if zf <= z {
                        zf = f64::from(after(z as f32));
                    }
                    if zf >= b {
                        (b, 1.0)
                    } else {
                        (zf, (zf - a) / len)
                    }
                }
            };
            // A chord with no f32 depth strictly inside it is never read between its ends.
            if f64::from(after(z as f32)) < next_z {
                let h = next_x - x;
                self.chord = self.chord.max(k * h * h / 8.0);
            }
            for c in 0..m {
                let s = shape[lane_of[c]];
                self.cur[c] = if next_x >= 1.0 || s == Shape::Step {
                    self.base[c] + if s == Shape::Step { 0.0 } else { amount[c] }
                } else {
                    self.base[c] + amount[c] * s.at(next_x)
                };
            }
            self.push(next_z, r);
            x = next_x;
            z = next_z;
        }
    }
}

/// The next f32 below `z` (finite `z`).
fn before(z: f32) -> f32 {
    -after(-z)
}

/// The next f32 above `z` (finite `z`).
fn after(z: f32) -> f32 {
    if z == 0.0 {
        return f32::from_bits(1);
    }
    let bits = z.to_bits();
    f32::from_bits(if z > 0.0 { bits + 1 } else { bits - 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn densified_exponential_rises_stay_within_the_chord_bound() {
        // One lane, one colour: an exponential rise of alpha .9 over [1, 3], colour 2.
        let u = -(-0.9f64).ln_1p();
        let rises = Rises {
            z: vec![1.0],
            zback: vec![3.0],
            shape: vec![Shape::Exp(u)],
            amount: vec![0.9, 2.0],
            weight: vec![0.9],
            ids: vec![],
        };
        let mut p = Polyline::default();
        let eps = 1e-4;
        p.build(&rises, 1, &[0, 0], &[1.0, 2.0], eps);
        assert!(p.chord <= eps);
        // Check the chords against the closed form at many points.
        for w in 0..p.depth.len() - 1 {
            let (z0, z1) = (p.depth[w], p.depth[w + 1]);
            for i in 1..16 {
                let z = z0 + (z1 - z0) * i as f64 / 16.0;
                let exact = 0.9 * (1.0 - (1.0 - 0.9f64).powf((z - 1.0) / 2.0)) / 0.9;
                let chord = p.values[2 * w]
                    + (p.values[2 * w + 2] - p.values[2 * w]) * (z - z0) / (z1 - z0);
                assert!((chord - exact).abs() <= eps + 1e-15, "{z}");
            }
        }
        assert_eq!(p.values[p.values.len() - 2], 0.9);
        assert!(p.depth.len() < 200);
    }

    #[test]
    fn points_are_steps() {
        let rises = Rises {
            z: vec![1.0, 2.0],
            zback: vec![1.0, 2.0],
            shape: vec![Shape::Step, Shape::Step],
            amount: vec![0.5, 0.25],
            weight: vec![0.5, 0.25],
            ids: vec![],
        };
        let mut p = Polyline::default();
        p.build(&rises, 1, &[0], &[1.0], 1e-3);
        assert_eq!(p.depth, vec![1.0, 1.0, 2.0, 2.0]);
        assert_eq!(p.values, vec![0.0, 0.5, 0.5, 0.75]);
    }
}
