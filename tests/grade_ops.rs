//! Grade by depth and keymix on the shared LowRes scene, through the file calls and in memory:
//! a grade that changes nothing, and a strong grade under a mask of 0, leave every bit as it
//! was; a grade limited to `[a, b)` is the slices at `a` and `b` with the middle graded, merged
//! back (flatten bit for bit, the depths finite); a keymix flattens to A's flatten where the
//! mask is 1, to B's where it is 0, and holds both pixels' samples between. Masks of another
//! frame, not covering the image, without the channel or with values outside 0 to 1 are
//! refused before anything is written.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{write_flat_with, FlatWriteOptions};
use deepcut::files::{self, FileOptions};
use deepcut::ops::{Deepen, DepthFrom, Grade, Mask};
use deepcut::{ChannelData, DeepImage, FlatImage, Options, Window};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn scene(name: &str) -> Option<PathBuf> {
    data_dir().map(|d| d.join(format!("openexr-images/v2/LowResLeftView/{name}.exr")))
}

/// The LowRes frame, 1024 x 576.
fn frame() -> Window {
    Window::new(0, 0, 1023, 575)
}

fn read(path: impl AsRef<Path>) -> DeepImage {
    let fo = FileOptions::default();
    files::read_image(path, &fo, &mut files::quiet()).unwrap().0
}

/// Every channel's values as bits, by name.
fn bits(img: &DeepImage) -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = img
        .channels()
        .iter()
        .map(|c| {
            let v = match &c.data {
                ChannelData::Float(v) => v.iter().map(|x| x.to_bits()).collect(),
                ChannelData::Uint(v) => v.clone(),
            };
            (c.name.clone(), v)
        })
        .collect();
    out.sort();
    out
}

fn same(a: &DeepImage, b: &DeepImage) -> bool {
    a.window() == b.window() && a.offsets() == b.offsets() && bits(a) == bits(b)
}

/// `img`'s values as a file stores them: HALF channels rounded to half.
fn as_stored(img: &DeepImage) -> DeepImage {
    let mut channels = img.channels().to_vec();
    for c in channels
        .iter_mut()
        .filter(|c| c.sample_type == deepcut::SampleType::Half)
    {
        if let ChannelData::Float(v) = &mut c.data {
            v.iter_mut()
                .for_each(|x| *x = half::f16::from_f32(*x).to_f32());
        }
    }
    let counts: Vec<u32> = img.counts().map(|n| n as u32).collect();
    DeepImage::new(img.window(), &counts, channels).unwrap()
}

/// A flat mask file of channel `m` over `window` in the frame `display`, from `value(x, y)`.
fn mask_file(path: &str, window: Window, display: Window, value: impl Fn(i32, i32) -> f32) {
    let mut data = Vec::with_capacity(window.pixel_count().unwrap());
    for y in window.y_min..=window.y_max {
        for x in window.x_min..=window.x_max {
            data.push(value(x, y));
        }
    }
    let img = FlatImage::new(window, vec!["m".into()], data).unwrap();
    let o = FlatWriteOptions {
        ty: deepcut::exr::FlatType::Float,
        display_window: Some(display),
        ..FlatWriteOptions::default()
    };
    write_flat_with(path, &img, &o).unwrap();
}

/// A grade that changes every colour.
fn strong() -> Grade {
    Grade {
        gain: [1.7, 0.4, 1.1],
        offset: [0.01, 0.0, -0.02],
        gamma: [1.8, 1.0, 0.7],
        saturation: 0.6,
        ..Grade::default()
    }
}

