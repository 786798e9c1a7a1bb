//! Ctrl-C for long jobs: the first Ctrl-C (or SIGTERM, or a console close on Windows) asks
//! the work to stop cleanly (no half-written files, a summary); a second one ends the process
//! at once with status 130. Through the `ctrlc` crate, so it works the same on Windows.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Exit status of a process ended by the second Ctrl-C (128 + SIGINT, as shells report it).
const EXIT_INTERRUPTED: i32 = 130;

/// Installs the handler. It runs on a thread of its own (not in a signal context), so it may
/// end the process; a failure to install (a handler already set) is logged and ignored: the
/// default action then ends the process, and atomic writes still leave no half-written file.
pub fn install() {
    let installed = ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            eprintln!("interrupted again: stopping now");
            std::process::exit(EXIT_INTERRUPTED);
        }
        eprintln!("interrupted: finishing cleanly (Ctrl-C again to stop at once)");
    });
    if let Err(error) = installed {
        tracing::warn!("cannot catch Ctrl-C: {error}");
    }
}

/// True once the user asked to stop.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
