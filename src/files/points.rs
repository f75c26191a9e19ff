//! `points`: a deep file's samples as points in world space, written as binary PLY a block of
//! rows at a time (the header's vertex count filled in at the end).

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{self, in_file, Named};
use super::pipeline::{each_block, Timings};
use crate::error::Result;
use crate::exr::read_block;
use crate::ops::Camera;
use crate::ply_out::PlyWriter;
use std::path::Path;
use std::time::{Duration, Instant};

/// What a points call did.
#[derive(Clone, Debug, PartialEq)]
pub struct PointsSummary {
    /// Samples read.
    pub input_samples: usize,
    /// Points written (samples at an infinite depth, or where the projection is degenerate,
    /// are left out).
    pub points: usize,
    /// The camera used.
    pub camera: Camera,
    /// Whether it came from the file's header.
    pub from_header: bool,
    /// The time spent reading, placing the points and writing.
    pub timings: Timings,
}

/// Writes the samples of the deep file `input` (one part: the first deep one, or the one
/// [`FileOptions::part`] names) as points in world space (see
/// [`ops::points`](crate::ops::points)) to the PLY file `output` (see
/// [`ply_out`](crate::ply_out)), a block of rows at a time. The camera is the header's
/// `worldToCamera` and `worldToNDC` unless `camera` is given, whose matrices then place the
/// points over the file's display window (its own `display` is not used). A file without a
/// camera, and none given, is refused with an error naming the attributes.
pub fn points(
    input: impl AsRef<Path>,
    camera: Option<&Camera>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<PointsSummary> {
    let mut report = Reporter::new(monitor);
    let started = Instant::now();
    let input = Named::new(input.as_ref());
    let output = output.as_ref();
    let out_name = output.display().to_string();
    let mut sources = parts::open(
        std::slice::from_ref(&input),
        std::slice::from_ref(&options.part),
        1,
    )?;
    let header = sources[0].header().clone();
    let from_header = camera.is_none();
    let camera = match camera {
        Some(c) => Camera {
            display: header.display_window,
            ..*c
        },
        None => Camera::from_header(&header).map_err(in_file(&input.name))?,
    };
    let window = sources[0].reader.window();
    // The id channels, from an empty block below the image.
    let below = window.y_max.saturating_add(1)..window.y_max.saturating_add(2);
    let (probe, _) = read_block(&mut sources[0].reader, below, options.values, 1)
        .map_err(in_file(&input.name))?;
    let ids: Vec<String> = crate::ops::points(&probe, &camera)
        .map_err(in_file(&input.name))?
        .ids
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    let mut read = started.elapsed();
    let t = Instant::now();
    let mut writer = PlyWriter::create(output, &ids).map_err(in_file(&out_name))?;
    let (mut composite, mut write) = (Duration::ZERO, t.elapsed());
    report.total = window.height() as u64;
    let mut points = 0usize;
    let what = format!("placing the samples of {}", input.name);
    each_block(
        &mut sources,
        window,
        options,
        &mut report,
        &what,
        &mut read,
        |images| {
            let t = Instant::now();
            let p = crate::ops::points(&images[0], &camera).map_err(in_file(&input.name))?;
            composite += t.elapsed();
            let t = Instant::now();
            points += p.positions.len();
            writer.write(&p).map_err(in_file(&out_name))?;
            write += t.elapsed();
            Ok(())
        },
    )?;
    report.done = report.total;
    report.stage(&format!("{what}: finishing {out_name}"))?;
    let t = Instant::now();
    let pending = writer.finish().map_err(in_file(&out_name))?;
    report.check()?;
    pending.commit()?;
    write += t.elapsed();
    Ok(PointsSummary {
        input_samples: sources[0].samples,
        points,
        camera,
        from_header,
        timings: Timings {
            read,
            composite,
            write,
        },
    })
}
