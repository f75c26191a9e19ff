//! Shots: a file command over a range of frames. File names carry frame wildcards as oiiotool
//! reads and writes them (`#` four digits, `@` one digit each, `%04d` / `%d`), `--frames`
//! lists the frames (`1-240`, `1-240x2`, `1,5,9-12`, negative numbers too). Frames run a few at
//! a time on the one thread pool; each writes its outputs under temporary names in their
//! folders and renames them when all are complete, so a final name only ever holds a whole
//! file. One line per frame, a summary, and the exit status counts the failed frames.

use crate::args::Failure;
use crate::groups::Shot;
use crate::output::{self, outln};
use crate::paths::{Named, Role};
use crate::progress;
use clap::parser::ValueSource;
use clap::{ArgAction, ArgMatches};
use std::collections::HashSet;
use std::ffi::OsString;
use std::io::IsTerminal;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The most frames one command takes (a typo such as `1-10000000` is refused, not run).
const MAX_FRAMES: usize = 1_000_000;

/// Frames at once are bounded so that this many times their input bytes on disk fit in
/// memory: decoding, the result and the flattened image together.
const BYTES_PER_INPUT_BYTE: u64 = 16;

/// What one frame of a command that streams its files in default blocks holds at
/// most, whatever its size: a block's inputs (the default block budget, HALF values widened
/// to f32), its results and their encoded chunks.
const STREAMED_FRAME_BYTES: u64 = 8 * deepcut::exr::DEFAULT_BLOCK_BYTES;

/// The exit status of a shot whose frames did not all succeed is this plus the number that
/// failed, at most [`MAX_STATUS`] (shells give 126 and above other meanings).
pub const FAILED_BASE: u8 = 10;
pub const MAX_STATUS: u8 = 125;

#[derive(Clone, Debug, PartialEq)]
enum Piece {
    Text(String),
    /// The frame number, zero-padded to this many characters (sign included, as printf).
    Frame(usize),
}

/// A file name with frame wildcards.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern(Vec<Piece>);

impl Pattern {
    /// `text` as a pattern, or `None` when it holds no wildcard: each `#` is four digits and
    /// each `@` one (oiiotool's reading: `####` is sixteen digits), `%0Nd` is N digits and
    /// `%d` the number unpadded.
    pub fn parse(text: &str) -> Option<Pattern> {
        let mut pieces = Vec::new();
        let mut literal = String::new();
        let frame = |pieces: &mut Vec<Piece>, literal: &mut String, width| {
            if !literal.is_empty() {
                pieces.push(Piece::Text(std::mem::take(literal)));
            }
            pieces.push(Piece::Frame(width));
        };
        let chars: Vec<char> = text.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if c == '#' || c == '@' {
                let run = chars[i..].iter().take_while(|&&d| d == c).count();
                frame(
                    &mut pieces,
                    &mut literal,
                    if c == '#' { 4 * run } else { run },
                );
                i += run;
                continue;
            }
            if c == '%' {
                if let Some((width, len)) = printf_width(&chars[i + 1..]) {
                    frame(&mut pieces, &mut literal, width);
                    i += 1 + len;
                    continue;
                }
            }
            literal.push(c);
            i += 1;
        }
        if !literal.is_empty() {
            pieces.push(Piece::Text(literal));
        }
        pieces
            .iter()
            .any(|p| matches!(p, Piece::Frame(_)))
            .then_some(Pattern(pieces))
    }

    /// The file name of `frame`.
    pub fn at(&self, frame: i64) -> String {
        self.0
            .iter()
            .map(|p| match p {
                Piece::Text(t) => t.clone(),
                Piece::Frame(width) => format!("{frame:0width$}"),
            })
            .collect()
    }
}

/// After a `%`: `d` (width 0) or `0Nd` with N of one or two digits; the width and the length.
fn printf_width(rest: &[char]) -> Option<(usize, usize)> {
    if rest.first() == Some(&'d') {
        return Some((0, 1));
    }
    if rest.first() != Some(&'0') {
        return None;
    }
    let digits: String = rest[1..]
        .iter()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    if digits.is_empty() || digits.len() > 2 || rest.get(1 + digits.len()) != Some(&'d') {
        return None;
    }
    Some((digits.parse().ok()?, digits.len() + 2))
}

