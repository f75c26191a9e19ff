//! Error-bounded compression through the C ABI.

use super::image::DeepcutImage;
use super::reduce::reduce_with;
use super::status::DeepcutStatus;
use super::types::{DeepcutOptions, DeepcutReduction};

/// Compresses `image` to within `tolerance` (finite, > 0) of its accumulated functions read
/// under `options` (NULL: defaults): per alpha lane absolutely, per colour channel relative to
/// `max(1, max |C|)` of the pixel, at every float depth. The result is sorted and
/// non-overlapping and is to be read with the LINEAR model (volumes for ramps, points for
/// steps). `report` (may be NULL) receives the samples in and out and the verified error.
///
/// # Safety
/// `image` is a live image; `options` is NULL or valid; `out` is writable; `report` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compress(
    image: *const DeepcutImage,
    options: *const DeepcutOptions,
    tolerance: f64,
    out: *mut *mut DeepcutImage,
    report: *mut DeepcutReduction,
) -> DeepcutStatus {
    unsafe {
        reduce_with(image, options, out, report, |i, o| {
            crate::compress(i, tolerance, o)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capi::deepcut_image_free;
    use crate::{Channel, DeepImage, Window};

    fn handle() -> *mut DeepcutImage {
        let img = DeepImage::new(
            Window::new(0, 0, 0, 0),
            &[2],
            vec![
                Channel::float("Z", vec![1.0, 2.0]),
                Channel::float("ZBack", vec![1.5, 4.0]),
                Channel::float("A", vec![0.5, 0.25]),
                Channel::float("R", vec![0.3, 0.2]),
            ],
        )
        .unwrap();
        DeepcutImage::boxed(img)
    }

    #[test]
    fn bad_tolerances_are_refused_and_good_ones_report() {
        let h = handle();
        let mut out: *mut DeepcutImage = std::ptr::null_mut();
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let s =
                unsafe { deepcut_compress(h, std::ptr::null(), t, &mut out, std::ptr::null_mut()) };
            assert_eq!(s, DeepcutStatus::DEEPCUT_STATUS_INVALID_ARGUMENT, "{t}");
            assert!(out.is_null());
        }
        let mut r = DeepcutReduction::default();
        let s = unsafe { deepcut_compress(h, std::ptr::null(), 1e-3, &mut out, &mut r) };
        assert_eq!(s, DeepcutStatus::DEEPCUT_STATUS_OK);
        assert!(!out.is_null());
        assert_eq!(r.samples_in, 2);
        assert!(r.max_error <= 1e-3);
        let s =
            unsafe { deepcut_compress(h, std::ptr::null(), 1e-3, std::ptr::null_mut(), &mut r) };
        assert_eq!(s, DeepcutStatus::DEEPCUT_STATUS_NULL_ARGUMENT);
        unsafe {
            deepcut_image_free(out);
            deepcut_image_free(h);
        }
    }
}
