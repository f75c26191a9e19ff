//! The one module that names rayon: row-parallel loops on a pool of the caller's size.
//! Work is split by rows and every pixel is computed alone, so results do not depend on the
//! thread count. One thread, or one piece of work, is the calling thread itself: no pool is
//! started (nor rayon's global one woken) for it.

use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// The most workers one pool gets: four per core, at least 16. A caller asking for more
/// (a hostile `u32::MAX`) gets this many; results do not depend on the count, and the pools
/// kept for reuse hold at most 1 + 2 + ... + this many threads.
pub(crate) fn max_threads() -> usize {
    static MAX: OnceLock<usize> = OnceLock::new();
    *MAX.get_or_init(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        cores.saturating_mul(4).max(16)
    })
}

/// The workers a pool of `threads` has (0: one per core; at most [`max_threads`]).
pub(crate) fn workers(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n.min(max_threads()),
    }
}

/// Runs `f` on a pool of `threads` workers (0: rayon's global pool, one per core; more than
/// [`max_threads`]: that many); where no pool's threads can start, on this thread alone.
pub(crate) fn install<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    if threads == 0 {
        return if in_a_pool() || global_usable() {
            f()
        } else {
            alone(f)
        };
    }
    let threads = workers(threads);
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pool = {
        let mut pools = POOLS
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        match pools.get(&threads) {
            Some(p) => Some(p.clone()),
            None => match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
                Ok(p) => {
                    let p = Arc::new(p);
                    pools.insert(threads, p.clone());
                    Some(p)
                }
                Err(_) => None,
            },
        }
    };
    match pool {
        Some(p) => p.install(f),
        // A pool that cannot be built (no threads left) still gives the right answer.
        None => alone(f),
    }
}

/// Whether this thread is a worker of a rayon pool, where parallel loops run on that pool.
fn in_a_pool() -> bool {
    rayon::current_thread_index().is_some()
}

/// Whether rayon's global pool can run work: made on first need, as rayon would make it, or
/// made before (by a host); not where its threads could not start, since rayon would then
/// panic at the first parallel loop outside a pool.
fn global_usable() -> bool {
    static USABLE: OnceLock<bool> = OnceLock::new();
    *USABLE.get_or_init(|| match rayon::ThreadPoolBuilder::new().build_global() {
        Ok(()) => true,
        // Already made: no cause. A thread that could not start: its I/O error.
        Err(e) => std::error::Error::source(&e).is_none(),
    })
}

/// Runs `f` where no thread can be started: on a pool whose one worker is this thread (it
/// starts none), so that `f`'s parallel loops run here, in order, instead of asking rayon's
/// global pool for threads it cannot have.
fn alone<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    thread_local! {
        static ALONE: Option<rayon::ThreadPool> = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .use_current_thread()
            .build()
            .ok();
    }
    ALONE.with(|pool| match pool {
        Some(p) => p.install(f),
        // This thread is a worker of a pool already: its loops run there.
        None => f(),
    })
}

/// Whether `pieces` pieces of work on `threads` run on the calling thread: with one thread,
/// and where there is one piece or none (nothing to share, and no pool to start for it).
fn here(threads: usize, pieces: usize) -> bool {
    threads == 1 || pieces <= 1
}

/// The first index in `0..len` that `scan` finds, with `scan(range)` searching one range of
/// `0..len` serially (a tight loop) and the ranges searched in parallel on every core: the
/// same index whatever the threads.
pub(crate) fn first_index(
    len: usize,
    scan: impl Fn(std::ops::Range<usize>) -> Option<usize> + Sync + Send,
) -> Option<usize> {
    const CHUNK: usize = 1 << 15;
    // One range is one thread's work: no pool is asked for (nor the global one started).
    if len <= CHUNK {
        return scan(0..len);
    }
    // On the pool this thread works in, else rayon's global one, else this thread alone.
    install(0, || {
        (0..len.div_ceil(CHUNK))
            .into_par_iter()
            .find_map_first(|k| scan(k * CHUNK..((k + 1) * CHUNK).min(len)))
    })
}

