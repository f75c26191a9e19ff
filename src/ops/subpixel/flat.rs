//! Flat results per subpixel: each class of subpixels covered by the same samples is
//! composited once through the engine (in f64), the classes weighted into the pixel, and the
//! pixel's depth and ids taken over its subpixels; into a flat image or a caller's buffer.

use super::gather::{class_images, classes, Masked, Sample};
use super::weights::{weight_of, weights};
use crate::engine::flat_out::{self, pixel_detail, FlatTarget, PixelDetail};
use crate::engine::Part;
use crate::error::Result;
use crate::filter::Filter;
use crate::flat::{FlatImage, NO_ID};
use crate::image::DeepImage;
use crate::options::{DepthMode, Options, Subpixel};
use crate::window::Window;

/// The flat channels of a result: names, where `A` is (alpha lanes follow it up to `Z`, the
/// last), and the id channels' names.
pub(super) struct Layout<'a> {
    pub names: &'a [String],
    pub ids: &'a [String],
}

impl Layout<'_> {
    fn alpha(&self) -> usize {
        self.names.iter().position(|n| n == "A").unwrap_or(0)
    }
}

/// What one pixel composited per subpixel gives: one f64 per flat channel (depth last) and
/// one id per id channel.
pub(super) struct PixelOut {
    pub values: Vec<f64>,
    pub ids: Vec<u32>,
}

