//! OpenDCX's subpixel masks and flags in files and on the shared data: read and written as
//! OpenDCX stores them (FLOAT channels), carried bit for bit through every operation that
//! keeps samples, and an image whose masks are all full composites to today's bits.

mod common;

use common::masks::{some_mask, with_masks, without_masks};
use common::tmp::Tmp;
use deepcut::exr::{read_deep, read_headers, write_deep_to_vec, PartSelector, WriteOptions};
use deepcut::subpixel::{Meta, FLAGS, SP1, SP2};
use deepcut::{
    cutout, cutout_deep, flatten, merge, merge_flat, ops, tidy, Channel, DeepImage, Options,
    SampleType, Window,
};

fn shared(name: &str) -> Option<DeepImage> {
    let dir = common::data::data_dir()?;
    Some(read_deep(dir.join(name), PartSelector::FirstDeep).unwrap())
}

/// A one-pixel image of `n` samples with masks and flags as given.
fn masked_pixel(masks: &[u64], flags: &[u32]) -> DeepImage {
    let n = masks.len();
    DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[n as u32],
        vec![
            Channel::float("Z", (0..n).map(|i| i as f32 + 1.0).collect()),
            Channel::half("A", vec![0.5; n]),
            Channel::half("R", vec![0.25; n]),
            Channel::uint(SP1, masks.iter().map(|m| *m as u32).collect()),
            Channel::uint(SP2, masks.iter().map(|m| (*m >> 32) as u32).collect()),
            Channel::uint(FLAGS, flags.to_vec()),
        ],
    )
    .unwrap()
}

#[test]
fn masks_and_flags_are_written_as_opendcx_floats_and_read_back_bit_for_bit() {
    // Bit patterns that are NaNs, infinities and denormals as floats.
    let masks = [
        0x7fc0_0001_ffff_fffe,
        0x0000_0001_7f80_0000,
        0xffff_ffff_0000_0001,
    ];
    let flags = [0x1, 0x8006, 0xff07];
    let img = masked_pixel(&masks, &flags);
    let bytes = write_deep_to_vec(&img, &WriteOptions::default()).unwrap();
    let header = &read_headers(&bytes).unwrap()[0];
    for name in [SP1, SP2, FLAGS] {
        let c = header.channels.iter().find(|c| c.name == name).unwrap();
        assert_eq!(
            c.sample_type,
            SampleType::Float,
            "{name} is stored as FLOAT"
        );
    }
    let back = deepcut::exr::read_deep_bytes(&bytes, PartSelector::FirstDeep).unwrap();
    for c in img.channels() {
        assert_eq!(back.channel(&c.name), Some(c), "{}", c.name);
    }
    // The flags are stored as the floats of their values, as OpenDCX's DeepFlags::toFloat.
    let part = deepcut::exr::read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 1).unwrap();
    assert_eq!(
        part.channels()
            .iter()
            .find(|c| c.name == FLAGS)
            .unwrap()
            .sample_type,
        SampleType::Uint
    );
}

#[test]
fn old_names_are_read_as_the_new_ones() {
    let n = 2;
    let img = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[n],
        vec![
            Channel::float("Z", vec![1.0, 2.0]),
            Channel::float("A", vec![0.5, 0.5]),
            Channel::uint("spmask.1", vec![0xf0f0_f0f0, 0]),
            Channel::uint("spmask.2", vec![0xffff_ffff, 0]),
            Channel::uint("spmask.3", vec![2, 0]),
        ],
    )
    .unwrap();
    let bytes = write_deep_to_vec(&img, &WriteOptions::default()).unwrap();
    let types: Vec<SampleType> = read_headers(&bytes).unwrap()[0]
        .channels
        .iter()
        .map(|c| c.sample_type)
        .collect();
    assert!(types.iter().all(|t| *t == SampleType::Float), "{types:?}");
    let back = deepcut::exr::read_deep_bytes(&bytes, PartSelector::FirstDeep).unwrap();
    let meta = Meta::of(&back);
    assert_eq!(meta.mask(0).0, 0xffff_ffff_f0f0_f0f0);
    assert!(meta.flags(0).matte() && meta.mask(1).is_full());
    assert!(back.channel("spmask.1").is_none());
}

