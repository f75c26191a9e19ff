//! Hostile callers of the C ABI: images made by `deepcut_image_new` from arbitrary
//! descriptors (windows, counts, strides negative, zero, overlapping or huge, layouts, types,
//! channel names duplicated, empty or not UTF-8, value policies), then every operation with
//! arbitrary options and arguments. Every buffer a descriptor names lies inside memory this
//! target owns (descriptors that would reach outside it are not passed), so any read or write
//! out of bounds is the library's. Every call must return a status: a panic caught at the
//! boundary (`DEEPCUT_STATUS_PANIC`), a crash, a sanitizer report, a hang or growth past the
//! memory limit is a failure.
//!
//! Calling the C ABI from Rust takes `unsafe`: this file is a C caller written in Rust.
#![no_main]

use deepcut::capi::*;
use libfuzzer_sys::arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Once;

/// The caller's memory: counts, pointer tables and sample data, read by `deepcut_image_new`.
// [0, TABLES): count tables
const TABLES: usize = 1024; // [1024, 4096): per-pixel pointer tables, 384 bytes per channel
const DATA: usize = 4096; // [4096, ARENA): sample data, shared by every channel
const ARENA: usize = 16384;
const MAX_CHANNELS: usize = 7;

static LIMIT: Once = Once::new();

