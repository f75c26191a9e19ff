//! Files a block of rows at a time, from C: a reader that decodes any rows of a deep part
//! (reading only their chunks), and deep and flat writers that take rows top to bottom and
//! write the bytes `deepcut_write_exr` / `deepcut_write_flat_exr` would write for the whole
//! image. With them a frame larger than memory is composited block by block: every operation
//! treats each pixel on its own. Each handle takes a lock in every call, so it may be shared.

use super::files::compression;
use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::status::{guard, CResult, DeepcutStatus};
use super::types::{value_policy, DeepcutReport, DeepcutWindow};
use super::{need, reference, text, write};
use crate::error::Error;
use crate::exr::{
    read_block, ChannelInfo, DeepImageState, DeepReader, DeepWriter, FlatType, FlatWriteOptions,
    FlatWriter, PartSelector, WriteOptions,
};
use crate::window::Window;
use std::ffi::c_char;
use std::sync::{Mutex, MutexGuard};

/// The default number of unpacked sample bytes a block aims to stay under (8 MiB).
// A literal: cbindgen leaves out a constant defined by another; a test holds it to the library's.
pub const DEEPCUT_DEFAULT_BLOCK_BYTES: u64 = 8_388_608;

/// An open deep part of a file, read by rows.
pub struct DeepcutReader(Mutex<DeepReader>);

/// A deep scanline file being written by rows.
pub struct DeepcutDeepWriter(Mutex<Option<DeepWriter>>);

/// A flat scanline file being written by rows.
pub struct DeepcutFlatWriter(Mutex<Option<FlatWriter>>);

/// The value behind a lock, as the last call left it (a panic became a status).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn finished() -> Error {
    Error::invalid_argument("the writer is finished")
}

/// Opens one deep part of an OpenEXR file for reading by rows: its header and offset table
/// only. The part is chosen as `deepcut_read_exr` chooses it.
///
/// # Safety
/// `path` and `part_name` are NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_reader_open(
    path: *const c_char,
    part_name: *const c_char,
    part_index: i64,
    out: *mut *mut DeepcutReader,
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
        let reader = DeepReader::open(path, &selector)?;
        let handle = Box::new(DeepcutReader(Mutex::new(reader)));
        unsafe { write(out, Box::into_raw(handle), "out") }
    })
}

/// The part's data window.
///
/// # Safety
/// `reader` is a live reader; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_reader_window(
    reader: *const DeepcutReader,
    out: *mut DeepcutWindow,
) -> DeepcutStatus {
    guard(|| {
        let r = unsafe { reference(reader, "reader") }?;
        let w = lock(&r.0).window();
        unsafe { write(out, w.into(), "out") }
    })
}

/// Unpacked sample bytes of rows `y_begin..y_end` (absolute, clipped to the window), from
/// the chunks' own headers: what reading them holds in memory, for sizing blocks.
///
/// # Safety
/// `reader` is a live reader; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_reader_sample_bytes(
    reader: *const DeepcutReader,
    y_begin: i32,
    y_end: i32,
    out: *mut u64,
) -> DeepcutStatus {
    guard(|| {
        let r = unsafe { reference(reader, "reader") }?;
        let mut r = lock(&r.0);
        let w = r.window();
        let (lo, hi) = (y_begin.max(w.y_min), y_end.min(w.y_max.saturating_add(1)));
        let bytes = if lo < hi {
            r.sample_bytes((lo - w.y_min) as usize..(hi - w.y_min) as usize)?
        } else {
            0
        };
        unsafe { write(out, bytes, "out") }
    })
}

