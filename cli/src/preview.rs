//! PNG previews of flat results: premultiplied R, G, B over black, clamped, sRGB-encoded to
//! 8 bits, so a result can be looked at without an EXR viewer.

use crate::args::Failure;
use deepcut::FlatImage;

/// The sRGB transfer function of a linear value, clamped to [0, 1] (NaN as 0).
fn srgb8(linear: f32) -> u8 {
    let c = if linear.is_nan() {
        0.0
    } else {
        linear.clamp(0.0, 1.0)
    };
    let e = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}

/// 8-bit sRGB RGB bytes of `image`; a missing colour channel is black.
pub fn rgb8(image: &FlatImage) -> Vec<u8> {
    let n = image.channel_names().len();
    let lanes = ["R", "G", "B"].map(|c| image.channel_index(c));
    image
        .data()
        .chunks(n.max(1))
        .flat_map(|px| lanes.map(|l| l.map_or(0, |i| srgb8(px[i]))))
        .collect()
}

/// Writes the preview of `image` to `path`.
pub fn write_png(path: &std::path::Path, image: &FlatImage) -> Result<(), Failure> {
    let w = image.window();
    let fail = |e: &dyn std::fmt::Display| Failure::Run(format!("{}: {e}", path.display()));
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, w.width() as u32, w.height() as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header().map_err(|e| fail(&e))?;
    writer
        .write_image_data(&rgb8(image))
        .map_err(|e| fail(&e))?;
    writer.finish().map_err(|e| fail(&e))?;
    deepcut::output_file::write_atomically(path, &bytes).map_err(Failure::from)
}

#[cfg(test)]
mod tests {
    use super::srgb8;

    #[test]
    fn srgb_endpoints_and_midgrey() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(2.0), 255);
        assert_eq!(srgb8(-1.0), 0);
        assert_eq!(srgb8(f32::NAN), 0);
        assert_eq!(srgb8(0.5), 188); // sRGB 0.7354
        assert_eq!(srgb8(0.001), 3); // the linear toe: 12.92 x
    }
}
