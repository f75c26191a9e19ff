//! Error-bounded compression: the bound on dense depth grids against an independent
//! evaluation of the input, exactness on inputs that are already linear, valid output, real
//! files, and refusal of bad tolerances.

mod common;

use common::accumulate::{colour_names, max_error, pixel, Pixel};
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
    let (out, report) = compress(img, tol, &options(1)).unwrap();
    assert_valid(&out);
    let (p, q) = pair(img, &out, 0, 0);
    let err = max_error(&p, &q, 64);
    prop_assert!(err <= tol + F64_ALLOWANCE, "error {err} > {tol}: {out:?}");
    // The report is the verified bound, so the measurement never exceeds it.
    prop_assert!(
        err <= report.max_error + F64_ALLOWANCE,
        "{err} > {report:?}"
    );
    prop_assert!(report.max_error <= tol, "{report:?}");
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
