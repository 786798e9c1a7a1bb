//! [`FrameSink`]: where the engine's posed frames go (VMC over OSC; others may follow).

use tracksuit_engine::EngineFrame;
use tracksuit_math::Skeleton;

use crate::LiveError;

/// A receiver of posed frames, one call per engine frame.
pub trait FrameSink: Send {
    /// What status lines call it, e.g. "VMC to 127.0.0.1:39540".
    fn name(&self) -> &str;

    /// Sends one frame of the character posed on `skeleton` (the engine's body, calibrated or
    /// not). An error is counted by the caller and the next frame is sent regardless.
    fn send(&mut self, frame: &EngineFrame, skeleton: &Skeleton) -> Result<(), LiveError>;
}
