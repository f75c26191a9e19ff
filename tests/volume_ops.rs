//! Volume samples under both models, against values integrated by hand (derivations beside
//! each case). Tolerance: 4 f32 ulps of the value (the f32 output rounding plus f64 evaluation
//! of exp/log, ~1e-16 relative; hand values are printed to 1e-16 or are exact fractions).

mod common;

use common::volumes::*;
use deepcut::{cutout, flatten, merge, merge_flat, Model, Options};

fn near(got: f32, want: f64) {
    let tol = 4.0 * f64::from(f32::EPSILON) * want.abs().max(1e-30);
    assert!(
        (f64::from(got) - want).abs() <= tol,
        "got {got}, want {want}"
    );
}

fn model(m: Model) -> Options {
    Options {
        model: m,
        ..Options::default()
    }
}

#[test]
fn partially_overlapping_exponential_volumes() {
    // Red [1,3] α=.5 R=.5, green [2,4] α=.5 G=.5 (OpenEXR CompositeDeepScanLine gives R .5000 G .2500).
    // σ = ln2/2 each. [1,2]: red alone, piece alpha 1-√.5, R += .5·(1-√.5)/.5.
    // [2,3]: both, density ln2, span alpha .5, each takes half: R += √.5·.25, G += √.5·.25.
    // [3,4]: green alone from T = √.5·.5: G += √.5·.5·(1-√.5).
    let red = volume_pixel(&[v(1.0, 3.0, 0.5, 0.5, 0.0, 0.0)]);
    let green = volume_pixel(&[v(2.0, 4.0, 0.5, 0.0, 0.5, 0.0)]);
    let h = 0.5f64.sqrt();
    let f = merge_flat(&[&red, &green], &model(Model::Exponential)).unwrap();
    near(f.value(0, 0, "R").unwrap(), (1.0 - h) + h * 0.25);
    near(f.value(0, 0, "G").unwrap(), h * 0.25 + h * 0.5 * (1.0 - h));
    near(f.value(0, 0, "A").unwrap(), 0.75);
    // The same two samples in one image: every sample is its own layer.
    let one = volume_pixel(&[
        v(1.0, 3.0, 0.5, 0.5, 0.0, 0.0),
        v(2.0, 4.0, 0.5, 0.0, 0.5, 0.0),
    ]);
    let g = flatten(&one, &model(Model::Exponential)).unwrap();
    assert_eq!(f.pixel(0, 0), g.pixel(0, 0));
}

#[test]
fn partially_overlapping_linear_volumes() {
    // Same samples, linear model. R = ∫ dc_r·T_g = .25 + .25·∫₀¹(1 - t/4)dt = .25 + .25·7/8.
    // G = ∫ dc_g·T_r: over [2,3] T_r = .75 - t/4, so .25·(.75 - 1/8); over [3,4] T_r = .5: .125.
    // A = 1 - T_r(4)·T_g(4) = 1 - .25 = .75.
    let red = volume_pixel(&[v(1.0, 3.0, 0.5, 0.5, 0.0, 0.0)]);
    let green = volume_pixel(&[v(2.0, 4.0, 0.5, 0.0, 0.5, 0.0)]);
    let f = merge_flat(&[&red, &green], &model(Model::Linear)).unwrap();
    assert_eq!(f.value(0, 0, "R"), Some(0.46875));
    assert_eq!(f.value(0, 0, "G"), Some(0.28125));
    assert_eq!(f.value(0, 0, "A"), Some(0.75));
}

#[test]
fn an_opaque_point_inside_a_volume() {
    // Red [0,10] α=.9 R=.9 and an opaque green point at 5 (OpenEXR gives R .900 G .100).
    // Exponential: R = 1 - .1^½, G = .1^½. Linear: R = .9·.5 = .45, G = 1 - .45.
    let red = volume_pixel(&[v(0.0, 10.0, 0.9, 0.9, 0.0, 0.0)]);
    let green = volume_pixel(&[v(5.0, 5.0, 1.0, 0.0, 1.0, 0.0)]);
    let e = merge_flat(&[&red, &green], &model(Model::Exponential)).unwrap();
    near(e.value(0, 0, "R").unwrap(), 1.0 - 0.1f64.sqrt());
    near(e.value(0, 0, "G").unwrap(), 0.1f64.sqrt());
    let l = merge_flat(&[&red, &green], &model(Model::Linear)).unwrap();
    near(l.value(0, 0, "R").unwrap(), 0.45);
    near(l.value(0, 0, "G").unwrap(), 0.55);
    near(l.value(0, 0, "A").unwrap(), 1.0);
}

