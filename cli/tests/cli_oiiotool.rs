//! `deepcut flatten` and `deepcut merge --flat` against OpenImageIO's `oiiotool` on the shared
//! real files, on the pixels where the semantics agree: point samples, stored sorted, no two
//! at the same depth (OIIO composites in stored order and assumes tidy input).

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_deep, PartSelector};
use deepcut::DeepImage;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// The shared data and a working `oiiotool`, or a skip line saying which is missing.
fn setup(test: &str) -> Option<PathBuf> {
    let Some(d) = data_dir() else {
        println!("skipped {test}: shared data not found (set DEEPCUT_DATA)");
        return None;
    };
    match Command::new("oiiotool").arg("--version").output() {
        Ok(o) if o.status.success() => Some(d),
        _ => {
            println!("skipped {test}: oiiotool not found (Debian: openimageio-tools)");
            None
        }
    }
}

fn must(program: &str, args: &[&str]) {
    let out = Command::new(program).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{program} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A flat EXR read with the `exr` crate (deepcut reads deep files only).
struct Flat {
    origin: (i32, i32),
    width: usize,
    height: usize,
    channels: Vec<(String, Vec<f32>)>,
}

impl Flat {
    fn read(path: &str) -> Flat {
        let img = exr::prelude::read_first_flat_layer_from_file(path).expect("flat EXR reads");
        let l = img.layer_data;
        Flat {
            origin: (
                l.attributes.layer_position.x(),
                l.attributes.layer_position.y(),
            ),
            width: l.size.width(),
            height: l.size.height(),
            channels: l
                .channel_data
                .list
                .iter()
                .map(|c| {
                    let v = (0..c.sample_data.len())
                        .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
                        .collect();
                    (c.name.to_string(), v)
                })
                .collect(),
        }
    }

    fn at(&self, name: &str, x: i32, y: i32) -> f32 {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        if dx < 0 || dy < 0 || dx as usize >= self.width || dy as usize >= self.height {
            return 0.0;
        }
        let c = &self.channels.iter().find(|c| c.0 == name).unwrap().1;
        c[dy as usize * self.width + dx as usize]
    }
}

/// One unit in the last place of a half at the magnitude of `v` (2^-24 below the normals).
fn half_ulp(v: f32) -> f32 {
    let v = v.abs();
    if v < 2f32.powi(-14) {
        2f32.powi(-24)
    } else {
        2f32.powi(v.log2().floor() as i32 - 10)
    }
}

/// True when the pixel's samples, over all `inputs`, are stored sorted within each input and
/// no two share a depth: where deepcut and OIIO mean the same thing.
fn comparable(inputs: &[DeepImage], x: i32, y: i32) -> bool {
    let mut all = Vec::new();
    for img in inputs {
        let z = img.float("Z").unwrap();
        let r = img.samples_at(x, y);
        if z[r.clone()].windows(2).any(|w| w[0] > w[1]) {
            return false;
        }
        all.extend_from_slice(&z[r]);
    }
    all.sort_by(f32::total_cmp);
    !all.windows(2).any(|w| w[0] == w[1])
}

/// Compares R, G, B, A of two flat files over `inputs`' union window, excluding incomparable
/// pixels; prints the `[figures]` line and returns the largest difference in half ulps.
fn compare(label: &str, ours: &str, theirs: &str, inputs: &[DeepImage]) -> f32 {
    let (a, b) = (Flat::read(ours), Flat::read(theirs));
    let w = inputs
        .iter()
        .fold(deepcut::Window::EMPTY, |w, i| w.union(&i.window()));
    let (mut compared, mut excluded) = (0usize, 0usize);
    let (mut max_abs, mut max_ulps) = (0f32, 0f32);
    let mut z_max = 0f32;
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            if !comparable(inputs, x, y) {
                excluded += 1;
                continue;
            }
            compared += 1;
            for ch in ["R", "G", "B", "A"] {
                let (p, q) = (a.at(ch, x, y), b.at(ch, x, y));
                let d = (p - q).abs();
                max_abs = max_abs.max(d);
                max_ulps = max_ulps.max(d / half_ulp(p.abs().max(q.abs())));
            }
            // Depth of covered pixels is reported, not asserted: OIIO's flattened Z is not
            // deepcut's front depth (nor its other depth modes).
            let (p, q) = (a.at("Z", x, y), b.at("Z", x, y));
            if a.at("A", x, y) > 0.0 && p.is_finite() && q < 1e29 {
                z_max = z_max.max((p - q).abs() / p.abs().max(1.0));
            }
        }
    }
    println!(
        "[figures] {label}: pixels compared {compared}, pixels excluded {excluded}, \
         max abs difference {max_abs:.3e} (RGBA, {max_ulps:.2} half ulp), Z max rel difference {z_max:.3e}"
    );
    assert!(compared > 0);
    max_ulps
}

fn lowres(d: &Path, n: &str) -> String {
    d.join(format!("openexr-images/v2/LowResLeftView/{n}.exr"))
        .to_string_lossy()
        .into_owned()
}

fn deep(path: &str) -> DeepImage {
    read_deep(path, PartSelector::FirstDeep).unwrap()
}

// Tolerance: both tools composite in f32/f64 and round to half on output. Their sums run in
// different orders (deepcut sums compensated in f64), so a value near a half rounding
// boundary may land on either neighbour: at most one half ulp apart.
const TOLERANCE_ULPS: f32 = 1.0;

#[test]
fn flatten_matches_oiiotool() {
    let Some(d) = setup("flatten_matches_oiiotool") else {
        return;
    };
    let t = Tmp::new("flatten");
    let id = d.join("openexr-test-images/42.deep.exr");
    let mut files = vec![("42.deep.exr".to_string(), id.to_string_lossy().into_owned())];
    files.push(("Balls.exr".into(), lowres(&d, "Balls")));
    for (label, input) in &files {
        let (ours, theirs) = (t.file("ours.exr"), t.file("theirs.exr"));
        must(BIN, &["flatten", input, "-o", &ours, "-q"]);
        must("oiiotool", &[input, "--flatten", "-o", &theirs]);
        let ulps = compare(&format!("flatten {label}"), &ours, &theirs, &[deep(input)]);
        assert!(ulps <= TOLERANCE_ULPS, "{label}: {ulps} half ulps apart");
    }
}

#[test]
fn merge_matches_oiiotool_deepmerge() {
    let Some(d) = setup("merge_matches_oiiotool_deepmerge") else {
        return;
    };
    let t = Tmp::new("merge");
    // oiiotool's --deepmerge culls samples behind the first opaque one; they contribute
    // nothing once flattened, so the flat results still agree.
    for (a, b) in [("Balls", "Leaves"), ("Leaves", "Trunks")] {
        let (pa, pb) = (lowres(&d, a), lowres(&d, b));
        let (ours_deep, ours, theirs) = (t.file("m.exr"), t.file("ours.exr"), t.file("theirs.exr"));
        must(
            BIN,
            &["merge", &pa, &pb, "-o", &ours_deep, "--flat", &ours, "-q"],
        );
        must(
            "oiiotool",
            &[&pa, &pb, "--deepmerge", "--flatten", "-o", &theirs],
        );
        let label = format!("merge {a}+{b}");
        let ulps = compare(&label, &ours, &theirs, &[deep(&pa), deep(&pb)]);
        assert!(ulps <= TOLERANCE_ULPS, "{label}: {ulps} half ulps apart");
    }
}