/// The frames of a `--frames` list, in order: items separated by commas, each a frame `N`,
/// a range `A-B` (both ends included; descending when A > B), every S-th frame of a range
/// `A-BxS`, or the frames `A-BxS` leaves out, `A-ByS`. Frames may be negative (`-10--1`).
/// A frame listed twice is refused: its outputs would be written twice at once.
pub fn parse_frames(text: &str) -> Result<Vec<i64>, String> {
    let mut frames = Vec::new();
    let mut seen = HashSet::new();
    for item in text.split(',') {
        let item = item.trim();
        let bad = |why: &str| format!("--frames {text:?}: {why} in {item:?}");
        if item.is_empty() {
            return Err(format!("--frames {text:?}: an empty item"));
        }
        let (range, step) = match item.find(['x', 'y']) {
            Some(at) => {
                let step: u64 = item[at + 1..]
                    .parse()
                    .ok()
                    .filter(|&s| s > 0)
                    .ok_or_else(|| bad("a step that is not a whole number above 0"))?;
                (&item[..at], Some((item.as_bytes()[at] == b'x', step)))
            }
            None => (item, None),
        };
        let (first, rest) = leading_number(range).ok_or_else(|| bad("no frame number"))?;
        let last = match rest {
            "" => None,
            r => {
                let r = r
                    .strip_prefix('-')
                    .ok_or_else(|| bad("not a frame or range"))?;
                match leading_number(r) {
                    Some((last, "")) => Some(last),
                    _ => return Err(bad("not a frame or range")),
                }
            }
        };
        let last = match (last, step) {
            (Some(l), _) => l,
            (None, None) => first,
            (None, Some(_)) => return Err(bad("a step without a range")),
        };
        let (every, keep) = step.map_or((1, true), |(x, s)| (s, x));
        let span = first.abs_diff(last);
        let kept = if keep {
            span / every + 1
        } else {
            span - span / every
        };
        if kept == 0 {
            return Err(bad("no frame selected"));
        }
        if kept > (MAX_FRAMES - frames.len()) as u64 {
            return Err(format!("--frames {text:?}: more than {MAX_FRAMES} frames"));
        }
        let direction = if last >= first { 1 } else { -1 };
        // Every S-th step for `x`; for `y`, every step but those (at most about twice as many
        // steps as frames kept).
        let stride = if keep { every } else { 1 };
        for k in (0..=span).step_by(usize::try_from(stride).unwrap_or(usize::MAX)) {
            if !keep && k % every == 0 {
                continue;
            }
            let frame = first + direction * k as i64;
            if !seen.insert(frame) {
                return Err(format!("--frames {text:?}: frame {frame} is listed twice"));
            }
            frames.push(frame);
        }
    }
    Ok(frames)
}

/// A frame number (an optional `-`, then digits) at the start of `text`, and what follows.
fn leading_number(text: &str) -> Option<(i64, &str)> {
    let sign = usize::from(text.starts_with('-'));
    let digits = text[sign..].bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    let n = text[..sign + digits].parse().ok()?;
    Some((n, &text[sign + digits..]))
}

/// A command line to run on a shot: the command's name, its definition and what was given,
/// the files it names and its shot options.
pub struct ShotLine<'a> {
    pub name: &'a str,
    pub def: &'a clap::Command,
    pub matches: &'a ArgMatches,
    pub files: &'a [Named],
    pub shot: &'a Shot,
    /// The command reads and writes by blocks (a frame's memory is bounded).
    pub streamed: bool,
    /// `--quiet`, `--force`.
    pub quiet: bool,
    pub force: bool,
}

/// Whether this command line is a shot: a shot option, an output name with a wildcard, or
/// an input name with one that is not an existing file (without `--frames`, an error).
pub fn applies(shot: &Shot, files: &[Named]) -> bool {
    shot.given()
        || files.iter().any(|f| {
            Pattern::parse(&f.name).is_some()
                && (f.role.is_output() || !Path::new(&f.name).is_file())
        })
}

