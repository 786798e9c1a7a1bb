//! The tracksuit desktop viewer (`tracksuit view`): the live character reconstructed from six
//! trackers, the trackers themselves, and the controls the method is about (the delay slider,
//! IK, hands, the tracker filter), over a source of tracker readings ([`TimelineSource`]): the
//! simulator, in which any motion clip (the embedded sample by default) drives virtual trackers
//! with the noise, offsets and dropouts the user sets, beside the clip's true pose as a ghost,
//! or a tracker log replayed at its recorded timing, or live trackers (VMC over OSC: [`LiveFeed`]
//! over a `tracksuit-live` source).
//!
//! The library holds the app's state and logic ([`ViewerState`], [`Playback`], [`OrbitCamera`],
//! [`Simulator`], the engine thread [`EngineWorker`]) and its drawing ([`ViewerApp`], the
//! wgpu scene of [`renderer`]); the `tracksuit-viewer` binary is a thin `main` over it, and
//! `tracksuit view` starts that binary, so the headless CLI builds with no egui or wgpu.

pub mod app;
pub mod camera;
pub mod engine_worker;
pub mod live_feed;
pub mod playback;
pub mod renderer;
pub mod replay;
pub mod scene_builder;
pub mod screenshot;
pub mod setup;
pub mod simulator;
pub mod timeline_source;
pub mod viewer_state;

pub use app::ViewerApp;
pub use camera::OrbitCamera;
pub use engine_worker::{Command, EngineWorker, Snapshot};
pub use live_feed::LiveFeed;
pub use playback::Playback;
pub use replay::Replay;
pub use screenshot::ScreenshotPlan;
pub use setup::{SourceChoice, ViewerSetup, prepare};
pub use simulator::{Simulator, SimulatorSettings};
pub use timeline_source::{Dropouts, TimelineSource};
pub use viewer_state::ViewerState;
