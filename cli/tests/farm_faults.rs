//! The faults a render farm brings, through the `deepcut` command, quick versions (the long
//! ones are `scripts/farm_soak.sh`): a shot's tasks killed with SIGKILL and retried with
//! `--skip-existing` until done give the bytes of a clean run and leave no temporary file;
//! two processes writing the same output leave one of their files whole, never a mix; an
//! input truncated while it is read is an error, never a crash; a memory cap (`ulimit -v`)
//! far below a whole-image job is an `OutOfMemory` error before anything is read, never an
//! abort, while the same job in blocks runs under it; where no worker thread can start, a
//! job runs on its own thread to the same bytes. (A full disk: cli_crash_safety.rs.)
#![cfg(unix)]

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use deepcut::output_file::TEMP_MARKER;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The names of `dir`'s temporary files.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(TEMP_MARKER))
        .collect()
}

/// A small xorshift generator, seeded from the clock; the seed is printed for a replay
/// (`DEEPCUT_KILL_SEED`).
struct Rng(u64);

impl Rng {
    fn new(what: &str) -> Rng {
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
        println!("{what}: DEEPCUT_KILL_SEED={seed}");
        Rng(seed)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n.max(1)
    }
}

/// The demo scene at `size` in `dir/demo` (surfaces, particles, fog: points and volumes).
fn scene(t: &Tmp, size: u32) -> [String; 3] {
    let demo = t.file("demo");
    ok(&["demo", "--out", &demo, "--size", &size.to_string()]);
    ["surfaces", "particles", "fog"].map(|n| format!("{demo}/{n}.exr"))
}

/// A shot of `frames` small frames: crops of the demo's passes, one pixel further each frame.
fn shot(t: &Tmp, frames: i32) {
    let [surfaces, particles, _] = scene(t, 64);
    for f in 1..=frames {
        let window = format!("40x32+{}+{}", f % 24, f % 16);
        for (pass, name) in [(&surfaces, "beauty"), (&particles, "fx")] {
            let out = t.file(&format!("{name}.{f:04}.exr"));
            ok(&["crop", pass, "-o", &out, "--window", &window]);
        }
    }
}

#[test]
fn killed_tasks_retried_with_skip_existing_give_a_clean_runs_bytes() {
    let t = Tmp::new("farm-kills");
    let frames = 24;
    shot(&t, frames);
    std::fs::create_dir_all(t.file("clean")).unwrap();
    std::fs::create_dir_all(t.file("farm")).unwrap();
    let merge = |dir: &str, range: &str| {
        let mut c = Command::new(BIN);
        c.args([
            "merge",
            &t.file("beauty.#.exr"),
            &t.file("fx.#.exr"),
            "-o",
            &t.file(&format!("{dir}/comp.#.exr")),
            "--flat",
            &t.file(&format!("{dir}/flat.#.exr")),
            "--frames",
            range,
            "--frame-jobs",
            "2",
            "--quiet",
        ]);
        c.stdout(Stdio::null()).stderr(Stdio::null());
        c
    };
    let start = Instant::now();
    assert!(merge("clean", &format!("1-{frames}"))
        .status()
        .unwrap()
        .success());
    let clean_time = start.elapsed();
    // Tasks of 6 frames, each killed at a random moment of up to a clean task's time (a
    // quarter of the shot's), retried until one runs to its end.
    let mut rng = Rng::new("farm kills");
    let (mut kills, mut runs) = (0, 0);
    for first in (1..=frames).step_by(6) {
        let range = format!("{first}-{}", first + 5);
        loop {
            runs += 1;
            let mut child = merge("farm", &range)
                .arg("--skip-existing")
                .spawn()
                .unwrap();
            let wait = rng.below(clean_time.as_micros() as u64 / 4 + 1);
            std::thread::sleep(Duration::from_micros(wait));
            if child.try_wait().unwrap().is_none() {
                child.kill().unwrap(); // SIGKILL
                let status = child.wait().unwrap();
                if status.signal() == Some(9) {
                    kills += 1;
                    continue;
                }
                assert!(status.success(), "{range}: {status}");
                break;
            }
            let status = child.wait().unwrap();
            assert!(status.success(), "{range}: {status}");
            break;
        }
    }
    let mut bytes = 0;
    for f in 1..=frames {
        for name in ["comp", "flat"] {
            let n = format!("{name}.{f:04}.exr");
            let clean = std::fs::read(t.file(&format!("clean/{n}"))).unwrap();
            let farm = std::fs::read(t.file(&format!("farm/{n}"))).unwrap();
            assert!(clean == farm, "{n} differs from the clean run's");
            bytes += clean.len();
        }
    }
    assert_eq!(
        temporaries(Path::new(&t.file("farm"))),
        Vec::<String>::new()
    );
    println!(
        "[figures] farm kills: {frames} frames in tasks of 6, {kills} kills survived in {runs} runs, \
         {bytes} bytes equal to a clean run's"
    );
}

