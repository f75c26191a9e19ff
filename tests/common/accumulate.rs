//! Independent evaluation of a deep pixel's accumulated functions at any depth, in f64, for
//! checking compression on dense depth grids: the input under the exponential model with
//! OpenEXR's log merge of coincident points (slab by slab in closed form, `e^{-σx}`), the input
//! under the linear model with the midpoint merge of coincident points (every sample its own
//! layer, products of straight lines integrated as polynomials), and an output of sorted,
//! non-overlapping linear-model samples.

use deepcut::DeepImage;

/// One sample: depths, alpha per lane, premultiplied colour per channel.
#[derive(Clone, Debug)]
pub struct Sample {
    pub z: f64,
    pub zb: f64,
    pub alpha: Vec<f64>,
    pub colour: Vec<f64>,
}

/// A pixel with its lanes (1: `A`; 4: `A` then `AR`, `AG`, `AB`) and each colour's lane.
#[derive(Clone, Debug)]
pub struct Pixel {
    pub samples: Vec<Sample>,
    pub lanes: usize,
    pub lane_of: Vec<usize>,
}

fn lane_of_name(name: &str) -> usize {
    match name.rsplit('.').next().unwrap_or(name) {
        "R" => 1,
        "G" => 2,
        "B" => 3,
        _ => 0,
    }
}

/// The float channels of `img` that are colours, in channel order.
pub fn colour_names(img: &DeepImage) -> Vec<String> {
    let special = ["Z", "ZBack", "A", "AR", "AG", "AB", "RA", "GA", "BA"];
    img.channels()
        .iter()
        .filter(|c| c.data.as_float().is_some() && !special.contains(&c.name.as_str()))
        .map(|c| c.name.clone())
        .collect()
}

/// Pixel (`x`, `y`) of `img`, with colours in the order of `names` (0 where absent).
pub fn pixel(img: &DeepImage, x: i32, y: i32, names: &[String]) -> Pixel {
    let r = img.samples_at(x, y);
    let f = |n: &str| img.float(n).map(|v| v[r.clone()].to_vec());
    let z = f("Z").unwrap();
    let zb = f("ZBack").unwrap_or_else(|| z.clone());
    let coloured = ["AR", "AG", "AB"]
        .map(&f)
        .into_iter()
        .collect::<Option<Vec<_>>>();
    let a = f("A");
    let lanes = if coloured.is_some() { 4 } else { 1 };
    let cols: Vec<Option<Vec<f32>>> = names.iter().map(|n| f(n)).collect();
    let samples = (0..z.len())
        .map(|i| {
            let mut alpha = Vec::new();
            match (&a, &coloured) {
                (Some(a), _) => alpha.push(f64::from(a[i])),
                (None, Some(c)) => alpha.push(c.iter().map(|v| f64::from(v[i])).sum::<f64>() / 3.0),
                _ => panic!("no alpha"),
            }
            if let Some(c) = &coloured {
                alpha.extend(c.iter().map(|v| f64::from(v[i])));
            }
            Sample {
                z: f64::from(z[i]),
                zb: f64::from(zb[i].max(z[i])),
                alpha,
                colour: cols
                    .iter()
                    .map(|c| c.as_ref().map_or(0.0, |c| f64::from(c[i])))
                    .collect(),
            }
        })
        .collect();
    let lane_of = names
        .iter()
        .map(|n| if lanes == 1 { 0 } else { lane_of_name(n) })
        .collect();
    Pixel {
        samples,
        lanes,
        lane_of,
    }
}

