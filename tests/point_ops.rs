//! Flatten, merge, cutout and tidy on point samples, against values derived by hand (each
//! derivation is in the comment beside it). Values that are dyadic rationals are exact in f32
//! and compared exactly; the rest within 2 f32 ulps (one f64→f32 rounding plus slack for f64
//! accumulation, which is ~1e-16 here).

mod common;

use common::*;
use deepcut::{
    cutout, cutout_deep, flatten, merge, merge_flat, tidy, Channel, Coincidence, DeepImage,
    DepthMode, ErrorKind, Options, Window,
};

fn opts(c: Coincidence) -> Options {
    Options {
        coincidence: c,
        ..Options::default()
    }
}

fn near(got: f32, want: f64) {
    let tol = 2.0 * f64::from(f32::EPSILON) * want.abs().max(f64::from(f32::MIN_POSITIVE));
    assert!(
        (f64::from(got) - want).abs() <= tol,
        "got {got}, want {want}"
    );
}

#[test]
fn flatten_sorts_what_is_stored_far_to_near() {
    // Stored far first: near (z=1, α=.5, G=.5) is over far (z=2, α=.5, R=.5):
    // G = .5, R = .5·.5 = .25, A = .5 + .5·.5 = .75, front depth 1.
    let img = pixel(&[s(2.0, 0.5, 0.5, 0.0, 0.0), s(1.0, 0.5, 0.0, 0.5, 0.0)]);
    let f = flatten(&img, &Options::default()).unwrap();
    assert_eq!(f.value(0, 0, "R"), Some(0.25));
    assert_eq!(f.value(0, 0, "G"), Some(0.5));
    assert_eq!(f.value(0, 0, "A"), Some(0.75));
    assert_eq!(f.value(0, 0, "Z"), Some(1.0));
}

#[test]
fn merge_and_cutouts_of_two_surfaces() {
    // A: z=1 α=.5 R=.5; B: z=2 α=1 G=1. Merge: R .5, G .5·1, A 1.
    // cut(A by B) = A alone (B is behind): R .5, A .5; cut(B by A): G .5, A .5.
    let a = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0)]);
    let b = pixel(&[s(2.0, 1.0, 0.0, 1.0, 0.0)]);
    let o = Options::default();
    let m = merge_flat(&[&a, &b], &o).unwrap();
    assert_eq!(m.pixel(0, 0), &[0.5, 0.5, 0.0, 1.0, 1.0]);
    let ab = cutout(&a, &[&b], &o).unwrap();
    let ba = cutout(&b, &[&a], &o).unwrap();
    assert_eq!(ab.pixel(0, 0), &[0.5, 0.0, 0.0, 0.5, 1.0]);
    assert_eq!(ba.pixel(0, 0)[..4], [0.0, 0.5, 0.0, 0.5]);
    assert_eq!(ba.value(0, 0, "Z"), Some(2.0));
}

#[test]
fn coincident_pairs_under_each_policy() {
    // A: z=1 α=.5 R=.5; B: z=1 α=.25 G=.25.
    let a = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0)]);
    let b = pixel(&[s(1.0, 0.25, 0.0, 0.25, 0.0)]);
    // Midpoint: w_A = 1 - .25/2 = .875, w_B = 1 - .5/2 = .75 → R .4375, G .1875, A .625.
    let m = merge_flat(&[&a, &b], &opts(Coincidence::Midpoint)).unwrap();
    assert_eq!(m.pixel(0, 0)[..4], [0.4375, 0.1875, 0.0, 0.625]);
    // Ordered, A first: R .5, G .5·.25; B first: G .25, R .75·.5.
    let m = merge_flat(&[&a, &b], &opts(Coincidence::Ordered)).unwrap();
    assert_eq!(m.pixel(0, 0)[..4], [0.5, 0.125, 0.0, 0.625]);
    let m = merge_flat(&[&b, &a], &opts(Coincidence::Ordered)).unwrap();
    assert_eq!(m.pixel(0, 0)[..4], [0.375, 0.25, 0.0, 0.625]);
    // Log (OpenEXR): ŵ_k = (u_k/α_k)·α/(u_A+u_B), u = -ln(1-α).
    let (ua, ub) = (2f64.ln(), (4.0f64 / 3.0).ln());
    let m = merge_flat(&[&a, &b], &opts(Coincidence::Log)).unwrap();
    near(m.pixel(0, 0)[0], ua / 0.5 * 0.625 / (ua + ub) * 0.5);
    near(m.pixel(0, 0)[1], ub / 0.25 * 0.625 / (ua + ub) * 0.25);
    assert_eq!(m.pixel(0, 0)[3], 0.625);
    // Symmetric resolves to Log for the default exponential model.
    assert_eq!(
        merge_flat(&[&a, &b], &Options::default()).unwrap(),
        merge_flat(&[&a, &b], &opts(Coincidence::Log)).unwrap()
    );
}

