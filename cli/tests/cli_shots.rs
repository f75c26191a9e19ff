//! Shots on the command line: frame patterns and `--frames`, every frame's outputs the same
//! files as the one-frame command makes, missing and broken frames, and the exit status.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use common::{image, s, S};
use deepcut::exr::{write_deep, WriteOptions};
use deepcut::{DeepImage, Window};
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs `args` and returns the exit status, stdout and stderr; no run may panic.
fn status(args: &[String]) -> (i32, String, String) {
    let out = run(args);
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    (
        out.status.code().expect("an exit status"),
        text(&out.stdout),
        err,
    )
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// A usage error: status 2, one line naming the command, nothing on stdout.
fn usage_error(args: &[String]) -> String {
    let (code, out, err) = status(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("deepcut: "), "{err}");
    assert!(out.is_empty(), "{args:?}: {out}");
    err
}

/// A different small image for every frame and layer, some pixels with two samples.
fn frame_image(frame: i64, layer: u32) -> DeepImage {
    let w = Window::new(-1, 0, 2, 2);
    let pixels: Vec<Vec<S>> = (0..w.width() * w.height())
        .map(|i| {
            let f = frame as f32 * 0.01 + layer as f32 * 0.1;
            let z = 1.0 + i as f32 * 0.5 + f;
            let first = s(z, 0.3 + f, 0.2, 0.1 + f, 0.05);
            if i % 3 == layer as usize % 3 {
                vec![first]
            } else {
                vec![first, s(z + 0.25, 0.5, 0.3, 0.2, 0.1 + f)]
            }
        })
        .collect();
    image(w, &pixels)
}

/// Writes layer `layer` of `frame` to `path`.
fn write_frame(path: &str, frame: i64, layer: u32) {
    write_deep(path, &frame_image(frame, layer), &WriteOptions::default()).unwrap();
}

/// The names in `dir` whose name starts with `prefix`, sorted.
fn names(dir: &Path, prefix: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(prefix))
        .collect();
    v.sort();
    v
}

/// No temporary file is left in `dir` (hidden files: the shot's temporary names).
fn no_leftovers(dir: &Path) {
    let hidden = names(dir, ".");
    assert!(hidden.is_empty(), "left behind: {hidden:?}");
}

