//! [`FeatureWindow`]: the last ten frames of features, the body model's input.

use crate::FRAME_FEATURES;

/// Frames per window (`w` in the paper).
pub const WINDOW_FRAMES: usize = 10;

/// Numbers per window: the network input.
pub const WINDOW_FEATURES: usize = WINDOW_FRAMES * FRAME_FEATURES;

/// A ring of the last [`WINDOW_FRAMES`] frame features.
#[derive(Debug, Clone)]
pub struct FeatureWindow {
    frames: [[f32; FRAME_FEATURES]; WINDOW_FRAMES],
    /// Index of the slot the next frame goes into.
    next: usize,
    len: usize,
}

impl Default for FeatureWindow {
    fn default() -> Self {
        Self {
            frames: [[0.0; FRAME_FEATURES]; WINDOW_FRAMES],
            next: 0,
            len: 0,
        }
    }
}

impl FeatureWindow {
    /// An empty window.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the newest frame, dropping the oldest once full.
    pub fn push(&mut self, features: &[f32; FRAME_FEATURES]) {
        self.frames[self.next] = *features;
        self.next = (self.next + 1) % WINDOW_FRAMES;
        self.len = (self.len + 1).min(WINDOW_FRAMES);
    }

    /// Frames held (at most [`WINDOW_FRAMES`]).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True once ten frames are held.
    pub fn is_full(&self) -> bool {
        self.len == WINDOW_FRAMES
    }

    /// Forgets every frame.
    pub fn clear(&mut self) {
        self.len = 0;
        self.next = 0;
    }

    /// Writes the window, oldest frame first, into `out` (length [`WINDOW_FEATURES`]).
    /// Before the window is full, the oldest frame held is repeated in front.
    pub fn write_to(&self, out: &mut [f32; WINDOW_FEATURES]) {
        let oldest = (self.next + WINDOW_FRAMES - self.len.max(1)) % WINDOW_FRAMES;
        let missing = WINDOW_FRAMES - self.len.max(1);
        for k in 0..WINDOW_FRAMES {
            let held = k.saturating_sub(missing);
            let slot = (oldest + held) % WINDOW_FRAMES;
            out[k * FRAME_FEATURES..(k + 1) * FRAME_FEATURES].copy_from_slice(&self.frames[slot]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(v: f32) -> [f32; FRAME_FEATURES] {
        [v; FRAME_FEATURES]
    }

    #[test]
    fn keeps_last_ten_oldest_first() {
        let mut w = FeatureWindow::new();
        for i in 0..13 {
            w.push(&frame(i as f32));
        }
        assert!(w.is_full());
        let mut out = [0.0; WINDOW_FEATURES];
        w.write_to(&mut out);
        for k in 0..WINDOW_FRAMES {
            assert_eq!(out[k * FRAME_FEATURES], (k + 3) as f32);
        }
    }

    #[test]
    fn pads_with_oldest_before_full() {
        let mut w = FeatureWindow::new();
        w.push(&frame(5.0));
        w.push(&frame(6.0));
        let mut out = [0.0; WINDOW_FEATURES];
        w.write_to(&mut out);
        assert_eq!(out[0], 5.0);
        assert_eq!(out[8 * FRAME_FEATURES], 5.0);
        assert_eq!(out[9 * FRAME_FEATURES], 6.0);
    }
}
