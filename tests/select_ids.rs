//! Objects by id on the shared `objectid.deep.exr`: the mattes of a partition of its ids (by
//! manifest name and by id) add up to its flatten, pixel by pixel and channel by channel;
//! `deepcut select` writes the library's mattes; the sample-count map counts what the image
//! holds.
//!
//! Tolerance of the sum: every matte and the flatten are composited in f64 and rounded once to
//! f32, and in exact arithmetic the cutouts of a partition sum to the merge (seed eq. 1 and 2),
//! so the f32 sum of k mattes differs from the f32 flatten by at most the k + 1 roundings,
//! 2⁻²⁴ (half an f32 ulp, relative) of each value and of the sum, plus the k - 1 additions' own
//! roundings in f64 (far smaller): 2⁻²⁴·(Σ|mᵢ| + |F|)·2, with 1e-30 absolute for zeros.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::ops::{manifest_ids, sample_counts, select, select_deep, IdSet};
use deepcut::{ChannelData, DeepImage, FlatImage, Options};
use std::collections::BTreeSet;

fn objectid() -> Option<(DeepImage, Vec<String>)> {
    let d = data_dir()?;
    let path = d.join("openexr-test-images/objectid.deep.exr");
    let part = read_deep_part(&path, PartSelector::FirstDeep).unwrap();
    let manifest = part
        .header()
        .attributes
        .iter()
        .find(|a| a.name == "objectID")
        .expect("objectid.deep.exr has its objectID manifest")
        .value
        .clone();
    // The string vector: per entry an int length and the bytes.
    let (mut v, mut entries) = (&manifest[..], Vec::new());
    while !v.is_empty() {
        let n = i32::from_le_bytes(v[..4].try_into().unwrap()) as usize;
        entries.push(String::from_utf8(v[4..4 + n].to_vec()).unwrap());
        v = &v[4 + n..];
    }
    Some((part.to_image().unwrap(), entries))
}

fn ids_of(img: &DeepImage, channel: &str) -> BTreeSet<u32> {
    match &img.channel(channel).unwrap().data {
        ChannelData::Uint(v) => v.iter().copied().collect(),
        _ => panic!("{channel} is not UINT"),
    }
}

fn set(ids: impl IntoIterator<Item = u32>) -> IdSet {
    let mut s = IdSet::new();
    for id in ids {
        s.add(id..=id);
    }
    s
}

/// The largest excess of |Σ mattes − flatten| over the bound of the module docs.
fn worst_excess(mattes: &[FlatImage], whole: &FlatImage) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for name in ["R", "G", "B", "A"] {
        let c = whole.channel_index(name).unwrap();
        let n = whole.channel_names().len();
        for (p, px) in whole.data().chunks_exact(n).enumerate() {
            let f = f64::from(px[c]);
            let (mut sum, mut mag) = (0.0f64, 0.0f64);
            for m in mattes {
                let k = m.channel_index(name).unwrap();
                let v = f64::from(m.data()[p * m.channel_names().len() + k]);
                sum += v;
                mag += v.abs();
            }
            let bound = 2.0 * 2f64.powi(-24) * (mag + f.abs()) + 1e-30;
            worst = worst.max((sum - f).abs() - bound);
        }
    }
    worst
}

#[test]
fn mattes_of_a_partition_of_the_ids_add_up_to_the_flatten() {
    let Some((img, manifest)) = objectid() else {
        return;
    };
    let o = Options::default();
    let whole = deepcut::flatten(&img, &o).unwrap();
    let all = ids_of(&img, "id");
    // By manifest name: the blobs, the circles, and every id the manifest does not name.
    let blobs: BTreeSet<u32> = manifest_ids(&manifest, "blob/*")
        .into_iter()
        .map(|e| e.1)
        .collect();
    let circles: BTreeSet<u32> = manifest_ids(&manifest, "circle/*")
        .into_iter()
        .map(|e| e.1)
        .collect();
    assert!(!blobs.is_empty() && !circles.is_empty());
    let rest: BTreeSet<u32> = all
        .difference(&blobs)
        .filter(|i| !circles.contains(i))
        .copied()
        .collect();
    let groups = [blobs, circles, rest];
    let mattes: Vec<FlatImage> = groups
        .iter()
        .map(|g| select(&img, "id", &set(g.iter().copied()), &[], &o).unwrap())
        .collect();
    let excess = worst_excess(&mattes, &whole);
    assert!(
        excess <= 0.0,
        "three groups: the sum exceeds the bound by {excess:e}"
    );
    // Every id on its own (38 objects): their mattes add up too.
    let singles: Vec<FlatImage> = all
        .iter()
        .map(|&id| select(&img, "id", &set([id]), &[], &o).unwrap())
        .collect();
    let excess = worst_excess(&singles, &whole);
    assert!(
        excess <= 0.0,
        "one id each: the sum exceeds the bound by {excess:e}"
    );
    println!(
        "[figures] objectid.deep.exr: {} ids; mattes of 3 groups and of {} single ids add up \
         to the flatten within 2^-24 (|sum| + |flatten|) x 2",
        all.len(),
        singles.len()
    );
    // Nothing selected is nothing seen; everything selected is the flatten itself.
    let none = select(&img, "id", &IdSet::new(), &[], &o).unwrap();
    let a = none.channel_index("A").unwrap();
    assert!(none
        .data()
        .chunks_exact(none.channel_names().len())
        .all(|p| p[a] == 0.0));
    let everything = select(&img, "id", &set(all.iter().copied()), &[], &o).unwrap();
    assert_eq!(everything.data(), whole.data());
    // The deep matte holds the chosen samples only, and a holdout cuts more out.
    let deep = select_deep(&img, "id", &set(groups[0].iter().copied()), &[], &o).unwrap();
    assert!(ids_of(&deep, "id").is_subset(&groups[0]));
    assert!(select(&img, "nope", &IdSet::new(), &[], &o).is_err());
    assert!(
        select(&img, "A", &IdSet::new(), &[], &o).is_err(),
        "A is not an id channel"
    );
}

