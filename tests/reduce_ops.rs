//! Cull, drop and consolidate: the error each reports against an independent recomputation
//! (every pixel flattened in f64 before and after), the settings that change nothing, the
//! number of samples kept as the settings grow, and thread-count independence.

mod common;

use common::volumes::{v, volume_image, volume_pixel, V};
use common::{coloured_pixel, pixel, s};
use deepcut::ops::composite_pixel_f64;
use deepcut::{
    consolidate, cull, drop_transparent, flatten, Channel, Coincidence, DeepImage, ErrorKind,
    Model, Options, Part, Reduction, Window,
};
use proptest::prelude::*;

const W: i32 = 3;
const H: i32 = 2;

/// f64 evaluation slack: the reported error and the recomputation are two f64 evaluations of
/// the same quantities over a handful of terms no larger than ~10 (a few hundred ulps of 1).
const F64: f64 = 1e-12;

fn window() -> Window {
    Window::new(0, 0, W - 1, H - 1)
}

/// Depths from a small set, so that coincidences and near-coincidences are common.
fn depth() -> impl Strategy<Value = f32> {
    prop_oneof![
        (0u8..4).prop_map(f32::from),
        (0u8..4).prop_map(|d| f32::from(d) + 0.01),
        0.0f32..8.0
    ]
}

fn alpha() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1.0f32), 0.0f32..0.05, 0.0f32..=1.0]
}

/// A point, or a volume of random length.
fn sample(volumes: bool) -> impl Strategy<Value = V> {
    let len = if volumes {
        prop_oneof![Just(0.0f32), 0.0f32..3.0].boxed()
    } else {
        Just(0.0f32).boxed()
    };
    (depth(), len, alpha(), 0.0f32..2.0, 0.0f32..2.0, 0.0f32..2.0)
        .prop_map(|(z, l, a, r, g, b)| v(z, z + l, a, r, g, b))
}

fn pixels(volumes: bool) -> impl Strategy<Value = Vec<Vec<V>>> {
    proptest::collection::vec(
        proptest::collection::vec(sample(volumes), 0..7),
        (W * H) as usize,
    )
}

/// A coloured-alpha image (AR, AG, AB and no A, so the mono lane is their mean) of random
/// points and volumes.
fn coloured() -> impl Strategy<Value = DeepImage> {
    let one = (
        depth(),
        prop_oneof![Just(0.0f32), 0.0f32..3.0],
        [alpha(), alpha(), alpha()],
        [0.0f32..2.0, 0.0f32..2.0, 0.0f32..2.0],
    );
    proptest::collection::vec(proptest::collection::vec(one, 0..7), (W * H) as usize).prop_map(
        |p| {
            let counts: Vec<u32> = p.iter().map(|s| s.len() as u32).collect();
            let all: Vec<_> = p.into_iter().flatten().collect();
            let ch = |n: &str, f: &dyn Fn(&Coloured) -> f32| {
                Channel::float(n, all.iter().map(f).collect())
            };
            DeepImage::new(
                window(),
                &counts,
                vec![
                    ch("Z", &|s| s.0),
                    ch("ZBack", &|s| s.0 + s.1),
                    ch("AR", &|s| s.2[0]),
                    ch("AG", &|s| s.2[1]),
                    ch("AB", &|s| s.2[2]),
                    ch("R", &|s| s.3[0]),
                    ch("G", &|s| s.3[1]),
                    ch("B", &|s| s.3[2]),
                    Channel::uint("id", (0..all.len() as u32).collect()),
                ],
            )
            .unwrap()
        },
    )
}

/// One run of an operation on fixed inputs, under the given options.
type Run<'a> = &'a dyn Fn(&Options) -> (DeepImage, Reduction);

/// A coloured sample: depth, length, coloured alpha, colour.
type Coloured = (f32, f32, [f32; 3], [f32; 3]);

fn options() -> impl Strategy<Value = Options> {
    (
        prop_oneof![Just(Model::Exponential), Just(Model::Linear)],
        prop_oneof![
            Just(Coincidence::Symmetric),
            Just(Coincidence::Ordered),
            Just(Coincidence::Midpoint),
            Just(Coincidence::Log)
        ],
    )
        .prop_map(|(model, coincidence)| Options {
            model,
            coincidence,
            threads: 1,
            ..Options::default()
        })
}

