//! Status codes, the thread-local last-error message, and the guard every exported function
//! runs its body in: errors become a status plus a message, panics become
//! `DEEPCUT_STATUS_PANIC` and never unwind into the caller.

use crate::error::{Error, ErrorKind};
use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a call did. 0 is success; the values are fixed forever.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeepcutStatus {
    /// Success; out-parameters were written.
    DEEPCUT_STATUS_OK = 0,
    /// A required pointer argument was NULL.
    DEEPCUT_STATUS_NULL_ARGUMENT = 1,
    /// Arguments do not fit together (sizes, strides, names, enum values).
    DEEPCUT_STATUS_INVALID_ARGUMENT = 2,
    /// Sample values break the value policy (NaN, alpha outside [0, 1], Z > ZBack).
    DEEPCUT_STATUS_INVALID_VALUE = 3,
    /// A size or byte offset computed from the arguments overflows.
    DEEPCUT_STATUS_SIZE_OVERFLOW = 4,
    /// Memory could not be had, or would exceed the memory limit.
    DEEPCUT_STATUS_OUT_OF_MEMORY = 5,
    /// The request is valid but not supported by this version.
    DEEPCUT_STATUS_UNSUPPORTED = 6,
    /// A file could not be read or written.
    DEEPCUT_STATUS_IO = 7,
    /// A file is not a valid deep OpenEXR file.
    DEEPCUT_STATUS_FORMAT = 8,
    /// deepcut hit an internal error (a bug); the call had no effect.
    DEEPCUT_STATUS_PANIC = 9,
    /// The caller's progress callback asked to stop; nothing was written.
    DEEPCUT_STATUS_CANCELLED = 10,
}

use DeepcutStatus::*;

/// Each status's C name and the list of them, from one list of the variants: `name` matches
/// every listed variant and nothing else, so a status left out of the list does not compile,
/// and each name is its variant's identifier, so the names cannot drift from the header.
macro_rules! status_names {
    ($($status:ident),* $(,)?) => {
        impl DeepcutStatus {
            /// Every status, each once.
            const ALL: &'static [DeepcutStatus] = &[$(DeepcutStatus::$status),*];

            /// The status's C name, such as `DEEPCUT_STATUS_OK`.
            fn name(self) -> &'static CStr {
                match self {
                    $(DeepcutStatus::$status => const { c_str(concat!(stringify!($status), "\0")) },)*
                }
            }
        }
    };
}

/// `text`, which ends in its only NUL, as a C string.
const fn c_str(text: &'static str) -> &'static CStr {
    match CStr::from_bytes_with_nul(text.as_bytes()) {
        Ok(s) => s,
        Err(_) => panic!("a status name holds one NUL, at its end"),
    }
}

status_names!(
    DEEPCUT_STATUS_OK,
    DEEPCUT_STATUS_NULL_ARGUMENT,
    DEEPCUT_STATUS_INVALID_ARGUMENT,
    DEEPCUT_STATUS_INVALID_VALUE,
    DEEPCUT_STATUS_SIZE_OVERFLOW,
    DEEPCUT_STATUS_OUT_OF_MEMORY,
    DEEPCUT_STATUS_UNSUPPORTED,
    DEEPCUT_STATUS_IO,
    DEEPCUT_STATUS_FORMAT,
    DEEPCUT_STATUS_PANIC,
    DEEPCUT_STATUS_CANCELLED,
);

impl From<ErrorKind> for DeepcutStatus {
    fn from(kind: ErrorKind) -> Self {
        match kind {
            ErrorKind::InvalidArgument => DEEPCUT_STATUS_INVALID_ARGUMENT,
            ErrorKind::InvalidValue => DEEPCUT_STATUS_INVALID_VALUE,
            ErrorKind::SizeOverflow => DEEPCUT_STATUS_SIZE_OVERFLOW,
            ErrorKind::OutOfMemory => DEEPCUT_STATUS_OUT_OF_MEMORY,
            ErrorKind::Unsupported => DEEPCUT_STATUS_UNSUPPORTED,
            ErrorKind::Io => DEEPCUT_STATUS_IO,
            ErrorKind::Format => DEEPCUT_STATUS_FORMAT,
            ErrorKind::Cancelled => DEEPCUT_STATUS_CANCELLED,
        }
    }
}

/// An error at the C boundary: the library's error or a NULL argument.
pub(crate) enum CError {
    Lib(Error),
    Null(&'static str),
}

impl From<Error> for CError {
    fn from(e: Error) -> Self {
        CError::Lib(e)
    }
}

pub(crate) type CResult<T> = std::result::Result<T, CError>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Clears the upper halves of the calling thread's vector registers where the CPU has them
/// (`VZEROUPPER`), at every call. A host's wide-vector code can leave them in use
/// (OpenImageIO 3.2's file reading does); the worker threads a call starts inherit that state
/// from the caller, and this library's 128-bit code then ran at about half speed in them for
/// their whole life (measured on AVX-512 hardware: a Balls flatten 0.85 ms instead of
/// 0.47 ms). Cleared here, the workers start clean.
#[inline]
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present, checked above. VZEROUPPER changes only the upper halves of
        // the vector registers, which no caller keeps across a call (System V and Windows
        // x64 calling conventions), and the compiler knows the intrinsic's effect.
        unsafe { std::arch::x86_64::_mm256_zeroupper() }
    }
}

/// Runs `body`, turning its error or panic into a status and the thread's last-error message.
pub(crate) fn guard(body: impl FnOnce() -> CResult<()>) -> DeepcutStatus {
    clear_upper_vector_state();
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            set_last_error("");
            DEEPCUT_STATUS_OK
        }
        Ok(Err(CError::Lib(e))) => {
            set_last_error(e.message());
            e.kind().into()
        }
        Ok(Err(CError::Null(what))) => {
            set_last_error(&format!("{what} is NULL"));
            DEEPCUT_STATUS_NULL_ARGUMENT
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            set_last_error(&format!("internal error (please report): {what}"));
            DEEPCUT_STATUS_PANIC
        }
    }
}

/// The message of this thread's latest failed call, or "" after a successful one. The pointer
/// stays valid until the next deepcut call on the same thread.
#[no_mangle]
pub extern "C" fn deepcut_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// A static name for a status, such as "DEEPCUT_STATUS_OK"; "unknown status" for other values.
#[no_mangle]
pub extern "C" fn deepcut_status_name(status: u32) -> *const c_char {
    DeepcutStatus::ALL
        .iter()
        .find(|s| **s as u32 == status)
        .map_or(c"unknown status", |s| s.name())
        .as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name_of(status: u32) -> &'static str {
        let p = deepcut_status_name(status);
        unsafe { CStr::from_ptr(p) }.to_str().unwrap()
    }

    #[test]
    fn every_status_is_named_as_in_the_header() {
        let mut values: Vec<u32> = DeepcutStatus::ALL.iter().map(|s| *s as u32).collect();
        values.sort_unstable();
        values.dedup();
        assert_eq!(
            values.len(),
            DeepcutStatus::ALL.len(),
            "a status listed twice"
        );
        for &s in DeepcutStatus::ALL {
            assert_eq!(name_of(s as u32), format!("{s:?}"));
        }
        assert_eq!(name_of(DEEPCUT_STATUS_PANIC as u32), "DEEPCUT_STATUS_PANIC");
        for unknown in [11, 1000, u32::MAX] {
            assert_eq!(name_of(unknown), "unknown status");
        }
    }
}
