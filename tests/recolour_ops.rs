//! Recolouring on the shared Balls and Leaves: a deep image given another flatten's colours
//! flattens to them, and with `match_alpha` to its alpha too.
//!
//! Bounds. Colour: the flattened alpha `A` is rounded to f32 (2⁻²⁴ relative), each sample's
//! colour `α_i·C/A` is stored in f32 (2⁻²⁴), and the flatten of the result is rounded once
//! more (2⁻²⁴); the flatten is linear in the colours with the weights that give `A` from the
//! alphas, so the result is within 3·2⁻²⁴·|C| of `C`, plus the f64 sums' own error (below
//! 2⁻⁴⁰ relative): 3.01·2⁻²⁴·|C|, 1e-30 absolute. Alpha: each of the n raised alphas is stored
//! in f32 (2⁻²⁴ absolute at most), which moves the pixel's transmittance by at most 2⁻²⁴
//! each, and the output rounds once: (n + 1.01)·2⁻²⁴.

mod common;

use common::data::data_dir;
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::files::{self, FileOptions};
use deepcut::ops::recolour;
use deepcut::{Channel, ChannelData, DeepImage, FlatImage, Options};

fn load(name: &str) -> Option<DeepImage> {
    let d = data_dir()?;
    let path = d.join("openexr-images/v2/LowResLeftView").join(name);
    Some(
        read_deep_part(&path, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap(),
    )
}

/// `img` with its colours rotated (R takes B's values, G takes R's, B takes G's), halved.
fn other_colours(img: &DeepImage) -> DeepImage {
    let take = |n: &str| match &img.channel(n).unwrap().data {
        ChannelData::Float(v) => v.iter().map(|x| x * 0.5).collect::<Vec<f32>>(),
        _ => unreachable!(),
    };
    let mut channels: Vec<Channel> = img
        .channels()
        .iter()
        .filter(|c| !["R", "G", "B"].contains(&c.name.as_str()))
        .cloned()
        .collect();
    for (n, from) in [("R", "B"), ("G", "R"), ("B", "G")] {
        channels.push(Channel::float(n, take(from)));
    }
    let counts: Vec<u32> = img.counts().map(|c| c as u32).collect();
    DeepImage::new(img.window(), &counts, channels).unwrap()
}

fn excess_colour(got: &FlatImage, want: &FlatImage) -> f64 {
    let w = got.window();
    let mut worst = f64::NEG_INFINITY;
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            for n in ["R", "G", "B"] {
                let (g, t) = (got.value(x, y, n).unwrap(), want.value(x, y, n).unwrap());
                let bound = 3.01 * 2f64.powi(-24) * f64::from(t).abs() + 1e-30;
                worst = worst.max((f64::from(g) - f64::from(t)).abs() - bound);
            }
        }
    }
    worst
}

#[test]
fn recoloured_images_flatten_to_the_flat_colours() {
    let Some(balls) = load("Balls.exr") else {
        return;
    };
    let o = Options::default();
    let target = deepcut::flatten(&other_colours(&balls), &o).unwrap();
    let r = recolour(&balls, &target, false, &o).unwrap();
    assert_eq!(r.unmatched, 0);
    let got = deepcut::flatten(&r.image, &o).unwrap();
    let worst = excess_colour(&got, &target);
    assert!(worst <= 0.0, "colour exceeds its bound by {worst:e}");
    // Alphas are untouched: the flattened alpha is the same, bit for bit.
    let a = deepcut::flatten(&balls, &o).unwrap();
    let w = a.window();
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            assert_eq!(
                got.value(x, y, "A").unwrap().to_bits(),
                a.value(x, y, "A").unwrap().to_bits()
            );
        }
    }
}

#[test]
fn matching_alpha_raises_the_alphas_to_the_flat_alpha() {
    let (Some(balls), Some(leaves)) = (load("Balls.exr"), load("Leaves.exr")) else {
        return;
    };
    let o = Options::default();
    // A target of other alphas over Balls' window: the Leaves' flatten where both have samples.
    let target = deepcut::merge_flat(&[&other_colours(&balls), &leaves], &o).unwrap();
    let r = recolour(&balls, &target, true, &o).unwrap();
    let got = deepcut::flatten(&r.image, &o).unwrap();
    let w = balls.window();
    let flat_before = deepcut::flatten(&balls, &o).unwrap();
    let (mut checked, mut missed) = (0, 0);
    let mut worst = f64::NEG_INFINITY;
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            let n = balls.sample_count(x, y);
            let (a, t) = (
                got.value(x, y, "A").unwrap(),
                target.value(x, y, "A").unwrap(),
            );
            let before = flat_before.value(x, y, "A").unwrap();
            if n == 0 || before >= 1.0 {
                missed += usize::from(t > 0.0 && (n == 0 || t < 1.0) && a != t);
                continue;
            }
            let bound = (n as f64 + 1.01) * 2f64.powi(-24);
            worst = worst.max((f64::from(a) - f64::from(t)).abs() - bound);
            checked += 1;
            for c in ["R", "G", "B"] {
                let (g, want) = (got.value(x, y, c).unwrap(), target.value(x, y, c).unwrap());
                let cb = 3.01 * 2f64.powi(-24) * f64::from(want).abs() + 1e-30;
                worst = worst.max((f64::from(g) - f64::from(want)).abs() - cb);
            }
        }
    }
    assert!(checked > 1000, "{checked} pixels checked");
    assert!(worst <= 0.0, "exceeds its bound by {worst:e}");
    assert!(r.unmatched >= missed);
}

#[test]
fn the_file_call_recolours_as_the_library_does() {
    let (Some(balls), Some(leaves)) = (load("Balls.exr"), load("Leaves.exr")) else {
        return;
    };
    let Some(d) = data_dir() else { return };
    let dir = d.join("openexr-images/v2/LowResLeftView");
    let tmp = common::tmp::Tmp::new("recolour-files");
    let (target, out, back) = (tmp.file("t.exr"), tmp.file("r.exr"), tmp.file("b.exr"));
    let float = FileOptions {
        flat_type: Some(deepcut::exr::FlatType::Float),
        ..FileOptions::default()
    };
    let quiet = &mut files::quiet();
    files::flatten(dir.join("Leaves.exr"), &target, &float, quiet).unwrap();
    let blocks = FileOptions {
        block_rows: Some(9),
        ..FileOptions::default()
    };
    let said = files::recolour(dir.join("Balls.exr"), &target, true, &out, &blocks, quiet).unwrap();
    assert!(said.unmatched > 0, "some pixels cannot be matched");
    files::flatten(&out, &back, &float, quiet).unwrap();
    let o = Options::default();
    // The library's result as the file stores it (each channel in its type: Balls' HALF).
    let r = recolour(&balls, &deepcut::flatten(&leaves, &o).unwrap(), true, &o).unwrap();
    assert_eq!(said.unmatched, r.unmatched);
    let bytes = deepcut::exr::write_deep_to_vec(&r.image, &Default::default()).unwrap();
    let stored = deepcut::exr::read_deep_bytes(&bytes, PartSelector::FirstDeep).unwrap();
    let want = deepcut::flatten(&stored, &o).unwrap();
    common::flat::assert_holds(&back, &want);
}
