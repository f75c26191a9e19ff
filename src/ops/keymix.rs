//! Keymix (Nuke's DeepKeyMix): image A where a flat mask is 1, image B where it is 0. Where the
//! mask is between, the pixel holds the samples of both, A's alphas and colours weighted by the
//! mask `m` and B's by `1 - m`, so that a transparent region of either fades in as the mask
//! moves. Where the mask is 0 or 1 the samples are copied bit for bit, so the flatten of the
//! result there is the flatten of B or of A.

use super::grade::Mask;
use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::validate::ValuePolicy;
use crate::window::Window;

/// A where `mask` is 1, B where it is 0, both weighted in between (see the module docs). The
/// images need the same channels (names and types); the result spans the union of their
/// windows, which the mask's window must hold. A mask value outside 0 to 1 or NaN is refused.
pub fn keymix(a: &DeepImage, b: &DeepImage, mask: Mask) -> Result<DeepImage> {
    let names = |i: &DeepImage| {
        let mut v: Vec<(String, crate::SampleType)> = i
            .channels()
            .iter()
            .map(|c| (c.name.clone(), c.sample_type))
            .collect();
        v.sort();
        v
    };
    if names(a) != names(b) {
        return Err(Error::invalid_argument(
            "keymix: A and B need the same channels (names and types)",
        ));
    }
    if let (Some(ma), Some(mb)) = (a.volume_model(), b.volume_model()) {
        if ma != mb && a.has_volumes() && b.has_volumes() {
            return Err(Error::invalid_argument(format!(
                "keymix: A records the {} volume model and B the {}: read both under one",
                ma.name(),
                mb.name()
            )));
        }
    }
    let window = a.window().union(&b.window());
    let values = mask.values_over(window, "keymix")?;
    // B's channels in A's order.
    let order: Vec<usize> = a
        .channels()
        .iter()
        .map(|c| {
            b.channels()
                .iter()
                .position(|d| d.name == c.name)
                .unwrap_or(0)
        })
        .collect();
    let la = a.layout();
    let weighted = |i: usize| {
        Some(i) == la.alpha
            || la.coloured_alpha.is_some_and(|c| c.contains(&i))
            || la.colours.contains(&i)
    };
    let mut out: Vec<Channel> = a.channels().iter().map(Channel::empty_like).collect();
    let mut offsets = crate::alloc::with_capacity(window.pixel_count()? + 1)?;
    offsets.push(0usize);
    let mut n = 0usize;
    let samples = |img: &DeepImage, x: i32, y: i32| -> std::ops::Range<usize> {
        pixel_index(img.window(), x, y).map_or(0..0, |p| img.offsets()[p]..img.offsets()[p + 1])
    };
    let mut values = values.into_iter();
    for y in window.y_min..=window.y_max {
        for x in window.x_min..=window.x_max {
            let m = values.next().unwrap_or(0.0);
            let m = f64::from(m);
            for (img, weight, map) in [(a, m, None), (b, 1.0 - m, Some(&order))] {
                if weight == 0.0 {
                    continue;
                }
                for s in samples(img, x, y) {
                    for (i, o) in out.iter_mut().enumerate() {
                        let c = &img.channels()[map.map_or(i, |m| m[i])];
                        match (&mut o.data, &c.data) {
                            (ChannelData::Float(d), ChannelData::Float(v)) => {
                                d.push(if weight == 1.0 || !weighted(i) {
                                    v[s]
                                } else {
                                    (f64::from(v[s]) * weight) as f32
                                })
                            }
                            (ChannelData::Uint(d), ChannelData::Uint(v)) => d.push(v[s]),
                            _ => unreachable!("channels checked to match"),
                        }
                    }
                    n += 1;
                }
            }
            offsets.push(n);
        }
    }
    let (img, _) = DeepImage::from_offsets(window, offsets, out, ValuePolicy::Reject)?;
    Ok(img.with_volume_model(a.volume_model().or(b.volume_model())))
}

/// The row-major index of pixel (x, y) in `w`, if it lies there.
fn pixel_index(w: Window, x: i32, y: i32) -> Option<usize> {
    (x >= w.x_min && x <= w.x_max && y >= w.y_min && y <= w.y_max)
        .then(|| (y - w.y_min) as usize * w.width() + (x - w.x_min) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flat::FlatImage;
    use crate::options::Options;
    use crate::test_images::{varied, Channels};

    fn bits(f: &FlatImage, x: i32, y: i32) -> Vec<u32> {
        f.pixel(x, y).iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn a_where_the_mask_is_one_b_where_it_is_zero_both_between() {
        let w = Window::new(0, 0, 5, 4);
        let (a, b) = (
            varied(11, w, Channels::RGBA, true),
            varied(12, w, Channels::RGBA, true),
        );
        let n = w.pixel_count().unwrap();
        let values: Vec<f32> = (0..n).map(|p| [0.0, 1.0, 0.25, 0.5, 1.0][p % 5]).collect();
        let mask_img = FlatImage::new(w, vec!["m".into()], values.clone()).unwrap();
        let mask = Mask {
            image: &mask_img,
            channel: "m",
        };
        let mixed = keymix(&a, &b, mask).unwrap();
        let o = Options::default();
        let (fa, fb, fm) = (
            crate::ops::flatten(&a, &o).unwrap(),
            crate::ops::flatten(&b, &o).unwrap(),
            crate::ops::flatten(&mixed, &o).unwrap(),
        );
        for y in w.y_min..=w.y_max {
            for x in w.x_min..=w.x_max {
                let p = (y * 6 + x) as usize;
                let counts = |i: &DeepImage| i.offsets()[p + 1] - i.offsets()[p];
                match values[p] {
                    1.0 => assert_eq!(bits(&fm, x, y), bits(&fa, x, y)),
                    0.0 => assert_eq!(bits(&fm, x, y), bits(&fb, x, y)),
                    _ => assert_eq!(counts(&mixed), counts(&a) + counts(&b)),
                }
            }
        }
    }

    #[test]
    fn mismatched_channels_masks_and_values_are_refused() {
        let w = Window::new(0, 0, 2, 2);
        let a = varied(1, w, Channels::RGBA, false);
        let c = varied(2, w, Channels::COLOURED, false);
        let ones = FlatImage::new(w, vec!["m".into()], vec![1.0; 9]).unwrap();
        let mask = Mask {
            image: &ones,
            channel: "m",
        };
        assert!(keymix(&a, &c, mask).is_err());
        let small =
            FlatImage::new(Window::new(0, 0, 1, 1), vec!["m".into()], vec![1.0; 4]).unwrap();
        let small_mask = Mask {
            image: &small,
            channel: "m",
        };
        assert!(keymix(&a, &a, small_mask).is_err());
        let bad = FlatImage::new(w, vec!["m".into()], vec![f32::NAN; 9]).unwrap();
        let bad_mask = Mask {
            image: &bad,
            channel: "m",
        };
        assert!(keymix(&a, &a, bad_mask).is_err());
    }
}
