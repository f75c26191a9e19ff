//! Composites into a caller's buffer (`deepcut::ops::FlatTarget`) on the shared LowRes files:
//! every value the one `composite_flat` gives, bit for bit in f32 and rounded to nearest even
//! in f16, under both volume models, both kinds of coincidence policy and every depth mode,
//! for windows larger than, smaller than and offset from the images', RGBA-interleaved and
//! planar; empty pixels left as they were with `keep_empty`; bad layouts refused.

mod common;

use common::data::data_dir;
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::ops::{
    composite_flat, crop, cutout, cutout_into, flatten, flatten_into, merge_flat, merge_flat_into,
    FlatData, FlatTarget, TargetChannel,
};
use deepcut::{Coincidence, DeepImage, DepthMode, ErrorKind, FlatImage, Model, Options, Part};
use deepcut::{Error, Window};
use half::f16;

/// Balls, Leaves and Trunks, or `None` (said) when the data is absent.
fn lowres() -> Option<[DeepImage; 3]> {
    let dir = data_dir()?.join("openexr-images/v2/LowResLeftView");
    let read = |n: &str| {
        read_deep_part(dir.join(format!("{n}.exr")), PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap()
    };
    Some([read("Balls"), read("Leaves"), read("Trunks")])
}

/// The options the results are compared under.
fn every_option() -> Vec<Options> {
    let mut all = Vec::new();
    for model in [Model::Exponential, Model::Linear] {
        for coincidence in [Coincidence::Symmetric, Coincidence::Ordered] {
            for depth in [DepthMode::Front, DepthMode::Opaque, DepthMode::Weighted] {
                all.push(Options {
                    model,
                    coincidence,
                    depth,
                    threads: 2,
                    ..Options::default()
                });
            }
        }
    }
    all
}

/// An RGBA-interleaved or planar target of `names` over `window`, filled with `fill`.
struct Buffer<T> {
    window: Window,
    data: Vec<T>,
    planar: bool,
    names: Vec<String>,
}

impl<T: Copy> Buffer<T> {
    fn new(window: Window, names: &[&str], planar: bool, fill: T) -> Self {
        let n = window.width() * window.height() * names.len();
        Buffer {
            window,
            data: vec![fill; n],
            planar,
            names: names.iter().map(|s| s.to_string()).collect(),
        }
    }

    fn target<'a>(&'a mut self, keep_empty: bool) -> FlatTarget<'a>
    where
        FlatData<'a>: From<&'a mut Vec<T>>,
    {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let t = if self.planar {
            FlatTarget::planar(self.window, &mut self.data, &names)
        } else {
            FlatTarget::interleaved(self.window, &mut self.data, &names)
        };
        t.with_keep_empty(keep_empty)
    }

    /// Channel `k` of (`x`, `y`).
    fn at(&self, x: i32, y: i32, k: usize) -> T {
        let (w, h, n) = (self.window.width(), self.window.height(), self.names.len());
        let p = (y - self.window.y_min) as usize * w + (x - self.window.x_min) as usize;
        self.data[if self.planar {
            k * w * h + p
        } else {
            p * n + k
        }]
    }
}

/// What a target holds at (`x`, `y`) for channel `name` (index `c` of `flat`, if it has it),
/// from the flat composite: its value inside its window, the empty value outside, 0 for a
/// channel it lacks.
fn wanted(flat: &FlatImage, x: i32, y: i32, name: &str, c: Option<usize>) -> f32 {
    match c {
        None => 0.0,
        Some(c) => flat
            .get(x, y, c)
            .unwrap_or(if name == "Z" { f32::INFINITY } else { 0.0 }),
    }
}

/// True when one of `inputs` has a sample at (`x`, `y`).
fn has_samples(inputs: &[&DeepImage], x: i32, y: i32) -> bool {
    inputs.iter().any(|img| {
        img.window()
            .index(x, y)
            .is_some_and(|p| img.offsets()[p + 1] > img.offsets()[p])
    })
}