#[test]
fn two_writers_of_one_output_leave_one_whole_file() {
    let t = Tmp::new("farm-writers");
    let inputs = scene(&t, 256);
    let out = t.file("out.exr");
    // The same merge in two compressions: two different files of the same name.
    let mut references = Vec::new();
    for c in ["rle", "zips"] {
        let r = t.file(&format!("ref-{c}.exr"));
        ok(&[
            "merge",
            &inputs[0],
            &inputs[1],
            &inputs[2],
            "-o",
            &r,
            "--compression",
            c,
        ]);
        references.push(std::fs::read(&r).unwrap());
    }
    let mut seen = [0; 2];
    for _ in 0..6 {
        let children: Vec<_> = ["rle", "zips"]
            .map(|c| {
                Command::new(BIN)
                    .args(["merge", &inputs[0], &inputs[1], &inputs[2], "-o", &out])
                    .args(["--compression", c, "--quiet", "--block-rows", "8"])
                    .spawn()
                    .unwrap()
            })
            .into_iter()
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
        let got = std::fs::read(&out).unwrap();
        let which = references.iter().position(|r| *r == got);
        assert!(which.is_some(), "the output is neither writer's file");
        seen[which.unwrap()] += 1;
        assert_eq!(temporaries(&t.0), Vec::<String>::new());
    }
    println!(
        "[figures] two writers, 6 rounds: rle's file last {} times, zips' {}",
        seen[0], seen[1]
    );
}

#[test]
fn an_input_truncated_while_read_is_an_error_not_a_crash() {
    let t = Tmp::new("farm-truncated");
    let inputs = scene(&t, 512);
    let whole = std::fs::read(&inputs[1]).unwrap();
    let victim = t.file("victim.exr");
    let out = t.file("out.exr");
    let mut rng = Rng::new("truncated input");
    let (mut errors, mut finished) = (0, 0);
    for round in 0..12 {
        // Every round starts from the old output: a round that finished replaced it.
        std::fs::write(&out, b"the old output").unwrap();
        std::fs::write(&victim, &whole).unwrap();
        let child = Command::new(BIN)
            .args([
                "merge",
                &inputs[0],
                &victim,
                "-o",
                &out,
                "--block-rows",
                "4",
            ])
            .args(["--threads", "1"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_micros(rng.below(40_000)));
        let keep = rng.below(whole.len() as u64);
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&victim)
            .unwrap();
        f.set_len(keep).unwrap();
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.signal().is_none(),
            "round {round}: killed by a signal"
        );
        assert!(!stderr.contains("panicked"), "round {round}: {stderr}");
        match o.status.code() {
            Some(0) => finished += 1, // read before the cut
            Some(1) => {
                errors += 1;
                assert_eq!(stderr.lines().count(), 1, "round {round}: {stderr}");
                assert!(stderr.starts_with("deepcut: "), "{stderr}");
                assert_eq!(std::fs::read(&out).unwrap(), b"the old output");
            }
            other => panic!("round {round}: exit {other:?}: {stderr}"),
        }
        assert_eq!(temporaries(&t.0), Vec::<String>::new());
    }
    println!("[figures] truncated while read: 12 rounds, {errors} errors, {finished} done before the cut");
}

