//! Deep image handles: creation from the caller's buffers, inspection, reading back.

use super::status::{guard, CError, CResult, DeepcutStatus};
use super::types::*;
use super::{need, reference, reference_mut, slice, text, write};
use crate::channel::{Channel, ChannelData, SampleType};
use crate::error::Error;
use crate::image::DeepImage;
use crate::options::Model;
use crate::window::Window;
use std::ffi::{c_char, c_void, CString};

/// An immutable deep image.
pub struct DeepcutImage {
    pub(crate) image: DeepImage,
    names: Vec<CString>,
}

impl DeepcutImage {
    /// Wraps `image` with NUL-terminated copies of its channel names.
    pub(crate) fn boxed(image: DeepImage) -> *mut DeepcutImage {
        let names = image
            .channels()
            .iter()
            .map(|c| CString::new(c.name.replace('\0', " ")).unwrap_or_default())
            .collect();
        Box::into_raw(Box::new(DeepcutImage { image, names }))
    }
}

fn overflow(what: &str) -> CError {
    Error::overflow(what).into()
}

/// `a * b + c * d` in bytes, checked.
fn offset(a: usize, b: isize, c: usize, d: isize) -> CResult<isize> {
    let a = isize::try_from(a).map_err(|_| overflow("byte offset"))?;
    let c = isize::try_from(c).map_err(|_| overflow("byte offset"))?;
    a.checked_mul(b)
        .and_then(|x| c.checked_mul(d).and_then(|y| x.checked_add(y)))
        .ok_or_else(|| overflow("byte offset"))
}

fn type_size(t: DeepcutSampleType) -> isize {
    match t {
        DeepcutSampleType::DEEPCUT_TYPE_HALF => 2,
        _ => 4,
    }
}

/// Where sample `s` (0-based within the pixel) of pixel `p` (flat sample index `flat`) is.
struct Locator {
    layout: DeepcutLayout,
    base: *const c_void,
    stride: isize,
    table: *const *const c_void,
    xs: isize,
    ys: isize,
    width: usize,
}

impl Locator {
    fn new(c: &DeepcutChannel, window: &Window, total: usize) -> CResult<Locator> {
        let t = sample_type(c.sample_type)?;
        let layout = layout(c.layout)?;
        let stride = if c.sample_stride == 0 {
            type_size(t)
        } else {
            c.sample_stride
        };
        let width = window.width();
        let xs = if c.pointer_x_stride == 0 {
            std::mem::size_of::<*const c_void>() as isize
        } else {
            c.pointer_x_stride
        };
        let ys = if c.pointer_y_stride == 0 {
            offset(width, xs, 0, 0)?
        } else {
            c.pointer_y_stride
        };
        match layout {
            DeepcutLayout::DEEPCUT_LAYOUT_CONTIGUOUS => {
                offset(total.saturating_sub(1), stride, 0, 0)?;
                if total > 0 && c.data.is_null() {
                    return Err(CError::Null("channel data"));
                }
            }
            DeepcutLayout::DEEPCUT_LAYOUT_PER_PIXEL => {
                offset(
                    width.saturating_sub(1),
                    xs,
                    window.height().saturating_sub(1),
                    ys,
                )?;
                if total > 0 && c.pixel_pointers.is_null() {
                    return Err(CError::Null("channel pixel_pointers"));
                }
            }
        }
        Ok(Locator {
            layout,
            base: c.data,
            stride,
            table: c.pixel_pointers,
            xs,
            ys,
            width,
        })
    }

