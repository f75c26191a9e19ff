//! Error-bounded compression: the bound on dense depth grids against an independent
//! evaluation of the input, exactness on inputs that are already linear, valid output, real
//! files, and refusal of bad tolerances.

mod common;

use common::accumulate::{
    colour_names, grid, input_at, input_on, linear_at, linear_input_at, max_error,
    max_error_linear, pixel, Pixel,
};
use common::data::data_dir;
use common::volumes::{v, volume_image, volume_pixel, V};
use deepcut::exr::{read_deep_part_bytes, PartSelector};
use deepcut::{compress, Channel, DeepImage, ErrorKind, Model, Options, Window};
use proptest::prelude::*;

/// Both sides evaluate closed forms in f64 from the same f32 inputs, summing in other orders
/// (at most a dozen samples, each a few operations): they differ by far less than 1e-12 of
/// the values' scale, which is the allowance on top of the tolerance.
const F64_ALLOWANCE: f64 = 1e-12;

fn options(threads: usize) -> Options {
    Options {
        threads,
        ..Options::default()
    }
}

/// Input and output pixel (x, y) with the input's colour channels.
fn pair(input: &DeepImage, output: &DeepImage, x: i32, y: i32) -> (Pixel, Pixel) {
    let names = colour_names(input);
    (pixel(input, x, y, &names), pixel(output, x, y, &names))
}

/// Sorted, non-overlapping, finite, alpha in [0, 1].
fn assert_valid(out: &DeepImage) {
    let z = out.float("Z").unwrap();
    let zb = out.float("ZBack").unwrap();
    for r in out.offsets().windows(2) {
        for i in r[0]..r[1] {
            assert!(z[i].is_finite() && zb[i].is_finite() && zb[i] >= z[i]);
            if i + 1 < r[1] {
                assert!(z[i + 1] >= zb[i], "overlap at sample {i}");
            }
        }
    }
    for c in out.channels() {
        if let Some(d) = c.data.as_float() {
            assert!(d.iter().all(|v| v.is_finite()), "{}", c.name);
            if c.name.starts_with('A') {
                assert!(d.iter().all(|v| (0.0..=1.0).contains(v)), "{}", c.name);
            }
        }
    }
}

fn depth() -> impl Strategy<Value = f32> {
    prop_oneof![
        (0u32..20).prop_map(|k| k as f32 * 0.5),
        (0u32..4).prop_map(|k| 1e4 + k as f32 * 1e-3),
    ]
}

fn alpha() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1.0f32), 0.0f32..1.0, 0.9f32..1.0]
}

fn colour() -> impl Strategy<Value = f32> {
    prop_oneof![0.0f32..1.0, 0.0f32..1e4]
}

/// Points and volumes (wide, 1e-3 thin, or 1 f32 step thin), overlapping and coincident.
fn sample() -> impl Strategy<Value = V> {
    (
        depth(),
        prop_oneof![Just(0.0f32), 0.25f32..4.0, Just(1e-3f32)],
        alpha(),
        colour(),
        colour(),
        colour(),
    )
        .prop_map(|(z, len, a, r, g, b)| v(z, z + len, a, r, g, b))
}

fn coloured(samples: &[V], lanes: &[[f32; 3]]) -> DeepImage {
    let n = samples.len();
    let ch = |name: &str, f: &dyn Fn(usize) -> f32| Channel::float(name, (0..n).map(f).collect());
    DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[n as u32],
        vec![
            ch("Z", &|i| samples[i].z),
            ch("ZBack", &|i| samples[i].zb),
            ch("AR", &|i| lanes[i][0]),
            ch("AG", &|i| lanes[i][1]),
            ch("AB", &|i| lanes[i][2]),
            ch("R", &|i| samples[i].rgb[0]),
            ch("G", &|i| samples[i].rgb[1]),
            ch("B", &|i| samples[i].rgb[2]),
        ],
    )
    .unwrap()
}

fn check_bound(img: &DeepImage, tol: f64) -> Result<(), TestCaseError> {
    check_bound_in(img, tol, Model::Exponential)
}

