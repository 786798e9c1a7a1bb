//! Live tracker input and live character output: sources of tracker readings (VMC over OSC,
//! HID devices, a tracker log replayed at its recorded timing) behind one trait
//! ([`TrackerSource`]), sinks of posed frames ([`FrameSink`]: VMC over OSC), recording a live
//! source to a tracker log, and the engine on its own thread between them ([`LiveServer`]).
//!
//! Coordinates: VMC speaks Unity's left-handed, Y-up metres; [`unity`] converts to and from
//! ours (right-handed, Y-up, the character facing +Z with its left toward +X).

pub mod bounded_queue;
pub mod error;
pub mod role_map;
pub mod source;
pub mod unity;

pub use bounded_queue::BoundedQueue;
pub use error::LiveError;
pub use role_map::{RoleMap, auto_assign};
pub use source::{Arrival, SourceStats, TrackerSource};
