//! One output pixel of a resize: its footprint's samples, tidy per input pixel, points and
//! volumes read under the linear model. A tidy input pixel's accumulated functions rise
//! linearly across each of its volumes (by the sample's `Δv = T·α`, `Δc = T·c` spread evenly
//! over `[Z, ZBack)`) and step at its points;
//! the weighted sum is then linear between the breakpoints of the footprint and steps at its
//! points, so each span becomes one linear volume sample, `α = ΔV / (1 - V)` and
//! `c = ΔC / (1 - V)` with `V` what has accumulated in front: exact in the model at every
//! depth, not only at the breakpoints.

/// A sample of a footprint pixel with its filter weight.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tap {
    pub z: f32,
    pub zb: f32,
    pub sample: usize,
    pub weight: f64,
}

/// The steps of every input sample: `dv[s·lanes + k]`, `dc[s·colours + k]`, and the lane each
/// colour follows.
pub(super) struct Steps<'a> {
    pub dv: &'a [f64],
    pub dc: &'a [f64],
    pub lanes: usize,
    pub colour_lanes: &'a [usize],
}

impl Steps<'_> {
    /// Adds `share` of sample `s`'s steps to the sums of alpha lanes `sv` and colours `sc`.
    fn add(&self, s: usize, share: f64, sv: &mut [f64], sc: &mut [f64]) {
        let (na, nc) = (self.lanes, self.colour_lanes.len());
        for (x, &d) in sv.iter_mut().zip(&self.dv[s * na..(s + 1) * na]) {
            *x += share * d;
        }
        for (x, &d) in sc.iter_mut().zip(&self.dc[s * nc..(s + 1) * nc]) {
            *x += share * d;
        }
    }
}

/// What one output sample holds: its depths, alpha per lane, colour per channel and the
/// input sample whose ids it takes (the one adding most to lane 0).
pub(super) struct Emitted<'s> {
    pub z: f32,
    pub zb: f32,
    pub alpha: &'s [f64],
    pub colour: &'s [f64],
    pub source: usize,
}

/// Reused room of [`walk`].
#[derive(Default)]
pub(super) struct Scratch {
    breaks: Vec<f32>,
    active: Vec<Tap>,
    v: Vec<f64>,
    sv: Vec<f64>,
    sc: Vec<f64>,
    alpha: Vec<f64>,
    colour: Vec<f64>,
}

/// Walks the taps of one output pixel (sorted by `z`, then sample) front to back, calling
/// `emit` for every span a volume covers and every depth that holds points.
pub(super) fn walk(taps: &[Tap], steps: &Steps, s: &mut Scratch, mut emit: impl FnMut(&Emitted)) {
    let (na, nc) = (steps.lanes, steps.colour_lanes.len());
    let Scratch {
        breaks,
        active,
        v,
        sv,
        sc,
        alpha,
        colour,
    } = s;
    breaks.clear();
    breaks.extend(taps.iter().flat_map(|t| [t.z, t.zb]));
    breaks.sort_by(f32::total_cmp);
    breaks.dedup();
    v.clear();
    v.resize(na, 0.0);
    active.clear();
    let mut next = 0;
    for j in 0..breaks.len() {
        let b = breaks[j];
        sv.clear();
        sv.resize(na, 0.0);
        sc.clear();
        sc.resize(nc, 0.0);
        if j > 0 {
            let a = breaks[j - 1];
            // The volumes open across (a, b): started at or before a, ending at or after b.
            active.retain(|t| t.zb > a);
            if !active.is_empty() {
                let width = f64::from(b) - f64::from(a);
                let (mut source, mut best) = (active[0].sample, f64::NEG_INFINITY);
                for t in active.iter() {
                    let share = t.weight * width / (f64::from(t.zb) - f64::from(t.z));
                    steps.add(t.sample, share, sv, sc);
                    if share * steps.dv[t.sample * na] > best {
                        (source, best) = (t.sample, share * steps.dv[t.sample * na]);
                    }
                }
                rebuild(v, sv, sc, steps.colour_lanes, alpha, colour);
                emit(&Emitted {
                    z: a,
                    zb: b,
                    alpha,
                    colour,
                    source,
                });
                sv.iter_mut().for_each(|x| *x = 0.0);
                sc.iter_mut().for_each(|x| *x = 0.0);
            }
        }
        // Samples starting at b: points add their steps here; volumes open.
        let (mut points, mut source, mut best) = (false, 0, f64::NEG_INFINITY);
        while next < taps.len() && taps[next].z == b {
            let t = taps[next];
            next += 1;
            if t.zb > t.z {
                active.push(t);
                continue;
            }
            points = true;
            steps.add(t.sample, t.weight, sv, sc);
            if t.weight * steps.dv[t.sample * na] > best {
                (source, best) = (t.sample, t.weight * steps.dv[t.sample * na]);
            }
        }
        if points {
            rebuild(v, sv, sc, steps.colour_lanes, alpha, colour);
            emit(&Emitted {
                z: b,
                zb: b,
                alpha,
                colour,
                source,
            });
        }
    }
}

/// The sample of increments `sv`, `sc` on top of the accumulated `v` (which it then joins):
/// each divided by what is left in front, `1 - v`, of its lane.
fn rebuild(
    v: &mut [f64],
    sv: &[f64],
    sc: &[f64],
    colour_lanes: &[usize],
    alpha: &mut Vec<f64>,
    colour: &mut Vec<f64>,
) {
    alpha.clear();
    colour.clear();
    colour.extend(sc.iter().zip(colour_lanes).map(|(&c, &lane)| {
        let left = 1.0 - v[lane];
        if left > 0.0 {
            c / left
        } else {
            0.0
        }
    }));
    for (x, &d) in v.iter_mut().zip(sv) {
        let left = 1.0 - *x;
        alpha.push(if left > 0.0 {
            (d / left).clamp(0.0, 1.0)
        } else {
            0.0
        });
        *x += d;
    }
}
