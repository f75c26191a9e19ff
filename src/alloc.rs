//! Fallible allocation: every buffer sized from caller or file numbers goes through here, so a
//! huge count becomes an `OutOfMemory` error instead of an abort.

use crate::error::{Error, ErrorKind, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// Default bound on one buffer: 8 GiB. Files and callers cannot make deepcut ask for more.
pub const DEFAULT_MEMORY_LIMIT: u64 = 8 << 30;

static LIMIT: AtomicU64 = AtomicU64::new(DEFAULT_MEMORY_LIMIT);

/// Sets the largest single buffer (in bytes) deepcut will allocate; returns the previous limit.
pub fn set_memory_limit(bytes: u64) -> u64 {
    LIMIT.swap(bytes, Ordering::Relaxed)
}

/// The largest single buffer (in bytes) deepcut will allocate.
pub fn memory_limit() -> u64 {
    LIMIT.load(Ordering::Relaxed)
}

fn check<T>(len: usize) -> Result<()> {
    let bytes = (len as u128) * (std::mem::size_of::<T>() as u128);
    let limit = memory_limit();
    if bytes > u128::from(limit) {
        return Err(Error::new(
            ErrorKind::OutOfMemory,
            format!("a buffer of {bytes} bytes exceeds the memory limit of {limit} bytes"),
        ));
    }
    Ok(())
}

/// An empty vector with room for `len` elements, or an error if the memory cannot be had.
pub(crate) fn with_capacity<T>(len: usize) -> Result<Vec<T>> {
    check::<T>(len)?;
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
    Ok(v)
}

/// A vector of `len` copies of `value`, or an error if the memory cannot be had.
pub(crate) fn filled<T: Clone>(len: usize, value: T) -> Result<Vec<T>> {
    let mut v = with_capacity(len)?;
    v.resize(len, value);
    Ok(v)
}
