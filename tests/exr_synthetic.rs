//! Deep EXR files built here: many samples per pixel, every compression, and a hand-made
//! multipart file with a deep tiled part that has mip levels.

use deepcut::exr::{
    read_deep_bytes, read_deep_part_bytes, read_headers, write_deep_to_vec, Compression,
    PartSelector, Storage, WriteOptions,
};
use deepcut::{Channel, DeepImage, Window};

/// 64×4 pixels, `per_pixel(p)` samples each, values exact in their storage type.
fn synthetic(per_pixel: impl Fn(usize) -> u32) -> DeepImage {
    let window = Window::new(-7, 3, 56, 6);
    let counts: Vec<u32> = (0..window.pixel_count().unwrap()).map(per_pixel).collect();
    let n: usize = counts.iter().map(|&c| c as usize).sum();
    let mut state = 0x1234_5678u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    let z: Vec<f32> = (0..n)
        .map(|_| (next() % 100_000) as f32 * 0.01 + 1.0)
        .collect();
    let zback: Vec<f32> = z.iter().map(|&z| z + (next() % 4) as f32).collect();
    let a: Vec<f32> = (0..n).map(|_| (next() % 1025) as f32 / 1024.0).collect();
    let r: Vec<f32> = (0..n).map(|_| (next() % 2048) as f32 / 256.0).collect();
    let id: Vec<u32> = (0..n).map(|_| next()).collect();
    DeepImage::new(
        window,
        &counts,
        vec![
            Channel::float("Z", z),
            Channel::float("ZBack", zback),
            Channel::half("A", a),
            Channel::half("R", r),
            Channel::uint("a.very.long.object.identifier.channel.name", id),
        ],
    )
    .unwrap()
}

fn assert_same_image(a: &DeepImage, b: &DeepImage) {
    assert_eq!(a.window(), b.window());
    assert_eq!(a.offsets(), b.offsets());
    for c in a.channels() {
        let d = b.channel(&c.name).unwrap();
        assert_eq!(c, d, "channel {}", c.name);
    }
}

#[test]
fn a_hundred_samples_per_pixel_round_trip_in_every_compression() {
    let img = synthetic(|_| 100);
    assert_eq!(img.total_samples(), 64 * 4 * 100);
    for compression in [Compression::Zips, Compression::Rle, Compression::None] {
        let options = WriteOptions {
            compression,
            threads: 2,
            ..WriteOptions::default()
        };
        let bytes = write_deep_to_vec(&img, &options).unwrap();
        let serial = WriteOptions {
            threads: 1,
            ..options.clone()
        };
        assert!(
            bytes == write_deep_to_vec(&img, &serial).unwrap(),
            "thread-independent"
        );
        let back = read_deep_bytes(&bytes, PartSelector::FirstDeep).unwrap();
        assert_same_image(&img, &back);
        let h = &read_headers(&bytes).unwrap()[0];
        assert_eq!(h.compression, compression);
        assert_eq!(h.chunk_count, 4);
        let names: Vec<&str> = h.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "A",
                "R",
                "Z",
                "ZBack",
                "a.very.long.object.identifier.channel.name"
            ]
        );
        // Version word: 2, deep, long names.
        assert_eq!(
            u32::from_le_bytes(bytes[4..8].try_into().unwrap()),
            2 | 0x800 | 0x400
        );
    }
}

#[test]
fn empty_pixels_and_rows_round_trip() {
    let img = synthetic(|p| if p / 64 == 1 { 0 } else { (p % 5) as u32 });
    for compression in [Compression::Zips, Compression::Rle, Compression::None] {
        let options = WriteOptions {
            compression,
            ..WriteOptions::default()
        };
        let bytes = write_deep_to_vec(&img, &options).unwrap();
        assert_same_image(
            &img,
            &read_deep_bytes(&bytes, PartSelector::Index(0)).unwrap(),
        );
    }
}

