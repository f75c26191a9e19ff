//! Flat composites into the caller's own buffer (`DeepcutFlatTarget`): flatten, merge,
//! cutout and the general composite, written straight into float or half pixels at the
//! caller's strides, and the channels such a composite has.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::ops::{images, parts, put_flat};
use super::status::{guard, CError, CResult, DeepcutStatus};
use super::types::{sample_type, DeepcutOptions, DeepcutSampleType, DeepcutWindow};
use super::{need, options, reference, slice, text};
use crate::error::Error;
use crate::flat::FlatImage;
use crate::ops::{self, FlatData, FlatTarget, TargetChannel};
use crate::window::Window;
use std::ffi::{c_char, c_void};

/// A caller's flat buffer that `deepcut_flatten_into` and friends write the composite into,
/// borrowed for the call. Channel `k` of pixel (x, y) of `window` is at byte
/// `data + (x - x_min) * x_stride + (y - y_min) * y_stride + channel_offsets[k]`, as a float
/// or a half. Every such place must lie in the caller's memory and no two may coincide.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutFlatTarget {
    /// The pixels the buffer holds: any window, larger or smaller than the composite's (the
    /// union of its inputs' windows), or elsewhere. Pixels outside the inputs are empty.
    pub window: DeepcutWindow,
    /// Where pixel (x_min, y_min) is placed, aligned to the value type; NULL only with an
    /// empty window.
    pub data: *mut c_void,
    /// `DEEPCUT_TYPE_FLOAT` or `DEEPCUT_TYPE_HALF` (IEEE half bits: each float result
    /// rounded to nearest even).
    pub sample_type: u32,
    /// Bytes from one pixel to the next along a row, a multiple of the value size (0:
    /// `channel_count` values, packed).
    pub x_stride: isize,
    /// Bytes from one row to the next, a multiple of the value size (0: width × x_stride).
    pub y_stride: isize,
    /// `channel_count` NUL-terminated names of flat channels (a colour, `A`, `AR`, `AG`,
    /// `AB`, `Z`). A name the composite lacks (an id channel among them) is written 0; a name
    /// may appear twice (`Z` for both `Z` and `ZBack`). The composite's channels not named
    /// are not written.
    pub channel_names: *const *const c_char,
    /// `channel_count` byte offsets from the pixel's place, multiples of the value size; NULL:
    /// the values side by side in the names' order.
    pub channel_offsets: *const isize,
    /// Number of channels (at least 1).
    pub channel_count: usize,
    /// Non-zero: pixels no input has a sample in are left untouched (the caller cleared or
    /// filled them), so a sparse frame writes only its non-empty pixels. Zero: they are
    /// written empty (0, and +inf in `Z`).
    pub keep_empty: u32,
}

/// The checked arithmetic of a byte layout.
fn overflow() -> CError {
    Error::overflow("flat target byte offset").into()
}

fn bad(message: String) -> CError {
    Error::invalid_argument(format!("flat target: {message}")).into()
}

/// `bytes` in values of `size` bytes, refusing a remainder.
fn values(bytes: isize, size: isize, what: &str) -> CResult<isize> {
    if bytes % size != 0 {
        return Err(bad(format!(
            "{what} of {bytes} bytes is not a multiple of the {size}-byte value"
        )));
    }
    Ok(bytes / size)
}