#[test]
fn the_seed_three_layer_case_is_exact() {
    // Semantics §3.3: holdout α=.5, then two surfaces α=.5: visible alpha
    // .5·.5 + .5·.5·.5 = .375 (the seed's literal loop gives .4375).
    let h = pixel(&[s(1.0, 0.5, 0.0, 0.0, 0.0)]);
    let surfaces = pixel(&[s(2.0, 0.5, 0.5, 0.5, 0.5), s(3.0, 0.5, 0.5, 0.5, 0.5)]);
    let c = cutout(&surfaces, &[&h], &Options::default()).unwrap();
    assert_eq!(c.value(0, 0, "A"), Some(0.375));
    // Order surface, holdout, surface: .5 + .5·.5·.5 = .625 (literal loop: .6875).
    let h = pixel(&[s(2.0, 0.5, 0.0, 0.0, 0.0)]);
    let surfaces = pixel(&[s(1.0, 0.5, 0.5, 0.5, 0.5), s(3.0, 0.5, 0.5, 0.5, 0.5)]);
    let c = cutout(&surfaces, &[&h], &Options::default()).unwrap();
    assert_eq!(c.value(0, 0, "A"), Some(0.625));
    assert_eq!(c.value(0, 0, "R"), Some(0.625));
}

#[test]
fn deep_cutout_re_expresses_samples_and_flattens_to_the_flat_cutout() {
    // Holdout z=.5 α=.5 in front of A: (z=1 α=.5 R=.5), (z=2 α=1 R=1).
    // First sample: seen increment T=.5 · .5 = .25 over an empty output → α' = .25, R' = .25.
    // Second: composite T in front = .5·.5 = .25 → increment .25; the output's own T = .75
    // → α' = .25/.75 = 1/3, R' = 1/3. Flattened: .25 + .75/3 = .5.
    let h = pixel(&[s(0.5, 0.5, 0.0, 0.0, 0.0)]);
    let a = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0), s(2.0, 1.0, 1.0, 0.0, 0.0)]);
    let d = cutout_deep(&a, &[&h], &Options::default()).unwrap();
    assert_eq!(samples_of(&d, "Z", 0, 0), vec![1.0, 2.0]);
    assert_eq!(samples_of(&d, "A", 0, 0)[0], 0.25);
    near(samples_of(&d, "A", 0, 0)[1], 1.0 / 3.0);
    near(samples_of(&d, "R", 0, 0)[1], 1.0 / 3.0);
    let flat_of_deep = flatten(&d, &Options::default()).unwrap();
    let flat = cutout(&a, &[&h], &Options::default()).unwrap();
    assert_eq!(flat.value(0, 0, "A"), Some(0.5));
    near(flat_of_deep.value(0, 0, "A").unwrap(), 0.5);
    near(flat_of_deep.value(0, 0, "R").unwrap(), 0.5);
}

#[test]
fn coloured_alpha_filters_per_channel() {
    // A red-blocking filter (AR=1, AG=AB=0, colour 0) in front of opaque white:
    // R is blocked, G and B pass; AR = 1, AG = AB = 1 (white is opaque).
    // The mono lane uses mean(1, 0, 0) = 1/3 for the filter: A = 1/3 + 2/3 = 1.
    let filter = coloured_pixel(&[(1.0, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])]);
    let white = pixel(&[s(2.0, 1.0, 1.0, 1.0, 1.0)]);
    let m = merge_flat(&[&filter, &white], &Options::default()).unwrap();
    assert_eq!(m.value(0, 0, "R"), Some(0.0));
    assert_eq!(m.value(0, 0, "G"), Some(1.0));
    assert_eq!(m.value(0, 0, "B"), Some(1.0));
    assert_eq!(m.value(0, 0, "AR"), Some(1.0));
    assert_eq!(m.value(0, 0, "AG"), Some(1.0));
    near(m.value(0, 0, "A").unwrap(), 1.0);
    // As a holdout the filter cuts only red out of the white surface.
    let c = cutout(&white, &[&filter], &Options::default()).unwrap();
    assert_eq!(c.pixel(0, 0)[..3], [0.0, 1.0, 1.0]);
    assert_eq!(c.value(0, 0, "AR"), Some(0.0));
    assert_eq!(c.value(0, 0, "AG"), Some(1.0));
}

