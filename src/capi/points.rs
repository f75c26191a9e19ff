//! Points from C: deep samples as points in world space through a camera (OpenEXR's
//! `worldToCamera` and `worldToNDC`), in a handle read back into the caller's arrays, and
//! file to file as binary PLY.

use super::file_ops::put;
use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::image::DeepcutImage;
use super::status::{guard, CResult, DeepcutStatus};
use super::types::DeepcutWindow;
use super::{need, reference, text, write};
use crate::error::Error;
use crate::exr::{read_part_headers, PartSelector, Storage};
use crate::ops::{Camera, Matrix, Points};
use std::ffi::{c_char, c_void, CString};

/// A camera: where an image's samples lie in the world. Matrices act on row vectors, as
/// Imath's `M44f` (translation in the last row), given row by row; camera space is
/// left-handed, +z the viewing direction; NDC (0, 0) is the display window's upper left
/// corner, (1, 1) its lower right.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutCamera {
    /// World to camera space, 16 values row by row (`worldToCamera`).
    pub world_to_camera: [f64; 16],
    /// World to NDC, 16 values row by row (`worldToNDC`).
    pub world_to_ndc: [f64; 16],
    /// The display window NDC spans.
    pub display: DeepcutWindow,
}

fn rows(m: &[f64; 16]) -> Matrix {
    let mut out = [[0.0; 4]; 4];
    for (k, v) in m.iter().enumerate() {
        out[k / 4][k % 4] = *v;
    }
    out
}

fn flat(m: &Matrix) -> [f64; 16] {
    let mut out = [0.0; 16];
    for (k, v) in out.iter_mut().enumerate() {
        *v = m[k / 4][k % 4];
    }
    out
}

impl From<DeepcutCamera> for Camera {
    fn from(c: DeepcutCamera) -> Self {
        Camera {
            world_to_camera: rows(&c.world_to_camera),
            world_to_ndc: rows(&c.world_to_ndc),
            display: c.display.into(),
        }
    }
}

impl From<Camera> for DeepcutCamera {
    fn from(c: Camera) -> Self {
        DeepcutCamera {
            world_to_camera: flat(&c.world_to_camera),
            world_to_ndc: flat(&c.world_to_ndc),
            display: c.display.into(),
        }
    }
}

/// An immutable set of points (`deepcut_points`).
pub struct DeepcutPoints {
    points: Points,
    id_names: Vec<CString>,
}

/// Reads the camera of a deep part's header (`worldToCamera` and `worldToNDC`, m44f or m44d)
/// and its display window: the part called `part_name` when it is not NULL, else the one at
/// `part_index` when it is ≥ 0, else the first deep part. A header without them is refused
/// (`DEEPCUT_STATUS_INVALID_ARGUMENT`, the message naming the attributes it lacks).
///
/// # Safety
/// `path` is NUL-terminated; `part_name` is NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_camera_read(
    path: *const c_char,
    part_name: *const c_char,
    part_index: i64,
    out: *mut DeepcutCamera,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let selector = if !part_name.is_null() {
            PartSelector::Name(unsafe { text(part_name, "part_name") }?.to_string())
        } else if part_index >= 0 {
            PartSelector::Index(part_index as usize)
        } else {
            PartSelector::FirstDeep
        };
        let headers = read_part_headers(path)?;
        let h = match &selector {
            PartSelector::FirstDeep => headers.iter().find(|h| h.storage != Storage::Flat),
            PartSelector::Index(i) => headers.get(*i),
            PartSelector::Name(n) => headers.iter().find(|h| h.name.as_deref() == Some(n)),
        }
        .ok_or_else(|| Error::invalid_argument(format!("{path}: no such deep part")))?;
        let camera = Camera::from_header(h)
            .map_err(|e| Error::new(e.kind(), format!("{path}: {}", e.message())))?;
        unsafe { write(out, camera.into(), "out") }
    })
}

/// The samples of `image` as points in the world `*camera` sees: the point of camera-space
/// depth `Z` through the centre of the sample's pixel (a volume's front), in sample order;
/// samples at an infinite depth, or where the projection is degenerate, are left out.
/// Read them with `deepcut_points_count`, `deepcut_points_read` and
/// `deepcut_points_read_ids`; free with `deepcut_points_free`.
///
/// # Safety
/// `image` is live; `camera` is readable; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points(
    image: *const DeepcutImage,
    camera: *const DeepcutCamera,
    out: *mut *mut DeepcutPoints,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let cam: Camera = (*unsafe { reference(camera, "camera") }?).into();
        let points = crate::ops::points(&img.image, &cam)?;
        let id_names = points
            .ids
            .iter()
            .map(|(n, _)| CString::new(n.replace('\0', " ")).unwrap_or_default())
            .collect();
        let boxed = Box::into_raw(Box::new(DeepcutPoints { points, id_names }));
        unsafe { write(out, boxed, "out") }
    })
}

