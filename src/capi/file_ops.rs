//! Files in, files out from C: every file command as one call over paths (`deepcut::files`),
//! streamed by blocks, multipart-aware, attributes carried, outputs atomic, with a progress
//! callback that can stop it. Each takes `DeepcutFileOptions` (NULL: defaults), a callback
//! (NULL: none) and its `user_data`, and fills `*summary` (may be NULL) on success.

use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::status::{guard, CResult, DeepcutStatus};
use super::types::filter_of;
use super::types::{DeepcutReduction, DeepcutWindow};
use super::{slice, text, write};
use crate::error::Error;
use crate::files::{self, Outputs, ResizeTo, Selection, Steps};
use std::ffi::{c_char, c_void};
use std::path::PathBuf;

/// The NUL-terminated paths `p[0..n]`.
unsafe fn paths(p: *const *const c_char, n: usize, what: &'static str) -> CResult<Vec<String>> {
    let list = unsafe { slice(p, n, what) }?;
    list.iter()
        .map(|&s| Ok(unsafe { text(s, what) }?.to_string()))
        .collect()
}

/// The path `p`, or `None` when NULL.
unsafe fn optional(p: *const c_char, what: &'static str) -> CResult<Option<PathBuf>> {
    if p.is_null() {
        return Ok(None);
    }
    Ok(Some(unsafe { text(p, what) }?.into()))
}

/// Writes `value` to `*summary` unless it is NULL.
pub(crate) unsafe fn put(
    summary: *mut DeepcutFileSummary,
    value: DeepcutFileSummary,
) -> CResult<()> {
    if summary.is_null() {
        return Ok(());
    }
    unsafe { write(summary, value, "summary") }
}

/// Flattens the deep file `input` into the flat file `output`.
///
/// # Safety
/// Paths are NUL-terminated; `options` is NULL or valid; `summary` is NULL or writable;
/// `callback` is NULL or a function that may be called with `user_data` during the call.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_flatten(
    input: *const c_char,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let s = files::flatten(input, output, &fo, &mut monitor(callback, user_data))?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Merges the `count` deep files `inputs` into the deep file `deep_output` and/or the flat
/// file `flat_output` (either may be NULL, not both).
///
/// # Safety
/// `inputs` holds `count` NUL-terminated paths; outputs are NULL or NUL-terminated; as
/// [`deepcut_file_flatten`] otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_merge(
    inputs: *const *const c_char,
    count: usize,
    deep_output: *const c_char,
    flat_output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let inputs = unsafe { paths(inputs, count, "inputs") }?;
        let outputs = Outputs {
            deep: unsafe { optional(deep_output, "deep_output") }?,
            flat: unsafe { optional(flat_output, "flat_output") }?,
        };
        let fo = unsafe { file_options(options) }?;
        let s = files::merge(&inputs, &outputs, &fo, &mut monitor(callback, user_data))?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Cuts the deep file `input` out by the `count` holdout files into the flat file
/// `flat_output` and/or the deep file `deep_output` (either may be NULL, not both).
///
/// # Safety
/// As [`deepcut_file_merge`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_cutout(
    input: *const c_char,
    holdouts: *const *const c_char,
    count: usize,
    flat_output: *const c_char,
    deep_output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let input = unsafe { text(input, "input") }?;
        let holdouts = unsafe { paths(holdouts, count, "holdouts") }?;
        let outputs = Outputs {
            deep: unsafe { optional(deep_output, "deep_output") }?,
            flat: unsafe { optional(flat_output, "flat_output") }?,
        };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = files::cutout(input, &holdouts, &outputs, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Sorts and combines coincident and overlapping samples of `input` into the tidy deep file
/// `output`.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_tidy(
    input: *const c_char,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let s = files::tidy(input, output, &fo, &mut monitor(callback, user_data))?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Compresses `input` to within `tolerance` of its accumulated functions into `output`
/// (recorded as the linear model); `summary->reduction` is what it saved and cost.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_compress(
    input: *const c_char,
    tolerance: f64,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let (s, r) = files::compress(input, tolerance, output, &fo, m)?;
        let mut out = DeepcutFileSummary::of(&s);
        out.reduction = r.into();
        unsafe { put(summary, out) }
    })
}

