//! Interrupted runs leave no temporary files: on SIGINT (Ctrl-C) or SIGTERM (a farm's kill),
//! the temporary files being written are removed (`deepcut::output_file`) and the command
//! ends with 128 plus the signal's number (130, 143), as a shell reports a killed program;
//! the outputs keep what they held before.

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Starts the thread that waits for SIGINT and SIGTERM.
pub fn remove_temporary_files_on_signals() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            deepcut::output_file::remove_temporary_files();
            std::process::exit(128 + signal);
        }
    });
}
