//! [`parse_str`] and [`read_file`]: BVH text to [`Bvh`].

use std::path::Path;

use crate::bvh::Bvh;
use crate::error::{BvhError, ParseErrorKind};
use crate::hierarchy::HierarchyParser;
use crate::motion::MotionParser;

/// Parses BVH text; `source_name` (usually the file name) prefixes error messages.
///
/// Accepts `\n` or `\r\n` line endings, any ASCII whitespace between tokens, blank lines, a
/// leading byte-order mark, case-insensitive keywords, `{` on the joint-name line, joint names
/// with spaces or `:`, several `ROOT`s, and `Frames: 0`. Every frame must be on one line.
/// Errors carry the 1-based line number, e.g. `walk.bvh:57: expected 6 channel values, found 5`.
pub fn parse_str(text: &str, source_name: &str) -> Result<Bvh, BvhError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (joints, cursor) = HierarchyParser::parse(text, source_name)?;
    let channel_count = joints.iter().map(|joint| joint.channels.len()).sum();
    let (lines, line_number) = cursor.into_remaining_lines();
    let motion =
        MotionParser::new(lines, line_number, source_name, text.len()).parse(channel_count)?;
    Ok(Bvh {
        joints,
        frame_time_secs: motion.frame_time_secs,
        frame_count: motion.frame_count,
        values: motion.values,
    })
}

/// Reads and parses a BVH file; errors name the file (non-UTF-8 bytes are replaced).
pub fn read_file(path: &Path) -> Result<Bvh, BvhError> {
    let bytes = std::fs::read(path).map_err(|source| BvhError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    parse_str(&text, &path.display().to_string())
}

/// Parses a number that must be finite.
pub(crate) fn parse_finite_f32(token: &str) -> Result<f32, ParseErrorKind> {
    match token.parse::<f32>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(ParseErrorKind::NonFinite {
            token: token.to_owned(),
        }),
        Err(_) => Err(ParseErrorKind::BadNumber {
            token: token.to_owned(),
        }),
    }
}