/// OpenEXR's merge of coincident points in one lane: (alpha, colour factor per member).
fn log_merge(alphas: &[f64]) -> (f64, Vec<f64>) {
    let opaque = alphas.iter().filter(|&&a| a >= 1.0).count();
    if opaque > 0 {
        let w = alphas
            .iter()
            .map(|&a| if a >= 1.0 { 1.0 / opaque as f64 } else { 0.0 })
            .collect();
        return (1.0, w);
    }
    let alpha = alphas.iter().fold(0.0, |acc, &a| acc + a - acc * a);
    let u: Vec<f64> = alphas.iter().map(|&a| -(-a).ln_1p()).collect();
    let total: f64 = u.iter().sum();
    let w = alphas
        .iter()
        .zip(&u)
        .map(|(&a, &u)| {
            let v = if a > 0.0 { u / a } else { 1.0 };
            if total > 0.0 {
                v * alpha / total
            } else {
                1.0
            }
        })
        .collect();
    (alpha, w)
}

/// The input's accumulated values (lanes, then colours) at `d`: everything in front of `d`,
/// and with `right` also the points at `d` (and opaque volumes starting there, which are
/// steps at their front).
pub fn input_at(p: &Pixel, d: f64, right: bool) -> Vec<f64> {
    let ncol = p.lane_of.len();
    let mut out = vec![0.0; p.lanes + ncol];
    for l in 0..p.lanes {
        let mut cuts: Vec<f64> = p
            .samples
            .iter()
            .flat_map(|s| [s.z, s.zb])
            .filter(|&z| z <= d)
            .collect();
        cuts.push(d);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut t = 1.0f64;
        let mut c = vec![0.0f64; ncol];
        let chans: Vec<usize> = (0..ncol).filter(|&k| p.lane_of[k] == l).collect();
        for (i, &at) in cuts.iter().enumerate() {
            if at == d && !right {
                break;
            }
            // Points at `at`, then opaque volumes starting there (a step at their front).
            steps_at(p, l, &chans, at, &mut t, &mut c);
            if at == d {
                break;
            }
            let next = cuts[i + 1];
            let w = next - at;
            let open: Vec<&Sample> = p
                .samples
                .iter()
                .filter(|s| s.z <= at && s.zb >= next && s.zb > s.z && s.alpha[l] < 1.0)
                .collect();
            let sigma: f64 = open
                .iter()
                .map(|s| -(-s.alpha[l]).ln_1p() / (s.zb - s.z))
                .sum();
            let g = if sigma > 0.0 {
                -(-sigma * w).exp_m1() / sigma
            } else {
                w
            };
            for &k in &chans {
                let e: f64 = open
                    .iter()
                    .map(|s| {
                        let len = s.zb - s.z;
                        if s.alpha[l] > 0.0 {
                            s.colour[k] * (-(-s.alpha[l]).ln_1p() / len) / s.alpha[l]
                        } else {
                            s.colour[k] / len
                        }
                    })
                    .sum();
                c[k] += t * e * g;
            }
            t *= (-sigma * w).exp();
        }
        out[l] = 1.0 - t;
        for &k in &chans {
            out[p.lanes + k] = c[k];
        }
    }
    out
}

/// `∫_0^w` of the polynomial `coef[0] + coef[1] u + ...`.
fn integrate(coef: &[f64], w: f64) -> f64 {
    let mut pw = w;
    let mut sum = 0.0;
    for (k, c) in coef.iter().enumerate() {
        sum += c * pw / (k + 1) as f64;
        pw *= w;
    }
    sum
}

/// `coef · (p + q u)`.
fn times_line(coef: &mut Vec<f64>, p: f64, q: f64) {
    coef.push(0.0);
    for k in (0..coef.len()).rev() {
        let lower = if k > 0 { coef[k - 1] } else { 0.0 };
        coef[k] = coef[k] * p + lower * q;
    }
}

/// Sample `s`'s own accumulated alpha in lane `l` at `d` under the linear model: `α·x` across
/// a volume, a step at a point (included at `d` when `right`).
fn own_linear(s: &Sample, l: usize, d: f64, right: bool) -> f64 {
    if s.zb > s.z {
        s.alpha[l] * ((d - s.z) / (s.zb - s.z)).clamp(0.0, 1.0)
    } else if s.z < d || (s.z == d && right) {
        s.alpha[l]
    } else {
        0.0
    }
}

