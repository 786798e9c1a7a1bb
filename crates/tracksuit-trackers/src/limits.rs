//! What a tracker log may hold: the bounds the reader enforces on hostile or broken input.
//!
//! Each is documented in `docs/tracker-log.md`; a row beyond one is an error in strict mode and
//! a dropped, counted row in lenient mode.

/// Longest accepted line in bytes (without the line ending); a row is under 200 bytes.
pub const MAX_LINE_BYTES: usize = 4096;

/// Longest line a lenient reader skips over (1 MiB); a longer one is fatal in both modes, so a
/// stream with no line endings (`/dev/zero`) ends with an error instead of being read forever.
pub const MAX_SKIPPED_LINE_BYTES: usize = 1024 * 1024;

/// Largest accepted `|time_s|`, seconds (about 317 years: Unix time and time since boot fit;
/// milli- or nanoseconds written as seconds do not).
pub const MAX_ABS_TIME_SECS: f64 = 1e10;

/// Longest accepted time between a row and the previous accepted row, either way, seconds.
///
/// Trackers report at ~90 Hz; a longer silence is a wild timestamp or a recording paused and
/// resumed, which would otherwise become minutes or hours of frames of nothing.
pub const MAX_TIME_GAP_SECS: f64 = 30.0;

/// Longest accepted span between the earliest and latest accepted row, seconds (24 h).
pub const MAX_TIME_SPAN_SECS: f64 = 24.0 * 3600.0;

/// Largest accepted `|px|`, `|py|`, `|pz|` after conversion to metres (10 km): VR tracking
/// spaces are rooms, and f32 positions keep millimetres up to here.
pub const MAX_POSITION_M: f32 = 10_000.0;