/// A vector of `len` copies of `value` filled on the pool of `threads`, each worker writing
/// (and so first touching) its own part: a large buffer's fresh pages are faulted in in
/// parallel, where a serial fill pays for every one on one thread. An error if the memory
/// cannot be had (see [`crate::alloc::filled`]).
pub(crate) fn filled<T: Clone + Send + Sync>(
    threads: usize,
    len: usize,
    value: T,
) -> crate::error::Result<Vec<T>> {
    if threads == 1 {
        return crate::alloc::filled(len, value);
    }
    let mut v = crate::alloc::with_capacity(len)?;
    install(threads, || v.par_extend(rayon::iter::repeat_n(value, len)));
    Ok(v)
}

/// Calls `f(scratch, row, chunk)` for every `row_len`-sized chunk of `out`, in parallel.
pub(crate) fn for_each_row<T, S, I, F>(threads: usize, out: &mut [T], row_len: usize, init: I, f: F)
where
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize, &mut [T]) + Sync + Send,
{
    if row_len == 0 {
        return;
    }
    if here(threads, out.len().div_ceil(row_len)) {
        let mut s = init();
        for (row, chunk) in out.chunks_mut(row_len).enumerate() {
            f(&mut s, row, chunk);
        }
        return;
    }
    install(threads, || {
        out.par_chunks_mut(row_len)
            .enumerate()
            .for_each_init(&init, |s, (row, chunk)| f(s, row, chunk))
    })
}

/// [`for_each_row`] over two outputs at once: `f(scratch, row, chunk, chunk2)` with the
/// `row_len2`-sized chunk of `out2` for the same row (empty chunks when `row_len2` is 0).
pub(crate) fn for_each_row2<T, U, S, I, F>(
    threads: usize,
    out: &mut [T],
    row_len: usize,
    out2: &mut [U],
    row_len2: usize,
    init: I,
    f: F,
) where
    T: Send,
    U: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize, &mut [T], &mut [U]) + Sync + Send,
{
    if row_len2 == 0 {
        return for_each_row(threads, out, row_len, init, |s, row, chunk| {
            f(s, row, chunk, &mut [])
        });
    }
    if row_len == 0 {
        return;
    }
    if here(threads, out.len().div_ceil(row_len)) {
        let mut s = init();
        let rows = out.chunks_mut(row_len).zip(out2.chunks_mut(row_len2));
        for (row, (chunk, chunk2)) in rows.enumerate() {
            f(&mut s, row, chunk, chunk2);
        }
        return;
    }
    install(threads, || {
        out.par_chunks_mut(row_len)
            .zip(out2.par_chunks_mut(row_len2))
            .enumerate()
            .for_each_init(&init, |s, (row, (chunk, chunk2))| f(s, row, chunk, chunk2))
    })
}

/// Calls `f(scratch, item)` for every item, in parallel.
pub(crate) fn for_each<T, S, I, F>(threads: usize, items: Vec<T>, init: I, f: F)
where
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, T) + Sync + Send,
{
    if here(threads, items.len()) {
        let mut s = init();
        return items.into_iter().for_each(|item| f(&mut s, item));
    }
    install(threads, || items.into_par_iter().for_each_init(&init, f))
}

/// Maps every item through `f(scratch, item)` in parallel, keeping the items' order; on
/// failure returns the error of the first failing item in that order, whatever the threads.
pub(crate) fn try_map<T, S, R, E, I, F>(
    threads: usize,
    items: Vec<T>,
    init: I,
    f: F,
) -> std::result::Result<Vec<R>, E>
where
    T: Send,
    R: Send,
    E: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, T) -> std::result::Result<R, E> + Sync + Send,
{
    if here(threads, items.len()) {
        let mut s = init();
        return items.into_iter().map(|item| f(&mut s, item)).collect();
    }
    let results: Vec<std::result::Result<R, E>> = install(threads, || {
        items.into_par_iter().map_init(&init, &f).collect()
    });
    results.into_iter().collect()
}

