//! [`SmoothDelay`]: a delay the user may change between any two frames without a glitch.

use tracksuit_features::WINDOW_FRAMES;

/// Largest change of the effective delay per output frame. The shown time then runs at
/// half or one and a half speed while the delay moves: a gentle time warp, never a jump.
pub const DELAY_STEP_PER_FRAME: f32 = 0.5;

/// The delay asked for and the (fractional) delay in effect, which follows it smoothly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothDelay {
    target: usize,
    effective: f32,
}

impl SmoothDelay {
    /// Starts at `delay` (clamped to 1..=10).
    pub fn new(delay: usize) -> Self {
        let target = delay.clamp(1, WINDOW_FRAMES);
        Self {
            target,
            effective: target as f32,
        }
    }

    /// Asks for a new delay (clamped to 1..=10); it takes effect gradually.
    pub fn set(&mut self, delay: usize) {
        self.target = delay.clamp(1, WINDOW_FRAMES);
    }

    /// The delay asked for.
    pub fn target(&self) -> usize {
        self.target
    }

    /// The delay in effect this frame (fractional while moving).
    pub fn effective(&self) -> f32 {
        self.effective
    }

    /// Moves the effective delay one step toward the target; call once per output frame.
    pub fn step(&mut self) -> f32 {
        let goal = self.target as f32;
        let change = (goal - self.effective).clamp(-DELAY_STEP_PER_FRAME, DELAY_STEP_PER_FRAME);
        self.effective += change;
        self.effective
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_half_a_frame_per_frame_and_stops_on_target() {
        let mut d = SmoothDelay::new(1);
        d.set(3);
        let steps: Vec<f32> = (0..6).map(|_| d.step()).collect();
        assert_eq!(steps, vec![1.5, 2.0, 2.5, 3.0, 3.0, 3.0]);
        d.set(99);
        assert_eq!(d.target(), 10);
        d.set(0);
        assert_eq!(d.target(), 1);
    }

    #[test]
    fn shown_time_never_jumps() {
        // Shown frame time = newest time - (delay - 1): it must advance by 0.5..=1.5 frames.
        let mut d = SmoothDelay::new(1);
        let mut last_shown = 0.0 - (d.effective() - 1.0);
        for frame in 1..60 {
            if frame == 10 {
                d.set(10);
            }
            if frame == 40 {
                d.set(2);
            }
            let shown = frame as f32 - (d.step() - 1.0);
            let advance = shown - last_shown;
            assert!(
                (0.5..=1.5).contains(&advance),
                "frame {frame}: advanced {advance}"
            );
            last_shown = shown;
        }
    }
}
