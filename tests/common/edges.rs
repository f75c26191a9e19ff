//! A scene with anti-aliased edges for per-subpixel compositing: a red disc (opaque, at depth
//! 2) in front of a slab of fog (four thin slices between depths 4 and 6, over the whole
//! frame) and, behind the fog at depth 8, a green rectangle with the disc's shape cut out of
//! it, so that the disc and the rectangle meet inside the pixels along the disc's edge. Each
//! object is rendered as its own deep pass through the render-time compositor at 8×8
//! subpixels (a fragment at every subpixel centre it covers), recorded with masks; the
//! supersampled reference is the compositor given every object's fragments at once.
//!
//! Without masks a renderer writes each pass's coverage into alpha, one sample per surface
//! per pixel (`plain`): where the two opaque objects meet, a merge of those passes puts the
//! rectangle's part behind the disc's over the whole pixel, and the edge shows a seam.

use deepcut::render::{Alpha, Arrival, Compositor};
use deepcut::subpixel::Meta;
use deepcut::{Channel, ChannelData, DeepImage, FlatImage, Result};

/// Subpixels per side, as OpenDCX's masks.
pub const SUB: u32 = 8;

const RED: [f32; 3] = [0.9, 0.15, 0.1];
const GREEN: [f32; 3] = [0.1, 0.8, 0.2];
const FOG: [f32; 3] = [0.5, 0.55, 0.7];
/// Alpha of each of the fog's four slices.
const FOG_ALPHA: f32 = 0.12;

/// A fragment: depth, alpha, colour, cutout.
type Fragment = (f32, f32, [f32; 3], bool);

/// The scene's objects, each a list of fragments at a point.
fn fragments(width: f32, height: f32, x: f32, y: f32, holdout: bool) -> Vec<Vec<Fragment>> {
    let (cx, cy, r) = (0.42 * width, 0.5 * height, 0.3 * height);
    let in_disc = (x - cx).powi(2) + (y - cy).powi(2) < r * r;
    let in_rect = x > 0.42 * width && x < 0.9 * width && y > 0.15 * height && y < 0.85 * height;
    let mut disc = Vec::new();
    if in_disc {
        disc.push((2.0, 1.0, RED, false));
    }
    let fog = (0..4)
        .map(|k| {
            (
                4.0 + k as f32 * 2.0 / 3.0,
                FOG_ALPHA,
                FOG.map(|c| c * FOG_ALPHA),
                false,
            )
        })
        .collect();
    let mut rect = Vec::new();
    if in_rect && !in_disc {
        rect.push((8.0, 1.0, GREEN, false));
    }
    let mut objects = vec![disc, fog, rect];
    if holdout {
        // A cutout object: a tilted bar at depth 1 across the disc and the rectangle.
        let d = (y - 0.3 * height) - 0.35 * (x - 0.2 * width);
        let mut cut = Vec::new();
        if d.abs() < 0.06 * height {
            cut.push((1.0, 1.0, [0.0; 3], true));
        }
        objects.push(cut);
    }
    objects
}

/// The scene at `width`×`height` pixels: each object's pass recorded with masks, and the
/// compositor of all of them (recording too), fed front to back.
pub struct Scene {
    /// Disc, fog, rectangle (and the cutout bar when asked for), each a compositor.
    pub passes: Vec<Compositor>,
    /// Every object's fragments in one compositor: the supersampled reference.
    pub all: Compositor,
}

/// Renders the scene (`holdout`: with the cutout bar).
pub fn render(width: u32, height: u32, holdout: bool) -> Result<Scene> {
    let colours = ["R", "G", "B"];
    let new = || Compositor::new(width, height, SUB, &colours, Arrival::FrontToBack, true);
    let count = if holdout { 4 } else { 3 };
    let mut passes = (0..count).map(|_| new()).collect::<Result<Vec<_>>>()?;
    let mut all = new()?;
    for y in 0..height {
        for x in 0..width {
            for sy in 0..SUB {
                for sx in 0..SUB {
                    let px = x as f32 + (sx as f32 + 0.5) / SUB as f32;
                    let py = y as f32 + (sy as f32 + 0.5) / SUB as f32;
                    let objects = fragments(width as f32, height as f32, px, py, holdout);
                    let mut every: Vec<Fragment> = Vec::new();
                    for (pass, frags) in passes.iter_mut().zip(&objects) {
                        for &(z, a, c, cut) in frags {
                            pass.add(x, y, sx, sy, z, &c, Alpha::Mono(a), cut)?;
                            every.push((z, a, c, cut));
                        }
                    }
                    every.sort_by(|a, b| a.0.total_cmp(&b.0));
                    for (z, a, c, cut) in every {
                        all.add(x, y, sx, sy, z, &c, Alpha::Mono(a), cut)?;
                    }
                }
            }
        }
    }
    Ok(Scene { passes, all })
}

/// `masked` as a renderer without masks writes it: each sample's alpha and colours weighted
/// by its coverage, the mask channels gone, every sample covering its pixel.
pub fn plain(masked: &DeepImage) -> DeepImage {
    let meta = Meta::of(masked);
    let n = masked.total_samples();
    let cover: Vec<f32> = (0..n).map(|i| meta.mask(i).count() as f32 / 64.0).collect();
    let channels = masked
        .channels()
        .iter()
        .filter(|c| !deepcut::subpixel::is_meta_channel(&c.name))
        .map(|c| match &c.data {
            ChannelData::Float(v) if c.name != "Z" && c.name != "ZBack" => Channel {
                data: ChannelData::Float(v.iter().zip(&cover).map(|(a, k)| a * k).collect()),
                ..c.clone()
            },
            _ => c.clone(),
        })
        .collect();
    let counts: Vec<u32> = masked.counts().map(|c| c as u32).collect();
    DeepImage::new(masked.window(), &counts, channels).expect("scaled samples stay valid")
}

/// The largest absolute difference over R, G, B and A between `a` and the reference, and the
/// number of pixels where it passes 1/256 (a step of an 8-bit picture).
pub fn edge_error(a: &FlatImage, reference: &FlatImage) -> (f64, usize) {
    let w = reference.window();
    let (mut worst, mut pixels) = (0.0f64, 0usize);
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            let mut here = 0.0f64;
            for ch in ["R", "G", "B", "A"] {
                let (p, q) = (
                    a.value(x, y, ch).unwrap(),
                    reference.value(x, y, ch).unwrap(),
                );
                here = here.max(f64::from((p - q).abs()));
            }
            worst = worst.max(here);
            pixels += usize::from(here > 1.0 / 256.0);
        }
    }
    (worst, pixels)
}
