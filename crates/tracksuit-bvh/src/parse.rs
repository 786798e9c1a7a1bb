//! [`parse_str`], [`parse_bytes`] and [`read_file`]: BVH text to [`Bvh`].

use std::io::Read;
use std::path::Path;

use tracksuit_fs::encoding::{SNIFF_BYTES, sniff, strip_utf8_bom};

use crate::bvh::Bvh;
use crate::error::{BvhError, ParseErrorKind};
use crate::hierarchy::HierarchyParser;
use crate::limits::{MAX_ABS_VALUE, MAX_FILE_BYTES, MAX_TOKEN_BYTES};
use crate::motion::MotionParser;

/// Parses BVH text; `source_name` (usually the file name) prefixes error messages.
///
/// Accepts `\n` or `\r\n` line endings, any ASCII whitespace between tokens, blank lines, a
/// leading byte-order mark, case-insensitive keywords, `{` on the joint-name line, joint names
/// with spaces or `:`, and `Frames: 0`. Every frame must be on one line. Refuses, with a clear
/// error, a second `ROOT`, NUL-interleaved UTF-16, binary text, CR-only line endings, and
/// anything beyond the bounds of `crate::limits` (text size, word length, joints, frames, frame
/// time, value magnitude). Errors carry the 1-based line number, e.g.
/// `walk.bvh:57: expected 6 channel values, found 5`, with quoted text escaped.
pub fn parse_str(text: &str, source_name: &str) -> Result<Bvh, BvhError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    check_size_and_encoding(text.as_bytes(), source_name)?;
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

/// Parses BVH bytes: a UTF-16 byte-order mark is named as such, other bytes that are not UTF-8
/// are replaced (old exporters write Latin-1 joint names), then as [`parse_str`].
pub fn parse_bytes(bytes: &[u8], source_name: &str) -> Result<Bvh, BvhError> {
    check_size_and_encoding(bytes, source_name)?;
    parse_str(&String::from_utf8_lossy(bytes), source_name)
}

/// Reads and parses a BVH file (at most [`MAX_FILE_BYTES`], so a device like `/dev/zero` ends
/// with an error); errors name the file.
pub fn read_file(path: &Path) -> Result<Bvh, BvhError> {
    let io_error = |source| BvhError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io_error)?;
    let name = path.display().to_string();
    let size = file.metadata().map_err(io_error)?.len();
    if size > MAX_FILE_BYTES as u64 {
        return Err(BvhError::Parse {
            source_name: name,
            line: 1,
            kind: ParseErrorKind::FileTooLarge,
        });
    }
    let mut bytes = Vec::new();
    // The start first, so that a binary file or device is refused before it is read on.
    (&mut file)
        .take(SNIFF_BYTES as u64)
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    check_size_and_encoding(&bytes, &name)?;
    let rest_limit = (MAX_FILE_BYTES + 1).saturating_sub(bytes.len()) as u64;
    file.take(rest_limit)
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    parse_bytes(&bytes, &name)
}

/// Refuses text over [`MAX_FILE_BYTES`] and text that is UTF-16, binary or CR-only.
fn check_size_and_encoding(bytes: &[u8], source_name: &str) -> Result<(), BvhError> {
    let kind = if bytes.len() > MAX_FILE_BYTES {
        Some(ParseErrorKind::FileTooLarge)
    } else {
        sniff(strip_utf8_bom(bytes)).map(ParseErrorKind::Encoding)
    };
    match kind {
        Some(kind) => Err(BvhError::Parse {
            source_name: source_name.to_owned(),
            line: 1,
            kind,
        }),
        None => Ok(()),
    }
}

/// Parses a number that must be finite and within [`MAX_ABS_VALUE`].
pub(crate) fn parse_finite_f32(token: &str) -> Result<f32, ParseErrorKind> {
    match token.parse::<f32>() {
        Ok(value) if value.abs() <= MAX_ABS_VALUE => Ok(value),
        Ok(value) if value.is_finite() => Err(ParseErrorKind::ValueOutOfRange {
            token: token.to_owned(),
        }),
        Ok(_) => Err(ParseErrorKind::NonFinite {
            token: token.to_owned(),
        }),
        Err(_) => Err(ParseErrorKind::BadNumber {
            token: bounded(token),
        }),
    }
}

/// `token` cut to [`MAX_TOKEN_BYTES`] (at a character boundary), for keeping in an error.
pub(crate) fn bounded(token: &str) -> String {
    let mut end = token.len().min(MAX_TOKEN_BYTES);
    while !token.is_char_boundary(end) {
        end -= 1;
    }
    token.get(..end).unwrap_or_default().to_owned()
}
