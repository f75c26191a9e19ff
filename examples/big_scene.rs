//! Writes a two-input deep scene of any size for the streaming benchmark
//! (`scripts/stream4k.sh`), a block of rows at a time so that even a scene of hundreds of
//! millions of samples is generated in little memory.
//!
//!   cargo run --release --example big_scene -- A.exr B.exr WIDTH HEIGHT SAMPLES [none|rle|zips]
//!
//! Every pixel of each input holds SAMPLES sorted point samples (HALF R, G, B, A; FLOAT Z),
//! the two inputs' depths interleaved so that merging them is a real two-way merge, alphas
//! between 0.02 and 0.2, colours premultiplied. The values come from a hash of the pixel, so
//! the files are the same on every run.

use deepcut::exr::{Compression, DeepImageState, DeepWriter, WriteOptions};
use deepcut::{Channel, ChannelData, DeepImage, SampleType, Window};

/// Rows generated and written at a time.
const BLOCK_ROWS: usize = 16;

/// A 64-bit mix of `x` (splitmix64's finaliser).
fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d049bb133111eb);
    x ^ (x >> 31)
}

/// A number in [0, 1) from `key`.
fn unit(key: u64) -> f32 {
    (mix(key) >> 40) as f32 / (1u64 << 24) as f32
}

/// Rows `rows` of input `which` (0 or 1) of a `width`-wide scene.
fn block(which: u64, width: usize, rows: std::ops::Range<usize>, n: usize) -> DeepImage {
    let pixels = width * rows.len();
    let total = pixels * n;
    let mut ch: Vec<Vec<f32>> = (0..5).map(|_| Vec::with_capacity(total)).collect();
    for y in rows.clone() {
        for x in 0..width {
            let pixel = ((y * width + x) as u64) << 8;
            let front = 1.0 + 4.0 * unit(pixel);
            for k in 0..n {
                let key = pixel ^ (which << 60) ^ ((k as u64) << 2);
                // Slots 2k (input 0) and 2k + 1 (input 1), each jittered within its slot.
                let slot = (2 * k) as f32 + which as f32 + 0.1 + 0.8 * unit(key);
                let z = front + 0.01 * slot;
                let a = 0.02 + 0.18 * unit(key + 1);
                let rgb = [unit(key + 2), unit(key + 3), unit(key + 4)];
                for (c, v) in [a * rgb[0], a * rgb[1], a * rgb[2], a]
                    .into_iter()
                    .enumerate()
                {
                    ch[c].push(half::f16::from_f32(v).to_f32());
                }
                ch[4].push(z);
            }
        }
    }
    let window = Window::new(0, rows.start as i32, width as i32 - 1, rows.end as i32 - 1);
    let counts = vec![n as u32; pixels];
    let channels = ["R", "G", "B", "A", "Z"]
        .into_iter()
        .zip(ch)
        .map(|(name, data)| Channel {
            name: name.into(),
            sample_type: if name == "Z" {
                SampleType::Float
            } else {
                SampleType::Half
            },
            data: ChannelData::Float(data),
        })
        .collect();
    DeepImage::new(window, &counts, channels).expect("a valid block")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 5 {
        eprintln!("usage: big_scene A.exr B.exr WIDTH HEIGHT SAMPLES [none|rle|zips]");
        std::process::exit(2);
    }
    let (width, height, n): (usize, usize, usize) =
        (args[2].parse()?, args[3].parse()?, args[4].parse()?);
    let compression = match args.get(5).map(String::as_str) {
        None | Some("zips") => Compression::Zips,
        Some("rle") => Compression::Rle,
        Some("none") => Compression::None,
        Some(other) => return Err(format!("unknown compression {other}").into()),
    };
    let window = Window::new(0, 0, width as i32 - 1, height as i32 - 1);
    let options = WriteOptions {
        compression,
        deep_image_state: Some(DeepImageState::Tidy),
        ..WriteOptions::default()
    };
    for (which, path) in args[..2].iter().enumerate() {
        let t = std::time::Instant::now();
        let first = block(which as u64, width, 0..1.min(height), n);
        let infos: Vec<_> = first
            .channels()
            .iter()
            .map(|c| deepcut::exr::ChannelInfo {
                name: c.name.clone(),
                sample_type: c.sample_type,
            })
            .collect();
        let mut w = DeepWriter::create(path, window, &infos, &options)?;
        for start in (0..height).step_by(BLOCK_ROWS) {
            let rows = start..(start + BLOCK_ROWS).min(height);
            w.write_rows(&block(which as u64, width, rows, n))?;
        }
        w.finish()?.commit()?;
        println!(
            "{path}: {width} x {height}, {n} samples per pixel ({} samples) in {:.1} s",
            width * height * n,
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