/// Reads rows `y_begin..y_end` (absolute; at least one) into an image over the part's columns
/// and exactly those rows: rows outside the data window have no samples, so the blocks of
/// several inputs line up. Values follow `value_policy`; repairs go to `*report` (may be
/// NULL). `threads` decode (0: every core).
///
/// # Safety
/// `reader` is a live reader; `report` is NULL or writable; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_reader_read_rows(
    reader: *const DeepcutReader,
    y_begin: i32,
    y_end: i32,
    value_policy: u32,
    threads: u32,
    report: *mut DeepcutReport,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let r = unsafe { reference(reader, "reader") }?;
        let policy = self::value_policy(value_policy)?;
        if y_begin >= y_end {
            return Err(Error::invalid_argument(format!(
                "rows {y_begin}..{y_end}: at least one row is needed"
            ))
            .into());
        }
        let (img, rep) = read_block(&mut lock(&r.0), y_begin..y_end, policy, threads as usize)?;
        if !report.is_null() {
            unsafe { write(report, rep.into(), "report") }?;
        }
        unsafe { write(out, DeepcutImage::boxed(img), "out") }
    })
}

/// Closes a reader; NULL is a no-op.
///
/// # Safety
/// `reader` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_reader_free(reader: *mut DeepcutReader) {
    if !reader.is_null() {
        drop(unsafe { Box::from_raw(reader) });
    }
}

fn state(v: u32) -> CResult<DeepImageState> {
    Ok(match v {
        0 => DeepImageState::Messy,
        1 => DeepImageState::Sorted,
        2 => DeepImageState::NonOverlapping,
        3 => DeepImageState::Tidy,
        v => {
            return Err(
                Error::invalid_argument(format!("deep image state {v} is not 0 to 3")).into(),
            )
        }
    })
}

/// Starts a single-part deep scanline file at `path` over `*window`, with the channels
/// (names and types) of `like`, compressed by `compression` (`DeepcutCompression`), its
/// display window `*display` (NULL: the data window). `deep_image_state` is -1 (none recorded)
/// or the state recorded (0 messy, 1 sorted, 2 non-overlapping, 3 tidy), which
/// `deepcut_deep_writer_set_state` may change until the end. The file is written under a
/// temporary name beside `path` and takes its name at `deepcut_deep_writer_finish`.
///
/// # Safety
/// `path` is NUL-terminated; `window` and `like` are live; `display` is NULL or readable;
/// `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deep_writer_create(
    path: *const c_char,
    window: *const DeepcutWindow,
    like: *const DeepcutImage,
    compression: u32,
    display: *const DeepcutWindow,
    deep_image_state: i32,
    threads: u32,
    out: *mut *mut DeepcutDeepWriter,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let window: Window = (*unsafe { reference(window, "window") }?).into();
        let like = unsafe { reference(like, "like") }?;
        let display = unsafe { display.as_ref() }.map(|d| Window::from(*d));
        let state = match deep_image_state {
            -1 => None,
            s => Some(state(u32::try_from(s).unwrap_or(u32::MAX))?),
        };
        let channels: Vec<ChannelInfo> = like
            .image
            .channels()
            .iter()
            .map(|c| ChannelInfo {
                name: c.name.clone(),
                sample_type: c.sample_type,
            })
            .collect();
        let options = WriteOptions {
            compression: self::compression(compression)?,
            display_window: display,
            deep_image_state: state,
            volume_model: None,
            threads: threads as usize,
            ..WriteOptions::default()
        };
        let w = DeepWriter::create(path, window, &channels, &options)?;
        let handle = Box::new(DeepcutDeepWriter(Mutex::new(Some(w))));
        unsafe { write(out, Box::into_raw(handle), "out") }
    })
}

/// Appends rows: `rows` covers the file's columns and the rows after those written so far,
/// with the file's channels.
///
/// # Safety
/// `writer` and `rows` are live.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deep_writer_write(
    writer: *const DeepcutDeepWriter,
    rows: *const DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        let w = unsafe { reference(writer, "writer") }?;
        let rows = unsafe { reference(rows, "rows") }?;
        let mut w = lock(&w.0);
        w.as_mut().ok_or_else(finished)?.write_rows(&rows.image)?;
        Ok(())
    })
}

