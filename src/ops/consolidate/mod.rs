//! Consolidation: runs of near-coincident point samples become one point sample, their exact
//! composite (over in depth order, coincident groups by the coincidence policy).

mod fast;

use super::rebuild::{rebuild, Pixel, Rule, Sink};
use crate::channel::LANES;
use crate::engine::{Route, Samples};
use crate::error::{Error, Result};
use crate::image::{DeepImage, Layout};
use crate::math::coincident;
use crate::options::{Coincidence, Options};
use crate::reduction::Reduction;
use std::ops::Range;

pub(super) struct Consolidate<'a> {
    pub samples: Samples<'a>,
    image: &'a DeepImage,
    layout: &'a Layout,
    ids: Vec<&'a [u32]>,
    channels: usize,
    policy: Coincidence,
    pub depth_tolerance: f64,
    pub alpha_tolerance: f64,
    /// Layered pixels by the fast path ([`Route::Auto`]) or all by the general rule (the
    /// reference).
    route: Route,
}

/// What a group of coincident points (or a run of groups) adds, relative to the transmittance
/// in front of it.
#[derive(Clone, Default)]
pub(super) struct Piece {
    pub alpha: [f64; LANES],
    pub trans: [f64; LANES],
    pub colour: Vec<f64>,
    /// The member seen most (lane 0) and how much of it is seen.
    pub best: usize,
    pub seen: f64,
    pub members: usize,
}

impl Piece {
    pub fn clear(&mut self, colours: usize) {
        self.alpha = [0.0; LANES];
        self.trans = [1.0; LANES];
        self.colour.clear();
        self.colour.resize(colours, 0.0);
        self.seen = -1.0;
        self.members = 0;
    }
}

#[derive(Default)]
pub(super) struct ConsolidateScratch {
    points: Vec<usize>,
    volumes: Vec<(f32, f32)>,
    alphas: Vec<f64>,
    weights: Vec<f64>,
    coincident: coincident::Scratch,
    group: Piece,
    pub run: Piece,
    /// Per colour channel, Σ|c| over the pixel: what a change of a run's alpha can reach.
    pub reach: Vec<f64>,
    pub error_alpha: [f64; LANES],
    pub error_colour: Vec<f64>,
    floats: Vec<f32>,
    uints: Vec<u32>,
    /// The fast path's alphas, when a lane is a mean of others.
    lanes: Vec<f64>,
}

