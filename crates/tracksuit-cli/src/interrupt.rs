//! Ctrl-C for long jobs: the first one asks the work to stop cleanly (no half-written files,
//! a summary); a second one ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (SIGINT and SIGTERM): after the first signal the default action is
/// restored, so a second one kills as usual.
pub fn install() {
    #[cfg(unix)]
    {
        extern "C" fn on_signal(signal: libc::c_int) {
            REQUESTED.store(true, Ordering::SeqCst);
            // SAFETY: signal() is async-signal-safe; restoring the default disposition.
            unsafe {
                libc::signal(signal, libc::SIG_DFL);
            }
        }
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only stores to an atomic and calls signal(), both async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
    }
}

/// True once the user asked to stop.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