/// The name of `f` at `frame`: the pattern's, or `f` itself.
fn name_at(f: &str, frame: i64) -> String {
    Pattern::parse(f).map_or_else(|| f.to_string(), |pat| pat.at(frame))
}

/// The files of the command line at `frame`.
fn files_at(files: &[Named], frame: i64) -> Vec<Named> {
    files
        .iter()
        .map(|f| Named {
            name: name_at(&f.name, frame),
            ..f.clone()
        })
        .collect()
}

fn inputs(files: &[Named]) -> impl Iterator<Item = &String> {
    files
        .iter()
        .filter(|f| f.role == Role::Input)
        .map(|f| &f.name)
}

fn outputs(files: &[Named]) -> impl Iterator<Item = &String> {
    files.iter().filter(|f| f.role.is_output()).map(|f| &f.name)
}

/// The command line of one frame, as arguments: every option given spelled out again, each
/// value that names a file replaced by the frame's name (whatever the option: the files are
/// known by their types, see `paths`), the options of the shot left out.
pub fn frame_argv(line: &ShotLine, frame: i64) -> Vec<OsString> {
    let (def, m) = (line.def, line.matches);
    let shot_ids = ["frames", "frame_jobs", "skip_missing", "skip_existing"];
    let mut argv: Vec<OsString> = vec![line.name.into()];
    let mut positional: Vec<OsString> = Vec::new();
    for arg in def.get_arguments() {
        let id = arg.get_id().as_str();
        if shot_ids.contains(&id) || m.value_source(id) != Some(ValueSource::CommandLine) {
            continue;
        }
        let files = crate::paths::names_files(m, id);
        let spelling = match (arg.get_long(), arg.get_short()) {
            (Some(l), _) => format!("--{l}"),
            (None, Some(c)) => format!("-{c}"),
            (None, None) => String::new(),
        };
        if !arg.get_action().takes_values() {
            let times = match arg.get_action() {
                ArgAction::Count => usize::from(m.get_count(id)),
                _ => 1,
            };
            argv.extend(std::iter::repeat_n(OsString::from(&spelling), times));
            continue;
        }
        let Some(raw) = m.get_raw(id) else { continue };
        for v in raw {
            let v = match (files, v.to_str()) {
                (true, Some(name)) => OsString::from(name_at(name, frame)),
                _ => v.to_os_string(),
            };
            if arg.is_positional() {
                positional.push(v);
            } else {
                argv.push(spelling.clone().into());
                argv.push(v);
            }
        }
    }
    if !positional.is_empty() {
        argv.push("--".into());
        argv.extend(positional);
    }
    argv
}

/// A path to compare with others: absolute, `.` and `..` resolved, through the real folder
/// when it exists (so links and different spellings of one file are seen as one).
fn identity(path: &str) -> PathBuf {
    let p = Path::new(path);
    let absolute = std::env::current_dir()
        .map(|d| d.join(p))
        .unwrap_or_else(|_| p.to_path_buf());
    if let Ok(real) = absolute.canonicalize() {
        return real;
    }
    let mut clean = PathBuf::new();
    for c in absolute.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                clean.pop();
            }
            other => clean.push(other),
        }
    }
    match (clean.parent(), clean.file_name()) {
        (Some(dir), Some(name)) => dir
            .canonicalize()
            .map(|d| d.join(name))
            .unwrap_or_else(|_| clean.clone()),
        _ => clean,
    }
}

/// What happened to one frame.
enum Outcome {
    Done(String),
    Skipped(String),
    Failed(String),
    /// The command line is wrong for every frame (the commands find that before any file
    /// is read): the shot stops as a usage error.
    Usage(String),
}

/// The hint for a missing input whose pattern has `##`: in oiiotool's reading (deepcut's),
/// each `#` is four digits.
fn hash_hint(pattern: &str) -> &'static str {
    if pattern.contains("##") {
        " (as in oiiotool, each # is four digits: #### is sixteen; for four digits write #, \
         @@@@ or %04d)"
    } else {
        ""
    }
}

