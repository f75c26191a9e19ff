//! Flat output of a composite: colour, alpha lanes and one depth per pixel, and the ids of
//! the front-most visible sample (see [`FlatImage`]).

mod fast;
mod target;

pub(crate) use target::put_pixel;
pub use target::{FlatData, FlatTarget, TargetChannel};

use super::plan::{check_inputs, Part, Plan};
use super::route::Route;
use super::sweep::{Scratch, Sweep};
use crate::channel::LANES;
use crate::error::Result;
use crate::flat::{FlatImage, NO_ID};
use crate::image::DeepImage;
use crate::math::sum::{Accumulate, Plain, Sum, PLAIN_MAX};
use crate::options::{DepthMode, Options};
use crate::parallel;
use fast::FlatFast;

/// Output channel names: colours, `A`, coloured alphas when present, then `Z`.
fn flat_channels(plan: &Plan) -> Vec<String> {
    let mut names = plan.colour_names.clone();
    names.push("A".into());
    if plan.lanes > 1 {
        names.extend(plan.coloured_names.iter().cloned());
    }
    names.push("Z".into());
    names
}

/// Per-pixel depth tracking for [`DepthMode`].
pub(super) struct Depth {
    mode: DepthMode,
    z: f64,
    weight: f64,
    done: bool,
}

impl Depth {
    pub fn new(mode: DepthMode) -> Self {
        Depth {
            mode,
            z: 0.0,
            weight: 0.0,
            done: false,
        }
    }

    /// Records an event over [`z`, `zback`] (equal for points) that added `seen` to lane 0,
    /// leaving it at `accumulated`. A volume piece counts at its middle for the weighted mean
    /// and at its back for the opaque depth (where it has finished covering).
    #[inline]
    pub fn add(&mut self, z: f32, zback: f32, seen: f64, accumulated: f64) {
        if self.done || seen <= 0.0 {
            return;
        }
        match self.mode {
            DepthMode::Front => {
                self.z = f64::from(z);
                self.done = true;
            }
            DepthMode::Opaque => {
                if accumulated as f32 >= 1.0 {
                    self.z = f64::from(zback);
                    self.done = true;
                }
            }
            DepthMode::Weighted => {
                self.z += seen * (f64::from(z) + f64::from(zback)) / 2.0;
                self.weight += seen;
            }
        }
    }

    pub fn value(&self) -> f32 {
        match self.mode {
            DepthMode::Weighted if self.weight > 0.0 => (self.z / self.weight) as f32,
            _ if self.done => self.z as f32,
            _ => f32::INFINITY,
        }
    }
}

/// Per-thread memory of the engine's pixels of a flat composite.
#[derive(Default)]
struct Work {
    sweep: Scratch,
    plain: Vec<Plain>,
    compensated: Vec<Sum>,
    values: Vec<f64>,
    ids: Vec<u32>,
}

/// Composites pixel (`x`, `y`) into `out` (one f64 per flat channel, in [`flat_channels`]
/// order) and `ids` (one per id channel of the plan, or none) through the engine, with the
/// sums `A` (see [`crate::math::sum`]).
#[allow(clippy::too_many_arguments)]
fn composite_pixel<A: Accumulate>(
    sweep: &Sweep,
    x: i32,
    y: i32,
    mode: DepthMode,
    scratch: &mut Scratch,
    colour: &mut Vec<A>,
    out: &mut [f64],
    ids: &mut [u32],
) -> f32 {
    if sweep.plan.lanes == 1 {
        composite_lanes::<A, 1>(sweep, x, y, mode, scratch, colour, out, ids)
    } else {
        composite_lanes::<A, LANES>(sweep, x, y, mode, scratch, colour, out, ids)
    }
}

