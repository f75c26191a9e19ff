//! Where a file command's time goes, and how far each stage is from its floor. For each job
//! (the LowRes merge to deep and flat files, the flatten of Balls, the flatten of a sparse
//! full-resolution frame): the whole process (the `deepcut` command, spawned, median of runs,
//! beside a bare start of the same binary), each stage in process (the library's counters of
//! [`deepcut::profile`]: CPU time summed over threads) and, in the same run on the same bytes,
//! its floor: reading the input files and writing the outputs' bytes (page cache, no flush),
//! libdeflate inflating the inputs' zlib streams and deflating the outputs' raw blocks at the
//! level deepcut uses, copying the raw bytes (memory bandwidth, for unpacking and packing),
//! each divided by the threads. oiiotool's whole processes on the same jobs join the table
//! for every `--oiiotool PATH` given (its version asked of it); the bare start, the command
//! and the oiiotools run in turn, so that their ratios hold on a machine whose speed drifts.
//!
//!     cargo bench -p deepcut-cli --bench stages -- [--runs N] [--threads N] [--out FILE.md]
//!         [--oiiotool PATH ...]
//!
//! Needs the shared data (`DEEPCUT_DATA`, default ../shared/data).

use deepcut::files::{self, FileOptions, Outputs};
use deepcut::profile::{self, Stage};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// The deflate level deepcut writes at (src/exr/zlib.rs).
const LEVEL: i32 = 1;

struct Args {
    runs: usize,
    threads: usize,
    out: Option<PathBuf>,
    oiiotools: Vec<String>,
}

fn args() -> Args {
    let mut a = Args {
        runs: 11,
        threads: 2,
        out: None,
        oiiotools: Vec::new(),
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut it = argv.iter();
    while let Some(k) = it.next() {
        let mut value = || it.next().cloned().unwrap_or_default();
        match k.as_str() {
            "--runs" => a.runs = value().parse().unwrap_or(a.runs),
            "--threads" => a.threads = value().parse().unwrap_or(a.threads),
            "--out" => a.out = Some(value().into()),
            "--oiiotool" => a.oiiotools.push(value()),
            _ => {} // cargo's own (--bench)
        }
    }
    a
}

fn data() -> Option<PathBuf> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    dir.join("openexr-images/v2/LowResLeftView/Balls.exr")
        .is_file()
        .then_some(dir)
}

/// The median wall times of `runs` runs of each of `cmds` (after one untimed run of each),
/// the commands run in turn, each round starting one further along: a machine whose speed
/// drifts during the measurement slows every command alike, and their ratios hold.
fn median_runs(cmds: &[Vec<String>], runs: usize) -> Vec<Duration> {
    let once = |cmd: &[String]| {
        let t = Instant::now();
        let out = Command::new(&cmd[0])
            .args(&cmd[1..])
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "{cmd:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        t.elapsed()
    };
    for cmd in cmds {
        once(cmd);
    }
    let mut times = vec![Vec::with_capacity(runs); cmds.len()];
    for round in 0..runs {
        for k in 0..cmds.len() {
            let c = (round + k) % cmds.len();
            times[c].push(once(&cmds[c]));
        }
    }
    times
        .into_iter()
        .map(|mut t| {
            t.sort();
            t[runs / 2]
        })
        .collect()
}

