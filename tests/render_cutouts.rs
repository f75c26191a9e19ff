//! The render-time compositor (seed §6): exact on the seed's three-layer case (where the
//! literal pseudo-code is wrong), and in agreement with the deep-image cutout on random scenes.

use deepcut::render::{Alpha, Arrival, Compositor};
use deepcut::{cutout, Coincidence, Options};
use proptest::prelude::*;

/// The seed's loop read literally: every fragment weighted by (1 - CUTOUT)(1 - ALPHA), where
/// ALPHA already holds the visible alpha. Kept here only to show the case it gets wrong.
fn literal_loop(frags: &[(f32, bool)]) -> f32 {
    let (mut alpha, mut cut) = (0.0f32, 0.0f32);
    for &(a, is_cutout) in frags {
        let w = (1.0 - cut) * (1.0 - alpha);
        if is_cutout {
            cut += w * a;
        } else {
            alpha += w * a;
        }
    }
    alpha
}

fn composite(frags: &[(f32, f32, bool)]) -> f32 {
    let mut c = Compositor::new(1, 1, 1, &["R"], Arrival::FrontToBack, false).unwrap();
    for &(z, a, cut) in frags {
        c.add(0, 0, 0, 0, z, &[a], Alpha::Mono(a), cut).unwrap();
    }
    c.finish().unwrap().value(0, 0, "A").unwrap()
}

#[test]
fn the_three_layer_case_is_exact_where_the_literal_loop_is_not() {
    // Holdout .5, surface .5, surface .5: exact .5·.5 + .5·.5·.5 = .375 (literal: .4375).
    let exact = composite(&[(1.0, 0.5, true), (2.0, 0.5, false), (3.0, 0.5, false)]);
    assert_eq!(exact, 0.375);
    assert_eq!(
        literal_loop(&[(0.5, true), (0.5, false), (0.5, false)]),
        0.4375
    );
    // Surface, holdout, surface: .5 + .5·.5·.5 = .625 (literal: .6875).
    let exact = composite(&[(1.0, 0.5, false), (2.0, 0.5, true), (3.0, 0.5, false)]);
    assert_eq!(exact, 0.625);
    assert_eq!(
        literal_loop(&[(0.5, false), (0.5, true), (0.5, false)]),
        0.6875
    );
}

#[test]
fn bad_fragments_are_refused() {
    let mut c = Compositor::new(2, 2, 2, &["R", "G", "B"], Arrival::FrontToBack, false).unwrap();
    assert!(c
        .add(2, 0, 0, 0, 1.0, &[0.0; 3], Alpha::Mono(0.5), false)
        .is_err());
    assert!(c
        .add(0, 0, 2, 0, 1.0, &[0.0; 3], Alpha::Mono(0.5), false)
        .is_err());
    assert!(c
        .add(0, 0, 0, 0, 1.0, &[0.0; 2], Alpha::Mono(0.5), false)
        .is_err());
    assert!(c
        .add(0, 0, 0, 0, f32::NAN, &[0.0; 3], Alpha::Mono(0.5), false)
        .is_err());
    assert!(c
        .add(0, 0, 0, 0, 1.0, &[0.0; 3], Alpha::Mono(1.5), false)
        .is_err());
    assert!(c.finish_deep().is_err(), "nothing was recorded");
}

/// A fragment: pixel, subpixel, depth, colour, alpha (mono or coloured), cutout.
type Frag = (u32, u32, u32, u32, f32, [f32; 3], Alpha, bool);

fn fragment() -> impl Strategy<Value = Frag> {
    let alpha = prop_oneof![
        (0.0f32..=1.0).prop_map(Alpha::Mono),
        [0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0].prop_map(Alpha::Rgb),
        Just(Alpha::Mono(1.0)),
    ];
    (
        0u32..2,
        0u32..2,
        0u32..2,
        0u32..2,
        0.0f32..10.0,
        [0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0],
        alpha,
        any::<bool>(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_compositor_agrees_with_the_deep_cutout(frags in proptest::collection::vec(fragment(), 0..40)) {
        let mut c = Compositor::new(2, 2, 2, &["R", "G", "B"], Arrival::Unsorted, true).unwrap();
        for &(x, y, sx, sy, z, rgb, a, cut) in &frags {
            c.add(x, y, sx, sy, z, &rgb, a, cut).unwrap();
        }
        let flat = c.finish().unwrap();
        let (elements, holdouts) = c.finish_deep().unwrap();
        // Fragments at one depth composite in arrival order, like the Ordered policy.
        let o = Options { coincidence: Coincidence::Ordered, ..Options::default() };
        let deep = cutout(&elements, &[&holdouts], &o).unwrap();
        // Box-filter the subpixel-resolution cutout; each value is a sum of f32 roundings of
        // values ≤ 1 (four subpixels, ≤ 40 fragments): 1e-6 bounds the difference.
        for y in 0..2 {
            for x in 0..2 {
                for ch in ["R", "G", "B", "A", "AR", "AG", "AB"] {
                    let mut want = 0.0f64;
                    for sy in 0..2 {
                        for sx in 0..2 {
                            want += f64::from(deep.value(2 * x + sx, 2 * y + sy, ch).unwrap()) / 4.0;
                        }
                    }
                    let got = f64::from(flat.value(x, y, ch).unwrap());
                    prop_assert!((got - want).abs() <= 1e-6, "({x},{y}) {ch}: {got} vs {want}");
                }
            }
        }
    }
}
