//! The built-in demo scene, rendered as separate deep passes: opaque spheres, a cloud of
//! semi-transparent particles, a slab of exponential fog (one volume sample per pixel), and a
//! sphere that is only a holdout (a cutout object). The world is in pixels: x to the right,
//! y down the image, z the depth; the camera is orthographic, looking down +z (its
//! [`camera`], recorded in the passes' headers).

use deepcut::ops::Camera;
use deepcut::{Channel, DeepImage, Result, Window};

/// The scene's camera at `size`² pixels, as OpenEXR's `worldToCamera` and `worldToNDC` take
/// it (row vectors, translation in the last row): camera space centred on the frame, x right,
/// y up, z forward (left-handed, as OpenEXR's camera space is); NDC (0, 0) the frame's upper
/// left corner, (1, 1) its lower right, so pixel (x, y)'s centre is world (x + 1/2, y + 1/2)
/// at every depth. For a size that is a power of two every entry is exact in f32.
pub fn camera(size: u32) -> Camera {
    let s = f64::from(size);
    Camera {
        world_to_camera: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, -1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [-s / 2.0, s / 2.0, 0.0, 1.0],
        ],
        world_to_ndc: [
            [1.0 / s, 0.0, 0.0, 0.0],
            [0.0, 1.0 / s, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        display: Window::new(0, 0, size as i32 - 1, size as i32 - 1),
    }
}

/// The opaque spheres of the `surfaces` pass at `size`² pixels: centre and radius (for the
/// tests, which take this file in through `#[path]`).
#[allow(dead_code)]
pub fn spheres(size: u32) -> Vec<([f32; 3], f32)> {
    opaque(size).iter().map(|s| (s.centre, s.radius)).collect()
}

fn opaque(size: u32) -> [Sphere; 2] {
    let s = size as f32;
    [
        Sphere {
            centre: [0.35 * s, 0.45 * s, 10.0 * s],
            radius: 0.22 * s,
            colour: [0.9, 0.3, 0.2],
        },
        Sphere {
            centre: [0.65 * s, 0.55 * s, 10.3 * s],
            radius: 0.25 * s,
            colour: [0.2, 0.5, 0.9],
        },
    ]
}

/// A sphere seen by an orthographic camera looking down +z.
struct Sphere {
    centre: [f32; 3],
    radius: f32,
    colour: [f32; 3],
}

/// One sample for a pass: front depth, back depth (equal for a point), alpha, premultiplied
/// colour.
type Hit = (f32, f32, f32, [f32; 3]);

/// Front hit of `s` at pixel centre (x, y) with an antialiased edge (alpha from the distance
/// to the silhouette, one pixel wide), shaded by a fixed light.
fn hit(s: &Sphere, x: f32, y: f32) -> Option<Hit> {
    let (dx, dy) = (x - s.centre[0], y - s.centre[1]);
    let d2 = dx * dx + dy * dy;
    let edge = s.radius - d2.sqrt();
    if edge <= -0.5 {
        return None;
    }
    let alpha = (edge + 0.5).clamp(0.0, 1.0);
    let h = (s.radius * s.radius - d2).max(0.0).sqrt();
    let n = [dx / s.radius, dy / s.radius, -h / s.radius];
    let light = [-0.4f32, -0.5, -0.77];
    let lambert = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]).max(0.0) * 0.85 + 0.15;
    let c = s.colour.map(|c| c * lambert * alpha);
    let z = s.centre[2] - h;
    Some((z, z, alpha, c))
}

/// A deep pass from a per-pixel sample function; it gets a `ZBack` channel when some sample
/// is a volume.
fn pass(size: u32, f: impl Fn(f32, f32, &mut Vec<Hit>)) -> Result<DeepImage> {
    let window = Window::from_origin(0, 0, size, size)?;
    let mut counts = Vec::new();
    let (mut z, mut zb, mut a) = (vec![], vec![], vec![]);
    let (mut r, mut g, mut b) = (vec![], vec![], vec![]);
    let mut hits = Vec::new();
    for py in 0..size {
        for px in 0..size {
            hits.clear();
            f(px as f32 + 0.5, py as f32 + 0.5, &mut hits);
            counts.push(hits.len() as u32);
            for &(hz, hzb, ha, hc) in &hits {
                z.push(hz);
                zb.push(hzb);
                a.push(ha);
                r.push(hc[0]);
                g.push(hc[1]);
                b.push(hc[2]);
            }
        }
    }
    let volumes = z.iter().zip(&zb).any(|(f, b)| b > f);
    let mut channels = vec![Channel::float("Z", z)];
    if volumes {
        channels.push(Channel::float("ZBack", zb));
    }
    channels.extend([
        Channel::half("A", a),
        Channel::half("R", r),
        Channel::half("G", g),
        Channel::half("B", b),
    ]);
    DeepImage::new(window, &counts, channels)
}

/// A small deterministic generator (xorshift), so the scene is the same on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The passes of the scene at `size`² pixels: (name, image, is a holdout).
pub fn render(size: u32) -> Result<Vec<(&'static str, DeepImage, bool)>> {
    let s = size as f32;
    let spheres = opaque(size);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let particles: Vec<Sphere> = (0..400)
        .map(|_| Sphere {
            centre: [rng.next() * s, rng.next() * s, (9.5 + rng.next()) * s],
            radius: (0.01 + 0.03 * rng.next()) * s,
            colour: [0.9, 0.85, 0.6],
        })
        .collect();
    let holdout = Sphere {
        centre: [0.5 * s, 0.3 * s, 9.9 * s],
        radius: 0.15 * s,
        colour: [0.0; 3],
    };
    let surfaces = pass(size, |x, y, out| {
        out.extend(spheres.iter().filter_map(|sp| hit(sp, x, y)))
    })?;
    let cloud = pass(size, |x, y, out| {
        out.extend(
            particles
                .iter()
                .filter_map(|p| hit(p, x, y))
                .map(|(z, zb, a, c)| (z, zb, a * 0.35, c.map(|c| c * 0.35))),
        )
    })?;
    let cut = pass(size, |x, y, out| {
        out.extend(hit(&holdout, x, y).map(|(z, zb, a, _)| (z, zb, a, [0.0; 3])))
    })?;
    // Fog filling the depths of the spheres and particles, denser towards the bottom:
    // optical depth 0.15 at the top to 0.9 at the bottom across the slab.
    let fog = pass(size, |_, y, out| {
        let alpha = 1.0 - (-(0.15 + 0.75 * y / s)).exp();
        let colour = [0.55, 0.6, 0.7].map(|c| c * alpha);
        out.push((9.6 * s, 10.6 * s, alpha, colour));
    })?;
    Ok(vec![
        ("surfaces", surfaces, false),
        ("particles", cloud, false),
        ("fog", fog, false),
        ("holdout", cut, true),
    ])
}