/// The largest change over every pixel and flat channel (colours and alpha) between the f64
/// flattenings of `before` and `after`.
fn flat_change(before: &DeepImage, after: &DeepImage, o: &Options) -> f64 {
    let w = before.window();
    let mut worst = 0.0f64;
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            let a = composite_pixel_f64(&[(before, Part::Element)], x, y, o).unwrap();
            let b = composite_pixel_f64(&[(after, Part::Element)], x, y, o).unwrap();
            for (name, va) in a.channels.iter().zip(&a.values) {
                if name == "Z" {
                    continue;
                }
                let vb = b.get(name).unwrap();
                worst = worst.max((va - vb).abs());
            }
        }
    }
    worst
}

/// Which input samples an output of cull or drop kept, as (pixel, Z, ZBack, A, R) tuples.
fn kept(img: &DeepImage) -> Vec<(usize, [u32; 4])> {
    let ch = |n: &str| img.float(n).unwrap();
    let (z, zb, a, r) = (ch("Z"), ch("ZBack"), ch("A"), ch("R"));
    let mut out = Vec::new();
    for (p, w) in img.offsets().windows(2).enumerate() {
        for i in w[0]..w[1] {
            out.push((p, [z[i], zb[i], a[i], r[i]].map(f32::to_bits)));
        }
    }
    out
}

/// True when every sample of `small` is in `big` (as a multiset, per pixel).
fn subset(small: &[(usize, [u32; 4])], big: &[(usize, [u32; 4])]) -> bool {
    let mut rest = big.to_vec();
    small
        .iter()
        .all(|s| match rest.iter().position(|b| b == s) {
            Some(i) => {
                rest.swap_remove(i);
                true
            }
            None => false,
        })
}