#[test]
fn truncated_and_corrupted_files_are_errors() {
    let img = synthetic(|p| (p % 7) as u32);
    let bytes = write_deep_to_vec(&img, &WriteOptions::default()).unwrap();
    for len in (0..bytes.len()).step_by(97) {
        assert!(read_deep_bytes(&bytes[..len], PartSelector::FirstDeep).is_err());
    }
    let mut state = 99u32;
    for _ in 0..300 {
        let mut b = bytes.clone();
        state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
        let at = (state >> 8) as usize % b.len();
        b[at] ^= 1 << (state % 8);
        // Either an error or an image: never a panic.
        let _ = read_deep_bytes(&b, PartSelector::FirstDeep);
    }
}

fn attr(out: &mut Vec<u8>, name: &str, ty: &str, value: &[u8]) {
    for s in [name, ty] {
        out.extend_from_slice(s.as_bytes());
        out.push(0);
    }
    out.extend_from_slice(&(value.len() as i32).to_le_bytes());
    out.extend_from_slice(value);
}

fn ints(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A header with channels A (HALF) and Z (FLOAT), NONE compression.
fn header(name: &str, kind: &str, w: [i32; 4], chunks: i32, tiles: Option<[u8; 9]>) -> Vec<u8> {
    let mut h = Vec::new();
    let mut ch = Vec::new();
    for (n, t) in [("A", 1), ("Z", 2)] {
        ch.extend_from_slice(n.as_bytes());
        ch.push(0);
        ch.extend(ints(&[t, 0, 1, 1]));
    }
    ch.push(0);
    attr(&mut h, "channels", "chlist", &ch);
    attr(&mut h, "chunkCount", "int", &ints(&[chunks]));
    attr(&mut h, "compression", "compression", &[0]);
    attr(&mut h, "dataWindow", "box2i", &ints(&w));
    attr(&mut h, "displayWindow", "box2i", &ints(&w));
    attr(&mut h, "lineOrder", "lineOrder", &[0]);
    attr(&mut h, "name", "string", name.as_bytes());
    attr(&mut h, "pixelAspectRatio", "float", &1f32.to_le_bytes());
    if let Some(t) = tiles {
        attr(&mut h, "tiles", "tiledesc", &t);
    }
    attr(&mut h, "type", "string", kind.as_bytes());
    attr(&mut h, "version", "int", &ints(&[1]));
    h.push(0);
    h
}

/// Samples of pixel (x, y) in the hand-made file, and the Z of sample k.
fn count(x: i32, y: i32) -> usize {
    ((x + y) % 3) as usize
}
fn z_of(x: i32, y: i32, k: usize) -> f32 {
    (x * 10 + y) as f32 + k as f32 * 0.25
}

/// One chunk with NONE compression: `coords` then the sizes, counts and data of the pixels
/// `xs` × `ys` (each row: cumulative counts; data per row: A then Z).
fn chunk(part: i32, coords: &[i32], xs: std::ops::Range<i32>, ys: std::ops::Range<i32>) -> Vec<u8> {
    let (mut table, mut data) = (Vec::new(), Vec::new());
    for y in ys {
        let mut total = 0;
        let (mut a, mut z) = (Vec::new(), Vec::new());
        for x in xs.clone() {
            total += count(x, y) as i32;
            table.extend(ints(&[total]));
            for k in 0..count(x, y) {
                a.extend_from_slice(&half::f16::from_f32(0.5).to_bits().to_le_bytes());
                z.extend_from_slice(&z_of(x, y, k).to_le_bytes());
            }
        }
        data.extend(a);
        data.extend(z);
    }
    let mut c = ints(&[part]);
    c.extend(ints(coords));
    for n in [table.len(), data.len(), data.len()] {
        c.extend_from_slice(&(n as u64).to_le_bytes());
    }
    c.extend(table);
    c.extend(data);
    c
}

#[test]
fn multipart_file_with_a_mipmapped_deep_tiled_part() {
    // Part 0: scanlines over (0,0)-(1,1). Part 1: tiles 3×2, mip levels (ROUND_DOWN) over
    // (1,2)-(7,6): level 0 has 3×3 tiles, then 3×2 (1 tile) and 1×1 (1 tile): 11 chunks.
    let mut tiles = [0u8; 9];
    tiles[..4].copy_from_slice(&3u32.to_le_bytes());
    tiles[4..8].copy_from_slice(&2u32.to_le_bytes());
    tiles[8] = 1;
    let mut file = vec![0x76, 0x2f, 0x31, 0x01];
    file.extend_from_slice(&(2u32 | 0x800 | 0x1000).to_le_bytes());
    file.extend(header("lines", "deepscanline", [0, 0, 1, 1], 2, None));
    file.extend(header("tiles", "deeptile", [1, 2, 7, 6], 11, Some(tiles)));
    file.push(0);
    let mut chunks = vec![chunk(0, &[0], 0..2, 0..1), chunk(0, &[1], 0..2, 1..2)];
    for ty in 0..3 {
        for tx in 0..3 {
            let x0 = 1 + 3 * tx;
            let y0 = 2 + 2 * ty;
            chunks.push(chunk(
                1,
                &[tx, ty, 0, 0],
                x0..(x0 + 3).min(8),
                y0..(y0 + 2).min(7),
            ));
        }
    }
    let tables_len = 13 * 8;
    let mut at = (file.len() + tables_len) as u64;
    let mut offsets = Vec::new();
    for c in &chunks {
        offsets.push(at);
        at += c.len() as u64;
    }
    // Levels 1 and 2 point at a level-0 chunk: they must never be decoded.
    let table: Vec<u64> = [&offsets[..2], &offsets[2..], &[offsets[2], offsets[2]]].concat();
    for o in table {
        file.extend_from_slice(&o.to_le_bytes());
    }
    for c in &chunks {
        file.extend_from_slice(c);
    }

    let headers = read_headers(&file).unwrap();
    assert_eq!(headers.len(), 2);
    assert!(matches!(headers[1].storage, Storage::DeepTiled(_)));
    for (selector, window) in [
        (PartSelector::Name("tiles".into()), Window::new(1, 2, 7, 6)),
        (PartSelector::Index(1), Window::new(1, 2, 7, 6)),
        (PartSelector::FirstDeep, Window::new(0, 0, 1, 1)),
    ] {
        let part = read_deep_part_bytes(&file, &selector, 0).unwrap();
        let img = part.to_image().unwrap();
        assert_eq!(img.window(), window);
        for y in window.y_min..=window.y_max {
            for x in window.x_min..=window.x_max {
                let r = img.samples_at(x, y);
                assert_eq!(r.len(), count(x, y), "pixel ({x}, {y})");
                for (k, i) in r.enumerate() {
                    assert_eq!(img.float("Z").unwrap()[i], z_of(x, y, k));
                    assert_eq!(img.float("A").unwrap()[i], 0.5);
                }
            }
        }
    }
    assert!(read_deep_part_bytes(&file, &PartSelector::Name("nope".into()), 0).is_err());
    assert!(read_deep_part_bytes(&file, &PartSelector::Index(2), 0).is_err());
    let all = deepcut::exr::read_deep_file_bytes(&file, 1).unwrap();
    assert_eq!(all.parts.len(), 2);
    assert_eq!(all.parts[1].index(), 1);
}

/// True when `name` is an id channel of `flat`, after checking that the file holds it as
/// UINT with the same values; false for a float channel.
fn ids_match(flat: &deepcut::FlatImage, name: &str, data: &::exr::prelude::FlatSamples) -> bool {
    let Some(c) = flat.id_index(name) else {
        return false;
    };
    let n = flat.id_names().len();
    let want: Vec<u32> = flat.ids().iter().skip(c).step_by(n).copied().collect();
    match data {
        ::exr::prelude::FlatSamples::U32(v) => assert_eq!(v, &want, "{name}"),
        _ => panic!("{name}: an id channel not written as UINT"),
    }
    true
}

#[test]
fn flat_results_write_as_half_and_float_exr() {
    use ::exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
    let img = synthetic(|p| (p % 3) as u32);
    let flat = deepcut::flatten(&img, &deepcut::Options::default()).unwrap();
    assert!(!flat.id_names().is_empty(), "the synthetic image has ids");
    let dir = std::env::temp_dir().join(format!("deepcut-exr-flat-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ty in [deepcut::exr::FlatType::Half, deepcut::exr::FlatType::Float] {
        let path = dir.join(format!("{ty:?}.exr"));
        deepcut::exr::write_flat(&path, &flat, ty).unwrap();
        let back = read_all_flat_layers_from_file(&path).unwrap();
        let layer = &back.layer_data[0];
        let w = flat.window();
        assert_eq!(layer.size.0, w.width());
        assert_eq!(layer.attributes.layer_position.0, w.x_min);
        assert_eq!(layer.attributes.layer_position.1, w.y_min);
        for ch in &layer.channel_data.list {
            if ids_match(&flat, &ch.name.to_string(), &ch.sample_data) {
                continue;
            }
            let c = flat.channel_index(&ch.name.to_string()).unwrap();
            let n = flat.channel_names().len();
            let expected: Vec<f32> = flat.data().iter().skip(c).step_by(n).copied().collect();
            // Bits, not values: a written -0 or a NaN must come back as itself.
            let got: Vec<u32> = match (&ch.sample_data, ty) {
                (FlatSamples::F32(v), deepcut::exr::FlatType::Float) => {
                    v.iter().map(|a| a.to_bits()).collect()
                }
                (FlatSamples::F16(v), deepcut::exr::FlatType::Half) => {
                    v.iter().map(|a| u32::from(a.to_bits())).collect()
                }
                _ => panic!("wrong sample type"),
            };
            let want: Vec<u32> = match ty {
                deepcut::exr::FlatType::Float => expected.iter().map(|b| b.to_bits()).collect(),
                deepcut::exr::FlatType::Half => expected
                    .iter()
                    .map(|&b| u32::from(half::f16::from_f32(b).to_bits()))
                    .collect(),
            };
            assert_eq!(got, want, "{ty:?} {}", ch.name);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Per-channel types: Z written FLOAT among HALF colours (as `deepcut flatten` does for an
/// input whose Z is FLOAT), each channel's bits read back by the `exr` crate.
#[test]
fn flat_results_write_each_channel_in_its_own_type() {
    use ::exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
    use deepcut::exr::{FlatType, FlatWriteOptions};
    let img = synthetic(|p| (p % 3) as u32);
    let flat = deepcut::flatten(&img, &deepcut::Options::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("deepcut-exr-mixed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mixed.exr");
    let options = FlatWriteOptions {
        ty: FlatType::Half,
        channel_types: vec![
            ("Z".into(), FlatType::Float),
            ("NotThere".into(), FlatType::Float),
        ],
        ..Default::default()
    };
    deepcut::exr::write_flat_with(&path, &flat, &options).unwrap();
    let back = read_all_flat_layers_from_file(&path).unwrap();
    let n = flat.channel_names().len();
    let mut seen = 0;
    for ch in &back.layer_data[0].channel_data.list {
        let name = ch.name.to_string();
        if ids_match(&flat, &name, &ch.sample_data) {
            seen += 1;
            continue;
        }
        let c = flat.channel_index(&name).unwrap();
        let expected: Vec<f32> = flat.data().iter().skip(c).step_by(n).copied().collect();
        match &ch.sample_data {
            FlatSamples::F32(v) => {
                assert_eq!(name, "Z", "only Z is FLOAT");
                let got: Vec<u32> = v.iter().map(|a| a.to_bits()).collect();
                let want: Vec<u32> = expected.iter().map(|b| b.to_bits()).collect();
                assert_eq!(got, want, "{name}");
            }
            FlatSamples::F16(v) => {
                assert_ne!(name, "Z");
                let got: Vec<u16> = v.iter().map(|a| a.to_bits()).collect();
                let want: Vec<u16> = expected
                    .iter()
                    .map(|&b| half::f16::from_f32(b).to_bits())
                    .collect();
                assert_eq!(got, want, "{name}");
            }
            FlatSamples::U32(_) => panic!("{name}: UINT"),
        }
        seen += 1;
    }
    assert_eq!(seen, n + flat.id_names().len());
    std::fs::remove_dir_all(&dir).unwrap();
}