#[test]
fn bad_frame_lists_and_patterns_are_refused_with_a_message() {
    let t = Tmp::new("shot-usage");
    let a = t.file("a.#.exr");
    let out = t.file("o.#.exr");
    let shot = |frames: &str| strings(&["flatten", &a, "-o", &out, "--frames", frames]);
    for bad in [
        "", "1,", "x", "1-", "1-3x0", "1-3x", "3x2", "1-2-3", "1:3", "1-3,2", "1-4y1",
    ] {
        let err = usage_error(&shot(bad));
        assert!(err.contains("--frames"), "{bad:?}: {err}");
    }
    // More frames than any shot has: refused before anything is run.
    let err = usage_error(&shot("1-100000000"));
    assert!(err.contains("more than"), "{err}");

    // A pattern needs --frames; --frames needs patterns; outputs must be patterns.
    let err = usage_error(&strings(&["flatten", &a, "-o", &out]));
    assert!(
        err.contains("a.#.exr is a frame pattern") && err.contains("--frames"),
        "{err}"
    );
    let plain = t.file("a.exr");
    write_frame(&plain, 1, 0);
    let err = usage_error(&strings(&[
        "flatten",
        &plain,
        "-o",
        &t.file("b.exr"),
        "--frames",
        "1",
    ]));
    assert!(err.contains("needs frame patterns"), "{err}");
    let err = usage_error(&strings(&[
        "flatten",
        &a,
        "-o",
        &t.file("b.exr"),
        "--frames",
        "1-2",
    ]));
    assert!(err.contains("is not a frame pattern"), "{err}");
    let err = usage_error(&strings(&[
        "flatten", &plain, "-o", &out, "--frames", "1-2",
    ]));
    assert!(err.contains("no input is a frame pattern"), "{err}");
    // A file whose name has a wildcard is read as that file without --frames, but not
    // written: an output with a wildcard is always a pattern.
    let literal = t.file("l.#.exr");
    write_frame(&literal, 1, 0);
    let (code, _, err) = status(&strings(&["flatten", &literal, "-o", &t.file("l.exr")]));
    assert_eq!(code, 0, "{err}");
    std::fs::remove_file(t.file("l.exr")).unwrap();
    let err = usage_error(&strings(&["flatten", &plain, "-o", &literal]));
    assert!(err.contains("l.#.exr is a frame pattern"), "{err}");
    let err = usage_error(&strings(&[
        "flatten",
        &plain,
        "-o",
        &t.file("b.exr"),
        "--skip-missing",
    ]));
    assert!(err.contains("--frames"), "{err}");
    let err = usage_error(&strings(&[
        "flatten",
        &a,
        "-o",
        &out,
        "--frames",
        "1",
        "--frame-jobs",
        "0",
    ]));
    assert!(err.contains("--frame-jobs"), "{err}");
    // What the one-frame command refuses, the shot refuses as a whole.
    write_frame(&t.file("a.0001.exr"), 1, 0);
    let err = usage_error(&strings(&["merge", &a, "-o", &out, "--frames", "1"]));
    assert!(err.contains("at least two input files"), "{err}");
    std::fs::remove_file(t.file("a.0001.exr")).unwrap();
    let err = usage_error(&strings(&["info", &a, "--frames", "1"]));
    assert!(err.contains("--frames does not apply"), "{err}");

    // An output that is an input, in another spelling of the same file, or another frame's.
    let err = usage_error(&strings(&[
        "flatten",
        &a,
        "-o",
        &t.file("a.%04d.exr"),
        "--frames",
        "1-3",
    ]));
    assert!(err.contains("is also an input"), "{err}");
    let dotted = format!("{}/./a.@@@@.exr", t.0.display());
    let err = usage_error(&strings(&["flatten", &a, "-o", &dotted, "--frames", "7"]));
    assert!(err.contains("is also an input"), "{err}");
    let fixed = t.file("c.0002.exr");
    let c = t.file("c.#.exr");
    let err = usage_error(&strings(&[
        "merge", &a, &fixed, "-o", &c, "--frames", "1-2",
    ]));
    assert!(
        err.contains("c.0002.exr (frame 2) is also an input"),
        "{err}"
    );
    // Two outputs naming one file.
    let b = t.file("b.#.exr");
    let err = usage_error(&strings(&[
        "merge",
        &a,
        &b,
        "-o",
        &out,
        "--flat",
        &t.file("o.%04d.exr"),
        "--frames",
        "1-2",
    ]));
    assert!(err.contains("written twice"), "{err}");
    // Nothing was written by any of these.
    assert_eq!(names(&t.0, "o."), Vec::<String>::new());
    no_leftovers(&t.0);
}