#[test]
fn bad_masks_and_flags_are_refused_naming_the_file_and_the_channel() {
    let t = Tmp::new("subpixel-bad");
    let refused = |img: &DeepImage, name: &str, patch: Option<(&[u8], &[u8])>| -> String {
        let path = t.file(name);
        let mut bytes = write_deep_to_vec(img, &WriteOptions::default()).unwrap();
        if let Some((from, to)) = patch {
            let at = bytes.windows(from.len()).position(|w| w == from).unwrap();
            bytes[at..at + to.len()].copy_from_slice(to);
        }
        std::fs::write(&path, &bytes).unwrap();
        let e = read_deep(&path, PartSelector::FirstDeep)
            .unwrap_err()
            .message()
            .to_string();
        assert!(e.contains(name), "{e}");
        e
    };
    // A mask in HALF channels: half of its bits are gone.
    let half = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[1],
        vec![
            Channel::float("Z", vec![1.0]),
            Channel::float("A", vec![0.5]),
            Channel::half(SP1, vec![1.0]),
            Channel::half(SP2, vec![1.0]),
        ],
    )
    .unwrap();
    let e = refused(&half, "half.exr", None);
    assert!(e.contains("deepabuf.sp1") && e.contains("HALF"), "{e}");
    // Undefined flag bits (OpenDCX's reserved 0x10000) and a flag that is no whole number.
    let e = refused(&masked_pixel(&[0], &[0x10000]), "reserved.exr", None);
    assert!(
        e.contains("deepmeta.flags") && e.contains("undefined bits 0x10000"),
        "{e}"
    );
    let fraction = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[1],
        vec![
            Channel::float("Z", vec![1.0]),
            Channel::float("A", vec![0.5]),
            Channel::float(FLAGS, vec![1.5]),
        ],
    )
    .unwrap();
    let e = refused(&fraction, "fraction.exr", None);
    assert!(e.contains("deepmeta.flags") && e.contains("1.5"), "{e}");
    // Masks on a part without alpha: the file's `A` renamed `C` in its channel list.
    let e = refused(
        &masked_pixel(&[1], &[0]),
        "no_alpha.exr",
        Some((b"A\0\x01\0\0\0", b"C")),
    );
    assert!(
        e.contains("without alpha") && e.contains("deepabuf.sp1"),
        "{e}"
    );
}

/// The three LowResLeftView layers with masks: every sample full (all bits, or none).
fn full_masked() -> Option<[(DeepImage, DeepImage); 3]> {
    let layers = ["Balls", "Leaves", "Trunks"]
        .map(|n| shared(&format!("openexr-images/v2/LowResLeftView/{n}.exr")));
    if layers.iter().any(Option::is_none) {
        return None;
    }
    Some(layers.map(|img| {
        let img = img.unwrap();
        let masked = with_masks(&img, |i| if i % 2 == 0 { 0 } else { u64::MAX }, |_| 0);
        (img, masked)
    }))
}

#[test]
fn full_masks_composite_to_todays_bits_on_the_shared_scene() {
    let Some([(b, bm), (l, lm), (t, tm)]) = full_masked() else {
        return;
    };
    let o = Options::default();
    assert_eq!(flatten(&bm, &o).unwrap(), flatten(&b, &o).unwrap());
    assert_eq!(
        merge_flat(&[&bm, &lm, &tm], &o).unwrap(),
        merge_flat(&[&b, &l, &t], &o).unwrap()
    );
    assert_eq!(
        cutout(&lm, &[&bm, &tm], &o).unwrap(),
        cutout(&l, &[&b, &t], &o).unwrap()
    );
    // Deep results: the same samples, bit for bit, with the masks carried beside them.
    let deep = merge(&[&bm, &lm, &tm], &o).unwrap();
    assert_eq!(without_masks(&deep), merge(&[&b, &l, &t], &o).unwrap());
    assert!(Meta::of(&deep).plain(0..deep.total_samples()));
    let cut = cutout_deep(&tm, &[&bm, &lm], &o).unwrap();
    assert_eq!(without_masks(&cut), cutout_deep(&t, &[&b, &l], &o).unwrap());
    assert_eq!(
        without_masks(&tidy(&lm, &o).unwrap()),
        tidy(&l, &o).unwrap()
    );
}

