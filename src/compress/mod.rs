//! Error-bounded compression of deep pixels: a one-pass piecewise-linear fit of every pixel's
//! accumulated functions (after Lokovic and Veach's deep shadow maps), written back as samples
//! of the linear model. Per pixel: the tidy walk in f64 (`polyline`), the slope-interval fit
//! (`fit`), f32 samples (`samples`) and the exact check of what they read back as (`gap`), and, if
//! rounding broke the bound, a refit with a quarter of the tolerance (three times, then every
//! vertex is kept).

mod fit;
mod gap;
mod polyline;
mod samples;

use crate::channel::Channel;
use crate::engine::{Part, Scratch, Sweep};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::parallel;
use crate::reduction::Reduction;
use fit::Fit;
use gap::max_gap;
use polyline::{Polyline, Rises, Shape};
use samples::Samples;

/// Each retry fits with a quarter of the previous tolerance; after the last, every vertex is
/// kept.
const RETRIES: u32 = 3;

/// Per-thread working memory.
#[derive(Default)]
struct Work {
    sweep: Scratch,
    rises: Rises,
    poly: Polyline,
    fit: Fit,
    samples: Samples,
    tol: Vec<f64>,
    scale: Vec<f64>,
    acc: Vec<f64>,
}

/// One row of output, one buffer per output channel (Z, ZBack, alpha lanes, colours; ids),
/// trimmed to its length, so the rows together hold one copy of the output.
#[derive(Default)]
struct Row {
    counts: Vec<usize>,
    floats: Vec<Vec<f32>>,
    uints: Vec<Vec<u32>>,
    report: Reduction,
}

/// What stays fixed over an image.
struct Job<'a> {
    sweep: Sweep<'a>,
    image: &'a DeepImage,
    tolerance: f64,
    lanes: usize,
    lane_of: Vec<usize>,
    ids: usize,
    linear: bool,
}

