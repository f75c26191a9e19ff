//! Deep outputs of volume composites: exact at stored breakpoints, and inside every stored
//! sample within the bound the library reports (kept under `Options::tolerance` by
//! subdivision). The true accumulated functions at a depth z are the flat composite of the
//! inputs truncated at z (seed §1); the stored result's are the flatten of the output
//! truncated at z, both truncations by the model's own split formulas.

mod common;

use common::volumes::*;
use deepcut::ops::{composite_deep_bounded, composite_flat};
use deepcut::{DeepImage, Model, Options, Part, Window};

fn one(samples: &[V]) -> DeepImage {
    volume_pixel(samples)
}

/// The largest gap, over a dense grid of depths, between the true functions and those of the
/// deep result; and the reported bound.
fn worst_gap(inputs: &[(Vec<V>, Part)], model: Model, tolerance: f64) -> (f64, f64, usize) {
    let linear = model == Model::Linear;
    let o = Options {
        model,
        tolerance,
        ..Options::default()
    };
    let imgs: Vec<DeepImage> = inputs.iter().map(|(s, _)| one(s)).collect();
    let refs: Vec<(&DeepImage, Part)> =
        imgs.iter().zip(inputs).map(|(i, (_, p))| (i, *p)).collect();
    let (deep, bound) = composite_deep_bounded(&refs, &o).unwrap();
    let stored = read_pixel(&deep, 0, 0);
    let mut worst = 0.0f64;
    for step in 0..=400 {
        let z = step as f32 * 0.0125;
        let cut_inputs: Vec<DeepImage> = inputs
            .iter()
            .map(|(s, _)| one(&truncate(s, z, linear)))
            .collect();
        let cut_refs: Vec<(&DeepImage, Part)> = cut_inputs
            .iter()
            .zip(inputs)
            .map(|(i, (_, p))| (i, *p))
            .collect();
        let truth = composite_flat(&cut_refs, &o).unwrap();
        let ours =
            composite_flat(&[(&one(&truncate(&stored, z, linear)), Part::Element)], &o).unwrap();
        for c in ["R", "G", "B", "A"] {
            let d = f64::from((truth.value(0, 0, c).unwrap() - ours.value(0, 0, c).unwrap()).abs());
            worst = worst.max(d);
        }
    }
    (worst, bound, stored.len())
}

/// Rounding slack: the stored samples and the truncated pieces are f32 (a few dozen roundings
/// of values ≤ 1 across a pixel).
const SLACK: f64 = 2e-6;

fn overlapping() -> Vec<(Vec<V>, Part)> {
    vec![
        (
            vec![
                v(0.5, 3.5, 0.8, 0.6, 0.1, 0.0),
                v(2.0, 2.0, 0.3, 0.0, 0.0, 0.3),
            ],
            Part::Element,
        ),
        (vec![v(1.0, 4.5, 0.9, 0.0, 0.7, 0.2)], Part::Element),
    ]
}

#[test]
fn linear_merges_are_within_the_reported_bound_and_the_tolerance() {
    for tolerance in [1e-2, 1e-3, 1e-4] {
        let (gap, bound, n) = worst_gap(&overlapping(), Model::Linear, tolerance);
        println!("[figures] linear merge, tolerance {tolerance:e}: {n} samples, bound {bound:.3e}, worst gap {gap:.3e}");
        assert!(
            bound <= tolerance,
            "bound {bound} over tolerance {tolerance}"
        );
        assert!(gap <= bound + SLACK, "gap {gap} over bound {bound}");
    }
    // Without subdivision the bound is still reported, and still holds.
    let (gap, bound, _) = worst_gap(&overlapping(), Model::Linear, 0.0);
    assert!(bound > 1e-3, "this case is visibly quadratic: {bound}");
    assert!(gap <= bound + SLACK, "gap {gap} over bound {bound}");
}

#[test]
fn exponential_merges_are_exact_inside_spans() {
    let (gap, bound, _) = worst_gap(&overlapping(), Model::Exponential, 0.0);
    assert_eq!(bound, 0.0);
    assert!(gap <= SLACK, "gap {gap}");
}

#[test]
fn deep_cutouts_of_volumes_are_within_the_bound() {
    let mut inputs = overlapping();
    inputs[1].1 = Part::Holdout;
    for model in [Model::Exponential, Model::Linear] {
        for tolerance in [0.0, 1e-3] {
            let (gap, bound, n) = worst_gap(&inputs, model, tolerance);
            println!("[figures] {model:?} cutout, tolerance {tolerance:e}: {n} samples, bound {bound:.3e}, worst gap {gap:.3e}");
            if tolerance > 0.0 {
                assert!(bound <= tolerance, "{model:?}: bound {bound}");
            }
            assert!(
                gap <= bound + SLACK,
                "{model:?}: gap {gap} over bound {bound}"
            );
        }
    }
}

#[test]
fn merges_are_exact_at_stored_breakpoints() {
    let o = Options {
        model: Model::Linear,
        tolerance: 0.0,
        ..Options::default()
    };
    let inputs = overlapping();
    let imgs: Vec<DeepImage> = inputs.iter().map(|(s, _)| one(s)).collect();
    let refs: Vec<(&DeepImage, Part)> = imgs.iter().map(|i| (i, Part::Element)).collect();
    let (deep, _) = composite_deep_bounded(&refs, &o).unwrap();
    let stored = read_pixel(&deep, 0, 0);
    let _ = Window::EMPTY;
    for z in stored.iter().flat_map(|s| [s.z, s.zb]) {
        let truth_in: Vec<DeepImage> = inputs
            .iter()
            .map(|(s, _)| one(&truncate(s, z, true)))
            .collect();
        let truth_refs: Vec<(&DeepImage, Part)> =
            truth_in.iter().map(|i| (i, Part::Element)).collect();
        let truth = composite_flat(&truth_refs, &o).unwrap();
        let ours =
            composite_flat(&[(&one(&truncate(&stored, z, true)), Part::Element)], &o).unwrap();
        for c in ["R", "G", "B", "A"] {
            let d = (truth.value(0, 0, c).unwrap() - ours.value(0, 0, c).unwrap()).abs();
            assert!(f64::from(d) <= SLACK, "z {z} {c}: {d}");
        }
    }
}