/// Runs `f` on the Rust view of `*t`: its channels, and its memory as a slice of `T` from the
/// lowest place any pixel reaches to the highest, computed with checked arithmetic.
///
/// # Safety
/// `t` is valid and describes memory the caller owns, as `DeepcutFlatTarget` says.
unsafe fn with_target<R>(
    t: *const DeepcutFlatTarget,
    f: impl FnOnce(&mut FlatTarget) -> crate::Result<R>,
) -> CResult<R> {
    let t = unsafe { reference(t, "target") }?;
    let size: isize = match sample_type(t.sample_type)? {
        DeepcutSampleType::DEEPCUT_TYPE_FLOAT => 4,
        DeepcutSampleType::DEEPCUT_TYPE_HALF => 2,
        DeepcutSampleType::DEEPCUT_TYPE_UINT => {
            return Err(bad("its values are float or half, not uint".into()))
        }
    };
    let names = unsafe { slice(t.channel_names, t.channel_count, "channel_names") }?;
    let mut channels = Vec::with_capacity(names.len());
    for (k, &name) in names.iter().enumerate() {
        let offset = match t.channel_offsets.is_null() {
            true => k as isize,
            false => {
                let bytes = unsafe { *t.channel_offsets.add(k) };
                values(bytes, size, "a channel offset")?
            }
        };
        let name = unsafe { text(name, "channel name") }?.to_string();
        channels.push(TargetChannel { name, offset });
    }
    let window = Window::from(t.window);
    let (w, h) = (window.width() as isize, window.height() as isize);
    let x_stride = match t.x_stride {
        0 => isize::try_from(names.len()).map_err(|_| overflow())?,
        s => values(s, size, "the x stride")?,
    };
    let y_stride = match t.y_stride {
        0 => x_stride.checked_mul(w).ok_or_else(overflow)?,
        s => values(s, size, "the y stride")?,
    };
    // The lowest and highest value any place reaches, from `data`.
    let (mut lo, mut hi) = (0isize, 0isize);
    if !window.is_empty() {
        let x = (w - 1).checked_mul(x_stride).ok_or_else(overflow)?;
        let y = (h - 1).checked_mul(y_stride).ok_or_else(overflow)?;
        let offsets = channels.iter().map(|c| c.offset);
        let (o_lo, o_hi) = (offsets.clone().min(), offsets.max());
        let sum = |a: isize, b: isize, c: Option<isize>| {
            a.checked_add(b)
                .and_then(|s| s.checked_add(c.unwrap_or(0)))
                .ok_or_else(overflow)
        };
        lo = sum(x.min(0), y.min(0), o_lo)?;
        hi = sum(x.max(0), y.max(0), o_hi)?;
        need(t.data, "target data")?;
        if (t.data as usize) % size as usize != 0 {
            return Err(bad(format!(
                "its data is not aligned to its {size}-byte values"
            )));
        }
    }
    let len = hi
        .checked_sub(lo)
        .and_then(|n| n.checked_add(1))
        .filter(|n| n.checked_mul(size).is_some())
        .ok_or_else(overflow)?;
    let len = match window.is_empty() {
        true => 0,
        false => len as usize,
    };
    // The slice starts at the lowest place: `data` lies `-lo` values into it, or (all
    // offsets positive) below it, the offsets then counted from the slice's start.
    let (origin, shift) = ((-lo).max(0) as usize, lo.max(0));
    for c in &mut channels {
        c.offset -= shift;
    }
    let start = t.data.cast::<u8>().wrapping_offset(lo.wrapping_mul(size));
    let data = match (size, len) {
        (_, 0) => FlatData::F32(&mut []),
        // SAFETY: the caller gives memory for every place (`DeepcutFlatTarget`), the places
        // spanning `len` values from `start`, aligned.
        (4, _) => FlatData::F32(unsafe { std::slice::from_raw_parts_mut(start.cast(), len) }),
        _ => FlatData::F16(unsafe { std::slice::from_raw_parts_mut(start.cast(), len) }),
    };
    let mut target = FlatTarget {
        window,
        data,
        origin,
        x_stride,
        y_stride,
        channels,
        keep_empty: t.keep_empty != 0,
    };
    f(&mut target).map_err(CError::from)
}

/// Flattens one deep image into the caller's buffer: each pixel of `target->window` gets
/// the values `deepcut_flatten` gives there, written in parallel straight into the buffer.
///
/// # Safety
/// `image` is a live image; `opts` is NULL or valid; `target` is valid, its memory the
/// caller's and not used by anything else during the call.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flatten_into(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    target: *const DeepcutFlatTarget,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        unsafe { with_target(target, |t| ops::flatten_into(&img.image, &o, t)) }
    })
}

