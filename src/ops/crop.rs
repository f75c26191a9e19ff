//! Crops: an image over another data window, smaller, larger or elsewhere. Pixels of the new
//! window outside the old one are empty; samples of pixels outside the new window are
//! dropped; every kept value (ids included) is copied bit for bit, in its order.

use crate::channel::{Channel, ChannelData};
use crate::error::Result;
use crate::flat::{FlatImage, NO_ID};
use crate::image::DeepImage;
use crate::window::Window;
use std::ops::Range;

/// The columns of `window` (as offsets from its `x_min`) that `inside` also holds, and the
/// offset of the first of them in `inside`'s rows; `None` when they share no column.
fn shared_columns(window: Window, inside: Window) -> Option<(Range<usize>, usize)> {
    let lo = window.x_min.max(inside.x_min);
    let hi = window.x_max.min(inside.x_max);
    if window.is_empty() || inside.is_empty() || lo > hi {
        return None;
    }
    let from = (i64::from(lo) - i64::from(window.x_min)) as usize;
    let to = (i64::from(hi) - i64::from(window.x_min)) as usize + 1;
    Some((from..to, (i64::from(lo) - i64::from(inside.x_min)) as usize))
}

/// The input row of output row `y`, if the input holds it.
fn input_row(inside: Window, y: i32) -> Option<usize> {
    (inside.y_min <= y && y <= inside.y_max)
        .then(|| (i64::from(y) - i64::from(inside.y_min)) as usize)
}

/// `image` over `window` (see the module docs).
pub fn crop(image: &DeepImage, window: Window) -> Result<DeepImage> {
    let iw = image.window();
    let columns = shared_columns(window, iw);
    let input = image.offsets();
    // Per output row, the run of input samples it keeps (one run: the row's shared columns).
    let run = |row: usize| -> Option<(Range<usize>, Range<usize>)> {
        let (cols, first) = columns.clone()?;
        let y = window.y_min.checked_add(i32::try_from(row).ok()?)?;
        let r = input_row(iw, y)?;
        let p = r * iw.width() + first;
        Some((cols.clone(), p..p + cols.len()))
    };
    let width = window.width();
    let mut offsets = crate::alloc::with_capacity(window.pixel_count()? + 1)?;
    offsets.push(0usize);
    let mut total = 0usize;
    for row in 0..window.height() {
        match run(row) {
            Some((cols, pixels)) => {
                offsets.extend(std::iter::repeat_n(total, cols.start));
                for p in pixels {
                    total += input[p + 1] - input[p];
                    offsets.push(total);
                }
                offsets.extend(std::iter::repeat_n(total, width - cols.end));
            }
            None => offsets.extend(std::iter::repeat_n(total, width)),
        }
    }
    let samples: Vec<Range<usize>> = (0..window.height())
        .filter_map(run)
        .map(|(_, pixels)| input[pixels.start]..input[pixels.end])
        .filter(|r| !r.is_empty())
        .collect();
    let mut channels = Vec::with_capacity(image.channels().len());
    for c in image.channels() {
        let data = match &c.data {
            ChannelData::Float(v) => ChannelData::Float(gather(v, &samples, total)?),
            ChannelData::Uint(v) => ChannelData::Uint(gather(v, &samples, total)?),
        };
        channels.push(Channel {
            name: c.name.clone(),
            sample_type: c.sample_type,
            data,
        });
    }
    let l = image.layout();
    let has_volumes = image.has_volumes()
        && l.zback.is_some_and(|zb| {
            let (z, zb) = (image.float_at(l.z), image.float_at(zb));
            samples.iter().flat_map(Clone::clone).any(|s| zb[s] > z[s])
        });
    DeepImage::from_parts(window, offsets, channels, has_volumes)
}

/// The values of `v` in `runs`, in order (`total` of them).
fn gather<T: Copy>(v: &[T], runs: &[Range<usize>], total: usize) -> Result<Vec<T>> {
    let mut out = crate::alloc::with_capacity(total)?;
    for r in runs {
        out.extend_from_slice(&v[r.clone()]);
    }
    Ok(out)
}

/// `flat` over `window`: pixels outside `flat` are those of a flatten where nothing is seen
/// (0, with `Z` and `ZBack` +inf and ids [`NO_ID`]); the others keep their values.
pub fn crop_flat(flat: &FlatImage, window: Window) -> Result<FlatImage> {
    let iw = flat.window();
    let names = flat.channel_names();
    let (n, k) = (names.len(), flat.id_names().len());
    let empty: Vec<f32> = names
        .iter()
        .map(|c| match c.as_str() {
            "Z" | "ZBack" => f32::INFINITY,
            _ => 0.0,
        })
        .collect();
    let pixels = window.pixel_count()?;
    let mut data = crate::alloc::with_capacity(pixels * n)?;
    let mut ids = crate::alloc::filled(pixels * k, NO_ID)?;
    for _ in 0..pixels {
        data.extend_from_slice(&empty);
    }
    let columns = shared_columns(window, iw);
    for row in 0..window.height() {
        let Some((cols, first)) = columns.clone() else {
            break;
        };
        let y = i32::try_from(i64::from(window.y_min) + row as i64).ok();
        let Some(r) = y.and_then(|y| input_row(iw, y)) else {
            continue;
        };
        let (to, from) = (row * window.width() + cols.start, r * iw.width() + first);
        let len = cols.len();
        data[to * n..(to + len) * n].copy_from_slice(&flat.data()[from * n..(from + len) * n]);
        ids[to * k..(to + len) * k].copy_from_slice(&flat.ids()[from * k..(from + len) * k]);
    }
    Ok(FlatImage::from_parts(window, names.to_vec(), data).with_ids(flat.id_names().to_vec(), ids))
}
