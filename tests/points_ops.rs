//! Points through the file call: a deep file whose header records a perspective camera
//! (`worldToCamera`, `worldToNDC` as m44f) written as binary PLY: every sample at a finite
//! depth one vertex, the library's points bit for bit, each projecting back to its pixel's
//! centre at its depth; the same bytes for any block size; a given camera used over the
//! file's display window; a file without a camera refused with an error naming the
//! attributes, nothing written.

mod common;

use common::ply;
use common::tmp::Tmp;
use deepcut::exr::{write_deep, Attribute, Carried, WriteOptions};
use deepcut::files::{self, FileOptions};
use deepcut::ops::{m44f_bytes, Camera, Matrix};
use deepcut::{Channel, DeepImage, Window};
use std::time::Instant;

/// A perspective camera at `eye` looking down +z with a 90° field across the width of
/// `display`: camera x = world x - eye x, camera y = eye y - world y (y up), z forward.
fn camera(display: Window, eye: [f64; 3]) -> Camera {
    let mut to_camera = [[0.0; 4]; 4];
    to_camera[0][0] = 1.0;
    to_camera[1][1] = -1.0;
    to_camera[2][2] = 1.0;
    to_camera[3] = [-eye[0], eye[1], -eye[2], 1.0];
    let aspect = display.width() as f64 / display.height() as f64;
    // NDC x = (X / z + 1) / 2, y = (1 - aspect Y / z) / 2, as row-vector columns (w = z).
    let proj: Matrix = [
        [0.5, 0.0, 0.0, 0.0],
        [0.0, -0.5 * aspect, 0.0, 0.0],
        [0.5, 0.5, 1.0, 1.0],
        [0.0, 0.0, 0.0, 0.0],
    ];
    let mut ndc = [[0.0; 4]; 4];
    for (r, row) in ndc.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| to_camera[r][k] * proj[k][c]).sum();
        }
    }
    Camera {
        world_to_camera: to_camera,
        world_to_ndc: ndc,
        display,
    }
}

/// `p · m` for a point.
fn apply(m: &Matrix, p: [f64; 3]) -> [f64; 4] {
    let v = [p[0], p[1], p[2], 1.0];
    let mut out = [0.0; 4];
    for (c, o) in out.iter_mut().enumerate() {
        *o = (0..4).map(|k| v[k] * m[k][c]).sum();
    }
    out
}

/// A 40 x 30 image over a 48 x 36 frame: 0 to 3 samples per pixel, one at +inf, ids.
fn image() -> DeepImage {
    let w = Window::new(4, 3, 43, 32);
    let (mut counts, mut z, mut a, mut r, mut id) = (vec![], vec![], vec![], vec![], vec![]);
    for p in 0..w.width() * w.height() {
        let n = (p * 7 % 4) as u32;
        counts.push(n);
        for k in 0..n {
            let depth = if p == 77 && k == 0 {
                f32::INFINITY
            } else {
                1.0 + ((p * 13 + k as usize * 5) % 97) as f32 * 0.37
            };
            z.push(depth);
            a.push(0.25 + 0.25 * k as f32);
            r.push(0.1 * (k + 1) as f32);
            id.push(p as u32 * 10 + k);
        }
    }
    let g = r.iter().map(|v| v * 0.5).collect();
    let b = r.iter().map(|v| v * 2.0).collect();
    DeepImage::new(
        w,
        &counts,
        vec![
            Channel::float("Z", z),
            Channel::half("A", a),
            Channel::half("R", r),
            Channel::half("G", g),
            Channel::half("B", b),
            Channel::uint("id", id),
        ],
    )
    .unwrap()
}

fn display() -> Window {
    Window::new(0, 0, 47, 35)
}

/// Writes `img` to `path` with `camera` in its header (or none).
fn write(path: &str, img: &DeepImage, camera: Option<&Camera>) {
    let attributes = camera.map_or(Vec::new(), |c| {
        vec![
            Attribute {
                name: "worldToCamera".into(),
                type_name: "m44f".into(),
                value: m44f_bytes(&c.world_to_camera),
            },
            Attribute {
                name: "worldToNDC".into(),
                type_name: "m44f".into(),
                value: m44f_bytes(&c.world_to_ndc),
            },
        ]
    });
    let o = WriteOptions {
        display_window: Some(display()),
        carried: Carried {
            attributes,
            ..Carried::default()
        },
        ..WriteOptions::default()
    };
    write_deep(path, img, &o).unwrap();
}

