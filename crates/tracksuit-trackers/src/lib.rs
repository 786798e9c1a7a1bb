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
mod noise;
mod offset;
mod pose;
mod reader;
mod resampler;
mod role;
mod row;
mod sample;
mod units;
mod writer;

pub use error::{HeaderError, RowError, TrackerLogError};
pub use filter::{OneEuroParams, TrackerFilter, POSITION_FILTER, ROTATION_FILTER};
pub use frame::TrackerFrame;
pub use noise::TrackerNoise;
pub use offset::TrackerOffset;
pub use pose::TrackerPose;
pub use reader::{MAX_LINE_BYTES, MAX_SKIP_REASONS, ReadMode, TrackerLogReader};
pub use resampler::{DEFAULT_MAX_GAP_SECS, ResampleError, Resampler, ResamplerConfig, resample};
pub use role::{TrackerRole, UnknownRoleError};
pub use sample::TrackerSample;
pub use units::{COLUMN_HEADER, COLUMNS, FORMAT_LINE, LogUnits, UNITS_LINE};
pub use writer::TrackerLogWriter;
