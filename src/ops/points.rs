//! Deep samples as points in world space (Nuke's DeepToPoints), through the camera a header
//! records in OpenEXR's standard attributes: `worldToCamera` (camera space left-handed, +z the
//! viewing direction, objects in front at positive z, as RenderMan's) and `worldToNDC` (NDC
//! (0, 0) the display window's upper left corner, (1, 1) its lower right, y down). A sample at
//! pixel (x, y) with depth `Z` is the point of camera-space depth `Z` that projects to the
//! pixel's centre; a volume's point is at its front. Matrices act on row vectors, as Imath's
//! `M44f` does (`p' = p · M`, translation in the last row).

use crate::channel::{colour_lane, ChannelData};
use crate::error::{Error, Result};
use crate::exr::PartHeader;
use crate::image::DeepImage;
use crate::window::Window;

/// A 4 × 4 matrix, rows of a row-vector transform.
pub type Matrix = [[f64; 4]; 4];

/// The camera of an image: where its samples lie in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World to camera space.
    pub world_to_camera: Matrix,
    /// World to NDC (see the module docs).
    pub world_to_ndc: Matrix,
    /// The display window NDC spans.
    pub display: Window,
}

/// The names of the attributes a camera is read from.
pub const CAMERA_ATTRIBUTES: [&str; 2] = ["worldToCamera", "worldToNDC"];

impl Camera {
    /// The camera `header` records, or an error naming the attributes it lacks.
    pub fn from_header(header: &PartHeader) -> Result<Camera> {
        let find = |name: &str| {
            header
                .attributes
                .iter()
                .find(|a| a.name == name)
                .map(|a| (a.type_name.as_str(), a.value.as_slice()))
        };
        let mut m = [[[0.0; 4]; 4]; 2];
        for (k, name) in CAMERA_ATTRIBUTES.iter().enumerate() {
            m[k] = match find(name) {
                Some(("m44f", v)) if v.len() == 64 => matrix(v, 4),
                Some(("m44d", v)) if v.len() == 128 => matrix(v, 8),
                Some((t, _)) => {
                    return Err(Error::invalid_argument(format!(
                        "points: the header's {name} is a {t}, not a 4 x 4 matrix"
                    )))
                }
                None => {
                    return Err(Error::invalid_argument(format!(
                        "points: the header records no camera: it lacks {} (give the camera's \
                         matrices instead: deepcut points --world-to-camera M --world-to-ndc M)",
                        CAMERA_ATTRIBUTES
                            .iter()
                            .filter(|n| find(n).is_none())
                            .copied()
                            .collect::<Vec<_>>()
                            .join(" and ")
                    )))
                }
            };
        }
        Ok(Camera {
            world_to_camera: m[0],
            world_to_ndc: m[1],
            display: header.display_window,
        })
    }

    /// The world point of camera-space depth `z` seen through the centre of pixel (x, y);
    /// `None` when the projection there is degenerate.
    pub fn point(&self, x: i32, y: i32, z: f64) -> Option<[f64; 3]> {
        let to_world = invert(&self.world_to_camera)?;
        let c = product(&to_world, &self.world_to_ndc);
        self.point_with(&to_world, &c, x, y, z)
    }

    fn point_with(
        &self,
        to_world: &Matrix,
        c: &Matrix,
        x: i32,
        y: i32,
        z: f64,
    ) -> Option<[f64; 3]> {
        let d = self.display;
        let nx = (f64::from(x) - f64::from(d.x_min) + 0.5) / d.width() as f64;
        let ny = (f64::from(y) - f64::from(d.y_min) + 0.5) / d.height() as f64;
        // [X Y z 1] · C = [u v w h] with u = nx h and v = ny h: linear in X and Y.
        let row = |col: usize, n: f64| {
            (
                c[0][col] - n * c[0][3],
                c[1][col] - n * c[1][3],
                n * (c[2][3] * z + c[3][3]) - (c[2][col] * z + c[3][col]),
            )
        };
        let (a, b, e) = row(0, nx);
        let (p, q, f) = row(1, ny);
        let det = a * q - b * p;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let (cx, cy) = ((e * q - b * f) / det, (a * f - e * p) / det);
        let w = apply(to_world, [cx, cy, z, 1.0]);
        (w[3] != 0.0).then(|| [w[0] / w[3], w[1] / w[3], w[2] / w[3]])
    }
}

/// A deep image's samples as world points, in sample order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Points {
    /// Positions.
    pub positions: Vec<[f32; 3]>,
    /// Colour (R, G, B of the image's first layer), unpremultiplied by the sample's alpha
    /// where it is above 0.
    pub colours: Vec<[f32; 3]>,
    /// Alpha.
    pub alphas: Vec<f32>,
    /// Each id channel's name and values.
    pub ids: Vec<(String, Vec<u32>)>,
}

