//! Interrupted runs leave no temporary files: on SIGINT (Ctrl-C) or SIGTERM (a farm's kill),
//! the temporary files being written are removed (`deepcut::output_file`) and the command
//! ends with 128 plus the signal's number (130, 143), as a shell reports a killed program;
//! the outputs keep what they held before.

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Starts the thread that waits for SIGINT and SIGTERM, and returns once it waits.
///
/// The thread registers the signals itself, so that where no thread can start (a job capped
/// by `ulimit -v` below a thread's stack) the signals keep their default action instead of
/// being caught with no one to answer them; its stack is small, since it only removes files.
pub fn remove_temporary_files_on_signals() {
    let (waiting, waits) = std::sync::mpsc::sync_channel(0);
    let started = std::thread::Builder::new()
        .name("signals".into())
        .stack_size(STACK)
        .spawn(move || {
            let signals = Signals::new([SIGINT, SIGTERM]);
            let _ = waiting.send(());
            if let Some(signal) = signals.ok().and_then(|mut s| s.forever().next()) {
                deepcut::output_file::remove_temporary_files();
                std::process::exit(128 + signal);
            }
        });
    if started.is_ok() {
        let _ = waits.recv();
    }
}

/// The signal thread's stack: removing files and exiting needs little.
const STACK: usize = 256 << 10;
