//! Deepen from C: a flat image made deep, one sample per pixel, in memory and file to file.

use super::file_ops::put;
use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::ops::put_deep;
use super::status::{guard, CResult, DeepcutStatus};
use super::{need, reference, text, write};
use crate::error::Error;
use crate::ops::{Deepen, DepthFrom};
use crate::options::Model;
use std::ffi::{c_char, c_void};

/// Where a deepened pixel's sample lies (`DeepcutDeepen::depth_from`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutDepthFrom {
    /// The flat image's `Z` channel (and `ZBack`, when it has one and no thickness is given).
    DEEPCUT_DEPTH_FROM_CHANNELS = 0,
    /// `DeepcutDeepen::depth` for every pixel.
    DEEPCUT_DEPTH_FROM_CONSTANT = 1,
}

/// How to deepen a flat image (`deepcut_deepen`, `deepcut_file_deepen`). Fill with
/// `deepcut_deepen_default` and change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutDeepen {
    /// A `DeepcutDepthFrom` value (default: channels).
    pub depth_from: u32,
    /// The depth of every sample with `DEEPCUT_DEPTH_FROM_CONSTANT`.
    pub depth: f32,
    /// A volume of this extent behind the front (0, the default: points, or the `ZBack`
    /// channel's extent).
    pub thickness: f32,
    /// A `DeepcutModel` (exponential or linear): the model volumes are read with, recorded
    /// on the result.
    pub model: u32,
    /// Non-zero: pixels whose alpha and colours are all 0 get a sample too (at a finite
    /// depth; default 0: none).
    pub keep_empty: u32,
}

impl Default for DeepcutDeepen {
    fn default() -> Self {
        DeepcutDeepen {
            depth_from: 0,
            depth: 0.0,
            thickness: 0.0,
            model: 0,
            keep_empty: 0,
        }
    }
}

impl DeepcutDeepen {
    fn to_deepen(self) -> CResult<Deepen> {
        let bad = |field: &str, v: u32| {
            Error::invalid_argument(format!("deepen.{field} = {v} is not a known value"))
        };
        Ok(Deepen {
            depth: match self.depth_from {
                0 => DepthFrom::Channels,
                1 => DepthFrom::Constant(self.depth),
                v => return Err(bad("depth_from", v).into()),
            },
            thickness: self.thickness,
            model: match self.model {
                0 => Model::Exponential,
                1 => Model::Linear,
                v => return Err(bad("model", v).into()),
            },
            keep_empty: self.keep_empty != 0,
        })
    }
}

/// The settings behind `p` (defaults when NULL), checked.
unsafe fn deepen_of(p: *const DeepcutDeepen) -> CResult<Deepen> {
    unsafe { p.as_ref() }
        .copied()
        .unwrap_or_default()
        .to_deepen()
}

/// Writes the default deepen settings (depths from the `Z` channel, points, exponential,
/// empty pixels left out) to `out`.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `DeepcutDeepen`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deepen_default(out: *mut DeepcutDeepen) -> DeepcutStatus {
    guard(|| unsafe { write(out, DeepcutDeepen::default(), "out") })
}

/// `flat` as a deep image, one sample per pixel that holds anything (see `DeepcutDeepen`):
/// `Z`/`ZBack` become its depths, every other channel keeps its name and value (alpha as
/// alpha, the rest as colours, premultiplied as they are), id channels are carried. A point
/// image flattens back to `flat` bit for bit. `how` NULL: the defaults.
///
/// # Safety
/// `flat` is live; `how` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deepen(
    flat: *const DeepcutFlat,
    how: *const DeepcutDeepen,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let f = unsafe { reference(flat, "flat") }?;
        let how = unsafe { deepen_of(how) }?;
        unsafe { put_deep(out, crate::ops::deepen(&f.flat, &how)) }
    })
}

/// Makes the flat file `input` deep into the deep file `output` (each channel in its stored
/// type, the display window and attributes carried), written a block of rows at a time.
///
/// # Safety
/// Paths are NUL-terminated; `how` is NULL or valid; as `deepcut_file_flatten` otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_deepen(
    input: *const c_char,
    how: *const DeepcutDeepen,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let how = unsafe { deepen_of(how) }?;
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = crate::files::deepen(input, output, &how, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}