fn at(threads: usize, o: &Options) -> Options {
    Options { threads, ..*o }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn cull_reports_what_it_changes(
        p in pixels(true), o in options(), t in prop_oneof![Just(1.0), 0.0f64..=1.0],
    ) {
        let img = volume_image(window(), &p);
        let (out, r) = cull(&img, t, &o).unwrap();
        let change = flat_change(&img, &out, &o);
        prop_assert!(change <= r.max_error + F64, "{change} > {}", r.max_error);
        prop_assert_eq!(r.samples_in, img.total_samples() as u64);
        prop_assert_eq!(r.samples_out, out.total_samples() as u64);
        prop_assert!(subset(&kept(&out), &kept(&img)));
        // Only volumes reaching past the cut make the report a bound rather than the change.
        if !img.has_volumes() {
            prop_assert!((change - r.max_error).abs() <= F64, "{change} vs {}", r.max_error);
        }
    }

    #[test]
    fn cull_at_one_changes_nothing_and_keeps_more_as_the_threshold_rises(
        p in pixels(true), o in options(), t1 in 0.0f64..=1.0, t2 in 0.0f64..=1.0,
    ) {
        let img = volume_image(window(), &p);
        let (all, r) = cull(&img, 1.0, &o).unwrap();
        prop_assert_eq!(r.max_error, 0.0);
        // Culling at 1 removes only samples behind opaque ones, which add exactly 0, but
        // their depths split spans, so the f64 sums may round apart (by far less than F64)
        // and an f32 result may land one ulp away: compare the f64 composites.
        let change = flat_change(&img, &all, &o);
        prop_assert!(change <= F64, "{change}");
        let (lo, hi) = (t1.min(t2), t1.max(t2));
        let (a, _) = cull(&img, lo, &o).unwrap();
        let (b, _) = cull(&img, hi, &o).unwrap();
        prop_assert!(subset(&kept(&a), &kept(&b)));
    }

    #[test]
    fn drop_reports_a_bound_on_what_it_changes(
        p in pixels(true), o in options(), t in prop_oneof![Just(0.0), 0.0f64..0.1, 0.0f64..=1.0],
    ) {
        let img = volume_image(window(), &p);
        let (out, r) = drop_transparent(&img, t, &o).unwrap();
        let change = flat_change(&img, &out, &o);
        prop_assert!(change <= r.max_error + F64, "{change} > {}", r.max_error);
        prop_assert_eq!(r.samples_out, out.total_samples() as u64);
        prop_assert!(subset(&kept(&out), &kept(&img)));
        let a = img.float("A").unwrap();
        let dropped = a.iter().filter(|&&a| f64::from(a) < t).count() as u64;
        prop_assert_eq!(r.samples_in - r.samples_out, dropped);
    }

    #[test]
    fn drop_at_zero_changes_nothing_and_drops_more_as_the_threshold_rises(
        p in pixels(true), o in options(), t1 in 0.0f64..=1.0, t2 in 0.0f64..=1.0,
    ) {
        let img = volume_image(window(), &p);
        let (same, r) = drop_transparent(&img, 0.0, &o).unwrap();
        prop_assert_eq!(&same, &img);
        prop_assert_eq!(r.max_error, 0.0);
        let (lo, hi) = (t1.min(t2), t1.max(t2));
        let (a, _) = drop_transparent(&img, lo, &o).unwrap();
        let (b, _) = drop_transparent(&img, hi, &o).unwrap();
        prop_assert!(subset(&kept(&b), &kept(&a)));
    }

    #[test]
    fn consolidate_reports_a_bound_on_what_it_changes(
        p in pixels(true), o in options(), dz in prop_oneof![Just(0.05), 0.0f64..4.0],
        da in prop_oneof![Just(1.0), 0.0f64..=1.0],
    ) {
        let img = volume_image(window(), &p);
        let (out, r) = consolidate(&img, dz, da, &o).unwrap();
        let change = flat_change(&img, &out, &o);
        prop_assert!(change <= r.max_error + F64, "{change} > {}", r.max_error);
        prop_assert_eq!(r.samples_out, out.total_samples() as u64);
        // The composites are exact: only f32 storage of a few sums of terms below ~10 is left.
        prop_assert!(r.max_error <= 1e-5, "{}", r.max_error);
        // Volumes pass through.
        let volumes = |i: &DeepImage| {
            let (z, zb) = (i.float("Z").unwrap(), i.float("ZBack").unwrap());
            z.iter().zip(zb).filter(|(a, b)| b > a).count()
        };
        prop_assert_eq!(volumes(&out), volumes(&img));
    }

    #[test]
    fn consolidate_at_zero_changes_nothing_and_keeps_fewer_as_the_tolerance_grows(
        p in pixels(true), o in options(), d1 in 0.0f64..4.0, d2 in 0.0f64..4.0,
    ) {
        let img = volume_image(window(), &p);
        let (same, r) = consolidate(&img, 0.0, 1.0, &o).unwrap();
        prop_assert_eq!(&same, &img);
        prop_assert_eq!(r.max_error, 0.0);
        let (lo, hi) = (d1.min(d2), d1.max(d2));
        let (_, a) = consolidate(&img, lo, 1.0, &o).unwrap();
        let (_, b) = consolidate(&img, hi, 1.0, &o).unwrap();
        prop_assert!(b.samples_out <= a.samples_out);
    }

    #[test]
    fn consolidation_moves_accumulated_alpha_by_at_most_the_tolerance(
        p in pixels(false), dz in 0.0f64..4.0, da in 0.0f64..=1.0,
    ) {
        let img = volume_image(window(), &p);
        let (out, _) = consolidate(&img, dz, da, &Options::default()).unwrap();
        // For points, v(d) = 1 - Π over samples at depth <= d of (1 - α), whatever the order
        // or coincidence policy; checked at every depth either image has.
        let v = |i: &DeepImage, px: usize, d: f32| {
            let (z, a) = (i.float("Z").unwrap(), i.float("A").unwrap());
            let r = i.offsets()[px]..i.offsets()[px + 1];
            1.0 - r.filter(|&k| z[k] <= d).map(|k| 1.0 - f64::from(a[k])).product::<f64>()
        };
        for px in 0..(W * H) as usize {
            let z = img.float("Z").unwrap();
            for &d in &z[img.offsets()[px]..img.offsets()[px + 1]] {
                // f32 storage of the combined alpha: 2⁻²⁴ relative, plus f64 products.
                let change = (v(&img, px, d) - v(&out, px, d)).abs();
                prop_assert!(change <= da + 1e-6, "{change} > {da}");
            }
        }
    }

    #[test]
    fn with_coloured_alpha_every_report_bounds_the_change(
        img in coloured(), o in options(), t in 0.0f64..=1.0, dz in 0.0f64..4.0,
    ) {
        let runs: [(&str, Run); 3] = [
            ("cull", &|o| cull(&img, t, o).unwrap()),
            ("drop", &|o| drop_transparent(&img, t * 0.2, o).unwrap()),
            ("consolidate", &|o| consolidate(&img, dz, t, o).unwrap()),
        ];
        for (name, run) in runs {
            let (out, r) = run(&o);
            let change = flat_change(&img, &out, &o);
            prop_assert!(change <= r.max_error + F64, "{name}: {change} > {}", r.max_error);
        }
    }

    #[test]
    fn one_and_many_threads_agree_bit_for_bit(
        p in pixels(true), o in options(), t in 0.0f64..=1.0, dz in 0.0f64..4.0,
    ) {
        let img = volume_image(window(), &p);
        let runs: [Run; 3] = [
            &|o| cull(&img, t, o).unwrap(),
            &|o| drop_transparent(&img, t * 0.2, o).unwrap(),
            &|o| consolidate(&img, dz, t, o).unwrap(),
        ];
        for run in runs {
            let (a, ra) = run(&at(1, &o));
            let (b, rb) = run(&at(4, &o));
            prop_assert_eq!(a, b);
            prop_assert_eq!(ra.max_error.to_bits(), rb.max_error.to_bits());
            prop_assert_eq!(ra, rb);
        }
    }
}

