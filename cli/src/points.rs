//! The points command: a deep image's samples as points in world space, written as PLY (the
//! library's `files::points`).

use crate::args::{self, Failure};
use crate::calls::{done, with_monitor};
use crate::groups::{file_options, Blocks, Reading, Report, Shot};
use crate::paths::{InFile, PlyFile};
use clap::{Args, ValueHint};
use deepcut::files;
use deepcut::ops::{Camera, Matrix};
use std::time::Instant;

/// Writes every sample of a deep image as a point in world space, to a binary PLY file that
/// Houdini, Blender, MeshLab and CloudCompare open.
///
/// A sample at pixel (x, y) of depth Z is the point of camera-space depth Z seen through the
/// pixel's centre (a volume's front), through the camera the header records in OpenEXR's
/// standard attributes worldToCamera and worldToNDC, or through the matrices given (both; 16
/// numbers each, row by row, as Imath's M44f: row vectors, translation in the last row; NDC
/// (0,0) the display window's upper left corner, (1,1) its lower right). Each vertex has
/// float x y z, float r g b (the colour unpremultiplied, linear), float alpha, uchar red green
/// blue (8-bit sRGB of the colour clamped to 0 to 1, the colour viewers show) and a uint per
/// id channel. Samples at an infinite depth are left out. A file without a camera, and none
/// given, is refused with an error naming the attributes. One part is read: the first deep
/// one, or --part.
#[derive(Args, Clone, Debug)]
pub struct Points {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// The points (.ply)
    #[arg(short = 'o', visible_alias = "output", value_name = "OUT.ply", required = true, value_hint = ValueHint::FilePath)]
    pub output: PlyFile,
    /// World to camera space, 16 numbers row by row [default: the header's worldToCamera]
    #[arg(long, value_name = "M", value_parser = args::matrix, requires = "world_to_ndc", allow_hyphen_values = true)]
    pub world_to_camera: Option<Matrix>,
    /// World to NDC, 16 numbers row by row [default: the header's worldToNDC]
    #[arg(long, value_name = "M", value_parser = args::matrix, requires = "world_to_camera", allow_hyphen_values = true)]
    pub world_to_ndc: Option<Matrix>,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn points(a: &Points) -> Result<(), Failure> {
    let out = &a.output;
    let camera = match (a.world_to_camera, a.world_to_ndc) {
        (Some(world_to_camera), Some(world_to_ndc)) => Some(Camera {
            world_to_camera,
            world_to_ndc,
            // The library places the points over the file's display window.
            display: deepcut::Window::EMPTY,
        }),
        _ => None,
    };
    let t = Instant::now();
    let fo = file_options(&[&a.reading, &a.blocks]);
    let ran = with_monitor(a.report.quiet, |m| {
        files::points(&a.input, camera.as_ref(), out, &fo, m)
    })?;
    let from = if ran.from_header {
        "the header's camera"
    } else {
        "the matrices given"
    };
    let left = ran.input_samples - ran.points;
    let left = if left > 0 {
        format!(", {left} at an infinite depth left out")
    } else {
        String::new()
    };
    let what = format!(
        "placed {} samples of {} through {from} into {out} ({} points{left})",
        ran.input_samples, a.input, ran.points
    );
    done(&a.report, t, what)?;
    crate::calls::stages(&a.report, t, &ran.timings, ran.input_samples)
}
