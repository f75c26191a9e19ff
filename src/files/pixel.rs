//! `pixel`: one pixel of a deep file, for debugging: its samples as stored, and its
//! accumulated functions (seed: alpha and colour accumulated front to back) at every depth
//! where they change, each the flatten of what lies in front of and at that depth.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{in_file, Named};
use crate::engine::Part;
use crate::error::Result;
use crate::exr::{read_block, DeepReader, PartHeader};
use crate::ops::{composite_pixel_f64, PixelValues};
use crate::window::Window;
use std::path::Path;

/// One pixel of a deep file.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelReport {
    /// The pixel's column.
    pub x: i32,
    /// The pixel's row.
    pub y: i32,
    /// The part's header.
    pub header: PartHeader,
    /// The sample channels, in the image's order.
    pub channels: Vec<String>,
    /// Each sample's values (ids as numbers), in the order stored.
    pub samples: Vec<Vec<f64>>,
    /// At each depth where a sample begins or ends, front to back: the depth and the
    /// pixel's accumulated values there (the flatten of everything before and at it: alpha
    /// and colour, in f64), so the last is the flattened pixel.
    pub accumulated: Vec<(f32, PixelValues)>,
}

/// The smallest f32 above `z` (`z` itself for +inf and NaN).
fn above(z: f32) -> f32 {
    if z.is_nan() || z == f32::INFINITY {
        return z;
    }
    if z == 0.0 {
        return f32::from_bits(1);
    }
    let bits = z.to_bits();
    f32::from_bits(if z > 0.0 { bits + 1 } else { bits - 1 })
}

/// Reads pixel (`x`, `y`) of the options' part of `input` (only its row is read) and its
/// accumulated functions under the options' model and coincidence policy.
pub fn pixel(
    input: impl AsRef<Path>,
    x: i32,
    y: i32,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<PixelReport> {
    let mut report = Reporter::new(monitor);
    let input = Named::new(input.as_ref());
    report.stage(&format!("reading pixel {x},{y} of {}", input.name))?;
    let mut reader = DeepReader::open(&input.path, &options.part).map_err(in_file(&input.name))?;
    let header = reader.header().clone();
    let o = options.resolve([(&header, input.name.as_str())], &mut report);
    let (row, _) = read_block(&mut reader, y..y.saturating_add(1), options.values, 1)
        .map_err(in_file(&input.name))?;
    let one = crate::ops::crop(&options.under_model(row), Window::new(x, y, x, y))?;
    let channels: Vec<String> = one.channels().iter().map(|c| c.name.clone()).collect();
    let n = one.total_samples();
    let samples: Vec<Vec<f64>> = (0..n)
        .map(|s| {
            one.channels()
                .iter()
                .map(|c| match (c.data.as_float(), c.data.as_uint()) {
                    (Some(v), _) => f64::from(v[s]),
                    (_, Some(v)) => f64::from(v[s]),
                    _ => f64::NAN,
                })
                .collect()
        })
        .collect();
    let mut depths: Vec<f32> = Vec::new();
    for name in ["Z", "ZBack"] {
        if let Some(v) = one.float(name) {
            depths.extend(v.iter().copied().filter(|z| !z.is_nan()));
        }
    }
    depths.sort_by(f32::total_cmp);
    depths.dedup();
    let mut accumulated = Vec::with_capacity(depths.len());
    for d in depths {
        let front = crate::ops::slice(&one, f32::NEG_INFINITY, above(d), &o)?;
        accumulated.push((
            d,
            composite_pixel_f64(&[(&front, Part::Element)], x, y, &o)?,
        ));
    }
    Ok(PixelReport {
        x,
        y,
        header,
        channels,
        samples,
        accumulated,
    })
}

#[cfg(test)]
mod tests {
    use super::above;

    #[test]
    fn the_next_float_up() {
        assert_eq!(above(1.0), 1.000_000_1);
        assert!(above(-1.0) > -1.0 && above(-1.0) < -0.999_999_9);
        assert!(above(0.0) > 0.0);
        assert_eq!(above(f32::INFINITY), f32::INFINITY);
    }
}