fn last_error() -> String {
    unsafe { CStr::from_ptr(deepcut_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// A status, never a caught panic; a failure always explains itself.
fn check(s: DeepcutStatus, what: &str) -> bool {
    assert!(
        s != DeepcutStatus::DEEPCUT_STATUS_PANIC,
        "{what} panicked: {}",
        last_error()
    );
    if s != DeepcutStatus::DEEPCUT_STATUS_OK {
        assert!(!last_error().is_empty(), "{what} failed without a message");
    }
    s == DeepcutStatus::DEEPCUT_STATUS_OK
}

/// Whether `len` bytes at `at` (relative to a region of `size` bytes) lie inside it.
fn inside(at: i64, len: i64, size: usize) -> bool {
    at >= 0 && at.checked_add(len).is_some_and(|e| e <= size as i64)
}

fn pick<T: Copy>(u: &mut Unstructured, from: &[T]) -> T {
    from[u.choose_index(from.len()).unwrap_or(0)]
}

fn stride(u: &mut Unstructured) -> isize {
    match u.int_in_range(0..=7u8).unwrap_or(0) {
        0 => 0,
        1 => 4,
        2 => -4,
        3 => 2,
        4 => 8,
        5 => 12,
        6 => isize::MAX / 2,
        _ => u.int_in_range(-64..=64i16).unwrap_or(0) as isize,
    }
}

fn name(u: &mut Unstructured) -> CString {
    const NAMES: &[&[u8]] = &[
        b"R",
        b"G",
        b"B",
        b"A",
        b"Z",
        b"ZBack",
        b"AR",
        b"AG",
        b"AB",
        b"id",
        b"",
        b"\xff\xfe",
    ];
    let raw: Vec<u8> = if u.ratio(1, 6).unwrap_or(false) {
        let n = u.int_in_range(0..=5usize).unwrap_or(0);
        u.bytes(n).unwrap_or(&[]).to_vec()
    } else {
        pick(u, NAMES).to_vec()
    };
    CString::new(raw.into_iter().filter(|&b| b != 0).collect::<Vec<u8>>()).unwrap()
}

fn options(u: &mut Unstructured) -> DeepcutOptions {
    let mut o = DeepcutOptions {
        model: 0,
        coincidence: 0,
        depth: 0,
        threads: 0,
        tolerance: 0.0,
        subpixel: 0,
        subpixel_filter: 0,
    };
    unsafe { deepcut_options_default(&mut o) };
    if u.ratio(1, 3).unwrap_or(false) {
        o.model = pick(u, &[0, 1, 2, u32::MAX]);
        o.coincidence = pick(u, &[0, 1, 2, 3, 4]);
        o.depth = pick(u, &[0, 1, 2, 9]);
        o.threads = pick(u, &[0, 1, 2, 3, 64, u32::MAX]);
        o.tolerance = pick(u, &[0.0, 1e-4, 0.5, -1.0, f64::NAN, f64::INFINITY, 1e-300]);
        o.subpixel = pick(u, &[0, 1, 2, u32::MAX]);
        o.subpixel_filter = pick(u, &[0, 1, 2, 3, 4, 5, 6, u32::MAX]);
    } else {
        o.threads = 1;
    }
    o
}

fn float(u: &mut Unstructured) -> f64 {
    pick(
        u,
        &[
            0.0,
            0.5,
            1.0,
            -0.0,
            -1.0,
            2.0,
            1e-7,
            f64::NAN,
            f64::INFINITY,
            1e30,
        ],
    )
}

/// An image from an arbitrary descriptor over `arena`, or `None` when it is refused (or
/// would name memory outside the arena and is not passed).
fn image(u: &mut Unstructured, arena: &mut [u8]) -> Option<*mut DeepcutImage> {
    let base = arena.as_mut_ptr();
    let w = u.int_in_range(0..=6i64).ok()?;
    let h = u.int_in_range(0..=6i64).ok()?;
    let x_min = pick(u, &[0, -3, 7, i32::MAX - 2, i32::MIN]);
    let y_min = pick(u, &[0, -1, 100, i32::MIN + 1]);
    let mut window = DeepcutWindow {
        x_min,
        y_min,
        x_max: (x_min as i64 + w - 1) as i32,
        y_max: (y_min as i64 + h - 1) as i32,
    };
    if u.ratio(1, 8).ok()? {
        std::mem::swap(&mut window.x_min, &mut window.x_max);
    }
    // The window as the library reads it: only a small positive one names memory.
    let (ww, wh) = (
        window.x_max as i64 - window.x_min as i64 + 1,
        window.y_max as i64 - window.y_min as i64 + 1,
    );
    let pixels = if ww > 0 && wh > 0 { ww * wh } else { 0 };
    if pixels > 64 {
        return None;
    }
    // Counts: small, sometimes huge, at arbitrary strides inside the count region.
    let count_at = u.int_in_range(0..=512i64).ok()?;
    let (cx, cy) = (stride(u), stride(u));
    let (ex, ey) = (
        if cx == 0 { 4 } else { cx as i64 },
        if cy == 0 {
            ww.max(0).checked_mul(if cx == 0 { 4 } else { cx as i64 })?
        } else {
            cy as i64
        },
    );
    let mut counts = Vec::new();
    for y in 0..wh.max(0) {
        for x in 0..ww.max(0) {
            let at = count_at
                .checked_add(x.checked_mul(ex)?)?
                .checked_add(y.checked_mul(ey)?)?;
            if !inside(at, 4, TABLES) {
                return None;
            }
            let c: u32 = if u.ratio(1, 40).ok()? {
                pick(u, &[u32::MAX, 1 << 28, 70_000])
            } else {
                u.int_in_range(0..=4u32).ok()?
            };
            arena[at as usize..at as usize + 4].copy_from_slice(&c.to_le_bytes());
            counts.push(c as i64);
        }
    }
    // Overlapping count entries: the value read is the last one written.
    let mut read = Vec::new();
    for y in 0..wh.max(0) {
        for x in 0..ww.max(0) {
            let at = (count_at + x * ex + y * ey) as usize;
            read.push(u32::from_le_bytes(arena[at..at + 4].try_into().unwrap()) as i64);
        }
    }
    let counts = read;
    let total: i64 = counts.iter().sum();
    let n = u.int_in_range(0..=MAX_CHANNELS).ok()?;
    let mut names = Vec::new();
    let mut channels = Vec::new();
    for i in 0..n {
        let nm = name(u);
        let ty = pick(u, &[0u32, 1, 2, 2, 2, 7]);
        let layout = pick(u, &[0u32, 0, 1, 3]);
        let size: i64 = if ty == 1 { 2 } else { 4 };
        let st = stride(u);
        let es = if st == 0 { size } else { st as i64 };
        let mut c = DeepcutChannel {
            name: null(),
            sample_type: ty,
            layout,
            data: null(),
            sample_stride: st,
            pixel_pointers: null(),
            pointer_x_stride: 0,
            pointer_y_stride: 0,
        };
        // Every sample address lies in the data region, or the image is not attempted.
        let span = |first: i64, k: i64| -> Option<()> {
            if k == 0 {
                return Some(());
            }
            let last = first.checked_add((k - 1).checked_mul(es)?)?;
            (inside(first.min(last), size, ARENA)
                && inside(first.max(last), size, ARENA)
                && first.min(last) >= DATA as i64)
                .then_some(())
        };
        match layout {
            1 => {
                let table = (TABLES + i * 384) as i64 + u.int_in_range(0..=64i64).ok()?;
                let (px, py) = (stride(u), stride(u));
                let ex = if px == 0 { 8 } else { px as i64 };
                let ey = if py == 0 {
                    ww.max(0).checked_mul(ex)?
                } else {
                    py as i64
                };
                c.pointer_x_stride = px;
                c.pointer_y_stride = py;
                c.pixel_pointers = unsafe { base.add(table as usize) }.cast();
                let mut k = 0;
                let mut used = Vec::new();
                for y in 0..wh.max(0) {
                    for x in 0..ww.max(0) {
                        let count = counts[k];
                        k += 1;
                        let at = table
                            .checked_add(x.checked_mul(ex)?)?
                            .checked_add(y.checked_mul(ey)?)?;
                        if !inside(at, 8, ARENA)
                            || at < (TABLES + i * 384) as i64
                            || at + 8 > (TABLES + (i + 1) * 384) as i64
                        {
                            if count > 0 {
                                return None;
                            }
                            continue;
                        }
                        let ptr: usize = if count > 0 && u.ratio(1, 30).ok()? {
                            0
                        } else {
                            let first = u.int_in_range(DATA as i64..=ARENA as i64 - 4).ok()?;
                            span(first, count)?;
                            base as usize + first as usize
                        };
                        arena[at as usize..at as usize + 8].copy_from_slice(&ptr.to_ne_bytes());
                        if count > 0 {
                            used.push((at as usize, count));
                        }
                    }
                }
                // Entries at strides below 8 overlap: a later pointer overwrites part of an
                // earlier one. Every pointer the library will read must still be ours.
                for (at, count) in used {
                    let ptr = usize::from_ne_bytes(arena[at..at + 8].try_into().unwrap());
                    if ptr != 0 {
                        let first = ptr.checked_sub(base as usize)? as i64;
                        span(first, count)?;
                    }
                }
            }
            _ => {
                let first = u.int_in_range(DATA as i64..=ARENA as i64 - 4).ok()?;
                span(first, total)?;
                c.data = unsafe { base.add(first as usize) }.cast();
            }
        }
        if u.ratio(1, 25).ok()? {
            c.data = null();
        }
        names.push(nm);
        channels.push(c);
    }
    for (c, nm) in channels.iter_mut().zip(&names) {
        c.name = if u.ratio(1, 30).unwrap_or(false) {
            null()
        } else {
            nm.as_ptr()
        };
    }
    // Sample values: arbitrary bytes over the data region (NaN, infinities, alpha past 1).
    let fill = u
        .bytes((ARENA - DATA).min(u.len() / 2))
        .unwrap_or(&[])
        .to_vec();
    arena[DATA..DATA + fill.len()].copy_from_slice(&fill);
    let desc = DeepcutImageDesc {
        window,
        counts: if u.ratio(1, 40).ok()? {
            null()
        } else {
            unsafe { base.add(count_at as usize) }.cast()
        },
        count_x_stride: cx,
        count_y_stride: cy,
        channels: if n == 0 && u.ratio(1, 2).ok()? {
            null()
        } else {
            channels.as_ptr()
        },
        channel_count: n,
        value_policy: pick(u, &[0u32, 1, 2, 3]),
    };
    let mut report = DeepcutReport {
        alpha_clamped: 0,
        colour_nan_zeroed: 0,
        colour_inf_clamped: 0,
        zback_raised: 0,
    };
    let mut out = null_mut();
    let s = unsafe { deepcut_image_new(&desc, &mut report, &mut out) };
    check(s, "deepcut_image_new").then_some(out)
}

/// Reads every channel of `img` back at arbitrary in-bounds strides and types.
fn read_back(u: &mut Unstructured, img: *const DeepcutImage, out: &mut [u8]) {
    let mut total = 0u64;
    let mut n = 0usize;
    if !check(
        unsafe { deepcut_image_total_samples(img, &mut total) },
        "total",
    ) || !check(
        unsafe { deepcut_image_channel_count(img, &mut n) },
        "channel_count",
    ) {
        return;
    }
    let mut win = DeepcutWindow {
        x_min: 0,
        y_min: 0,
        x_max: 0,
        y_max: 0,
    };
    check(unsafe { deepcut_image_window(img, &mut win) }, "window");
    let pixels =
        (win.x_max as i64 - win.x_min as i64 + 1) * (win.y_max as i64 - win.y_min as i64 + 1);
    let len = u
        .int_in_range(0..=pixels.max(0) as usize + 1)
        .unwrap_or(0)
        .min(out.len() / 4);
    let counts = out.as_mut_ptr().cast::<u32>();
    check(
        unsafe { deepcut_image_sample_counts(img, counts, len) },
        "sample_counts",
    );
    let mut chans = Vec::new();
    for i in 0..n + usize::from(u.ratio(1, 8).unwrap_or(false)) {
        let mut name: *const c_char = null();
        let mut ty = 0u32;
        let index = if i < n { i } else { pick(u, &[n, usize::MAX]) };
        if !check(
            unsafe { deepcut_image_channel_info(img, index, &mut name, &mut ty) },
            "info",
        ) {
            continue;
        }
        let ty = if u.ratio(1, 4).unwrap_or(false) {
            pick(u, &[0u32, 1, 2, 5])
        } else {
            ty
        };
        let size: i64 = if ty == 1 { 2 } else { 4 };
        let st = stride(u);
        let es = if st == 0 { size } else { st as i64 };
        let first = u.int_in_range(0..=out.len() as i64 - 4).unwrap_or(0);
        let last = i64::try_from(total)
            .ok()
            .and_then(|t| (t - 1).max(0).checked_mul(es))
            .and_then(|d| first.checked_add(d));
        let fits = |last: i64| {
            inside(first.min(last), size, out.len()) && inside(first.max(last), size, out.len())
        };
        if total > 0 && !last.is_some_and(fits) {
            continue;
        }
        chans.push(DeepcutChannel {
            name,
            sample_type: ty,
            layout: 0,
            data: unsafe { out.as_mut_ptr().add(first as usize) }.cast::<c_void>(),
            sample_stride: st,
            pixel_pointers: null(),
            pointer_x_stride: 0,
            pointer_y_stride: 0,
        });
    }
    check(
        unsafe { deepcut_image_read(img, chans.as_ptr(), chans.len()) },
        "image_read",
    );
}

/// Every flat accessor, reading into `out` at arbitrary in-bounds strides.
fn flat_calls(u: &mut Unstructured, flat: *mut DeepcutFlat, out: &mut [u8]) {
    let mut win = DeepcutWindow {
        x_min: 0,
        y_min: 0,
        x_max: 0,
        y_max: 0,
    };
    let mut n = 0usize;
    if check(
        unsafe { deepcut_flat_window(flat, &mut win) },
        "flat_window",
    ) && check(
        unsafe { deepcut_flat_channel_count(flat, &mut n) },
        "flat_channel_count",
    ) {
        let (w, h) = (
            win.x_max as i64 - win.x_min as i64 + 1,
            win.y_max as i64 - win.y_min as i64 + 1,
        );
        for i in 0..=n {
            let mut name: *const c_char = null();
            if !check(
                unsafe { deepcut_flat_channel_name(flat, i, &mut name) },
                "flat_name",
            ) {
                continue;
            }
            let (xs, ys) = (stride(u), stride(u));
            let ex = if xs == 0 { 4 } else { xs as i64 };
            let ey = if ys == 0 {
                w.saturating_mul(ex)
            } else {
                ys as i64
            };
            let first = u.int_in_range(0..=out.len() as i64 - 4).unwrap_or(0);
            let (cx, cy) = ((w - 1).checked_mul(ex), (h - 1).checked_mul(ey));
            let corners = match (cx, cy) {
                (Some(cx), Some(cy)) => cx.checked_add(cy).map(|both| [0, cx, cy, both]),
                _ => None,
            };
            if corners.is_some_and(|cs| {
                cs.iter().all(|&c| {
                    first
                        .checked_add(c)
                        .is_some_and(|a| inside(a, 4, out.len()))
                })
            }) {
                let p = unsafe { out.as_mut_ptr().add(first as usize) }.cast::<f32>();
                check(
                    unsafe { deepcut_flat_read(flat, name, p, xs, ys) },
                    "flat_read",
                );
            }
        }
    }
    unsafe { deepcut_flat_free(flat) };
}

fn map_calls(u: &mut Unstructured, map: *mut DeepcutShadowMap, out: &mut [u8]) {
    let mut rgb = [0f64; 3];
    let (x, y) = (
        pick(u, &[0, 1, -1, i32::MAX, i32::MIN]),
        pick(u, &[0, 2, -5, i32::MAX]),
    );
    let z = float(u) as f32;
    check(
        unsafe { deepcut_shadow_transmittance(map, x, y, z, rgb.as_mut_ptr()) },
        "transmittance",
    );
    let (fu, fv) = (float(u), float(u));
    check(
        unsafe { deepcut_shadow_filtered(map, fu, fv, z, rgb.as_mut_ptr()) },
        "filtered",
    );
    let n = u.int_in_range(0..=8usize).unwrap_or(0);
    let xs: Vec<i32> = (0..n).map(|_| pick(u, &[0, 1, -3, i32::MAX])).collect();
    let ys: Vec<i32> = (0..n).map(|_| pick(u, &[0, 1, 4, i32::MIN])).collect();
    let zs: Vec<f32> = (0..n).map(|_| float(u) as f32).collect();
    let mut res = vec![0f64; 3 * n];
    check(
        unsafe {
            deepcut_shadow_lookup_many(
                map,
                xs.as_ptr(),
                ys.as_ptr(),
                zs.as_ptr(),
                n,
                res.as_mut_ptr(),
            )
        },
        "lookup_many",
    );
    let mut win = DeepcutWindow {
        x_min: 0,
        y_min: 0,
        x_max: 0,
        y_max: 0,
    };
    check(
        unsafe { deepcut_shadow_window(map, &mut win) },
        "shadow_window",
    );
    let mut img = null_mut();
    if check(
        unsafe { deepcut_shadow_image(map, &mut img) },
        "shadow_image",
    ) {
        read_back(u, img, out);
        let mut again = null_mut();
        let o = options(u);
        if check(
            unsafe { deepcut_shadow_from_visibility(img, &o, &mut again) },
            "from_visibility",
        ) {
            unsafe { deepcut_shadow_free(again) };
        }
        unsafe { deepcut_image_free(img) };
    }
    let mut small = null_mut();
    let mut red = DeepcutReduction {
        samples_in: 0,
        samples_out: 0,
        max_error: 0.0,
    };
    let t = float(u);
    if check(
        unsafe { deepcut_shadow_compress(map, t, &mut small, &mut red) },
        "shadow_compress",
    ) {
        unsafe { deepcut_shadow_free(small) };
    }
    let maps = [map as *const DeepcutShadowMap, map];
    let o = options(u);
    let mut merged = null_mut();
    if check(
        unsafe { deepcut_shadow_merge(maps.as_ptr(), 2, &o, &mut merged) },
        "shadow_merge",
    ) {
        unsafe { deepcut_shadow_free(merged) };
    }
    unsafe { deepcut_shadow_free(map) };
}

/// Every operation on the images, with arbitrary options and arguments.
fn operations(u: &mut Unstructured, images: &[*mut DeepcutImage], out: &mut [u8]) {
    let ptrs: Vec<*const DeepcutImage> = images.iter().map(|&p| p.cast_const()).collect();
    let a = ptrs[0];
    let rest = &ptrs[1..];
    let parts: Vec<u32> = ptrs.iter().map(|_| pick(u, &[0u32, 1, 1, 0, 2])).collect();
    let mut flat = null_mut();
    let mut img = null_mut();
    let mut red = DeepcutReduction {
        samples_in: 0,
        samples_out: 0,
        max_error: 0.0,
    };
    // Out of data, `Unstructured` keeps answering its lower bounds: stop then.
    for _ in 0..32 {
        if u.is_empty() {
            break;
        }
        let op = u.int_in_range(0..=19u8).unwrap_or(0);
        let o = options(u);
        let op_ptrs = if u.ratio(1, 20).unwrap_or(false) {
            &ptrs[..0]
        } else {
            &ptrs[..]
        };
        let s = unsafe {
            match op {
                0 => deepcut_flatten(a, &o, &mut flat),
                1 => deepcut_merge(op_ptrs.as_ptr(), op_ptrs.len(), &o, &mut img),
                2 => deepcut_merge_flat(op_ptrs.as_ptr(), op_ptrs.len(), &o, &mut flat),
                3 => deepcut_cutout(a, rest.as_ptr(), rest.len(), &o, &mut flat),
                4 => deepcut_cutout_deep(a, rest.as_ptr(), rest.len(), &o, &mut img),
                5 => deepcut_tidy(a, &o, &mut img),
                6 => deepcut_composite(ptrs.as_ptr(), parts.as_ptr(), ptrs.len(), &o, &mut flat),
                7 => {
                    deepcut_composite_deep(ptrs.as_ptr(), parts.as_ptr(), ptrs.len(), &o, &mut img)
                }
                8 => {
                    let mut bound = 0.0;
                    deepcut_composite_deep_bounded(
                        ptrs.as_ptr(),
                        parts.as_ptr(),
                        ptrs.len(),
                        &o,
                        &mut img,
                        &mut bound,
                    )
                }
                9 => {
                    let names: Vec<CString> = (0..u.int_in_range(0..=4usize).unwrap_or(0))
                        .map(|_| name(u))
                        .collect();
                    let np: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
                    let mut values = vec![0f64; np.len()];
                    let (x, y) = (
                        pick(u, &[0, 1, -3, i32::MAX]),
                        pick(u, &[0, 2, 100, i32::MIN]),
                    );
                    deepcut_composite_pixel(
                        ptrs.as_ptr(),
                        parts.as_ptr(),
                        ptrs.len(),
                        x,
                        y,
                        &o,
                        np.as_ptr(),
                        np.len(),
                        values.as_mut_ptr(),
                    )
                }
                10 => deepcut_cull(a, &o, float(u), &mut img, &mut red),
                11 => deepcut_drop_transparent(a, &o, float(u), &mut img, &mut red),
                12 => deepcut_consolidate(a, &o, float(u), float(u), &mut img, &mut red),
                13 => deepcut_compress(a, &o, float(u), &mut img, &mut red),
                14 => {
                    let mut map = null_mut();
                    let s = deepcut_shadow_from_image(a, &o, &mut map);
                    if check(s, "shadow_from_image") {
                        map_calls(u, map, out);
                    }
                    s
                }
                15 => {
                    let mut map = null_mut();
                    let s = deepcut_shadow_from_visibility(a, &o, &mut map);
                    if check(s, "shadow_from_visibility") {
                        deepcut_shadow_free(map);
                    }
                    s
                }
                16 => compositor(u),
                17 => {
                    read_back(u, a, out);
                    DeepcutStatus::DEEPCUT_STATUS_OK
                }
                _ => deepcut_tidy(a, &o, &mut img),
            }
        };
        if check(s, "operation") {
            if !flat.is_null() {
                flat_calls(u, flat, out);
            }
            if !img.is_null() {
                read_back(u, img, out);
                unsafe { deepcut_image_free(img) };
            }
        }
        flat = null_mut();
        img = null_mut();
    }
}

/// A compositor of arbitrary size fed arbitrary fragments.
fn compositor(u: &mut Unstructured) -> DeepcutStatus {
    let names: Vec<CString> = (0..u.int_in_range(0..=4usize).unwrap_or(0))
        .map(|_| name(u))
        .collect();
    let np: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
    let w = pick(u, &[0u32, 1, 3, 65_536, u32::MAX]);
    let h = pick(u, &[0u32, 1, 2, 65_536, u32::MAX]);
    let sub = pick(u, &[0u32, 1, 2, 4, 1 << 16, u32::MAX]);
    let mut c = null_mut();
    let unsorted = pick(u, &[0u32, 1, 7]);
    let record = pick(u, &[0u32, 1]);
    let s = unsafe {
        deepcut_compositor_new(w, h, sub, np.as_ptr(), np.len(), unsorted, record, &mut c)
    };
    if !check(s, "compositor_new") {
        return s;
    }
    // A large compositor that was made is freed at once: compositing a million subpixels
    // under ASan takes seconds, real work the fuzzer cannot afford (the large sizes' refusals
    // above are what it is here for).
    if u64::from(w) * u64::from(h) * u64::from(sub) * u64::from(sub) > 1 << 16 {
        unsafe { deepcut_compositor_free(c) };
        return s;
    }
    for _ in 0..u.int_in_range(0..=16u8).unwrap_or(0) {
        let colour: Vec<f32> = (0..u.int_in_range(0..=4usize).unwrap_or(0))
            .map(|_| float(u) as f32)
            .collect();
        let alpha: Vec<f32> = (0..pick(u, &[1usize, 3, 0, 2]))
            .map(|_| float(u) as f32)
            .collect();
        let (x, y) = (
            pick(u, &[0u32, 1, 2, u32::MAX]),
            pick(u, &[0u32, 1, u32::MAX]),
        );
        let (sx, sy) = (pick(u, &[0u32, 1, 3]), pick(u, &[0u32, 1, 5]));
        let s = unsafe {
            deepcut_compositor_add(
                c,
                x,
                y,
                sx,
                sy,
                float(u) as f32,
                colour.as_ptr(),
                colour.len(),
                alpha.as_ptr(),
                alpha.len(),
                pick(u, &[0u32, 1]),
            )
        };
        check(s, "compositor_add");
    }
    let (mut e, mut hd) = (null_mut(), null_mut());
    if check(
        unsafe { deepcut_compositor_finish_deep(c, &mut e, &mut hd) },
        "finish_deep",
    ) {
        unsafe {
            deepcut_image_free(e);
            deepcut_image_free(hd);
        }
    }
    let mut map = null_mut();
    let o = options(u);
    if check(
        unsafe { deepcut_shadow_from_compositor(c, &o, &mut map) },
        "from_compositor",
    ) {
        unsafe { deepcut_shadow_free(map) };
    }
    let mut flat = null_mut();
    if check(
        unsafe { deepcut_compositor_finish(c, &mut flat) },
        "compositor_finish",
    ) {
        unsafe { deepcut_flat_free(flat) };
    }
    unsafe { deepcut_compositor_free(c) };
    DeepcutStatus::DEEPCUT_STATUS_OK
}

fuzz_target!(|data: &[u8]| {
    // Well under libFuzzer's -rss_limit_mb=2048: huge counts and sizes must be refused.
    LIMIT.call_once(|| unsafe {
        deepcut_set_memory_limit(64 << 20, null_mut());
    });
    let mut u = Unstructured::new(data);
    let mut arenas: Vec<Vec<u8>> = Vec::new();
    let mut images = Vec::new();
    for _ in 0..u.int_in_range(1..=3u8).unwrap_or(1) {
        let mut arena = vec![0u8; ARENA];
        if let Some(img) = image(&mut u, &mut arena) {
            images.push(img);
        }
        arenas.push(arena);
    }
    // The caller's buffers may be gone once the images exist: deepcut copied them.
    drop(arenas);
    let mut out = vec![0u8; ARENA];
    if !images.is_empty() {
        operations(&mut u, &images, &mut out);
    }
    for img in images {
        unsafe { deepcut_image_free(img) };
    }
});