/// Composites pixel (`x`, `y`) of `masked`'s inputs per subpixel (see the module docs), in
/// `layout`'s channels. Subpixels weigh in by `filter`. Depth over the subpixels: `Front` the
/// nearest of theirs, `Opaque` the furthest (`+inf` when one never becomes opaque),
/// `Weighted` their depths weighted by filter weight times alpha. The ids are those of the
/// front-most seen sample over the subpixels (ties: the larger class, then the lower one).
pub(super) fn pixel(
    masked: &Masked,
    x: i32,
    y: i32,
    filter: Filter,
    options: &Options,
    layout: &Layout,
    samples: &mut Vec<Sample>,
) -> Result<PixelOut> {
    masked.gather(x, y, samples);
    let w = weights(filter);
    let n = layout.names.len();
    let depth_at = n - 1;
    let alpha_at = layout.alpha();
    let mut values = vec![0.0f64; n];
    let mut ids = vec![NO_ID; layout.ids.len()];
    let (mut front, mut opaque, mut weighted, mut weight_sum) =
        (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
    let mut best: Option<(f32, f64)> = None;
    let mut any_empty = false;
    for class in classes(samples) {
        let cw = weight_of(&w, class);
        let images = class_images(masked, samples, class)?;
        if !images.iter().any(|(_, p)| *p == Part::Element) {
            any_empty = true;
            continue;
        }
        let refs: Vec<(&DeepImage, Part)> = images.iter().map(|(i, p)| (i, *p)).collect();
        let d: PixelDetail = pixel_detail(&refs, 0, 0, options)?;
        let get = |name: &str| d.channels.iter().position(|c| c == name);
        let a = get("A").map_or(0.0, |i| d.values[i]);
        for (k, name) in layout.names[..depth_at].iter().enumerate() {
            let v = match get(name) {
                Some(i) => d.values[i],
                // An alpha lane the class's inputs lack falls back to `A`, as a composite's
                // plan does; a colour they lack is 0.
                None if k > alpha_at => a,
                None => 0.0,
            };
            values[k] += cw * v;
        }
        let z = *d.values.last().unwrap_or(&f64::INFINITY);
        front = front.min(z);
        opaque = opaque.max(z);
        if z.is_finite() {
            weighted += cw * a * z;
            weight_sum += cw * a;
        }
        if d.id_depth.is_finite()
            && best.is_none_or(|(bz, bw)| d.id_depth < bz || (d.id_depth == bz && cw > bw))
        {
            best = Some((d.id_depth, cw));
            for (o, name) in ids.iter_mut().zip(layout.ids) {
                *o = d
                    .id_names
                    .iter()
                    .position(|n| n == name)
                    .map_or(NO_ID, |i| d.ids[i]);
            }
        }
    }
    values[depth_at] = match options.depth {
        DepthMode::Front => front,
        DepthMode::Opaque if any_empty => f64::INFINITY,
        DepthMode::Opaque => opaque,
        DepthMode::Weighted if weight_sum > 0.0 => weighted / weight_sum,
        DepthMode::Weighted => f64::INFINITY,
    };
    Ok(PixelOut { values, ids })
}

/// The pixels of `window` whose samples have partial masks or flags, each with what it
/// composites to per subpixel in `layout`'s channels (rows in parallel).
fn special_pixels(
    masked: &Masked,
    window: Window,
    filter: Filter,
    options: &Options,
    layout: &Layout,
) -> Result<Vec<(i32, i32, PixelOut)>> {
    if window.is_empty() {
        return Ok(Vec::new());
    }
    let rows: Vec<i32> = (window.y_min..=window.y_max).collect();
    let found = crate::parallel::try_map(options.threads, rows, Vec::new, |samples, y| {
        let mut out = Vec::new();
        for x in window.x_min..=window.x_max {
            if masked.special(x, y) {
                out.push((x, y, pixel(masked, x, y, filter, options, layout, samples)?));
            }
        }
        Ok::<_, crate::Error>(out)
    })?;
    Ok(found.into_iter().flatten().collect())
}

/// `flat`, the composite of `inputs` (through the engine, without regard to masks), with
/// every pixel whose samples have partial masks or flags composited per subpixel instead.
pub(crate) fn refine(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    mut flat: FlatImage,
) -> Result<FlatImage> {
    let Subpixel::On(filter) = options.subpixel else {
        return Ok(flat);
    };
    let Some(masked) = Masked::new(inputs, options) else {
        return Ok(flat);
    };
    let window = flat.window();
    let layout = Layout {
        names: flat.channel_names(),
        ids: flat.id_names(),
    };
    let found = special_pixels(&masked, window, filter, options, &layout)?;
    for (x, y, out) in found {
        let (values, ids) = flat.pixel_mut(window.index(x, y).expect("inside"));
        for (o, v) in values.iter_mut().zip(&out.values) {
            *o = *v as f32;
        }
        ids.copy_from_slice(&out.ids);
    }
    Ok(flat)
}

/// `target`, holding the composite of `inputs` by the engine (without regard to masks), with
/// every pixel of its window whose samples have partial masks or flags composited per
/// subpixel instead: the values [`refine`] gives there.
pub(crate) fn refine_into(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    target: &mut FlatTarget,
) -> Result<()> {
    let Subpixel::On(filter) = options.subpixel else {
        return Ok(());
    };
    let Some(masked) = Masked::new(inputs, options) else {
        return Ok(());
    };
    let names = flat_out::channels(inputs)?;
    let layout = Layout {
        names: &names,
        ids: &[],
    };
    let window = masked.window().intersection(&target.window);
    for (x, y, out) in special_pixels(&masked, window, filter, options, &layout)? {
        let values: Vec<f32> = out.values.iter().map(|v| *v as f32).collect();
        flat_out::put_pixel(target, x, y, &names, &values);
    }
    Ok(())
}

/// Pixel (`x`, `y`) of `inputs` per subpixel in the flat channels `names`, when its samples
/// have partial masks or flags (`None`: the engine's pixel stands).
pub(crate) fn refine_pixel(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    x: i32,
    y: i32,
    names: &[String],
) -> Result<Option<Vec<f64>>> {
    let Subpixel::On(filter) = options.subpixel else {
        return Ok(None);
    };
    let Some(masked) = Masked::new(inputs, options) else {
        return Ok(None);
    };
    if !masked.special(x, y) {
        return Ok(None);
    }
    let layout = Layout { names, ids: &[] };
    let out = pixel(&masked, x, y, filter, options, &layout, &mut Vec::new())?;
    Ok(Some(out.values))
}