/// Runs the jobs at once on the pool of `threads` workers (see [`install`]), their own
/// parallel loops sharing its workers: no thread is started per call, and no more threads run
/// than the caller asked for. With `threads` 0 each job gets a scoped thread of its own (or
/// this one when the system starts no more); with one thread, or where no pool can be built,
/// one after the other on this one. The same results in the same order every way.
pub(crate) fn spread<T: Send, F: FnOnce() -> T + Send>(threads: usize, jobs: Vec<F>) -> Vec<T> {
    match threads {
        1 => return jobs.into_iter().map(|job| job()).collect(),
        // Threads of their own rather than rayon's global pool.
        0 => return spread_on_threads(jobs),
        _ => {}
    }
    let pooled = install(threads, || match rayon::current_thread_index() {
        Some(_) => Ok(jobs.into_par_iter().map(|job| job()).collect()),
        _ => Err(jobs),
    });
    pooled.unwrap_or_else(spread_on_threads)
}

/// [`spread`] without a pool: a scoped thread per job, or this one when none starts.
fn spread_on_threads<T: Send, F: FnOnce() -> T + Send>(jobs: Vec<F>) -> Vec<T> {
    let slots: Vec<Mutex<Option<F>>> = jobs.into_iter().map(|j| Mutex::new(Some(j))).collect();
    fn take<F>(slot: &Mutex<Option<F>>) -> Option<F> {
        slot.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = slots
            .iter()
            .map(|slot| {
                std::thread::Builder::new()
                    .spawn_scoped(s, move || take(slot).map(|job| job()))
                    .ok()
            })
            .collect();
        slots
            .iter()
            .zip(handles)
            .map(|(slot, handle)| {
                let ran = handle.and_then(|h| {
                    h.join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
                });
                // A job no thread took runs here.
                ran.unwrap_or_else(|| take(slot).expect("every job runs once")())
            })
            .collect()
    })
}

/// Runs `a` and `b` at once on the pool of `threads` workers, as [`spread`] runs its jobs;
/// with `threads` 0, on a thread started for `b` when one starts; else (one thread, or no pool
/// to be had) one after the other.
pub(crate) fn both<A: Send, B: Send>(
    threads: usize,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    match threads {
        1 => return (a(), b()),
        0 => return both_on_threads(a, b),
        _ => {}
    }
    let pooled = install(threads, || match rayon::current_thread_index() {
        Some(_) => Ok(rayon::join(a, b)),
        _ => Err((a, b)),
    });
    pooled.unwrap_or_else(|(a, b)| both_on_threads(a, b))
}