#[test]
fn a_shot_writes_what_the_one_frame_command_writes() {
    let t = Tmp::new("shot-equal");
    let frames: [i64; 5] = [1, 2, 3, 4, 5];
    for f in frames {
        // Two naming styles: four digits, and three.
        write_frame(&t.file(&format!("a.{f:04}.exr")), f, 0);
        write_frame(&t.file(&format!("b_{f:03}.exr")), f, 1);
    }
    let args = strings(&[
        "merge",
        &t.file("a.#.exr"),
        &t.file("b_@@@.exr"),
        "-o",
        &t.file("m.%04d.exr"),
        "--flat",
        &t.file("mf.#.exr"),
        "--frames",
        "1-5",
    ]);
    let (code, out, err) = status(&args);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 6, "one line per frame and the summary: {out}");
    for f in frames {
        let line = lines
            .iter()
            .find(|l| l.starts_with(&format!("frame {f}: ")))
            .unwrap_or_else(|| panic!("no line for frame {f}: {out}"));
        // The frame's own files, not temporary names, and the time taken.
        assert!(line.contains(&format!("m.{f:04}.exr")), "{line}");
        assert!(line.contains(&format!("mf.{f:04}.exr")), "{line}");
        assert!(line.contains(" s"), "{line}");
        assert!(!line.contains("partial"), "{line}");
    }
    assert!(lines[5].starts_with("shot: 5 frames, 5 done"), "{out}");

    let shot_flatten = strings(&[
        "flatten",
        &t.file("b_@@@.exr"),
        "-o",
        &t.file("bf.#.exr"),
        "--frames",
        "1-5x2",
        "--frame-jobs",
        "3",
    ]);
    let (code, _, err) = status(&shot_flatten);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        names(&t.0, "bf."),
        ["bf.0001.exr", "bf.0003.exr", "bf.0005.exr"],
        "every second frame of 1-5"
    );

    // Each frame alone, under other names: the same bytes.
    for f in frames {
        let one = strings(&[
            "merge",
            &t.file(&format!("a.{f:04}.exr")),
            &t.file(&format!("b_{f:03}.exr")),
            "-o",
            &t.file(&format!("single-m.{f}.exr")),
            "--flat",
            &t.file(&format!("single-mf.{f}.exr")),
        ]);
        let (code, _, err) = status(&one);
        assert_eq!(code, 0, "{err}");
        for (shot, single) in [
            (format!("m.{f:04}.exr"), format!("single-m.{f}.exr")),
            (format!("mf.{f:04}.exr"), format!("single-mf.{f}.exr")),
        ] {
            let a = std::fs::read(t.file(&shot)).unwrap();
            let b = std::fs::read(t.file(&single)).unwrap();
            assert!(a == b, "frame {f}: {shot} differs from {single}");
        }
        if f % 2 == 1 {
            let one = strings(&[
                "flatten",
                &t.file(&format!("b_{f:03}.exr")),
                "-o",
                &t.file(&format!("single-bf.{f}.exr")),
            ]);
            assert_eq!(status(&one).0, 0);
            let a = std::fs::read(t.file(&format!("bf.{f:04}.exr"))).unwrap();
            let b = std::fs::read(t.file(&format!("single-bf.{f}.exr"))).unwrap();
            assert!(a == b, "frame {f}: flattened frames differ");
        }
    }
    // Different frames made different images (the comparison above is not of one file).
    let first = std::fs::read(t.file("m.0001.exr")).unwrap();
    assert!(first != std::fs::read(t.file("m.0002.exr")).unwrap());
    no_leftovers(&t.0);
}

#[test]
fn negative_frames_and_lists() {
    let t = Tmp::new("shot-negative");
    for f in [-2i64, -1, 0, 7] {
        write_frame(&t.file(&format!("n.{f:04}.exr")), f, 0);
    }
    let args = strings(&[
        "tidy",
        &t.file("n.#.exr"),
        "-o",
        &t.file("t.%d.exr"),
        "--frames",
        "-2-0,7",
        "-q",
    ]);
    let (code, out, err) = status(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty(), "--quiet: {out}");
    assert_eq!(
        names(&t.0, "t."),
        ["t.-1.exr", "t.-2.exr", "t.0.exr", "t.7.exr"]
    );
}

#[test]
fn a_missing_frame_fails_unless_skipped() {
    let t = Tmp::new("shot-missing");
    for f in [1i64, 2, 4] {
        write_frame(&t.file(&format!("in.{f:04}.exr")), f, 0);
    }
    let args = strings(&[
        "flatten",
        &t.file("in.#.exr"),
        "-o",
        &t.file("out.#.exr"),
        "--frames",
        "1-4",
    ]);
    let (code, out, err) = status(&args);
    assert_eq!(code, 11, "one failed frame: status 10 + 1; {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("frame 3") && err.contains("in.0003.exr") && err.contains("missing"),
        "{err}"
    );
    assert!(
        out.contains("4 frames, 3 done, 1 failed (frames 3)"),
        "{out}"
    );
    assert_eq!(
        names(&t.0, "out."),
        ["out.0001.exr", "out.0002.exr", "out.0004.exr"]
    );

    let (code, out, err) = status(&[&args[..], &strings(&["--skip-missing"])].concat());
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("frame 3: skipped") && out.contains("in.0003.exr"),
        "{out}"
    );
    assert!(out.contains("3 done, 1 skipped (frames 3)"), "{out}");

    // Once the frame is there, --skip-existing runs it alone.
    write_frame(&t.file("in.0003.exr"), 3, 0);
    let (code, out, err) = status(&[&args[..], &strings(&["--skip-existing"])].concat());
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("4 frames, 1 done, 3 skipped (frames 1, 2, 4)"),
        "{out}"
    );
    assert_eq!(names(&t.0, "out.").len(), 4);
    no_leftovers(&t.0);
}