impl Consolidate<'_> {
    /// Evaluates the coincident points `members` (sample indices) into `s.group`.
    fn group(&self, s: &mut ConsolidateScratch, members: &[usize]) {
        let lanes = self.samples.lanes;
        let n = members.len();
        s.group.clear(self.samples.colours.len());
        s.group.members = n;
        s.alphas.clear();
        for l in 0..lanes {
            s.alphas
                .extend(members.iter().map(|&i| self.samples.alpha(l, i)));
        }
        s.weights.clear();
        s.weights.resize(n * lanes, 0.0);
        for l in 0..lanes {
            let r = l * n..(l + 1) * n;
            let (a, t) = coincident::weights(
                self.policy,
                &s.alphas[r.clone()],
                &mut s.weights[r],
                &mut s.coincident,
            );
            s.group.alpha[l] = a;
            s.group.trans[l] = t;
        }
        for (m, &i) in members.iter().enumerate() {
            for (out, (_, c, l)) in s.group.colour.iter_mut().zip(&self.samples.colours) {
                *out += s.weights[l * n + m] * f64::from(c[i]);
            }
            let seen = s.weights[m] * s.alphas[m];
            if seen > s.group.seen {
                s.group.seen = seen;
                s.group.best = i;
            }
        }
    }

    /// Puts `s.group` behind `s.run` (over).
    fn commit(&self, s: &mut ConsolidateScratch) {
        let (run, g) = (&mut s.run, &s.group);
        for (c, (gc, (_, _, l))) in run
            .colour
            .iter_mut()
            .zip(g.colour.iter().zip(&self.samples.colours))
        {
            *c += run.trans[*l] * gc;
        }
        if run.trans[0] * g.seen > run.seen {
            run.seen = run.trans[0] * g.seen;
            run.best = g.best;
        }
        for l in 0..self.samples.lanes {
            let (a, x) = (run.alpha[l], g.alpha[l]);
            run.alpha[l] = a + x - a * x;
            run.trans[l] *= g.trans[l];
        }
        run.members += g.members;
    }

    /// Writes the run (front depth `front`) as one sample and adds the error of storing it in
    /// f32 to the pixel's.
    pub(super) fn emit_run<S: Sink>(&self, s: &mut ConsolidateScratch, front: f32, sink: &mut S) {
        let ConsolidateScratch {
            run,
            floats,
            uints,
            reach,
            error_alpha,
            error_colour,
            ..
        } = s;
        let layout = self.layout;
        // Every float channel and every UINT channel is written below: no clearing needed.
        if floats.len() != self.channels {
            floats.resize(self.channels, 0.0);
            uints.resize(self.channels, 0);
        }
        floats[layout.z] = front;
        if let Some(zb) = layout.zback {
            floats[zb] = front;
        }
        let stored = run.alpha.map(|a| a as f32);
        if let Some(a) = layout.alpha {
            floats[a] = stored[0];
        }
        if let Some(rgb) = layout.coloured_alpha {
            for (c, v) in rgb.iter().zip(&stored[1..]) {
                floats[*c] = *v;
            }
        }
        // How far each lane reads back from the exact composite: f32 rounding, and for a mono
        // lane read as the mean of the coloured alphas, the mean of the rounded lanes.
        let mut off = [0.0f64; LANES];
        for (l, o) in off.iter_mut().enumerate().take(self.samples.lanes) {
            let back = match (l, layout.alpha) {
                (0, None) => stored[1..].iter().map(|&v| f64::from(v)).sum::<f64>() / 3.0,
                _ => f64::from(stored[l]),
            };
            *o = (run.alpha[l] - back).abs();
        }
        // f64 evaluation differs from the flattening walk's by a few ulps per member.
        let slack = 4.0 * run.members as f64 * f64::EPSILON;
        for (e, o) in error_alpha.iter_mut().zip(&off) {
            *e += o + slack;
        }
        let colours = self.samples.colours.iter().zip(&run.colour);
        for ((e, r), ((c, _, l), v)) in error_colour.iter_mut().zip(reach.iter()).zip(colours) {
            let f = *v as f32;
            floats[*c] = f;
            // The run's own colour, plus everything behind it seen through a changed alpha.
            *e += (v - f64::from(f)).abs() + off[*l] * r + slack * (r + 1.0);
        }
        for (&c, ids) in layout.ids.iter().zip(&self.ids) {
            uints[c] = ids[run.best];
        }
        sink.push(floats, uints);
    }

    /// Emits pixel `range`'s output samples into `sink`; returns the error introduced.
    fn pixel<S: Sink>(&self, s: &mut ConsolidateScratch, range: Range<usize>, sink: &mut S) -> f64 {
        if self.depth_tolerance <= 0.0 {
            range.for_each(|i| sink.copy(i));
            return 0.0;
        }
        let ncol = self.samples.colours.len();
        let z = self.samples.z;
        s.points.clear();
        s.volumes.clear();
        s.reach.clear();
        s.reach.resize(ncol, 0.0);
        for i in range {
            for (r, (_, c, _)) in s.reach.iter_mut().zip(&self.samples.colours) {
                *r += f64::from(c[i]).abs();
            }
            if self.samples.is_volume(i) {
                // Volumes are kept as they are.
                sink.copy(i);
                s.volumes.push((z[i], self.samples.zback(i)));
            } else {
                s.points.push(i);
            }
        }
        let by_depth = |a: &usize, b: &usize| z[*a].total_cmp(&z[*b]).then(a.cmp(b));
        if !s.points.is_sorted_by(|a, b| by_depth(a, b).is_le()) {
            s.points.sort_unstable_by(by_depth);
        }
        s.error_alpha = [0.0; LANES];
        s.error_colour.clear();
        s.error_colour.resize(ncol, 0.0);
        let points = std::mem::take(&mut s.points);
        let group_end = |k: usize| {
            let d = z[points[k]];
            k + points[k..].iter().take_while(|&&i| z[i] == d).count()
        };
        let mut k = 0;
        while k < points.len() {
            let front = z[points[k]];
            // Points may join only up to the front of the first volume open behind `front`:
            // moving a point past a volume's interior would change what it is seen through.
            let limit = s
                .volumes
                .iter()
                .filter(|v| v.1 > front)
                .map(|v| v.0)
                .fold(f32::INFINITY, f32::min);
            let mut end = group_end(k);
            s.run.clear(ncol);
            self.group(s, &points[k..end]);
            self.commit(s);
            let first = s.run.alpha;
            while end < points.len() {
                let d = z[points[end]];
                if f64::from(d) - f64::from(front) >= self.depth_tolerance || d > limit {
                    break;
                }
                let next = group_end(end);
                self.group(s, &points[end..next]);
                let within = (0..self.samples.lanes).all(|l| {
                    let (a, x) = (s.run.alpha[l], s.group.alpha[l]);
                    (a + x - a * x) - first[l] <= self.alpha_tolerance
                });
                if !within {
                    break;
                }
                self.commit(s);
                end = next;
            }
            if end - k == 1 {
                sink.copy(points[k]);
            } else {
                self.emit_run(s, front, sink);
            }
            k = end;
        }
        s.points = points;
        let lanes = self.samples.lanes;
        s.error_alpha[..lanes]
            .iter()
            .chain(&s.error_colour)
            .fold(0.0, |m, e| m.max(*e))
    }
}

