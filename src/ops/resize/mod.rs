//! Filtered resize of deep images. With non-negative weights, the weighted
//! sum of accumulated functions is again an accumulated function: an output pixel's
//! visibility `v(z) = Σ w_k v_k(z)` and colour `c(z) = Σ w_k c_k(z)` over the input pixels of
//! its filter's footprint. Each input pixel (tidied: sorted, coincident samples combined) is
//! read as the steps its functions take at its samples' depths, `Δv = T·α` and `Δc = T·c` with
//! `T` the transmittance in front; an output pixel sums the weighted steps depth by depth and
//! turns them back into samples, `α = Δv / (1 - v)` and `c = Δc / (1 - v)` with `v` what has
//! accumulated in front. So `flatten(resize(D)) = resize(flatten(D))` in exact arithmetic, for
//! any filter of non-negative weights. Volumes read under the linear model rise linearly, so
//! their weighted sum is linear between the footprint's breakpoints and each span is one
//! linear volume (`spans`), exact at every depth; exponential rises sum to no
//! exponential rise, so exponential volumes are refused (compress them to linear pieces first).
//!
//! Filters with negative lobes (Catmull-Rom, Mitchell-Netravali, Lanczos) have no such deep
//! resize: a negative weight would make visibility fall with depth. Their weights are clamped
//! at 0 (and renormalised) for the deep image, and [`resize_with_report`] measures what that
//! costs against the true filter on the flattened image.

mod spans;

use super::tidy;
use crate::channel::{colour_lane, Channel, ChannelData};
use crate::error::{Error, Result};
pub use crate::filter::Filter;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::validate::ValuePolicy;
use crate::window::Window;
use spans::{walk, Scratch as SpanScratch, Steps, Tap};

/// How an axis of the output maps onto the input's: output pixel `o`'s centre lies at
/// `offset + (o + 1/2) · ratio` input pixels from the input data window's first edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Input pixels per output pixel.
    pub ratio: f64,
    /// Where the output's first pixel begins, in input pixels from the input's first edge.
    pub offset: f64,
}

impl Axis {
    /// `out` pixels over the `len` of the input, edge to edge.
    pub fn fit(len: usize, out: usize) -> Axis {
        Axis {
            ratio: len as f64 / out as f64,
            offset: 0.0,
        }
    }
}

/// A resize in the frame of a display window, as `oiiotool --resize` does it: the display
/// window scaled to the new size (its origin kept), the data window's origin scaled with it
/// (rounded down) and its size too (rounded up), and the pixels mapped through the display
/// window's scale, so that the result lines up with plates of the new size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameResize {
    /// The new display window.
    pub display: Window,
    /// The new data window.
    pub data: Window,
    /// How each axis (x, then y) maps onto the input.
    pub axes: [Axis; 2],
}

impl FrameResize {
    /// The resize of an image of data window `data` in `display` to a display window of
    /// `width` × `height` pixels.
    pub fn new(display: Window, data: Window, width: usize, height: usize) -> Result<FrameResize> {
        if display.is_empty() || data.is_empty() {
            return Err(Error::invalid_argument("an empty image cannot be resized"));
        }
        if width == 0 || height == 0 || width > i32::MAX as usize || height > i32::MAX as usize {
            return Err(Error::invalid_argument(format!(
                "a resize to {width} x {height} pixels"
            )));
        }
        // Per axis: the frame's scale, the data's first pixel and its length in the output.
        let axis = |full_min: i32, full: usize, min: i32, len: usize, out: usize| {
            let scale = out as f64 / full as f64;
            let first =
                full_min as i64 + ((min as i64 - full_min as i64) as f64 * scale).floor() as i64;
            let n = ((len as f64 * scale).ceil() as i64).max(1);
            let map = Axis {
                ratio: 1.0 / scale,
                offset: (first - full_min as i64) as f64 / scale + full_min as f64 - min as f64,
            };
            (first, n, map)
        };
        let (x, w, ax) = axis(
            display.x_min,
            display.width(),
            data.x_min,
            data.width(),
            width,
        );
        let (y, h, ay) = axis(
            display.y_min,
            display.height(),
            data.y_min,
            data.height(),
            height,
        );
        let fits = |first: i64, n: i64| {
            i32::try_from(first).is_ok() && i32::try_from(first + n - 1).is_ok()
        };
        let dx = display.x_min as i64 + width as i64 - 1;
        let dy = display.y_min as i64 + height as i64 - 1;
        if !fits(x, w) || !fits(y, h) || i32::try_from(dx).is_err() || i32::try_from(dy).is_err() {
            return Err(Error::invalid_argument(format!(
                "a resize to {width} x {height} pixels leaves 32-bit pixel coordinates"
            )));
        }
        Ok(FrameResize {
            display: Window::new(display.x_min, display.y_min, dx as i32, dy as i32),
            data: Window::new(x as i32, y as i32, (x + w - 1) as i32, (y + h - 1) as i32),
            axes: [ax, ay],
        })
    }
}

