//! Deep shadow maps from fragments: equal to the map of the equivalent deep image; lookups
//! against closed forms computed here from the raw fragments (every sample its own layer:
//! transmittances multiply; points `1 - α`; inside an exponential volume `(1 - α)^x`,
//! linear `1 - α·x`); merged maps against the product of their inputs; deep EXR round trips
//! and the C ABI's error paths.

mod common;

use common::tmp::Tmp;
use deepcut::capi::*;
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::render::{Alpha, Arrival, Compositor};
use deepcut::shadow::{Builder, ShadowMap};
use deepcut::{Channel, DeepImage, Model, Options, Window};
use std::ffi::CString;
use std::ptr::{null, null_mut};

fn model(m: Model) -> Options {
    Options {
        model: m,
        ..Options::default()
    }
}

/// A fragment: pixel, depth range (equal for a point) and R, G, B alpha.
#[derive(Clone, Copy, Debug)]
struct F {
    x: u32,
    y: u32,
    z: f32,
    zb: f32,
    a: [f32; 3],
}

/// Reproducible fragments over a `w`×`h` map: points, volumes, coincident points, opaque
/// ones; mono unless `coloured`.
fn fragments(n: usize, w: u32, h: u32, coloured: bool, seed: u64) -> Vec<F> {
    let mut s = seed;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n)
        .map(|i| {
            let x = (next() * w as f32) as u32 % w;
            let y = (next() * h as f32) as u32 % h;
            let z = if i % 6 == 0 { 4.0 } else { next() * 10.0 };
            let zb = if i % 2 == 0 { z } else { z + next() * 3.0 };
            let mono = next();
            let mut a = if coloured {
                [next(), next(), next()]
            } else {
                [mono; 3]
            };
            if i % 11 == 5 {
                a[0] = 1.0;
                if !coloured {
                    a = [1.0; 3];
                }
            }
            F { x, y, z, zb, a }
        })
        .collect()
}

fn alpha(f: &F, coloured: bool) -> Alpha {
    if coloured {
        Alpha::Rgb(f.a)
    } else {
        Alpha::Mono(f.a[0])
    }
}

fn build(frags: &[F], w: u32, h: u32, coloured: bool) -> Builder {
    let mut b = Builder::new(w, h, coloured).unwrap();
    for f in frags {
        b.add_volume(f.x, f.y, f.z, f.zb, alpha(f, coloured))
            .unwrap();
    }
    b
}

/// The deep image a renderer would write for the same fragments, pixel by pixel in arrival
/// order (unsorted), with colour channels the map must drop.
fn equivalent_image(frags: &[F], w: u32, h: u32, coloured: bool) -> DeepImage {
    let mut per: Vec<Vec<F>> = vec![Vec::new(); (w * h) as usize];
    for f in frags {
        per[(f.y * w + f.x) as usize].push(*f);
    }
    let counts: Vec<u32> = per.iter().map(|p| p.len() as u32).collect();
    let all: Vec<F> = per.into_iter().flatten().collect();
    let col = |name: &str, g: &dyn Fn(&F) -> f32| Channel::float(name, all.iter().map(g).collect());
    let mut channels = vec![
        col("Z", &|f| f.z),
        col("ZBack", &|f| f.zb),
        col("R", &|f| f.a[0] * 0.5),
    ];
    if coloured {
        channels.push(col("AR", &|f| f.a[0]));
        channels.push(col("AG", &|f| f.a[1]));
        channels.push(col("AB", &|f| f.a[2]));
    } else {
        channels.push(col("A", &|f| f.a[0]));
    }
    DeepImage::new(Window::from_origin(0, 0, w, h).unwrap(), &counts, channels).unwrap()
}

/// The closed form: the product over the pixel's fragments of each one's transmittance at
/// `z`, per lane, in f64 from the f32 inputs, with `powf` (not the library's `exp(log1p)`).
fn reference(frags: &[F], m: Model, x: u32, y: u32, z: f32) -> [f64; 3] {
    let mut t = [1.0f64; 3];
    for f in frags.iter().filter(|f| f.x == x && f.y == y) {
        for (l, tl) in t.iter_mut().enumerate() {
            let a = f64::from(f.a[l]);
            *tl *= if z < f.z {
                1.0
            } else if z >= f.zb {
                1.0 - a
            } else {
                let frac = (f64::from(z) - f64::from(f.z)) / (f64::from(f.zb) - f64::from(f.z));
                match m {
                    Model::Exponential => (1.0 - a).powf(frac),
                    Model::Linear => 1.0 - a * frac,
                }
            };
        }
    }
    t
}

