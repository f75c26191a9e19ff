//! UINT id channels of flat results: the id of the front-most sample that is seen (see
//! `deepcut::FlatImage`), on hand-derived pixels, on the shared `objectid` file against a
//! reference taken straight from its samples, and through the flat EXR writer and the command.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::flat::NO_ID;
use deepcut::ops::{composite_flat, cutout, flatten, merge_flat};
use deepcut::{Channel, Coincidence, DeepImage, FlatImage, Options, Part, Window};

/// One sample: depth, back depth, alpha, id (`None`: the image has no id channel).
type S = (f32, f32, f32, Option<u32>);

/// An image over `window` with one list of samples per pixel, row-major; channels Z, ZBack,
/// A, R and, when any sample has one, `id`.
fn image(window: Window, pixels: &[Vec<S>]) -> DeepImage {
    let all: Vec<S> = pixels.iter().flatten().copied().collect();
    let counts: Vec<u32> = pixels.iter().map(|p| p.len() as u32).collect();
    let mut channels = vec![
        Channel::float("Z", all.iter().map(|s| s.0).collect()),
        Channel::float("ZBack", all.iter().map(|s| s.1).collect()),
        Channel::float("A", all.iter().map(|s| s.2).collect()),
        Channel::float("R", all.iter().map(|s| s.2 * 0.5).collect()),
    ];
    if all.iter().any(|s| s.3.is_some()) {
        channels.push(Channel::uint(
            "id",
            all.iter().map(|s| s.3.unwrap_or(0)).collect(),
        ));
    }
    DeepImage::new(window, &counts, channels).unwrap()
}

fn one(samples: &[S]) -> DeepImage {
    image(Window::new(0, 0, 0, 0), &[samples.to_vec()])
}

fn pt(z: f32, a: f32, id: u32) -> S {
    (z, z, a, Some(id))
}

fn id_of(flat: &FlatImage, x: i32) -> u32 {
    flat.id(x, 0, "id").expect("an id channel and the pixel")
}

/// Every coincidence policy: the rule does not depend on it in these cases.
fn all_options() -> Vec<Options> {
    [Coincidence::Symmetric, Coincidence::Ordered]
        .map(|coincidence| Options {
            coincidence,
            ..Options::default()
        })
        .to_vec()
}

#[test]
fn the_front_sample_that_is_seen_gives_the_id() {
    for o in all_options() {
        // (front alpha, expected id): opaque and semi-transparent fronts are seen; a fully
        // transparent one is not, so the sample behind it is.
        for (front, want) in [(1.0, 7), (0.5, 7), (0.01, 7), (0.0, 9)] {
            // Stored back to front: the depth order decides, not the storage.
            let img = one(&[pt(2.0, 1.0, 9), pt(1.0, front, 7)]);
            assert_eq!(id_of(&flatten(&img, &o).unwrap(), 0), want, "front {front}");
        }
        // Nothing seen, or nothing there: no id.
        let clear = one(&[pt(1.0, 0.0, 7), pt(2.0, 0.0, 9)]);
        assert_eq!(id_of(&flatten(&clear, &o).unwrap(), 0), NO_ID);
        let two = image(Window::new(0, 0, 1, 0), &[vec![], vec![pt(3.0, 0.25, 5)]]);
        let flat = flatten(&two, &o).unwrap();
        assert_eq!((id_of(&flat, 0), id_of(&flat, 1)), (NO_ID, 5));
        // A volume that starts in front of a point is seen first.
        let vol = one(&[pt(2.0, 1.0, 4), (1.0, 3.0, 0.5, Some(3))]);
        assert_eq!(id_of(&flatten(&vol, &o).unwrap(), 0), 3);
    }
}

#[test]
fn coincident_samples_give_the_largest_share_then_the_first() {
    for o in all_options() {
        // 0.6 behind 0.3 in storage: the larger share under both policies.
        let img = one(&[pt(1.0, 0.3, 4), pt(1.0, 0.6, 5), pt(2.0, 1.0, 6)]);
        assert_eq!(id_of(&flatten(&img, &o).unwrap(), 0), 5, "{o:?}");
        // Equal alphas in one input: the first stored.
        let img = one(&[pt(1.0, 0.5, 4), pt(1.0, 0.5, 5)]);
        assert_eq!(id_of(&flatten(&img, &Options::default()).unwrap(), 0), 4);
    }
    // Equal alphas across inputs: the first input.
    let (a, b) = (one(&[pt(1.0, 0.5, 4)]), one(&[pt(1.0, 0.5, 5)]));
    let o = Options::default();
    assert_eq!(id_of(&merge_flat(&[&a, &b], &o).unwrap(), 0), 4);
    assert_eq!(id_of(&merge_flat(&[&b, &a], &o).unwrap(), 0), 5);
}