/// The bound of `compress` under `model`, against that model's independent reference.
fn check_bound_in(img: &DeepImage, tol: f64, model: Model) -> Result<(), TestCaseError> {
    let o = Options {
        model,
        ..options(1)
    };
    let (out, report) = compress(img, tol, &o).unwrap();
    assert_valid(&out);
    let (p, q) = pair(img, &out, 0, 0);
    let err = match model {
        Model::Exponential => max_error(&p, &q, 64),
        // The tidy walk may split overlaps into hundreds of samples: 16 depths per gap
        // between them keeps the check dense at a bearable cost.
        Model::Linear => max_error_linear(&p, &q, 16),
    };
    prop_assert!(err <= tol + F64_ALLOWANCE, "error {err} > {tol}: {out:?}");
    // The report is the verified bound, so the measurement never exceeds it.
    prop_assert!(
        err <= report.max_error + F64_ALLOWANCE,
        "{err} > {report:?}"
    );
    // Under the linear model the report adds the tidy walk's interior bound of overlapping
    // volumes, which is absolute and ignores the transmittance in front: behind or beside an
    // opaque volume, or for HDR colour, it can exceed the tolerance the error itself keeps.
    if model == Model::Exponential {
        prop_assert!(report.max_error <= tol, "{report:?}");
    }
    prop_assert!(report.samples_out as usize == out.total_samples());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_bound_holds_on_dense_depth_grids(
        samples in prop::collection::vec(sample(), 0..10),
        t in 0usize..4,
    ) {
        let tol = [1e-4, 1e-3, 1e-2, 1e-1][t];
        check_bound(&volume_pixel(&samples), tol)?;
    }

    #[test]
    fn the_one_walk_reference_agrees_with_the_pointwise_one(
        samples in prop::collection::vec(sample(), 0..10),
    ) {
        // Same closed forms, same order of operations per slab: they agree to f64 rounding.
        let img = volume_pixel(&samples);
        let p = pixel(&img, 0, 0, &colour_names(&img));
        let ds = grid(&p, &p, 5);
        for (d, (l, r)) in ds.iter().zip(input_on(&p, &ds)) {
            for (got, want) in [(l, input_at(&p, *d, false)), (r, input_at(&p, *d, true))] {
                for (g, w) in got.iter().zip(&want) {
                    prop_assert!((g - w).abs() <= F64_ALLOWANCE * w.abs().max(1.0), "{d}: {got:?} {want:?}");
                }
            }
        }
    }

    #[test]
    fn the_bound_holds_with_coloured_alpha(
        samples in prop::collection::vec(sample(), 1..8),
        lanes in prop::collection::vec((alpha(), alpha(), alpha()), 8),
        t in 0usize..4,
    ) {
        let tol = [1e-4, 1e-3, 1e-2, 1e-1][t];
        let lanes: Vec<[f32; 3]> = lanes.iter().map(|&(r, g, b)| [r, g, b]).collect();
        check_bound(&coloured(&samples, &lanes), tol)?;
    }

}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100, ..ProptestConfig::default() })]

    // Linear input: points (coincident ones merge by the midpoint rule, the linear model's
    // default), overlapping linear volumes (quadratic inside, which compression must follow),
    // α = 1, and coloured alpha. The reference integrates the products of straight lines
    // exactly in f64 from the same f32 inputs, as compression does in its own order: the two
    // differ by f64 rounding of at most a few dozen operations, far under F64_ALLOWANCE.
    #[test]
    fn the_bound_holds_on_linear_input(
        samples in prop::collection::vec(sample(), 0..10),
        t in 0usize..4,
    ) {
        let tol = [1e-4, 1e-3, 1e-2, 1e-1][t];
        check_bound_in(&volume_pixel(&samples), tol, Model::Linear)?;
    }

    #[test]
    fn the_bound_holds_on_linear_input_with_coloured_alpha(
        samples in prop::collection::vec(sample(), 1..8),
        lanes in prop::collection::vec((alpha(), alpha(), alpha()), 8),
        t in 0usize..4,
    ) {
        let tol = [1e-4, 1e-3, 1e-2, 1e-1][t];
        let lanes: Vec<[f32; 3]> = lanes.iter().map(|&(r, g, b)| [r, g, b]).collect();
        check_bound_in(&coloured(&samples, &lanes), tol, Model::Linear)?;
    }

    #[test]
    fn the_linear_reference_agrees_with_the_sample_walk_on_tidy_input(
        samples in prop::collection::vec(sample(), 0..10),
    ) {
        // Sorted, non-overlapping samples with no coincident points: the layer-product
        // reference and the front-to-back walk of the output reader are two independent
        // evaluations of the same thing, equal to f64 rounding.
        let mut tidy: Vec<V> = Vec::new();
        let mut sorted = samples.clone();
        sorted.sort_by(|a, b| a.z.total_cmp(&b.z));
        for s in sorted {
            if tidy.last().is_none_or(|t| s.z > t.zb) {
                tidy.push(s);
            }
        }
        let img = volume_pixel(&tidy);
        let p = pixel(&img, 0, 0, &colour_names(&img));
        for d in grid(&p, &p, 5) {
            for right in [false, true] {
                let (got, want) = (linear_input_at(&p, d, right), linear_at(&p, d, right));
                for (g, w) in got.iter().zip(&want) {
                    prop_assert!((g - w).abs() <= F64_ALLOWANCE * w.abs().max(1.0), "{d}: {got:?} {want:?}");
                }
            }
        }
    }
}