#[test]
fn a_broken_frame_fails_alone_and_leaves_nothing_under_its_name() {
    let t = Tmp::new("shot-broken");
    for f in 1..=4i64 {
        write_frame(&t.file(&format!("a.{f:04}.exr")), f, 0);
        write_frame(&t.file(&format!("b.{f:04}.exr")), f, 1);
    }
    // Frame 2's first input cut short: a header and part of its data.
    let whole = std::fs::read(t.file("a.0002.exr")).unwrap();
    std::fs::write(t.file("a.0002.exr"), &whole[..whole.len() * 2 / 3]).unwrap();
    // Frame 3's flat output cannot be written (its folder is missing); its deep output, which
    // is written first or at once, must not be left under its name either.
    for f in [1, 2, 4] {
        std::fs::create_dir(t.0.join(format!("flat{f:04}"))).unwrap();
    }
    let args = strings(&[
        "merge",
        &t.file("a.#.exr"),
        &t.file("b.#.exr"),
        "-o",
        &t.file("m.#.exr"),
        "--flat",
        &t.file("flat#/f.#.exr"),
        "--frames",
        "1-4",
        "--frame-jobs",
        "2",
    ]);
    let (code, out, err) = status(&args);
    assert_eq!(code, 12, "two failed frames: status 10 + 2; {err}");
    let frame2 = err.lines().find(|l| l.contains("frame 2:")).expect(&err);
    assert!(frame2.contains("a.0002.exr"), "{frame2}");
    let frame3 = err.lines().find(|l| l.contains("frame 3:")).expect(&err);
    assert!(frame3.contains("flat0003"), "{frame3}");
    assert!(!err.contains("partial"), "final names in messages: {err}");
    assert!(out.contains("2 done, 2 failed (frames 2, 3)"), "{out}");
    assert_eq!(names(&t.0, "m."), ["m.0001.exr", "m.0004.exr"]);
    for f in [1, 4] {
        assert!(t.0.join(format!("flat{f:04}/f.{f:04}.exr")).is_file());
    }
    assert!(names(&t.0.join("flat0002"), "").is_empty());
    no_leftovers(&t.0);
}

/// The same pattern and frames name the same files in oiiotool (when installed) and deepcut.
#[test]
fn patterns_name_the_files_oiiotool_names() {
    if Command::new("oiiotool").arg("--version").output().is_err() {
        println!("skipped: oiiotool not found");
        return;
    }
    for (pattern, frames, list) in [
        ("#", "1-3", &[1i64, 2, 3][..]),
        ("##", "9-10", &[9, 10]),
        ("@@@", "8-11", &[8, 9, 10, 11]),
        ("@", "9-10", &[9, 10]),
        ("%04d", "1,5,7-8", &[1, 5, 7, 8]),
        ("#", "-2-0", &[-2, -1, 0]),
        ("#", "1-9x4", &[1, 5, 9]),
        ("#", "1-5y2", &[2, 4]),
    ] {
        let t = Tmp::new("shot-oiiotool");
        let theirs = t.0.join("theirs");
        let ours = t.0.join("ours");
        std::fs::create_dir_all(&theirs).unwrap();
        std::fs::create_dir_all(&ours).unwrap();
        let made = Command::new("oiiotool")
            .args(["--frames", frames, "--create", "1x1", "3", "-o"])
            .arg(theirs.join(format!("x.{pattern}.exr")))
            .output()
            .unwrap();
        assert!(made.status.success(), "{}", text(&made.stderr));
        for &f in list {
            write_frame(&t.file(&format!("in.{f}.exr")), f, 0);
        }
        let out = format!("{}/x.{pattern}.exr", ours.display());
        let args = strings(&[
            "flatten",
            &t.file("in.%d.exr"),
            "-o",
            &out,
            "--frames",
            frames,
        ]);
        let (code, _, err) = status(&args);
        assert_eq!(code, 0, "{pattern} {frames}: {err}");
        assert_eq!(
            names(&ours, "x."),
            names(&theirs, "x."),
            "{pattern} {frames}"
        );
        assert_eq!(names(&ours, "x.").len(), list.len(), "{pattern} {frames}");
    }
}