#[test]
fn different_windows_combine_over_their_union() {
    let a = image(
        Window::new(0, 0, 1, 0),
        &[
            vec![s(1.0, 1.0, 1.0, 0.0, 0.0)],
            vec![s(1.0, 0.5, 0.5, 0.0, 0.0)],
        ],
    );
    let b = image(
        Window::new(1, 0, 2, 0),
        &[
            vec![s(2.0, 1.0, 0.0, 1.0, 0.0)],
            vec![s(2.0, 1.0, 0.0, 0.0, 1.0)],
        ],
    );
    let m = merge(&[&a, &b], &Options::default()).unwrap();
    assert_eq!(m.window(), Window::new(0, 0, 2, 0));
    assert_eq!(m.counts().collect::<Vec<_>>(), vec![1, 2, 1]);
    let f = flatten(&m, &Options::default()).unwrap();
    assert_eq!(f.pixel(1, 0)[..4], [0.5, 0.5, 0.0, 1.0]);
    assert_eq!(f.pixel(2, 0)[..4], [0.0, 0.0, 1.0, 1.0]);
}

#[test]
fn depth_modes() {
    // z=1 α=.5, z=2 α=1, z=3 α=.5 (hidden). Front 1; opaque 2; weighted (1·.5 + 2·.5)/1.
    let img = pixel(&[
        s(1.0, 0.5, 0.0, 0.0, 0.0),
        s(2.0, 1.0, 0.0, 0.0, 0.0),
        s(3.0, 0.5, 0.0, 0.0, 0.0),
    ]);
    let z = |mode| {
        let o = Options {
            depth: mode,
            ..Options::default()
        };
        flatten(&img, &o).unwrap().value(0, 0, "Z").unwrap()
    };
    assert_eq!(z(DepthMode::Front), 1.0);
    assert_eq!(z(DepthMode::Opaque), 2.0);
    assert_eq!(z(DepthMode::Weighted), 1.5);
    let empty = image(Window::new(0, 0, 0, 0), &[vec![]]);
    let f = flatten(&empty, &Options::default()).unwrap();
    assert_eq!(f.pixel(0, 0), &[0.0, 0.0, 0.0, 0.0, f32::INFINITY]);
}

#[test]
fn tidy_sorts_and_combines_coincident_samples() {
    let img = pixel(&[
        s(3.0, 0.5, 0.5, 0.0, 0.0),
        s(1.0, 0.5, 0.0, 0.5, 0.0),
        s(1.0, 0.5, 0.0, 0.0, 0.5),
    ]);
    let t = tidy(&img, &opts(Coincidence::Midpoint)).unwrap();
    assert_eq!(samples_of(&t, "Z", 0, 0), vec![1.0, 3.0]);
    // Two coincident halves: α = .75, each colour weighted .75 → G = B = .375.
    assert_eq!(samples_of(&t, "A", 0, 0), vec![0.75, 0.5]);
    assert_eq!(samples_of(&t, "G", 0, 0), vec![0.375, 0.0]);
    assert_eq!(samples_of(&t, "B", 0, 0), vec![0.375, 0.0]);
    // A tidy image without coincidences is left as it is.
    let again = tidy(&t, &Options::default()).unwrap();
    assert_eq!(again, t);
}

#[test]
fn id_channels_are_carried_not_blended() {
    let w = Window::new(0, 0, 0, 0);
    let with_id = |z: f32, a: f32, id: u32| {
        DeepImage::new(
            w,
            &[1],
            vec![
                Channel::float("Z", vec![z]),
                Channel::float("A", vec![a]),
                Channel::uint("id", vec![id]),
            ],
        )
        .unwrap()
    };
    let a = with_id(1.0, 0.25, 7);
    let b = with_id(1.0, 0.75, 9);
    let c = with_id(2.0, 1.0, 11);
    let m = merge(&[&a, &b, &c], &Options::default()).unwrap();
    let ids = m.channel("id").unwrap().data.as_uint().unwrap();
    // The coincident pair takes the id of the member seen most (α .75), then 11.
    assert_eq!(ids, &[9, 11]);
}

#[test]
fn errors_are_clear() {
    let a = pixel(&[s(1.0, 0.5, 0.5, 0.0, 0.0)]);
    let e = merge(&[], &Options::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    // A volume with an infinite end has no density: refused, naming the sample.
    let e = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[1],
        vec![
            Channel::float("Z", vec![1.0]),
            Channel::float("ZBack", vec![f32::INFINITY]),
            Channel::float("A", vec![0.5]),
        ],
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidValue);
    assert!(e.message().contains("finite"), "{e}");
    let _ = a;
}
