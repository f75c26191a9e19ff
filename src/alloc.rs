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

/// What one more thread may take of the address space: glibc reserves a thread's malloc arena
/// (64 MiB) and its stack (2 MiB) up front, and both count under `ulimit -v`.
const THREAD_ADDRESS_SPACE: u64 = 66 << 20;

/// The memory this process may still take, as far as the system tells: the least of the
/// address space left under its limit (`ulimit -v`: the soft `RLIMIT_AS` less the process'
/// `VmSize`, less what one more thread reserves), the memory left to its cgroup
/// (`memory.max` less `memory.current`) and the machine's `MemAvailable`. `None` where none of
/// them is known (not Linux) or none is set.
pub fn memory_available() -> Option<u64> {
    memory_available_to(1)
}

/// [`memory_available`] to a task that may start `threads` more threads.
pub(crate) fn memory_available_to(threads: usize) -> Option<u64> {
    let mut least: Option<u64> = None;
    let mut bound = |v: Option<u64>| {
        if let Some(v) = v {
            least = Some(least.map_or(v, |l| l.min(v)));
        }
    };
    let reserve = THREAD_ADDRESS_SPACE.saturating_mul(threads as u64);
    bound(address_space_left().map(|a| a.saturating_sub(reserve)));
    bound(cgroup_left());
    bound(meminfo_available());
    least
}

/// A field of `/proc/self/status` or `/proc/meminfo` in bytes (`Name:   123 kB`).
#[cfg(target_os = "linux")]
fn kib_field(file: &str, name: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: u64 = line[name.len()..].split_whitespace().next()?.parse().ok()?;
    kib.checked_mul(1024)
}

#[cfg(target_os = "linux")]
fn address_space_left() -> Option<u64> {
    // The soft limit, from "Max address space   LIMIT   HARD   bytes" ("unlimited": none).
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    let used = kib_field("/proc/self/status", "VmSize:")?;
    Some(soft.saturating_sub(used))
}

#[cfg(target_os = "linux")]
fn cgroup_left() -> Option<u64> {
    // cgroup v2: "0::/the/path" in /proc/self/cgroup.
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = own.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = std::path::Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?; // "max": no limit
    let current: u64 = read("memory.current")?.trim().parse().ok()?;
    Some(max.saturating_sub(current))
}

#[cfg(target_os = "linux")]
fn meminfo_available() -> Option<u64> {
    kib_field("/proc/meminfo", "MemAvailable:")
}

#[cfg(not(target_os = "linux"))]
fn address_space_left() -> Option<u64> {
    None
}

#[cfg(not(target_os = "linux"))]
fn cgroup_left() -> Option<u64> {
    None
}

#[cfg(not(target_os = "linux"))]
fn meminfo_available() -> Option<u64> {
    None
}
