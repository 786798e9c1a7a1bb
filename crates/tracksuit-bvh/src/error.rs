//! [`BvhError`]: everything that can go wrong reading, building or writing a BVH.

use std::fmt;
use std::path::PathBuf;

use tracksuit_fs::encoding::TextEncodingProblem;
use tracksuit_fs::escape::Escaped;

use crate::limits::{
    MAX_ABS_VALUE, MAX_FILE_BYTES, MAX_FRAME_TIME_SECS, MAX_FRAMES, MAX_JOINTS, MAX_TOKEN_BYTES,
    MIN_FRAME_TIME_SECS,
};

/// Error from reading, parsing, building or writing a BVH.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The text is not valid BVH; `line` is 1-based.
    ///
    /// Displays as `"walk.bvh:57: expected 6 channel values, found 5"`.
    #[error("{}:{line}: {kind}", Escaped(.source_name))]
    Parse {
        /// The file name (or other label) given to the parser.
        source_name: String,
        /// 1-based line number where the problem was found.
        line: usize,
        /// What was wrong.
        kind: ParseErrorKind,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", Escaped(&path.display().to_string()))]
    Io {
        /// The file that could not be read or written.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// In-memory data cannot form a valid BVH.
    #[error("invalid BVH data: {0}")]
    Invalid(InvalidBvhKind),
}

/// What was wrong with BVH text (see [`BvhError::Parse`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseErrorKind {
    /// The text holds nothing but whitespace.
    #[error("empty file")]
    EmptyFile,
    /// The text ended inside the `HIERARCHY` section.
    #[error("file ended inside HIERARCHY, expected {expected}")]
    TruncatedHierarchy {
        /// What the parser was waiting for.
        expected: &'static str,
    },
    /// The hierarchy ended without a `MOTION` section.
    #[error("missing MOTION section")]
    MissingMotion,
    /// The text ended before the motion header (`Frames:` / `Frame Time:`) was complete.
    #[error("file ended before `{expected}` line")]
    TruncatedMotionHeader {
        /// The header line that is missing.
        expected: &'static str,
    },
    /// The text ended with fewer frame lines than `Frames:` says.
    #[error("file ended after {found} of {expected} frames")]
    MissingFrames {
        /// Frame count from the `Frames:` line.
        expected: usize,
        /// Frame lines actually present.
        found: usize,
    },
    /// There are more non-blank lines after the motion than `Frames:` says.
    #[error("more frame lines than `Frames: {expected}`")]
    ExtraFrames {
        /// Frame count from the `Frames:` line.
        expected: usize,
    },
    /// A frame line has the wrong number of values.
    #[error("expected {expected} channel values, found {found}")]
    WrongValueCount {
        /// Total channel count of the hierarchy.
        expected: usize,
        /// Values on the line.
        found: usize,
    },
    /// A number parsed but is NaN or infinite.
    #[error("non-finite number `{}`", Quoted(.token))]
    NonFinite {
        /// The offending text.
        token: String,
    },
    /// A number could not be parsed.
    #[error("unparsable number `{}`", Quoted(.token))]
    BadNumber {
        /// The offending text.
        token: String,
    },
    /// A word inside `HIERARCHY` that is not a BVH keyword.
    #[error("unknown keyword `{}` in HIERARCHY", Quoted(.keyword))]
    UnknownKeyword {
        /// The offending word.
        keyword: String,
    },
    /// A `CHANNELS` count that is not 0..=6 or does not match the channels listed on the line.
    #[error("bad CHANNELS count `{}` ({listed} channels listed)", Quoted(.declared))]
    BadChannelCount {
        /// The count as written.
        declared: String,
        /// How many channel names follow it on the line.
        listed: usize,
    },
    /// A channel name that is not one of the six BVH channels.
    #[error("unknown channel `{}`", Quoted(.name))]
    UnknownChannel {
        /// The offending name.
        name: String,
    },
    /// The same channel listed twice for one joint.
    #[error("channel {name} listed twice")]
    DuplicateChannel {
        /// The repeated channel.
        name: &'static str,
    },
    /// A `{` / `}` without its partner.
    #[error("unbalanced braces: {}", Quoted(.detail))]
    UnbalancedBraces {
        /// What was unbalanced.
        detail: String,
    },
    /// A joint block without an `OFFSET` line.
    #[error("joint `{}` has no OFFSET", Quoted(.joint))]
    MissingOffset {
        /// The joint's name (`End Site` for an end site).
        joint: String,
    },
    /// A field given twice in one block (`OFFSET`, `CHANNELS` or `End Site`).
    #[error("duplicate {field}")]
    DuplicateField {
        /// The repeated field.
        field: &'static str,
    },
    /// Something other than what the grammar allows here.
    #[error("expected {expected}, found `{}`", Quoted(.found))]
    Unexpected {
        /// What the grammar allows.
        expected: &'static str,
        /// What was there.
        found: String,
    },
    /// `Frame Time:` is outside [`MIN_FRAME_TIME_SECS`] ..= [`MAX_FRAME_TIME_SECS`].
    #[error(
        "frame time must be between {} and {} s, found {}",
        Number(MIN_FRAME_TIME_SECS), Number(MAX_FRAME_TIME_SECS), Number(*.value)
    )]
    BadFrameTime {
        /// The value read, seconds.
        value: f64,
    },
    /// A finite number beyond [`MAX_ABS_VALUE`] (an offset or a channel value).
    #[error("number `{}` is beyond the accepted ±{} (offsets and channel values)", Quoted(.token), Number(MAX_ABS_VALUE.into()))]
    ValueOutOfRange {
        /// The offending text.
        token: String,
    },
    /// A second `ROOT` block: a BVH holds one skeleton.
    #[error("a second ROOT: a BVH file holds one skeleton (one ROOT)")]
    SecondRoot,
    /// A joint with the name of an earlier one: joints are found by name (retargeting, the
    /// tracker mapping), so two of one name would be ambiguous.
    #[error("a second joint named `{}`: joint names must be unique", Quoted(.name))]
    DuplicateJointName {
        /// The repeated name (at most [`MAX_TOKEN_BYTES`] bytes).
        name: String,
    },
    /// More joints than [`MAX_JOINTS`].
    #[error("more than {MAX_JOINTS} joints")]
    TooManyJoints,
    /// `Frames:` is beyond [`MAX_FRAMES`].
    #[error("Frames: {found} is more than the {MAX_FRAMES} frames accepted")]
    TooManyFrames {
        /// The frame count read.
        found: u64,
    },
    /// A word longer than [`MAX_TOKEN_BYTES`].
    #[error("a word of more than {MAX_TOKEN_BYTES} bytes: `{}`", Quoted(.token))]
    TokenTooLong {
        /// The word (cut to the limit).
        token: String,
    },
    /// The file is larger than [`MAX_FILE_BYTES`].
    #[error("the file is larger than {MAX_FILE_BYTES} bytes")]
    FileTooLarge,
    /// The text is UTF-16, binary or has CR-only line endings (see [`tracksuit_fs::encoding::sniff`]).
    #[error("{0}")]
    Encoding(TextEncodingProblem),
}

