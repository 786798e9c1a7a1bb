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
pub mod role_map;
pub mod source;
pub mod unity;

pub use bounded_queue::BoundedQueue;
pub use error::LiveError;
pub use hid_axes::Axes;
pub use hid_devices::{HidDeviceSummary, list_hid_devices, permission_hint};
pub use hid_field::{Endian, Field, FieldType};
pub use hid_profile::{HidProfile, TrackerLayout};
pub use hid_profile_error::HidProfileError;
pub use hid_report::{PoseRefused, ReportError};
pub use hid_source::{HidSource, decode_arrival};
pub use role_map::{RoleMap, auto_assign};
pub use source::{Arrival, SourceStats, TrackerSource};
