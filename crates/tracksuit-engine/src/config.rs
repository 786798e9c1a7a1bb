//! [`EngineConfig`]: the engine's settings.

use tracksuit_features::WINDOW_FRAMES;

use crate::EngineError;

/// The engine's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineConfig {
    /// Output delay in frames, 1 (newest, fastest) ..= 10 (most context, smoothest).
    pub delay: usize,
    /// Model frame rate (the models were trained at 30 fps).
    pub model_rate_hz: f64,
    /// Run the hand model (when one is loaded).
    pub hands: bool,
    /// A tracker moving farther than this between two model frames is rejected as a glitch.
    pub max_jump_m: f32,
    /// How long a lost tracker's last pose is held (relative to the pelvis) before it is
    /// reported missing; it keeps being posed from that hold.
    pub hold_secs: f32,
}

impl Default for EngineConfig {
    fn default() -> Self {
        Self { delay: 1, model_rate_hz: 30.0, hands: true, max_jump_m: 0.5, hold_secs: 0.5 }
    }
}

impl EngineConfig {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), EngineError> {
        if !(1..=WINDOW_FRAMES).contains(&self.delay) {
            return Err(EngineError::Config(format!("delay must be 1..={WINDOW_FRAMES}, got {}", self.delay)));
        }
        if !(self.model_rate_hz.is_finite() && self.model_rate_hz > 0.0 && self.model_rate_hz <= 1000.0) {
            return Err(EngineError::Config(format!("model rate must be in (0, 1000] Hz, got {}", self.model_rate_hz)));
        }
        if !(self.max_jump_m.is_finite() && self.max_jump_m > 0.0) || !(self.hold_secs.is_finite() && self.hold_secs >= 0.0) {
            return Err(EngineError::Config("max jump and hold time must be finite and positive".into()));
        }
        Ok(())
    }
}