/// For each of `out` output pixels along an axis of `len` input pixels mapped by `map`: the
/// input pixels it takes and their weights, summing to 1: the filter's own weights when
/// `signed`, else with negative weights clamped at 0 (the same for a filter without negative
/// lobes).
fn axis_weights(
    len: usize,
    out: usize,
    map: Axis,
    filter: Filter,
    signed: bool,
) -> Vec<Vec<(usize, f64)>> {
    let ratio = map.ratio;
    let scale = ratio.max(1.0);
    let reach = filter.radius() * scale;
    (0..out)
        .map(|o| {
            let u = map.offset + (o as f64 + 0.5) * ratio;
            let lo = (u - reach - 0.5).floor().max(0.0) as usize;
            let hi = ((u + reach - 0.5).ceil().max(0.0) as usize).min(len - 1);
            let mut taps: Vec<(usize, f64)> = (lo..=hi)
                .map(|i| (i, filter.weight((i as f64 + 0.5 - u) / scale)))
                .map(|(i, w)| (i, if signed { w } else { w.max(0.0) }))
                .filter(|&(_, w)| w != 0.0)
                .collect();
            let sum: f64 = taps.iter().map(|t| t.1).sum();
            if taps.is_empty() || sum <= 0.0 {
                // Nearest, when a narrow filter falls between centres.
                taps.clear();
                taps.push((((u - 0.5).round().max(0.0) as usize).min(len - 1), 1.0));
                return taps;
            }
            taps.iter_mut().for_each(|t| t.1 /= sum);
            taps
        })
        .collect()
}

fn check_size(image_window: Window, width: usize, height: usize) -> Result<Window> {
    if width == 0 || height == 0 || width > i32::MAX as usize || height > i32::MAX as usize {
        return Err(Error::invalid_argument(format!(
            "a resize to {width} x {height} pixels"
        )));
    }
    if image_window.is_empty() {
        return Err(Error::invalid_argument("an empty image cannot be resized"));
    }
    let w = image_window;
    Ok(Window::new(
        w.x_min,
        w.y_min,
        (w.x_min as i64 + width as i64 - 1).min(i32::MAX as i64) as i32,
        (w.y_min as i64 + height as i64 - 1).min(i32::MAX as i64) as i32,
    ))
}

/// `flat` resized to `width` × `height` pixels with `filter`, negative lobes and all (the
/// data window keeps its origin): the reference the deep resize commutes with.
pub fn resize_flat(
    flat: &FlatImage,
    width: usize,
    height: usize,
    filter: Filter,
) -> Result<FlatImage> {
    let w = flat.window();
    let out = check_size(w, width, height)?;
    let axes = [Axis::fit(w.width(), width), Axis::fit(w.height(), height)];
    resize_flat_mapped(flat, out, axes, filter)
}

