//! Properties of volume compositing on random pixels, both models: splitting a volume changes
//! nothing, the exponential merge is associative, cutouts ADD up to the merge, a cutout by an
//! empty image is the flatten and a cutout by an opaque plane in front is empty.

mod common;

use common::volumes::{volume_image, V};
use deepcut::{cutout, flatten, merge, merge_flat, DeepImage, FlatImage, Model, Options, Window};
use proptest::prelude::*;

const W: i32 = 2;
const H: i32 = 2;

fn window() -> Window {
    Window::new(0, 0, W - 1, H - 1)
}

/// A point or a volume of length up to 4 starting in [0, 8); alpha 0, 1 or between.
fn sample() -> impl Strategy<Value = V> {
    (
        prop_oneof![(0u8..8).prop_map(f32::from), 0.0f32..8.0],
        prop_oneof![Just(0.0f32), (1u8..4).prop_map(f32::from), 0.01f32..4.0],
        prop_oneof![Just(0.0f32), Just(1.0f32), 0.0f32..=1.0],
        (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
    )
        .prop_map(|(z, len, a, (r, g, b))| V {
            z,
            zb: z + len,
            a,
            rgb: [r * a.max(0.1), g, b],
        })
}

fn pixels() -> impl Strategy<Value = Vec<Vec<V>>> {
    proptest::collection::vec(proptest::collection::vec(sample(), 0..5), (W * H) as usize)
}

fn img(p: &[Vec<V>]) -> DeepImage {
    volume_image(window(), p)
}

fn model(m: Model) -> Options {
    Options {
        model: m,
        ..Options::default()
    }
}

/// Largest difference over R, G, B, A (Z excluded) on pixels both images have.
fn gap(a: &FlatImage, b: &FlatImage) -> f32 {
    let mut worst = 0.0f32;
    for y in 0..H {
        for x in 0..W {
            for c in ["R", "G", "B", "A"] {
                let d = (a.value(x, y, c).unwrap() - b.value(x, y, c).unwrap()).abs();
                worst = worst.max(d);
            }
        }
    }
    worst
}

/// Splits the first volume of every pixel at fraction `f` of its length, with the pieces'
/// alphas from the model's definition (computed here, not by the library).
fn split_first(p: &[Vec<V>], f: f32, m: Model) -> Vec<Vec<V>> {
    p.iter()
        .map(|px| {
            let mut out = Vec::new();
            let mut done = false;
            for s in px {
                if done || s.zb <= s.z {
                    out.push(*s);
                    continue;
                }
                done = true;
                let zs = s.z + f * (s.zb - s.z);
                if zs <= s.z || zs >= s.zb {
                    out.push(*s);
                    continue;
                }
                let (a, x) = (f64::from(s.a), f64::from((zs - s.z) / (s.zb - s.z)));
                let (a1, a2, k1, k2) = match m {
                    // 1 - (1-α)^x and 1 - (1-α)^(1-x); colour follows alpha.
                    Model::Exponential => {
                        let a1 = 1.0 - (1.0 - a).powf(x);
                        let a2 = 1.0 - (1.0 - a).powf(1.0 - x);
                        if a > 0.0 {
                            (a1, a2, a1 / a, a2 / a)
                        } else {
                            (0.0, 0.0, x, 1.0 - x)
                        }
                    }
                    // v = αx: the front piece has α·x; the back piece the rest of the line,
                    // relative to what the front piece let through.
                    Model::Linear => {
                        let rest = 1.0 - a * x;
                        if rest <= 0.0 {
                            out.push(*s);
                            continue;
                        }
                        (a * x, a * (1.0 - x) / rest, x, (1.0 - x) / rest)
                    }
                };
                let piece = |z, zb, alpha: f64, k: f64| V {
                    z,
                    zb,
                    a: alpha as f32,
                    rgb: s.rgb.map(|c| (f64::from(c) * k) as f32),
                };
                out.push(piece(s.z, zs, a1, k1));
                out.push(piece(zs, s.zb, a2, k2));
            }
            out
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, ..ProptestConfig::default() })]

    #[test]
    fn splitting_a_volume_changes_no_result(p in pixels(), f in 0.05f32..0.95) {
        // The split pieces are rounded to f32 (two values per piece, each within 2⁻²⁴) and the
        // split depth too; a pixel has at most 6 samples with values ≤ 1, so the results may
        // move by a few dozen f32 ulps: 1e-5 bounds that with room.
        for m in [Model::Exponential, Model::Linear] {
            let o = model(m);
            let whole = flatten(&img(&p), &o).unwrap();
            let split = flatten(&img(&split_first(&p, f, m)), &o).unwrap();
            prop_assert!(gap(&whole, &split) <= 1e-5, "{m:?}: {}", gap(&whole, &split));
        }
    }

    #[test]
    fn exponential_merge_is_associative(a in pixels(), b in pixels(), c in pixels()) {
        // Exact in arithmetic except where two or more opaque samples start at one depth (an
        // opaque exponential volume is opaque at its front face): their colours average,
        // which is not associative (documented), so the check skips those pixels.
        let o = model(Model::Exponential);
        let (a, b, c) = (img(&a), img(&b), img(&c));
        let left = flatten(&merge(&[&merge(&[&a, &b], &o).unwrap(), &c], &o).unwrap(), &o).unwrap();
        let right = flatten(&merge(&[&a, &merge(&[&b, &c], &o).unwrap()], &o).unwrap(), &o).unwrap();
        let all = merge_flat(&[&a, &b, &c], &o).unwrap();
        let opaque_coincident = |x: i32, y: i32| {
            let mut zs: Vec<f32> = [&a, &b, &c]
                .iter()
                .flat_map(|i| {
                    let r = i.samples_at(x, y);
                    let z = &i.float("Z").unwrap()[r.clone()];
                    let al = &i.float("A").unwrap()[r];
                    (0..z.len()).filter(move |&k| al[k] >= 1.0).map(move |k| z[k])
                })
                .collect();
            zs.sort_by(f32::total_cmp);
            zs.windows(2).any(|w| w[0] == w[1])
        };
        for y in 0..H {
            for x in 0..W {
                if opaque_coincident(x, y) { continue; }
                for ch in ["R", "G", "B", "A"] {
                    let (l, r, m) = (left.value(x, y, ch).unwrap(), right.value(x, y, ch).unwrap(), all.value(x, y, ch).unwrap());
                    // Two rounds of f32 storage of ≤ 15 samples of values ≤ 4: 1e-5.
                    prop_assert!((l - m).abs() <= 1e-5 && (r - m).abs() <= 1e-5, "{ch}: {l} {r} {m}");
                }
            }
        }
    }

    #[test]
    fn volume_cutouts_add_up_to_the_merge(a in pixels(), b in pixels(), c in pixels()) {
        // Each result is an f32 rounding of an f64 value accurate to ~1e-15; three cutouts and
        // a merge of values ≤ 4 differ by at most a few f32 ulps: 1e-6.
        for m in [Model::Exponential, Model::Linear] {
            let o = model(m);
            let (a, b, c) = (img(&a), img(&b), img(&c));
            let merged = merge_flat(&[&a, &b, &c], &o).unwrap();
            let parts = [
                cutout(&a, &[&b, &c], &o).unwrap(),
                cutout(&b, &[&a, &c], &o).unwrap(),
                cutout(&c, &[&a, &b], &o).unwrap(),
            ];
            for y in 0..H {
                for x in 0..W {
                    for ch in ["R", "G", "B", "A"] {
                        let sum: f32 = parts.iter().map(|p| p.value(x, y, ch).unwrap()).sum();
                        let want = merged.value(x, y, ch).unwrap();
                        prop_assert!((sum - want).abs() <= 1e-6, "{m:?} {ch}: {sum} vs {want}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_cutout_by_nothing_is_the_flatten(a in pixels()) {
        let empty = volume_image(window(), &vec![vec![]; (W * H) as usize]);
        for m in [Model::Exponential, Model::Linear] {
            let o = model(m);
            let a = img(&a);
            prop_assert_eq!(cutout(&a, &[&empty], &o).unwrap(), flatten(&a, &o).unwrap());
        }
    }

    #[test]
    fn a_cutout_by_an_opaque_plane_in_front_is_empty(a in pixels()) {
        let plane = volume_image(window(), &vec![vec![V { z: -1.0, zb: -1.0, a: 1.0, rgb: [0.0; 3] }]; (W * H) as usize]);
        for m in [Model::Exponential, Model::Linear] {
            let c = cutout(&img(&a), &[&plane], &model(m)).unwrap();
            for y in 0..H {
                for x in 0..W {
                    for ch in ["R", "G", "B", "A"] {
                        prop_assert_eq!(c.value(x, y, ch), Some(0.0));
                    }
                }
            }
        }
    }
}
