//! Live tracker input and live character output: sources of tracker readings (VMC over OSC,
//! HID devices, a tracker log replayed at its recorded timing) behind one trait
//! ([`TrackerSource`]), sinks of posed frames ([`FrameSink`]: VMC over OSC), recording a live
//! source to a tracker log, and the engine on its own thread between them ([`LiveServer`]).
//!
//! Coordinates: VMC speaks Unity's left-handed, Y-up metres; [`unity`] converts to and from
//! ours (right-handed, Y-up, the character facing +Z with its left toward +X).

pub mod bounded_queue;
pub mod error;
pub mod hid_axes;
pub mod hid_devices;
pub mod hid_field;
pub mod hid_profile;
pub mod hid_profile_error;
pub mod hid_report;
pub mod hid_source;
pub mod latency_histogram;
pub mod live_calibration;
pub mod live_server;
pub mod log_replay;
pub mod recorder;
pub mod role_map;
pub mod sink;
pub mod source;
pub mod unity;
pub mod vmc_bones;
pub mod vmc_decode;
pub mod vmc_sink;
pub mod vmc_source;

pub use bounded_queue::BoundedQueue;
pub use error::LiveError;
pub use hid_axes::Axes;
pub use hid_devices::{HidDeviceSummary, list_hid_devices, permission_hint};
pub use hid_field::{Endian, Field, FieldType};
pub use hid_profile::{HidProfile, TrackerLayout};
pub use hid_profile_error::HidProfileError;
pub use hid_report::{PoseRefused, ReportError};
pub use hid_source::{HidSource, decode_arrival};
pub use latency_histogram::LatencyHistogram;
pub use live_calibration::{LiveBodyStatus, LiveCalibration, LiveCalibrationOptions};
pub use live_server::{LiveServer, LiveServerHandle, LiveStatus};
pub use log_replay::LogReplay;
pub use recorder::Recorder;
pub use role_map::{RoleMap, auto_assign};
pub use sink::FrameSink;
pub use source::{Arrival, SourceStats, TrackerSource};
pub use vmc_bones::{VMC_BONES, vmc_bone_name};
pub use vmc_decode::{VmcDevice, VmcReading, decode_vmc_packet};
pub use vmc_sink::{DEFAULT_VMC_OUT, VmcSink};
pub use vmc_source::{DEFAULT_VMC_IN_PORT, SeenDevice, VmcSource, VmcSourceConfig, parse_vmc_in};