impl Consolidate<'_> {
    /// True when pixel `at` takes the fast path: layered, and consolidation is on.
    fn layered(&self, at: Pixel) -> bool {
        self.route.fast_paths() && self.depth_tolerance > 0.0 && self.image.layered().at(at.index)
    }
}

impl Rule for Consolidate<'_> {
    type Scratch = ConsolidateScratch;

    fn scratch(&self) -> ConsolidateScratch {
        ConsolidateScratch::default()
    }

    fn pixel<S: Sink>(
        &self,
        s: &mut ConsolidateScratch,
        at: Pixel,
        r: Range<usize>,
        sink: &mut S,
    ) -> f64 {
        if r.len() == 1 {
            // A sample alone is copied, whatever it is.
            sink.copy_range(r);
            return 0.0;
        }
        if !self.layered(at) {
            return self.pixel(s, r, sink);
        }
        let mut room = std::mem::take(&mut s.lanes);
        let work = fast::Pixel {
            rule: self,
            range: r.clone(),
            s,
            sink,
        };
        let error = self.samples.on_alphas(r, &mut room, work);
        s.lanes = room;
        error
    }
}

/// Combines runs of near-coincident point samples into one point at the run's front depth,
/// their exact composite (over in depth order; coincident points by the coincidence policy).
/// A run starts at a pixel's front-most point not yet taken and gathers the groups of
/// coincident points less than `depth_tolerance` behind it (so 0 keeps every sample), never
/// past the front of a volume open behind its front; volume samples are kept as they are.
///
/// `alpha_tolerance` (in `[0, 1]`; 1 does not limit) bounds what moving the points to the
/// front does to the accumulated alpha: a run stops before a group that would make its alpha
/// exceed that of its front group by more than `alpha_tolerance` in some lane, so `v(z)`
/// changes by at most that at every depth, in the image and in any merge holding it.
///
/// `max_error` is a proven upper bound on the change of the image's own flattened pixel
/// (every colour channel and alpha): composites are exact, so it comes only from storing the
/// runs in f32 (and, without `A`, from reading the mono lane back as the mean of the coloured
/// alphas). Merged with other images, their samples inside a run's depth range are then
/// composited behind it instead of among its members, which this does not measure.
pub fn consolidate(
    image: &DeepImage,
    depth_tolerance: f64,
    alpha_tolerance: f64,
    options: &Options,
) -> Result<(DeepImage, Reduction)> {
    crate::subpixel::refuse_masks(image, options, "consolidate")?;
    consolidate_with(
        image,
        depth_tolerance,
        alpha_tolerance,
        options,
        Route::Auto,
    )
}

/// [`consolidate`] by the paths of `route`: layered pixels by the fast path, or all by the
/// general rule.
pub(super) fn consolidate_with(
    image: &DeepImage,
    depth_tolerance: f64,
    alpha_tolerance: f64,
    options: &Options,
    route: Route,
) -> Result<(DeepImage, Reduction)> {
    if depth_tolerance.is_nan() || depth_tolerance < 0.0 {
        return Err(Error::invalid_argument(format!(
            "depth tolerance {depth_tolerance} is not a depth of 0 or more"
        )));
    }
    super::rebuild::check_unit("alpha tolerance", alpha_tolerance)?;
    let layout = image.layout();
    let rule = Consolidate {
        samples: Samples::new(image)?,
        image,
        layout,
        ids: layout
            .ids
            .iter()
            .map(|&c| image.channels()[c].data.as_uint().unwrap_or(&[]))
            .collect(),
        channels: image.channels().len(),
        policy: options.coincidence.resolve(image.model_under(options)),
        depth_tolerance,
        alpha_tolerance,
        route,
    };
    rebuild(image, &rule, options.threads)
}