/// The samples of `image` as points in the world `camera` sees (see the module docs). Samples
/// at an infinite depth, or where the camera's projection is degenerate, are left out.
pub fn points(image: &DeepImage, camera: &Camera) -> Result<Points> {
    for (name, m) in CAMERA_ATTRIBUTES
        .iter()
        .zip([&camera.world_to_camera, &camera.world_to_ndc])
    {
        if let Some(v) = m.iter().flatten().find(|v| !v.is_finite()) {
            return Err(Error::invalid_argument(format!(
                "points: {name} holds {v}, not a finite number"
            )));
        }
    }
    let to_world = invert(&camera.world_to_camera)
        .ok_or_else(|| Error::invalid_argument("points: worldToCamera is not invertible"))?;
    let c = product(&to_world, &camera.world_to_ndc);
    let l = image.layout();
    let floats = |i: usize| match &image.channels()[i].data {
        ChannelData::Float(v) => v.as_slice(),
        ChannelData::Uint(_) => &[],
    };
    let z = floats(l.z);
    let alpha = |s: usize| match (l.alpha, l.coloured_alpha) {
        (Some(a), _) => floats(a)[s],
        (None, Some(c)) => (floats(c[0])[s] + floats(c[1])[s] + floats(c[2])[s]) / 3.0,
        _ => 1.0,
    };
    // The first R, G and B channels (of the unnamed layer when it has them).
    let mut rgb: [Option<usize>; 3] = [None; 3];
    for &i in &l.colours {
        let lane = colour_lane(&image.channels()[i].name);
        if (1..=3).contains(&lane) {
            let slot = &mut rgb[lane - 1];
            let plain = !image.channels()[i].name.contains('.');
            if slot.is_none() || plain {
                *slot = Some(i);
            }
        }
    }
    let mut out = Points {
        ids: l
            .ids
            .iter()
            .map(|&i| (image.channels()[i].name.clone(), Vec::new()))
            .collect(),
        ..Points::default()
    };
    let w = image.window();
    for (p, span) in image.offsets().windows(2).enumerate() {
        let (x, y) = (
            w.x_min + (p % w.width()) as i32,
            w.y_min + (p / w.width()) as i32,
        );
        for s in span[0]..span[1] {
            if !z[s].is_finite() {
                continue;
            }
            let Some(pos) = camera.point_with(&to_world, &c, x, y, f64::from(z[s])) else {
                continue;
            };
            let a = alpha(s);
            let colour = rgb.map(|c| {
                let v = c.map_or(0.0, |i| floats(i)[s]);
                if a > 0.0 {
                    v / a
                } else {
                    v
                }
            });
            out.positions.push(pos.map(|v| v as f32));
            out.colours.push(colour);
            out.alphas.push(a);
            for ((_, ids), &i) in out.ids.iter_mut().zip(&l.ids) {
                if let ChannelData::Uint(v) = &image.channels()[i].data {
                    ids.push(v[s]);
                }
            }
        }
    }
    Ok(out)
}

/// A matrix from 16 little-endian floats of `size` bytes each, row by row.
fn matrix(v: &[u8], size: usize) -> Matrix {
    let mut m = [[0.0; 4]; 4];
    for (k, chunk) in v.chunks_exact(size).enumerate() {
        m[k / 4][k % 4] = match size {
            4 => f64::from(f32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]])),
            _ => f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8])),
        };
    }
    m
}

/// `a · b`.
fn product(a: &Matrix, b: &Matrix) -> Matrix {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (col, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[r][k] * b[k][col]).sum();
        }
    }
    m
}

