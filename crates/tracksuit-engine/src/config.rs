//! [`EngineConfig`]: the engine's settings.

use tracksuit_features::WINDOW_FRAMES;
use tracksuit_ik::KneeDamping;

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
    /// Smooth the trackers with the One Euro filter before everything else uses them.
    pub filter: bool,
    /// After the networks, re-solve the legs so the feet reach the ankle trackers (METHOD.md).
    pub foot_ik: bool,
    /// Hold each ankle target still while its foot is planted (low and slow), so the foot IK
    /// does not make a standing foot slide with tracker noise (`FootLock`).
    pub foot_lock: bool,
    /// Also re-solve the arms so the hands reach the wrist trackers (on: measured on noisy
    /// trackers it lowers MPJPE 2.79 -> 2.56 cm and raises MPJRE 3.75 -> 5.67 degrees).
    pub wrist_ik: bool,
    /// Let the trunk and shoulders reach for the trackers before the limbs are solved: the
    /// trunk (spine, chest, neck) bends so the head joint meets the head tracker and takes its
    /// rotation, and with `wrist_ik` a shoulder swings (at most 20 degrees) when its wrist
    /// tracker is beyond the arm's length. Off by default (the engine the evaluation measured);
    /// `tracksuit serve` and the viewer turn it on, for an avatar whose head is where the
    /// headset is and whose hands are on the controllers.
    pub reach_ik: bool,
    /// How the foot IK damps the knee (METHOD.md eq. 4-6). `StraighteningOnly` (the default)
    /// damps the knee only as it straightens, so the knee never snaps straight but may bend
    /// freely toward a lower tracker; `Integral` applies eq. 4 to either direction.
    pub knee_damping: KneeDamping,
    /// A tracker moving farther than this between two model frames is rejected as a glitch.
    pub max_jump_m: f32,
    /// How long a lost tracker's last pose is held (relative to the pelvis) before it is
    /// reported missing; it keeps being posed from that hold.
    pub hold_secs: f32,
}

impl Default for EngineConfig {
    fn default() -> Self {
        Self {
            delay: 1,
            model_rate_hz: 30.0,
            hands: true,
            filter: true,
            foot_ik: true,
            foot_lock: true,
            wrist_ik: true,
            reach_ik: false,
            knee_damping: KneeDamping::StraighteningOnly,
            max_jump_m: 0.5,
            hold_secs: 0.5,
        }
    }
}

impl EngineConfig {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), EngineError> {
        if !(1..=WINDOW_FRAMES).contains(&self.delay) {
            return Err(EngineError::Config(format!(
                "delay must be 1..={WINDOW_FRAMES}, got {}",
                self.delay
            )));
        }
        if !(self.model_rate_hz.is_finite()
            && self.model_rate_hz > 0.0
            && self.model_rate_hz <= 1000.0)
        {
            return Err(EngineError::Config(format!(
                "model rate must be in (0, 1000] Hz, got {}",
                self.model_rate_hz
            )));
        }
        let jump_ok = self.max_jump_m.is_finite() && self.max_jump_m > 0.0;
        let hold_ok = self.hold_secs.is_finite() && self.hold_secs >= 0.0;
        if !(jump_ok && hold_ok) {
            return Err(EngineError::Config(
                "max jump and hold time must be finite and positive".into(),
            ));
        }
        Ok(())
    }
}