#[test]
fn holdouts_hide_ids_and_carry_none() {
    let o = Options::default();
    let element = one(&[pt(2.0, 0.8, 7)]);
    // (holdout sample, expected id): an opaque holdout in front hides everything; a
    // semi-transparent one lets the element be seen, and its own id is never carried.
    for (holdout, want) in [
        (pt(1.0, 1.0, 99), NO_ID),
        (pt(1.0, 0.5, 99), 7),
        (pt(3.0, 1.0, 99), 7),
        (pt(2.0, 0.5, 99), 7),
    ] {
        let h = one(&[holdout]);
        assert_eq!(
            id_of(&cutout(&element, &[&h], &o).unwrap(), 0),
            want,
            "{holdout:?}"
        );
        let parts = [(&h, Part::Holdout), (&element, Part::Element)];
        assert_eq!(id_of(&composite_flat(&parts, &o).unwrap(), 0), want);
    }
}

#[test]
fn a_seen_sample_without_the_channel_has_no_id() {
    let o = Options::default();
    let plain = one(&[(1.0, 1.0, 0.5, None)]);
    let with = one(&[pt(2.0, 1.0, 5)]);
    assert_eq!(id_of(&merge_flat(&[&plain, &with], &o).unwrap(), 0), NO_ID);
    assert!(flatten(&plain, &o).unwrap().id_names().is_empty());
}

/// The ids the rule gives pixel (`x`, `y`) of `img`, found from its samples alone: sort by
/// depth (stably), keep those with alpha > 0, take the front-most, and among those at its
/// depth the largest alpha, then the first stored.
fn reference_ids(img: &DeepImage, x: i32, y: i32, names: &[String]) -> Vec<u32> {
    let (z, a) = (img.float("Z").unwrap(), img.float("A").unwrap());
    let mut seen: Vec<usize> = img.samples_at(x, y).filter(|&i| a[i] > 0.0).collect();
    seen.sort_by(|&i, &j| z[i].total_cmp(&z[j]));
    let Some(&first) = seen.first() else {
        return vec![0; names.len()];
    };
    let mut best = first;
    for &i in seen.iter().take_while(|&&i| z[i] == z[first]) {
        if a[i] > a[best] {
            best = i;
        }
    }
    names
        .iter()
        .map(|n| img.channel(n).unwrap().data.as_uint().unwrap()[best])
        .collect()
}

#[test]
fn objectid_file_matches_a_reference_from_its_samples() {
    let Some(dir) = data_dir() else { return };
    let path = dir.join("openexr-test-images/objectid.deep.exr");
    let img = deepcut::exr::read_deep(&path, deepcut::exr::PartSelector::FirstDeep).unwrap();
    let names: Vec<String> = img
        .channels()
        .iter()
        .filter(|c| c.data.as_uint().is_some())
        .map(|c| c.name.clone())
        .collect();
    assert!(!names.is_empty(), "the file has UINT channels");
    let flat = flatten(&img, &Options::default()).unwrap();
    assert_eq!(flat.id_names(), &names[..]);
    let w = img.window();
    let mut with_id = 0;
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            let want = reference_ids(&img, x, y, &names);
            let got: Vec<u32> = names.iter().map(|n| flat.id(x, y, n).unwrap()).collect();
            assert_eq!(got, want, "pixel ({x}, {y})");
            with_id += usize::from(want.iter().any(|&i| i != 0));
        }
    }
    assert!(with_id > 0, "some pixel has an id");

    // Written as UINT channels and read back by the exr crate, then as the file call writes it.
    let tmp = Tmp::new("flat-ids");
    let file = tmp.file("objectid.exr");
    deepcut::exr::write_flat(&file, &flat, deepcut::exr::FlatType::Half).unwrap();
    check_file(&file, &img, &names);
    let streamed = tmp.file("streamed.exr");
    let fo = deepcut::files::FileOptions::default();
    deepcut::files::flatten(&path, &streamed, &fo, &mut deepcut::files::quiet()).unwrap();
    check_file(&streamed, &img, &names);
    // Read back by the library's flat reader: the ids as ids, exact (hashes above 2^24 too).
    let back = deepcut::exr::read_flat(&streamed).unwrap();
    assert_eq!(back.id_names(), &names[..]);
    assert_eq!(back.ids(), flat.ids());
    assert!(
        flat.ids().iter().any(|&i| i > 1 << 24),
        "ids that a float cannot hold"
    );
}

/// The flat file `path` holds each of `names` as a UINT channel equal to the reference ids.
fn check_file(path: &str, img: &DeepImage, names: &[String]) {
    use exr::prelude::FlatSamples;
    let read = exr::prelude::read_first_flat_layer_from_file(path).unwrap();
    let layer = read.layer_data;
    let (x0, y0) = (
        layer.attributes.layer_position.x(),
        layer.attributes.layer_position.y(),
    );
    let width = layer.size.width();
    for (k, name) in names.iter().enumerate() {
        let ch = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == *name)
            .unwrap_or_else(|| panic!("{path}: no channel {name}"));
        let FlatSamples::U32(values) = &ch.sample_data else {
            panic!("{path}: {name} is not UINT");
        };
        for (i, &v) in values.iter().enumerate() {
            let (x, y) = (x0 + (i % width) as i32, y0 + (i / width) as i32);
            assert_eq!(
                v,
                reference_ids(img, x, y, names)[k],
                "{path}: ({x}, {y}) {name}"
            );
        }
    }
}