/// [`both`] without a pool.
fn both_on_threads<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    let slot = Mutex::new(Some(b));
    let take = || slot.lock().unwrap_or_else(|e| e.into_inner()).take();
    std::thread::scope(|s| {
        let other = std::thread::Builder::new()
            .spawn_scoped(s, || take().map(|b| b()))
            .ok();
        let first = a();
        let second = other
            .and_then(|h| {
                h.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .unwrap_or_else(|| take().expect("b runs once")());
        (first, second)
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_huge_thread_count_gets_a_bounded_pool() {
        let cap = super::max_threads();
        assert!(cap >= 16);
        assert_eq!(super::install(usize::MAX, rayon::current_num_threads), cap);
        assert_eq!(super::install(3, rayon::current_num_threads), 3);
    }

    #[test]
    fn alone_runs_parallel_loops_on_this_thread_in_order() {
        // Where no thread can start: the loops of `f` run here, with the same results.
        // `first_index` (through `install(0, ..)`) stays on the same one-worker pool.
        std::thread::spawn(|| {
            let here = std::thread::current().id();
            let (sum, elsewhere, found) = super::alone(|| {
                use rayon::prelude::*;
                let sum: u64 = (0..100_000u64).into_par_iter().sum();
                let elsewhere = (0..64)
                    .into_par_iter()
                    .filter(|_| std::thread::current().id() != here)
                    .count();
                let found = super::first_index(1 << 20, |r| {
                    assert_eq!(std::thread::current().id(), here);
                    r.clone().find(|&i| i == 777_777)
                });
                (sum, elsewhere, found)
            });
            assert_eq!((sum, elsewhere, found), (4_999_950_000, 0, Some(777_777)));
        })
        .join()
        .unwrap();
    }

    #[test]
    fn spread_jobs_give_their_results_in_order_each_run_once() {
        // 0: scoped threads (no pool of the caller's); 1: this thread; 2: a pool.
        for threads in [0, 1, 2] {
            let runs = std::sync::atomic::AtomicUsize::new(0);
            let jobs: Vec<_> = (0..9)
                .map(|k| {
                    let runs = &runs;
                    move || {
                        runs.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        k * k
                    }
                })
                .collect();
            let got = super::spread(threads, jobs);
            assert_eq!(got, (0..9).map(|k| k * k).collect::<Vec<_>>());
            assert_eq!(runs.into_inner(), 9);
            assert_eq!(super::both(threads, || 1, || "two"), (1, "two"));
        }
    }

    #[test]
    fn a_parallel_fill_is_the_value_everywhere() {
        for threads in [0, 1, 2] {
            let v = super::filled(threads, 100_003, 7u32).unwrap();
            assert_eq!(v.len(), 100_003);
            assert!(v.iter().all(|&x| x == 7));
        }
        assert!(super::filled(2, usize::MAX / 2, 0u64).is_err());
    }

    #[test]
    fn one_thread_is_the_calling_thread() {
        // Outside any pool, every helper given one thread runs its work here: no worker of a
        // pool (rayon's global one included) ever sees it.
        let here = std::thread::current().id();
        let on_this =
            || rayon::current_thread_index().is_none() && std::thread::current().id() == here;
        let mut rows = vec![0u8; 64];
        super::for_each_row(1, &mut rows, 8, || (), |_, _, _| assert!(on_this()));
        let mut other = vec![0u8; 16];
        super::for_each_row2(
            1,
            &mut rows,
            8,
            &mut other,
            2,
            || (),
            |_, _, _, _| assert!(on_this()),
        );
        super::for_each(1, vec![1, 2, 3], || (), |_, _| assert!(on_this()));
        let mapped: Result<Vec<bool>, ()> =
            super::try_map(1, vec![1, 2], || (), |_, _| Ok(on_this()));
        assert_eq!(mapped, Ok(vec![true, true]));
        assert_eq!(super::spread(1, vec![on_this, on_this]), vec![true, true]);
        assert_eq!(super::both(1, on_this, on_this), (true, true));
        assert_eq!(
            super::first_index(100, |r| r.clone().find(|_| on_this())),
            Some(0)
        );
        // One piece of work (or none) is done here whatever the threads asked for.
        for threads in [0, 2] {
            super::for_each_row(threads, &mut rows, 64, || (), |_, _, _| assert!(on_this()));
            super::for_each_row(threads, &mut [0u8; 0], 8, || (), |_, _, _| unreachable!());
            let (one, two) = rows.split_at_mut(8);
            super::for_each_row2(
                threads,
                one,
                8,
                two,
                56,
                || (),
                |_, _, _, _| assert!(on_this()),
            );
            super::for_each(threads, vec![1], || (), |_, _| assert!(on_this()));
            let mapped: Result<Vec<bool>, ()> =
                super::try_map(threads, vec![1], || (), |_, _| Ok(on_this()));
            assert_eq!(mapped, Ok(vec![true]));
        }
    }
}