#[test]
fn partial_masks_travel_through_the_operations_that_keep_samples() {
    let Some(balls) = shared("openexr-images/v2/LowResLeftView/Balls.exr") else {
        return;
    };
    let o = Options::default();
    let m = with_masks(&balls, |i| some_mask(i, 1), |i| (i % 3 == 0) as u32);
    let meta = Meta::of(&m);
    let key = |img: &DeepImage, i: usize| {
        let z = img.float("Z").unwrap()[i];
        let mm = Meta::of(img);
        (z.to_bits(), mm.mask(i).coverage(), mm.flags(i).0)
    };
    let sorted_keys = |img: &DeepImage| {
        let mut k: Vec<_> = (0..img.total_samples()).map(|i| key(img, i)).collect();
        k.sort();
        k
    };
    // Crop and slice copy samples (and pieces of volumes) with their masks and flags.
    let w = balls.window();
    let inner = Window::new(w.x_min + 40, w.y_min + 30, w.x_max - 50, w.y_max - 20);
    let c = ops::crop(&m, inner).unwrap();
    assert!(Meta::of(&c).present());
    for y in inner.y_min..=inner.y_max {
        for x in inner.x_min..=inner.x_max {
            let (a, b) = (m.samples_at(x, y), c.samples_at(x, y));
            assert_eq!(a.len(), b.len());
            for (i, j) in a.zip(b) {
                assert_eq!(key(&m, i), key(&c, j));
            }
        }
    }
    let near = ops::slice(&m, 0.0, 160.0, &o).unwrap();
    let far = ops::slice(&m, 160.0, 1e9, &o).unwrap();
    let mut pieces = sorted_keys(&near);
    pieces.extend(sorted_keys(&far));
    pieces.sort();
    assert_eq!(
        pieces,
        sorted_keys(&m),
        "Balls has point samples only: slices partition them"
    );
    // Tidy and a merge with an image of other masks keep every sample's mask: here no two
    // samples of one pixel share depth, mask and flags, so every sample stays as it was.
    let t = tidy(&m, &o).unwrap();
    assert_eq!(sorted_keys(&t), sorted_keys(&m));
    // Select cuts the chosen samples out by the others per subpixel: the mattes of ids 0 and
    // 1 add up to the flatten within their three f32 roundings, 2^-24 relative each (the
    // bound of tests/select_ids.rs, doubled for the f64 sums' own rounding).
    let ids: Vec<u32> = (0..m.total_samples()).map(|i| (i % 2) as u32).collect();
    let mut channels = m.channels().to_vec();
    channels.push(Channel::uint("id", ids));
    let counts: Vec<u32> = m.counts().map(|c| c as u32).collect();
    let with_ids = DeepImage::new(m.window(), &counts, channels).unwrap();
    let matte = |id: u32| {
        let mut set = ops::IdSet::new();
        set.add(id..=id);
        ops::select(&with_ids, "id", &set, &[], &o).unwrap()
    };
    let (m0, m1, whole) = (matte(0), matte(1), flatten(&with_ids, &o).unwrap());
    let z = whole.channel_index("Z").unwrap();
    let n = whole.channel_names().len();
    for (i, ((a, b), f)) in m0
        .data()
        .iter()
        .zip(m1.data())
        .zip(whole.data())
        .enumerate()
    {
        if i % n == z {
            continue;
        }
        let (a, b, f) = (f64::from(*a), f64::from(*b), f64::from(*f));
        let bound = 2.0 * 2f64.powi(-24) * (a.abs() + b.abs() + f.abs()) + 1e-30;
        assert!((a + b - f).abs() <= bound, "value {i}: {a} + {b} vs {f}");
    }
    // Whole-pixel moves and grades keep every sample, with its mask and flags; a depth
    // transform keeps them in the same order.
    let moved = ops::translate(&m, 3, -2).unwrap();
    assert_eq!(sorted_keys(&moved), sorted_keys(&m));
    let g = ops::Grade {
        gain: [1.5, 0.5, 1.0],
        ..ops::Grade::default()
    };
    assert_eq!(
        sorted_keys(&ops::grade(&m, &g, None, &o).unwrap()),
        sorted_keys(&m)
    );
    let deeper = ops::depth_transform(&m, 2.0, 10.0).unwrap();
    let (dm, mm) = (Meta::of(&deeper), Meta::of(&m));
    for i in 0..m.total_samples() {
        assert_eq!(dm.mask(i).coverage(), mm.mask(i).coverage());
        assert_eq!(dm.flags(i).0, mm.flags(i).0);
    }
    // Keymix at a mask of 1/2 everywhere keeps the samples of both, each with its own mask
    // and flags.
    let other = with_masks(&balls, |i| some_mask(i, 2), |i| (i % 2) as u32);
    let half =
        deepcut::FlatImage::new(w, vec!["m".into()], vec![0.5; w.pixel_count().unwrap()]).unwrap();
    let mask = ops::Mask {
        image: &half,
        channel: "m",
    };
    let mixed = ops::keymix(&m, &other, mask).unwrap();
    let mut both = sorted_keys(&m);
    both.extend(sorted_keys(&other));
    both.sort();
    assert_eq!(sorted_keys(&mixed), both);
    let mut set = ops::IdSet::new();
    set.add(1..=1);
    let sel = ops::select_deep(&with_ids, "id", &set, &[], &o).unwrap();
    assert!(Meta::of(&sel).present() && !Meta::of(&sel).plain(0..sel.total_samples()));
    assert!(meta.present());
    // Flat results carry ids but not the masks or flags.
    assert_eq!(flatten(&with_ids, &o).unwrap().id_names(), ["id"]);
}

