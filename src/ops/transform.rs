//! Transforms (Nuke's DeepTransform): translations by whole pixels (the samples move bit for
//! bit, the windows shift), by sub-pixel amounts (resampled with a filter of non-negative
//! weights, as `resize` resamples: each output pixel's accumulated functions are the weighted
//! sum of its footprint's, so the flatten of the result is the same translation of the
//! flatten, to float rounding), and in depth (`z · s + t` for `s > 0`: a volume keeps its
//! alpha over its new extent, so the flatten changes in its depth only).

use super::resize::{resample, Filter, Taps};
use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;
use crate::validate::ValuePolicy;
use crate::window::Window;

/// `image` moved by whole pixels: every sample as it was, the window shifted.
pub fn translate(image: &DeepImage, dx: i32, dy: i32) -> Result<DeepImage> {
    let window = shifted(image.window(), dx, dy)?;
    let (img, _) = DeepImage::from_offsets(
        window,
        image.offsets().to_vec(),
        image.channels().to_vec(),
        ValuePolicy::Reject,
    )?;
    Ok(img.with_volume_model(image.volume_model()))
}

/// `w` moved by (dx, dy), refused where a bound would leave the 32-bit range.
fn shifted(w: Window, dx: i32, dy: i32) -> Result<Window> {
    let far = || {
        Error::invalid_argument(format!(
            "a translation by ({dx}, {dy}) leaves the 32-bit pixel range"
        ))
    };
    Ok(Window::new(
        w.x_min.checked_add(dx).ok_or_else(far)?,
        w.y_min.checked_add(dy).ok_or_else(far)?,
        w.x_max.checked_add(dx).ok_or_else(far)?,
        w.y_max.checked_add(dy).ok_or_else(far)?,
    ))
}

/// Along one axis of `len` input pixels from `first`, moved by `d`: the output's first pixel
/// and, per output pixel, the input pixels it takes and their weights (the filter at unit
/// scale, normalised over every tap, taps outside the input dropped: outside is empty).
fn axis(first: i32, len: usize, d: f64, filter: Filter) -> (i64, Vec<Vec<(usize, f64)>>) {
    let reach = filter.radius();
    let lo = (f64::from(first) + d - reach).floor() as i64;
    let hi = (f64::from(first) + len as f64 + d + reach).ceil() as i64;
    let taps = (lo..hi)
        .map(|x| {
            // Output pixel x's centre, in input pixels from the input's first edge.
            let u = x as f64 + 0.5 - d - f64::from(first);
            let (a, b) = (
                (u - reach - 0.5).floor() as i64,
                (u + reach - 0.5).ceil() as i64,
            );
            let all: Vec<(i64, f64)> = (a..=b)
                .map(|i| (i, filter.weight(i as f64 + 0.5 - u).max(0.0)))
                .collect();
            let sum: f64 = all.iter().map(|t| t.1).sum();
            all.into_iter()
                .filter(|&(i, w)| w > 0.0 && i >= 0 && (i as usize) < len && sum > 0.0)
                .map(|(i, w)| (i as usize, w / sum))
                .collect()
        })
        .collect();
    (lo, taps)
}

/// The output window and taps of a translation by (dx, dy) of an image over `w`.
fn plan(w: Window, dx: f64, dy: f64, filter: Filter) -> Result<(Window, Taps)> {
    if !dx.is_finite() || !dy.is_finite() || dx.abs() > 1e9 || dy.abs() > 1e9 {
        return Err(Error::invalid_argument(format!(
            "a translation by ({dx}, {dy}) pixels"
        )));
    }
    if w.is_empty() {
        return Err(Error::invalid_argument(
            "an empty image cannot be translated",
        ));
    }
    let (x0, tx) = axis(w.x_min, w.width(), dx, filter);
    let (y0, ty) = axis(w.y_min, w.height(), dy, filter);
    let bound = |v: i64| {
        i32::try_from(v)
            .map_err(|_| Error::invalid_argument("the translation leaves the 32-bit pixel range"))
    };
    let window = Window::new(
        bound(x0)?,
        bound(y0)?,
        bound(x0 + tx.len() as i64 - 1)?,
        bound(y0 + ty.len() as i64 - 1)?,
    );
    Ok((window, [tx, ty]))
}

