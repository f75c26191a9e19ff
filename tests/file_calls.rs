//! The file calls (`deepcut::files`) as a caller sees them: the same bytes in blocks of any
//! size as in one, each part of a multipart input to the part of the same name, the monitor's
//! events in order with rows counted to the total, and a stop (at any event) that fails with
//! `Cancelled`, leaves no file and keeps an existing output as it was; output samples counted
//! only where a deep output is written.

mod common;

use common::tmp::Tmp;
use common::{image, s, S};
use deepcut::exr::{
    read_deep_part, read_part_headers, write_deep, Carried, ChannelInfo, DeepPartSpec, DeepWriter,
    PartSelector, WriteOptions,
};
use deepcut::files::{self, Event, FileOptions, Flow, Outputs};
use deepcut::{DeepImage, ErrorKind, Model, Window};

/// A 7 × 23 image whose pixels hold 0 to 3 point samples (some coincident), from `seed`.
fn scene(seed: u64) -> DeepImage {
    let w = Window::new(-2, 3, 4, 25);
    let mut pixels: Vec<Vec<S>> = Vec::new();
    for p in 0..w.width() * w.height() {
        let n = (p as u64 * 7 + seed) % 4;
        let px = (0..n)
            .map(|k| {
                let z = 1.0 + ((p as u64 * 13 + k * 5 + seed) % 9) as f32;
                let a = 0.1 + 0.2 * k as f32;
                s(z, a, 0.5 * a, 0.25 * a, 0.125 * a)
            })
            .collect();
        pixels.push(px);
    }
    image(w, &pixels)
}

/// Writes `img` to `dir/name` and returns the path.
fn file(dir: &Tmp, name: &str, img: &DeepImage) -> String {
    let path = dir.file(name);
    write_deep(&path, img, &WriteOptions::default()).unwrap();
    path
}

/// Everything a monitor saw: progress as (stage, done, total), and the other events' texts.
#[derive(Default)]
struct Seen {
    progress: Vec<(String, u64, u64)>,
    said: Vec<String>,
}