/// The row vector `p · m`.
fn apply(m: &Matrix, p: [f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (col, o) in out.iter_mut().enumerate() {
        *o = (0..4).map(|k| p[k] * m[k][col]).sum();
    }
    out
}

/// The inverse of `m` by Gauss–Jordan elimination with partial pivoting; `None` when singular.
fn invert(m: &Matrix) -> Option<Matrix> {
    let mut a = *m;
    let mut inv = [[0.0; 4]; 4];
    for (k, row) in inv.iter_mut().enumerate() {
        row[k] = 1.0;
    }
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col] == 0.0 || !a[pivot][col].is_finite() {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for k in 0..4 {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for r in 0..4 {
            if r != col {
                let f = a[r][col];
                for k in 0..4 {
                    a[r][k] -= f * a[col][k];
                    inv[r][k] -= f * inv[col][k];
                }
            }
        }
    }
    Some(inv)
}

/// The `m44f` attribute value of `m` (16 little-endian floats, row by row), for writing a
/// camera into a header.
pub fn m44f_bytes(m: &Matrix) -> Vec<u8> {
    m.iter()
        .flatten()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::Channel;
    use crate::exr::Attribute;

    /// A perspective camera at `eye` looking down +z, field of view 90° over a square
    /// display window of `size` pixels: camera x = world x - eye, camera y = eye - world y.
    fn perspective(size: u32, eye: [f64; 3]) -> Camera {
        let mut to_camera = [[0.0; 4]; 4];
        to_camera[0][0] = 1.0;
        to_camera[1][1] = -1.0;
        to_camera[2][2] = 1.0;
        to_camera[3] = [-eye[0], eye[1], -eye[2], 1.0];
        // NDC x = (X/z + 1) / 2, y = (1 - Y/z) / 2: as row-vector columns with w = z.
        let proj = [
            [0.5, 0.0, 0.0, 0.0],
            [0.0, -0.5, 0.0, 0.0],
            [0.5, 0.5, 1.0, 1.0],
            [0.0, 0.0, 0.0, 0.0],
        ];
        Camera {
            world_to_camera: to_camera,
            world_to_ndc: product(&to_camera, &proj),
            display: Window::new(0, 0, size as i32 - 1, size as i32 - 1),
        }
    }

    #[test]
    fn points_project_back_to_their_pixels() {
        let cam = perspective(64, [1.0, 2.0, -10.0]);
        for (x, y, z) in [(0, 0, 1.0), (31, 40, 7.5), (63, 63, 100.0), (10, 50, 0.25)] {
            let p = cam.point(x, y, z).unwrap();
            let h = apply(&cam.world_to_ndc, [p[0], p[1], p[2], 1.0]);
            let (nx, ny) = (h[0] / h[3], h[1] / h[3]);
            assert!(
                (nx * 64.0 - (f64::from(x) + 0.5)).abs() < 1e-9,
                "x {x}: {nx}"
            );
            assert!(
                (ny * 64.0 - (f64::from(y) + 0.5)).abs() < 1e-9,
                "y {y}: {ny}"
            );
            let c = apply(&cam.world_to_camera, [p[0], p[1], p[2], 1.0]);
            assert!((c[2] - z).abs() < 1e-9, "depth {z}: {}", c[2]);
        }
    }

    #[test]
    fn images_with_and_without_a_camera() {
        let img = DeepImage::new(
            Window::new(0, 0, 1, 0),
            &[1, 2],
            vec![
                Channel::float("Z", vec![5.0, 1.0, f32::INFINITY]),
                Channel::float("A", vec![0.5, 1.0, 1.0]),
                Channel::float("R", vec![0.25, 0.5, 0.1]),
                Channel::uint("id", vec![7, 8, 9]),
            ],
        )
        .unwrap();
        let cam = perspective(2, [0.0; 3]);
        let pts = points(&img, &cam).unwrap();
        assert_eq!(pts.positions.len(), 2, "the point at infinity is left out");
        // Matrices that are not finite, or not invertible, are refused by name.
        for (k, v) in [(0, f64::NAN), (1, f64::INFINITY)] {
            let mut bad = cam;
            [&mut bad.world_to_camera, &mut bad.world_to_ndc][k][2][1] = v;
            let e = points(&img, &bad).unwrap_err();
            assert!(e.message().contains(CAMERA_ATTRIBUTES[k]), "{e}");
        }
        let mut flat = cam;
        flat.world_to_camera = [[0.0; 4]; 4];
        let e = points(&img, &flat).unwrap_err();
        assert!(e.message().contains("not invertible"), "{e}");
        assert_eq!(pts.colours[0], [0.5, 0.0, 0.0]);
        assert_eq!(pts.ids, vec![("id".to_string(), vec![7, 8])]);
        // Through a file's header: written as m44f attributes, read back.
        let write = |attributes: Vec<Attribute>| {
            let options = crate::exr::WriteOptions {
                display_window: Some(cam.display),
                carried: crate::exr::Carried {
                    attributes,
                    ..crate::exr::Carried::default()
                },
                ..crate::exr::WriteOptions::default()
            };
            let bytes = crate::exr::write_deep_to_vec(&img, &options).unwrap();
            crate::exr::read_headers(&bytes).unwrap().remove(0)
        };
        let e = Camera::from_header(&write(Vec::new())).unwrap_err();
        assert!(e.message().contains("worldToCamera and worldToNDC"), "{e}");
        let header = write(vec![
            Attribute {
                name: "worldToCamera".into(),
                type_name: "m44f".into(),
                value: m44f_bytes(&cam.world_to_camera),
            },
            Attribute {
                name: "worldToNDC".into(),
                type_name: "m44f".into(),
                value: m44f_bytes(&cam.world_to_ndc),
            },
        ]);
        let read = Camera::from_header(&header).unwrap();
        let again = points(&img, &read).unwrap();
        for (a, b) in again.positions.iter().zip(&pts.positions) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() <= 1e-6 * b[k].abs().max(1.0));
            }
        }
    }
}