    /// Calls `f(address, flat index)` for every sample of every pixel.
    unsafe fn each(&self, offsets: &[usize], mut f: impl FnMut(*const u8, usize)) -> CResult<()> {
        for p in 0..offsets.len() - 1 {
            let (start, end) = (offsets[p], offsets[p + 1]);
            if start == end {
                continue;
            }
            let first: *const u8 = match self.layout {
                DeepcutLayout::DEEPCUT_LAYOUT_CONTIGUOUS => unsafe {
                    self.base
                        .cast::<u8>()
                        .offset(offset(start, self.stride, 0, 0)?)
                },
                DeepcutLayout::DEEPCUT_LAYOUT_PER_PIXEL => {
                    let at = offset(p % self.width, self.xs, p / self.width, self.ys)?;
                    let ptr = unsafe {
                        self.table
                            .cast::<u8>()
                            .offset(at)
                            .cast::<*const c_void>()
                            .read_unaligned()
                    };
                    if ptr.is_null() {
                        return Err(CError::Null("pixel pointer of a pixel with samples"));
                    }
                    offset(end - start - 1, self.stride, 0, 0)?;
                    ptr.cast()
                }
            };
            for (k, s) in (start..end).enumerate() {
                let at = unsafe { first.offset(k as isize * self.stride) };
                f(at, s);
            }
        }
        Ok(())
    }
}

unsafe fn read_channel(c: &DeepcutChannel, window: &Window, offsets: &[usize]) -> CResult<Channel> {
    let name = unsafe { text(c.name, "channel name") }?.to_string();
    let total = *offsets.last().unwrap_or(&0);
    let loc = Locator::new(c, window, total)?;
    let t = sample_type(c.sample_type)?;
    let channel = match t {
        DeepcutSampleType::DEEPCUT_TYPE_UINT => {
            let mut v = crate::alloc::filled(total, 0u32)?;
            unsafe { loc.each(offsets, |a, s| v[s] = a.cast::<u32>().read_unaligned()) }?;
            Channel::uint(name, v)
        }
        DeepcutSampleType::DEEPCUT_TYPE_HALF => {
            let mut v = crate::alloc::filled(total, 0f32)?;
            unsafe {
                loc.each(offsets, |a, s| {
                    v[s] = half::f16::from_bits(a.cast::<u16>().read_unaligned()).to_f32()
                })
            }?;
            Channel::half(name, v)
        }
        DeepcutSampleType::DEEPCUT_TYPE_FLOAT => {
            let mut v = crate::alloc::filled(total, 0f32)?;
            unsafe { loc.each(offsets, |a, s| v[s] = a.cast::<f32>().read_unaligned()) }?;
            Channel::float(name, v)
        }
    };
    Ok(channel)
}

/// Reads the counts table into cumulative offsets.
unsafe fn read_offsets(d: &DeepcutImageDesc, window: &Window) -> CResult<Vec<usize>> {
    let pixels = window.pixel_count()?;
    let (w, h) = (window.width(), window.height());
    if pixels > 0 && d.counts.is_null() {
        return Err(CError::Null("counts"));
    }
    let xs = if d.count_x_stride == 0 {
        4
    } else {
        d.count_x_stride
    };
    let ys = if d.count_y_stride == 0 {
        offset(w, xs, 0, 0)?
    } else {
        d.count_y_stride
    };
    offset(w.saturating_sub(1), xs, h.saturating_sub(1), ys)?;
    let mut offsets = crate::alloc::with_capacity(pixels + 1)?;
    offsets.push(0usize);
    let mut total = 0usize;
    for y in 0..h {
        for x in 0..w {
            let at = offset(x, xs, y, ys)?;
            let n = unsafe {
                d.counts
                    .cast::<u8>()
                    .offset(at)
                    .cast::<u32>()
                    .read_unaligned()
            };
            total = total
                .checked_add(n as usize)
                .ok_or_else(|| overflow("total sample count"))?;
            offsets.push(total);
        }
    }
    Ok(offsets)
}