fn watch(seen: &mut Seen) -> impl FnMut(&Event<'_>) -> Flow + '_ {
    move |e| {
        match e {
            Event::Progress(p) => seen.progress.push((p.stage.into(), p.done, p.total)),
            Event::Warning(t) | Event::Note(t) => seen.said.push(t.to_string()),
        }
        Flow::Continue
    }
}

fn bytes(path: &str) -> Vec<u8> {
    std::fs::read(path).unwrap()
}

/// No file of `dir` but those named.
fn only(dir: &Tmp, names: &[&str]) {
    let mut found: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let mut want: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(found, want, "files left in the folder");
}

#[test]
fn blocks_of_any_size_give_the_bytes_of_one_block() {
    let tmp = Tmp::new("calls-blocks");
    let (a, b) = (
        file(&tmp, "a.exr", &scene(1)),
        file(&tmp, "b.exr", &scene(2)),
    );
    let whole = FileOptions {
        block_rows: Some(0),
        ..FileOptions::default()
    };
    let (deep0, flat0) = (tmp.file("d0.exr"), tmp.file("f0.exr"));
    let outputs = Outputs::deep(&deep0).with_flat(&flat0);
    files::merge(&[&a, &b], &outputs, &whole, &mut files::quiet()).unwrap();
    for rows in [1, 2, 5, 22, 23, 100] {
        let fo = FileOptions {
            block_rows: Some(rows),
            ..FileOptions::default()
        };
        let (deep, flat) = (tmp.file("d.exr"), tmp.file("f.exr"));
        let mut seen = Seen::default();
        let outputs = Outputs::deep(&deep).with_flat(&flat);
        let done = files::merge(&[&a, &b], &outputs, &fo, &mut watch(&mut seen)).unwrap();
        assert!(bytes(&deep) == bytes(&deep0), "{rows} rows a block: deep");
        assert!(bytes(&flat) == bytes(&flat0), "{rows} rows a block: flat");
        // One progress event per block, rows counted up to the window's 23, then the last
        // with every row done.
        let blocks = 23usize.div_ceil(rows);
        assert_eq!(seen.progress.len(), blocks + 1, "{rows}");
        let last = seen.progress.last().unwrap();
        assert_eq!((last.1, last.2), (23, 23));
        assert!(last.0.ends_with("finishing the outputs"), "{}", last.0);
        for (k, (stage, done_rows, total)) in seen.progress[..blocks].iter().enumerate() {
            assert_eq!(*total, 23);
            assert_eq!(*done_rows, (k * rows) as u64);
            if blocks > 1 {
                assert!(
                    stage.contains(&format!("(block {} of {blocks})", k + 1)),
                    "{stage}"
                );
            }
        }
        assert_eq!(done.parts, 1);
        let read = |p: &str| read_deep_part(p, PartSelector::FirstDeep).unwrap();
        assert_eq!(done.output_samples, read(&deep).total_samples());
        assert_eq!(
            done.input_samples,
            vec![scene(1).total_samples(), scene(2).total_samples()]
        );
    }
}

#[test]
fn output_samples_count_the_deep_output_only() {
    // A call whose operation makes a deep result counts its samples only where a deep output
    // is written; the flat output is the same bytes either way.
    let tmp = Tmp::new("calls-samples");
    let a = file(&tmp, "a.exr", &scene(3));
    let fo = FileOptions::default();
    let (deep, flat, alone) = (tmp.file("d.exr"), tmp.file("f.exr"), tmp.file("g.exr"));
    let both = Outputs::deep(&deep).with_flat(&flat);
    let with_deep = files::slice(&a, 2.0, 6.0, &both, &fo, &mut files::quiet()).unwrap();
    let written = read_deep_part(&deep, PartSelector::FirstDeep)
        .unwrap()
        .total_samples();
    assert!(written > 0);
    assert_eq!(with_deep.output_samples, written);
    let flat_only = Outputs::flat(&alone);
    let without = files::slice(&a, 2.0, 6.0, &flat_only, &fo, &mut files::quiet()).unwrap();
    assert_eq!(without.output_samples, 0);
    assert!(bytes(&alone) == bytes(&flat));
}

#[test]
fn a_stop_at_any_event_writes_nothing_and_keeps_what_was_there() {
    let tmp = Tmp::new("calls-stop");
    let (a, b) = (
        file(&tmp, "a.exr", &scene(3)),
        file(&tmp, "b.exr", &scene(4)),
    );
    let (deep, flat) = (tmp.file("deep.exr"), tmp.file("flat.exr"));
    std::fs::write(&deep, b"an older deep output").unwrap();
    let fo = FileOptions {
        block_rows: Some(4),
        ..FileOptions::default()
    };
    for stop_at in 0..7 {
        let mut events = 0;
        let outputs = Outputs::deep(&deep).with_flat(&flat);
        let r = files::merge(&[&a, &b], &outputs, &fo, &mut |_| {
            events += 1;
            match events > stop_at {
                true => Flow::Stop,
                false => Flow::Continue,
            }
        });
        let e = r.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Cancelled, "{e}");
        assert_eq!(bytes(&deep), b"an older deep output");
        only(&tmp, &["a.exr", "b.exr", "deep.exr"]);
    }
    // Untouched by the stops, the same call completes.
    let outputs = Outputs::deep(&deep).with_flat(&flat);
    files::merge(&[&a, &b], &outputs, &fo, &mut files::quiet()).unwrap();
    assert!(read_deep_part(&deep, PartSelector::FirstDeep).is_ok());
}

