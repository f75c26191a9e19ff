//! Flat results as PNG, for a flat output named `.png`: the display window (pixels outside
//! the data window transparent), colour un-premultiplied by alpha and sRGB-encoded, alpha kept
//! linear, 8 or 16 bits per channel; RGBA when the image has alpha, else RGB. Depth, ids and
//! other channels have no place in a PNG and are left out. The rows come a block at a time,
//! as the flat EXR writer takes them; the file is encoded (by the `png` crate) and staged when
//! the last row is in.

use crate::error::{Error, ErrorKind, Result};
use crate::flat::FlatImage;
use crate::output_file::{self, PendingFile};
use crate::window::Window;
use std::path::{Path, PathBuf};

/// The bits per channel of a flat output written as PNG.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngDepth {
    /// 8 bits per channel.
    #[default]
    Eight,
    /// 16 bits per channel.
    Sixteen,
}

/// True for a name ending in `.png` (any case).
pub fn is_png(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// The sRGB encoding of a linear value in `[0, 1]` (IEC 61966-2-1).
pub(crate) fn srgb(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// A PNG being filled row by row.
#[derive(Debug)]
pub struct PngWriter {
    path: PathBuf,
    display: Window,
    data: Window,
    /// Indices of R, G, B in the flat image's channels (`None`: black), and of A.
    colour: [Option<usize>; 3],
    alpha: Option<usize>,
    depth: PngDepth,
    /// Encoded samples of the display window, row by row (big-endian for 16 bits).
    pixels: Vec<u8>,
    next_row: usize,
}

impl PngWriter {
    /// Starts the PNG at `path` of `display` for rows of `window` with float channels `names`.
    pub fn create(
        path: impl AsRef<Path>,
        display: Window,
        window: Window,
        names: &[String],
        depth: PngDepth,
    ) -> Result<PngWriter> {
        let path = path.as_ref().to_path_buf();
        let find = |n: &str| names.iter().position(|c| c == n);
        let colour = [find("R"), find("G"), find("B")];
        let alpha = find("A");
        if colour.iter().all(Option::is_none) && alpha.is_none() {
            return Err(Error::invalid_argument(format!(
                "{}: no colour or alpha channel to write as PNG (channels {})",
                path.display(),
                names.join(", ")
            )));
        }
        if display.is_empty() || display.width() > u32::MAX as usize {
            return Err(Error::invalid_argument(format!(
                "{}: a PNG of an empty or too wide display window",
                path.display()
            )));
        }
        let bytes = display
            .width()
            .checked_mul(display.height())
            .and_then(|n| n.checked_mul(Self::sample_bytes(depth) * Self::lanes(alpha)))
            .ok_or_else(|| Error::new(ErrorKind::OutOfMemory, "a PNG too large to hold"))?;
        Ok(PngWriter {
            path,
            display,
            data: window,
            colour,
            alpha,
            depth,
            pixels: crate::alloc::filled(bytes, 0u8)?,
            next_row: 0,
        })
    }

    fn sample_bytes(depth: PngDepth) -> usize {
        match depth {
            PngDepth::Eight => 1,
            PngDepth::Sixteen => 2,
        }
    }

    fn lanes(alpha: Option<usize>) -> usize {
        if alpha.is_some() {
            4
        } else {
            3
        }
    }

    /// Takes the next rows of the data window (its columns, the rows after those given).
    pub fn write_rows(&mut self, image: &FlatImage) -> Result<()> {
        let w = image.window();
        let top = self.data.y_min as i64 + self.next_row as i64;
        if w.x_min != self.data.x_min || w.x_max != self.data.x_max || w.y_min as i64 != top {
            return Err(Error::invalid_argument(
                "rows that do not continue the PNG's data window",
            ));
        }
        self.next_row += w.height();
        let d = self.display;
        let n = image.channel_names().len();
        let (bytes, lanes) = (Self::sample_bytes(self.depth), Self::lanes(self.alpha));
        let scale = match self.depth {
            PngDepth::Eight => 255.0,
            PngDepth::Sixteen => 65535.0,
        };
        for y in w.y_min.max(d.y_min)..=w.y_max.min(d.y_max) {
            for x in w.x_min.max(d.x_min)..=w.x_max.min(d.x_max) {
                let i = ((y - w.y_min) as usize * w.width() + (x - w.x_min) as usize) * n;
                let px = &image.data()[i..i + n];
                let a = self.alpha.map_or(1.0, |k| f64::from(px[k]));
                let a = if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) };
                let mut values = [0.0f64; 4];
                for (v, c) in values.iter_mut().zip(self.colour) {
                    let premultiplied = c.map_or(0.0, |k| f64::from(px[k]));
                    let straight = if a > 0.0 { premultiplied / a } else { 0.0 };
                    let straight = if straight.is_nan() { 0.0 } else { straight };
                    *v = srgb(straight.clamp(0.0, 1.0));
                }
                values[3] = a;
                let at = ((y - d.y_min) as usize * d.width() + (x - d.x_min) as usize) * lanes;
                for (k, v) in values[..lanes].iter().enumerate() {
                    let q = (v * scale).round() as u16;
                    let o = (at + k) * bytes;
                    match self.depth {
                        PngDepth::Eight => self.pixels[o] = q as u8,
                        PngDepth::Sixteen => {
                            self.pixels[o..o + 2].copy_from_slice(&q.to_be_bytes())
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Encodes the PNG and stages it, once every row is in.
    pub fn finish(self) -> Result<PendingFile> {
        if self.next_row != self.data.height() {
            return Err(Error::invalid_argument(format!(
                "{} of the {} rows of the PNG were not written",
                self.data.height() - self.next_row,
                self.data.height()
            )));
        }
        let fail = |e: png::EncodingError| {
            Error::new(ErrorKind::Io, format!("{}: {e}", self.path.display()))
        };
        let mut bytes = Vec::new();
        let (w, h) = (self.display.width() as u32, self.display.height() as u32);
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(match self.alpha {
            Some(_) => png::ColorType::Rgba,
            None => png::ColorType::Rgb,
        });
        enc.set_depth(match self.depth {
            PngDepth::Eight => png::BitDepth::Eight,
            PngDepth::Sixteen => png::BitDepth::Sixteen,
        });
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = enc.write_header().map_err(fail)?;
        writer.write_image_data(&self.pixels).map_err(fail)?;
        writer.finish().map_err(fail)?;
        output_file::stage(&self.path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_srgb_curve_at_its_ends_and_middle() {
        assert_eq!(srgb(0.0), 0.0);
        assert!((srgb(1.0) - 1.0).abs() < 1e-12);
        // sRGB 0.5 encodes linear 0.214041 (IEC 61966-2-1 inverse).
        assert!((srgb(0.214_041_140_5) - 0.5).abs() < 1e-9);
        assert!((srgb(0.001) - 0.012_92).abs() < 1e-12);
    }

    #[test]
    fn colour_is_unpremultiplied_and_outside_pixels_are_transparent() {
        let data = Window::new(1, 0, 1, 0);
        let display = Window::new(0, 0, 1, 0);
        let names = ["R", "G", "B", "A"].map(String::from).to_vec();
        let img = FlatImage::from_parts(data, names.clone(), vec![0.25, 0.0, 0.5, 0.5]);
        let mut w = PngWriter::create("x.png", display, data, &names, PngDepth::Eight).unwrap();
        w.write_rows(&img).unwrap();
        // (0,0) outside the data: transparent black; (1,0): R 0.5, B 1 straight, A 0.5.
        let r = (srgb(0.5) * 255.0).round() as u8;
        assert_eq!(w.pixels, [0, 0, 0, 0, r, 0, 255, 128]);
    }
}
