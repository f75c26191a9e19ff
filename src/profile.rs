//! Where a process's time goes, stage by stage: cumulative nanoseconds and bytes of every
//! file read and write, every zlib stream inflated and deflated, every chunk unpacked and
//! packed, and every composite of the file calls, counted by whichever thread did the work
//! (so a stage run on two threads for 10 ms counts 20 ms). Take a [`snapshot`] before and
//! after a call and subtract ([`Profile::since`]): what `deepcut -v` and the benchmarks print.
//! Counting costs two clock reads per chunk.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A stage of the work on files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Bytes read from files (the system's read calls).
    Read,
    /// zlib streams inflated (bytes: the inflated size).
    Inflate,
    /// Chunks unpacked after inflating: predictor, interleaving, values widened (bytes: raw).
    Unpack,
    /// The operation itself on the decoded images, and the rows of a flat output composited
    /// as they are encoded (bytes: 0).
    Composite,
    /// Chunks packed before deflating: values narrowed, predictor, splitting (bytes: raw).
    Pack,
    /// zlib streams deflated (bytes: the raw size).
    Deflate,
    /// Bytes written to files, their flushes and renames.
    Write,
}

impl Stage {
    /// Every stage, in the order the work runs.
    pub const ALL: [Stage; 7] = [
        Stage::Read,
        Stage::Inflate,
        Stage::Unpack,
        Stage::Composite,
        Stage::Pack,
        Stage::Deflate,
        Stage::Write,
    ];

    /// The stage's name in lower case.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Read => "read",
            Stage::Inflate => "inflate",
            Stage::Unpack => "unpack",
            Stage::Composite => "composite",
            Stage::Pack => "pack",
            Stage::Deflate => "deflate",
            Stage::Write => "write",
        }
    }
}

const N: usize = Stage::ALL.len();

static NANOS: [AtomicU64; N] = [const { AtomicU64::new(0) }; N];
static BYTES: [AtomicU64; N] = [const { AtomicU64::new(0) }; N];

/// The counters at one moment (or the difference of two).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Profile {
    nanos: [u64; N],
    bytes: [u64; N],
}

impl Profile {
    /// Time spent in `stage`, summed over threads.
    pub fn time(&self, stage: Stage) -> Duration {
        Duration::from_nanos(self.nanos[stage as usize])
    }

    /// Bytes `stage` handled (see each [`Stage`]).
    pub fn bytes(&self, stage: Stage) -> u64 {
        self.bytes[stage as usize]
    }

    /// What happened between `earlier` and this snapshot.
    pub fn since(&self, earlier: &Profile) -> Profile {
        let mut d = Profile::default();
        for k in 0..N {
            d.nanos[k] = self.nanos[k].saturating_sub(earlier.nanos[k]);
            d.bytes[k] = self.bytes[k].saturating_sub(earlier.bytes[k]);
        }
        d
    }
}

/// The counters now.
pub fn snapshot() -> Profile {
    let mut p = Profile::default();
    for k in 0..N {
        p.nanos[k] = NANOS[k].load(Ordering::Relaxed);
        p.bytes[k] = BYTES[k].load(Ordering::Relaxed);
    }
    p
}

/// Runs `f`, counting its time and `bytes` to `stage`.
#[inline]
pub(crate) fn timed<T>(stage: Stage, bytes: usize, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    add(stage, t.elapsed(), bytes);
    r
}

/// Counts `elapsed` and `bytes` to `stage`.
#[inline]
pub(crate) fn add(stage: Stage, elapsed: Duration, bytes: usize) {
    let k = stage as usize;
    NANOS[k].fetch_add(elapsed.as_nanos() as u64, Ordering::Relaxed);
    BYTES[k].fetch_add(bytes as u64, Ordering::Relaxed);
}
