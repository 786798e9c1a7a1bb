//! [`LiveError`]: what can go wrong with a live source or sink.

use std::io;

/// A live source, sink or server failed.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// A socket could not be opened or used.
    #[error("{what}: {err}")]
    Socket {
        /// What the socket was for, e.g. "VMC input on 127.0.0.1:39539".
        what: String,
        /// The system's error.
        #[source]
        err: io::Error,
    },
    /// A setting or file is not usable.
    #[error("{0}")]
    Config(String),
    /// The engine failed.
    #[error(transparent)]
    Engine(#[from] tracksuit_engine::EngineError),
    /// A tracker log could not be read or written.
    #[error(transparent)]
    TrackerLog(#[from] tracksuit_trackers::TrackerLogError),
    /// A HID device could not be listed, opened or read.
    #[error("{what}: {err}")]
    Hid {
        /// What was being done, e.g. "opening 28de:2300 at /dev/hidraw3".
        what: String,
        /// hidapi's error.
        #[source]
        err: hidapi::HidError,
    },
    /// No HID device matches a profile.
    #[error(
        "no HID device {wanted} found: is it plugged in? `tracksuit devices` lists the \
         devices visible; on Linux an empty list often means no access to /dev/hidraw* (a \
         udev rule gives it)"
    )]
    HidDeviceNotFound {
        /// The device wanted: ids, usage, path.
        wanted: String,
    },
    /// A HID profile could not be read or is not usable.
    #[error(transparent)]
    HidProfile(#[from] crate::hid_profile_error::HidProfileError),
}