/// Merges `count` deep images and flattens them into the caller's buffer (see
/// `deepcut_flatten_into`).
///
/// # Safety
/// `images` holds `count` live images; otherwise as `deepcut_flatten_into`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_merge_flat_into(
    images: *const *const DeepcutImage,
    count: usize,
    opts: *const DeepcutOptions,
    target: *const DeepcutFlatTarget,
) -> DeepcutStatus {
    guard(|| {
        let imgs = unsafe { self::images(images, count, "images") }?;
        let o = unsafe { options(opts) }?;
        unsafe { with_target(target, |t| ops::merge_flat_into(&imgs, &o, t)) }
    })
}

/// The flat cutout of `image` by `holdout_count` holdouts into the caller's buffer (see
/// `deepcut_flatten_into`).
///
/// # Safety
/// `image` and the holdouts are live images; otherwise as `deepcut_flatten_into`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_cutout_into(
    image: *const DeepcutImage,
    holdouts: *const *const DeepcutImage,
    holdout_count: usize,
    opts: *const DeepcutOptions,
    target: *const DeepcutFlatTarget,
) -> DeepcutStatus {
    guard(|| {
        let img = unsafe { reference(image, "image") }?;
        let hs = unsafe { self::images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { with_target(target, |t| ops::cutout_into(&img.image, &hs, &o, t)) }
    })
}

/// The general composite (see `deepcut_composite`) into the caller's buffer (see
/// `deepcut_flatten_into`).
///
/// # Safety
/// `images` and `parts` hold `count` entries; otherwise as `deepcut_flatten_into`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite_into(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    opts: *const DeepcutOptions,
    target: *const DeepcutFlatTarget,
) -> DeepcutStatus {
    guard(|| {
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let o = unsafe { options(opts) }?;
        unsafe { with_target(target, |t| ops::composite_into(&inputs, &o, t)) }
    })
}

