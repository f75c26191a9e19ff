//! Outputs that survive a crash and failed writes that leave nothing behind, through the
//! `deepcut` command: SIGKILL at random moments of a large write leaves the old output or
//! the new one, byte for byte, never a truncated file; a write that fails part way (a full
//! tmpfs, the file size limit), a read-only folder, an output that is also an input, and a
//! second output that fails each give one clear message, keep the existing outputs as they
//! were, and leave no temporary file.
#![cfg(unix)]

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use common::{image, s, S};
use deepcut::exr::{read_deep, write_deep, Compression, PartSelector, WriteOptions};
use deepcut::output_file::TEMP_MARKER;
use deepcut::Window;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// Width, height and samples per pixel of the large input: 1M samples of five floats, a
/// 20 MB uncompressed output, so writing it takes a while.
const W: i32 = 512;
const H: i32 = 256;
const K: usize = 8;

/// A tidy image (distinct depths per pixel, alpha below 1): tidying it keeps every sample.
fn large() -> deepcut::DeepImage {
    let pixels: Vec<Vec<S>> = (0..W * H)
        .map(|i| {
            (0..K)
                .map(|k| {
                    let v = ((i as usize * K + k) % 97) as f32 / 97.0;
                    s(1.0 + k as f32 + v * 0.5, 0.25, v * 0.25, 0.1, 0.2)
                })
                .collect()
        })
        .collect();
    image(Window::new(0, 0, W - 1, H - 1), &pixels)
}

fn uncompressed() -> WriteOptions {
    WriteOptions {
        compression: Compression::None,
        ..WriteOptions::default()
    }
}

/// A small xorshift generator; the seed is printed so that a failure can be replayed
/// (`DEEPCUT_KILL_SEED`).
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n.max(1)
    }
}

/// The names in `dir` other than the given ones.
fn others(dir: &Path, known: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !known.contains(&n.as_str()))
        .collect();
    v.sort();
    v
}

fn is_temp_of(name: &str, target: &str) -> bool {
    name.starts_with(&format!(".{target}{TEMP_MARKER}"))
}

fn tidy(input: &str, out: &str) -> Command {
    let mut c = Command::new(BIN);
    c.args(["tidy", input, "-o", out, "--compression", "none", "--quiet"]);
    c.stdout(Stdio::null()).stderr(Stdio::null());
    c
}

#[test]
fn a_kill_at_any_moment_leaves_the_old_output_or_the_new_one() {
    let t = Tmp::new("kill");
    let (input, out, reference) = (t.file("in.exr"), t.file("out.exr"), t.file("ref.exr"));
    let big = large();
    write_deep(&input, &big, &uncompressed()).unwrap();
    let old_image = image(
        Window::new(0, 0, 1, 0),
        &[vec![s(1.0, 0.5, 0.5, 0.0, 0.0)], vec![]],
    );
    write_deep(&out, &old_image, &uncompressed()).unwrap();
    let old = std::fs::read(&out).unwrap();

    // One complete run gives the new output, and how long the run and its write take: the
    // write is timed from the temporary file's appearance to the process's exit.
    let start = Instant::now();
    let mut child = tidy(&input, &reference).spawn().unwrap();
    let mut appeared = None;
    let status = loop {
        if appeared.is_none() && others(&t.0, &[]).iter().any(|n| is_temp_of(n, "ref.exr")) {
            appeared = Some(start.elapsed());
        }
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        std::thread::sleep(Duration::from_micros(500));
    };
    let run = start.elapsed();
    assert!(status.success(), "the complete run fails");
    let appeared = appeared.expect("the write goes through a temporary file");
    let window = run - appeared;
    let new = std::fs::read(&reference).unwrap();
    let part = read_deep(&reference, PartSelector::FirstDeep).unwrap();
    assert_eq!(
        part.total_samples(),
        (W * H) as usize * K,
        "the new output holds every sample"
    );
    std::fs::remove_file(&reference).unwrap();
    assert_ne!(old, new);

    let seed = std::env::var("DEEPCUT_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
                | 1
        });
    println!("kill seed {seed} (DEEPCUT_KILL_SEED replays it)");
    let mut rng = Rng(seed);
    let (mut kept_old, mut got_new, mut during_write) = (0, 0, 0);
    let kills = 12;
    for i in 0..kills {
        std::fs::write(&out, &old).unwrap();
        let start = Instant::now();
        let mut child = tidy(&input, &out).spawn().unwrap();
        if i % 2 == 0 {
            // Anywhere in the run, from start-up to exit.
            let at = Duration::from_micros(rng.below(run.as_micros() as u64));
            std::thread::sleep(at);
        } else {
            // Inside the write: once the temporary file exists, a random part of the time
            // the complete run took from there to its exit.
            while !others(&t.0, &[]).iter().any(|n| is_temp_of(n, "out.exr")) {
                if child.try_wait().unwrap().is_some() || start.elapsed() > run * 20 {
                    break;
                }
                std::thread::sleep(Duration::from_micros(200));
            }
            std::thread::sleep(Duration::from_micros(
                rng.below(window.as_micros() as u64 * 3 / 4),
            ));
        }
        let _ = child.kill(); // SIGKILL; an error only means the run had already ended
        child.wait().unwrap();
        let now = std::fs::read(&out).expect("the output exists after every kill");
        if now == old {
            kept_old += 1;
        } else if now == new {
            got_new += 1;
        } else {
            panic!(
                "kill {i}: out.exr holds {} bytes, neither the old ({}) nor the new ({}) file",
                now.len(),
                old.len(),
                new.len()
            );
        }
        let left = others(&t.0, &["in.exr", "out.exr"]);
        if let Some(bad) = left.iter().find(|n| !is_temp_of(n, "out.exr")) {
            panic!("kill {i} left {bad}, which is not a temporary file of out.exr");
        }
        if !left.is_empty() {
            during_write += 1;
        }
    }
    println!(
        "[figures] kill test: {kills} SIGKILLs, run {:.0} ms (write {:.0} ms): old output kept \
         {kept_old}, new output {got_new}, killed while writing {during_write}",
        run.as_secs_f64() * 1e3,
        window.as_secs_f64() * 1e3
    );
    assert!(
        during_write > 0,
        "no kill landed during the write: the test proved nothing"
    );

    // The next complete run replaces the output and removes what the killed runs left.
    assert!(tidy(&input, &out).status().unwrap().success());
    assert_eq!(std::fs::read(&out).unwrap(), new);
    #[cfg(target_os = "linux")]
    assert_eq!(others(&t.0, &["in.exr", "out.exr"]), Vec::<String>::new());
}