/// `image` moved by (dx, dy) pixels, resampled with `filter` (box, triangle or Gaussian: the
/// filters of non-negative weights); whole amounts give [`translate`]'s exact result. Volumes
/// are resampled read linear, as `resize` takes them.
pub fn translate_filtered(
    image: &DeepImage,
    dx: f64,
    dy: f64,
    filter: Filter,
    options: &Options,
) -> Result<DeepImage> {
    if filter.has_negative_lobes() {
        return Err(Error::invalid_argument(
            "a sub-pixel translation takes a filter of non-negative weights (box, triangle, gaussian)",
        ));
    }
    if dx.fract() == 0.0 && dy.fract() == 0.0 && dx.abs() < 2e9 && dy.abs() < 2e9 {
        return translate(image, dx as i32, dy as i32);
    }
    crate::subpixel::refuse_masks(image, options, "a sub-pixel translate")?;
    let (window, taps) = plan(image.window(), dx, dy, filter)?;
    resample(image, window, &taps, options)
}

/// A flat image moved by (dx, dy) pixels with the same weights as [`translate_filtered`]: the
/// reference its flatten equals.
pub fn translate_flat(flat: &FlatImage, dx: f64, dy: f64, filter: Filter) -> Result<FlatImage> {
    let w = flat.window();
    let (window, [tx, ty]) = plan(w, dx, dy, filter)?;
    let n = flat.channel_names().len();
    let mut data = crate::alloc::filled(window.pixel_count()? * n, 0f32)?;
    let mut acc = vec![0f64; n];
    for (oy, wy) in ty.iter().enumerate() {
        for (ox, wx) in tx.iter().enumerate() {
            acc.iter_mut().for_each(|a| *a = 0.0);
            for &(iy, a) in wy {
                for &(ix, b) in wx {
                    let px = &flat.data()[(iy * w.width() + ix) * n..][..n];
                    for (s, v) in acc.iter_mut().zip(px) {
                        *s += a * b * f64::from(*v);
                    }
                }
            }
            let o = (oy * tx.len() + ox) * n;
            for (d, s) in data[o..o + n].iter_mut().zip(&acc) {
                *d = *s as f32;
            }
        }
    }
    FlatImage::new(window, flat.channel_names().to_vec(), data)
}

/// Refuses a depth transform whose scale is not a finite number above 0 (0 would make every
/// sample coincide, a negative scale reverse their order) or whose offset is not finite.
pub(crate) fn check_depth_transform(scale: f64, offset: f64) -> Result<()> {
    if !(scale.is_finite() && scale > 0.0 && offset.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "a depth transform z * {scale} + {offset}: the scale must be a finite number above 0 \
             and the offset finite"
        )));
    }
    Ok(())
}