/// Text from a file quoted in a message: at most 60 characters, control characters escaped.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quoted<'a>(pub &'a str);

impl fmt::Display for Quoted<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const MAX_CHARS: usize = 60;
        match self.0.char_indices().nth(MAX_CHARS) {
            None => write!(f, "{}", Escaped(self.0)),
            Some((end, _)) => write!(f, "{}...", Escaped(self.0.get(..end).unwrap_or_default())),
        }
    }
}

/// A number shown so that it is recognisable: plain for everyday magnitudes, `1e-300` style
/// for huge and tiny ones (never `0` for 1e-300).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Number(pub f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude != 0.0 && !(1e-4..1e9).contains(&magnitude) {
            write!(f, "{:e}", self.0)
        } else {
            let text = format!("{:.6}", self.0);
            f.write_str(text.trim_end_matches('0').trim_end_matches('.'))
        }
    }
}

/// Why in-memory data cannot form a valid BVH (see [`BvhError::Invalid`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InvalidBvhKind {
    /// A frame of local transforms has a different length than the joint list.
    #[error("frame {frame} has {found} transforms for {expected} joints")]
    FrameJointCount {
        /// 0-based frame index.
        frame: usize,
        /// Number of joints.
        expected: usize,
        /// Number of transforms given.
        found: usize,
    },
    /// A transform produced a NaN or infinite channel value.
    #[error("frame {frame}, joint `{}`: non-finite transform", Quoted(.joint))]
    NonFiniteTransform {
        /// 0-based frame index.
        frame: usize,
        /// The joint's name.
        joint: String,
    },
    /// A joint's parent is not an earlier joint.
    #[error("joint {joint} has parent {parent}, which is not an earlier joint")]
    BadParent {
        /// Index of the joint.
        joint: usize,
        /// Its parent index.
        parent: usize,
    },
    /// `values.len()` is not `frame_count * channel_count()`.
    #[error("{found} values for {frame_count} frames of {channel_count} channels")]
    ValueCount {
        /// The frame count.
        frame_count: usize,
        /// The channel count.
        channel_count: usize,
        /// The number of values held.
        found: usize,
    },
    /// The frame time is not a positive finite number.
    #[error("frame time must be positive, found {}", Number(f64::from(*.value)))]
    BadFrameTime {
        /// The value held.
        value: f32,
    },
    /// A channel value or offset is NaN or infinite.
    #[error("non-finite number in {}", Quoted(.place))]
    NonFinite {
        /// Where: `joint <name> OFFSET` or `frame <f>, value <i>`.
        place: String,
    },
}