/// Creates a deep image from the caller's buffers, which are copied (borrowed for the call
/// only). Sample values are checked by `desc->value_policy`; under
/// `DEEPCUT_VALUES_SANITISE` the repairs are counted in `*report` (may be NULL).
///
/// # Safety
/// `desc` and every pointer in it describe readable memory of the sizes the counts imply;
/// `report` is NULL or writable; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_new(
    desc: *const DeepcutImageDesc,
    report: *mut DeepcutReport,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let d = unsafe { reference(desc, "desc") }?;
        let policy = value_policy(d.value_policy)?;
        let window: Window = d.window.into();
        // In i64: x_min - 1 overflows i32 at i32::MIN (found by fuzz/fuzz_targets/capi_calls).
        let below = |max: i32, min: i32| i64::from(max) < i64::from(min) - 1;
        if below(window.x_max, window.x_min) || below(window.y_max, window.y_min) {
            return Err(Error::invalid_argument("window has negative size").into());
        }
        let offsets = unsafe { read_offsets(d, &window) }?;
        let descs = unsafe { slice(d.channels, d.channel_count, "channels") }?;
        let channels = descs
            .iter()
            .map(|c| unsafe { read_channel(c, &window, &offsets) })
            .collect::<CResult<Vec<_>>>()?;
        let (img, rep) = DeepImage::from_offsets(window, offsets, channels, policy)?;
        if !report.is_null() {
            unsafe { write(report, rep.into(), "report") }?;
        }
        unsafe { write(out, DeepcutImage::boxed(img), "out") }
    })
}

/// Frees an image; NULL is a no-op.
///
/// # Safety
/// `image` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_free(image: *mut DeepcutImage) {
    if !image.is_null() {
        drop(unsafe { Box::from_raw(image) });
    }
}

/// The data window.
///
/// # Safety
/// `image` is a live image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_window(
    image: *const DeepcutImage,
    out: *mut DeepcutWindow,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        unsafe { write(out, img.image.window().into(), "out") }
    })
}

/// The volume model the image records (a file's `deepcutVolumeModel`), or
/// `DEEPCUT_MODEL_NONE`: operations read its volumes under it, else under their options'.
///
/// # Safety
/// `image` is a live image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_volume_model(
    image: *const DeepcutImage,
    out: *mut u32,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let m = match img.image.volume_model() {
            Some(Model::Exponential) => DeepcutModel::DEEPCUT_MODEL_EXPONENTIAL,
            Some(Model::Linear) => DeepcutModel::DEEPCUT_MODEL_LINEAR,
            None => DeepcutModel::DEEPCUT_MODEL_NONE,
        };
        unsafe { write(out, m as u32, "out") }
    })
}

/// Records the model the image's samples are meant to be read with (a `DeepcutModel`;
/// `DEEPCUT_MODEL_NONE` clears it). Inputs recording different models combine in one call,
/// each sample under its own input's model.
///
/// # Safety
/// `image` is a live image not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_set_volume_model(
    image: *mut DeepcutImage,
    model: u32,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference_mut(image, "image") }?;
        let m = match model {
            0 => Some(Model::Exponential),
            1 => Some(Model::Linear),
            2 => None,
            v => {
                return Err(
                    Error::invalid_argument(format!("model = {v} is not a known value")).into(),
                )
            }
        };
        img.image.set_volume_model(m);
        Ok(())
    })
}

/// The total number of samples.
///
/// # Safety
/// `image` is a live image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_total_samples(
    image: *const DeepcutImage,
    out: *mut u64,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        unsafe { write(out, img.image.total_samples() as u64, "out") }
    })
}

/// Writes the per-pixel sample counts, row-major, into `out[0..len]`; `len` must be the
/// window's pixel count.
///
/// # Safety
/// `image` is a live image; `out` has room for `len` values.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_sample_counts(
    image: *const DeepcutImage,
    out: *mut u32,
    len: usize,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let pixels = img.image.window().pixel_count()?;
        if len != pixels {
            return Err(Error::invalid_argument(format!(
                "len is {len}, the image has {pixels} pixels"
            ))
            .into());
        }
        if len == 0 {
            return Ok(());
        }
        need(out, "out")?;
        let dst = unsafe { std::slice::from_raw_parts_mut(out, len) };
        for (d, n) in dst.iter_mut().zip(img.image.counts()) {
            *d = u32::try_from(n).map_err(|_| overflow("a pixel's sample count"))?;
        }
        Ok(())
    })
}