/// Runs one frame: refuses or skips it when an input is missing, skips it with
/// `--skip-existing` when its outputs are all there, else runs its command line, whose
/// outputs appear together once every one is complete (the library's file operations stage
/// them all).
fn one_frame(line: &ShotLine, frame: i64) -> Outcome {
    let files = files_at(line.files, frame);
    let missing = line
        .files
        .iter()
        .zip(&files)
        .find(|(_, f)| f.role == Role::Input && !Path::new(&f.name).exists());
    if let Some((pattern, f)) = missing {
        let what = format!("input {} is missing{}", f.name, hash_hint(&pattern.name));
        return if line.shot.skip_missing {
            Outcome::Skipped(what)
        } else {
            Outcome::Failed(what)
        };
    }
    if line.shot.skip_existing && outputs(&files).all(|f| Path::new(f).is_file()) {
        return Outcome::Skipped("its outputs exist (--skip-existing)".into());
    }
    let argv = frame_argv(line, frame);
    let run = || {
        let cmd = crate::parse_frame(&argv)?;
        crate::paths::check_writable(&files, line.force)?;
        cmd.run()
    };
    let (result, printed) =
        output::capture(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)));
    match result {
        Ok(Ok(())) => {
            let report: Vec<&str> = printed.lines().filter(|l| !l.is_empty()).collect();
            Outcome::Done(report.join("; "))
        }
        Ok(Err(Failure::Usage(m))) => Outcome::Usage(m),
        Ok(Err(Failure::Run(m))) => Outcome::Failed(m),
        Err(_) => Outcome::Failed("an internal error (a panic, reported above)".to_string()),
    }
}

/// The memory frames at once may use: the memory available (Linux' MemAvailable), but no
/// more than the library's memory limit.
fn memory_budget() -> u64 {
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib * 1024)
    });
    let limit = deepcut::memory_limit();
    available.map_or(limit, |a| a.min(limit))
}

/// Frames at once by default: one per core, fewer when the largest frame's inputs (their
/// bytes on disk times [`BYTES_PER_INPUT_BYTE`], at most [`STREAMED_FRAME_BYTES`] for a
/// command that streams its files) would not fit that many times in [`memory_budget`]; at
/// least one.
fn default_jobs(line: &ShotLine, frames: &[i64]) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let largest = frames
        .iter()
        .map(|&f| {
            inputs(&files_at(line.files, f))
                .filter_map(|i| std::fs::metadata(i).ok())
                .map(|m| m.len())
                .sum::<u64>()
        })
        .max()
        .unwrap_or(0);
    let mut need = largest.saturating_mul(BYTES_PER_INPUT_BYTE).max(1);
    if line.streamed {
        need = need.min(STREAMED_FRAME_BYTES);
    }
    let fit = usize::try_from(memory_budget() / need).unwrap_or(usize::MAX);
    fit.clamp(1, cores.min(frames.len()).max(1))
}

