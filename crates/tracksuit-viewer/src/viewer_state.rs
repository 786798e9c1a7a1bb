//! [`ViewerState`]: what the user set in the viewer (delay, toggles, playback, simulator,
//! camera, overlays), and the engine commands each change sends. No drawing here, so it is
//! tested without a window.

use tracksuit_engine::EngineConfig;

use crate::camera::OrbitCamera;
use crate::engine_worker::Command;
use crate::setup::BodyModelChoice;
use crate::simulator::SimulatorSettings;

/// Seconds a tracker's "drop" button silences it.
pub const DROP_SECS: f64 = 1.5;

/// Everything the user controls.
#[derive(Debug, Clone)]
pub struct ViewerState {
    /// The engine's settings (delay, IK, hands, filter).
    pub config: EngineConfig,
    /// The simulated trackers' noise and offsets.
    pub simulator: SimulatorSettings,
    /// Whether the clip plays.
    pub playing: bool,
    /// Playback speed.
    pub speed: f32,
    /// Loop the clip at its end.
    pub looping: bool,
    /// Draw the clip's true pose as a ghost.
    pub show_truth: bool,
    /// Run the IK-only engine beside the network and draw it as a second ghost.
    pub show_ik_only: bool,
    /// The network's body model.
    pub body_model: BodyModelChoice,
    /// The per-stage latency plot under the viewport.
    pub show_latency_plot: bool,
    /// Draw the tracker devices and their axes.
    pub show_trackers: bool,
    /// Draw the reconstructed body (off: the floor and the trackers only).
    pub show_body: bool,
    /// The keyboard help overlay.
    pub show_help: bool,
    /// Keep the camera over the character as it moves.
    pub follow: bool,
    /// The viewport's camera.
    pub camera: OrbitCamera,
}

impl ViewerState {
    /// The engine's defaults at `config`, the simulator's noisy trackers, playing.
    pub fn new(config: EngineConfig) -> Self {
        Self {
            config,
            simulator: SimulatorSettings::default(),
            playing: true,
            speed: 1.0,
            looping: true,
            show_truth: true,
            show_ik_only: false,
            body_model: BodyModelChoice::Int8,
            show_latency_plot: false,
            show_trackers: true,
            show_body: true,
            show_help: false,
            follow: true,
            camera: OrbitCamera::default(),
        }
    }

    /// Sets the delay (clamped to 1..10 frames); the command that applies it.
    pub fn set_delay(&mut self, delay: usize) -> Command {
        self.config.delay = delay.clamp(1, 10);
        Command::SetConfig(self.config.clone())
    }

    /// One frame more (`up`) or less of delay.
    pub fn nudge_delay(&mut self, up: bool) -> Command {
        let delay = if up {
            self.config.delay + 1
        } else {
            self.config.delay.saturating_sub(1)
        };
        self.set_delay(delay)
    }

    /// Plays or pauses.
    pub fn toggle_playing(&mut self) -> Command {
        self.playing = !self.playing;
        Command::SetPlaying(self.playing)
    }

    /// The delay in milliseconds at the engine's model rate.
    pub fn delay_ms(&self) -> f64 {
        self.config.delay as f64 * 1000.0 / self.config.model_rate_hz
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delay_stays_within_one_to_ten_frames_and_goes_to_the_engine() {
        let mut state = ViewerState::new(EngineConfig::default());
        state.set_delay(1);
        assert!(matches!(state.nudge_delay(false), Command::SetConfig(c) if c.delay == 1));
        for _ in 0..20 {
            state.nudge_delay(true);
        }
        assert_eq!(state.config.delay, 10);
        assert!((state.delay_ms() - 10.0 * 1000.0 / 30.0).abs() < 1e-9);
        assert!(matches!(state.set_delay(0), Command::SetConfig(c) if c.delay == 1));
    }

    #[test]
    fn play_pause_flips_and_says_so() {
        let mut state = ViewerState::new(EngineConfig::default());
        assert!(matches!(state.toggle_playing(), Command::SetPlaying(false)));
        assert!(matches!(state.toggle_playing(), Command::SetPlaying(true)));
    }
}
