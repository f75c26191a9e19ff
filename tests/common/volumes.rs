//! Builders for images with volume samples.

use deepcut::{Channel, DeepImage, Window};

/// A sample over [z, zb] (a point when equal): alpha and premultiplied R, G, B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V {
    pub z: f32,
    pub zb: f32,
    pub a: f32,
    pub rgb: [f32; 3],
}

pub fn v(z: f32, zb: f32, a: f32, r: f32, g: f32, b: f32) -> V {
    V {
        z,
        zb,
        a,
        rgb: [r, g, b],
    }
}

/// A Z, ZBack, A, R, G, B image over `window`.
pub fn volume_image(window: Window, pixels: &[Vec<V>]) -> DeepImage {
    let counts: Vec<u32> = pixels.iter().map(|p| p.len() as u32).collect();
    let all: Vec<V> = pixels.iter().flatten().copied().collect();
    DeepImage::new(
        window,
        &counts,
        vec![
            Channel::float("Z", all.iter().map(|s| s.z).collect()),
            Channel::float("ZBack", all.iter().map(|s| s.zb).collect()),
            Channel::float("A", all.iter().map(|s| s.a).collect()),
            Channel::float("R", all.iter().map(|s| s.rgb[0]).collect()),
            Channel::float("G", all.iter().map(|s| s.rgb[1]).collect()),
            Channel::float("B", all.iter().map(|s| s.rgb[2]).collect()),
        ],
    )
    .expect("valid volume test image")
}

/// A one-pixel volume image.
pub fn volume_pixel(samples: &[V]) -> DeepImage {
    volume_image(Window::new(0, 0, 0, 0), &[samples.to_vec()])
}

/// Splits `s` at depth `zs` (strictly inside) into front and back pieces by the model's own
/// definition: exponential pieces have alphas `1-(1-α)^x` and `1-(1-α)^(1-x)`; linear pieces
/// `α·x` and the rest of the line relative to what the front let through. Colour follows.
pub fn split_sample(s: &V, zs: f32, linear: bool) -> (V, V) {
    let (a, x) = (f64::from(s.a), f64::from(zs - s.z) / f64::from(s.zb - s.z));
    let (a1, a2, k1, k2) = if linear {
        let rest = 1.0 - a * x;
        if rest <= 0.0 {
            (a * x, 1.0, x, 0.0)
        } else {
            (a * x, a * (1.0 - x) / rest, x, (1.0 - x) / rest)
        }
    } else if a >= 1.0 {
        (1.0, 1.0, 1.0, 1.0)
    } else if a > 0.0 {
        let a1 = 1.0 - (1.0 - a).powf(x);
        let a2 = 1.0 - (1.0 - a).powf(1.0 - x);
        (a1, a2, a1 / a, a2 / a)
    } else {
        (0.0, 0.0, x, 1.0 - x)
    };
    let piece = |z, zb, alpha: f64, k: f64| V {
        z,
        zb,
        a: alpha as f32,
        rgb: s.rgb.map(|c| (f64::from(c) * k) as f32),
    };
    (piece(s.z, zs, a1, k1), piece(zs, s.zb, a2, k2))
}

/// The samples of a pixel with everything beyond `zcut` discarded (volumes split at it):
/// flattening the result gives the accumulated functions at `zcut` (seed §1).
pub fn truncate(samples: &[V], zcut: f32, linear: bool) -> Vec<V> {
    samples
        .iter()
        .filter(|s| s.z <= zcut)
        .map(|s| {
            if s.zb > zcut && s.zb > s.z && zcut > s.z {
                split_sample(s, zcut, linear).0
            } else if s.zb > zcut && zcut == s.z {
                V {
                    zb: s.z,
                    a: 0.0,
                    rgb: [0.0; 3],
                    ..*s
                }
            } else {
                *s
            }
        })
        .collect()
}

/// The samples of pixel (x, y) of an image with Z, ZBack, A, R, G, B.
pub fn read_pixel(img: &DeepImage, x: i32, y: i32) -> Vec<V> {
    let r = img.samples_at(x, y);
    let ch = |n: &str| img.float(n).map(|v| v[r.clone()].to_vec());
    let z = ch("Z").unwrap();
    let zb = ch("ZBack").unwrap_or_else(|| z.clone());
    let (a, rr, g, b) = (
        ch("A").unwrap(),
        ch("R").unwrap(),
        ch("G").unwrap(),
        ch("B").unwrap(),
    );
    (0..z.len())
        .map(|i| V {
            z: z[i],
            zb: zb[i],
            a: a[i],
            rgb: [rr[i], g[i], b[i]],
        })
        .collect()
}