/// Checks a shot's command line: patterns and `--frames` together, every output a pattern,
/// no two outputs one file, no output one of the inputs, every output's folder there.
fn check(line: &ShotLine) -> Result<Vec<i64>, Failure> {
    let cmd = line.name;
    let usage = |m: String| crate::args::usage(cmd, m);
    let files = line.files;
    let any_pattern = files.iter().find(|f| Pattern::parse(&f.name).is_some());
    let Some(spec) = &line.shot.frames else {
        let m = match any_pattern {
            Some(f) => format!(
                "{} is a frame pattern: give the frames with --frames, e.g. --frames 1-240",
                f.name
            ),
            None => {
                "--skip-missing, --skip-existing and --frame-jobs need frame patterns and --frames"
                    .into()
            }
        };
        return Err(usage(m));
    };
    if any_pattern.is_none() {
        return Err(usage(format!(
            "--frames {spec} needs frame patterns in the file names (shot.#.exr, shot.%04d.exr)"
        )));
    }
    if let Some(fixed) = outputs(files).find(|f| Pattern::parse(f).is_none()) {
        return Err(usage(format!(
            "output {fixed} is not a frame pattern: every frame would write it"
        )));
    }
    if !inputs(files).any(|f| Pattern::parse(f).is_some()) {
        return Err(usage(
            "no input is a frame pattern: every frame would make the same image".into(),
        ));
    }
    crate::paths::check_formats(cmd, files)?;
    let frames = parse_frames(spec).map_err(usage)?;
    let mut inputs_seen = HashSet::new();
    for &f in &frames {
        for i in inputs(&files_at(files, f)) {
            inputs_seen.insert(identity(i));
        }
    }
    let mut outputs_seen = HashSet::new();
    for &f in &frames {
        for o in outputs(&files_at(files, f)) {
            let id = identity(o);
            if inputs_seen.contains(&id) {
                return Err(usage(format!(
                    "output {o} (frame {f}) is also an input: outputs must be new files"
                )));
            }
            if !outputs_seen.insert(id) {
                return Err(usage(format!(
                    "output {o} (frame {f}) would be written twice: the output patterns collide"
                )));
            }
        }
    }
    // An output folder that is the same for every frame and missing would fail every frame
    // the same way: said once, before any. (A folder named by frame fails its frame alone.)
    for o in outputs(files) {
        let (dir, name) = match Path::new(o).parent() {
            Some(d) if !d.as_os_str().is_empty() => (d.to_path_buf(), d.display().to_string()),
            _ => (PathBuf::from("."), ".".to_string()),
        };
        if Pattern::parse(&name).is_none() && !dir.is_dir() {
            return Err(Failure::Run(format!(
                "{cmd}: output {o}: the folder {name} does not exist (no frame was run)"
            )));
        }
    }
    Ok(frames)
}

