//! Deep output of a composite, in two passes: count every pixel's output samples, take the
//! prefix sum, then fill each row's disjoint slice of the output channels in parallel.

mod fast;

use super::plan::{check_inputs, Part, Plan};
use super::route::Route;
use super::rows::{Classes, RowScan};
use super::sweep::{Scratch, Sweep};
use crate::channel::{Channel, SampleType, LANES};
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::Options;
use crate::parallel;
use fast::DeepFast;
use std::sync::atomic::{AtomicU64, Ordering};

/// Names and types of the float output channels: Z, ZBack?, A, coloured alphas?, colours.
fn float_channels(plan: &Plan) -> Vec<(String, SampleType)> {
    let mut out = vec![("Z".to_string(), SampleType::Float)];
    if plan.has_zback {
        out.push(("ZBack".into(), SampleType::Float));
    }
    out.push(("A".into(), plan.alpha_type));
    if plan.lanes > 1 {
        out.extend(
            plan.coloured_names
                .iter()
                .map(|n| (n.clone(), plan.alpha_type)),
        );
    }
    out.extend(
        plan.colour_names
            .iter()
            .cloned()
            .zip(plan.colour_types.iter().copied()),
    );
    out
}

/// One row's share of the output channels.
pub(super) struct RowOut<'a> {
    pub row: usize,
    pub floats: Vec<&'a mut [f32]>,
    pub uints: Vec<&'a mut [u32]>,
}

/// Cuts each channel into per-row slices at the row boundaries of `offsets`.
fn split_rows<'a, T>(
    channels: &'a mut [Vec<T>],
    row_ends: &[usize],
    mut put: impl FnMut(usize, &'a mut [T]),
) {
    for v in channels.iter_mut() {
        let mut rest: &'a mut [T] = v.as_mut_slice();
        let mut start = 0;
        for (row, &end) in row_ends.iter().enumerate() {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(end - start);
            put(row, head);
            rest = tail;
            start = end;
        }
    }
}

/// Composites `inputs` to a tidy deep image over the union of their windows, with the largest
/// interior-error bound of its volume samples (see [`crate::ops::composite_deep_bounded`]),
/// by the paths of `route`: through the fast path where it applies, or (from
/// [`Route::EngineOnly`] on) the engine alone, the reference the fast path is tested against.
pub(crate) fn composite(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    route: Route,
) -> Result<(DeepImage, f64)> {
    check_inputs(inputs)?;
    let mut sweep = Sweep::routed(inputs, options, route)?;
    let fast = route.fast_paths();
    sweep.bound_spans(options.tolerance);
    let bound = AtomicU64::new(0);
    let plan = &sweep.plan;
    let window = plan.window;
    let width = window.width();
    let pixels = window.pixel_count()?;

    let path = DeepFast::new(&sweep);
    // Each pixel's count goes where its end offset will be, made offsets in place after: one
    // buffer, first touched in parallel (as the channels below).
    let mut offsets = parallel::filled(options.threads, pixels + 1, 0usize)?;
    parallel::for_each_row(
        options.threads,
        &mut offsets[1..],
        width,
        <(RowScan, Scratch, Classes)>::default,
        |(scan, scratch, classes), row, out| {
            let y = window.y_min + row as i32;
            let engine = |x: i32| sweep.count(x, y, scratch);
            if fast {
                path.count_row(y, out, scan, classes, engine);
            } else {
                for (px, n) in out.iter_mut().enumerate() {
                    *n = sweep.count(window.x_min + px as i32, y, scratch);
                }
            }
        },
    );
    let mut total = 0usize;
    for o in &mut offsets[1..] {
        total += *o;
        *o = total;
    }

    let fnames = float_channels(plan);
    let mut floats = fnames
        .iter()
        .map(|_| parallel::filled(options.threads, total, 0.0f32))
        .collect::<Result<Vec<_>>>()?;
    let mut uints = plan
        .id_names
        .iter()
        .map(|_| parallel::filled(options.threads, total, 0u32))
        .collect::<Result<Vec<_>>>()?;

    let row_ends: Vec<usize> = (1..=window.height()).map(|r| offsets[r * width]).collect();
    let mut rows: Vec<RowOut> = (0..window.height())
        .map(|row| RowOut {
            row,
            floats: Vec::with_capacity(floats.len()),
            uints: Vec::with_capacity(uints.len()),
        })
        .collect();
    split_rows(&mut floats, &row_ends, |r, s| rows[r].floats.push(s));
    split_rows(&mut uints, &row_ends, |r, s| rows[r].uints.push(s));

    let lanes = plan.lanes;
    let zback = usize::from(plan.has_zback);
    let alpha0 = 1 + zback;
    let colour0 = alpha0 + lanes;
    let engine = |scratch: &mut Scratch, x: i32, y: i32, out: &mut RowOut, s: &mut usize| {
        let mut own = [1.0f64; LANES];
        sweep.pixel(x, y, scratch, |g, front| {
            if !g.elements {
                return;
            }
            // Without holdouts the output's transmittance is the composite's, so the
            // rescale is exactly 1; with them, visible increments are re-expressed
            // against what the output itself has accumulated.
            let mut rescale = [1.0f64; LANES];
            if plan.holdouts {
                for l in 0..lanes {
                    rescale[l] = if own[l] > 0.0 { front[l] / own[l] } else { 0.0 };
                }
            }
            out.floats[0][*s] = g.z;
            if zback == 1 {
                out.floats[1][*s] = g.zback;
            }
            for l in 0..lanes {
                let a = (rescale[l] * g.visible[l]).clamp(0.0, 1.0);
                own[l] *= 1.0 - a;
                out.floats[alpha0 + l][*s] = a as f32;
            }
            for (ch, c) in g.colour.iter().enumerate() {
                out.floats[colour0 + ch][*s] = (rescale[plan.colour_lanes[ch]] * c) as f32;
            }
            for (o, id) in out.uints.iter_mut().zip(g.ids) {
                o[*s] = *id;
            }
            *s += 1;
        });
    };
    parallel::for_each(
        options.threads,
        rows,
        <(RowScan, Scratch, Classes)>::default,
        |(scan, scratch, classes), mut out| {
            let y = window.y_min + out.row as i32;
            if fast {
                path.fill_row(y, &mut out, scan, classes, |x, out, s| {
                    engine(scratch, x, y, out, s)
                });
            } else {
                let mut s = 0usize;
                for px in 0..width {
                    engine(scratch, window.x_min + px as i32, y, &mut out, &mut s);
                }
            }
            // Bounds are non-negative, so their bit patterns order like the values.
            bound.fetch_max(scratch.bound().to_bits(), Ordering::Relaxed);
        },
    );

    let mut channels: Vec<Channel> = fnames
        .into_iter()
        .zip(floats)
        .map(|((name, t), data)| match t {
            SampleType::Half => Channel::half(name, data),
            _ => Channel::float(name, data),
        })
        .collect();
    channels.extend(
        plan.id_names
            .iter()
            .zip(uints)
            .map(|(n, d)| Channel::uint(n.clone(), d)),
    );
    // Inputs that record their models make a result that records the one it is stored in.
    let recorded = inputs.iter().any(|(i, _)| i.volume_model().is_some());
    let image = DeepImage::from_parts(window, offsets, channels, plan.has_volumes)?
        .with_volume_model(recorded.then_some(sweep.model()));
    Ok((image, f64::from_bits(bound.into_inner())))
}