/// The steps of `deepcut_file_reduce`: a step runs when its value is ≥ 0.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutReduceSteps {
    /// Drop what lies behind the depth where alpha reaches this (0 to 1).
    pub cull: f64,
    /// Drop samples whose alpha is below this (0 to 1).
    pub drop: f64,
    /// Turn runs of points less than this behind their front into one point.
    pub consolidate_depth: f64,
    /// ... raising the accumulated alpha along the run by at most this (1: no limit).
    pub consolidate_alpha: f64,
}

/// Removes samples of `input` by `steps` (cull, drop, consolidate, in that order) into
/// `output`; `summary->steps` holds each step run, `summary->reduction` the whole.
///
/// # Safety
/// `steps` is valid; as [`deepcut_file_flatten`] otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_reduce(
    input: *const c_char,
    steps: *const DeepcutReduceSteps,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let st = unsafe { super::reference(steps, "steps") }?;
        let on = |v: f64| (v >= 0.0).then_some(v);
        let steps = Steps {
            cull: on(st.cull),
            drop: on(st.drop),
            consolidate: on(st.consolidate_depth).map(|d| (d, st.consolidate_alpha)),
        };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = files::reduce(input, &steps, output, &fo, m)?;
        let mut out = DeepcutFileSummary::of(&r.summary);
        let read = out.input_samples;
        let mut total = DeepcutReduction {
            samples_in: read,
            samples_out: read,
            max_error: 0.0,
        };
        for (k, (_, step)) in r.steps.iter().enumerate().take(3) {
            out.steps[k] = (*step).into();
            total.samples_out = step.samples_out;
            total.max_error += step.max_error;
        }
        out.step_count = r.steps.len() as u32;
        out.reduction = total;
        unsafe { put(summary, out) }
    })
}

/// The matte of the objects of `input` whose id (in `id_channel`, NULL: the default channel)
/// lies in one of the `range_count` inclusive ranges `id_ranges[2k]..=id_ranges[2k+1]` or is
/// named by one of the `name_count` patterns (`*` any run of characters) in the file's
/// manifests, cut out by every other sample and the holdouts, into the flat file
/// `flat_output` and/or the deep file `deep_output`; `summary->count` is the ids the names
/// gave.
///
/// # Safety
/// `id_ranges` holds `2 * range_count` values, `names` `name_count` NUL-terminated patterns;
/// as [`deepcut_file_cutout`] otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_select(
    input: *const c_char,
    id_ranges: *const u32,
    range_count: usize,
    names: *const *const c_char,
    name_count: usize,
    id_channel: *const c_char,
    holdouts: *const *const c_char,
    count: usize,
    flat_output: *const c_char,
    deep_output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let input = unsafe { text(input, "input") }?;
        let n = range_count
            .checked_mul(2)
            .ok_or_else(|| Error::overflow("range_count"))?;
        let ranges = unsafe { slice(id_ranges, n, "id_ranges") }?;
        let selection = Selection {
            ids: ranges.chunks_exact(2).map(|r| r[0]..=r[1]).collect(),
            names: unsafe { paths(names, name_count, "names") }?,
            channel: match id_channel.is_null() {
                true => None,
                false => Some(unsafe { text(id_channel, "id_channel") }?.to_string()),
            },
        };
        let holdouts = unsafe { paths(holdouts, count, "holdouts") }?;
        let outputs = Outputs {
            deep: unsafe { optional(deep_output, "deep_output") }?,
            flat: unsafe { optional(flat_output, "flat_output") }?,
        };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = files::select(input, &selection, &holdouts, &outputs, &fo, m)?;
        let mut out = DeepcutFileSummary::of(&r.summary);
        out.count = r.named as u64;
        unsafe { put(summary, out) }
    })
}

