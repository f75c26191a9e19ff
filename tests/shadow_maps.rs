//! Deep shadow maps: lookups against hand-derived transmittances for both models, coloured
//! maps, merging, and the filtered lookup.

mod common;

use common::coloured_pixel;
use common::volumes::{v, volume_image, volume_pixel};
use deepcut::shadow::ShadowMap;
use deepcut::{Model, Options, Window};

fn model(m: Model) -> Options {
    Options {
        model: m,
        ..Options::default()
    }
}

fn close(got: [f64; 3], want: f64) {
    for g in got {
        // Lookups are f64 evaluations of exp/log or rationals: 1e-15 is a few ulps.
        assert!((g - want).abs() <= 1e-15, "{got:?} vs {want}");
    }
}

#[test]
fn lookups_follow_each_model_inside_volumes() {
    // A volume over [0, 2] of α = .75 and a point of α = .5 at 3.
    let img = volume_pixel(&[
        v(0.0, 2.0, 0.75, 0.3, 0.3, 0.3),
        v(3.0, 3.0, 0.5, 0.1, 0.1, 0.1),
    ]);
    // Exponential: T(1) = (1 - .75)^(1/2) = .5; linear: 1 - .75/2 = .625.
    let e = ShadowMap::from_image(&img, &model(Model::Exponential)).unwrap();
    let l = ShadowMap::from_image(&img, &model(Model::Linear)).unwrap();
    close(e.transmittance(0, 0, -1.0).unwrap(), 1.0);
    close(e.transmittance(0, 0, 1.0).unwrap(), 0.5);
    close(l.transmittance(0, 0, 1.0).unwrap(), 0.625);
    // Behind the volume, before the point: .25; at the point (kept) and beyond: .125.
    close(e.transmittance(0, 0, 2.5).unwrap(), 0.25);
    close(e.transmittance(0, 0, 3.0).unwrap(), 0.125);
    close(l.transmittance(0, 0, 10.0).unwrap(), 0.125);
    // Outside the window nothing is in the way.
    close(e.transmittance(5, 5, 10.0).unwrap(), 1.0);
}

#[test]
fn coloured_maps_filter_per_channel() {
    // A red-blocking filter: R transmittance 0, G and B 1.
    let img = coloured_pixel(&[(1.0, [1.0, 0.0, 0.5], [0.0, 0.0, 0.0])]);
    let m = ShadowMap::from_image(&img, &Options::default()).unwrap();
    assert_eq!(m.transmittance(0, 0, 2.0).unwrap(), [0.0, 1.0, 0.5]);
}

#[test]
fn merged_maps_multiply() {
    let a = ShadowMap::from_image(
        &volume_pixel(&[v(1.0, 1.0, 0.5, 0.0, 0.0, 0.0)]),
        &Options::default(),
    )
    .unwrap();
    let b = ShadowMap::from_image(
        &volume_pixel(&[v(2.0, 4.0, 0.75, 0.0, 0.0, 0.0)]),
        &Options::default(),
    )
    .unwrap();
    let m = ShadowMap::merge(&[&a, &b], &Options::default()).unwrap();
    close(m.transmittance(0, 0, 1.5).unwrap(), 0.5);
    close(m.transmittance(0, 0, 3.0).unwrap(), 0.25);
    close(m.transmittance(0, 0, 9.0).unwrap(), 0.125);
}

#[test]
fn the_filtered_lookup_is_bilinear_between_pixel_centres() {
    // Pixel 0 is open, pixel 1 opaque from z = 1.
    let img = volume_image(
        Window::new(0, 0, 1, 0),
        &[vec![], vec![v(1.0, 1.0, 1.0, 0.0, 0.0, 0.0)]],
    );
    let m = ShadowMap::from_image(&img, &Options::default()).unwrap();
    close(m.filtered(0.5, 0.5, 2.0).unwrap(), 1.0);
    close(m.filtered(1.0, 0.5, 2.0).unwrap(), 0.5);
    close(m.filtered(1.25, 0.5, 2.0).unwrap(), 0.25);
    close(m.filtered(1.0, 0.5, 0.5).unwrap(), 1.0);
}
