//! Filtered resize of deep images: worked by hand on two pixels, and the commuting identity
//! `flatten(resize(D)) = resize(flatten(D))` on the shared Balls and Leaves for every filter,
//! shrinking and enlarging; exponential volume samples are refused (linear ones:
//! tests/resize_volumes.rs).
//!
//! Bound of the identity: the deep side stores every output sample's alpha and colours in f32
//! and tidies the input first (each stored once more), the flat side rounds the flatten and
//! the result; the flattened value is multilinear in the stored values, each coefficient at
//! most the pixel's summed |value| S behind it, so each rounding moves it by at most
//! 2⁻²⁴·2·S: 2⁻²⁴·2·max(1, S)·(m + n + 3), m the output pixel's samples and n the input
//! samples of its footprint (bounded by the densest input pixel times the filter's taps),
//! S the summed |alpha| and |colour| of the output pixel's samples.

mod common;

use common::data::data_dir;
use common::volumes::{v, volume_pixel};
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::files::{self, FileOptions, ResizeTo};
use deepcut::ops::{resize, resize_flat, resize_in_frame, Filter, FrameResize};
use deepcut::{Channel, DeepImage, Options, Window};

#[test]
fn two_pixels_boxed_into_one_by_hand() {
    // (0, 0): a point at 1, opaque, R 1; (1, 0): a point at 2, opaque, R 0.5.
    let img = DeepImage::new(
        Window::new(0, 0, 1, 0),
        &[1, 1],
        vec![
            Channel::float("Z", vec![1.0, 2.0]),
            Channel::float("A", vec![1.0, 1.0]),
            Channel::float("R", vec![1.0, 0.5]),
        ],
    )
    .unwrap();
    let o = Options::default();
    let r = resize(&img, 1, 1, Filter::Box, &o).unwrap();
    // Half the pixel stops at 1 (alpha 1/2, colour 1/2), the rest at 2 (all that is left).
    assert_eq!(r.float("Z").unwrap(), [1.0, 2.0]);
    assert_eq!(r.float("A").unwrap(), [0.5, 1.0]);
    assert_eq!(r.float("R").unwrap(), [0.5, 0.5]);
    let f = deepcut::flatten(&r, &o).unwrap();
    assert_eq!(f.value(0, 0, "R"), Some(0.75), "the mean of 1 and 0.5");
    assert_eq!(f.value(0, 0, "A"), Some(1.0));
    // Volumes are refused.
    let vol = volume_pixel(&[v(1.0, 2.0, 0.5, 0.1, 0.1, 0.1)]);
    assert!(resize(&vol, 1, 1, Filter::Box, &o).is_err());
    assert!(resize(&img, 0, 1, Filter::Box, &o).is_err());
}

#[test]
fn resizing_commutes_with_flattening() {
    let Some(d) = data_dir() else { return };
    let o = Options::default();
    let mut checked = 0usize;
    for f in ["Balls.exr", "Leaves.exr"] {
        let path = d.join("openexr-images/v2/LowResLeftView").join(f);
        let img = read_deep_part(&path, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap();
        let (w, h) = (img.window().width(), img.window().height());
        let flat = deepcut::flatten(&img, &o).unwrap();
        for filter in [Filter::Box, Filter::Triangle, Filter::Gaussian] {
            for (ow, oh) in [(w / 2, h / 2), (w / 3 + 1, h / 5), (w / 4 * 3, h + 7)] {
                let r = resize(&img, ow, oh, filter, &o).unwrap();
                let got = deepcut::flatten(&r, &o).unwrap();
                let want = resize_flat(&flat, ow, oh, filter).unwrap();
                assert_eq!(got.window(), want.window());
                let n = got.channel_names().len();
                let names = got.channel_names().to_vec();
                // Input samples a footprint can hold: the densest pixel times the taps.
                let taps = |len: usize, out: usize| {
                    let scale = (len as f64 / out as f64).max(1.0);
                    (2.0 * 1.5 * scale).ceil() + 2.0
                };
                let max_spp = img.counts().max().unwrap_or(0) as f64;
                let reach = max_spp * taps(w, ow) * taps(h, oh);
                let mags: Vec<&[f32]> = ["A", "R", "G", "B"]
                    .iter()
                    .map(|c| r.float(c).unwrap())
                    .collect();
                for (p, (x, y)) in got
                    .data()
                    .chunks_exact(n)
                    .zip(want.data().chunks_exact(n))
                    .enumerate()
                {
                    let samples = r.offsets()[p]..r.offsets()[p + 1];
                    let s = samples
                        .clone()
                        .map(|j| mags.iter().map(|m| f64::from(m[j]).abs()).sum::<f64>())
                        .sum::<f64>()
                        .max(1.0);
                    let bound = 2f64.powi(-24) * 2.0 * s * (samples.len() as f64 + reach + 3.0);
                    for c in 0..n {
                        if names[c] == "Z" {
                            continue;
                        }
                        let diff = (f64::from(x[c]) - f64::from(y[c])).abs();
                        assert!(
                            diff <= bound,
                            "{f} {filter:?} {ow}x{oh} pixel {p} {}: {diff:e} > {bound:e}",
                            names[c]
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    println!("[figures] resize commutes with flatten: {checked} values within the rounding bound");
}

#[test]
fn the_file_call_resizes_as_the_library_does() {
    let Some(d) = data_dir() else { return };
    let tmp = common::tmp::Tmp::new("resize-files");
    let path = d.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let out = tmp.file("half.exr");
    let fo = FileOptions::default();
    let to = ResizeTo::Scale(0.5);
    files::resize(&path, to, Filter::Box, None, &out, &fo, &mut files::quiet()).unwrap();
    let part = read_deep_part(&path, PartSelector::FirstDeep).unwrap();
    let frame = part.header().display_window;
    let img = part.to_image().unwrap();
    let (w, h) = (frame.width(), frame.height());
    let o = Options::default();
    // In the frame of the display window, as oiiotool --resize: half the frame's size.
    let plan = FrameResize::new(
        frame,
        img.window(),
        (w as f64 * 0.5).round() as usize,
        (h as f64 * 0.5).round() as usize,
    )
    .unwrap();
    let lib = resize_in_frame(&img, &plan, Filter::Box, &o).unwrap().image;
    // As the file stores it: each channel in its type.
    let bytes = deepcut::exr::write_deep_to_vec(&lib, &Default::default()).unwrap();
    let want = deepcut::exr::read_deep_bytes(&bytes, PartSelector::FirstDeep).unwrap();
    let got = read_deep_part(&out, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap();
    assert_eq!(got.window(), want.window());
    assert_eq!(got.window(), plan.data);
    assert_eq!(got.offsets(), want.offsets());
    assert!(got.channels() == want.channels());
    let bad = ResizeTo::Scale(-1.0);
    let refused = files::resize(
        &path,
        bad,
        Filter::Box,
        None,
        &out,
        &fo,
        &mut files::quiet(),
    );
    assert_eq!(
        refused.unwrap_err().kind(),
        deepcut::ErrorKind::InvalidArgument
    );
}
