//! Error-bounded compression on real and synthetic deep images: samples kept, the largest error
//! measured on dense depth grids against an independent evaluation of the input (not the
//! fit's own report), and time. `cargo bench --bench compression` prints a markdown table.

#[path = "../tests/common/accumulate.rs"]
#[allow(dead_code)]
mod accumulate;

use accumulate::{colour_names, max_error_fast, pixel};
use deepcut::exr::{read_deep, PartSelector};
use deepcut::{compress, Channel, DeepImage, Options, Window};
use std::path::PathBuf;
use std::time::Instant;

const SIDE: u32 = 64;

/// A xorshift stream of f32 in [0, 1).
fn stream(seed: u64) -> impl FnMut() -> f32 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A SIDE×SIDE image from per-pixel (z, zback, alpha, r, g, b) samples.
fn image(per_pixel: impl Fn(usize, &mut dyn FnMut() -> f32) -> Vec<[f32; 6]>) -> DeepImage {
    let mut next = stream(0x9e37_79b9_7f4a_7c15);
    let mut counts = Vec::new();
    let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 6];
    for p in 0..(SIDE * SIDE) as usize {
        let s = per_pixel(p, &mut next);
        counts.push(s.len() as u32);
        for v in s {
            for (c, x) in cols.iter_mut().zip(v) {
                c.push(x);
            }
        }
    }
    let names = ["Z", "ZBack", "A", "R", "G", "B"];
    let channels = names
        .iter()
        .zip(cols)
        .map(|(n, c)| Channel::float(*n, c))
        .collect();
    DeepImage::new(
        Window::from_origin(0, 0, SIDE, SIDE).unwrap(),
        &counts,
        channels,
    )
    .unwrap()
}

/// Hair-like point clouds: 256 thin strands' hits per pixel, alpha .01–.1.
fn hair() -> DeepImage {
    image(|_, next| {
        (0..256)
            .map(|_| {
                let z = 10.0 + next() * 10.0;
                let a = 0.01 + 0.09 * next();
                [z, z, a, a * next(), a * next(), a * next()]
            })
            .collect()
    })
}

/// An exponential fog slab over [10, 22.8] cut into 256 thin samples, denser in some pixels.
fn fog() -> DeepImage {
    image(|p, _| {
        let density = 0.004 * (1.0 + (p % 17) as f32 / 4.0);
        (0..256)
            .map(|i| {
                let z = 10.0 + i as f32 * 0.05;
                [
                    z,
                    z + 0.05,
                    density,
                    0.5 * density,
                    0.4 * density,
                    0.3 * density,
                ]
            })
            .collect()
    })
}

/// 32 randomly overlapping exponential volumes per pixel.
fn volumes() -> DeepImage {
    image(|_, next| {
        (0..32)
            .map(|_| {
                let z = next() * 50.0;
                let a = 0.3 * next();
                [
                    z,
                    z + 0.5 + 20.0 * next(),
                    a,
                    a * next(),
                    a * next(),
                    a * next(),
                ]
            })
            .collect()
    })
}

fn real(name: &str) -> Option<DeepImage> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let path = dir.join("openexr-images/v2/LowResLeftView").join(name);
    match read_deep(&path, PartSelector::FirstDeep) {
        Ok(img) => Some(img),
        Err(e) => {
            println!("{}: {e}: skipped", path.display());
            None
        }
    }
}

/// Median wall time of `runs` compressions, in milliseconds.
fn time(img: &DeepImage, tol: f64, threads: usize, runs: usize) -> f64 {
    let o = Options {
        threads,
        ..Options::default()
    };
    let mut ms: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(compress(img, tol, &o).unwrap());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    ms[runs / 2]
}

/// The largest grid-measured error over up to `limit` non-empty pixels spread over the image.
fn measured(img: &DeepImage, out: &DeepImage, limit: usize, per_gap: usize) -> (f64, usize) {
    let names = colour_names(img);
    let w = img.window();
    let full: Vec<(i32, i32)> = (w.y_min..=w.y_max)
        .flat_map(|y| (w.x_min..=w.x_max).map(move |x| (x, y)))
        .filter(|&(x, y)| img.sample_count(x, y) > 0)
        .collect();
    let step = full.len().div_ceil(limit).max(1);
    let mut worst = 0.0f64;
    let mut n = 0;
    for &(x, y) in full.iter().step_by(step) {
        let e = max_error_fast(
            &pixel(img, x, y, &names),
            &pixel(out, x, y, &names),
            per_gap,
        );
        worst = worst.max(e);
        n += 1;
    }
    (worst, n)
}

fn main() {
    let mut sets: Vec<(String, DeepImage, usize, usize)> = Vec::new();
    for name in ["Balls.exr", "Leaves.exr", "Trunks.exr"] {
        if let Some(img) = real(name) {
            sets.push((format!("LowRes {name}"), img, 4000, 16));
        }
    }
    sets.push(("hair: 256 points/px".into(), hair(), 64, 4));
    sets.push(("fog slab: 256 thin exp. samples/px".into(), fog(), 64, 4));
    sets.push(("32 overlapping exp. volumes/px".into(), volumes(), 64, 8));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "| data | tolerance | samples in | samples out | kept | max error (grid, pixels checked) | reported | 1 thread ms | {cores} threads ms |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (name, img, limit, per_gap) in &sets {
        for tol in [1e-4, 1e-3, 1e-2, 1e-1] {
            let (out, r) = compress(img, tol, &Options::default()).unwrap();
            let (err, checked) = measured(img, &out, *limit, *per_gap);
            let t1 = time(img, tol, 1, 3);
            let tn = time(img, tol, 0, 3);
            println!(
                "| {name} | {tol:e} | {} | {} | {:.1}% | {err:.2e} ({checked}) | {:.2e} | {t1:.0} | {tn:.0} |",
                r.samples_in,
                r.samples_out,
                100.0 * r.samples_out as f64 / r.samples_in.max(1) as f64,
                r.max_error
            );
        }
    }
}