/// [`composite_pixel`] with the plan's `L` alpha lanes known when compiling. The ids are
/// those of the first group whose chosen element is seen (`front[0] * id_weight > 0`), and
/// the depth returned is that group's (`+inf` when none is, or without id channels).
#[allow(clippy::too_many_arguments)]
fn composite_lanes<A: Accumulate, const L: usize>(
    sweep: &Sweep,
    x: i32,
    y: i32,
    mode: DepthMode,
    scratch: &mut Scratch,
    colour: &mut Vec<A>,
    out: &mut [f64],
    ids: &mut [u32],
) -> f32 {
    let plan = &sweep.plan;
    let ncol = plan.colour_names.len();
    colour.clear();
    colour.resize(ncol, A::default());
    let mut alpha = [A::default(); L];
    let mut depth = Depth::new(mode);
    let mut id_found = ids.is_empty();
    let mut id_z = f32::INFINITY;
    if !id_found {
        ids.fill(NO_ID);
    }
    sweep.pixel(x, y, scratch, |g, front| {
        if !g.elements {
            return;
        }
        if !id_found && front[0] * g.id_weight > 0.0 {
            ids.copy_from_slice(g.ids);
            id_z = g.z;
            id_found = true;
        }
        for l in 0..L {
            alpha[l].add(front[l] * g.visible[l]);
        }
        if L == 1 {
            for (c, &v) in colour.iter_mut().zip(g.colour) {
                c.add(front[0] * v);
            }
        } else {
            let channels = colour.iter_mut().zip(g.colour).zip(&plan.colour_lanes);
            for ((c, &v), &l) in channels {
                c.add(front[l] * v);
            }
        }
        depth.add(g.z, g.zback, front[0] * g.visible[0], alpha[0].value());
    });
    for (o, c) in out.iter_mut().zip(colour.iter()) {
        *o = c.value();
    }
    for l in 0..L {
        out[ncol + l] = alpha[l].value();
    }
    let last = out.len() - 1;
    out[last] = f64::from(depth.value());
    id_z
}

/// Where the flat stage puts one row: the fast path and the engine write each pixel they
/// composite (columns of the composite's window) into the slots `pixel` gives, then say
/// `done`; runs of empty pixels go to `empty`.
trait RowOut {
    /// Pixels `from..to` are empty.
    fn empty(&mut self, from: usize, to: usize);
    /// The slots of pixel `px`: one value per flat channel, and one per id channel (none when
    /// the output takes no ids).
    fn pixel(&mut self, px: usize) -> (&mut [f32], &mut [u32]);
    /// Pixel `px` is written.
    fn done(&mut self, px: usize);
    /// True when empty pixels are left alone: the engine then skips them too.
    fn keeps_empty(&self) -> bool {
        false
    }
}

/// A row of a [`FlatImage`]: `nch` values and `nid` ids per pixel, interleaved, allocated as
/// an empty pixel is but for its depth (values 0, ids [`NO_ID`]): each pixel is written once,
/// by the fast path, the engine or (only its depth) as empty.
struct ImageRow<'r> {
    values: &'r mut [f32],
    ids: &'r mut [u32],
    nch: usize,
    nid: usize,
}

impl RowOut for ImageRow<'_> {
    #[inline(always)]
    fn empty(&mut self, from: usize, to: usize) {
        // The rest of an empty pixel is as allocated: no colour, no alpha, no id.
        let nch = self.nch;
        for depth in self.values[from * nch..to * nch]
            .iter_mut()
            .skip(nch - 1)
            .step_by(nch)
        {
            *depth = f32::INFINITY;
        }
    }

    #[inline]
    fn pixel(&mut self, px: usize) -> (&mut [f32], &mut [u32]) {
        let (nch, nid) = (self.nch, self.nid);
        (
            &mut self.values[px * nch..(px + 1) * nch],
            &mut self.ids[px * nid..(px + 1) * nid],
        )
    }

    #[inline]
    fn done(&mut self, _px: usize) {}
}

/// The rows of a flat composite: the sweep, its fast path, and which paths run.
struct Rows<'s, 'a> {
    sweep: &'s Sweep<'a>,
    path: FlatFast<'s, 'a>,
    fast: bool,
    mode: DepthMode,
}

/// Per-thread memory of [`Rows::row`].
type RowScratch<'a> = (fast::Scratch<'a>, Work);