/// Every command that reads and writes files runs on a shot, each frame's outputs the bytes
/// the one-frame command writes.
#[test]
fn every_file_command_runs_on_a_shot() {
    let t = Tmp::new("shot-commands");
    for f in [1i64, 2] {
        write_frame(&t.file(&format!("a.{f:04}.exr")), f, 0);
        write_frame(&t.file(&format!("b.{f:04}.exr")), f, 1);
    }
    // Each command with its options, inputs and outputs: `{}` is the frame's part of a name.
    let commands: [(&str, &[&str]); 7] = [
        ("flatten", &["a{}", "-o", "flat{}", "--float"]),
        (
            "transform",
            &[
                "a{}",
                "-o",
                "moved{}",
                "--translate",
                "2,1",
                "--depth-scale",
                "0.5",
            ],
        ),
        (
            "cutout",
            &["a{}", "--by", "b{}", "-o", "cut{}", "--deep", "cutdeep{}"],
        ),
        ("tidy", &["b{}", "-o", "tidy{}", "--compression", "rle"]),
        ("compress", &["a{}", "-o", "small{}", "--tolerance", "0.01"]),
        (
            "reduce",
            &["a{}", "-o", "lean{}", "--cull", "1", "--drop", "0.01"],
        ),
        ("shadow", &["a{}", "b{}", "-o", "light{}"]),
    ];
    for (cmd, args) in commands {
        let with = |part: &str| -> Vec<String> {
            let mut v = vec![cmd.to_string()];
            v.extend(args.iter().map(|a| match a.strip_suffix("{}") {
                Some(stem) => t.file(&format!("{stem}.{part}.exr")),
                None => a.to_string(),
            }));
            v
        };
        let mut shot = with("#");
        shot.extend(strings(&["--frames", "1-2"]));
        let (code, out, err) = status(&shot);
        assert_eq!(code, 0, "{cmd}: {err}");
        assert!(out.contains("shot: 2 frames, 2 done"), "{cmd}: {out}");
        // The outputs: a name after an option other than --by.
        let outputs: Vec<(usize, &str)> = (1..args.len())
            .filter(|&i| args[i - 1].starts_with('-') && args[i - 1] != "--by")
            .filter_map(|i| args[i].strip_suffix("{}").map(|stem| (i, stem)))
            .collect();
        assert!(!outputs.is_empty(), "{cmd}");
        for f in [1, 2] {
            // The one-frame command on the frame's inputs, writing under other names.
            let mut single = with(&format!("{f:04}"));
            for &(i, stem) in &outputs {
                single[i + 1] = t.file(&format!("single-{stem}.{f}.exr"));
            }
            let (code, _, err) = status(&single);
            assert_eq!(code, 0, "{cmd} frame {f}: {err}");
            for &(_, stem) in &outputs {
                let shot_file = std::fs::read(t.file(&format!("{stem}.{f:04}.exr"))).unwrap();
                let single_file = std::fs::read(t.file(&format!("single-{stem}.{f}.exr"))).unwrap();
                assert!(shot_file == single_file, "{cmd} frame {f}: {stem} differs");
            }
        }
    }
    no_leftovers(&t.0);
}

/// Layer `layer` of `frame` with an `id` channel (pixel i has id i % 3), for select.
fn write_frame_with_ids(path: &str, frame: i64, layer: u32) {
    let img = frame_image(frame, layer);
    let ids: Vec<u32> = (0..img.window().width() * img.window().height())
        .flat_map(|p| {
            let n = img.offsets()[p + 1] - img.offsets()[p];
            std::iter::repeat_n((p % 3) as u32, n)
        })
        .collect();
    let counts: Vec<u32> = img
        .offsets()
        .windows(2)
        .map(|w| (w[1] - w[0]) as u32)
        .collect();
    let mut channels: Vec<deepcut::Channel> = img.channels().to_vec();
    channels.push(deepcut::Channel::uint("id", ids));
    let with_ids = DeepImage::new(img.window(), &counts, channels).unwrap();
    write_deep(path, &with_ids, &WriteOptions::default()).unwrap();
}

