//! Properties on random pixels, checked against the exact rational oracle in tests/common:
//! merge and cutout values, the ADD identity, commutativity, order independence under the
//! symmetric policy, merging with an empty image, and thread-count independence.

mod common;

use common::oracle::{self, Policy, Sample};
use common::{image, S};
use deepcut::{
    cutout, cutout_deep, flatten, merge, merge_flat, tidy, Coincidence, DeepImage, FlatImage,
    Model, Options, Window,
};
use proptest::prelude::*;

const W: i32 = 3;
const H: i32 = 2;

fn window() -> Window {
    Window::new(0, 0, W - 1, H - 1)
}

/// Depths from a small set, so that coincidences are common, or anywhere in [0, 8).
fn depth() -> impl Strategy<Value = f32> {
    prop_oneof![(0u8..4).prop_map(f32::from), 0.0f32..8.0]
}

/// Alpha 0, 1, or anything between.
fn alpha() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1.0f32), 0.0f32..=1.0]
}

fn sample() -> impl Strategy<Value = S> {
    (depth(), alpha(), 0.0f32..2.0, 0.0f32..2.0, 0.0f32..2.0).prop_map(|(z, a, r, g, b)| S {
        z,
        a,
        rgb: [r, g, b],
    })
}

fn pixels() -> impl Strategy<Value = Vec<Vec<S>>> {
    proptest::collection::vec(proptest::collection::vec(sample(), 0..5), (W * H) as usize)
}

fn img(p: &[Vec<S>]) -> DeepImage {
    image(window(), p)
}

fn policy_opts(p: Policy) -> Options {
    Options {
        coincidence: match p {
            Policy::Ordered => Coincidence::Ordered,
            Policy::Midpoint => Coincidence::Midpoint,
        },
        model: Model::Linear,
        ..Options::default()
    }
}

/// The oracle's samples of pixel `p` of `inputs` (pixels, holdout?).
fn oracle_samples(inputs: &[(&[Vec<S>], bool)], p: usize) -> Vec<Sample> {
    let mut out = Vec::new();
    for (k, (px, holdout)) in inputs.iter().enumerate() {
        for (i, s) in px[p].iter().enumerate() {
            out.push(Sample {
                z: s.z,
                a: s.a,
                c: s.rgb.to_vec(),
                input: k,
                index: i,
                holdout: *holdout,
            });
        }
    }
    out
}

/// Checks R, G, B, A of `got` against the oracle on every pixel.
fn check_against_oracle(got: &FlatImage, inputs: &[(&[Vec<S>], bool)], policy: Policy) {
    check_with(got, inputs, policy, oracle::tolerance)
}

/// As [`check_against_oracle`], with the bound for results that were stored as deep samples.
fn check_stored(got: &FlatImage, inputs: &[(&[Vec<S>], bool)], policy: Policy) {
    check_with(got, inputs, policy, oracle::tolerance_stored)
}

fn check_with(
    got: &FlatImage,
    inputs: &[(&[Vec<S>], bool)],
    policy: Policy,
    bound: fn(f64, f64) -> f64,
) {
    for p in 0..(W * H) as usize {
        let (x, y) = ((p as i32) % W, (p as i32) / W);
        let exact = oracle::flat(oracle_samples(inputs, p), policy, 3);
        let px = got.pixel(x, y);
        for (c, want) in exact.colour.iter().chain([&exact.alpha]).enumerate() {
            let tol = bound(*want, exact.magnitude);
            let d = (f64::from(px[c]) - want).abs();
            assert!(
                d <= tol,
                "pixel {p} channel {c}: {} vs {want} (tol {tol})",
                px[c]
            );
        }
    }
}