/// The number of channels.
///
/// # Safety
/// `image` is a live image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_channel_count(
    image: *const DeepcutImage,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        unsafe { write(out, img.image.channels().len(), "out") }
    })
}

/// The name and stored `DeepcutSampleType` of channel `index`. The name is NUL-terminated
/// and lives as long as the image. Either out-pointer may be NULL.
///
/// # Safety
/// `image` is a live image; out-pointers are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_channel_info(
    image: *const DeepcutImage,
    index: usize,
    name: *mut *const c_char,
    sample_type: *mut u32,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let c = img.image.channels().get(index).ok_or_else(|| {
            Error::invalid_argument(format!(
                "channel index {index} out of range ({} channels)",
                img.image.channels().len()
            ))
        })?;
        if !name.is_null() {
            let p = img.names[index].as_ptr();
            unsafe { write(name, p, "name") }?;
        }
        if !sample_type.is_null() {
            let t = match c.sample_type {
                SampleType::Uint => DeepcutSampleType::DEEPCUT_TYPE_UINT,
                SampleType::Half => DeepcutSampleType::DEEPCUT_TYPE_HALF,
                SampleType::Float => DeepcutSampleType::DEEPCUT_TYPE_FLOAT,
            } as u32;
            unsafe { write(sample_type, t, "sample_type") }?;
        }
        Ok(())
    })
}

/// Copies channels out of the image into the caller's buffers, each described as for
/// `deepcut_image_new` (the memory is written, not read). Float channels read as FLOAT or
/// HALF (rounded to nearest even); UINT channels as UINT.
///
/// # Safety
/// `image` is a live image; every buffer has room for every sample at its strides.
#[no_mangle]
pub unsafe extern "C" fn deepcut_image_read(
    image: *const DeepcutImage,
    channels: *const DeepcutChannel,
    channel_count: usize,
) -> DeepcutStatus {
    guard(|| {
        let img = &unsafe { reference(image, "image") }?.image;
        let descs = unsafe { slice(channels, channel_count, "channels") }?;
        let window = img.window();
        let total = img.total_samples();
        // Check every request before writing anything.
        let mut plans = Vec::with_capacity(descs.len());
        for d in descs {
            let name = unsafe { text(d.name, "channel name") }?;
            let ch = img.channel(name).ok_or_else(|| {
                Error::invalid_argument(format!("the image has no channel {name}"))
            })?;
            let t = sample_type(d.sample_type)?;
            let fits = matches!(
                (&ch.data, t),
                (ChannelData::Uint(_), DeepcutSampleType::DEEPCUT_TYPE_UINT)
                    | (ChannelData::Float(_), DeepcutSampleType::DEEPCUT_TYPE_FLOAT)
                    | (ChannelData::Float(_), DeepcutSampleType::DEEPCUT_TYPE_HALF)
            );
            if !fits {
                return Err(Error::invalid_argument(format!(
                    "channel {name} cannot be read as that sample type"
                ))
                .into());
            }
            plans.push((Locator::new(d, &window, total)?, ch, t));
        }
        for (loc, ch, t) in plans {
            let offsets = img.offsets();
            match (&ch.data, t) {
                (ChannelData::Uint(v), _) => unsafe {
                    loc.each(offsets, |a, s| {
                        a.cast_mut().cast::<u32>().write_unaligned(v[s])
                    })
                },
                (ChannelData::Float(v), DeepcutSampleType::DEEPCUT_TYPE_HALF) => unsafe {
                    loc.each(offsets, |a, s| {
                        a.cast_mut()
                            .cast::<u16>()
                            .write_unaligned(half::f16::from_f32(v[s]).to_bits())
                    })
                },
                (ChannelData::Float(v), _) => unsafe {
                    loc.each(offsets, |a, s| {
                        a.cast_mut().cast::<f32>().write_unaligned(v[s])
                    })
                },
            }?;
        }
        Ok(())
    })
}