/// Runs `deepcut` with `args`, the file size limit set to `blocks` (512-byte blocks, with
/// SIGXFSZ ignored so that a write past it fails with EFBIG as a full disk fails with
/// ENOSPC) when given.
fn run(args: &[&str], blocks: Option<u32>) -> Output {
    let mut c = match blocks {
        Some(b) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("trap '' XFSZ; ulimit -f {b} && exec \"$0\" \"$@\""))
                .arg(BIN);
            c
        }
        None => Command::new(BIN),
    };
    c.args(args).output().unwrap()
}

/// A failed command: status `code`, one line on stderr naming `what`, nothing on stdout.
fn one_clear_line(o: &Output, code: i32, what: &str) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err:?}");
    assert!(err.starts_with("deepcut: ") && err.contains(what), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn small_pair(t: &Tmp) -> (String, String) {
    let a = image(
        Window::new(0, 0, 63, 63),
        &vec![vec![s(1.0, 0.5, 0.2, 0.2, 0.2)]; 4096],
    );
    let b = image(
        Window::new(0, 0, 63, 63),
        &vec![vec![s(2.0, 0.5, 0.1, 0.3, 0.1)]; 4096],
    );
    let (pa, pb) = (t.file("a.exr"), t.file("b.exr"));
    write_deep(&pa, &a, &uncompressed()).unwrap();
    write_deep(&pb, &b, &uncompressed()).unwrap();
    (pa, pb)
}

#[test]
fn a_write_failing_part_way_keeps_the_old_output_and_leaves_nothing() {
    let t = Tmp::new("efbig");
    let (a, b) = small_pair(&t);
    let out = t.file("out.exr");
    std::fs::write(&out, b"the old output").unwrap();
    // 8 blocks (4 KiB) hold the header but not the 64x64 samples of five floats (80 KiB).
    let o = run(
        &["merge", &a, &b, "-o", &out, "--compression", "none"],
        Some(8),
    );
    let err = one_clear_line(&o, 1, &out);
    assert!(
        err.contains("too large"),
        "the system's reason is given: {err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"the old output");
    assert_eq!(
        others(&t.0, &["a.exr", "b.exr", "out.exr"]),
        Vec::<String>::new()
    );
    // Without the limit the same command works: the failure was the write's.
    let o = run(
        &["merge", &a, &b, "-o", &out, "--compression", "none"],
        None,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        read_deep(&out, PartSelector::FirstDeep)
            .unwrap()
            .window()
            .width(),
        64
    );
}

#[test]
fn a_second_output_that_fails_leaves_the_first_untouched() {
    let t = Tmp::new("second");
    let (a, b) = small_pair(&t);
    let out = t.file("out.exr");
    std::fs::write(&out, b"the old output").unwrap();
    let flat = t.file("no-such-folder/flat.exr");
    let o = run(&["merge", &a, &b, "-o", &out, "--flat", &flat], None);
    one_clear_line(&o, 1, "flat.exr");
    assert_eq!(std::fs::read(&out).unwrap(), b"the old output");
    assert_eq!(
        others(&t.0, &["a.exr", "b.exr", "out.exr"]),
        Vec::<String>::new()
    );
}

/// What a run of `deepcut merge A B -o DIR/out.exr --compression none` did in a private
/// mount namespace (`unshare -rm`, no privileges needed) where `mount` (a shell command over
/// `$D`) has made DIR a full or read-only file system, the old output already in it: the
/// command's output, and the folder's names and old output's bytes afterwards. `None` where
/// user namespaces are not available.
fn in_mounted_folder(t: &Tmp, mount: &str) -> Option<(Output, Vec<String>, Vec<u8>)> {
    let (a, b) = small_pair(t);
    let dir = t.0.join("mnt");
    std::fs::create_dir_all(&dir).unwrap();
    let (list, after) = (t.file("list.txt"), t.file("after.bin"));
    let script = format!(
        "set -e; D=\"$1\"; {mount}; \"$0\" merge \"$2\" \"$3\" -o \"$D/out.exr\" \
         --compression none && rc=0 || rc=$?; ls -A \"$D\" >\"$4\"; cp \"$D/out.exr\" \"$5\"; \
         exit $rc"
    );
    let probe = Command::new("unshare")
        .args([
            "-rm",
            "sh",
            "-c",
            "mount -t tmpfs none \"$0\"",
            dir.to_str().unwrap(),
        ])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        println!("no user namespaces (unshare -rm): this case is not run here");
        return None;
    }
    let o = Command::new("unshare")
        .args([
            "-rm",
            "sh",
            "-c",
            &script,
            BIN,
            dir.to_str().unwrap(),
            &a,
            &b,
            &list,
            &after,
        ])
        .output()
        .unwrap();
    let names = std::fs::read_to_string(&list).unwrap_or_default();
    let names = names.lines().map(String::from).collect();
    Some((o, names, std::fs::read(&after).unwrap_or_default()))
}

#[test]
fn a_full_disk_keeps_the_old_output_and_leaves_nothing() {
    let t = Tmp::new("full");
    // 96 KiB of tmpfs: the old output fits, the 160 KiB of samples do not.
    let mount = "mount -t tmpfs -o size=96k none \"$D\"; printf 'the old output' >\"$D/out.exr\"";
    let Some((o, names, after)) = in_mounted_folder(&t, mount) else {
        return;
    };
    let err = one_clear_line(&o, 1, "out.exr");
    assert!(err.contains("No space left on device"), "{err}");
    assert_eq!(after, b"the old output");
    assert_eq!(names, ["out.exr"]);
}

#[test]
fn a_read_only_folder_is_one_message() {
    let t = Tmp::new("readonly");
    let mount = "mount -t tmpfs none \"$D\"; printf 'the old output' >\"$D/out.exr\"; \
                 mount --bind -o ro \"$D\" \"$D\"";
    if let Some((o, names, after)) = in_mounted_folder(&t, mount) {
        let err = one_clear_line(&o, 1, "out.exr");
        assert!(err.contains("Read-only file system"), "{err}");
        assert_eq!(after, b"the old output");
        assert_eq!(names, ["out.exr"]);
    }
    // A missing folder, anywhere.
    let (a, b) = small_pair(&t);
    let missing = t.file("missing/out.exr");
    let o = run(&["merge", &a, &b, "-o", &missing], None);
    one_clear_line(&o, 1, &missing);
}

#[test]
fn an_output_that_is_also_an_input_is_refused_before_any_work() {
    let t = Tmp::new("same");
    let (a, b) = small_pair(&t);
    let before = std::fs::read(&a).unwrap();
    // The same path, another spelling of it, and a hard link to it.
    let dotted = t.0.join(".").join("a.exr").to_string_lossy().into_owned();
    let linked = t.file("link.exr");
    std::fs::hard_link(&a, &linked).unwrap();
    for out in [&a, &dotted, &linked] {
        let o = run(&["merge", &a, &b, "-o", out], None);
        one_clear_line(&o, 2, "is also an input");
    }
    // A distinct output is accepted.
    let o = run(&["merge", &a, &b, "-o", &t.file("ok.exr")], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["cutout", &b, "--by", &a, "-o", &linked], None);
    one_clear_line(&o, 2, "is also an input");
    let both = t.file("both.exr");
    let o = run(&["merge", &a, &b, "-o", &both, "--flat", &both], None);
    one_clear_line(&o, 2, "are one file");
    assert!(!Path::new(&both).exists());
    assert_eq!(std::fs::read(&a).unwrap(), before);
}