#[test]
fn the_linear_reference_follows_coincident_opaque_volumes_and_points() {
    // Closed forms by hand. Two coincident volumes over [0, 2] of α = 1 and colours 1 and 3:
    // T(z) = (1 - z/2)², and each colour c rises as (c/2)∫(1 - s/2) ds = c(z/2 - z²/8).
    let img = volume_pixel(&[
        v(0.0, 2.0, 1.0, 1.0, 0.0, 0.0),
        v(0.0, 2.0, 1.0, 3.0, 0.0, 0.0),
    ]);
    let p = pixel(&img, 0, 0, &colour_names(&img));
    for z in [0.5, 1.0, 2.0] {
        let got = linear_input_at(&p, z, true);
        let t = (1.0 - z / 2.0) * (1.0 - z / 2.0);
        assert!((got[0] - (1.0 - t)).abs() < 1e-15, "{z}: {got:?}");
        assert!(
            (got[1] - 4.0 * (z / 2.0 - z * z / 8.0)).abs() < 1e-15,
            "{z}: {got:?}"
        );
    }
    // Two coincident points of α .5 and .25, colours 1 and 2: weights 1 - .25/2 and
    // 1 - .5/2, so C = .875 + 1.5; A = 1 - .5·.75.
    let img = volume_pixel(&[
        v(1.0, 1.0, 0.5, 1.0, 0.0, 0.0),
        v(1.0, 1.0, 0.25, 2.0, 0.0, 0.0),
    ]);
    let p = pixel(&img, 0, 0, &colour_names(&img));
    let got = linear_input_at(&p, 1.0, true);
    assert!(
        (got[0] - 0.625).abs() < 1e-15 && (got[1] - 2.375).abs() < 1e-15,
        "{got:?}"
    );
    assert_eq!(linear_input_at(&p, 1.0, false)[..2], [0.0, 0.0]);
}

#[test]
fn a_pixel_already_linear_is_kept_exactly() {
    // Linear model: breakpoints 1 apart and rises of .5, .25 and .075 are far beyond what a
    // tolerance of 1e-3 lets the fit merge, so every sample survives with its own values.
    let samples = [
        v(1.0, 2.0, 0.5, 0.2, 0.1, 0.05),
        v(3.0, 3.0, 0.5, 0.3, 0.3, 0.3),
        v(4.0, 6.0, 0.3, 0.1, 0.2, 0.0),
    ];
    let img = volume_pixel(&samples);
    let o = Options {
        model: Model::Linear,
        ..options(1)
    };
    let (out, report) = compress(&img, 1e-3, &o).unwrap();
    assert_eq!(common::volumes::read_pixel(&out, 0, 0), samples.to_vec());
    assert_eq!((report.samples_in, report.samples_out), (3, 3));
}

#[test]
fn a_fog_slab_split_in_thin_samples_collapses() {
    // 200 thin exponential pieces of one slab: one curve, a handful of segments.
    let (n, len, alpha) = (200, 0.05f32, 0.02f32);
    let samples: Vec<V> = (0..n)
        .map(|i| {
            v(
                10.0 + i as f32 * len,
                10.0 + (i + 1) as f32 * len,
                alpha,
                0.01,
                0.02,
                0.03,
            )
        })
        .collect();
    let img = volume_pixel(&samples);
    let tol = 1e-3;
    let (out, report) = compress(&img, tol, &options(1)).unwrap();
    assert!(out.total_samples() < 40, "{}", out.total_samples());
    let (p, q) = pair(&img, &out, 0, 0);
    assert!(max_error(&p, &q, 16) <= tol + F64_ALLOWANCE);
    assert!(report.max_error <= tol);
}