/// [`resize_flat`] onto the data window `out`, each axis mapped by `axes`.
fn resize_flat_mapped(
    flat: &FlatImage,
    out: Window,
    axes: [Axis; 2],
    filter: Filter,
) -> Result<FlatImage> {
    let w = flat.window();
    let (width, height) = (out.width(), out.height());
    let (wx, wy) = (
        axis_weights(w.width(), width, axes[0], filter, true),
        axis_weights(w.height(), height, axes[1], filter, true),
    );
    let n = flat.channel_names().len();
    let mut data = crate::alloc::filled(width * height * n, 0f32)?;
    let mut acc = vec![0f64; n];
    for (oy, ty) in wy.iter().enumerate() {
        for (ox, tx) in wx.iter().enumerate() {
            acc.iter_mut().for_each(|a| *a = 0.0);
            for &(iy, a) in ty {
                for &(ix, b) in tx {
                    let px = &flat.data()[(iy * w.width() + ix) * n..][..n];
                    for (s, v) in acc.iter_mut().zip(px) {
                        *s += a * b * f64::from(*v);
                    }
                }
            }
            let o = (oy * width + ox) * n;
            for (d, s) in data[o..o + n].iter_mut().zip(&acc) {
                *d = *s as f32;
            }
        }
    }
    Ok(FlatImage::from_parts(
        out,
        flat.channel_names().to_vec(),
        data,
    ))
}

/// A deep resize and the error its clamped weights introduce.
#[derive(Clone, Debug, PartialEq)]
pub struct Resized {
    /// The resized deep image, as [`resize`] gives it.
    pub image: DeepImage,
    /// The largest |difference|, over every output pixel and flattened channel but depths,
    /// between the flattened result and [`resize_flat`] (the true filter) of the flattened
    /// input; 0 when no weight was negative (a filter without negative lobes, or one that
    /// samples none of them, such as Catmull-Rom at the same size), the deep resize being exact.
    pub clamp_error: f64,
}

/// [`resize`] with the error of clamping negative weights measured (see [`Resized`]).
pub fn resize_with_report(
    image: &DeepImage,
    width: usize,
    height: usize,
    filter: Filter,
    options: &Options,
) -> Result<Resized> {
    let w = image.window();
    let out = check_size(w, width, height)?;
    let axes = [Axis::fit(w.width(), width), Axis::fit(w.height(), height)];
    report_mapped(image, out, axes, filter, options)
}

/// [`resize_with_report`] in the frame of the display window `frame` (see [`FrameResize`]).
pub fn resize_in_frame(
    image: &DeepImage,
    frame: &FrameResize,
    filter: Filter,
    options: &Options,
) -> Result<Resized> {
    report_mapped(image, frame.data, frame.axes, filter, options)
}

/// The resize onto `out` through `axes`, with the error of its clamped weights.
fn report_mapped(
    image: &DeepImage,
    out: Window,
    axes: [Axis; 2],
    filter: Filter,
    options: &Options,
) -> Result<Resized> {
    crate::subpixel::refuse_masks(image, options, "resize")?;
    let resized = resize_mapped(image, out, axes, filter, options)?;
    let w = image.window();
    let negative = |len: usize, out: usize, map: Axis| {
        axis_weights(len, out, map, filter, true)
            .iter()
            .flatten()
            .any(|t| t.1 < 0.0)
    };
    let (width, height) = (out.width(), out.height());
    if !filter.has_negative_lobes()
        || !(negative(w.width(), width, axes[0]) || negative(w.height(), height, axes[1]))
    {
        // No weight was clamped: the deep resize is exact.
        return Ok(Resized {
            image: resized,
            clamp_error: 0.0,
        });
    }
    let got = super::flatten(&resized, options)?;
    let want = resize_flat_mapped(&super::flatten(image, options)?, out, axes, filter)?;
    let n = got.channel_names().len();
    let mut clamp_error = 0f64;
    for (c, name) in got.channel_names().iter().enumerate() {
        if matches!(name.as_str(), "Z" | "ZBack") {
            continue;
        }
        let Some(k) = want.channel_index(name) else {
            continue;
        };
        for (a, b) in got.data().chunks_exact(n).zip(want.data().chunks_exact(n)) {
            clamp_error = clamp_error.max((f64::from(a[c]) - f64::from(b[k])).abs());
        }
    }
    Ok(Resized {
        image: resized,
        clamp_error,
    })
}