/// The input's accumulated values (lanes, then colours) at `d` under the linear model: every
/// sample is its own layer, so `T(z) = Π (1 - v_i(z))` with `v_i` each sample's own straight
/// (or stepped) alpha, and each sample's colour rises at its own rate `c_i / len_i` seen
/// through every other layer. Between two boundaries each factor is a straight line in
/// `u = z - a`, so the product is a polynomial integrated exactly. A group of coincident
/// points merges by the midpoint rule: member i weighs `∫_0^1 Π_{j≠i} (1 - α_j t) dt`.
pub fn linear_input_at(p: &Pixel, d: f64, right: bool) -> Vec<f64> {
    let ncol = p.lane_of.len();
    let mut out = vec![0.0; p.lanes + ncol];
    let mut bounds: Vec<f64> = p.samples.iter().flat_map(|s| [s.z, s.zb]).collect();
    bounds.sort_by(f64::total_cmp);
    bounds.dedup();
    for l in 0..p.lanes {
        let t: f64 = p
            .samples
            .iter()
            .map(|s| 1.0 - own_linear(s, l, d, right))
            .product();
        out[l] = 1.0 - t;
        let chans: Vec<usize> = (0..ncol).filter(|&k| p.lane_of[k] == l).collect();
        for (i, si) in p.samples.iter().enumerate() {
            if si.zb <= si.z {
                if !(si.z < d || (si.z == d && right)) {
                    continue;
                }
                // Through every layer but the group's (each on the near side of z_i), and
                // through the rest of the group by the midpoint weight.
                let mut through = 1.0;
                let mut group = vec![1.0];
                for (j, sj) in p.samples.iter().enumerate() {
                    if j == i {
                        continue;
                    }
                    if sj.zb <= sj.z && sj.z == si.z {
                        times_line(&mut group, 1.0, -sj.alpha[l]);
                    } else {
                        through *= 1.0 - own_linear(sj, l, si.z, false);
                    }
                }
                let w = through * integrate(&group, 1.0);
                for &k in &chans {
                    out[p.lanes + k] += w * si.colour[k];
                }
                continue;
            }
            // A volume: integrate its emission over each span between boundaries up to d.
            let len = si.zb - si.z;
            let end = d.min(si.zb);
            let mut w = 0.0;
            for pair in bounds.windows(2) {
                let (a, b) = (pair[0].max(si.z), pair[1].min(end));
                if b <= a {
                    continue;
                }
                let mut poly = vec![1.0];
                for (j, sj) in p.samples.iter().enumerate() {
                    if j == i {
                        continue;
                    }
                    if sj.zb > sj.z && sj.z <= a && b <= sj.zb {
                        let rate = sj.alpha[l] / (sj.zb - sj.z);
                        times_line(&mut poly, 1.0 - rate * (a - sj.z), -rate);
                    } else {
                        // Constant across (a, b): points at a are behind us, at b not yet.
                        let mid = a + (b - a) / 2.0;
                        let f = 1.0 - own_linear(sj, l, mid, false);
                        for c in poly.iter_mut() {
                            *c *= f;
                        }
                    }
                }
                w += integrate(&poly, b - a);
            }
            for &k in &chans {
                out[p.lanes + k] += w * si.colour[k] / len;
            }
        }
    }
    out
}

/// The accumulated values at `d` of sorted, non-overlapping linear-model samples.
pub fn linear_at(p: &Pixel, d: f64, right: bool) -> Vec<f64> {
    let ncol = p.lane_of.len();
    let mut t = vec![1.0f64; p.lanes];
    let mut c = vec![0.0f64; ncol];
    for s in &p.samples {
        let x = if s.zb > s.z {
            ((d - s.z) / (s.zb - s.z)).clamp(0.0, 1.0)
        } else if s.z < d || (s.z == d && right) {
            1.0
        } else {
            0.0
        };
        if x <= 0.0 {
            break;
        }
        for k in 0..ncol {
            c[k] += t[p.lane_of[k]] * s.colour[k] * x;
        }
        for (t, a) in t.iter_mut().zip(&s.alpha) {
            *t *= 1.0 - a * x;
        }
        if x < 1.0 {
            break;
        }
    }
    t.iter().map(|t| 1.0 - t).chain(c).collect()
}

