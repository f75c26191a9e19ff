//! The memory limit with every thread busy. It bounds each buffer deepcut allocates, not the
//! process: calls that each stay below it succeed together even when their buffers add up to
//! far more, while a call needing one buffer above it fails with `OutOfMemory` whatever the
//! other threads do; a file whose header promises more than the limit is refused before its
//! samples are allocated, whoever wrote it. In its own test binary: the limit is process-wide.

mod common;

use common::tmp::Tmp;
use common::{image, s, S};
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::{merge, DeepImage, ErrorKind, Options, Window};

/// A w x h image of one point per pixel at depth `z`.
fn points(w: i32, h: i32, z: f32) -> DeepImage {
    let pixels: Vec<Vec<S>> = (0..w * h)
        .map(|i| vec![s(z, 0.5, (i % 7) as f32 / 14.0, 0.1, 0.2)])
        .collect();
    image(Window::new(0, 0, w - 1, h - 1), &pixels)
}

#[test]
fn the_limit_bounds_each_buffer_not_the_sum_of_concurrent_calls() {
    const LIMIT: u64 = 1 << 20;
    let (a, b) = (points(256, 128, 1.0), points(256, 128, 2.0));
    // 4 x 256 x 128 samples: a merged channel alone is 512 KiB and the offsets are 256 KiB,
    // both below the limit, which four such buffers already exceed.
    let big = (points(1024, 256, 1.0), points(1024, 256, 3.0));
    let one = Options {
        threads: 1,
        ..Options::default()
    };
    let want = merge(&[&a, &b], &one).unwrap();
    let t = Tmp::new("limit");
    let file = t.file("big.exr");
    write_deep(&file, &big.0, &WriteOptions::default()).unwrap();

    let previous = deepcut::set_memory_limit(LIMIT);
    let alone = merge(&[&a, &b], &one);
    let results = std::thread::scope(|scope| {
        let small: Vec<_> = (0..8)
            .map(|_| scope.spawn(|| merge(&[&a, &b], &one)))
            .collect();
        // One buffer above the limit: 2 x 1024 x 256 samples of 4 bytes is 2 MiB per channel.
        let over = scope.spawn(|| merge(&[&big.0, &big.1], &one));
        let read = scope.spawn(|| read_deep(&file, PartSelector::FirstDeep));
        let small: Vec<_> = small.into_iter().map(|h| h.join().unwrap()).collect();
        (small, over.join().unwrap(), read.join().unwrap())
    });
    deepcut::set_memory_limit(previous);

    let got = alone.expect("one call below the limit succeeds");
    assert_eq!(got.total_samples(), want.total_samples());
    let bytes: usize = got.channels().iter().map(|c| c.data.len() * 4).sum();
    let (small, over, read) = results;
    assert!(
        8 * bytes as u64 > 4 * LIMIT,
        "the concurrent outputs add up to more than the limit"
    );
    for r in small {
        let r = r.expect("each call below the limit succeeds while the others run");
        assert!(r == want, "and gives the result of a call made alone");
    }
    assert_eq!(over.unwrap_err().kind(), ErrorKind::OutOfMemory);
    // The file's header promises 1024 x 256 samples per channel (1 MiB of floats, and more
    // for the offsets): refused under the limit, read in full without it.
    assert_eq!(read.unwrap_err().kind(), ErrorKind::OutOfMemory);
    assert_eq!(
        read_deep(&file, PartSelector::FirstDeep)
            .unwrap()
            .total_samples(),
        1024 * 256
    );
}
