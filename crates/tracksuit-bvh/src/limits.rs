//! What a BVH file may hold: the bounds the reader enforces on hostile or broken input, each a
//! clear error past it (documented in `docs/bvh.md`).

/// Largest file [`crate::read_file`] reads and [`crate::parse_str`] accepts (256 MiB; the
/// Bandai Namco files are under 2 MiB, an hour of a 100-joint skeleton at 60 fps about 200 MiB).
pub const MAX_FILE_BYTES: usize = 256 * 1024 * 1024;

/// Longest word (a keyword, joint name, channel name or number), bytes.
pub const MAX_TOKEN_BYTES: usize = 256;

/// Most joints in the hierarchy (each `ROOT` and `JOINT`; End Sites are not joints).
pub const MAX_JOINTS: usize = 1024;

/// Most frames `Frames:` may declare (ten million: 23 h at 120 fps).
pub const MAX_FRAMES: u64 = 10_000_000;

/// Shortest accepted `Frame Time:`, seconds (10 kHz).
pub const MIN_FRAME_TIME_SECS: f64 = 1e-4;

/// Longest accepted `Frame Time:`, seconds.
pub const MAX_FRAME_TIME_SECS: f64 = 10.0;

/// Largest accepted `|value|` of an `OFFSET` component or a channel value (positions in the
/// file's unit: 10 km in centimetres; rotations in degrees, which may wind past ±360).
pub const MAX_ABS_VALUE: f32 = 1e6;