fn close(got: [f64; 3], want: [f64; 3], tol: f64, what: &str) {
    for l in 0..3 {
        assert!(
            (got[l] - want[l]).abs() <= tol,
            "{what}: {got:?} vs {want:?} (tolerance {tol:e})"
        );
    }
}

/// Depths from before every fragment to behind them all, through many volumes.
fn depths() -> impl Iterator<Item = f32> {
    (-2..=56).map(|k| k as f32 * 0.25)
}

#[test]
fn fragments_give_the_map_of_the_equivalent_deep_image() {
    for coloured in [false, true] {
        for m in [Model::Exponential, Model::Linear] {
            let frags = fragments(120, 4, 3, coloured, 11 + coloured as u64);
            let from_fragments = build(&frags, 4, 3, coloured).finish(&model(m)).unwrap();
            let from_image =
                ShadowMap::from_image(&equivalent_image(&frags, 4, 3, coloured), &model(m))
                    .unwrap();
            assert_eq!(from_fragments, from_image, "coloured {coloured}, {m:?}");
        }
    }
}

#[test]
fn fragment_maps_match_the_closed_form_at_every_depth() {
    for coloured in [false, true] {
        for m in [Model::Exponential, Model::Linear] {
            let frags = fragments(90, 3, 2, coloured, 5 + coloured as u64);
            let map = build(&frags, 3, 2, coloured).finish(&model(m)).unwrap();
            for y in 0..2 {
                for x in 0..3 {
                    // Tidying splits overlapping volumes and merges coincident points into
                    // samples stored as f32: each stored alpha is within 2⁻²⁴ of its exact
                    // value, so with k stored samples in the pixel the product is within
                    // k·2⁻²⁴ (every factor in [0, 1]), f64 rounding far below. Overlapping
                    // linear volumes are quadratic, stored as linear spans within the
                    // options' proven tolerance (exponential ones are closed under it).
                    let k = map.image().sample_count(x, y) as f64;
                    let shape = match m {
                        Model::Linear => map.options().tolerance,
                        Model::Exponential => 0.0,
                    };
                    for z in depths() {
                        close(
                            map.transmittance(x, y, z).unwrap(),
                            reference(&frags, m, x as u32, y as u32, z),
                            shape + (k + 1.0) * f64::from(f32::EPSILON) / 2.0,
                            &format!("{m:?} coloured {coloured} ({x}, {y}) z={z}"),
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn lookups_before_inside_and_after_volumes_follow_the_model() {
    // A point of α = .5 at 1, then a volume over [2, 6] of α = 7/16 (1 - α = (3/4)²), then
    // a point of α = .75 at 8. Every value below is exact in binary or a one-rounding root.
    let frags = [
        F {
            x: 0,
            y: 0,
            z: 1.0,
            zb: 1.0,
            a: [0.5; 3],
        },
        F {
            x: 0,
            y: 0,
            z: 2.0,
            zb: 6.0,
            a: [0.4375; 3],
        },
        F {
            x: 0,
            y: 0,
            z: 8.0,
            zb: 8.0,
            a: [0.75; 3],
        },
    ];
    let e = build(&frags, 1, 1, false)
        .finish(&model(Model::Exponential))
        .unwrap();
    let l = build(&frags, 1, 1, false)
        .finish(&model(Model::Linear))
        .unwrap();
    let cases_e = [
        (0.5, 1.0),
        (1.0, 0.5),
        (2.0, 0.5),
        (3.0, 0.5 * 0.75f64.sqrt()), // x = 1/4: (3/4)^(2/4)
        (4.0, 0.375),                // x = 1/2: T·(1-α)^(1/2) = .5·.75
        (6.0, 0.5 * 0.5625),
        (7.0, 0.28125),
        (8.0, 0.28125 * 0.25),
        (f32::INFINITY, 0.28125 * 0.25),
    ];
    let cases_l = [
        (0.5, 1.0),
        (3.0, 0.5 * (1.0 - 0.4375 / 4.0)),
        (4.0, 0.5 * (1.0 - 0.4375 / 2.0)),
        (5.0, 0.5 * (1.0 - 0.4375 * 0.75)),
        (6.0, 0.5 * 0.5625),
        (8.0, 0.28125 * 0.25),
    ];
    // The exponential root goes through exp(x·log1p(-α)): a few ulps of 1.
    for (z, want) in cases_e {
        close(
            e.transmittance(0, 0, z).unwrap(),
            [want; 3],
            4e-16,
            "exponential",
        );
    }
    for (z, want) in cases_l {
        close(
            l.transmittance(0, 0, z).unwrap(),
            [want; 3],
            2e-16,
            "linear",
        );
    }
    // Outside the window nothing is in the way.
    close(
        e.transmittance(-1, 0, 9.0).unwrap(),
        [1.0; 3],
        0.0,
        "outside",
    );
}

#[test]
fn coloured_fragments_filter_per_channel() {
    let mut b = Builder::new(1, 1, true).unwrap();
    b.add(0, 0, 2.0, Alpha::Rgb([1.0, 0.0, 0.5])).unwrap();
    b.add_volume(0, 0, 3.0, 5.0, Alpha::Rgb([0.0, 0.75, 0.4375]))
        .unwrap();
    b.add(0, 0, 2.0, Alpha::Mono(0.5)).unwrap();
    let m = b.finish(&Options::default()).unwrap();
    // Before the volume: R blocked, G halved, B quartered.
    assert_eq!(m.transmittance(0, 0, 2.5).unwrap(), [0.0, 0.5, 0.25]);
    // Half way through it: G by (1/4)^(1/2), B by (9/16)^(1/2).
    close(
        m.transmittance(0, 0, 4.0).unwrap(),
        [0.0, 0.25, 0.1875],
        2e-16,
        "coloured volume",
    );
    // A coloured fragment in a mono builder is refused.
    let mut mono = Builder::new(1, 1, false).unwrap();
    assert!(mono.add(0, 0, 1.0, Alpha::Rgb([0.1, 0.2, 0.3])).is_err());
}

#[test]
fn bad_fragments_are_refused() {
    let mut b = Builder::new(2, 2, false).unwrap();
    assert!(b.add(2, 0, 1.0, Alpha::Mono(0.5)).is_err());
    assert!(b.add(0, 0, f32::NAN, Alpha::Mono(0.5)).is_err());
    assert!(b.add(0, 0, 1.0, Alpha::Mono(1.5)).is_err());
    assert!(b.add(0, 0, 1.0, Alpha::Mono(f32::NAN)).is_err());
    assert!(b.add_volume(0, 0, 2.0, 1.0, Alpha::Mono(0.5)).is_err());
    let m = b.finish(&Options::default()).unwrap();
    assert_eq!(m.image().total_samples(), 0);
    assert!(m.transmittance(0, 0, f32::NAN).is_err());
    assert!(m.filtered(f64::NAN, 0.0, 1.0).is_err());
}

#[test]
fn merged_maps_are_the_product_of_their_inputs() {
    for (seed, coloured) in [(21, false), (22, true), (23, false)] {
        let (fa, fb, fc) = (
            fragments(40, 3, 3, coloured, seed),
            fragments(50, 3, 3, coloured, seed + 100),
            fragments(30, 3, 3, coloured, seed + 200),
        );
        let o = Options::default();
        let maps: Vec<ShadowMap> = [&fa, &fb, &fc]
            .iter()
            .map(|f| build(f, 3, 3, coloured).finish(&o).unwrap())
            .collect();
        let merged = ShadowMap::merge(&[&maps[0], &maps[1], &maps[2]], &o).unwrap();
        for y in 0..3 {
            for x in 0..3 {
                // Exponential volumes are closed under merging: the merged map differs from
                // the exact product only by storing its samples' alphas as f32 (≤ 2⁻²⁴ each,
                // k samples in the merged pixel; every factor in [0, 1]) plus the same for
                // the inputs' tidied samples (≤ 120 fragments split at most 3 ways).
                let k = merged.image().sample_count(x, y) as f64;
                let tol = (k + 3.0 * 120.0) * f64::from(f32::EPSILON) / 2.0;
                for z in depths() {
                    let mut want = [1.0f64; 3];
                    for f in [&fa, &fb, &fc] {
                        let t = reference(f, Model::Exponential, x as u32, y as u32, z);
                        want.iter_mut().zip(t).for_each(|(w, t)| *w *= t);
                    }
                    close(
                        merged.transmittance(x, y, z).unwrap(),
                        want,
                        tol,
                        &format!("merge ({x}, {y}) z={z}"),
                    );
                }
            }
        }
    }
}

#[test]
fn many_lookups_at_once_equal_single_lookups() {
    let frags = fragments(200, 8, 8, true, 31);
    let map = build(&frags, 8, 8, true)
        .finish(&Options {
            threads: 2,
            ..Options::default()
        })
        .unwrap();
    let queries: Vec<(i32, i32, f32)> = (0..10_000)
        .map(|i| (i % 10 - 1, (i / 10) % 10 - 1, (i % 53) as f32 * 0.25))
        .collect();
    let mut out = vec![[0.0; 3]; queries.len()];
    map.transmittance_many(&queries, &mut out).unwrap();
    for (q, o) in queries.iter().zip(&out) {
        assert_eq!(*o, map.transmittance(q.0, q.1, q.2).unwrap());
    }
    let mut short = vec![[0.0; 3]; 3];
    assert!(map.transmittance_many(&queries, &mut short).is_err());
}

#[test]
fn a_recording_compositor_gives_the_map_of_its_fragments() {
    let frags = fragments(60, 2, 2, false, 41);
    let mut c = Compositor::new(2, 2, 1, &["R"], Arrival::Unsorted, true).unwrap();
    for (i, f) in frags.iter().enumerate() {
        // Holdouts occlude the light like elements.
        c.add(
            f.x,
            f.y,
            0,
            0,
            f.z,
            &[0.25],
            Alpha::Mono(f.a[0]),
            i % 3 == 0,
        )
        .unwrap();
    }
    let points: Vec<F> = frags.iter().map(|f| F { zb: f.z, ..*f }).collect();
    let want = build(&points, 2, 2, false)
        .finish(&Options::default())
        .unwrap();
    let got = ShadowMap::from_compositor(&c, &Options::default()).unwrap();
    assert!(got.image().channel("A").is_some() && got.image().channel("AR").is_none());
    for y in 0..2 {
        for x in 0..2 {
            for z in depths() {
                // The same fragments in another order per pixel: the tidied coincident groups
                // may round differently, a few f32 ulps of each stored alpha.
                let k = want.image().sample_count(x, y) as f64;
                close(
                    got.transmittance(x, y, z).unwrap(),
                    want.transmittance(x, y, z).unwrap(),
                    (k + 1.0) * f64::from(f32::EPSILON),
                    "compositor",
                );
            }
        }
    }
    let plain = Compositor::new(2, 2, 1, &[], Arrival::FrontToBack, false).unwrap();
    assert!(ShadowMap::from_compositor(&plain, &Options::default()).is_err());
}

#[test]
fn maps_written_as_deep_exr_read_back_with_identical_lookups() {
    let tmp = Tmp::new("shadow-exr");
    for coloured in [false, true] {
        for m in [Model::Exponential, Model::Linear] {
            let frags = fragments(80, 3, 2, coloured, 51);
            let map = build(&frags, 3, 2, coloured).finish(&model(m)).unwrap();
            let path = tmp.file(&format!("map-{coloured}-{m:?}.exr"));
            write_deep(&path, map.image(), &WriteOptions::default()).unwrap();
            let back = read_deep(&path, PartSelector::FirstDeep).unwrap();
            let names: Vec<&str> = back.channels().iter().map(|c| c.name.as_str()).collect();
            if coloured {
                assert!(names.contains(&"AR") && names.contains(&"AG") && names.contains(&"AB"));
            } else {
                assert!(names.contains(&"A"));
            }
            // The file does not record the model: the reader passes the one it was made with.
            let read = ShadowMap::from_visibility(back, &model(m)).unwrap();
            for y in 0..2 {
                for x in 0..3 {
                    for z in depths() {
                        assert_eq!(
                            read.transmittance(x, y, z).unwrap(),
                            map.transmittance(x, y, z).unwrap()
                        );
                    }
                }
            }
        }
    }
}

/// A mono 2×2 map of `n` reproducible fragments, written as a deep EXR in `tmp` and read back
/// through the C ABI: the map, and the image read and the C map made from it (both for the
/// caller to free).
unsafe fn c_map(
    tmp: &Tmp,
    n: usize,
    seed: u64,
) -> (ShadowMap, *mut DeepcutImage, *mut DeepcutShadowMap) {
    use DeepcutStatus::*;
    let map = build(&fragments(n, 2, 2, false, seed), 2, 2, false)
        .finish(&Options::default())
        .unwrap();
    let path = CString::new(tmp.file("map.exr")).unwrap();
    write_deep(
        path.to_str().unwrap(),
        map.image(),
        &WriteOptions::default(),
    )
    .unwrap();
    let mut img: *mut DeepcutImage = null_mut();
    let mut m: *mut DeepcutShadowMap = null_mut();
    unsafe {
        assert_eq!(
            deepcut_read_exr(path.as_ptr(), null(), -1, 0, null_mut(), &mut img),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(
            deepcut_shadow_from_visibility(img, null(), &mut m),
            DEEPCUT_STATUS_OK
        );
    }
    (map, img, m)
}

#[test]
fn the_c_functions_refuse_bad_arguments_with_a_status() {
    use DeepcutStatus::*;
    let tmp = Tmp::new("shadow-capi");
    unsafe {
        let (map, img, mut m) = c_map(&tmp, 30, 61);
        let mut from_image: *mut DeepcutShadowMap = null_mut();
        assert_eq!(
            deepcut_shadow_from_image(img, null(), &mut from_image),
            DEEPCUT_STATUS_OK
        );
        let mut rgb = [7.0f64; 3];
        assert_eq!(
            deepcut_shadow_transmittance(m, 1, 1, 6.0, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(rgb, map.transmittance(1, 1, 6.0).unwrap());
        assert_eq!(
            deepcut_shadow_filtered(m, 1.0, 1.0, 6.0, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(rgb, map.filtered(1.0, 1.0, 6.0).unwrap());

        // NULL handles and outputs, NaN depth, non-finite coordinates.
        rgb = [7.0; 3];
        assert_eq!(
            deepcut_shadow_transmittance(null(), 0, 0, 1.0, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_transmittance(m, 0, 0, 1.0, null_mut()),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_transmittance(m, 0, 0, f32::NAN, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_INVALID_VALUE
        );
        assert_eq!(
            deepcut_shadow_filtered(m, f64::INFINITY, 0.0, 1.0, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_INVALID_VALUE
        );
        assert_eq!(rgb, [7.0; 3], "outputs are written only on success");
        assert_eq!(
            deepcut_shadow_from_image(null(), null(), &mut m),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_from_image(img, null(), null_mut()),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        let bad = DeepcutOptions {
            model: 9,
            ..DeepcutOptions::default()
        };
        let mut unused: *mut DeepcutShadowMap = null_mut();
        assert_eq!(
            deepcut_shadow_from_image(img, &bad, &mut unused),
            DEEPCUT_STATUS_INVALID_ARGUMENT
        );
        assert!(unused.is_null());

        // Merging: none, a NULL array, a NULL member; then two.
        assert_eq!(
            deepcut_shadow_merge(null(), 0, null(), &mut unused),
            DEEPCUT_STATUS_INVALID_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_merge(null(), 2, null(), &mut unused),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        let with_null = [m.cast_const(), null()];
        assert_eq!(
            deepcut_shadow_merge(with_null.as_ptr(), 2, null(), &mut unused),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        let two = [m.cast_const(), from_image.cast_const()];
        let mut merged: *mut DeepcutShadowMap = null_mut();
        assert_eq!(
            deepcut_shadow_merge(two.as_ptr(), 2, null(), &mut merged),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(
            deepcut_shadow_transmittance(merged, 0, 0, 20.0, rgb.as_mut_ptr()),
            DEEPCUT_STATUS_OK
        );
        let t = map.transmittance(0, 0, 20.0).unwrap()[0];
        // Two copies of one map multiply: t², up to the f32 storage argued above.
        assert!((rgb[0] - t * t).abs() <= 64.0 * f64::from(f32::EPSILON));

        // Many lookups: NULL inputs with a count, NaN anywhere writes nothing.
        let (xs, ys, zs) = ([0i32, 1], [1i32, 0], [3.0f32, f32::NAN]);
        let mut out = [9.0f64; 6];
        assert_eq!(
            deepcut_shadow_lookup_many(m, null(), ys.as_ptr(), zs.as_ptr(), 2, out.as_mut_ptr()),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_lookup_many(
                m,
                xs.as_ptr(),
                ys.as_ptr(),
                zs.as_ptr(),
                2,
                out.as_mut_ptr()
            ),
            DEEPCUT_STATUS_INVALID_VALUE
        );
        assert_eq!(out, [9.0; 6]);
        assert_eq!(
            deepcut_shadow_lookup_many(
                m,
                xs.as_ptr(),
                ys.as_ptr(),
                zs.as_ptr(),
                1,
                out.as_mut_ptr()
            ),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(out[..3], map.transmittance(0, 1, 3.0).unwrap());
        assert_eq!(
            deepcut_shadow_lookup_many(m, null(), null(), null(), 0, null_mut()),
            DEEPCUT_STATUS_OK
        );

        // Window and image copy.
        let mut w = DeepcutWindow::default();
        assert_eq!(deepcut_shadow_window(m, &mut w), DEEPCUT_STATUS_OK);
        assert_eq!((w.x_min, w.y_min, w.x_max, w.y_max), (0, 0, 1, 1));
        assert_eq!(
            deepcut_shadow_window(m, null_mut()),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        let mut copy: *mut DeepcutImage = null_mut();
        assert_eq!(deepcut_shadow_image(m, &mut copy), DEEPCUT_STATUS_OK);
        let mut n = 0u64;
        assert_eq!(deepcut_image_total_samples(copy, &mut n), DEEPCUT_STATUS_OK);
        assert_eq!(n as usize, map.image().total_samples());

        // A compositor that does not record cannot make a map.
        let mut c: *mut DeepcutCompositor = null_mut();
        assert_eq!(
            deepcut_compositor_new(2, 2, 1, null(), 0, 0, 0, &mut c),
            DEEPCUT_STATUS_OK
        );
        assert_eq!(
            deepcut_shadow_from_compositor(c, null(), &mut unused),
            DEEPCUT_STATUS_INVALID_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_from_compositor(null(), null(), &mut unused),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );

        deepcut_compositor_free(c);
        deepcut_image_free(copy);
        deepcut_shadow_free(merged);
        deepcut_shadow_free(from_image);
        deepcut_shadow_free(m);
        deepcut_shadow_free(null_mut());
        deepcut_image_free(img);
    }
}

/// Every depth where a lookup of `map` at (x, y) changes shape (its samples' fronts and
/// backs, and the f32 neighbours of each), and a uniform grid between them.
fn dense_depths(map: &ShadowMap, x: i32, y: i32) -> Vec<f32> {
    let img = map.image();
    let r = img.samples_at(x, y);
    let mut zs: Vec<f32> = (0..=2000).map(|k| k as f32 * 0.007 - 1.0).collect();
    for name in ["Z", "ZBack"] {
        if let Some(c) = img.float(name) {
            for &z in &c[r.clone()] {
                let up = next_up(z);
                let down = if z > 0.0 {
                    f32::from_bits(z.to_bits() - 1)
                } else {
                    z - 1e-6
                };
                zs.extend([down, z, up]);
            }
        }
    }
    zs
}

/// The next f32 above `z` (finite, not -0).
fn next_up(z: f32) -> f32 {
    if z >= 0.0 {
        f32::from_bits(z.to_bits() + 1)
    } else {
        f32::from_bits(z.to_bits() - 1)
    }
}

/// True when some sample of the map at (x, y) is a volume starting at `z` with an alpha
/// lane of 1.
fn opaque_front(map: &ShadowMap, x: i32, y: i32, z: f32) -> bool {
    let img = map.image();
    let (zs, zb) = (img.float("Z").unwrap(), img.float("ZBack"));
    let alphas: Vec<&[f32]> = ["A", "AR", "AG", "AB"]
        .iter()
        .filter_map(|n| img.float(n))
        .collect();
    img.samples_at(x, y)
        .any(|i| zs[i] == z && zb.is_some_and(|b| b[i] > z) && alphas.iter().any(|a| a[i] == 1.0))
}

/// Compresses the map of reproducible fragments to `tol` and returns the largest excess of a
/// lookup's error over `tol` on a dense depth grid (0 when within), with the report.
fn compression_excess(coloured: bool, m: Model, tol: f64) -> (f64, deepcut::Reduction) {
    let frags = fragments(400, 2, 2, coloured, 71 + coloured as u64);
    let map = build(&frags, 2, 2, coloured).finish(&model(m)).unwrap();
    let (small, report) = map.compress(tol).unwrap();
    assert_eq!(small.options().model, Model::Linear);
    assert_eq!(report.samples_in as usize, map.image().total_samples());
    assert_eq!(report.samples_out as usize, small.image().total_samples());
    assert!(report.max_error <= tol, "{report:?}");
    let mut worst = 0.0f64;
    for y in 0..2 {
        for x in 0..2 {
            for z in dense_depths(&map, x, y) {
                let (a, b) = (
                    map.transmittance(x, y, z).unwrap(),
                    small.transmittance(x, y, z).unwrap(),
                );
                // At the front of an opaque exponential volume the transmittance jumps just
                // behind the front: there the compressed map may hold the value from behind
                // (a point at the front).
                let behind = map.transmittance(x, y, next_up(z)).unwrap();
                let jump = opaque_front(&map, x, y, z);
                for l in 0..3 {
                    // The compressor verifies τ on the accumulated alpha, T = 1 - v; the two
                    // lookups each add f64 rounding of at most a few hundred factors (≤ 1e-13),
                    // far below the 1e-12 allowed on top.
                    let (off, off_behind) = ((b[l] - a[l]).abs(), (b[l] - behind[l]).abs());
                    if !(off <= tol + 1e-12 || (jump && off_behind <= tol + 1e-12)) {
                        worst = worst.max(off - tol);
                    }
                }
            }
        }
    }
    (worst, report)
}

#[test]
fn compressed_maps_stay_within_the_tolerance_at_every_depth() {
    for coloured in [false, true] {
        for m in [Model::Exponential, Model::Linear] {
            for tol in [1e-2, 1e-4] {
                let (excess, report) = compression_excess(coloured, m, tol);
                assert_eq!(excess, 0.0, "{m:?} coloured {coloured} τ={tol}: {report:?}");
                if tol == 1e-2 {
                    assert!(report.samples_out * 4 < report.samples_in, "{report:?}");
                }
            }
        }
    }
}

/// An opaque linear volume still ramps over its length: a tidied coloured map holds one
/// (R lane α = 1 over [0.36115402, 0.3613565], transmittance falling 7.7e-4 → 0), which a
/// compressor treating it as a step at its front would miss by 7.7e-4 at τ = 1e-4.
#[test]
fn compressed_coloured_linear_maps_stay_within_a_tight_tolerance() {
    let (excess, report) = compression_excess(true, Model::Linear, 1e-4);
    assert_eq!(excess, 0.0, "{report:?}");
}

#[test]
fn the_c_compression_reports_and_refuses_bad_tolerances() {
    use DeepcutStatus::*;
    let tmp = Tmp::new("shadow-capi-compress");
    unsafe {
        let (map, img, m) = c_map(&tmp, 200, 81);
        let mut small: *mut DeepcutShadowMap = null_mut();
        let mut r = DeepcutReduction::default();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                deepcut_shadow_compress(m, bad, &mut small, &mut r),
                DEEPCUT_STATUS_INVALID_ARGUMENT,
                "{bad}"
            );
            assert!(small.is_null());
        }
        assert_eq!(
            deepcut_shadow_compress(null(), 1e-3, &mut small, &mut r),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_compress(m, 1e-3, null_mut(), &mut r),
            DEEPCUT_STATUS_NULL_ARGUMENT
        );
        assert_eq!(
            deepcut_shadow_compress(m, 1e-3, &mut small, &mut r),
            DEEPCUT_STATUS_OK
        );
        let (want, report) = map.compress(1e-3).unwrap();
        assert_eq!(
            (r.samples_in, r.samples_out),
            (report.samples_in, report.samples_out)
        );
        assert_eq!(r.max_error, report.max_error);
        let mut rgb = [0.0; 3];
        for k in 0..40 {
            let z = k as f32 * 0.3;
            assert_eq!(
                deepcut_shadow_transmittance(small, 1, 0, z, rgb.as_mut_ptr()),
                DEEPCUT_STATUS_OK
            );
            assert_eq!(rgb, want.transmittance(1, 0, z).unwrap());
        }
        deepcut_shadow_free(small);
        deepcut_shadow_free(m);
        deepcut_image_free(img);
    }
}