#[test]
fn operations_that_would_lose_masks_refuse_them_by_name() {
    // One pixel, a hard surface over the left half in front of a volume over the whole.
    let img = masked_pixel(&[0x0f0f_0f0f_0f0f_0f0f, 0], &[0x1, 0]);
    let full = masked_pixel(&[u64::MAX, 0], &[0, 0]);
    let on = Options::default();
    let off = Options {
        subpixel: deepcut::Subpixel::Off,
        ..on
    };
    let flat = flatten(&img, &off).unwrap();
    type Op<'a> = dyn Fn(&DeepImage, &Options) -> deepcut::Result<()> + 'a;
    let ops: [(&str, Box<Op>); 8] = [
        ("cull", Box::new(|i, o| deepcut::cull(i, 0.99, o).map(drop))),
        (
            "drop",
            Box::new(|i, o| deepcut::drop_transparent(i, 0.01, o).map(drop)),
        ),
        (
            "consolidate",
            Box::new(|i, o| deepcut::consolidate(i, 0.1, 0.01, o).map(drop)),
        ),
        (
            "compress",
            Box::new(|i, o| deepcut::compress(i, 0.01, o).map(drop)),
        ),
        (
            "resize",
            Box::new(|i, o| ops::resize(i, 2, 2, ops::Filter::Box, o).map(drop)),
        ),
        (
            "recolour",
            Box::new(|i, o| ops::recolour(i, &flat, false, o).map(drop)),
        ),
        (
            "a sub-pixel translate",
            Box::new(|i, o| ops::translate_filtered(i, 0.5, 0.0, ops::Filter::Box, o).map(drop)),
        ),
        (
            "a shadow map",
            Box::new(|i, o| deepcut::shadow::ShadowMap::from_image(i, o).map(drop)),
        ),
    ];
    for (name, op) in &ops {
        let e = op(&img, &on).expect_err(name);
        assert_eq!(e.kind(), deepcut::ErrorKind::Unsupported, "{name}: {e}");
        assert!(
            e.message().starts_with(name) && e.message().contains("deepabuf.sp1"),
            "{name}: {e}"
        );
        // Full masks lose nothing; with subpixels off every sample covers its pixel.
        op(&full, &on).unwrap_or_else(|e| panic!("{name}, full masks: {e}"));
        op(&img, &off).unwrap_or_else(|e| panic!("{name}, subpixels off: {e}"));
    }
}