#[test]
fn cull_reports_what_the_samples_behind_the_cut_added() {
    // v reaches .5 after the first sample: the others are behind. They added, seen through
    // T = .5: R .5·(.3 + .5·.2) = .2, A .5·(.5 + .5·.5) = .375.
    let img = pixel(&[
        s(1.0, 0.5, 0.5, 0.0, 0.0),
        s(2.0, 0.5, 0.3, 0.0, 0.0),
        s(3.0, 0.5, 0.2, 0.0, 0.0),
    ]);
    let (out, r) = cull(&img, 0.5, &Options::default()).unwrap();
    assert_eq!(out.total_samples(), 1);
    assert_eq!((r.samples_in, r.samples_out), (3, 1));
    assert!((r.max_error - 0.375).abs() < F64, "{}", r.max_error);
    // Below .5 nothing is reached before the end, at .75 the cut is after the second.
    let (_, r) = cull(&img, 0.75, &Options::default()).unwrap();
    assert_eq!(r.samples_out, 2);
    assert!((r.max_error - 0.125).abs() < F64, "{}", r.max_error);
}

#[test]
fn cull_keeps_volumes_reaching_past_the_cut_and_bounds_their_loss() {
    // An opaque point at 2 inside a volume over [1, 5): the volume is kept whole, the point at
    // 3 behind goes; at threshold 1 nothing visible changes.
    let img = volume_pixel(&[
        v(1.0, 5.0, 0.5, 0.2, 0.2, 0.2),
        v(2.0, 2.0, 1.0, 0.7, 0.1, 0.1),
        v(3.0, 3.0, 0.5, 0.4, 0.4, 0.4),
    ]);
    let o = Options::default();
    let (out, r) = cull(&img, 1.0, &o).unwrap();
    assert_eq!(out.total_samples(), 2);
    assert_eq!(r.max_error, 0.0);
    assert_eq!(flatten(&out, &o).unwrap(), flatten(&img, &o).unwrap());
}

