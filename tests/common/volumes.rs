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
