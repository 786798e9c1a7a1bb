//! [`BvhError`]: everything that can go wrong reading, building or writing a BVH.

use std::path::PathBuf;

/// Error from reading, parsing, building or writing a BVH.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The text is not valid BVH; `line` is 1-based.
    ///
    /// Displays as `"walk.bvh:57: expected 6 channel values, found 5"`.
    #[error("{source_name}:{line}: {kind}")]
    Parse {
        /// The file name (or other label) given to the parser.
        source_name: String,
        /// 1-based line number where the problem was found.
        line: usize,
        /// What was wrong.
        kind: ParseErrorKind,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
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
    #[error("non-finite number `{token}`")]
    NonFinite {
        /// The offending text.
        token: String,
    },
    /// A number could not be parsed.
    #[error("unparsable number `{token}`")]
    BadNumber {
        /// The offending text.
        token: String,
    },
    /// A word inside `HIERARCHY` that is not a BVH keyword.
    #[error("unknown keyword `{keyword}` in HIERARCHY")]
    UnknownKeyword {
        /// The offending word.
        keyword: String,
    },
    /// A `CHANNELS` count that is not 0..=6 or does not match the channels listed on the line.
    #[error("bad CHANNELS count `{declared}` ({listed} channels listed)")]
    BadChannelCount {
        /// The count as written.
        declared: String,
        /// How many channel names follow it on the line.
        listed: usize,
    },
    /// A channel name that is not one of the six BVH channels.
    #[error("unknown channel `{name}`")]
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
    #[error("unbalanced braces: {detail}")]
    UnbalancedBraces {
        /// What was unbalanced.
        detail: String,
    },
    /// A joint block without an `OFFSET` line.
    #[error("joint `{joint}` has no OFFSET")]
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
    #[error("expected {expected}, found `{found}`")]
    Unexpected {
        /// What the grammar allows.
        expected: &'static str,
        /// What was there.
        found: String,
    },
    /// `Frame Time:` is not a positive finite number.
    #[error("frame time must be positive, found {value}")]
    BadFrameTime {
        /// The value read.
        value: f32,
    },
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
    #[error("frame {frame}, joint `{joint}`: non-finite transform")]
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
    #[error("frame time must be positive, found {value}")]
    BadFrameTime {
        /// The value held.
        value: f32,
    },
    /// A channel value or offset is NaN or infinite.
    #[error("non-finite number in {place}")]
    NonFinite {
        /// Where: `joint <name> OFFSET` or `frame <f>, value <i>`.
        place: String,
    },
}