/// The options of `cmd` whose value is a file (`--flat <FLAT.exr>`, `-o <OUT.exr>`), from its
/// help, so that a new one the walk below does not cover fails it.
fn path_options(cmd: &str) -> Vec<String> {
    let (_, help, _) = status(&strings(&[cmd, "--help"]));
    let mut found: Vec<String> = help
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let (flag, value) = l.split_once(' ')?;
            let flag = flag.trim_end_matches(',');
            let file = [".exr>", ".exr[", ".ply>"]
                .iter()
                .any(|e| value.contains(e));
            (flag.starts_with('-') && value.trim_start().starts_with('<') && file)
                .then(|| flag.to_string())
        })
        .collect();
    found.sort();
    found.dedup();
    found
}

/// Every option that names a file, of every command that runs on shots, takes a frame
/// pattern: each frame reads and writes its own files (a pattern read as a literal name
/// would be missing), and an output that is also an input, through any of these options, is
/// refused before any frame runs.
#[test]
fn every_path_option_of_every_command_takes_frame_patterns() {
    let t = Tmp::new("shot-path-options");
    for f in [1i64, 2] {
        write_frame_with_ids(&t.file(&format!("a.{f:04}.exr")), f, 0);
        write_frame_with_ids(&t.file(&format!("b.{f:04}.exr")), f, 1);
        let flat = t.file(&format!("g.{f:04}.exr"));
        let (code, _, err) = status(&strings(&[
            "flatten",
            &t.file(&format!("b.{f:04}.exr")),
            "-o",
            &flat,
            "-q",
        ]));
        assert_eq!(code, 0, "{err}");
    }
    // Each command with every option that names a file: `{}` a frame's part of a name.
    let commands: &[(&str, &[&str])] = &[
        ("flatten", &["a{}", "-o", "flat{}"]),
        ("merge", &["a{}", "b{}", "-o", "m{}", "--flat", "mf{}"]),
        (
            "cutout",
            &["a{}", "--by", "b{}", "-o", "c{}", "--deep", "cd{}"],
        ),
        ("tidy", &["a{}", "-o", "t{}"]),
        ("shadow", &["a{}", "b{}", "-o", "sh{}"]),
        ("compress", &["a{}", "-o", "co{}", "--tolerance", "0.01"]),
        ("reduce", &["a{}", "-o", "re{}", "--cull", "1"]),
        (
            "slice",
            &["a{}", "-o", "sl{}", "--flat", "slf{}", "--far", "2"],
        ),
        (
            "resize",
            &["a{}", "-o", "rs{}", "--scale", "2", "--model", "linear"],
        ),
        ("crop", &["a{}", "-o", "cr{}", "--window", "0,0,1,1"]),
        ("recolour", &["a{}", "--from", "g{}", "-o", "rc{}"]),
        (
            "select",
            &[
                "a{}", "--id", "1", "--by", "b{}", "-o", "se{}", "--deep", "sd{}",
            ],
        ),
        ("deepen", &["g{}", "-o", "dp{}", "--thickness", "0.5"]),
        (
            "transform",
            &[
                "a{}",
                "-o",
                "tf{}",
                "--translate",
                "1,-1",
                "--depth-scale",
                "2",
            ],
        ),
        (
            "grade",
            &["a{}", "-o", "gr{}", "--mask", "g{}", "--gain", "2"],
        ),
        ("keymix", &["a{}", "b{}", "--mask", "g{}", "-o", "km{}"]),
        (
            "points",
            &[
                "a{}",
                "-o",
                "pt.ply{}",
                "--world-to-camera",
                "1,0,0,0,0,-1,0,0,0,0,1,0,0,0,0,1",
                "--world-to-ndc",
                "0.25,0,0,0,0,0.25,0,0,0,0,1,0,0,0,0,1",
            ],
        ),
    ];
    // A name's stem and extension: `pt.ply{}` is a PLY file, the others EXR.
    let name = |stem: &str, part: &str| match stem.strip_suffix(".ply") {
        Some(base) => t.file(&format!("{base}.{part}.ply")),
        None => t.file(&format!("{stem}.{part}.exr")),
    };
    for (cmd, args) in commands {
        let given: Vec<String> = {
            let mut v: Vec<String> = args
                .windows(2)
                .filter(|w| w[0].starts_with('-') && w[1].ends_with("{}"))
                .map(|w| w[0].to_string())
                .collect();
            v.sort();
            v.dedup();
            v
        };
        assert_eq!(
            given,
            path_options(cmd),
            "{cmd}: the walk misses a file option"
        );
        let with = |part: &str| -> Vec<String> {
            let mut v = vec![cmd.to_string()];
            v.extend(args.iter().map(|a| match a.strip_suffix("{}") {
                Some(stem) => name(stem, part),
                None => a.to_string(),
            }));
            v
        };
        let mut shot = with("#");
        shot.extend(strings(&["--frames", "1-2", "-q"]));
        let (code, _, err) = status(&shot);
        assert_eq!(code, 0, "{cmd}: {err}");
        for (i, a) in args.iter().enumerate() {
            let Some(stem) = a.strip_suffix("{}") else {
                continue;
            };
            let output = i > 0
                && args[i - 1].starts_with('-')
                && !["--by", "--from", "--mask"].contains(&args[i - 1]);
            if output {
                for f in [1, 2] {
                    let file = name(stem, &format!("{f:04}"));
                    assert!(Path::new(&file).is_file(), "{cmd}: {file} not written");
                }
            }
        }
        // An input option naming what an output option writes: refused before any frame.
        let mut clash = with("#");
        let o = clash.iter().position(|a| a == "-o").unwrap();
        if *cmd == "points" {
            // An EXR name for a PLY output fails the name's check first: the other way round.
            clash[1] = clash[o + 1].clone();
        } else {
            clash[o + 1] = clash[1].clone();
        }
        clash.extend(strings(&["--frames", "1-2"]));
        let err = usage_error(&clash);
        assert!(err.contains("is also an input"), "{cmd}: {err}");
    }
    // recolour --from and cutout --by through the same file as an output.
    let err = usage_error(&strings(&[
        "recolour",
        &t.file("a.#.exr"),
        "--from",
        &t.file("x.#.exr"),
        "-o",
        &t.file("x.%04d.exr"),
        "--frames",
        "1-2",
    ]));
    assert!(err.contains("is also an input"), "{err}");
    no_leftovers(&t.0);
}

