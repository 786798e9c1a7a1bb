//! Tracker roles, samples, tracker log files and fixed-rate resampling.
//!
//! tracksuit reconstructs full-body motion from six VR trackers (head,
//! pelvis, wrists, ankles). This crate holds the tracker-side data types
//! ([`TrackerRole`], [`TrackerPose`], [`TrackerSample`], [`TrackerFrame`]),
//! the streaming tracker log reader and atomic writer (format spec in
//! `docs/tracker-log.md`), a streaming [`Resampler`] from irregular ~90 Hz
//! samples to fixed-rate frames, and noise/offset helpers for augmentation.
//!
//! Units: metres, seconds, radians; world space is +Y up, right-handed.

#![warn(missing_docs)]

mod error;
mod filter;
mod frame;
mod limits;
mod noise;
mod offset;
mod pose;
mod reader;
mod resampler;
mod role;
mod row;
mod sample;
mod timeline;
mod units;
mod writer;

pub use error::{HeaderError, RowError, TrackerLogError};
pub use filter::{OneEuroParams, POSITION_FILTER, ROTATION_FILTER, TrackerFilter};
pub use frame::TrackerFrame;
pub use limits::{
    MAX_ABS_TIME_SECS, MAX_LINE_BYTES, MAX_POSITION_M, MAX_SKIPPED_LINE_BYTES, MAX_TIME_GAP_SECS,
    MAX_TIME_SPAN_SECS,
};
pub use noise::TrackerNoise;
pub use offset::TrackerOffset;
pub use pose::TrackerPose;
pub use reader::{MAX_SKIP_REASONS, ReadMode, TrackerLogReader};
pub use resampler::{DEFAULT_MAX_GAP_SECS, ResampleError, Resampler, ResamplerConfig, resample};
pub use role::{TrackerRole, UnknownRoleError};
pub use sample::TrackerSample;
pub use units::{COLUMN_HEADER, COLUMNS, FORMAT_LINE, LogUnits, UNITS_LINE};
pub use writer::TrackerLogWriter;
