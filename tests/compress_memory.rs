//! Compression under a small memory limit: a clear `OutOfMemory` error, not an abort. In its
//! own test binary, since the limit is process-wide.

mod common;

use common::volumes::{v, volume_pixel, V};
use deepcut::{compress, ErrorKind, Options};

#[test]
fn a_small_memory_limit_is_an_error() {
    // 1000 transparent points a unit apart whose colours alternate by ±.5, far beyond the
    // tolerance: nothing merges, so the output's Z channel alone needs 4000 bytes, twice the
    // limit set below.
    let samples: Vec<V> = (0..1000)
        .map(|i| {
            let c = if i % 2 == 0 { 0.5 } else { -0.5 };
            v(i as f32, i as f32, 0.0, c, c, c)
        })
        .collect();
    let img = volume_pixel(&samples);
    let options = Options {
        threads: 1,
        ..Options::default()
    };
    let previous = deepcut::set_memory_limit(2000);
    let got = compress(&img, 1e-3, &options);
    deepcut::set_memory_limit(previous);
    let e = got.unwrap_err();
    println!("{e}");
    assert_eq!(e.kind(), ErrorKind::OutOfMemory, "{e}");
    assert!(e.message().contains("memory limit"), "{e}");
    // The same call within the default limit succeeds and keeps every point.
    let (out, _) = compress(&img, 1e-3, &options).unwrap();
    assert_eq!(out.total_samples(), 1000);
}
