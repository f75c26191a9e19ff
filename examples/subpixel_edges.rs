//! Renders the anti-aliased edge scene of `tests/subpixel_edges.rs` (a disc in front of a
//! fog meeting a rectangle behind it inside pixels) and writes, as flat EXRs in a folder: the
//! supersampled reference, the plain deep merge of the passes (coverage in alpha), the merge
//! per subpixel of the passes with masks, and each merge's absolute error against the
//! reference, scaled by 8 (for `scripts/pictures.sh`); and the deep merge of the passes with
//! masks as a deep EXR, `masked_merge.exr` (for `scripts/opendcx_compare.sh`).
//!
//!   cargo run --release --example subpixel_edges -- FOLDER [WIDTH HEIGHT]

#[path = "../tests/common/edges.rs"]
mod edges;

use deepcut::exr::{write_deep, write_flat, FlatType, WriteOptions};
use deepcut::{merge, merge_flat, DeepImage, FlatImage, Options};
use std::path::Path;

/// |a − reference| × 8 per colour, alpha 1.
fn error_map(a: &FlatImage, reference: &FlatImage) -> deepcut::Result<FlatImage> {
    let w = reference.window();
    let mut data = Vec::new();
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            for ch in ["R", "G", "B"] {
                let d = a.value(x, y, ch).unwrap_or(0.0) - reference.value(x, y, ch).unwrap_or(0.0);
                data.push(d.abs() * 8.0);
            }
            data.push(1.0);
        }
    }
    FlatImage::new(w, ["R", "G", "B", "A"].map(String::from).to_vec(), data)
}

fn main() -> deepcut::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(folder) = args.first() else {
        eprintln!("usage: subpixel_edges FOLDER [WIDTH HEIGHT]");
        std::process::exit(2);
    };
    let size = |i: usize, d: u32| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (width, height) = (size(1, 128), size(2, 96));
    let scene = edges::render(width, height, false)?;
    let mut all = scene.all;
    let reference = all.finish()?;
    let mut masked = Vec::new();
    for p in &scene.passes {
        masked.push(p.finish_deep_masked()?.0);
    }
    let plain: Vec<DeepImage> = masked.iter().map(edges::plain).collect();
    let o = Options::default();
    let plain_merge = merge_flat(&plain.iter().collect::<Vec<_>>(), &o)?;
    let sub_merge = merge_flat(&masked.iter().collect::<Vec<_>>(), &o)?;
    let dir = Path::new(folder);
    std::fs::create_dir_all(dir)
        .map_err(|e| deepcut::Error::new(deepcut::ErrorKind::Io, e.to_string()))?;
    let out = |name: &str, img: &FlatImage| write_flat(dir.join(name), img, FlatType::Float);
    out("reference.exr", &reference)?;
    out("plain.exr", &plain_merge)?;
    out("subpixel.exr", &sub_merge)?;
    out("plain_error.exr", &error_map(&plain_merge, &reference)?)?;
    out("subpixel_error.exr", &error_map(&sub_merge, &reference)?)?;
    let deep = merge(&masked.iter().collect::<Vec<_>>(), &o)?;
    write_deep(
        dir.join("masked_merge.exr"),
        &deep,
        &WriteOptions::default(),
    )?;
    let (pe, pp) = edges::edge_error(&plain_merge, &reference);
    let (se, sp) = edges::edge_error(&sub_merge, &reference);
    println!("plain deep merge: max error {pe:.4}, {pp} pixels above 1/256");
    println!("subpixel merge:   max error {se:.2e}, {sp} pixels above 1/256");
    Ok(())
}