/// Compresses `image` to within `tolerance` (finite, > 0) of its accumulated functions, read
/// under `options.model` and `options.coincidence`. The result is sorted and non-overlapping,
/// volumes for ramps and `Z == ZBack` points for steps, and is to be read with
/// [`Model::Linear`]; its float channels are all FLOAT, since HALF would break the bound.
///
/// The bound, at every f32 depth: each alpha lane within `tolerance` of the input's
/// accumulated alpha, each colour (and other float) channel within
/// `tolerance · max(1, max_z |C(z)|)` of its accumulated premultiplied colour (relative for HDR
/// colour, where f32 could not hold an absolute bound; absolute for colour up to 1).
/// [`Reduction::max_error`] is in these units: the largest, over pixels, of the error checked
/// exactly after f32 rounding, plus the chord bound where exponential pieces were densified,
/// plus the interior bound where overlapping linear volumes were tidied (to `tolerance / 4`,
/// in place of `options.tolerance`). It exceeds `tolerance` where f32 depths or values cannot
/// hold the pixel even unfitted, and, conservatively, for linear overlaps beside opaque
/// volumes or of HDR colour, whose tidy bound is absolute and ignores what is in front.
///
/// UINT channels keep, for each output sample, the ids of the input sample seen most (largest
/// visible alpha) among those it replaces. Depths must be finite.
pub fn compress(
    image: &DeepImage,
    tolerance: f64,
    options: &Options,
) -> Result<(DeepImage, Reduction)> {
    crate::subpixel::refuse_masks(image, options, "compress")?;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::invalid_argument(format!(
            "compression tolerance must be finite and positive, not {tolerance}"
        )));
    }
    let inputs = [(image, Part::Element)];
    let mut sweep = Sweep::new(&inputs, options)?;
    // Overlapping linear volumes are quadratic inside: tidy them to a quarter of the budget.
    sweep.bound_spans(tolerance / 4.0);
    let plan = &sweep.plan;
    let lanes = plan.lanes;
    let lane_of: Vec<usize> = (0..lanes)
        .chain(plan.colour_lanes.iter().copied())
        .collect();
    let ids = plan.id_names.len();
    let window = plan.window;
    let mut names: Vec<String> = vec!["Z".into(), "ZBack".into(), "A".into()];
    if lanes > 1 {
        names.extend(plan.coloured_names.iter().cloned());
    }
    names.extend(plan.colour_names.iter().cloned());
    let id_names = plan.id_names.clone();
    let job = Job {
        sweep,
        image,
        tolerance,
        lanes,
        lane_of,
        ids,
        linear: image.model_under(options) == Model::Linear,
    };
    let rows: Vec<usize> = (0..window.height()).collect();
    let mut rows = parallel::try_map(options.threads, rows, Work::default, |w, row| {
        job.row(row, w)
    })?;

    let pixels = window.pixel_count()?;
    let mut offsets = crate::alloc::with_capacity(pixels + 1)?;
    offsets.push(0usize);
    let mut report = Reduction::default();
    for r in &rows {
        for n in &r.counts {
            offsets.push(offsets.last().copied().unwrap_or(0) + n);
        }
        report = report.combine(r.report);
    }
    let total = offsets.last().copied().unwrap_or(0);
    // Channel by channel, each row's piece is freed as soon as it is copied: the peak is one
    // copy of the output and one channel more.
    let mut floats: Vec<Vec<f32>> = Vec::with_capacity(names.len());
    for c in 0..names.len() {
        let mut v = crate::alloc::with_capacity(total)?;
        for r in &mut rows {
            v.extend_from_slice(&std::mem::take(&mut r.floats[c]));
        }
        floats.push(v);
    }
    let mut uints: Vec<Vec<u32>> = Vec::with_capacity(ids);
    for c in 0..ids {
        let mut v = crate::alloc::with_capacity(total)?;
        for r in &mut rows {
            v.extend_from_slice(&std::mem::take(&mut r.uints[c]));
        }
        uints.push(v);
    }
    let has_volumes = floats[0].iter().zip(&floats[1]).any(|(z, zb)| zb > z);
    let mut channels: Vec<Channel> = names
        .into_iter()
        .zip(floats)
        .map(|(n, d)| Channel::float(n, d))
        .collect();
    channels.extend(
        id_names
            .into_iter()
            .zip(uints)
            .map(|(n, d)| Channel::uint(n, d)),
    );
    // Its ramps are linear pieces: the result records that it is read linear.
    let out = DeepImage::from_parts(window, offsets, channels, has_volumes)?
        .with_volume_model(Some(Model::Linear));
    Ok((out, report))
}

