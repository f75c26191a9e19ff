//! Per-subpixel compositing on small cases with answers worked by hand.

use crate::channel::Channel;
use crate::engine::Part;
use crate::image::DeepImage;
use crate::ops::{composite_flat, cutout, cutout_deep, flatten, merge, merge_flat, tidy};
use crate::options::{DepthMode, Model, Options, Subpixel};
use crate::subpixel::{Flags, Meta, SpMask, FLAGS, SP1, SP2};
use crate::window::Window;

/// A sample: z, zback, alpha, rgb, mask, flags.
#[derive(Clone, Copy)]
struct S(f32, f32, f32, [f32; 3], u64, u32);

/// A one-pixel image of `samples` with mask and flags channels.
fn pixel(samples: &[S]) -> DeepImage {
    let col = |f: &dyn Fn(&S) -> f32| samples.iter().map(f).collect::<Vec<f32>>();
    DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[samples.len() as u32],
        vec![
            Channel::float("Z", col(&|s| s.0)),
            Channel::float("ZBack", col(&|s| s.1)),
            Channel::float("A", col(&|s| s.2)),
            Channel::float("R", col(&|s| s.3[0])),
            Channel::float("G", col(&|s| s.3[1])),
            Channel::float("B", col(&|s| s.3[2])),
            Channel::uint(SP1, samples.iter().map(|s| s.4 as u32).collect()),
            Channel::uint(SP2, samples.iter().map(|s| (s.4 >> 32) as u32).collect()),
            Channel::uint(FLAGS, samples.iter().map(|s| s.5).collect()),
        ],
    )
    .unwrap()
}

/// The left half of the pixel (columns 0–3 of every row).
const LEFT: u64 = 0x0f0f_0f0f_0f0f_0f0f;
const RIGHT: u64 = !LEFT;

fn values(flat: &crate::FlatImage) -> Vec<f32> {
    flat.pixel(0, 0).to_vec()
}

#[test]
fn two_half_covering_surfaces_stay_side_by_side() {
    let a = pixel(&[S(1.0, 1.0, 1.0, [1.0, 0.0, 0.0], LEFT, 0)]);
    let b = pixel(&[S(2.0, 2.0, 1.0, [0.0, 1.0, 0.0], RIGHT, 0)]);
    let on = Options::default();
    let off = Options {
        subpixel: Subpixel::Off,
        ..Options::default()
    };
    // R, G, B, A, Z.
    assert_eq!(
        values(&merge_flat(&[&a, &b], &off).unwrap()),
        [1.0, 0.0, 0.0, 1.0, 1.0]
    );
    assert_eq!(
        values(&merge_flat(&[&a, &b], &on).unwrap()),
        [0.5, 0.5, 0.0, 1.0, 1.0]
    );
    let opaque = Options {
        depth: DepthMode::Opaque,
        ..on
    };
    assert_eq!(values(&merge_flat(&[&a, &b], &opaque).unwrap())[4], 2.0);
    let weighted = Options {
        depth: DepthMode::Weighted,
        ..on
    };
    assert_eq!(values(&merge_flat(&[&a, &b], &weighted).unwrap())[4], 1.5);
    // The deep merge keeps both samples and their masks, and flattens to the flat merge.
    let m = merge(&[&a, &b], &on).unwrap();
    assert_eq!(m.total_samples(), 2);
    let meta = Meta::of(&m);
    assert_eq!((meta.mask(0), meta.mask(1)), (SpMask(LEFT), SpMask(RIGHT)));
    assert_eq!(
        values(&flatten(&m, &on).unwrap()),
        [0.5, 0.5, 0.0, 1.0, 1.0]
    );
    // Each cut by the other: each shows its own half, and they add up to the merge.
    let ca = cutout(&a, &[&b], &on).unwrap();
    let cb = cutout(&b, &[&a], &on).unwrap();
    assert_eq!(values(&ca), [0.5, 0.0, 0.0, 0.5, 1.0]);
    assert_eq!(values(&cb), [0.0, 0.5, 0.0, 0.5, 2.0]);
    let da = cutout_deep(&a, &[&b], &on).unwrap();
    assert_eq!(values(&flatten(&da, &on).unwrap()), values(&ca));
    // Flat results carry no mask or flags channel.
    assert!(merge_flat(&[&a, &b], &on).unwrap().id_names().is_empty());
}