/// `image` resized to `width` × `height` pixels with `filter` (see the module docs; negative
/// weights clamped at 0); the data window keeps its origin. Volume samples are resized when
/// the image is read linear (each span of the footprint one linear volume, exact at every
/// depth: `spans`); exponential volumes are refused.
pub fn resize(
    image: &DeepImage,
    width: usize,
    height: usize,
    filter: Filter,
    options: &Options,
) -> Result<DeepImage> {
    let w = image.window();
    let out = check_size(w, width, height)?;
    let axes = [Axis::fit(w.width(), width), Axis::fit(w.height(), height)];
    crate::subpixel::refuse_masks(image, options, "resize")?;
    resize_mapped(image, out, axes, filter, options)
}

/// [`resize`] onto the data window `out_window`, each axis mapped by `axes`.
fn resize_mapped(
    image: &DeepImage,
    out_window: Window,
    axes: [Axis; 2],
    filter: Filter,
    options: &Options,
) -> Result<DeepImage> {
    let (width, height) = (out_window.width(), out_window.height());
    let iw = image.window();
    let taps = [
        axis_weights(iw.width(), width, axes[0], filter, false),
        axis_weights(iw.height(), height, axes[1], filter, false),
    ];
    resample(image, out_window, &taps, options)
}

/// For each output pixel along x and along y, the input pixels (indices from the input's data
/// window's first edge) it takes and their weights, all non-negative.
pub(crate) type Taps = [Vec<Vec<(usize, f64)>>; 2];