/// A shot whose output folder is missing for every frame says so once, before any frame.
#[test]
fn a_missing_output_folder_is_reported_once_before_any_frame() {
    let t = Tmp::new("shot-no-folder");
    for f in [1i64, 2, 3] {
        write_frame(&t.file(&format!("a.{f:04}.exr")), f, 0);
    }
    let args = strings(&[
        "flatten",
        &t.file("a.#.exr"),
        "-o",
        &t.file("gone/f.#.exr"),
        "--frames",
        "1-3",
    ]);
    let (code, out, err) = status(&args);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("the folder") && err.contains("gone") && err.contains("no frame was run"),
        "{err}"
    );
    assert!(out.is_empty(), "{out}");
}

/// A missing input named with `####` (oiiotool's sixteen digits) gets a hint.
#[test]
fn a_missing_input_named_with_four_hashes_gets_a_hint() {
    let t = Tmp::new("shot-hashes");
    write_frame(&t.file("a.0001.exr"), 1, 0);
    let args = strings(&[
        "flatten",
        &t.file("a.####.exr"),
        "-o",
        &t.file("f.#.exr"),
        "--frames",
        "1",
    ]);
    let (code, _, err) = status(&args);
    assert_eq!(code, 11, "{err}");
    assert!(err.contains("a.0000000000000001.exr is missing"), "{err}");
    assert!(
        err.contains("#### is sixteen") && err.contains("%04d"),
        "{err}"
    );
    // With one #, the same frame is found.
    let args = strings(&[
        "flatten",
        &t.file("a.#.exr"),
        "-o",
        &t.file("f.#.exr"),
        "--frames",
        "1",
    ]);
    assert_eq!(status(&args).0, 0);
}