#[test]
fn one_and_many_threads_agree_bit_for_bit() {
    let pixels: Vec<Vec<V>> = (0..24)
        .map(|i| {
            (0..(i % 7) + 1)
                .map(|k| {
                    let z = (i * 3 + k * 5) as f32 * 0.25;
                    v(
                        z,
                        z + (k % 3) as f32,
                        0.1 + 0.1 * (k % 5) as f32,
                        0.3,
                        0.2,
                        0.1,
                    )
                })
                .collect()
        })
        .collect();
    let img = volume_image(Window::new(0, 0, 5, 3), &pixels);
    let one = compress(&img, 1e-3, &options(1)).unwrap();
    let many = compress(&img, 1e-3, &options(4)).unwrap();
    assert_eq!(one, many);
}

#[test]
fn bad_tolerances_are_refused() {
    let img = volume_pixel(&[v(1.0, 2.0, 0.5, 0.1, 0.1, 0.1)]);
    for t in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = compress(&img, t, &options(1)).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{t}");
        assert!(e.message().contains("tolerance"), "{e}");
    }
}

/// The deep files of the data set (LowRes passes and the deep-id test images).
fn deep_files() -> Vec<std::path::PathBuf> {
    let Some(dir) = data_dir() else {
        return Vec::new();
    };
    let mut files = Vec::new();
    for sub in ["openexr-images/v2/LowResLeftView", "openexr-test-images"] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else {
            println!("{sub} not found: skipped");
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if name.ends_with(".exr") && name != "composited.exr" {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn real_files_shrink_as_the_tolerance_grows_and_stay_within_it() {
    for path in deep_files() {
        let bytes = std::fs::read(&path).unwrap();
        let img = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 0)
            .unwrap()
            .to_image()
            .unwrap();
        let mut last = usize::MAX;
        for tol in [1e-4, 1e-3, 1e-2, 1e-1] {
            let (out, report) = compress(&img, tol, &options(0)).unwrap();
            let n = out.total_samples();
            assert!(n <= last, "{path:?} at {tol}: {n} > {last}");
            assert!(report.max_error <= tol, "{path:?}: {report:?}");
            assert_eq!(report.samples_in as usize, img.total_samples());
            last = n;
            // An independent check on every 97th pixel.
            let w = img.window();
            for (i, (x, y)) in (w.y_min..=w.y_max)
                .flat_map(|y| (w.x_min..=w.x_max).map(move |x| (x, y)))
                .enumerate()
            {
                if i % 97 != 0 {
                    continue;
                }
                let (p, q) = pair(&img, &out, x, y);
                let err = max_error(&p, &q, 8);
                assert!(
                    err <= tol + F64_ALLOWANCE,
                    "{path:?} ({x}, {y}) at {tol}: {err}"
                );
            }
            for id in img.channels().iter().filter(|c| c.data.as_uint().is_some()) {
                assert!(out.channel(&id.name).is_some(), "{path:?} lost {}", id.name);
            }
        }
    }
}

#[test]
fn ids_come_from_the_sample_seen_most() {
    // Eight points a thousandth apart, one of them (id 42) five times the alpha of the others:
    // at tolerance .01 they merge into fewer samples, and the one that replaces id 42's point
    // carries its id, since it is seen most among those it replaces.
    let n = 8;
    let z: Vec<f32> = (0..n).map(|i| 1.0 + i as f32 * 1e-3).collect();
    let a: Vec<f32> = (0..n).map(|i| if i == 5 { 0.02 } else { 0.004 }).collect();
    let ids: Vec<u32> = (0..n).map(|i| if i == 5 { 42 } else { i as u32 }).collect();
    let img = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[n as u32],
        vec![
            Channel::float("Z", z),
            Channel::float("A", a),
            Channel::float("R", vec![0.0; n]),
            Channel::uint("id", ids.clone()),
        ],
    )
    .unwrap();
    let (out, _) = compress(&img, 0.01, &options(1)).unwrap();
    let got = out.channel("id").unwrap().data.as_uint().unwrap();
    assert!(got.iter().all(|i| ids.contains(i)), "{got:?}");
    assert!(out.total_samples() < n, "{}", out.total_samples());
    assert!(got.contains(&42), "{got:?}");
}

/// Where a pixel keeps as many samples as it had, compression saved nothing there and may
/// cost no more than f32 rounding: each of its `n` output samples rounds its alpha and colour
/// once (half an ulp, 2⁻²⁴ of a value at most the channel's scale) and is read through the
/// rounded transmittance of those in front, so the read-back values are off by at most about
/// `2n` such roundings; `4n · 2⁻²⁴` leaves room for the f64 sums on both sides.
fn rounding_allowance(n: usize) -> f64 {
    4.0 * n.max(1) as f64 * f64::from(f32::EPSILON) / 2.0
}

#[test]
fn nothing_saved_costs_nothing_on_two_point_pixels() {
    // Two points per pixel, the second rising by less than twice the tolerance in some
    // channel: a ramp from the first point could serve it, but would save no sample.
    let tol = 1e-2;
    let seconds = [0.004f32, 0.012, 0.018, 0.03, 0.2];
    let pixels: Vec<Vec<V>> = seconds
        .iter()
        .flat_map(|&a| {
            [0.0f32, 0.015, 0.5]
                .map(|c| vec![v(1.0, 1.0, 0.5, 0.4, 0.3, 0.2), v(2.0, 2.0, a, c, 0.0, c)])
        })
        .collect();
    let window = Window::new(0, 0, pixels.len() as i32 - 1, 0);
    let img = volume_image(window, &pixels);
    let (out, _) = compress(&img, tol, &options(1)).unwrap();
    let mut kept = 0;
    for x in 0..pixels.len() as i32 {
        let n = img.sample_count(x, 0);
        if out.sample_count(x, 0) < n {
            continue;
        }
        kept += 1;
        let (p, q) = pair(&img, &out, x, 0);
        let err = max_error(&p, &q, 16);
        assert!(
            err <= rounding_allowance(n),
            "pixel {x}: {err} {:?}",
            pixels[x as usize]
        );
    }
    assert!(kept >= 6, "{kept}");
}

#[test]
fn real_pixels_that_keep_every_sample_lose_only_rounding() {
    let Some(dir) = data_dir() else {
        return;
    };
    let path = dir.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let Ok(bytes) = std::fs::read(&path) else {
        println!("{path:?} not found: skipped");
        return;
    };
    let img = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 0)
        .unwrap()
        .to_image()
        .unwrap();
    let (out, _) = compress(&img, 1e-2, &options(0)).unwrap();
    let w = img.window();
    let (mut checked, mut worst) = (0, 0.0f64);
    for (i, (x, y)) in (w.y_min..=w.y_max)
        .flat_map(|y| (w.x_min..=w.x_max).map(move |x| (x, y)))
        .enumerate()
    {
        let n = img.sample_count(x, y);
        if i % 7 != 0 || n == 0 || out.sample_count(x, y) < n {
            continue;
        }
        let (p, q) = pair(&img, &out, x, y);
        let err = max_error(&p, &q, 4);
        worst = worst.max(err);
        assert!(
            err <= rounding_allowance(n),
            "({x}, {y}), {n} samples: {err}"
        );
        checked += 1;
    }
    println!("{checked} pixels kept whole, worst error {worst:e}");
    assert!(checked > 0);
}

#[test]
fn an_opaque_linear_volume_rises_straight() {
    // Under the linear model an α = 1 volume's alpha is x across it, not a step at its front.
    let img = volume_pixel(&[v(1.0, 3.0, 1.0, 0.5, 0.25, 0.125)]);
    let o = Options {
        model: Model::Linear,
        ..options(1)
    };
    let (out, report) = compress(&img, 1e-3, &o).unwrap();
    let (p, q) = pair(&img, &out, 0, 0);
    assert!(
        max_error_linear(&p, &q, 64) <= 1e-3 + F64_ALLOWANCE,
        "{out:?}"
    );
    assert!(report.max_error <= 1e-3, "{report:?}");
    assert_eq!(
        common::volumes::read_pixel(&out, 0, 0),
        vec![v(1.0, 3.0, 1.0, 0.5, 0.25, 0.125)]
    );
}