impl<'s, 'a> Rows<'s, 'a> {
    fn new(sweep: &'s Sweep<'a>, mode: DepthMode, route: Route) -> Self {
        Rows {
            sweep,
            path: FlatFast::new(sweep, mode),
            fast: route.fast_paths(),
            mode,
        }
    }

    /// The composite's window.
    pub fn window(&self) -> crate::window::Window {
        self.sweep.plan.window
    }

    /// The number of flat channels.
    pub fn channels(&self) -> usize {
        self.sweep.plan.colour_names.len() + self.sweep.plan.lanes + 1
    }

    /// Memory for one thread's rows, with room for the ids when `ids`.
    pub fn scratch(&self, ids: bool) -> RowScratch<'a> {
        let nid = if ids {
            self.sweep.plan.id_names.len()
        } else {
            0
        };
        let work = Work {
            values: vec![0.0; self.channels()],
            ids: vec![NO_ID; nid],
            ..Work::default()
        };
        (fast::Scratch::default(), work)
    }

    /// Composites `columns` (of the composite's window) of row `y` into `out`: through the
    /// fast path where it applies, else (and for every pixel when the route says so) the
    /// engine.
    pub fn row(
        &self,
        y: i32,
        columns: std::ops::Range<usize>,
        (scratch, w): &mut RowScratch<'a>,
        out: &mut impl RowOut,
    ) {
        let (sweep, mode) = (self.sweep, self.mode);
        let mut engine = |x: i32, pixel: &mut [f32], pixel_ids: &mut [u32]| {
            engine_pixel(sweep, x, y, mode, w);
            for (o, v) in pixel.iter_mut().zip(w.values.iter()) {
                *o = *v as f32;
            }
            if !pixel_ids.is_empty() {
                pixel_ids.copy_from_slice(&w.ids);
            }
        };
        if self.fast {
            self.path.row(y, columns, out, scratch, engine);
            return;
        }
        let x_min = sweep.plan.window.x_min;
        for px in columns {
            let x = x_min + px as i32;
            if out.keeps_empty() && sweep.sample_count(x, y) == 0 {
                out.empty(px, px + 1);
                continue;
            }
            let (pixel, pixel_ids) = out.pixel(px);
            engine(x, pixel, pixel_ids);
            out.done(px);
        }
    }
}

/// Composites `inputs` to a flat image over the union of their windows (see
/// [`crate::ops::composite_flat`]), by the paths of `route`: through the fast path where it
/// applies, or (from [`Route::EngineOnly`] on) the engine alone, the reference the fast path
/// is tested against.
pub(crate) fn composite(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    route: Route,
) -> Result<FlatImage> {
    check_inputs(inputs)?;
    let sweep = Sweep::routed_flat(inputs, options, route)?;
    let window = sweep.plan.window;
    let names = flat_channels(&sweep.plan);
    let id_names = sweep.plan.id_names.clone();
    let (nch, nid) = (names.len(), id_names.len());
    // What an empty pixel holds but its depth, which `ImageRow` writes.
    let mut data = parallel::filled(options.threads, window.pixel_count()? * nch, 0.0f32)?;
    let mut ids = parallel::filled(options.threads, window.pixel_count()? * nid, NO_ID)?;
    let width = window.width();
    let rows = Rows::new(&sweep, options.depth, route);
    parallel::for_each_row2(
        options.threads,
        &mut data,
        width * nch,
        &mut ids,
        width * nid,
        || rows.scratch(true),
        |scratch, row, values, ids| {
            let mut out = ImageRow {
                values,
                ids,
                nch,
                nid,
            };
            rows.row(window.y_min + row as i32, 0..width, scratch, &mut out);
        },
    );
    Ok(FlatImage::from_parts(window, names, data).with_ids(id_names, ids))
}