#[cfg(test)]
mod tests {
    use super::composite;
    use crate::channel::Channel;
    use crate::engine::{Part, Route};
    use crate::image::DeepImage;
    use crate::options::{Model, Options};
    use crate::window::Window;

    /// One pixel of `n` overlapping volumes of alpha 0.05 (each starting 0.01 deeper, ending
    /// 0.013 deeper, so every span between two breakpoints has many open).
    fn overlapping(n: usize) -> DeepImage {
        let z: Vec<f32> = (0..n).map(|i| i as f32 * 0.01).collect();
        let zb: Vec<f32> = (0..n).map(|i| 1.0 + i as f32 * 0.013).collect();
        let a = vec![0.05; n];
        let channels = vec![
            Channel::float("Z", z),
            Channel::float("ZBack", zb),
            Channel::float("A", a.clone()),
            Channel::float("R", a),
        ];
        DeepImage::new(Window::new(0, 0, 0, 0), &[n as u32], channels).unwrap()
    }

    #[test]
    fn an_unreachable_tolerance_stays_within_the_pixels_pieces() {
        // A linear merge of 400 overlapping volumes (200 pairs) at 1e-300 cut each of its 399
        // spans into 4096 pieces, each bounded over every open volume: 1.6 million samples,
        // 36 s with the cutout of the same pixel. The pixel now holds at most its share of
        // pieces (25,026 samples, under a second), and reports the bound it reached.
        let img = overlapping(200);
        let o = Options {
            model: Model::Linear,
            tolerance: 1e-300,
            threads: 1,
            ..Options::default()
        };
        let inputs = [(&img, Part::Element), (&img, Part::Element)];
        let (tiny, bound) = composite(&inputs, &o, Route::Auto).unwrap();
        // `engine::sweep::bound`'s budget: 65,536 pieces a pixel.
        assert!(tiny.total_samples() <= 1 << 16, "{}", tiny.total_samples());
        assert!(bound.is_finite() && bound > 0.0, "{bound}");
        // At the default tolerance this pixel needs far fewer halvings than it may take, and
        // reaches it.
        let o = Options {
            tolerance: 1e-4,
            ..o
        };
        let (usual, bound) = composite(&inputs, &o, Route::Auto).unwrap();
        assert!(bound <= 1e-4, "{bound}");
        assert!(usual.total_samples() < tiny.total_samples());
    }
}