#[test]
fn the_file_call_writes_the_librarys_mattes_and_the_counts() {
    use deepcut::files::{self, FileOptions, Outputs, Selection};
    let Some((img, manifest)) = objectid() else {
        return;
    };
    let Some(d) = data_dir() else { return };
    let input = d.join("openexr-test-images/objectid.deep.exr");
    let tmp = Tmp::new("select");
    let (flat, deep) = (tmp.file("blobs.exr"), tmp.file("blobs-deep.exr"));
    let fo = FileOptions {
        flat_type: Some(deepcut::exr::FlatType::Float),
        ..FileOptions::default()
    };
    let quiet = &mut files::quiet();
    let none: [&str; 0] = [];
    let by_name = Selection {
        names: vec!["blob/*".into()],
        ..Selection::default()
    };
    let outputs = Outputs::flat(&flat).with_deep(&deep);
    let done = files::select(&input, &by_name, &none, &outputs, &fo, quiet).unwrap();
    let blobs = set(manifest_ids(&manifest, "blob/*").into_iter().map(|e| e.1));
    assert_eq!(done.channel, "id");
    // Distinct ids: the manifest lists some objects more than once.
    let distinct: std::collections::BTreeSet<u32> = manifest_ids(&manifest, "blob/*")
        .into_iter()
        .map(|e| e.1)
        .collect();
    assert_eq!(done.named, distinct.len());
    let want = select(&img, "id", &blobs, &[], &Options::default()).unwrap();
    common::flat::assert_holds(&flat, &want);
    let kept = ids_of(
        &read_deep_part(&deep, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap(),
        "id",
    );
    assert!(kept.iter().all(|&i| blobs.contains(i)));
    // Ids by number, the same objects.
    let by_id = tmp.file("by-id.exr");
    let ids = Selection {
        ids: manifest_ids(&manifest, "blob/*")
            .iter()
            .map(|e| e.1..=e.1)
            .collect(),
        ..Selection::default()
    };
    files::select(&input, &ids, &none, &Outputs::flat(&by_id), &fo, quiet).unwrap();
    assert!(std::fs::read(&by_id).unwrap() == std::fs::read(&flat).unwrap());
    // Nothing to select, and a name nothing matches, are refused.
    let nothing = Selection::default();
    let refused = files::select(&input, &nothing, &none, &Outputs::flat(&by_id), &fo, quiet);
    assert_eq!(
        refused.unwrap_err().kind(),
        deepcut::ErrorKind::InvalidArgument
    );
    let teapot = Selection {
        names: vec!["teapot*".into()],
        ..Selection::default()
    };
    let missing = files::select(&input, &teapot, &none, &Outputs::flat(&by_id), &fo, quiet);
    assert!(missing
        .unwrap_err()
        .message()
        .contains("no object of the manifest"));
    // The counts map samples per pixel.
    let counts = tmp.file("counts.exr");
    files::counts(&input, &counts, &FileOptions::default(), quiet).unwrap();
    let map = sample_counts(&img);
    let file = exr::prelude::read_first_flat_layer_from_file(&counts).unwrap();
    let samples = file
        .layer_data
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "samples")
        .unwrap();
    let total: u64 = (0..samples.sample_data.len())
        .map(|p| samples.sample_data.value_by_flat_index(p).to_f32() as u64)
        .sum();
    assert_eq!(total, img.total_samples() as u64);
    for (p, n) in img.counts().enumerate() {
        assert_eq!(map.ids()[2 * p] as usize, n);
        assert_eq!(map.ids()[2 * p + 1], 0, "no volumes in this file");
    }
}

#[test]
fn counts_tell_volumes_from_points() {
    use deepcut::{Channel, SampleType, Window};
    let f = |name: &str, v: Vec<f32>| Channel {
        name: name.into(),
        sample_type: SampleType::Float,
        data: ChannelData::Float(v),
    };
    // Pixel 0: a point and a volume; pixel 1: nothing; pixel 2: two volumes.
    let img = DeepImage::new(
        Window::new(0, 0, 2, 0),
        &[2, 0, 2],
        vec![
            f("Z", vec![1.0, 2.0, 1.0, 3.0]),
            f("ZBack", vec![1.0, 2.5, 2.0, 4.0]),
            f("A", vec![0.5, 0.5, 0.2, 0.3]),
        ],
    )
    .unwrap();
    let map = sample_counts(&img);
    assert_eq!(map.id_names(), ["samples", "volumes"]);
    assert_eq!(map.ids(), [2, 1, 0, 0, 2, 2]);
}
