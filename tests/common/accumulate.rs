//! Independent evaluation of a deep pixel's accumulated functions at any depth, in f64, for
//! checking compression on dense depth grids: the input under the exponential model with
//! OpenEXR's log merge of coincident points (slab by slab in closed form, `e^{-σx}`), and an
//! output of sorted, non-overlapping linear-model samples.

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
            // Points at `at`.
            let pts: Vec<&Sample> = p
                .samples
                .iter()
                .filter(|s| s.z == at && s.zb == at)
                .collect();
            if !pts.is_empty() {
                let alphas: Vec<f64> = pts.iter().map(|s| s.alpha[l]).collect();
                let (a, w) = log_merge(&alphas);
                for &k in &chans {
                    c[k] += t * pts
                        .iter()
                        .zip(&w)
                        .map(|(s, w)| w * s.colour[k])
                        .sum::<f64>();
                }
                t *= 1.0 - a;
            }
            // Opaque volumes starting at `at`: a step at their front.
            let opaque: Vec<&Sample> = p
                .samples
                .iter()
                .filter(|s| s.z == at && s.zb > at && s.alpha[l] >= 1.0)
                .collect();
            if !opaque.is_empty() {
                for &k in &chans {
                    c[k] +=
                        t * opaque.iter().map(|s| s.colour[k]).sum::<f64>() / opaque.len() as f64;
                }
                t = 0.0;
            }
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
    let ds = grid(input, output, per_gap);
    let m = input.lanes + input.lane_of.len();
    let mut refs = Vec::with_capacity(ds.len() * 2);
    let mut scale = vec![1.0f64; m];
    for &d in &ds {
        for right in [false, true] {
            let r = input_at(input, d, right);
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