/// `image` resampled over `out_window` with the weights `taps` (one list per output column,
/// then per output row): each output pixel's accumulated functions are the weighted sum of its
/// footprint's. The engine of resizes and of sub-pixel translations.
pub(crate) fn resample(
    image: &DeepImage,
    out_window: Window,
    taps: &Taps,
    options: &Options,
) -> Result<DeepImage> {
    let (width, height) = (out_window.width(), out_window.height());
    let t = tidy(image, options)?;
    let spans = t.has_volumes();
    if spans && t.model_under(options) != Model::Linear {
        return Err(Error::unsupported(
            "resizing exponential volumes: a weighted sum of exponential rises is no exponential \
             volume; read the image linear (--model linear) or compress it first (compress \
             records the linear model, within its tolerance)",
        ));
    }
    let l = t.layout().clone();
    // Alpha channels (each its own lane) and, per float channel, the alpha it follows.
    let mut alphas: Vec<usize> = l.alpha.into_iter().collect();
    alphas.extend(l.coloured_alpha.into_iter().flatten());
    if alphas.is_empty() {
        return Err(Error::invalid_argument("resizing needs an alpha channel"));
    }
    let follows = |name: &str| -> usize {
        let lane = colour_lane(name);
        match (lane, l.coloured_alpha, l.alpha) {
            (k, Some(c), _) if k > 0 => alphas.iter().position(|&a| a == c[k - 1]).unwrap_or(0),
            (_, _, Some(a)) => alphas.iter().position(|&x| x == a).unwrap_or(0),
            _ => 0,
        }
    };
    let colours: Vec<(usize, usize)> = l
        .colours
        .iter()
        .map(|&i| (i, follows(&t.channels()[i].name)))
        .collect();
    let floats = |i: usize| match &t.channels()[i].data {
        ChannelData::Float(v) => v.as_slice(),
        ChannelData::Uint(_) => &[],
    };
    let z = floats(l.z);
    let zback = l.zback.map_or(z, floats);
    let (na, nc) = (alphas.len(), colours.len());
    // Every input sample's steps: Δv per alpha lane, Δc per colour.
    let total = t.total_samples();
    let mut dv = crate::alloc::filled(total * na, 0f64)?;
    let mut dc = crate::alloc::filled(total * nc, 0f64)?;
    let mut trans = vec![1f64; na];
    for w in t.offsets().windows(2) {
        trans.iter_mut().for_each(|x| *x = 1.0);
        for s in w[0]..w[1] {
            for (k, &a) in alphas.iter().enumerate() {
                dv[s * na + k] = trans[k] * f64::from(floats(a)[s]);
            }
            for (k, &(c, lane)) in colours.iter().enumerate() {
                dc[s * nc + k] = trans[lane] * f64::from(floats(c)[s]);
            }
            for (k, &a) in alphas.iter().enumerate() {
                trans[k] *= 1.0 - f64::from(floats(a)[s]);
            }
        }
    }
    let iw = t.window();
    let [wx, wy] = taps;
    debug_assert!(wx.len() == width && wy.len() == height);
    // Output pixels one after the other: gather the footprint's samples, sort them by depth,
    // and walk them (`spans`): equal depths sum, spans become linear volumes.
    let mut offsets = crate::alloc::with_capacity(width * height + 1)?;
    offsets.push(0usize);
    let mut out_z: Vec<f32> = Vec::new();
    let mut out_zb: Vec<f32> = Vec::new();
    let colour_lanes: Vec<usize> = colours.iter().map(|&(_, lane)| lane).collect();
    let steps = Steps {
        dv: &dv,
        dc: &dc,
        lanes: na,
        colour_lanes: &colour_lanes,
    };
    let mut taps: Vec<Tap> = Vec::new();
    let mut span_scratch = SpanScratch::default();
    let mut out_a: Vec<Vec<f32>> = vec![Vec::new(); na];
    let mut out_c: Vec<Vec<f32>> = vec![Vec::new(); nc];
    let id_channels: Vec<usize> = l.ids.clone();
    let mut out_ids: Vec<Vec<u32>> = vec![Vec::new(); id_channels.len()];
    for ty in wy {
        for tx in wx {
            taps.clear();
            for &(iy, a) in ty {
                for &(ix, b) in tx {
                    let p = iy * iw.width() + ix;
                    taps.extend((t.offsets()[p]..t.offsets()[p + 1]).map(|s| Tap {
                        z: z[s],
                        zb: zback[s],
                        sample: s,
                        weight: a * b,
                    }));
                }
            }
            taps.sort_by(|x, y| x.z.total_cmp(&y.z).then(x.sample.cmp(&y.sample)));
            walk(&taps, &steps, &mut span_scratch, |e| {
                out_z.push(e.z);
                out_zb.push(e.zb);
                for (o, &a) in out_a.iter_mut().zip(e.alpha) {
                    o.push(a as f32);
                }
                for (o, &c) in out_c.iter_mut().zip(e.colour) {
                    o.push(c as f32);
                }
                for (k, &ch) in id_channels.iter().enumerate() {
                    if let ChannelData::Uint(ids) = &t.channels()[ch].data {
                        out_ids[k].push(ids[e.source]);
                    }
                }
            });
            offsets.push(out_z.len());
        }
    }
    let mut channels = Vec::with_capacity(t.channels().len());
    for (i, c) in t.channels().iter().enumerate() {
        let data = if i == l.z {
            ChannelData::Float(std::mem::take(&mut out_z))
        } else if Some(i) == l.zback && spans {
            ChannelData::Float(std::mem::take(&mut out_zb))
        } else if let Some(k) = alphas.iter().position(|&a| a == i) {
            ChannelData::Float(std::mem::take(&mut out_a[k]))
        } else if let Some(k) = colours.iter().position(|&(ch, _)| ch == i) {
            ChannelData::Float(std::mem::take(&mut out_c[k]))
        } else if let Some(k) = id_channels.iter().position(|&ch| ch == i) {
            ChannelData::Uint(std::mem::take(&mut out_ids[k]))
        } else {
            // ZBack of point samples: their Z.
            continue;
        };
        channels.push(Channel {
            name: c.name.clone(),
            sample_type: c.sample_type,
            data,
        });
    }
    let (img, _) = DeepImage::from_offsets(out_window, offsets, channels, ValuePolicy::Reject)?;
    Ok(img.with_volume_model(image.volume_model()))
}
