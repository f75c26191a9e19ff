//! A one-line progress indication on stderr: the current stage and its elapsed time, and once
//! the library has counted the rows to write, the share done and the time left. Shown only
//! when stderr is a terminal and `--quiet` is not given, so pipes and logs stay clean.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Set while a shot runs: its frames' stages are not shown (the shot's own bar is).
static OFF: AtomicBool = AtomicBool::new(false);

/// No stage lines from here on (a shot draws one bar for all its frames).
pub fn switch_off() {
    OFF.store(true, Ordering::Relaxed);
}

/// What the line shows: the stage and its start, the rows done and in all, when the run
/// began.
struct Line {
    stage: String,
    since: Instant,
    done: u64,
    total: u64,
    began: Instant,
}

impl Line {
    /// "deepcut: merging 3 images: rows 0..412 of 576 (block 1 of 2) (1.2 s), 42%, about 2 s
    /// left".
    fn text(&self) -> String {
        let mut s = format!(
            "deepcut: {} ({:.1} s)",
            self.stage,
            self.since.elapsed().as_secs_f64()
        );
        if self.total > 0 && self.done > 0 && self.done <= self.total {
            let share = self.done as f64 / self.total as f64;
            let spent = self.began.elapsed().as_secs_f64();
            let left = spent * (1.0 - share) / share;
            s += &format!(", {:.0}%, about {} left", 100.0 * share, duration(left));
        }
        s
    }
}

/// A time left, in whole seconds or minutes.
fn duration(secs: f64) -> String {
    if secs < 90.0 {
        format!("{:.0} s", secs.max(1.0))
    } else {
        format!("{:.0} min", secs / 60.0)
    }
}

/// The line's state, and the flag that stops the ticker.
type Shared = (Mutex<Line>, AtomicBool);

/// The current stage, redrawn by a ticker thread; the line is cleared when dropped.
pub struct Progress {
    shared: Option<Arc<Shared>>,
    ticker: Option<JoinHandle<()>>,
}

impl Progress {
    /// Progress on stderr if it is a terminal and `quiet` is false; otherwise silent.
    pub fn new(quiet: bool) -> Self {
        if quiet || OFF.load(Ordering::Relaxed) || !std::io::stderr().is_terminal() {
            return Progress {
                shared: None,
                ticker: None,
            };
        }
        let now = Instant::now();
        let line = Line {
            stage: String::new(),
            since: now,
            done: 0,
            total: 0,
            began: now,
        };
        let shared = Arc::new((Mutex::new(line), AtomicBool::new(false)));
        let s = Arc::clone(&shared);
        let ticker = std::thread::spawn(move || {
            while !s.1.load(Ordering::Relaxed) {
                if let Ok(g) = s.0.lock() {
                    if !g.stage.is_empty() {
                        let mut e = std::io::stderr().lock();
                        let _ = write!(e, "\r\x1b[K{}", g.text());
                        let _ = e.flush();
                    }
                }
                std::thread::sleep(Duration::from_millis(200));
            }
        });
        Progress {
            shared: Some(shared),
            ticker: Some(ticker),
        }
    }

    /// Starts a new stage, e.g. "reading Balls.exr", with the rows done and to do in all (0:
    /// not known yet).
    pub fn stage(&self, what: impl Into<String>, done: u64, total: u64) {
        if let Some(s) = &self.shared {
            if let Ok(mut g) = s.0.lock() {
                g.stage = what.into();
                g.since = Instant::now();
                g.done = done;
                g.total = total;
            }
        }
    }

    /// Prints a line of its own on stderr (a warning, a note), above the progress line.
    pub fn line(&self, text: &str) {
        let guard = self.shared.as_ref().map(|s| s.0.lock());
        let mut e = std::io::stderr().lock();
        if self.shared.is_some() {
            let _ = write!(e, "\r\x1b[K");
        }
        let _ = writeln!(e, "{text}");
        let _ = e.flush();
        drop(guard);
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(s) = &self.shared {
            s.1.store(true, Ordering::Relaxed);
            if let Some(t) = self.ticker.take() {
                let _ = t.join();
            }
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[K");
            let _ = e.flush();
        }
    }
}