/// `deepcut ARGS` under `ulimit -v KIB`.
fn capped(kib: u64, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
        .arg(BIN)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_memory_cap_below_the_job_is_an_out_of_memory_error_and_blocks_fit_under_it() {
    let t = Tmp::new("farm-memory");
    let inputs = scene(&t, 1024);
    let merge = |out: &str, rows: &str| {
        let mut a = vec!["merge", &inputs[0], &inputs[1], &inputs[2], "-o"];
        a.extend([out, "--block-rows", rows, "--threads", "2"]);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let free = t.file("free.exr");
    let args = merge(&free, "16");
    ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let out = t.file("out.exr");
    std::fs::write(&out, b"the old output").unwrap();
    // 700 MiB of address space: the whole image (3 inputs of about 100 MiB of samples at
    // once) does not fit, 16 rows at a time do.
    let cap = 700 << 10;
    let args = merge(&out, "0");
    let o = capped(cap, &args.iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("needs about") && stderr.contains("MiB"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"the old output");
    let args = merge(&out, "16");
    let o = capped(cap, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&free).unwrap());
    assert_eq!(temporaries(&t.0), Vec::<String>::new());
    // Caps around what the process itself takes before its blocks (its threads' arenas and
    // stacks): every run is done or an OutOfMemory error, never an allocation failing in a
    // thread (an abort), whichever block size.
    for cap_mib in (60..=400).step_by(10) {
        for rows in ["0", "16"] {
            let args = merge(&out, rows);
            let o = capped(
                cap_mib << 10,
                &args.iter().map(String::as_str).collect::<Vec<_>>(),
            );
            let stderr = String::from_utf8_lossy(&o.stderr);
            match o.status.code() {
                Some(0) => assert!(std::fs::read(&out).unwrap() == std::fs::read(&free).unwrap()),
                Some(1) => assert!(
                    ["needs about", "cannot allocate", "exceeds the memory limit"]
                        .iter()
                        .any(|m| stderr.contains(m)),
                    "{cap_mib} MiB, {rows}: {stderr}"
                ),
                other => panic!("{cap_mib} MiB, --block-rows {rows}: {other:?}: {stderr}"),
            }
        }
    }
    assert_eq!(temporaries(&t.0), Vec::<String>::new());
}

#[test]
fn where_no_worker_thread_starts_a_job_runs_on_its_own_thread_to_the_same_bytes() {
    // RUST_MIN_STACK asks 1 TiB for every thread started with the default stack: no pool's
    // worker (rayon's global one included) can start, as under a tight `ulimit -v` or a
    // cgroup's pids limit. The job must not panic, and its outputs must be a normal run's.
    let t = Tmp::new("farm-no-threads");
    let inputs = scene(&t, 96);
    for threads in [None, Some("2")] {
        let job = |deep: &str, flat: &str| {
            let mut a = vec!["merge", &inputs[0], &inputs[1], &inputs[2], "-o"];
            a.extend([deep, "--flat", flat]);
            a.extend(threads.map(|n| ["--threads", n]).into_iter().flatten());
            a.into_iter().map(String::from).collect::<Vec<_>>()
        };
        let names = ["free.exr", "free_flat.exr", "alone.exr", "alone_flat.exr"].map(|n| t.file(n));
        ok(&job(&names[0], &names[1])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>());
        let o = Command::new(BIN)
            .args(job(&names[2], &names[3]))
            .env("RUST_MIN_STACK", (1u64 << 40).to_string())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "threads {threads:?}: {:?} {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        for (free, alone) in [(&names[0], &names[2]), (&names[1], &names[3])] {
            assert!(
                std::fs::read(free).unwrap() == std::fs::read(alone).unwrap(),
                "threads {threads:?}: {alone} differs from {free}"
            );
        }
    }
    assert_eq!(temporaries(&t.0), Vec::<String>::new());
}