#[test]
fn warnings_and_notes_reach_the_monitor() {
    let tmp = Tmp::new("calls-notes");
    let linear = scene(5).with_volume_model(Some(Model::Linear));
    let options = WriteOptions {
        volume_model: Some(Model::Linear),
        ..WriteOptions::default()
    };
    let lin = tmp.file("lin.exr");
    write_deep(&lin, &linear, &options).unwrap();
    let exp = file(&tmp, "exp.exr", &scene(6));
    let out = tmp.file("out.exr");
    // Inputs of different models: a note.
    let mut seen = Seen::default();
    let fo = FileOptions::default();
    files::merge(
        &[&lin, &exp],
        &Outputs::deep(&out),
        &fo,
        &mut watch(&mut seen),
    )
    .unwrap();
    assert_eq!(seen.said.len(), 1, "{:?}", seen.said);
    assert!(seen.said[0].contains("record different volume models"));
    // A model given that one input does not record: a warning naming it.
    let mut seen = Seen::default();
    let fo = FileOptions {
        model: Some(Model::Exponential),
        ..FileOptions::default()
    };
    files::flatten(&lin, tmp.file("f.exr"), &fo, &mut watch(&mut seen)).unwrap();
    assert_eq!(seen.said.len(), 1, "{:?}", seen.said);
    assert!(seen.said[0].starts_with(&format!("{lin} records the linear volume model")));
}

#[test]
fn each_part_of_a_multipart_input_goes_to_its_part() {
    let tmp = Tmp::new("calls-parts");
    let (left, right) = (scene(7), scene(8));
    let stereo = tmp.file("stereo.exr");
    let spec = |name: &str, img: &DeepImage| DeepPartSpec {
        window: img.window(),
        channels: img
            .channels()
            .iter()
            .map(|c| ChannelInfo {
                name: c.name.clone(),
                sample_type: c.sample_type,
            })
            .collect(),
        options: WriteOptions {
            carried: Carried {
                name: Some(name.into()),
                ..Carried::default()
            },
            ..WriteOptions::default()
        },
    };
    let specs = [spec("left", &left), spec("right", &right)];
    let mut w = DeepWriter::create_multipart(&stereo, &specs).unwrap();
    w.write_part_rows(0, &left).unwrap();
    w.write_part_rows(1, &right).unwrap();
    w.finish().unwrap().commit().unwrap();
    let (one, tidy) = (file(&tmp, "one.exr", &left), tmp.file("tidy.exr"));
    let fo = FileOptions::default();
    let mut seen = Seen::default();
    let done = files::tidy(&stereo, &tidy, &fo, &mut watch(&mut seen)).unwrap();
    assert_eq!(done.parts, 2);
    assert!(seen.progress.iter().any(|p| p.0 == "tidying (right)"));
    let names: Vec<_> = read_part_headers(&tidy)
        .unwrap()
        .into_iter()
        .map(|h| h.name)
        .collect();
    assert_eq!(names, [Some("left".into()), Some("right".into())]);
    // Each part as the part alone gives it.
    let o = deepcut::Options::default();
    for (name, img) in [("left", &left), ("right", &right)] {
        let got = read_deep_part(&tidy, PartSelector::Name(name.into()))
            .unwrap()
            .to_image()
            .unwrap();
        let want = deepcut::tidy(img, &o).unwrap();
        assert_eq!(got.offsets(), want.offsets(), "{name}");
        // The file keeps its channels in name order; each holds the same values.
        assert_eq!(got.channels().len(), want.channels().len(), "{name}");
        for c in want.channels() {
            assert!(got.channel(&c.name) == Some(c), "{name}: {}", c.name);
        }
    }
    // A second input with one deep part goes with every part of the first.
    let merged = tmp.file("merged.exr");
    let done = files::merge(
        &[&stereo, &one],
        &Outputs::deep(&merged),
        &fo,
        &mut files::quiet(),
    );
    assert_eq!(done.unwrap().parts, 2);
    // One part chosen: a single-part output.
    let fo = FileOptions {
        part: PartSelector::Name("right".into()),
        ..FileOptions::default()
    };
    files::tidy(&stereo, &tidy, &fo, &mut files::quiet()).unwrap();
    assert_eq!(read_part_headers(&tidy).unwrap().len(), 1);
}