#[test]
fn every_sample_is_a_vertex_where_the_camera_sees_it() {
    let t = Tmp::new("points");
    let img = image();
    let cam = camera(display(), [3.0, -2.0, -20.0]);
    let input = t.file("in.exr");
    write(&input, &img, Some(&cam));
    let out = t.file("points.ply");
    let started = Instant::now();
    let fo = FileOptions::default();
    let s = files::points(&input, None, &out, &fo, &mut files::quiet()).unwrap();
    let took = started.elapsed().as_secs_f64();
    assert!(s.from_header);
    let (header, vertices) = ply::read(&out);
    assert!(
        header.contains(&"property uint id".to_string()),
        "{header:?}"
    );
    let finite = img
        .float("Z")
        .unwrap()
        .iter()
        .filter(|z| z.is_finite())
        .count();
    assert_eq!(vertices.len(), finite);
    assert_eq!(s.points, finite);
    assert_eq!(s.input_samples, img.total_samples());
    // The library's points of the file's samples (HALF colour) through the camera as the
    // header stores it (m44f), bit for bit.
    let (img, header) = files::read_image(&input, &fo, &mut files::quiet()).unwrap();
    let stored = Camera::from_header(&header).unwrap();
    let want = deepcut::ops::points(&img, &stored).unwrap();
    for (v, k) in vertices.iter().zip(0..) {
        assert_eq!(v.p.map(f32::to_bits), want.positions[k].map(f32::to_bits));
        assert_eq!(v.rgb.map(f32::to_bits), want.colours[k].map(f32::to_bits));
        assert_eq!(v.alpha.to_bits(), want.alphas[k].to_bits());
        assert_eq!(v.ids, vec![want.ids[0].1[k]]);
    }
    // Each projects back through the camera to its pixel's centre at its sample's depth.
    let (mut k, mut worst) = (0, 0f64);
    let w = img.window();
    let z = img.float("Z").unwrap();
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            for s in img.samples_at(x, y) {
                if !z[s].is_finite() {
                    continue;
                }
                let p = vertices[k].p.map(f64::from);
                let h = apply(&stored.world_to_ndc, p);
                let px = h[0] / h[3] * 48.0 - (f64::from(x) + 0.5);
                let py = h[1] / h[3] * 36.0 - (f64::from(y) + 0.5);
                let depth = apply(&stored.world_to_camera, p)[2] - f64::from(z[s]);
                // Positions are f32: about 2^-24 of the largest coordinate (|z| <= 60 here).
                assert!(px.abs() < 1e-4 && py.abs() < 1e-4, "({x}, {y}): {px} {py}");
                assert!(depth.abs() < 1e-5, "({x}, {y}): depth off by {depth}");
                worst = worst.max(px.abs()).max(py.abs());
                k += 1;
            }
        }
    }
    // The same bytes for any block size.
    let whole = std::fs::read(&out).unwrap();
    for rows in [Some(0), Some(1), Some(7)] {
        let other = t.file("other.ply");
        let fo = FileOptions {
            block_rows: rows,
            ..FileOptions::default()
        };
        files::points(&input, None, &other, &fo, &mut files::quiet()).unwrap();
        assert!(
            std::fs::read(&other).unwrap() == whole,
            "block rows {rows:?}"
        );
    }
    println!(
        "[figures] points: {} samples to {} PLY vertices in {took:.4} s, each within \
         {worst:.1e} pixels of its pixel's centre",
        s.input_samples, s.points
    );
}

#[test]
fn a_camera_given_or_missing() {
    let t = Tmp::new("points-camera");
    let img = image();
    let input = t.file("bare.exr");
    write(&input, &img, None);
    let out = t.file("never.ply");
    let fo = FileOptions::default();
    let e = files::points(&input, None, &out, &fo, &mut files::quiet()).unwrap_err();
    assert!(e.message().contains("worldToCamera and worldToNDC"), "{e}");
    assert!(e.message().contains("bare.exr"), "{e}");
    assert!(!std::path::Path::new(&out).exists());
    // Given: its matrices over the file's display window (its own window is not used).
    let img = files::read_image(&input, &fo, &mut files::quiet())
        .unwrap()
        .0;
    let cam = camera(display(), [0.0, 0.0, -15.0]);
    let given = Camera {
        display: Window::new(0, 0, 9, 9),
        ..cam
    };
    let out = t.file("given.ply");
    let s = files::points(&input, Some(&given), &out, &fo, &mut files::quiet()).unwrap();
    assert!(!s.from_header);
    assert_eq!(s.camera.display, display());
    let want = deepcut::ops::points(&img, &cam).unwrap();
    let (_, vertices) = ply::read(&out);
    assert_eq!(vertices.len(), want.positions.len());
    for (v, p) in vertices.iter().zip(&want.positions) {
        assert_eq!(v.p.map(f32::to_bits), p.map(f32::to_bits));
    }
}
