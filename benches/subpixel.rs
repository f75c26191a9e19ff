//! What compositing per subpixel costs: flatten and the flat merge of the LowRes set
//! (Balls, Leaves, Trunks) without masks, with every mask full (the per-subpixel path checks
//! each pixel and finds nothing to do), with partial masks on the samples of one pixel in ten
//! (edges, as a renderer writes them), and on every sample (the worst case). Each masked run is
//! timed alternately with the run without masks, in the same process; the table gives median
//! times and the median of the per-pair ratios.
//!
//! `cargo bench --bench subpixel [-- --reps N] [--threads N]` (data from `$DEEPCUT_DATA` or
//! `../shared/data`).

use deepcut::exr::{read_deep, PartSelector};
use deepcut::subpixel::{FLAGS, SP1, SP2};
use deepcut::{flatten, merge_flat, Channel, DeepImage, Options};
use std::path::PathBuf;
use std::time::Instant;

/// The LowResLeftView files, none when absent.
fn lowres() -> Option<Vec<DeepImage>> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join("openexr-images/v2/LowResLeftView");
    ["Balls", "Leaves", "Trunks"]
        .iter()
        .map(|n| read_deep(dir.join(format!("{n}.exr")), PartSelector::FirstDeep).ok())
        .collect()
}

/// A mask from a hash of `i`: a half or a quarter of the pixel, or scattered bits.
fn partial(i: u64) -> u64 {
    let mut x = i.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 32;
    match x % 4 {
        0 => 0x0f0f_0f0f_0f0f_0f0f,
        1 => 0xffff_ffff_0000_0000,
        2 => 0x0000_0000_0f0f_0f0f,
        _ => x | 1,
    }
}

/// `img` with mask and flags channels: every sample of the pixels `partial_at` picks has a
/// partial mask, every other sample a full one (all bits).
fn masked(img: &DeepImage, partial_at: impl Fn(usize) -> bool) -> DeepImage {
    let offsets = img.offsets();
    let mut masks = vec![u64::MAX; img.total_samples()];
    for p in 0..offsets.len() - 1 {
        if partial_at(p) {
            for (i, m) in masks
                .iter_mut()
                .enumerate()
                .take(offsets[p + 1])
                .skip(offsets[p])
            {
                *m = partial(i as u64);
            }
        }
    }
    let mut channels = img.channels().to_vec();
    channels.push(Channel::uint(
        SP1,
        masks.iter().map(|m| *m as u32).collect(),
    ));
    channels.push(Channel::uint(
        SP2,
        masks.iter().map(|m| (m >> 32) as u32).collect(),
    ));
    channels.push(Channel::uint(FLAGS, vec![0; masks.len()]));
    let counts: Vec<u32> = img.counts().map(|c| c as u32).collect();
    DeepImage::new(img.window(), &counts, channels).unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let (mut reps, mut threads) = (5usize, 2usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut number = || args.next().and_then(|v| v.parse().ok()).expect("a number");
        match a.as_str() {
            "--reps" => reps = number(),
            "--threads" => threads = number(),
            _ => {}
        }
    }
    let reps = reps.max(1);
    let Some(plain) = lowres() else {
        println!("LowRes set not found: nothing timed");
        return;
    };
    let options = Options {
        threads,
        ..Options::default()
    };
    /// Which pixels get partial masks.
    type Picks = Box<dyn Fn(usize) -> bool>;
    let variants: [(&str, Picks); 3] = [
        ("every mask full", Box::new(|_| false)),
        ("partial masks, 1 pixel in 10", Box::new(|p| p % 10 == 0)),
        ("partial masks, every sample", Box::new(|_| true)),
    ];
    println!("{threads} threads, median of {reps}, each run beside the run without masks");
    println!();
    println!("| operation | masks | without masks ms | with masks ms | ratio |");
    println!("|---|---|---:|---:|---:|");
    type Run<'a> = Box<dyn Fn(&[DeepImage]) + 'a>;
    let ops: [(&str, Run); 2] = [
        (
            "flatten Balls",
            Box::new(|imgs: &[DeepImage]| {
                std::hint::black_box(flatten(&imgs[0], &options).unwrap());
            }),
        ),
        (
            "merge_flat of the three",
            Box::new(|imgs: &[DeepImage]| {
                let refs: Vec<&DeepImage> = imgs.iter().collect();
                std::hint::black_box(merge_flat(&refs, &options).unwrap());
            }),
        ),
    ];
    for (op, run) in &ops {
        for (what, at) in &variants {
            let with: Vec<DeepImage> = plain.iter().map(|i| masked(i, at)).collect();
            let (mut a, mut b, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..reps {
                let t = Instant::now();
                run(&plain);
                let ta = t.elapsed().as_secs_f64() * 1e3;
                let t = Instant::now();
                run(&with);
                let tb = t.elapsed().as_secs_f64() * 1e3;
                a.push(ta);
                b.push(tb);
                ratios.push(tb / ta);
            }
            println!(
                "| {op} | {what} | {:.1} | {:.1} | {:.2} |",
                median(a),
                median(b),
                median(ratios)
            );
        }
    }
}