/// `into` (an operation into a target) against `flat` (its flat result), f32 and f16, with
/// and without `keep_empty`: over a window larger than the result's, interleaved in RGBA
/// order and in the result's own, and with `every_layout` also over smaller and offset
/// windows, and planar in the result's order with a channel it lacks.
fn assert_into(
    flat: &FlatImage,
    inputs: &[&DeepImage],
    into: &dyn Fn(&mut FlatTarget) -> deepcut::Result<()>,
    every_layout: bool,
    what: &str,
) {
    let w = flat.window();
    let mut windows = vec![(
        "larger",
        Window::new(w.x_min - 9, w.y_min - 4, w.x_max + 13, w.y_max + 6),
    )];
    let rgbaz = ["R", "G", "B", "A", "Z"];
    let own: Vec<&str> = flat.channel_names().iter().map(String::as_str).collect();
    let mut other = own.clone();
    other.insert(1, "Q");
    // RGBA order, and the composite's own (written in place).
    let mut layouts = vec![(&rgbaz[..], false), (&own[..], false)];
    if every_layout {
        windows.push((
            "smaller",
            Window::new(w.x_min + 20, w.y_min + 11, w.x_max - 30, w.y_max - 7),
        ));
        windows.push((
            "offset",
            Window::new(w.x_min + 100, w.y_min - 50, w.x_max + 100, w.y_max - 50),
        ));
        layouts.push((&other[..], true));
    }
    let sentinel = -3.25f32;
    for (which, window) in windows {
        for &(names, planar) in &layouts {
            let index: Vec<Option<usize>> = names.iter().map(|n| flat.channel_index(n)).collect();
            for keep_empty in [false, true] {
                let mut f = Buffer::new(window, names, planar, sentinel);
                into(&mut f.target(keep_empty)).unwrap();
                let mut h = Buffer::new(window, names, planar, f16::from_f32(sentinel));
                into(&mut h.target(keep_empty)).unwrap();
                for y in window.y_min..=window.y_max {
                    for x in window.x_min..=window.x_max {
                        let kept = keep_empty && !has_samples(inputs, x, y);
                        for (k, name) in names.iter().enumerate() {
                            let want = if kept {
                                sentinel
                            } else {
                                wanted(flat, x, y, name, index[k])
                            };
                            let (got, got_half) = (f.at(x, y, k), h.at(x, y, k));
                            assert!(
                                got.to_bits() == want.to_bits()
                                    && got_half.to_bits() == f16::from_f32(want).to_bits(),
                                "{what}, {which} window, planar {planar}, keep {keep_empty}: \
                                 ({x}, {y}) {name}: {got} and {got_half}, want {want}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn into_is_the_flat_result_on_the_lowres_files() {
    let Some([balls, leaves, trunks]) = lowres() else {
        return;
    };
    for options in every_option() {
        let what = format!("{options:?}");
        let all = [&balls, &leaves, &trunks];
        let every_layout = options == every_option()[0];
        assert_into(
            &flatten(&balls, &options).unwrap(),
            &[&balls],
            &|t| flatten_into(&balls, &options, t),
            every_layout,
            &format!("flatten of Balls, {what}"),
        );
        assert_into(
            &merge_flat(&all, &options).unwrap(),
            &all,
            &|t| merge_flat_into(&all, &options, t),
            every_layout,
            &format!("merge, {what}"),
        );
        assert_into(
            &cutout(&trunks, &[&balls, &leaves], &options).unwrap(),
            &all,
            &|t| cutout_into(&trunks, &[&balls, &leaves], &options, t),
            every_layout,
            &format!("cutout of Trunks, {what}"),
        );
    }
}

#[test]
fn a_sparse_frame_touches_only_its_pixels() {
    let Some([_, _, trunks]) = lowres() else {
        return;
    };
    // Trunks in the middle of a 1920 x 1080 frame.
    let frame = Window::new(-448, -252, 1471, 827);
    let sparse = crop(&trunks, frame).unwrap();
    let flat = composite_flat(&[(&sparse, Part::Element)], &Options::default()).unwrap();
    assert_eq!(flat.window(), frame);
    let names = ["R", "G", "B", "A", "Z"];
    let mut buffer = Buffer::new(frame, &names, false, f32::NAN);
    flatten_into(&sparse, &Options::default(), &mut buffer.target(true)).unwrap();
    let index: Vec<Option<usize>> = names.iter().map(|n| flat.channel_index(n)).collect();
    let mut written = 0;
    for y in frame.y_min..=frame.y_max {
        for x in frame.x_min..=frame.x_max {
            let here = has_samples(&[&sparse], x, y);
            written += usize::from(here);
            for (k, name) in names.iter().enumerate() {
                let got = buffer.at(x, y, k);
                match here {
                    true => {
                        assert_eq!(got.to_bits(), wanted(&flat, x, y, name, index[k]).to_bits())
                    }
                    false => assert!(got.is_nan(), "({x}, {y}) {name} was written"),
                }
            }
        }
    }
    assert!(written > 0 && written < frame.width() * frame.height() / 4);
}

#[test]
fn bad_layouts_are_refused() {
    let img = common::pixel(&[common::s(1.0, 0.5, 0.25, 0.25, 0.25)]);
    let w = Window::new(0, 0, 1, 1);
    let run = |len: usize, xs: isize, ys: isize, offsets: &[isize]| -> Result<(), Error> {
        let mut data = vec![0.0f32; len];
        let channels = offsets
            .iter()
            .zip(["R", "A", "Z"])
            .map(|(&offset, n)| TargetChannel {
                name: n.into(),
                offset,
            })
            .collect();
        let mut t = FlatTarget {
            window: w,
            data: FlatData::F32(&mut data),
            origin: 0,
            x_stride: xs,
            y_stride: ys,
            channels,
            keep_empty: false,
        };
        flatten_into(&img, &Options::default(), &mut t)
    };
    assert!(run(12, 3, 6, &[0, 1, 2]).is_ok());
    for (what, len, xs, ys, offsets) in [
        ("too short", 11, 3, 6, &[0, 1, 2][..]),
        ("aliased channels", 12, 3, 6, &[0, 2, 2][..]),
        ("aliased pixels", 12, 1, 6, &[0, 1, 2][..]),
        ("aliased rows", 12, 3, 3, &[0, 1, 2][..]),
        ("negative reach", 12, -3, 6, &[0, 1, 2][..]),
    ] {
        let e = run(len, xs, ys, offsets).expect_err(what);
        assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{what}: {e}");
    }
}