/// The best of `runs` timings of `f`.
fn best(runs: usize, mut f: impl FnMut()) -> Duration {
    (0..runs.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

/// The zlib streams of a scanline file's chunks (deep: count table and samples; flat: one
/// blob), with their inflated sizes; stored (uncompressed) blobs are skipped.
fn zlib_blobs(path: &Path) -> Vec<(Vec<u8>, usize)> {
    let b = std::fs::read(path).unwrap();
    let deep = b[5] & 0x08 != 0;
    // Header attributes: name, type, size, value; until an empty name.
    let mut i = 8;
    let mut window = [0i32; 4];
    let mut lines_per_chunk = 1;
    while b[i] != 0 {
        let name_end = i + b[i..].iter().position(|&c| c == 0).unwrap();
        let name = std::str::from_utf8(&b[i..name_end]).unwrap().to_string();
        let type_end = name_end + 1 + b[name_end + 1..].iter().position(|&c| c == 0).unwrap();
        let size = i32::from_le_bytes(b[type_end + 1..type_end + 5].try_into().unwrap()) as usize;
        let value = &b[type_end + 5..type_end + 5 + size];
        if name == "dataWindow" {
            for (k, w) in window.iter_mut().enumerate() {
                *w = i32::from_le_bytes(value[4 * k..4 * k + 4].try_into().unwrap());
            }
        }
        if name == "compression" {
            lines_per_chunk = match value[0] {
                3 => 16, // ZIP
                _ => 1,
            };
        }
        i = type_end + 5 + size;
    }
    i += 1;
    let height = (window[3] - window[1] + 1) as usize;
    let chunks = height.div_ceil(lines_per_chunk);
    let mut out = Vec::new();
    let mut inflater = libdeflater::Decompressor::new();
    let mut take = |blob: &[u8], raw: usize| {
        if blob.len() < raw {
            let mut buf = vec![0u8; raw];
            inflater.zlib_decompress(blob, &mut buf).unwrap();
            out.push((blob.to_vec(), raw));
        }
    };
    for c in 0..chunks {
        let at = u64::from_le_bytes(b[i + 8 * c..i + 8 * c + 8].try_into().unwrap()) as usize;
        let u =
            |k: usize| u64::from_le_bytes(b[at + 4 + 8 * k..at + 12 + 8 * k].try_into().unwrap());
        if deep {
            let (table, data, raw) = (u(0) as usize, u(1) as usize, u(2) as usize);
            let width = (window[2] - window[0] + 1) as usize;
            take(&b[at + 28..at + 28 + table], width * 4);
            take(&b[at + 28 + table..at + 28 + table + data], raw);
        } else {
            let size = i32::from_le_bytes(b[at + 4..at + 8].try_into().unwrap()) as usize;
            let rows = lines_per_chunk.min(height - c * lines_per_chunk);
            let raw = rows * flat_row_bytes(&b);
            take(&b[at + 8..at + 8 + size], raw);
        }
    }
    out
}

/// Bytes of one row of a flat file (its channels' sizes times the width), from its header.
fn flat_row_bytes(b: &[u8]) -> usize {
    let text = |s: &[u8]| std::str::from_utf8(s).unwrap().to_string();
    let mut i = 8;
    let (mut width, mut per_pixel) = (0, 0);
    while b[i] != 0 {
        let name_end = i + b[i..].iter().position(|&c| c == 0).unwrap();
        let type_end = name_end + 1 + b[name_end + 1..].iter().position(|&c| c == 0).unwrap();
        let size = i32::from_le_bytes(b[type_end + 1..type_end + 5].try_into().unwrap()) as usize;
        let value = &b[type_end + 5..type_end + 5 + size];
        match text(&b[i..name_end]).as_str() {
            "dataWindow" => {
                let x0 = i32::from_le_bytes(value[0..4].try_into().unwrap());
                let x1 = i32::from_le_bytes(value[8..12].try_into().unwrap());
                width = (x1 - x0 + 1) as usize;
            }
            "channels" => {
                let mut k = 0;
                while value[k] != 0 {
                    k += value[k..].iter().position(|&c| c == 0).unwrap() + 1;
                    let t = i32::from_le_bytes(value[k..k + 4].try_into().unwrap());
                    per_pixel += if t == 1 { 2 } else { 4 };
                    k += 16;
                }
            }
            _ => {}
        }
        i = type_end + 5 + size;
    }
    width * per_pixel
}

/// One job: its command line (inputs, outputs) and the same as a library call.
struct Job {
    name: &'static str,
    /// oiiotool's arguments between the inputs and the outputs, and before each output.
    oiio: (&'static [&'static str], [&'static str; 2]),
    inputs: Vec<PathBuf>,
    outputs: Vec<PathBuf>,
    command: Vec<String>,
    call: Box<dyn Fn(&FileOptions) -> files::Timings>,
    /// The flat output is composited as it is encoded, on the encoding workers, with no deep
    /// output beside it (the merge's deep result is made as it is written, beside the flat
    /// output's encoding).
    composed: bool,
}

struct Row {
    stage: String,
    ours: Duration,
    floor: Option<Duration>,
    note: String,
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

fn main() {
    let a = args();
    let Some(d) = data() else {
        println!("stages: shared data not found (set DEEPCUT_DATA): skipped");
        return;
    };
    let tmp = std::env::temp_dir().join(format!("deepcut-stages-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let low = d.join("openexr-images/v2/LowResLeftView");
    let lowres: Vec<PathBuf> = ["Balls.exr", "Leaves.exr", "Trunks.exr"]
        .iter()
        .map(|f| low.join(f))
        .collect();
    // The sparse full-resolution frame: Trunks in the middle of a 1920×1080 window.
    let sparse = tmp.join("sparse_trunks.exr");
    let frame = deepcut::Window::new(-448, -252, 1471, 827);
    files::crop(
        &lowres[2],
        frame,
        &sparse,
        &FileOptions::default(),
        &mut files::quiet(),
    )
    .unwrap();
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let threads = a.threads.to_string();
    let (deep, flat) = (tmp.join("merged.exr"), tmp.join("merged_flat.exr"));
    let mut jobs = vec![
        Job {
            name: "merge of the LowRes set, deep and flat outputs",
            composed: false,
            oiio: (&["--deepmerge", "--deepmerge"], ["-o", "--flatten -o"]),
            inputs: lowres.clone(),
            outputs: vec![deep.clone(), flat.clone()],
            command: [BIN, "merge"]
                .iter()
                .map(|x| x.to_string())
                .chain(lowres.iter().map(|p| s(p)))
                .chain(["-o".into(), s(&deep), "--flat".into(), s(&flat)])
                .collect(),
            call: {
                let (i, d2, f2) = (lowres.clone(), deep.clone(), flat.clone());
                Box::new(move |fo| {
                    let o = Outputs::deep(&d2).with_flat(&f2);
                    files::merge(&i, &o, fo, &mut files::quiet())
                        .unwrap()
                        .timings
                })
            },
        },
        Job {
            name: "flatten of Balls",
            composed: true,
            oiio: (&[], ["--flatten -o", ""]),
            inputs: vec![lowres[0].clone()],
            outputs: vec![tmp.join("balls_flat.exr")],
            command: vec![
                BIN.into(),
                "flatten".into(),
                s(&lowres[0]),
                "-o".into(),
                s(&tmp.join("balls_flat.exr")),
            ],
            call: {
                let (i, o) = (lowres[0].clone(), tmp.join("balls_flat.exr"));
                Box::new(move |fo| {
                    files::flatten(&i, &o, fo, &mut files::quiet())
                        .unwrap()
                        .timings
                })
            },
        },
        Job {
            name: "flatten of a sparse 1920×1080 frame (Trunks in its middle)",
            composed: true,
            oiio: (&[], ["--flatten -o", ""]),
            inputs: vec![sparse.clone()],
            outputs: vec![tmp.join("sparse_flat.exr")],
            command: vec![
                BIN.into(),
                "flatten".into(),
                s(&sparse),
                "-o".into(),
                s(&tmp.join("sparse_flat.exr")),
            ],
            call: {
                let (i, o) = (sparse.clone(), tmp.join("sparse_flat.exr"));
                Box::new(move |fo| {
                    files::flatten(&i, &o, fo, &mut files::quiet())
                        .unwrap()
                        .timings
                })
            },
        },
    ];
    for j in &mut jobs {
        j.command
            .extend(["--threads".into(), threads.clone(), "-q".into()]);
    }
    let mut md = String::new();
    md += &format!(
        "# Stages of the file commands against their floors\n\n{} threads, {} whole-process runs \
         each (median; a bare process start, deepcut's start, the command and each oiiotool in turn), in-process stages from `deepcut::profile` (CPU time summed over threads; \
         best of 3 runs), floors on the same bytes in the same run. Revision: {}.\n",
        a.threads,
        a.runs,
        option_env!("DEEPCUT_REVISION").unwrap_or("this build")
    );
    // A bare process start (coreutils' `true`) is the floor of deepcut's own start.
    let bare: Vec<String> = vec!["true".into()];
    let version: Vec<String> = vec![BIN.into(), "--version".into()];
    let fo = FileOptions {
        options: deepcut::Options {
            threads: a.threads,
            ..deepcut::Options::default()
        },
        ..FileOptions::default()
    };
    for job in &jobs {
        // The bare start, deepcut's start, the command and every oiiotool, in alternation.
        let mut cmds = vec![bare.clone(), version.clone(), job.command.clone()];
        cmds.extend(a.oiiotools.iter().map(|t| oiiotool_line(t, job, a.threads)));
        let medians = median_runs(&cmds, a.runs);
        let (bare_start, start, whole) = (medians[0], medians[1], medians[2]);
        // In process: the best of 3 calls, with the counters of that call.
        let mut counted = profile::Profile::default();
        let mut wall = Duration::MAX;
        let mut stages = files::Timings::default();
        for _ in 0..3 {
            let before = profile::snapshot();
            let t = Instant::now();
            let timings = (job.call)(&fo);
            let el = t.elapsed();
            if el < wall {
                (wall, stages) = (el, timings);
                counted = profile::snapshot().since(&before);
            }
        }
        // Floors on the same bytes.
        let input_bytes: Vec<Vec<u8>> = job
            .inputs
            .iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect();
        let read_floor = best(3, || {
            for p in &job.inputs {
                std::hint::black_box(std::fs::read(p).unwrap());
            }
        });
        let out_bytes: Vec<Vec<u8>> = job
            .outputs
            .iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect();
        let scratch = tmp.join("floor_write.bin");
        let write_floor = best(3, || {
            for b in &out_bytes {
                std::fs::write(&scratch, b).unwrap();
            }
        });
        let in_blobs: Vec<(Vec<u8>, usize)> =
            job.inputs.iter().flat_map(|p| zlib_blobs(p)).collect();
        let out_blobs: Vec<(Vec<u8>, usize)> =
            job.outputs.iter().flat_map(|p| zlib_blobs(p)).collect();
        let mut inflater = libdeflater::Decompressor::new();
        let mut buf = vec![0u8; 1 << 24];
        let inflate_one = best(3, || {
            for (z, raw) in &in_blobs {
                inflater.zlib_decompress(z, &mut buf[..*raw]).unwrap();
            }
        });
        let raws: Vec<Vec<u8>> = out_blobs
            .iter()
            .map(|(z, raw)| {
                let mut r = vec![0u8; *raw];
                inflater.zlib_decompress(z, &mut r).unwrap();
                r
            })
            .collect();
        let mut deflater =
            libdeflater::Compressor::new(libdeflater::CompressionLvl::new(LEVEL).unwrap());
        let mut zbuf = vec![0u8; 1 << 24];
        let deflate_one = best(3, || {
            for r in &raws {
                let bound = deflater.zlib_compress_bound(r.len());
                deflater.zlib_compress(r, &mut zbuf[..bound]).unwrap();
            }
        });
        let raw_in: usize = in_blobs.iter().map(|b| b.1).sum();
        let raw_out: usize = raws.iter().map(|r| r.len()).sum();
        let mut copy = vec![0u8; raw_in.max(raw_out)];
        let copy_in = best(3, || {
            let src = &buf[..raw_in.min(buf.len())];
            copy[..src.len()].copy_from_slice(src);
            std::hint::black_box(&copy);
        });
        let src_out: Vec<u8> = raws.concat();
        let copy_out = best(3, || {
            copy[..src_out.len()].copy_from_slice(&src_out);
            std::hint::black_box(&copy);
        });
        let th = a.threads.max(1) as u32;
        // CPU stages: deepcut's time summed over threads, shown per thread as the floor is.
        let per = |d: Duration| d / th;
        // The operation's wall time (the call's own, and a deep result's made where it is
        // written), and what the encoding workers composited, summed over them.
        let op_wall = stages.composite;
        let composite = op_wall + per(counted.time(Stage::Composite).saturating_sub(op_wall));
        let rows = vec![
            Row {
                stage: "start-up".into(),
                ours: start,
                floor: Some(bare_start),
                note: "`deepcut --version`; floor: a bare process start (`true`)".into(),
            },
            Row {
                stage: "the rest".into(),
                ours: whole.saturating_sub(start + wall),
                floor: None,
                note: "the whole process less its start and the call in process: first \
                       touches of fresh memory, the end of the process"
                    .into(),
            },
            Row {
                stage: "read".into(),
                ours: counted.time(Stage::Read),
                floor: Some(read_floor),
                note: format!(
                    "{} input bytes; floor: reading the files",
                    input_bytes.iter().map(Vec::len).sum::<usize>()
                ),
            },
            Row {
                stage: "inflate".into(),
                ours: per(counted.time(Stage::Inflate)),
                floor: Some(inflate_one / th),
                note: format!("{raw_in} bytes inflated; floor: libdeflate ÷ {th} threads"),
            },
            Row {
                stage: "unpack".into(),
                ours: per(counted.time(Stage::Unpack)),
                floor: Some(copy_in / th),
                note: "floor: copying the inflated bytes".into(),
            },
            Row {
                stage: "composite".into(),
                ours: composite,
                floor: None,
                note: match job.composed {
                    true => {
                        "the operation, composited as the output is encoded: its time \
                             summed over threads ÷ threads; no floor"
                    }
                    false => {
                        "the operation: the deep result's wall time (its own threads, beside \
                             the flat output's encoding) and the flat output composited as it \
                             is encoded (summed over threads ÷ threads); no floor"
                    }
                }
                .into(),
            },
            Row {
                stage: "pack".into(),
                ours: per(counted.time(Stage::Pack)),
                floor: Some(copy_out / th),
                note: "floor: copying the raw output bytes".into(),
            },
            Row {
                stage: "deflate".into(),
                ours: per(counted.time(Stage::Deflate)),
                floor: Some(deflate_one / th),
                note: format!(
                    "{raw_out} raw bytes; floor: libdeflate level {LEVEL} ÷ {th} threads"
                ),
            },
            Row {
                stage: "write".into(),
                ours: counted.time(Stage::Write),
                floor: Some(write_floor),
                note: format!(
                    "{} output bytes; floor: writing them over the last run's files (no fsync)",
                    out_bytes.iter().map(Vec::len).sum::<usize>()
                ),
            },
        ];
        let floors: Duration = rows.iter().filter_map(|r| r.floor).sum::<Duration>() + composite;
        md += &format!("\n## {}\n\n", job.name);
        md += &format!(
            "Whole process: **{} ms** (median of {}); in process {} ms (wall: reading {} ms, \
             the operation {} ms, writing {} ms); sum of the floors (the operation counted at its \
             own time) {} ms: **{:.2}×** the floors. CPU stages are deepcut's time summed over \
             threads ÷ {} threads, beside the floor ÷ threads.\n\n",
            ms(whole),
            a.runs,
            ms(wall),
            ms(stages.read),
            ms(stages.composite),
            ms(stages.write),
            ms(floors),
            whole.as_secs_f64() / floors.as_secs_f64(),
            th
        );
        md += "| stage | deepcut ms | floor ms | ratio | what |\n|---|---:|---:|---:|---|\n";
        for r in &rows {
            let (f, ratio) = match r.floor {
                Some(f) if !f.is_zero() => (
                    ms(f),
                    format!("{:.2}", r.ours.as_secs_f64() / f.as_secs_f64()),
                ),
                Some(f) => (ms(f), "—".into()),
                None => ("—".into(), "—".into()),
            };
            md += &format!(
                "| {} | {} | {} | {} | {} |\n",
                r.stage,
                ms(r.ours),
                f,
                ratio,
                r.note
            );
        }
        for (tool, &theirs) in a.oiiotools.iter().zip(&medians[3..]) {
            let version = Command::new(tool).arg("--version").output().map_or_else(
                |_| "?".into(),
                |o| String::from_utf8_lossy(&o.stdout).trim().to_string(),
            );
            md += &format!(
                "\noiiotool {version} ({tool}): {} ms whole process; deepcut **{:.1}×** faster\n",
                ms(theirs),
                theirs.as_secs_f64() / whole.as_secs_f64()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    println!("{md}");
    if let Some(out) = a.out {
        std::fs::write(&out, &md).unwrap();
    }
}

/// oiiotool's command line for `job`.
fn oiiotool_line(tool: &str, job: &Job, threads: usize) -> Vec<String> {
    let mut line = vec![tool.to_string(), "--threads".into(), threads.to_string()];
    line.extend(job.inputs.iter().map(|p| p.to_string_lossy().into_owned()));
    line.extend(job.oiio.0.iter().map(|w| w.to_string()));
    for (before, out) in job.oiio.1.iter().zip(&job.outputs) {
        line.extend(before.split_whitespace().map(String::from));
        line.push(
            out.with_extension("oiio.exr")
                .to_string_lossy()
                .into_owned(),
        );
    }
    line
}