#[test]
fn cull_with_coloured_alpha_waits_for_every_lane() {
    // Red is opaque at once; green and blue only at the second sample.
    let img = coloured_pixel(&[
        (1.0, [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        (2.0, [1.0, 1.0, 1.0], [0.0, 0.5, 0.5]),
        (3.0, [0.5, 0.5, 0.5], [0.2, 0.2, 0.2]),
    ]);
    let (out, r) = cull(&img, 1.0, &Options::default()).unwrap();
    assert_eq!(out.total_samples(), 2);
    assert_eq!(r.max_error, 0.0);
}

#[test]
fn dropping_an_alpha_zero_emitter_loses_its_glow() {
    let img = pixel(&[s(1.0, 0.0, 0.25, 0.0, 0.0), s(2.0, 1.0, 0.5, 0.5, 0.5)]);
    let o = Options::default();
    let (out, r) = drop_transparent(&img, 0.01, &o).unwrap();
    assert_eq!(out.total_samples(), 1);
    let change = flat_change(&img, &out, &o);
    assert!((change - 0.25).abs() < F64);
    assert!(r.max_error >= change - F64);
}

#[test]
fn consolidate_composites_a_run_exactly() {
    // .5 over .5 at nearly the same depth: alpha .75, colour .5 + .5·.5 = .75, at the front.
    let img = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0), s(1.001, 0.5, 0.5, 0.0, 0.0)]);
    let o = Options::default();
    let (out, r) = consolidate(&img, 0.01, 1.0, &o).unwrap();
    assert_eq!((r.samples_in, r.samples_out), (2, 1));
    assert_eq!(out.float("Z").unwrap(), &[1.0]);
    assert_eq!(out.float("A").unwrap(), &[0.75]);
    assert_eq!(out.float("R").unwrap(), &[0.75]);
    // The alpha tolerance: the second group would move v(1) by .25.
    let (_, r) = consolidate(&img, 0.01, 0.2, &o).unwrap();
    assert_eq!(r.samples_out, 2);
    // A point inside a volume stays where it is.
    let vol = volume_pixel(&[
        v(1.0, 1.0, 0.5, 0.5, 0.0, 0.0),
        v(1.0, 2.0, 0.5, 0.1, 0.0, 0.0),
        v(1.5, 1.5, 0.5, 0.5, 0.0, 0.0),
    ]);
    let (_, r) = consolidate(&vol, 1.0, 1.0, &o).unwrap();
    assert_eq!(r.samples_out, 3);
}

#[test]
fn bad_settings_are_invalid_arguments() {
    let img = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0)]);
    let o = Options::default();
    for t in [f64::NAN, -0.1, 1.1, f64::INFINITY] {
        assert_eq!(
            cull(&img, t, &o).unwrap_err().kind(),
            ErrorKind::InvalidArgument
        );
        let e = drop_transparent(&img, t, &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        let e = consolidate(&img, 0.1, t, &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    }
    for d in [f64::NAN, -1.0] {
        let e = consolidate(&img, d, 1.0, &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    }
}

/// The largest difference between two flat images' values (same window and channels).
fn flat_difference(a: &deepcut::FlatImage, b: &deepcut::FlatImage) -> f64 {
    assert_eq!(a.channel_names(), b.channel_names());
    let z = a.channel_names().iter().position(|c| c == "Z");
    let n = a.channel_names().len();
    a.data()
        .iter()
        .zip(b.data())
        .enumerate()
        .filter(|(i, _)| Some(i % n) != z)
        .map(|(_, (x, y))| (f64::from(*x) - f64::from(*y)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn reports_hold_on_the_low_resolution_scene() {
    let Some(dir) = common::data::data_dir() else {
        return;
    };
    let dir = dir.join("openexr-images/v2/LowResLeftView");
    let read = |n: &str| {
        deepcut::exr::read_deep(dir.join(n), deepcut::exr::PartSelector::FirstDeep).unwrap()
    };
    let parts = [read("Balls.exr"), read("Leaves.exr"), read("Trunks.exr")];
    let o = Options::default();
    let merged = deepcut::merge(&parts.iter().collect::<Vec<_>>(), &o).unwrap();
    let flat = flatten(&merged, &o).unwrap();
    let runs: [(&str, Run); 5] = [
        ("cull 1", &|o| cull(&merged, 1.0, o).unwrap()),
        ("cull 0.9", &|o| cull(&merged, 0.9, o).unwrap()),
        ("drop 0.05", &|o| {
            drop_transparent(&merged, 0.05, o).unwrap()
        }),
        ("consolidate 1, 1", &|o| {
            consolidate(&merged, 1.0, 1.0, o).unwrap()
        }),
        ("consolidate 1, 0.05", &|o| {
            consolidate(&merged, 1.0, 0.05, o).unwrap()
        }),
    ];
    for (name, run) in runs {
        let (out, r) = run(&o);
        let change = flat_difference(&flat, &flatten(&out, &o).unwrap());
        println!(
            "{name}: {} -> {} samples, max_error {:.3e}, flat change {change:.3e}",
            r.samples_in, r.samples_out, r.max_error
        );
        // Both flat images are rounded to f32 once: values below 4 are within 2⁻²² each.
        assert!(
            change <= r.max_error + 2.0 * 2f64.powi(-22),
            "{name}: {change} > {}",
            r.max_error
        );
    }
}
