//! What the approximating operations cost against the exact flatten of the same input: cull,
//! drop_transparent, consolidate and compress at a few settings, on point samples (1 to 256
//! per pixel), the LowRes set and volumes. Each reduction is timed alternately with a flatten
//! of its input, in the same run; the table gives median times, the median of the per-pair
//! ratios reduction / flatten, and the samples kept.
//!
//! `cargo bench --bench reductions [-- FILTER] [--reps N] [--threads N]`: FILTER keeps the
//! rows whose "input / operation" contains it (e.g. `points 256`, `compress`). With
//! `--calls K` nothing is timed: the operation FILTER names exactly ("input / operation",
//! `flatten` among the operations) runs K times alone, for instruction counts (`valgrind --tool=callgrind`, K = 1 and 3, the difference
//! halved is one call). With `--digest` each selected result is printed as a hash of its
//! samples and its report, to compare two builds' outputs.

use deepcut::exr::{read_deep, PartSelector};
use deepcut::{
    compress, consolidate, cull, drop_transparent, flatten, Channel, DeepImage, Options, Reduction,
    Window,
};
use std::path::PathBuf;
use std::time::Instant;

/// Samples of each synthetic point input.
const POINT_SAMPLES: usize = 1 << 19;
/// Samples of each synthetic volume input.
const VOLUME_SAMPLES: usize = 1 << 17;
const WIDTH: usize = 256;

/// SplitMix64, uniform in [0, 1).
struct Random(u64);

impl Random {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Points at random depths in [1, 100), sorted.
    Points,
    /// Volumes side by side, none overlapping (layered).
    Interleaved,
    /// Volumes of random length at random depths, overlapping.
    Overlapping,
}

/// `total` samples, `n` per pixel, of `kind`: alpha up to min(.5, 4/n), colour below alpha
/// (the C++ benchmark's scenes).
fn synthetic(kind: Kind, n: usize, total: usize) -> DeepImage {
    let pixels = total / n;
    let height = pixels / WIDTH;
    let mut rng = Random(0x5eed ^ n as u64);
    let alpha_max = (4.0 / n as f64).min(0.5);
    let slot = 99.0 / n as f64;
    let mut cols: Vec<Vec<f32>> = (0..6).map(|_| Vec::with_capacity(total)).collect();
    let mut pixel: Vec<[f32; 6]> = Vec::with_capacity(n);
    for _ in 0..pixels {
        pixel.clear();
        for j in 0..n {
            let a = alpha_max * (0.1 + 0.9 * rng.uniform());
            let (r, g, b) = (a * rng.uniform(), a * rng.uniform(), a * rng.uniform());
            let (z, zb) = match kind {
                Kind::Points => {
                    let z = 1.0 + 99.0 * rng.uniform();
                    (z, z)
                }
                Kind::Interleaved => (1.0 + j as f64 * slot, 1.0 + (j as f64 + 0.8) * slot),
                Kind::Overlapping => {
                    let z = 1.0 + 99.0 * rng.uniform();
                    (z, z + 0.5 + 19.5 * rng.uniform())
                }
            };
            pixel.push([z as f32, zb as f32, a as f32, r as f32, g as f32, b as f32]);
        }
        pixel.sort_by(|p, q| p[0].total_cmp(&q[0]));
        for s in &pixel {
            for (c, v) in cols.iter_mut().zip(s) {
                c.push(*v);
            }
        }
    }
    let names = ["Z", "ZBack", "A", "R", "G", "B"];
    let channels = names
        .iter()
        .zip(cols)
        .filter(|(name, _)| kind != Kind::Points || **name != "ZBack")
        .map(|(name, c)| Channel::float(*name, c))
        .collect();
    let window = Window::from_origin(0, 0, WIDTH as u32, height as u32).unwrap();
    DeepImage::new(window, &vec![n as u32; pixels], channels).unwrap()
}

/// The LowResLeftView files, from `$DEEPCUT_DATA` or `../shared/data`; none when absent.
fn lowres() -> Vec<(String, DeepImage)> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join("openexr-images/v2/LowResLeftView");
    let mut out = Vec::new();
    for name in ["Balls", "Leaves", "Trunks"] {
        let path = dir.join(format!("{name}.exr"));
        match read_deep(&path, PartSelector::FirstDeep) {
            Ok(img) => out.push((format!("LowRes {name}"), img)),
            Err(e) => {
                println!("{}: {e}: LowRes set skipped", path.display());
                return Vec::new();
            }
        }
    }
    let all: Vec<&DeepImage> = out.iter().map(|(_, i)| i).collect();
    let merged = deepcut::merge(&all, &Options::default()).unwrap();
    out.push(("LowRes merged".into(), merged));
    out
}

type Op = Box<dyn Fn(&DeepImage, &Options) -> (DeepImage, Reduction)>;