/// Composites `inputs` into the caller's buffer `target` (see
/// [`crate::ops::composite_into`]), by the paths of `route`, as [`composite`] would for the
/// same pixels.
pub(crate) fn composite_into(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    route: Route,
    target: &mut FlatTarget,
) -> Result<()> {
    check_inputs(inputs)?;
    let layout = target::check(target)?;
    let names: Vec<&str> = target.channels.iter().map(|c| c.name.as_str()).collect();
    // In the target's order, so that its pixels can be written in place.
    let sweep = Sweep::routed_flat_ordered(inputs, options, route, &names)?;
    let Some(layout) = layout else {
        return Ok(());
    };
    let channels = flat_channels(&sweep.plan);
    let rows = Rows::new(&sweep, options.depth, route);
    let threads = options.threads;
    match &mut target.data {
        FlatData::F32(d) => target::write(&rows, &channels, &names, &layout, d, threads),
        FlatData::F16(d) => target::write(&rows, &channels, &names, &layout, d, threads),
    }
}

/// The flat channels a composite of `inputs` has, in order (see [`flat_channels`]).
pub(crate) fn channels(inputs: &[(&DeepImage, Part)]) -> Result<Vec<String>> {
    check_inputs(inputs)?;
    Ok(flat_channels(&super::plan::Plan::new(inputs)?))
}

/// The engine's pixel of an f32 result: plain sums up to [`PLAIN_MAX`] samples, compensated
/// beyond.
fn engine_pixel(sweep: &Sweep, x: i32, y: i32, mode: DepthMode, w: &mut Work) {
    let Work {
        sweep: scratch,
        plain,
        compensated,
        values,
        ids,
    } = w;
    if sweep.sample_count(x, y) <= PLAIN_MAX {
        composite_pixel(sweep, x, y, mode, scratch, plain, values, ids);
    } else {
        composite_pixel(sweep, x, y, mode, scratch, compensated, values, ids);
    };
}

/// Composites one pixel of `inputs` in f64, before the rounding to f32 of a [`FlatImage`]:
/// the flat channels' names and one value per channel (see [`crate::ops::PixelValues`]).
pub(crate) fn pixel_f64(
    inputs: &[(&DeepImage, Part)],
    x: i32,
    y: i32,
    options: &Options,
) -> Result<(Vec<String>, Vec<f64>)> {
    check_inputs(inputs)?;
    let sweep = Sweep::new(inputs, options)?;
    let channels = flat_channels(&sweep.plan);
    let mut values = vec![0.0; channels.len()];
    composite_pixel::<Sum>(
        &sweep,
        x,
        y,
        options.depth,
        &mut Scratch::default(),
        &mut Vec::new(),
        &mut values,
        &mut [],
    );
    Ok((channels, values))
}

/// One composited pixel in f64 with what per-subpixel compositing needs besides the values:
/// the flat channels' names and values (as [`pixel_f64`]), the ids of the front-most seen
/// sample (one per id channel of a flat result), and that sample's depth (`+inf`: none).
pub(crate) struct PixelDetail {
    pub channels: Vec<String>,
    pub values: Vec<f64>,
    pub id_names: Vec<String>,
    pub ids: Vec<u32>,
    pub id_depth: f32,
}

/// Composites one pixel of `inputs` in f64 with its ids (see [`PixelDetail`]).
pub(crate) fn pixel_detail(
    inputs: &[(&DeepImage, Part)],
    x: i32,
    y: i32,
    options: &Options,
) -> Result<PixelDetail> {
    check_inputs(inputs)?;
    let sweep = Sweep::routed_flat(inputs, options, Route::Auto)?;
    let channels = flat_channels(&sweep.plan);
    let mut values = vec![0.0; channels.len()];
    let mut ids = vec![NO_ID; sweep.plan.id_names.len()];
    let id_depth = composite_pixel::<Sum>(
        &sweep,
        x,
        y,
        options.depth,
        &mut Scratch::default(),
        &mut Vec::new(),
        &mut values,
        &mut ids,
    );
    Ok(PixelDetail {
        channels,
        values,
        id_names: sweep.plan.id_names.clone(),
        ids,
        id_depth,
    })
}
