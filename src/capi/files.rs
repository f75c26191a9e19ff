//! Deep OpenEXR files from C: read a deep part into an image, write images and flat results.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::status::{guard, CResult, DeepcutStatus};
use super::types::{value_policy, DeepcutReport};
use super::{need, reference, text, write};
use crate::error::Error;
use crate::exr::{self, Compression, FlatType, PartSelector, WriteOptions};

/// Compression of a written deep file (`deepcut_write_exr`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutCompression {
    /// Stored as is.
    DEEPCUT_COMPRESSION_NONE = 0,
    /// Run-length encoding.
    DEEPCUT_COMPRESSION_RLE = 1,
    /// zlib, one scanline per block (the default of deep files).
    DEEPCUT_COMPRESSION_ZIPS = 2,
}

pub(crate) fn compression(v: u32) -> CResult<Compression> {
    match v {
        0 => Ok(Compression::None),
        1 => Ok(Compression::Rle),
        2 => Ok(Compression::Zips),
        v => Err(Error::invalid_argument(format!("compression = {v} is not a known value")).into()),
    }
}

/// Reads one deep part of an OpenEXR file (deep scanline or deep tiled, level 0) into an image.
/// The part is the one called `part_name` when it is not NULL, else the one at `part_index`
/// when it is ≥ 0, else the first deep part. Bad values follow `value_policy`
/// (`DeepcutValuePolicy`); repairs are counted in `*report` (may be NULL). Errors:
/// `DEEPCUT_STATUS_IO` (cannot read), `DEEPCUT_STATUS_FORMAT` (not a valid deep file),
/// `DEEPCUT_STATUS_UNSUPPORTED`, `DEEPCUT_STATUS_OUT_OF_MEMORY` (beyond the memory limit).
///
/// # Safety
/// `path` and `part_name` are NULL or NUL-terminated; `report` is NULL or writable; `out` is
/// writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_read_exr(
    path: *const std::ffi::c_char,
    part_name: *const std::ffi::c_char,
    part_index: i64,
    value_policy: u32,
    report: *mut DeepcutReport,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let policy = self::value_policy(value_policy)?;
        let selector = if !part_name.is_null() {
            PartSelector::Name(unsafe { text(part_name, "part_name") }?.to_string())
        } else if part_index >= 0 {
            PartSelector::Index(part_index as usize)
        } else {
            PartSelector::FirstDeep
        };
        let (img, rep) = exr::read_deep_part(path, selector)?.to_image_with(policy)?;
        if !report.is_null() {
            unsafe { write(report, rep.into(), "report") }?;
        }
        unsafe { write(out, DeepcutImage::boxed(img), "out") }
    })
}

/// Writes an image as a single-part deep scanline OpenEXR file, each channel in its own type.
///
/// # Safety
/// `image` is a live image; `path` is NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn deepcut_write_exr(
    image: *const DeepcutImage,
    path: *const std::ffi::c_char,
    compression: u32,
    threads: u32,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let path = unsafe { text(path, "path") }?;
        let options = WriteOptions {
            compression: self::compression(compression)?,
            threads: threads as usize,
            ..WriteOptions::default()
        };
        exr::write_deep(path, &img.image, &options)?;
        Ok(())
    })
}

/// Writes an image as a single-part deep tiled OpenEXR file: one level of `tile_width` ×
/// `tile_height` tiles (the last column and row partial), row by row.
///
/// # Safety
/// `image` is a live image; `path` is NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn deepcut_write_exr_tiled(
    image: *const DeepcutImage,
    path: *const std::ffi::c_char,
    compression: u32,
    tile_width: u32,
    tile_height: u32,
    threads: u32,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let path = unsafe { text(path, "path") }?;
        let options = WriteOptions {
            compression: self::compression(compression)?,
            threads: threads as usize,
            tile_size: Some((tile_width, tile_height)),
            ..WriteOptions::default()
        };
        exr::write_deep(path, &img.image, &options)?;
        Ok(())
    })
}

/// Writes a flat result as a scanline OpenEXR file, as half floats (`as_half` ≠ 0) or floats.
///
/// # Safety
/// `flat` is a live flat image; `path` is NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn deepcut_write_flat_exr(
    flat: *const DeepcutFlat,
    path: *const std::ffi::c_char,
    as_half: u32,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        let path = unsafe { text(path, "path") }?;
        let ty = if as_half != 0 {
            FlatType::Half
        } else {
            FlatType::Float
        };
        exr::write_flat(path, &f.flat, ty)?;
        Ok(())
    })
}

/// Reads the first flat part of an OpenEXR file (any compression OpenEXR writes) into a flat
/// image: every channel as float, over the part's data window.
///
/// # Safety
/// `path` is NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_read_flat_exr(
    path: *const std::ffi::c_char,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let flat = exr::read_flat(path)?;
        unsafe { write(out, DeepcutFlat::boxed(flat), "out") }
    })
}