/// The channels a flat composite of `images` (`parts` as `deepcut_composite`) has, without
/// compositing: a flat image of no pixels whose channels (`deepcut_flat_channel_name`) are
/// the composite's in order, to lay out a target with.
///
/// # Safety
/// `images` and `parts` hold `count` entries; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite_channels(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let names = ops::flat_channels(&inputs);
        unsafe { put_flat(out, names.map(FlatImage::no_pixels)) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capi::{deepcut_flat_channel_count, deepcut_flat_channel_name};
    use crate::capi::{deepcut_flat_free, deepcut_image_free, deepcut_last_error};
    use crate::{Channel, DeepImage, Options};
    use std::ffi::{CStr, CString};
    use DeepcutStatus::*;

    /// A 3 x 2 image: samples in pixels (0, 0), (2, 0) and (1, 1).
    fn image() -> DeepImage {
        DeepImage::new(
            Window::new(0, 0, 2, 1),
            &[1, 0, 2, 0, 1, 0],
            vec![
                Channel::float("Z", vec![1.0, 2.0, 3.0, 0.5]),
                Channel::float("A", vec![0.5, 0.25, 0.75, 1.0]),
                Channel::float("R", vec![0.25, 0.125, 0.5, 0.75]),
                Channel::float("G", vec![0.1, 0.2, 0.3, 0.4]),
            ],
        )
        .unwrap()
    }

    /// A target over `window` at byte strides `xs`, `ys` and byte `offsets` of the channels
    /// `names`, its pixel (x_min, y_min) at `data`.
    fn target(
        window: Window,
        data: *mut c_void,
        sample_type: DeepcutSampleType,
        (xs, ys): (isize, isize),
        names: &[*const c_char],
        offsets: Option<&[isize]>,
    ) -> DeepcutFlatTarget {
        DeepcutFlatTarget {
            window: window.into(),
            data,
            sample_type: sample_type as u32,
            x_stride: xs,
            y_stride: ys,
            channel_names: names.as_ptr(),
            channel_offsets: offsets.map_or(std::ptr::null(), |o| o.as_ptr()),
            channel_count: names.len(),
            keep_empty: 0,
        }
    }

    fn last_error() -> String {
        unsafe { CStr::from_ptr(deepcut_last_error()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn into_the_callers_memory_at_its_strides() {
        let img = image();
        let flat = crate::ops::flatten(&img, &Options::default()).unwrap();
        let h = super::super::image::DeepcutImage::boxed(img);
        let cs: Vec<CString> = ["Z", "R", "A"]
            .iter()
            .map(|n| CString::new(*n).unwrap())
            .collect();
        let names: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        let w = Window::new(-1, 0, 2, 2);
        // Rows bottom-up, pixels right to left, the channels in reverse order below each
        // pixel's place: every offset is negative, `data` the buffer's last value.
        let mut buf = vec![-1.0f32; 4 * 3 * 4];
        let last = buf.len() - 1;
        let data = unsafe { buf.as_mut_ptr().add(last) }.cast::<c_void>();
        let offsets = [0isize, -4, -8];
        let t = target(
            w,
            data,
            DeepcutSampleType::DEEPCUT_TYPE_FLOAT,
            (-16, -64),
            &names,
            Some(&offsets),
        );
        assert_eq!(
            unsafe { deepcut_flatten_into(h, std::ptr::null(), &t) },
            DEEPCUT_STATUS_OK
        );
        for y in w.y_min..=w.y_max {
            for x in w.x_min..=w.x_max {
                let at = last - ((x - w.x_min) * 4 + (y - w.y_min) * 16) as usize;
                for (k, name) in ["Z", "R", "A"].iter().enumerate() {
                    let want = flat.value(x, y, name).unwrap();
                    let want = match (flat.window().contains(x, y), *name) {
                        (false, "Z") => f32::INFINITY,
                        _ => want,
                    };
                    assert_eq!(buf[at - k].to_bits(), want.to_bits(), "({x}, {y}) {name}");
                }
                assert_eq!(buf[at - 3], -1.0, "the spare value of ({x}, {y})");
            }
        }
        // Every offset positive: the buffer begins after `data` (its value 0 unused).
        let mut buf = vec![-1.0f32; 3 * 2 * 4];
        let data = buf.as_mut_ptr().cast::<c_void>();
        let positive = [4isize, 8, 12];
        let t = target(
            flat.window(),
            data,
            DeepcutSampleType::DEEPCUT_TYPE_FLOAT,
            (16, 48),
            &names,
            Some(&positive),
        );
        assert_eq!(
            unsafe { deepcut_flatten_into(h, std::ptr::null(), &t) },
            DEEPCUT_STATUS_OK
        );
        for (p, px) in buf.chunks(4).enumerate() {
            let (x, y) = ((p % 3) as i32, (p / 3) as i32);
            let want: Vec<f32> = ["Z", "R", "A"]
                .iter()
                .map(|n| flat.value(x, y, n).unwrap())
                .collect();
            assert_eq!(px, [&[-1.0][..], &want].concat(), "({x}, {y})");
        }
        // Halves, packed (0 strides, no offsets), pixels without samples kept.
        let mut halves = vec![half::f16::from_f32(9.0); 3 * 2 * 3];
        let mut t = target(
            flat.window(),
            halves.as_mut_ptr().cast(),
            DeepcutSampleType::DEEPCUT_TYPE_HALF,
            (0, 0),
            &names,
            None,
        );
        t.keep_empty = 1;
        assert_eq!(
            unsafe { deepcut_flatten_into(h, std::ptr::null(), &t) },
            DEEPCUT_STATUS_OK
        );
        for (p, px) in halves.chunks(3).enumerate() {
            let (x, y) = ((p % 3) as i32, (p / 3) as i32);
            for (k, name) in ["Z", "R", "A"].iter().enumerate() {
                let want = match [0, 2, 4].contains(&p) {
                    true => half::f16::from_f32(flat.value(x, y, name).unwrap()),
                    false => half::f16::from_f32(9.0),
                };
                assert_eq!(px[k].to_bits(), want.to_bits(), "({x}, {y}) {name}");
            }
        }
        unsafe { deepcut_image_free(h) };
    }

    #[test]
    fn bad_targets_fail_with_a_status() {
        let h = super::super::image::DeepcutImage::boxed(image());
        let a = CString::new("A").unwrap();
        let names = [a.as_ptr()];
        let mut buf = vec![0.0f32; 16];
        let data = buf.as_mut_ptr().cast::<c_void>();
        let float = DeepcutSampleType::DEEPCUT_TYPE_FLOAT;
        let w = Window::new(0, 0, 2, 1);
        let run =
            |t: *const DeepcutFlatTarget| unsafe { deepcut_flatten_into(h, std::ptr::null(), t) };
        assert_eq!(
            run(&target(w, data, float, (0, 0), &names, None)),
            DEEPCUT_STATUS_OK
        );
        let written = buf.clone();
        let cases = [
            ("no target", None, DEEPCUT_STATUS_NULL_ARGUMENT),
            (
                "no data",
                Some(target(
                    w,
                    std::ptr::null_mut(),
                    float,
                    (4, 12),
                    &names,
                    None,
                )),
                DEEPCUT_STATUS_NULL_ARGUMENT,
            ),
            (
                "a stride of no whole value",
                Some(target(w, data, float, (6, 24), &names, None)),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
            ),
            (
                "misaligned data",
                Some(target(
                    w,
                    data.cast::<u8>().wrapping_add(2).cast(),
                    float,
                    (4, 12),
                    &names,
                    None,
                )),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
            ),
            (
                "uint values",
                Some(target(
                    w,
                    data,
                    DeepcutSampleType::DEEPCUT_TYPE_UINT,
                    (4, 12),
                    &names,
                    None,
                )),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
            ),
            (
                "pixels in one place",
                Some(target(w, data, float, (0, 4), &names, Some(&[0]))),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
            ),
            (
                "strides past the address space",
                Some(target(
                    w,
                    data,
                    float,
                    ((isize::MAX / 2) & !3, 12),
                    &names,
                    None,
                )),
                DEEPCUT_STATUS_SIZE_OVERFLOW,
            ),
            (
                "no channel",
                Some(target(w, data, float, (4, 12), &[], None)),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
            ),
        ];
        for (what, t, want) in cases {
            let got = match &t {
                Some(t) => run(t),
                None => run(std::ptr::null()),
            };
            assert_eq!(got, want, "{what}: {}", last_error());
            assert!(!last_error().is_empty(), "{what}");
        }
        // The refused calls wrote nothing.
        assert_eq!(buf, written);
        // An empty window: nothing to write, NULL data allowed.
        let none = target(
            Window::EMPTY,
            std::ptr::null_mut(),
            float,
            (0, 0),
            &names,
            None,
        );
        assert_eq!(run(&none), DEEPCUT_STATUS_OK);
        unsafe { deepcut_image_free(h) };
    }

    #[test]
    fn the_channels_of_a_composite_without_it() {
        let img = image();
        let h = super::super::image::DeepcutImage::boxed(img);
        let handles = [h.cast_const()];
        let parts = [0u32];
        let mut out = std::ptr::null_mut();
        let s =
            unsafe { deepcut_composite_channels(handles.as_ptr(), parts.as_ptr(), 1, &mut out) };
        assert_eq!(s, DEEPCUT_STATUS_OK);
        let mut n = 0;
        assert_eq!(
            unsafe { deepcut_flat_channel_count(out, &mut n) },
            DEEPCUT_STATUS_OK
        );
        let names: Vec<String> = (0..n)
            .map(|i| {
                let mut p = std::ptr::null();
                assert_eq!(
                    unsafe { deepcut_flat_channel_name(out, i, &mut p) },
                    DEEPCUT_STATUS_OK
                );
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            })
            .collect();
        let flat = crate::ops::flatten(&image(), &Options::default()).unwrap();
        assert_eq!(names, flat.channel_names());
        unsafe { deepcut_flat_free(out) };
        unsafe { deepcut_image_free(h) };
    }
}
