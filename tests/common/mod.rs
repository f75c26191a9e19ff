//! Builders shared by the integration tests: images from per-pixel sample lists.
#![allow(dead_code)]

pub mod accumulate;
pub mod data;
pub mod edges;
pub mod flat;
pub mod masks;
pub mod oracle;
pub mod ply;
#[path = "../../src/test_rng.rs"]
pub mod rng;
pub mod tmp;
pub mod volumes;

use deepcut::{Channel, DeepImage, Window};

/// One point sample: depth, mono alpha, premultiplied R, G, B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct S {
    pub z: f32,
    pub a: f32,
    pub rgb: [f32; 3],
}

pub fn s(z: f32, a: f32, r: f32, g: f32, b: f32) -> S {
    S {
        z,
        a,
        rgb: [r, g, b],
    }
}

/// A Z, A, R, G, B image over `window` with the given samples per pixel (row-major).
pub fn image(window: Window, pixels: &[Vec<S>]) -> DeepImage {
    assert_eq!(pixels.len(), window.width() * window.height());
    let counts: Vec<u32> = pixels.iter().map(|p| p.len() as u32).collect();
    let all: Vec<S> = pixels.iter().flatten().copied().collect();
    DeepImage::new(
        window,
        &counts,
        vec![
            Channel::float("Z", all.iter().map(|s| s.z).collect()),
            Channel::float("A", all.iter().map(|s| s.a).collect()),
            Channel::float("R", all.iter().map(|s| s.rgb[0]).collect()),
            Channel::float("G", all.iter().map(|s| s.rgb[1]).collect()),
            Channel::float("B", all.iter().map(|s| s.rgb[2]).collect()),
        ],
    )
    .expect("valid test image")
}

/// A one-pixel image at (0, 0).
pub fn pixel(samples: &[S]) -> DeepImage {
    image(Window::new(0, 0, 0, 0), &[samples.to_vec()])
}

/// A coloured-alpha sample: (z, [ar, ag, ab], [r, g, b]).
pub type Coloured = (f32, [f32; 3], [f32; 3]);

/// A one-pixel image with coloured alpha.
pub fn coloured_pixel(samples: &[Coloured]) -> DeepImage {
    let n = samples.len();
    let ch = |name: &str, f: &dyn Fn(&Coloured) -> f32| {
        Channel::float(name, samples.iter().map(f).collect())
    };
    DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[n as u32],
        vec![
            ch("Z", &|s| s.0),
            ch("AR", &|s| s.1[0]),
            ch("AG", &|s| s.1[1]),
            ch("AB", &|s| s.1[2]),
            ch("R", &|s| s.2[0]),
            ch("G", &|s| s.2[1]),
            ch("B", &|s| s.2[2]),
        ],
    )
    .expect("valid coloured test image")
}

/// The float samples of `name` of pixel (x, y).
pub fn samples_of(img: &DeepImage, name: &str, x: i32, y: i32) -> Vec<f32> {
    let r = img.samples_at(x, y);
    img.float(name).expect("channel")[r].to_vec()
}