/// Changes the recorded `deepImageState` (0 messy to 3 tidy) of a file started with one.
///
/// # Safety
/// `writer` is live.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deep_writer_set_state(
    writer: *const DeepcutDeepWriter,
    deep_image_state: u32,
) -> DeepcutStatus {
    guard(|| {
        let w = unsafe { reference(writer, "writer") }?;
        let s = state(deep_image_state)?;
        lock(&w.0)
            .as_mut()
            .ok_or_else(finished)?
            .set_deep_image_state(s)?;
        Ok(())
    })
}

/// Completes the file once every row is written: fills in the offset table, flushes it and
/// gives it its name. On failure nothing is left under the name (an existing file stays).
/// The writer is finished either way; free it with `deepcut_deep_writer_free`.
///
/// # Safety
/// `writer` is live.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deep_writer_finish(
    writer: *const DeepcutDeepWriter,
) -> DeepcutStatus {
    guard(|| {
        let w = unsafe { reference(writer, "writer") }?;
        let inner = lock(&w.0).take().ok_or_else(finished)?;
        inner.finish()?.commit()?;
        Ok(())
    })
}

/// Frees a writer; an unfinished file is abandoned (its temporary file removed). NULL is a
/// no-op.
///
/// # Safety
/// `writer` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_deep_writer_free(writer: *mut DeepcutDeepWriter) {
    if !writer.is_null() {
        drop(unsafe { Box::from_raw(writer) });
    }
}

/// Starts a flat scanline file at `path` over `*window` with the channels of `like` (float
/// channels as HALF when `as_half` ≠ 0, else FLOAT; id channels UINT), its display window
/// `*display` (NULL: the data window); written under a temporary name until finished.
///
/// # Safety
/// `path` is NUL-terminated; `window` and `like` are live; `display` is NULL or readable;
/// `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_writer_create(
    path: *const c_char,
    window: *const DeepcutWindow,
    like: *const DeepcutFlat,
    as_half: u32,
    display: *const DeepcutWindow,
    threads: u32,
    out: *mut *mut DeepcutFlatWriter,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let window: Window = (*unsafe { reference(window, "window") }?).into();
        let like = unsafe { reference(like, "like") }?;
        let options = FlatWriteOptions {
            ty: if as_half != 0 {
                FlatType::Half
            } else {
                FlatType::Float
            },
            channel_types: Vec::new(),
            display_window: unsafe { display.as_ref() }.map(|d| Window::from(*d)),
            threads: threads as usize,
            ..FlatWriteOptions::default()
        };
        let f = &like.flat;
        let w = FlatWriter::create(path, window, f.channel_names(), f.id_names(), &options)?;
        let handle = Box::new(DeepcutFlatWriter(Mutex::new(Some(w))));
        unsafe { write(out, Box::into_raw(handle), "out") }
    })
}

/// Appends rows: `rows` covers the file's columns and the rows after those given so far,
/// with the file's channels.
///
/// # Safety
/// `writer` and `rows` are live.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_writer_write(
    writer: *const DeepcutFlatWriter,
    rows: *const DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        let w = unsafe { reference(writer, "writer") }?;
        let rows = unsafe { reference(rows, "rows") }?;
        lock(&w.0)
            .as_mut()
            .ok_or_else(finished)?
            .write_rows(&rows.flat)?;
        Ok(())
    })
}

/// Completes the file once every row is given (see `deepcut_deep_writer_finish`).
///
/// # Safety
/// `writer` is live.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_writer_finish(
    writer: *const DeepcutFlatWriter,
) -> DeepcutStatus {
    guard(|| {
        let w = unsafe { reference(writer, "writer") }?;
        let inner = lock(&w.0).take().ok_or_else(finished)?;
        inner.finish()?.commit()?;
        Ok(())
    })
}

/// Frees a flat writer; an unfinished file is abandoned. NULL is a no-op.
///
/// # Safety
/// `writer` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_writer_free(writer: *mut DeepcutFlatWriter) {
    if !writer.is_null() {
        drop(unsafe { Box::from_raw(writer) });
    }
}
