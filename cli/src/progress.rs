//! A one-line progress indication on stderr (the current stage and its elapsed time), shown
//! only when stderr is a terminal and `--quiet` is not given, so pipes and logs stay clean.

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

/// The stage text and its start, and the flag that stops the ticker.
type Shared = (Mutex<(String, Instant)>, AtomicBool);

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
        let shared = Arc::new((
            Mutex::new((String::new(), Instant::now())),
            AtomicBool::new(false),
        ));
        let s = Arc::clone(&shared);
        let ticker = std::thread::spawn(move || {
            while !s.1.load(Ordering::Relaxed) {
                if let Ok(g) = s.0.lock() {
                    if !g.0.is_empty() {
                        let mut e = std::io::stderr().lock();
                        let _ = write!(
                            e,
                            "\r\x1b[Kdeepcut: {} ({:.1} s)",
                            g.0,
                            g.1.elapsed().as_secs_f64()
                        );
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

    /// Starts a new stage, e.g. "reading Balls.exr".
    pub fn stage(&self, what: impl Into<String>) {
        if let Some(s) = &self.shared {
            if let Ok(mut g) = s.0.lock() {
                *g = (what.into(), Instant::now());
            }
        }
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