/// `image` with every depth `z` (and `ZBack`) made `z · scale + offset` (in f64, rounded to
/// f32); alphas and colours as they were. `scale` must be above 0 (a mirror would reverse the
/// samples' order), both finite.
pub fn depth_transform(image: &DeepImage, scale: f64, offset: f64) -> Result<DeepImage> {
    check_depth_transform(scale, offset)?;
    let l = image.layout();
    let mut channels: Vec<Channel> = image.channels().to_vec();
    for (i, c) in channels.iter_mut().enumerate() {
        if i != l.z && Some(i) != l.zback {
            continue;
        }
        if let ChannelData::Float(v) = &mut c.data {
            for z in v.iter_mut() {
                *z = (f64::from(*z) * scale + offset) as f32;
            }
        }
    }
    let (img, _) = DeepImage::from_offsets(
        image.window(),
        image.offsets().to_vec(),
        channels,
        ValuePolicy::Reject,
    )?;
    Ok(img.with_volume_model(image.volume_model()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_images::{varied, Channels};

    fn bits(img: &DeepImage) -> Vec<Vec<u32>> {
        img.channels()
            .iter()
            .map(|c| match &c.data {
                ChannelData::Float(v) => v.iter().map(|x| x.to_bits()).collect(),
                ChannelData::Uint(v) => v.clone(),
            })
            .collect()
    }

    #[test]
    fn whole_pixels_move_every_bit() {
        let img = varied(3, Window::new(-2, 5, 6, 9), Channels::RGBA, true);
        let moved = translate(&img, 7, -11).unwrap();
        assert_eq!(moved.window(), Window::new(5, -6, 13, -2));
        assert_eq!(moved.offsets(), img.offsets());
        assert_eq!(bits(&moved), bits(&img));
        let o = Options::default();
        let same = translate_filtered(&img, 7.0, -11.0, Filter::Triangle, &o).unwrap();
        assert_eq!(bits(&same), bits(&img));
        assert!(translate(&img, i32::MAX, 0).is_err());
    }

    #[test]
    fn sub_pixel_moves_commute_with_flatten() {
        // Point samples: the deep resample is a weighted sum of accumulated functions, so its
        // flatten is the flat translation but for roundings: the deep side stores every output
        // sample's alpha and colours in f32 and tidies the input first, the flat side rounds
        // the flatten and the result; the flattened value is multilinear in the stored values,
        // each coefficient at most the pixel's summed |value| S behind it, so each rounding
        // moves it by at most 2^-24 * 2 * S: within 2^-24 * 2 * max(1, S) * (m + n + 3), m the
        // output pixel's samples, n the input samples of its footprint (as tests/resize_ops.rs).
        let o = Options::default();
        for (seed, filter) in [
            (1, Filter::Triangle),
            (2, Filter::Gaussian),
            (3, Filter::Box),
        ] {
            let img = varied(seed, Window::new(0, 0, 11, 7), Channels::RGBA, false);
            let densest = img.counts().max().unwrap_or(0) as f64;
            let taps = (2.0 * filter.radius()).ceil() + 1.0;
            for (dx, dy) in [(0.5, 0.0), (0.25, -1.75), (-3.3, 2.6)] {
                let deep = translate_filtered(&img, dx, dy, filter, &o).unwrap();
                let flat = translate_flat(&crate::ops::flatten(&img, &o).unwrap(), dx, dy, filter)
                    .unwrap();
                let got = crate::ops::flatten(&deep, &o).unwrap();
                assert_eq!(got.window(), flat.window());
                let mags: Vec<&[f32]> = ["A", "R", "G", "B"]
                    .iter()
                    .map(|c| deep.float(c).unwrap())
                    .collect();
                for name in ["R", "G", "B", "A"] {
                    let (a, b) = (
                        got.channel_index(name).unwrap(),
                        flat.channel_index(name).unwrap(),
                    );
                    let (na, nb) = (got.channel_names().len(), flat.channel_names().len());
                    for p in 0..got.window().pixel_count().unwrap() {
                        let samples = deep.offsets()[p]..deep.offsets()[p + 1];
                        let s = samples
                            .clone()
                            .map(|j| mags.iter().map(|m| f64::from(m[j]).abs()).sum::<f64>())
                            .sum::<f64>()
                            .max(1.0);
                        let n = densest * taps * taps;
                        let bound = 2f64.powi(-24) * 2.0 * s * (samples.len() as f64 + n + 3.0);
                        let (u, v) = (got.data()[p * na + a], flat.data()[p * nb + b]);
                        let diff = (f64::from(u) - f64::from(v)).abs();
                        assert!(diff <= bound, "{name} {dx},{dy} {filter:?}: {u} vs {v}");
                    }
                }
            }
        }
    }

    #[test]
    fn depth_moves_keep_the_flatten_but_its_depth() {
        let img = varied(5, Window::new(0, 0, 5, 5), Channels::RGBA, true);
        let o = Options::default();
        let moved = depth_transform(&img, 2.5, -3.0).unwrap();
        let (a, b) = (
            crate::ops::flatten(&img, &o).unwrap(),
            crate::ops::flatten(&moved, &o).unwrap(),
        );
        let n = a.channel_names().len();
        let z = a.channel_index("Z").unwrap();
        for p in 0..a.window().pixel_count().unwrap() {
            for c in 0..n {
                let (u, v) = (a.data()[p * n + c], b.data()[p * n + c]);
                if c == z {
                    // The front depth of the moved samples: the moved front depth.
                    let want = (f64::from(u) * 2.5 - 3.0) as f32;
                    assert!(u.is_infinite() && v == u || v == want, "{u} -> {v}");
                } else {
                    // The same samples in the same order (a scale above 0 keeps it, and these
                    // depths stay apart in f32): the same bits.
                    assert_eq!(u.to_bits(), v.to_bits(), "channel {c}: {u} vs {v}");
                }
            }
        }
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(depth_transform(&img, bad, 0.0).is_err(), "{bad}");
        }
    }
}