/// What of `input` lies in `[near, far)` into the deep file `deep_output` and/or its flatten
/// `flat_output` (either may be NULL, not both).
///
/// # Safety
/// As [`deepcut_file_merge`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_slice(
    input: *const c_char,
    near: f32,
    far: f32,
    deep_output: *const c_char,
    flat_output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let input = unsafe { text(input, "input") }?;
        let outputs = Outputs {
            deep: unsafe { optional(deep_output, "deep_output") }?,
            flat: unsafe { optional(flat_output, "flat_output") }?,
        };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = files::slice(input, near, far, &outputs, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Gives the samples of `input` the colour of the flat file `from` (with `match_alpha` ≠ 0,
/// its alpha too) into `output`; `summary->count` is the pixels that could not be matched.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_recolour(
    input: *const c_char,
    from: *const c_char,
    match_alpha: u32,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let from = unsafe { text(from, "from") }?;
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = files::recolour(input, from, match_alpha != 0, output, &fo, m)?;
        let mut out = DeepcutFileSummary::of(&r.summary);
        out.count = r.unmatched as u64;
        unsafe { put(summary, out) }
    })
}

/// Resizes `input` to a display window of `width` × `height` pixels (both 0: the display
/// window's size times `scale`) with `filter` (`DeepcutFilter`) into `output`, in the frame
/// of the display window as `oiiotool --resize` does: the data window's origin and size
/// scale with it. With `tolerance` > 0 the result is also compressed to within it (recorded
/// as the linear model). The whole image is held in memory. `summary->clamp_error` is the
/// error of clamping negative lobes, `summary->reduction` the compression's.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_resize(
    input: *const c_char,
    width: u32,
    height: u32,
    scale: f64,
    filter: u32,
    tolerance: f64,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let to = match (width, height) {
            (0, 0) => ResizeTo::Scale(scale),
            (w, h) => ResizeTo::Size(w as usize, h as usize),
        };
        let filter = filter_of(filter)?;
        let tolerance = (tolerance > 0.0).then_some(tolerance);
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = files::resize(input, to, filter, tolerance, output, &fo, m)?;
        let mut out = DeepcutFileSummary {
            input_samples: r.input.2 as u64,
            output_samples: r.output.2 as u64,
            parts: 1,
            clamp_error: r.clamp_error,
            ..DeepcutFileSummary::default()
        };
        if let Some((before, error)) = r.compressed {
            out.reduction = DeepcutReduction {
                samples_in: before as u64,
                samples_out: r.output.2 as u64,
                max_error: error,
            };
        }
        unsafe { put(summary, out) }
    })
}

/// `input` over `window` (smaller, larger or elsewhere), samples copied bit for bit, into
/// `output`.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_crop(
    input: *const c_char,
    window: DeepcutWindow,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = files::crop(input, window.into(), output, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// The flat map of samples and volume samples per pixel of `input` (UINT channels `samples`,
/// `volumes`) into `output`.
///
/// # Safety
/// As [`deepcut_file_flatten`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_counts(
    input: *const c_char,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let s = files::counts(input, output, &fo, &mut monitor(callback, user_data))?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// The deep shadow map of the `count` deep files `inputs` into `output`, compressed to
/// within `tolerance` of its transmittance when `tolerance` > 0 (`summary->reduction`). The
/// inputs are read whole.
///
/// # Safety
/// As [`deepcut_file_merge`].
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_shadow(
    inputs: *const *const c_char,
    count: usize,
    tolerance: f64,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let inputs = unsafe { paths(inputs, count, "inputs") }?;
        let output = unsafe { text(output, "output") }?;
        let tolerance = (tolerance > 0.0).then_some(tolerance);
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let r = files::shadow(&inputs, tolerance, output, &fo, m)?;
        let mut out = DeepcutFileSummary {
            input_samples: r.input_samples.iter().map(|&n| n as u64).sum(),
            output_samples: r.output_samples as u64,
            parts: 1,
            ..DeepcutFileSummary::default()
        };
        if let Some(c) = r.compressed {
            out.reduction = c.into();
        }
        unsafe { put(summary, out) }
    })
}