impl Job<'_> {
    fn row(&self, row: usize, w: &mut Work) -> Result<Row> {
        let window = self.sweep.plan.window;
        let y = window.y_min + row as i32;
        let mut out = Row {
            floats: vec![Vec::new(); 2 + self.lane_of.len()],
            uints: vec![Vec::new(); self.ids],
            ..Row::default()
        };
        for px in 0..window.width() {
            let x = window.x_min + px as i32;
            let before = out.floats[0].len();
            let err = self.pixel(x, y, w, &mut out)?;
            let n = out.floats[0].len() - before;
            out.counts.push(n);
            out.report = out.report.combine(Reduction {
                samples_in: self.image.sample_count(x, y) as u64,
                samples_out: n as u64,
                max_error: err,
            });
        }
        for v in &mut out.floats {
            v.shrink_to_fit();
        }
        for v in &mut out.uints {
            v.shrink_to_fit();
        }
        Ok(out)
    }

    /// Gathers the rises of pixel (`x`, `y`) from the tidy walk, in f64.
    fn rises(&self, x: i32, y: i32, w: &mut Work) -> Result<()> {
        let Work { sweep, rises, .. } = w;
        rises.clear();
        sweep.reset_bound();
        let lanes = self.lanes;
        let mut finite = true;
        self.sweep.pixel(x, y, sweep, |g, front| {
            let (z, zb) = (f64::from(g.z), f64::from(g.zback));
            finite &= z.is_finite() && zb.is_finite();
            rises.z.push(z);
            rises.zback.push(zb);
            for (l, t) in front.iter().enumerate().take(lanes) {
                // An opaque exponential volume is all at its front; an opaque linear one
                // still ramps over its length.
                let shape = if zb <= z || (g.alpha[l] >= 1.0 && !self.linear) {
                    Shape::Step
                } else if self.linear {
                    Shape::Linear
                } else {
                    let u = -(-g.alpha[l]).ln_1p();
                    if u > 0.0 {
                        Shape::Exp(u)
                    } else {
                        Shape::Linear
                    }
                };
                rises.shape.push(shape);
                rises.amount.push((t * g.visible[l]).max(0.0));
            }
            for (c, v) in g.colour.iter().enumerate() {
                rises.amount.push(front[self.lane_of[lanes + c]] * v);
            }
            rises.weight.push(front[0] * g.id_weight);
            rises.ids.extend_from_slice(g.ids);
        });
        if !finite {
            return Err(Error::invalid_value(format!(
                "pixel ({x}, {y}): compression needs finite depths"
            )));
        }
        Ok(())
    }

    /// Compresses one pixel into `out`; returns its error bound.
    fn pixel(&self, x: i32, y: i32, w: &mut Work, out: &mut Row) -> Result<f64> {
        self.rises(x, y, w)?;
        let m = self.lane_of.len();
        let lanes = self.lanes;
        // Colour tolerances scale with the largest |C| the pixel reaches (at least 1).
        w.scale.clear();
        w.scale.resize(m, 1.0);
        w.acc.clear();
        w.acc.resize(m, 0.0);
        for r in 0..w.rises.len() {
            for c in lanes..m {
                w.acc[c] += w.rises.amount[r * m + c];
                w.scale[c] = w.scale[c].max(w.acc[c].abs());
            }
        }
        let eps = self.tolerance / 4.0;
        w.poly.build(&w.rises, lanes, &self.lane_of, &w.scale, eps);
        let extra = w.poly.chord + w.sweep.bound();
        // The fit may use all that is left but a thousandth, which f32 rounding of the
        // samples (a few ulps, each aimed at the fit's absolute values) stays well inside for
        // tolerances above 1e-5; below that, or if it does not, the retries take over.
        let mut t = (self.tolerance - extra) * (1.0 - 1e-3);
        let mut err = f64::INFINITY;
        for attempt in 0..=RETRIES {
            if attempt == RETRIES || t <= 0.0 {
                w.fit.exact(&w.poly.depth, &w.poly.values);
            } else {
                w.tol.clear();
                w.tol.extend(w.scale.iter().map(|s| t * s));
                w.fit.fit(&w.poly.depth, &w.poly.values, m, lanes, &w.tol);
            }
            w.samples.write(&w.fit, &w.poly.depth, lanes, &self.lane_of);
            let gap = max_gap(
                (&w.poly.depth, &w.poly.values),
                (&w.samples.depth, &w.samples.values),
                &w.scale,
            );
            err = gap + extra;
            if err <= self.tolerance || attempt == RETRIES || t <= 0.0 {
                break;
            }
            t /= 4.0;
        }
        let s = &w.samples;
        let ncol = m - lanes;
        out.floats[0].extend_from_slice(&s.z);
        out.floats[1].extend_from_slice(&s.zback);
        for l in 0..lanes {
            out.floats[2 + l].extend(s.alpha.iter().skip(l).step_by(lanes));
        }
        for c in 0..ncol {
            out.floats[2 + lanes + c].extend(s.colour.iter().skip(c).step_by(ncol));
        }
        if self.ids > 0 {
            for &(i0, i1) in &s.covers {
                let mut best = w.poly.rise[i1];
                for i in i0 + 1..=i1 {
                    let r = w.poly.rise[i];
                    if w.rises.weight[r] > w.rises.weight[best] {
                        best = r;
                    }
                }
                let ids = &w.rises.ids[best * self.ids..(best + 1) * self.ids];
                for (u, &id) in out.uints.iter_mut().zip(ids) {
                    u.push(id);
                }
            }
        }
        Ok(err)
    }
}
