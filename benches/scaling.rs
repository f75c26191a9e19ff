//! Time per pixel against samples per pixel, for point samples and for randomly overlapping
//! volumes under both models: `cargo bench --bench scaling`. Prints a markdown table.

use deepcut::{merge_flat, Channel, DeepImage, Model, Options, Window};
use std::time::Instant;

/// A `w`×1 image with `n` samples per pixel: points, or volumes of random length.
fn image(w: u32, n: usize, volumes: bool, seed: u64) -> DeepImage {
    let mut x = seed;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u64 << 24) as f32
    };
    let total = w as usize * n;
    let (mut z, mut zb, mut a, mut r) = (
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
    );
    for _ in 0..total {
        let front = next() * 100.0;
        z.push(front);
        zb.push(if volumes {
            front + next() * 50.0
        } else {
            front
        });
        let alpha = next() * 0.2;
        a.push(alpha);
        r.push(alpha * next());
    }
    DeepImage::new(
        Window::from_origin(0, 0, w, 1).unwrap(),
        &vec![n as u32; w as usize],
        vec![
            Channel::float("Z", z),
            Channel::float("ZBack", zb),
            Channel::float("A", a),
            Channel::float("R", r),
        ],
    )
    .unwrap()
}

fn main() {
    // `cargo bench --bench scaling -- points|exponential|linear` runs one column only.
    let only = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    println!(
        "| samples/pixel (2 inputs) | points ns/px | exp. volumes ns/px | linear volumes ns/px |"
    );
    println!("|---:|---:|---:|---:|");
    for n in [1usize, 4, 16, 64, 256, 1024] {
        let pixels = (1 << 16) / n.max(16) as u32;
        let mut row = vec![format!("{}", 2 * n)];
        for (volumes, model) in [
            (false, Model::Exponential),
            (true, Model::Exponential),
            (true, Model::Linear),
        ] {
            let name = match (volumes, model) {
                (false, _) => "points",
                (true, Model::Exponential) => "exponential",
                (true, Model::Linear) => "linear",
            };
            if only.as_deref().is_some_and(|o| o != name) {
                row.push("-".into());
                continue;
            }
            let a = image(pixels, n, volumes, 1);
            let b = image(pixels, n, volumes, 2);
            let o = Options {
                model,
                threads: 1,
                ..Options::default()
            };
            let mut best = f64::INFINITY;
            for _ in 0..3 {
                let t = Instant::now();
                let f = merge_flat(&[&a, &b], &o).unwrap();
                std::hint::black_box(f);
                best = best.min(t.elapsed().as_secs_f64());
            }
            row.push(format!("{:.0}", best * 1e9 / f64::from(pixels)));
        }
        println!("| {} |", row.join(" | "));
    }
}