/// The reductions and their settings.
fn operations() -> Vec<(String, Op)> {
    let mut ops: Vec<(String, Op)> = Vec::new();
    for t in [1.0, 0.99, 0.9] {
        ops.push((
            format!("cull {t}"),
            Box::new(move |i, o| cull(i, t, o).unwrap()),
        ));
    }
    for t in [1e-4, 1e-2] {
        ops.push((
            format!("drop {t:e}"),
            Box::new(move |i, o| drop_transparent(i, t, o).unwrap()),
        ));
    }
    for (dz, da) in [(0.1, 1.0), (1.0, 1.0), (1.0, 0.01)] {
        ops.push((
            format!("consolidate {dz}:{da}"),
            Box::new(move |i, o| consolidate(i, dz, da, o).unwrap()),
        ));
    }
    for t in [1e-3, 1e-2, 1e-1] {
        ops.push((
            format!("compress {t:e}"),
            Box::new(move |i, o| compress(i, t, o).unwrap()),
        ));
    }
    ops
}

/// A hash of an image's offsets and every channel's values, bit for bit.
fn fingerprint(img: &DeepImage) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    img.offsets().hash(&mut h);
    for c in img.channels() {
        c.name.hash(&mut h);
        match &c.data {
            deepcut::ChannelData::Float(v) => v.iter().for_each(|x| x.to_bits().hash(&mut h)),
            deepcut::ChannelData::Uint(v) => v.hash(&mut h),
        }
    }
    h.finish()
}

fn seconds(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let (mut reps, mut threads, mut calls, mut filter) = (5, 2, 0, None);
    let mut digest = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut number = || args.next().and_then(|v| v.parse().ok()).expect("a number");
        match a.as_str() {
            "--reps" => reps = number(),
            "--threads" => threads = number(),
            "--calls" => calls = number(),
            "--digest" => digest = true,
            _ if a.starts_with('-') => {}
            _ => filter = Some(a),
        }
    }
    let reps = reps.max(1);
    let wanted = |name: &str| filter.as_deref().is_none_or(|f| name.contains(f));

    // A filter naming one input ("input / operation") builds that input alone.
    let needed = |name: &str| match filter.as_deref() {
        Some(f) if f.contains(" / ") => f.starts_with(&format!("{name} /")),
        _ => true,
    };
    let mut inputs: Vec<(String, DeepImage)> = Vec::new();
    for n in [1, 4, 16, 64, 256] {
        let name = format!("points {n}/px");
        if needed(&name) {
            inputs.push((name, synthetic(Kind::Points, n, POINT_SAMPLES)));
        }
    }
    if filter
        .as_deref()
        .is_none_or(|f| f.contains("LowRes") || !f.contains(" / "))
    {
        inputs.extend(lowres());
    }
    for (name, kind) in [
        ("interleaved volumes 64/px", Kind::Interleaved),
        ("overlapping volumes 64/px", Kind::Overlapping),
    ] {
        if needed(name) {
            inputs.push((name.into(), synthetic(kind, 64, VOLUME_SAMPLES)));
        }
    }
    let options = Options {
        threads,
        ..Options::default()
    };
    if calls > 0 {
        let mut ops = operations();
        ops.insert(
            0,
            (
                "flatten".into(),
                Box::new(|i: &DeepImage, o: &Options| {
                    std::hint::black_box(flatten(i, o).unwrap());
                    (i.clone(), Reduction::default())
                }),
            ),
        );
        for (name, img) in &inputs {
            for (op, run) in &ops {
                // Exactly the named operation ("cull 0.9" is not "cull 0.99").
                if filter.as_deref() == Some(&format!("{name} / {op}")) {
                    for _ in 0..calls {
                        std::hint::black_box(run(img, &options));
                    }
                    println!("{name} / {op}: {calls} calls");
                }
            }
        }
        return;
    }
    println!("{threads} threads, median of {reps}, each run beside a flatten of its input");
    println!();
    println!(
        "| input | samples | flatten ms | operation | ms | ratio to flatten | kept | reported error |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|---:|");
    for (name, img) in &inputs {
        // Warm up the pools and the pages.
        std::hint::black_box(flatten(img, &options).unwrap());
        for (op, run) in operations() {
            if !wanted(&format!("{name} / {op}")) {
                continue;
            }
            let (out, report) = run(img, &options);
            if digest {
                println!("{name} / {op}: {:016x} {report:?}", fingerprint(&out));
                continue;
            }
            let (mut flat, mut reduce, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..reps {
                let f = seconds(|| {
                    std::hint::black_box(flatten(img, &options).unwrap());
                });
                let r = seconds(|| {
                    std::hint::black_box(run(img, &options));
                });
                flat.push(f);
                reduce.push(r);
                ratio.push(r / f);
            }
            println!(
                "| {name} | {} | {:.2} | {op} | {:.2} | {:.2} | {:.1}% | {:.1e} |",
                img.total_samples(),
                median(&mut flat) * 1e3,
                median(&mut reduce) * 1e3,
                median(&mut ratio),
                100.0 * report.samples_out as f64 / report.samples_in.max(1) as f64,
                report.max_error
            );
        }
    }
}