#[test]
fn a_fog_behind_two_half_surfaces_shows_through_neither() {
    let fog = pixel(&[S(5.0, 9.0, 0.5, [0.0, 0.0, 0.5], 0, 0)]);
    let a = pixel(&[S(1.0, 1.0, 1.0, [1.0, 0.0, 0.0], LEFT, 0)]);
    let b = pixel(&[S(2.0, 2.0, 0.5, [0.0, 0.5, 0.0], RIGHT, 0)]);
    let on = Options::default();
    let m = values(&merge_flat(&[&fog, &a, &b], &on).unwrap());
    // Left: red. Right: half green, then the fog at half through the rest.
    let want = [
        0.5,
        0.25,
        0.5 * 0.5 * 0.5,
        0.5 + 0.5 * (0.5 + 0.5 * 0.5),
        1.0,
    ];
    for (g, w) in m.iter().zip(want) {
        assert!((g - w).abs() <= 1e-7, "{m:?}");
    }
    // The deep merge keeps the fog whole and the two surfaces apart.
    let deep = merge(&[&fog, &a, &b], &on).unwrap();
    assert_eq!(deep.total_samples(), 3);
    assert_eq!(values(&flatten(&deep, &on).unwrap()), m);
    // ADD: the three cutouts by the others add up to the merge.
    let imgs = [&fog, &a, &b];
    let mut sum = vec![0.0f64; 4];
    for k in 0..3 {
        let others: Vec<&DeepImage> = (0..3).filter(|&j| j != k).map(|j| imgs[j]).collect();
        let c = values(&cutout(imgs[k], &others, &on).unwrap());
        for (s, v) in sum.iter_mut().zip(&c) {
            *s += f64::from(*v);
        }
    }
    for (s, v) in sum.iter().zip(&m) {
        assert!((s - f64::from(*v)).abs() <= 3e-7, "{sum:?} {m:?}");
    }
}

#[test]
fn full_masks_give_todays_bits() {
    let plain = pixel(&[
        S(1.0, 3.0, 0.3, [0.1, 0.2, 0.3], 0, 0),
        S(2.0, 2.0, 0.6, [0.4, 0.1, 0.0], u64::MAX, 0),
    ]);
    let on = Options::default();
    let off = Options {
        subpixel: Subpixel::Off,
        ..on
    };
    assert_eq!(
        flatten(&plain, &on).unwrap(),
        flatten(&plain, &off).unwrap()
    );
    assert_eq!(tidy(&plain, &on).unwrap(), tidy(&plain, &off).unwrap());
}

#[test]
fn a_hard_surface_flag_reads_the_sample_linear() {
    let vol = |flags| pixel(&[S(1.0, 3.0, 0.8, [0.4, 0.2, 0.1], 0, flags)]);
    let behind = pixel(&[S(2.0, 2.0, 1.0, [0.0, 0.0, 1.0], 0, 0)]);
    let on = Options::default();
    let linear = Options {
        model: Model::Linear,
        subpixel: Subpixel::Off,
        ..on
    };
    let flagged = merge_flat(&[&vol(Flags::LINEAR_INTERP), &behind], &on).unwrap();
    let unflagged = merge_flat(&[&vol(0), &behind], &linear).unwrap();
    for (a, b) in values(&flagged).iter().zip(values(&unflagged)) {
        assert!((a - b).abs() <= 1e-7, "{a} {b}");
    }
    assert_ne!(
        values(&flagged),
        values(&merge_flat(&[&vol(0), &behind], &on).unwrap())
    );
}

#[test]
fn a_matte_sample_cuts_out_and_shows_nothing() {
    let img = pixel(&[
        S(1.0, 1.0, 1.0, [0.7, 0.7, 0.7], LEFT, Flags::MATTE_OBJECT),
        S(2.0, 2.0, 1.0, [0.0, 1.0, 0.0], 0, 0),
    ]);
    let f = values(&flatten(&img, &Options::default()).unwrap());
    assert_eq!(f, [0.0, 0.5, 0.0, 0.5, 2.0]);
    // As a holdout image of the matte's own sample would.
    let matte = pixel(&[S(1.0, 1.0, 1.0, [0.7, 0.7, 0.7], LEFT, 0)]);
    let green = pixel(&[S(2.0, 2.0, 1.0, [0.0, 1.0, 0.0], 0, 0)]);
    let c = composite_flat(
        &[(&green, Part::Element), (&matte, Part::Holdout)],
        &Options::default(),
    )
    .unwrap();
    assert_eq!(values(&c), f);
}

#[test]
fn additive_partial_samples_sum_before_going_over() {
    // Two half-coverage additive samples of one surface, then an opaque one behind: OpenDCX
    // adds the two under the same visibility and then lets the back one through what is left.
    let half = Flags::ADDITIVE | 0x8000;
    let img = pixel(&[
        S(1.0, 1.0, 0.5, [0.5, 0.0, 0.0], 0, half),
        S(1.0, 1.0, 0.5, [0.0, 0.5, 0.0], 0, half),
        S(2.0, 2.0, 1.0, [0.0, 0.0, 1.0], 0, 0),
    ]);
    let f = values(&flatten(&img, &Options::default()).unwrap());
    assert_eq!(f, [0.5, 0.5, 0.0, 1.0, 1.0]);
    let img = pixel(&[
        S(1.0, 1.0, 0.25, [0.25, 0.0, 0.0], 0, half),
        S(1.0, 1.0, 0.25, [0.0, 0.25, 0.0], 0, half),
        S(2.0, 2.0, 1.0, [0.0, 0.0, 1.0], 0, 0),
    ]);
    let f = values(&flatten(&img, &Options::default()).unwrap());
    assert_eq!(f, [0.25, 0.25, 0.5, 1.0, 1.0]);
}