#[test]
fn what_changes_nothing_leaves_every_bit() {
    let Some(balls) = scene("Balls") else { return };
    let t = Tmp::new("grade-nothing");
    let fo = FileOptions::default();
    let out = t.file("same.exr");
    let started = Instant::now();
    let s = files::grade(
        &balls,
        &Grade::default(),
        None,
        &out,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    let took = started.elapsed().as_secs_f64();
    let input = read(&balls);
    assert!(same(&read(&out), &input), "the identity grade");
    // A strong grade under a mask of 0 everywhere.
    let zeros = t.file("zeros.exr");
    mask_file(&zeros, frame(), frame(), |_, _| 0.0);
    let masked = t.file("masked.exr");
    let m = Some((Path::new(&zeros), "m"));
    files::grade(&balls, &strong(), m, &masked, &fo, &mut files::quiet()).unwrap();
    assert!(same(&read(&masked), &input), "a mask of 0");
    // ... and the same grade where the mask is 1 changes colours, never alpha or depth.
    let ones = t.file("ones.exr");
    mask_file(&ones, frame(), frame(), |_, _| 1.0);
    let graded = t.file("graded.exr");
    let m = Some((Path::new(&ones), "m"));
    files::grade(&balls, &strong(), m, &graded, &fo, &mut files::quiet()).unwrap();
    let g = read(&graded);
    assert_eq!(g.float("A"), input.float("A"));
    assert_eq!(g.float("Z"), input.float("Z"));
    assert_ne!(g.float("R"), input.float("R"));
    println!(
        "[figures] grade: the identity, and a strong grade under a mask of 0, on Balls.exr's {} \
         samples in {took:.3} s: 0 bits changed",
        s.output_samples
    );
}

/// `img` graded over `[a, b)`, and the slices at `a` and `b` with the middle graded merged
/// back: their flattens' bits.
fn both_ways(img: &DeepImage, g: Grade, o: &Options) -> (Vec<u32>, Vec<u32>) {
    let graded = deepcut::ops::grade(img, &g, None, o).unwrap();
    let everywhere = Grade {
        near: f32::NEG_INFINITY,
        far: f32::INFINITY,
        ..g
    };
    let front = deepcut::ops::slice(img, f32::NEG_INFINITY, g.near, o).unwrap();
    let middle = deepcut::ops::slice(img, g.near, g.far, o).unwrap();
    let back = deepcut::ops::slice(img, g.far, f32::INFINITY, o).unwrap();
    let middle = deepcut::ops::grade(&middle, &everywhere, None, o).unwrap();
    let merged = deepcut::merge(&[&front, &middle, &back], o).unwrap();
    let flat = |i: &DeepImage| -> Vec<u32> {
        let f = deepcut::flatten(i, o).unwrap();
        f.data().iter().map(|v| v.to_bits()).collect()
    };
    (flat(&graded), flat(&merged))
}

#[test]
fn a_grade_of_a_range_is_its_slices_with_the_middle_graded() {
    let Some(balls) = scene("Balls") else { return };
    let o = Options::default();
    // Tidy, as a merge's result is: the two sides then flatten the same samples.
    let img = deepcut::tidy(&read(&balls), &o).unwrap();
    let z = img.float("Z").unwrap();
    let (lo, hi) = z
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (a, b) = (lo + 0.3 * (hi - lo), lo + 0.7 * (hi - lo));
    let g = Grade {
        near: a,
        far: b,
        ..strong()
    };
    let started = Instant::now();
    let (one, other) = both_ways(&img, g, &o);
    assert!(one == other, "points");
    // Volumes across the range's edges: the flatten of Balls made volumes 4 deep at its Z.
    let flat = deepcut::flatten(&img, &o).unwrap();
    let how = Deepen {
        depth: DepthFrom::Channels,
        thickness: 4.0,
        ..Deepen::default()
    };
    let volumes = deepcut::ops::deepen(&flat, &how).unwrap();
    let across = volumes
        .float("Z")
        .unwrap()
        .iter()
        .zip(volumes.float("ZBack").unwrap())
        .filter(|(f, k)| (**f < a && **k > a) || (**f < b && **k > b))
        .count();
    assert!(across > 100, "{across} volumes across an edge");
    let (one, other) = both_ways(&volumes, g, &o);
    assert!(one == other, "volumes");
    println!(
        "[figures] grade of [{a:.3}, {b:.3}) on Balls.exr: {} point samples and {} volumes \
         ({across} across an edge), against slice, grade, merge, in {:.3} s: flattens equal bit \
         for bit",
        img.total_samples(),
        volumes.total_samples(),
        started.elapsed().as_secs_f64()
    );
}

#[test]
fn bad_masks_and_settings_are_refused_before_anything_is_written() {
    let Some(balls) = scene("Balls") else { return };
    let t = Tmp::new("grade-bad");
    let fo = FileOptions::default();
    let out = t.file("never.exr");
    let refused = |grade: &Grade, mask: Option<(&str, &str)>, want: &str| {
        let m = mask.map(|(p, c)| (Path::new(p), c));
        let e = files::grade(&balls, grade, m, &out, &fo, &mut files::quiet()).unwrap_err();
        assert!(e.message().contains(want), "{want}: {e}");
        assert!(!Path::new(&out).exists());
    };
    let half_frame = t.file("half.exr");
    let small = Window::new(0, 0, 511, 287);
    mask_file(&half_frame, small, small, |_, _| 1.0);
    refused(&strong(), Some((&half_frame, "m")), "frame");
    let corner = t.file("corner.exr");
    mask_file(&corner, Window::new(0, 0, 500, 500), frame(), |_, _| 1.0);
    refused(&strong(), Some((&corner, "m")), "does not cover");
    let good = t.file("good.exr");
    mask_file(&good, frame(), frame(), |x, _| {
        if x == 700 {
            f32::NAN
        } else {
            0.5
        }
    });
    refused(&strong(), Some((&good, "A")), "no channel A");
    refused(&strong(), Some((&good, "m")), "NaN");
    let over = t.file("over.exr");
    mask_file(
        &over,
        frame(),
        frame(),
        |_, y| if y == 400 { 1.5 } else { 0.5 },
    );
    refused(&strong(), Some((&over, "m")), "within 0 to 1");
    for (bad, want) in [
        (
            Grade {
                gamma: [0.0, 1.0, 1.0],
                ..Grade::default()
            },
            "gamma",
        ),
        (
            Grade {
                mix: f32::NAN,
                ..Grade::default()
            },
            "mix",
        ),
        (
            Grade {
                near: 5.0,
                far: 5.0,
                ..Grade::default()
            },
            "near < far",
        ),
        (
            Grade {
                far_ramp: -1.0,
                ..Grade::default()
            },
            "far ramp",
        ),
    ] {
        refused(&bad, None, want);
    }
}

/// The bits of pixel (x, y) of `f` by channel name, or those of a pixel where nothing is
/// seen (0, Z +inf) outside its window.
fn pixel(f: &FlatImage, x: i32, y: i32) -> Vec<(String, u32)> {
    let inside = f.window().contains(x, y);
    let mut v: Vec<(String, u32)> = f
        .channel_names()
        .iter()
        .enumerate()
        .map(|(c, n)| {
            let value = match (inside, n.as_str()) {
                (true, _) => f.get(x, y, c).unwrap(),
                (false, "Z") => f32::INFINITY,
                (false, _) => 0.0,
            };
            (n.clone(), value.to_bits())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn keymix_flattens_to_a_where_the_mask_is_one_and_to_b_where_it_is_zero() {
    let (Some(balls), Some(leaves)) = (scene("Balls"), scene("Leaves")) else {
        return;
    };
    let t = Tmp::new("keymix");
    let mask = t.file("mask.exr");
    // Bands of 1, 0 and between, across the frame.
    let m = |x: i32, y: i32| [1.0, 0.0, 0.25, 1.0, 0.0, 0.75][((x / 37 + y / 23) % 6) as usize];
    mask_file(&mask, frame(), frame(), m);
    let out = t.file("mixed.exr");
    let fo = FileOptions::default();
    let started = Instant::now();
    let s = files::keymix(
        &balls,
        &leaves,
        Path::new(&mask),
        "m",
        &out,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    let took = started.elapsed().as_secs_f64();
    let o = Options::default();
    let (a, b, mixed) = (read(&balls), read(&leaves), read(&out));
    let (fa, fb, fm) = (
        deepcut::flatten(&a, &o).unwrap(),
        deepcut::flatten(&b, &o).unwrap(),
        deepcut::flatten(&mixed, &o).unwrap(),
    );
    let w = mixed.window();
    assert_eq!(w, a.window().union(&b.window()));
    let count = |i: &DeepImage, x, y| {
        if i.window().contains(x, y) {
            i.sample_count(x, y)
        } else {
            0
        }
    };
    let (mut at_one, mut at_zero, mut between) = (0usize, 0usize, 0usize);
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            match m(x, y) {
                1.0 => {
                    assert_eq!(pixel(&fm, x, y), pixel(&fa, x, y), "({x}, {y})");
                    at_one += 1;
                }
                0.0 => {
                    assert_eq!(pixel(&fm, x, y), pixel(&fb, x, y), "({x}, {y})");
                    at_zero += 1;
                }
                _ => {
                    let n = count(&a, x, y) + count(&b, x, y);
                    assert_eq!(mixed.sample_count(x, y), n, "({x}, {y})");
                    between += 1;
                }
            }
        }
    }
    // Both ways through the same library call in memory.
    let flat = deepcut::exr::read_flat(&mask).unwrap();
    let direct = deepcut::ops::keymix(
        &a,
        &b,
        Mask {
            image: &flat,
            channel: "m",
        },
    )
    .unwrap();
    assert!(same(&as_stored(&direct), &mixed));
    // Refused: a mask of another frame, inputs of other channels.
    let small = t.file("small.exr");
    let half = Window::new(0, 0, 511, 287);
    mask_file(&small, half, half, |_, _| 1.0);
    let never = t.file("never.exr");
    let e = files::keymix(
        &balls,
        &leaves,
        Path::new(&small),
        "m",
        &never,
        &fo,
        &mut files::quiet(),
    )
    .unwrap_err();
    assert!(e.message().contains("frame"), "{e}");
    assert!(!Path::new(&never).exists());
    println!(
        "[figures] keymix of Balls.exr and Leaves.exr ({} samples in, {} out) in {took:.3} s: \
         flatten equal bit for bit to A's at {at_one} pixels of mask 1 and to B's at {at_zero} \
         of mask 0; both pixels' samples at {between} between",
        s.input_samples.iter().sum::<usize>(),
        s.output_samples
    );
}
