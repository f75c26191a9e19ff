//! Fallible allocation: every buffer sized from caller or file numbers goes through here, so a
//! huge count becomes an `OutOfMemory` error instead of an abort.

use crate::error::{Error, ErrorKind, Result};

/// A vector of `len` copies of `value`, or an error if the memory cannot be had.
pub(crate) fn filled<T: Clone>(len: usize, value: T) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        Error::new(
            ErrorKind::OutOfMemory,
            format!(
                "cannot allocate {len} elements of {} bytes",
                std::mem::size_of::<T>()
            ),
        )
    })?;
    v.resize(len, value);
    Ok(v)
}

/// An empty vector with room for `len` elements, or an error.
pub(crate) fn with_capacity<T>(len: usize) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        Error::new(
            ErrorKind::OutOfMemory,
            format!(
                "cannot reserve {len} elements of {} bytes",
                std::mem::size_of::<T>()
            ),
        )
    })?;
    Ok(v)
}