/// Frees points; NULL is a no-op.
///
/// # Safety
/// `points` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_free(points: *mut DeepcutPoints) {
    if !points.is_null() {
        drop(unsafe { Box::from_raw(points) });
    }
}

/// The number of points.
///
/// # Safety
/// `points` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_count(
    points: *const DeepcutPoints,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let p = unsafe { reference(points, "points") }?;
        unsafe { write(out, p.points.positions.len(), "out") }
    })
}

/// Copies the points into the caller's arrays, each NULL to skip it: `positions` and
/// `colours` (R, G, B unpremultiplied by alpha) take 3 floats per point, `alphas` one.
///
/// # Safety
/// `points` is live; each array is NULL or has room for every point.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_read(
    points: *const DeepcutPoints,
    positions: *mut f32,
    colours: *mut f32,
    alphas: *mut f32,
) -> DeepcutStatus {
    guard(|| {
        let p = &unsafe { reference(points, "points") }?.points;
        let n = p.positions.len();
        let copy = |dst: *mut f32, src: &[f32]| {
            if !dst.is_null() && !src.is_empty() {
                // SAFETY: the caller gives room for every point.
                unsafe { std::ptr::copy_nonoverlapping(src.as_ptr(), dst, src.len()) };
            }
        };
        copy(positions, p.positions.as_flattened());
        copy(colours, p.colours.as_flattened());
        copy(alphas, &p.alphas[..n]);
        Ok(())
    })
}

/// The number of id (UINT) channels the points carry.
///
/// # Safety
/// `points` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_id_count(
    points: *const DeepcutPoints,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let p = unsafe { reference(points, "points") }?;
        unsafe { write(out, p.id_names.len(), "out") }
    })
}

/// The name of id channel `index`, NUL-terminated, living as long as the points.
///
/// # Safety
/// `points` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_id_name(
    points: *const DeepcutPoints,
    index: usize,
    out: *mut *const c_char,
) -> DeepcutStatus {
    guard(|| {
        let p = unsafe { reference(points, "points") }?;
        let name = p.id_names.get(index).ok_or_else(|| {
            Error::invalid_argument(format!(
                "id channel index {index} out of range ({} id channels)",
                p.id_names.len()
            ))
        })?;
        unsafe { write(out, name.as_ptr(), "out") }
    })
}

/// Copies the ids of channel `name` into `out`, one per point.
///
/// # Safety
/// `points` is live; `name` is NUL-terminated; `out` has room for every point.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_read_ids(
    points: *const DeepcutPoints,
    name: *const c_char,
    out: *mut u32,
) -> DeepcutStatus {
    guard(|| {
        let p = &unsafe { reference(points, "points") }?.points;
        let name = unsafe { text(name, "name") }?;
        let ids = ids_of(p, name)?;
        if !ids.is_empty() {
            need(out, "out")?;
            // SAFETY: the caller gives room for every point.
            unsafe { std::ptr::copy_nonoverlapping(ids.as_ptr(), out, ids.len()) };
        }
        Ok(())
    })
}

fn ids_of<'a>(p: &'a Points, name: &str) -> CResult<&'a [u32]> {
    p.ids
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_slice())
        .ok_or_else(|| Error::invalid_argument(format!("no id channel {name}")).into())
}

/// Writes the points to `path` as binary little-endian PLY (position, colour, alpha, 8-bit
/// sRGB colour, ids), through a temporary file and a rename.
///
/// # Safety
/// `points` is live; `path` is NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn deepcut_points_write_ply(
    points: *const DeepcutPoints,
    path: *const c_char,
) -> DeepcutStatus {
    guard(|| {
        let p = unsafe { reference(points, "points") }?;
        let path = unsafe { text(path, "path") }?;
        crate::ply_out::write_ply(path, &p.points)?;
        Ok(())
    })
}

/// Writes the samples of the deep file `input` (one part) as points to the PLY file `output`,
/// a block of rows at a time, through `*camera`'s matrices over the file's display window
/// (`camera->display` is not used), or the header's camera when `camera` is NULL (a header
/// without one is refused, the message naming the attributes). `summary->count` is the points
/// written.
///
/// # Safety
/// Paths are NUL-terminated; `camera` is NULL or readable; as `deepcut_file_flatten`
/// otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_points(
    input: *const c_char,
    camera: *const DeepcutCamera,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let cam: Option<Camera> = unsafe { camera.as_ref() }.map(|c| (*c).into());
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = crate::files::points(input, cam.as_ref(), output, &fo, m)?;
        let out = DeepcutFileSummary {
            input_samples: r.input_samples as u64,
            output_samples: r.points as u64,
            parts: 1,
            count: r.points as u64,
            ..DeepcutFileSummary::default()
        };
        unsafe { put(summary, out) }
    })
}