#[test]
fn coincident_linear_volumes_are_the_midpoint_rule() {
    // Two linear volumes over the same [0,1], α=.5: each seen through the other's
    // 1 - t/2 on average, 3/4: R = G = .375, A = .75.
    let a = volume_pixel(&[v(0.0, 1.0, 0.5, 0.5, 0.0, 0.0)]);
    let b = volume_pixel(&[v(0.0, 1.0, 0.5, 0.0, 0.5, 0.0)]);
    let f = merge_flat(&[&a, &b], &model(Model::Linear)).unwrap();
    assert_eq!(f.pixel(0, 0)[..4], [0.375, 0.375, 0.0, 0.75]);
}

#[test]
fn splitting_a_volume_changes_nothing() {
    // One exponential volume [0,4] α=.75 vs the same medium as [0,1] α=1-.25^¼ and [1,4]
    // α=1-.25^¾: as two layers of one image they overlap nowhere, so they compose exactly.
    let whole = volume_pixel(&[v(0.0, 4.0, 0.75, 0.75, 0.0, 0.0)]);
    let a1 = 1.0 - 0.25f64.powf(0.25);
    let a2 = 1.0 - 0.25f64.powf(0.75);
    let split = volume_pixel(&[
        v(0.0, 1.0, a1 as f32, a1 as f32, 0.0, 0.0),
        v(1.0, 4.0, a2 as f32, a2 as f32, 0.0, 0.0),
    ]);
    let o = model(Model::Exponential);
    let (x, y) = (flatten(&whole, &o).unwrap(), flatten(&split, &o).unwrap());
    // The split pieces were rounded to f32 once each: 2 roundings of values ≤ 1.
    for c in ["R", "A"] {
        let d = (x.value(0, 0, c).unwrap() - y.value(0, 0, c).unwrap()).abs();
        assert!(d <= 2.0 * f32::EPSILON, "{c}: {d}");
    }
}

#[test]
fn exponential_merges_stay_exact_as_deep_images() {
    // The merge of the two overlapping volumes is tidy: spans [1,2], [2,3], [3,4], each an
    // exponential sample; it flattens to the flat merge.
    let red = volume_pixel(&[v(1.0, 3.0, 0.5, 0.5, 0.0, 0.0)]);
    let green = volume_pixel(&[v(2.0, 4.0, 0.5, 0.0, 0.5, 0.0)]);
    let o = model(Model::Exponential);
    let d = merge(&[&red, &green], &o).unwrap();
    assert_eq!(common::samples_of(&d, "Z", 0, 0), vec![1.0, 2.0, 3.0]);
    assert_eq!(common::samples_of(&d, "ZBack", 0, 0), vec![2.0, 3.0, 4.0]);
    near(common::samples_of(&d, "A", 0, 0)[1], 0.5);
    let direct = merge_flat(&[&red, &green], &o).unwrap();
    let via = flatten(&d, &o).unwrap();
    for c in ["R", "G", "A"] {
        near(
            via.value(0, 0, c).unwrap(),
            f64::from(direct.value(0, 0, c).unwrap()),
        );
    }
}

#[test]
fn volume_cutouts_add_up_to_the_merge() {
    // Cutouts of overlapping volumes by each other, both models: the ADD identity.
    let red = volume_pixel(&[
        v(1.0, 3.0, 0.5, 0.5, 0.0, 0.0),
        v(3.5, 3.5, 0.5, 0.2, 0.2, 0.2),
    ]);
    let green = volume_pixel(&[
        v(2.0, 4.0, 0.7, 0.0, 0.5, 0.0),
        v(2.5, 2.5, 1.0, 0.0, 0.0, 1.0),
    ]);
    for m in [Model::Exponential, Model::Linear] {
        let o = model(m);
        let merged = merge_flat(&[&red, &green], &o).unwrap();
        let a = cutout(&red, &[&green], &o).unwrap();
        let b = cutout(&green, &[&red], &o).unwrap();
        for c in ["R", "G", "B", "A"] {
            let sum = a.value(0, 0, c).unwrap() + b.value(0, 0, c).unwrap();
            let want = merged.value(0, 0, c).unwrap();
            assert!((sum - want).abs() <= 1e-6, "{m:?} {c}: {sum} vs {want}");
        }
    }
}
