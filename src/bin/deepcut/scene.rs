//! The built-in demo scene, rendered as separate deep passes: opaque spheres, a cloud of
//! semi-transparent particles, and a sphere that is only a holdout (a cutout object).

use deepcut::{Channel, DeepImage, Result, Window};

/// A sphere seen by an orthographic camera looking down +z.
struct Sphere {
    centre: [f32; 3],
    radius: f32,
    colour: [f32; 3],
}

/// One sample for a pass: depth, alpha, premultiplied colour.
type Hit = (f32, f32, [f32; 3]);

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
    Some((s.centre[2] - h, alpha, c))
}

/// A deep pass from a per-pixel sample function.
fn pass(size: u32, f: impl Fn(f32, f32, &mut Vec<Hit>)) -> Result<DeepImage> {
    let window = Window::from_origin(0, 0, size, size)?;
    let mut counts = Vec::new();
    let (mut z, mut a, mut r, mut g, mut b) = (vec![], vec![], vec![], vec![], vec![]);
    let mut hits = Vec::new();
    for py in 0..size {
        for px in 0..size {
            hits.clear();
            f(px as f32 + 0.5, py as f32 + 0.5, &mut hits);
            counts.push(hits.len() as u32);
            for &(hz, ha, hc) in &hits {
                z.push(hz);
                a.push(ha);
                r.push(hc[0]);
                g.push(hc[1]);
                b.push(hc[2]);
            }
        }
    }
    DeepImage::new(
        window,
        &counts,
        vec![
            Channel::float("Z", z),
            Channel::half("A", a),
            Channel::half("R", r),
            Channel::half("G", g),
            Channel::half("B", b),
        ],
    )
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
    let spheres = [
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
    ];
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
                .map(|(z, a, c)| (z, a * 0.35, c.map(|c| c * 0.35))),
        )
    })?;
    let cut = pass(size, |x, y, out| {
        out.extend(hit(&holdout, x, y).map(|(z, a, _)| (z, a, [0.0; 3])))
    })?;
    Ok(vec![
        ("surfaces", surfaces, false),
        ("particles", cloud, false),
        ("holdout", cut, true),
    ])
}