#[test]
fn bad_calls_are_refused_before_any_file_is_made() {
    let tmp = Tmp::new("calls-bad");
    let a = file(&tmp, "a.exr", &scene(9));
    let q = &mut files::quiet();
    let fo = FileOptions::default();
    let none: [&str; 0] = [];
    let kind = |r: deepcut::Result<files::Summary>| r.unwrap_err().kind();
    assert_eq!(
        kind(files::merge(
            &none,
            &Outputs::deep(tmp.file("m.exr")),
            &fo,
            q
        )),
        ErrorKind::InvalidArgument
    );
    assert_eq!(
        kind(files::merge(&[&a], &Outputs::default(), &fo, q)),
        ErrorKind::InvalidArgument
    );
    assert_eq!(
        kind(files::cutout(
            &a,
            &none,
            &Outputs::flat(tmp.file("c.exr")),
            &fo,
            q
        )),
        ErrorKind::InvalidArgument
    );
    let missing = files::flatten(tmp.file("nothing.exr"), tmp.file("f.exr"), &fo, q);
    let e = missing.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.message().starts_with(&tmp.file("nothing.exr")), "{e}");
    only(&tmp, &["a.exr"]);
}

/// True when the raw header bytes of `path` name the `deepImageState` attribute.
fn names_state(path: &str) -> bool {
    let b = bytes(path);
    b.windows(15).any(|w| w == b"deepImageState\0")
}

#[test]
fn deep_outputs_record_no_state_unless_asked() {
    // OpenEXR 3.5's Python module refuses any file with a deepImageState; OpenImageIO never
    // writes one. The file calls write none by default, and the measured one when asked.
    let tmp = Tmp::new("calls-state");
    // The first input carries a comment and a claim of its order under another name, as
    // OpenImageIO writes the state it read (`openexr:deepImageState`): the comment is carried,
    // the claim is not.
    let a = tmp.file("a.exr");
    let attribute = |name: &str, type_name: &str, value: &[u8]| deepcut::exr::Attribute {
        name: name.into(),
        type_name: type_name.into(),
        value: value.to_vec(),
    };
    let carried = Carried {
        attributes: vec![
            attribute("comments", "string", b"kept"),
            attribute("openexr:deepImageState", "deepImageState", &[3]),
        ],
        ..Carried::default()
    };
    let with = WriteOptions {
        carried,
        ..WriteOptions::default()
    };
    write_deep(&a, &scene(1), &with).unwrap();
    let b = file(&tmp, "b.exr", &scene(2));
    let (deep, flat) = (tmp.file("d.exr"), tmp.file("f.exr"));
    let (tidied, shadow, resized) = (tmp.file("t.exr"), tmp.file("s.exr"), tmp.file("r.exr"));
    let run = |fo: &FileOptions| {
        let outputs = Outputs::deep(&deep).with_flat(&flat);
        files::merge(&[&a, &b], &outputs, fo, &mut files::quiet()).unwrap();
        files::tidy(&a, &tidied, fo, &mut files::quiet()).unwrap();
        files::shadow(&[&a, &b], None, &shadow, fo, &mut files::quiet()).unwrap();
        let to = files::ResizeTo::Size(3, 11);
        let filter = deepcut::ops::Filter::Triangle;
        files::resize(&a, to, filter, None, &resized, fo, &mut files::quiet()).unwrap();
    };
    run(&FileOptions::default());
    for p in [&deep, &flat, &tidied, &shadow, &resized] {
        assert!(!names_state(p), "{p} has a deepImageState");
    }
    let states = |p: &str| -> Vec<_> {
        read_part_headers(p)
            .unwrap()
            .into_iter()
            .map(|h| h.deep_image_state)
            .collect()
    };
    assert_eq!(states(&deep), vec![None]);
    let names: Vec<String> = read_part_headers(&deep).unwrap()[0]
        .attributes
        .iter()
        .map(|a| a.name.clone())
        .collect();
    assert_eq!(names, vec!["comments".to_string()]);
    let fo = FileOptions {
        record_state: true,
        ..FileOptions::default()
    };
    run(&fo);
    use deepcut::exr::DeepImageState::Tidy;
    for p in [&deep, &tidied, &resized] {
        assert_eq!(states(p), vec![Some(Tidy)], "{p}");
    }
    assert!(states(&shadow)[0].is_some());
    assert!(!names_state(&flat));
}