/// Runs the command on every frame of a shot; the exit status (0 when every frame was done
/// or skipped, [`FAILED_BASE`] + the failures otherwise).
pub fn run_shot(line: &ShotLine) -> Result<u8, Failure> {
    let frames = check(line)?;
    let jobs = line
        .shot
        .frame_jobs
        .unwrap_or_else(|| default_jobs(line, &frames));
    let jobs = jobs.min(frames.len()).max(1);
    let quiet = line.quiet;
    progress::switch_off();
    let bar = if quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::new(frames.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} frames, {elapsed} so far, about {eta} left",
        ) {
            bar.set_style(style);
        }
        bar
    };
    let t = Instant::now();
    let next = AtomicUsize::new(0);
    let outcomes: Mutex<Vec<(i64, Outcome)>> = Mutex::new(Vec::new());
    let printing = Mutex::new(Ok(()));
    let usage: Mutex<Option<String>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&frame) = frames.get(i) else { break };
                let started = Instant::now();
                let outcome = one_frame(line, frame);
                if let Outcome::Usage(m) = outcome {
                    next.store(frames.len(), Ordering::Relaxed);
                    *usage.lock().unwrap_or_else(|e| e.into_inner()) = Some(m);
                    break;
                }
                let secs = started.elapsed().as_secs_f64();
                // One line per frame, printed whole between redraws of the bar.
                let mut printed = printing.lock().unwrap_or_else(|e| e.into_inner());
                bar.suspend(|| match &outcome {
                    Outcome::Usage(_) => {}
                    Outcome::Failed(m) => {
                        eprintln!("deepcut: frame {frame}: {}", m.replace('\n', "; "))
                    }
                    _ if quiet => {}
                    Outcome::Done(what) => {
                        let what = if what.is_empty() {
                            format!("done in {secs:.2} s")
                        } else {
                            what.clone()
                        };
                        if printed.is_ok() {
                            *printed = outln!("frame {frame}: {what}");
                        }
                    }
                    Outcome::Skipped(why) => {
                        if printed.is_ok() {
                            *printed = outln!("frame {frame}: skipped: {why}");
                        }
                    }
                });
                bar.inc(1);
                drop(printed);
                outcomes
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push((frame, outcome));
            });
        }
    });
    bar.finish_and_clear();
    if let Some(m) = usage.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(Failure::Usage(m));
    }
    printing.into_inner().unwrap_or_else(|e| e.into_inner())?;
    let outcomes = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut failed: Vec<i64> = Vec::new();
    let mut skipped: Vec<i64> = Vec::new();
    for (frame, o) in &outcomes {
        match o {
            Outcome::Failed(_) => failed.push(*frame),
            Outcome::Skipped(_) => skipped.push(*frame),
            Outcome::Done(_) | Outcome::Usage(_) => {}
        }
    }
    // In the order of --frames, not of completion.
    let order = |v: &mut Vec<i64>| v.sort_by_key(|f| frames.iter().position(|g| g == f));
    order(&mut failed);
    order(&mut skipped);
    let list = |v: &[i64]| {
        let shown: Vec<String> = v.iter().take(20).map(|f| f.to_string()).collect();
        let more = if v.len() > 20 { ", ..." } else { "" };
        format!("{}{more}", shown.join(", "))
    };
    if !quiet {
        let done = frames.len() - failed.len() - skipped.len();
        let mut line = format!("shot: {} frames, {done} done", frames.len());
        if !skipped.is_empty() {
            line += &format!(", {} skipped (frames {})", skipped.len(), list(&skipped));
        }
        if !failed.is_empty() {
            line += &format!(", {} failed (frames {})", failed.len(), list(&failed));
        }
        line += &format!(", {jobs} at a time, in {:.2} s", t.elapsed().as_secs_f64());
        outln!("{line}")?;
    }
    if failed.is_empty() {
        return Ok(0);
    }
    let status = usize::from(FAILED_BASE).saturating_add(failed.len());
    Ok(status.min(usize::from(MAX_STATUS)) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_as_oiiotool_reads_them() {
        let at = |p: &str, f| Pattern::parse(p).map(|p| p.at(f));
        assert_eq!(at("s.#.exr", 7).as_deref(), Some("s.0007.exr"));
        assert_eq!(at("s.##.exr", 7).as_deref(), Some("s.00000007.exr"));
        assert_eq!(at("s.@@@.exr", 7).as_deref(), Some("s.007.exr"));
        assert_eq!(at("s.@.exr", 12).as_deref(), Some("s.12.exr"));
        assert_eq!(at("s.%04d.exr", 7).as_deref(), Some("s.0007.exr"));
        assert_eq!(at("s.%d.exr", 7).as_deref(), Some("s.7.exr"));
        assert_eq!(at("s.#.exr", -3).as_deref(), Some("s.-003.exr"));
        assert_eq!(at("s.#.exr", 12345).as_deref(), Some("s.12345.exr"));
        assert_eq!(at("d#/s.#.exr", 1).as_deref(), Some("d0001/s.0001.exr"));
        for plain in ["s.exr", "100%.exr", "s.%4d.exr", "s.%0d.exr", "s.%04x.exr"] {
            assert_eq!(at(plain, 1), None, "{plain}");
        }
    }

    #[test]
    fn frame_lists() {
        assert_eq!(parse_frames("3"), Ok(vec![3]));
        assert_eq!(parse_frames("1-4"), Ok(vec![1, 2, 3, 4]));
        assert_eq!(parse_frames("1-9x4"), Ok(vec![1, 5, 9]));
        assert_eq!(parse_frames("1-6y3"), Ok(vec![2, 3, 5, 6]));
        assert_eq!(parse_frames("1,5,9-12"), Ok(vec![1, 5, 9, 10, 11, 12]));
        assert_eq!(parse_frames("-3--1"), Ok(vec![-3, -2, -1]));
        assert_eq!(parse_frames("-1-1"), Ok(vec![-1, 0, 1]));
        assert_eq!(parse_frames("3-1"), Ok(vec![3, 2, 1]));
        assert_eq!(parse_frames(" 1 , 2 "), Ok(vec![1, 2]));
        for bad in [
            "",
            "1,",
            ",1",
            "a",
            "1-",
            "1--",
            "1-3x0",
            "1-3x",
            "1-3x-1",
            "1x2",
            "1-2-3",
            "1..3",
            "1-3,2",
            "0-99999999",
        ] {
            let e = parse_frames(bad).expect_err(bad);
            assert!(e.starts_with("--frames"), "{bad}: {e}");
        }
    }
}