/// Depths to check: every sample boundary of both pixels, and `per_gap` f32 depths inside
/// each gap between consecutive ones.
pub fn grid(a: &Pixel, b: &Pixel, per_gap: usize) -> Vec<f64> {
    let mut v: Vec<f64> = a
        .samples
        .iter()
        .chain(&b.samples)
        .flat_map(|s| [s.z, s.zb])
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    let mut out = v.clone();
    for w in v.windows(2) {
        for i in 1..per_gap {
            out.push(f64::from(
                (w[0] + (w[1] - w[0]) * i as f64 / per_gap as f64) as f32,
            ));
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// The largest error of `output` (linear model) against `input` (exponential model) over the
/// grid, in compression units: absolute for alpha, over `max(1, max |C|)` for colour.
pub fn max_error(input: &Pixel, output: &Pixel, per_gap: usize) -> f64 {
    max_error_by(input, output, per_gap, input_at)
}

/// As [`max_error`], with the input read under the linear model ([`linear_input_at`]).
pub fn max_error_linear(input: &Pixel, output: &Pixel, per_gap: usize) -> f64 {
    max_error_by(input, output, per_gap, linear_input_at)
}

fn max_error_by(
    input: &Pixel,
    output: &Pixel,
    per_gap: usize,
    reference: fn(&Pixel, f64, bool) -> Vec<f64>,
) -> f64 {
    let ds = grid(input, output, per_gap);
    let m = input.lanes + input.lane_of.len();
    let mut refs = Vec::with_capacity(ds.len() * 2);
    let mut scale = vec![1.0f64; m];
    for &d in &ds {
        for right in [false, true] {
            let r = reference(input, d, right);
            for c in input.lanes..m {
                scale[c] = scale[c].max(r[c].abs());
            }
            refs.push(r);
        }
    }
    let mut worst = 0.0f64;
    for (i, &d) in ds.iter().enumerate() {
        for (j, right) in [false, true].into_iter().enumerate() {
            let got = linear_at(output, d, right);
            for c in 0..m {
                worst = worst.max((got[c] - refs[2 * i + j][c]).abs() / scale[c]);
            }
        }
    }
    worst
}

/// As [`input_at`] at every depth of `ds` (sorted), both sides, in one walk: (left, right)
/// values per depth. For dense pixels, where the point-wise form is too slow.
pub fn input_on(p: &Pixel, ds: &[f64]) -> Vec<(Vec<f64>, Vec<f64>)> {
    let ncol = p.lane_of.len();
    let m = p.lanes + ncol;
    let mut out = vec![(vec![0.0; m], vec![0.0; m]); ds.len()];
    let mut bounds: Vec<f64> = p.samples.iter().flat_map(|s| [s.z, s.zb]).collect();
    bounds.sort_by(f64::total_cmp);
    bounds.dedup();
    for l in 0..p.lanes {
        let chans: Vec<usize> = (0..ncol).filter(|&k| p.lane_of[k] == l).collect();
        let put = |o: &mut Vec<f64>, t: f64, c: &[f64]| {
            o[l] = 1.0 - t;
            for &k in &chans {
                o[p.lanes + k] = c[k];
            }
        };
        let mut t = 1.0f64;
        let mut c = vec![0.0f64; ncol];
        let mut q = 0;
        // Queries in front of everything see nothing (already zero).
        while q < ds.len() && bounds.first().is_some_and(|&b| ds[q] < b) {
            q += 1;
        }
        for (i, &at) in bounds.iter().enumerate() {
            let (t_left, c_left) = (t, c.clone());
            steps_at(p, l, &chans, at, &mut t, &mut c);
            while q < ds.len() && ds[q] == at {
                put(&mut out[q].0, t_left, &c_left);
                put(&mut out[q].1, t, &c);
                q += 1;
            }
            let Some(&next) = bounds.get(i + 1) else {
                break;
            };
            let open: Vec<&Sample> = p
                .samples
                .iter()
                .filter(|s| s.z <= at && s.zb >= next && s.zb > s.z && s.alpha[l] < 1.0)
                .collect();
            let sigma: f64 = open
                .iter()
                .map(|s| -(-s.alpha[l]).ln_1p() / (s.zb - s.z))
                .sum();
            let e: Vec<f64> = (0..ncol)
                .map(|k| {
                    open.iter()
                        .map(|s| {
                            let len = s.zb - s.z;
                            if s.alpha[l] > 0.0 {
                                s.colour[k] * (-(-s.alpha[l]).ln_1p() / len) / s.alpha[l]
                            } else {
                                s.colour[k] / len
                            }
                        })
                        .sum()
                })
                .collect();
            let slab = |w: f64, t: f64, c: &[f64]| {
                let g = if sigma > 0.0 {
                    -(-sigma * w).exp_m1() / sigma
                } else {
                    w
                };
                let mut c = c.to_vec();
                for &k in &chans {
                    c[k] += t * e[k] * g;
                }
                (t * (-sigma * w).exp(), c)
            };
            while q < ds.len() && ds[q] < next {
                let (tq, cq) = slab(ds[q] - at, t, &c);
                put(&mut out[q].0, tq, &cq);
                put(&mut out[q].1, tq, &cq);
                q += 1;
            }
            let (tn, cn) = slab(next - at, t, &c);
            t = tn;
            c = cn;
        }
        while q < ds.len() {
            put(&mut out[q].0, t, &c);
            put(&mut out[q].1, t, &c);
            q += 1;
        }
    }
    out
}

/// As [`max_error`], with the input evaluated by [`input_on`].
pub fn max_error_fast(input: &Pixel, output: &Pixel, per_gap: usize) -> f64 {
    let ds = grid(input, output, per_gap);
    let m = input.lanes + input.lane_of.len();
    let refs = input_on(input, &ds);
    let mut scale = vec![1.0f64; m];
    for (a, b) in &refs {
        for c in input.lanes..m {
            scale[c] = scale[c].max(a[c].abs()).max(b[c].abs());
        }
    }
    let mut worst = 0.0f64;
    for (i, &d) in ds.iter().enumerate() {
        for (right, r) in [(false, &refs[i].0), (true, &refs[i].1)] {
            let got = linear_at(output, d, right);
            for c in 0..m {
                worst = worst.max((got[c] - r[c]).abs() / scale[c]);
            }
        }
    }
    worst
}

/// What happens exactly at depth `at` in lane `l`: the coincident points there (log merge),
/// then the opaque exponential volumes starting there (a step at their front, colours
/// averaged); updates the transmittance `t` and the colours `c` of channels `chans`.
fn steps_at(p: &Pixel, l: usize, chans: &[usize], at: f64, t: &mut f64, c: &mut [f64]) {
    let pts: Vec<&Sample> = p
        .samples
        .iter()
        .filter(|s| s.z == at && s.zb == at)
        .collect();
    if !pts.is_empty() {
        let alphas: Vec<f64> = pts.iter().map(|s| s.alpha[l]).collect();
        let (a, w) = log_merge(&alphas);
        for &k in chans {
            c[k] += *t
                * pts
                    .iter()
                    .zip(&w)
                    .map(|(s, w)| w * s.colour[k])
                    .sum::<f64>();
        }
        *t *= 1.0 - a;
    }
    let opaque: Vec<&Sample> = p
        .samples
        .iter()
        .filter(|s| s.z == at && s.zb > at && s.alpha[l] >= 1.0)
        .collect();
    if !opaque.is_empty() {
        for &k in chans {
            c[k] += *t * opaque.iter().map(|s| s.colour[k]).sum::<f64>() / opaque.len() as f64;
        }
        *t = 0.0;
    }
}