fn max_gap(a: &FlatImage, b: &FlatImage) -> f32 {
    a.data()
        .iter()
        .zip(b.data())
        .filter(|(x, y)| x.is_finite() || y.is_finite())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn merge_matches_the_exact_oracle(a in pixels(), b in pixels(), c in pixels()) {
        for policy in [Policy::Ordered, Policy::Midpoint] {
            let o = policy_opts(policy);
            let got = merge_flat(&[&img(&a), &img(&b), &img(&c)], &o).unwrap();
            check_against_oracle(&got, &[(&a, false), (&b, false), (&c, false)], policy);
            // The deep merge flattens to the same values.
            let deep = merge(&[&img(&a), &img(&b), &img(&c)], &o).unwrap();
            check_stored(&flatten(&deep, &o).unwrap(), &[(&a, false), (&b, false), (&c, false)], policy);
        }
    }

    #[test]
    fn cutouts_match_the_exact_oracle(a in pixels(), h1 in pixels(), h2 in pixels()) {
        for policy in [Policy::Ordered, Policy::Midpoint] {
            let o = policy_opts(policy);
            let got = cutout(&img(&a), &[&img(&h1), &img(&h2)], &o).unwrap();
            check_against_oracle(&got, &[(&a, false), (&h1, true), (&h2, true)], policy);
        }
    }

    #[test]
    fn cutouts_add_up_to_the_merge(a in pixels(), b in pixels(), c in pixels()) {
        // Each of the four results is within the oracle bound of its exact value, and the
        // exact values satisfy the identity, so the gap is at most the sum of four bounds;
        // every bound here is below 2⁻²⁴·4 + 1e-13, so 1e-6 holds with room.
        let (a, b, c) = (img(&a), img(&b), img(&c));
        let o = Options::default();
        let merged = merge_flat(&[&a, &b, &c], &o).unwrap();
        let parts = [
            cutout(&a, &[&b, &c], &o).unwrap(),
            cutout(&b, &[&a, &c], &o).unwrap(),
            cutout(&c, &[&a, &b], &o).unwrap(),
        ];
        for (i, m) in merged.data().iter().enumerate() {
            if i % 5 == 4 { continue; } // Z is not additive
            let sum: f32 = parts.iter().map(|p| p.data()[i]).sum();
            prop_assert!((sum - m).abs() <= 1e-6, "{sum} vs {m}");
        }
    }

    #[test]
    fn symmetric_merge_is_commutative(a in pixels(), b in pixels()) {
        // Within the oracle bound: sums of the same terms in another order.
        for model in [Model::Linear, Model::Exponential] {
            let o = Options { model, ..Options::default() };
            let ab = merge_flat(&[&img(&a), &img(&b)], &o).unwrap();
            let ba = merge_flat(&[&img(&b), &img(&a)], &o).unwrap();
            prop_assert!(max_gap(&ab, &ba) <= 4e-7, "{}", max_gap(&ab, &ba));
        }
    }

    #[test]
    fn symmetric_policy_ignores_stored_order(a in pixels(), b in pixels()) {
        let reversed: Vec<Vec<S>> = a.iter().map(|p| p.iter().rev().copied().collect()).collect();
        for model in [Model::Linear, Model::Exponential] {
            let o = Options { model, ..Options::default() };
            let x = merge_flat(&[&img(&a), &img(&b)], &o).unwrap();
            let y = merge_flat(&[&img(&reversed), &img(&b)], &o).unwrap();
            prop_assert!(max_gap(&x, &y) <= 4e-7, "{}", max_gap(&x, &y));
        }
    }

    #[test]
    fn merging_with_an_empty_image_is_tidy(a in pixels()) {
        let empty = image(Window::EMPTY, &[]);
        for c in [Coincidence::Symmetric, Coincidence::Midpoint, Coincidence::Ordered] {
            let o = Options { coincidence: c, ..Options::default() };
            let a = img(&a);
            prop_assert_eq!(merge(&[&a, &empty], &o).unwrap(), tidy(&a, &o).unwrap());
        }
    }

    #[test]
    fn deep_cutouts_flatten_to_flat_cutouts(a in pixels(), h in pixels()) {
        // The deep result stores f32 samples; re-flattening ≤ 5 of them adds at most a few
        // f32 roundings of values ≤ 2·5: 1e-5 is a loose bound on that.
        let (a, h) = (img(&a), img(&h));
        let o = Options::default();
        let deep = flatten(&cutout_deep(&a, &[&h], &o).unwrap(), &o).unwrap();
        let flat = cutout(&a, &[&h], &o).unwrap();
        for (i, (x, y)) in deep.data().iter().zip(flat.data()).enumerate() {
            if i % 5 == 4 { continue; }
            prop_assert!((x - y).abs() <= 1e-5, "{x} vs {y}");
        }
    }

    #[test]
    fn deep_cutouts_add_up_to_the_merge_at_every_depth(a in pixels(), b in pixels(), zc in 0.0f32..8.0) {
        // The accumulated functions at depth zc are the flatten of what lies at or in front
        // of zc (seed §1). The deep cutouts' functions add up to the merge's there too.
        let o = Options::default();
        let (ia, ib) = (img(&a), img(&b));
        let cut_ab = cutout_deep(&ia, &[&ib], &o).unwrap();
        let cut_ba = cutout_deep(&ib, &[&ia], &o).unwrap();
        let front = |p: &[Vec<S>]| -> Vec<Vec<S>> {
            p.iter().map(|px| px.iter().filter(|s| s.z <= zc).copied().collect()).collect()
        };
        let merged = merge_flat(&[&img(&front(&a)), &img(&front(&b))], &o).unwrap();
        let parts = [&cut_ab, &cut_ba].map(|d| {
            let px: Vec<Vec<S>> = (0..W * H)
                .map(|p| {
                    let (x, y) = (p % W, p / W);
                    let r = d.samples_at(x, y);
                    let ch = |n: &str| d.float(n).unwrap()[r.clone()].to_vec();
                    let (z, al, rr, g, bb) = (ch("Z"), ch("A"), ch("R"), ch("G"), ch("B"));
                    (0..z.len())
                        .map(|i| S { z: z[i], a: al[i], rgb: [rr[i], g[i], bb[i]] })
                        .filter(|s| s.z <= zc)
                        .collect()
                })
                .collect();
            flatten(&img(&px), &o).unwrap()
        });
        for y in 0..H {
            for x in 0..W {
                for ch in ["R", "G", "B", "A"] {
                    let sum = parts[0].value(x, y, ch).unwrap() + parts[1].value(x, y, ch).unwrap();
                    let want = merged.value(x, y, ch).unwrap();
                    // Stored f32 samples re-flattened (≤ 10 of values ≤ 2): 1e-5.
                    prop_assert!((sum - want).abs() <= 1e-5, "{ch} at {zc}: {sum} vs {want}");
                }
            }
        }
    }

    #[test]
    fn thread_count_does_not_change_a_bit(a in pixels(), b in pixels()) {
        let (a, b) = (img(&a), img(&b));
        let one = Options { threads: 1, ..Options::default() };
        let two = Options { threads: 2, ..Options::default() };
        prop_assert_eq!(merge(&[&a, &b], &one).unwrap(), merge(&[&a, &b], &two).unwrap());
        prop_assert_eq!(cutout(&a, &[&b], &one).unwrap(), cutout(&a, &[&b], &two).unwrap());
    }
}

#[test]
fn thread_count_does_not_change_a_bit_on_a_large_image() {
    // Enough rows that two threads really split the work.
    let w = Window::new(0, 0, 63, 63);
    let pixels: Vec<Vec<S>> = (0..64 * 64)
        .map(|p| {
            (0..(p % 7))
                .map(|k| S {
                    z: ((p * 31 + k * 17) % 13) as f32,
                    a: ((p + k) % 5) as f32 / 4.0,
                    rgb: [k as f32 / 7.0, 0.5, (p % 3) as f32],
                })
                .collect()
        })
        .collect();
    let a = image(w, &pixels);
    let one = Options {
        threads: 1,
        ..Options::default()
    };
    let two = Options {
        threads: 2,
        ..Options::default()
    };
    assert_eq!(tidy(&a, &one).unwrap(), tidy(&a, &two).unwrap());
    assert_eq!(flatten(&a, &one).unwrap(), flatten(&a, &two).unwrap());
}
