//! [`Playback`]: where in the clip the simulator is at each moment of the tracker stream
//! (play, pause, speed, seek, step, loop). The stream's clock always runs forward, as the
//! engine needs; only the clip's time stops, jumps or loops.

/// Model frames a second (one [`Playback::step`]).
const STEP_FPS: f32 = 30.0;

/// The map from stream time to clip time: `clip = base + (stream - since) * speed` while
/// playing, wrapped into the clip when looping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Playback {
    duration_secs: f32,
    base_clip_secs: f32,
    since_stream_secs: f64,
    speed: f32,
    playing: bool,
    looping: bool,
}

impl Playback {
    /// Playing from the start at real time, looping, over a clip of `duration_secs`.
    pub fn new(duration_secs: f32) -> Self {
        Self {
            duration_secs: duration_secs.max(0.0),
            base_clip_secs: 0.0,
            since_stream_secs: 0.0,
            speed: 1.0,
            playing: true,
            looping: true,
        }
    }

    /// Whether the clip plays.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// The clip's time at stream time `stream_secs`.
    pub fn clip_secs_at(&self, stream_secs: f64) -> f32 {
        let run = if self.playing {
            ((stream_secs - self.since_stream_secs).max(0.0) as f32) * self.speed
        } else {
            0.0
        };
        self.wrapped(self.base_clip_secs + run)
    }

    fn wrapped(&self, secs: f32) -> f32 {
        if !secs.is_finite() || self.duration_secs <= 0.0 {
            return 0.0;
        }
        if self.looping {
            secs.rem_euclid(self.duration_secs)
        } else {
            secs.clamp(0.0, self.duration_secs)
        }
    }

    /// Restarts the map at `now_secs` from the clip time it shows then.
    fn rebase(&mut self, now_secs: f64) {
        self.base_clip_secs = self.clip_secs_at(now_secs);
        self.since_stream_secs = now_secs;
    }

    /// Plays or pauses from `now_secs`.
    pub fn set_playing(&mut self, on: bool, now_secs: f64) {
        self.rebase(now_secs);
        self.playing = on;
    }

    /// Playback speed from `now_secs` (0.05 .. 4).
    pub fn set_speed(&mut self, speed: f32, now_secs: f64) {
        self.rebase(now_secs);
        self.speed = if speed.is_finite() {
            speed.clamp(0.05, 4.0)
        } else {
            1.0
        };
    }

    /// Loops at the clip's end (or holds the last frame) from `now_secs`.
    pub fn set_looping(&mut self, on: bool, now_secs: f64) {
        self.rebase(now_secs);
        self.looping = on;
    }

    /// Shows `clip_secs` at `now_secs`.
    pub fn seek(&mut self, clip_secs: f32, now_secs: f64) {
        self.base_clip_secs = self.wrapped(clip_secs);
        self.since_stream_secs = now_secs;
    }

    /// Moves by `frames` model frames at `now_secs` (and pauses).
    pub fn step(&mut self, frames: i32, now_secs: f64) {
        self.set_playing(false, now_secs);
        let secs = self.base_clip_secs + frames as f32 / STEP_FPS;
        self.seek(secs, now_secs);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn play_pause_speed_seek_step_and_loop() {
        let mut p = Playback::new(8.0);
        assert!((p.clip_secs_at(3.0) - 3.0).abs() < 1e-5);
        assert!((p.clip_secs_at(9.0) - 1.0).abs() < 1e-5, "loops");
        p.set_playing(false, 3.0);
        assert!((p.clip_secs_at(100.0) - 3.0).abs() < 1e-5, "paused");
        p.set_playing(true, 10.0);
        p.set_speed(2.0, 10.0);
        assert!((p.clip_secs_at(11.0) - 5.0).abs() < 1e-5);
        p.seek(1.5, 11.0);
        assert!((p.clip_secs_at(11.0) - 1.5).abs() < 1e-5);
        p.step(3, 12.0);
        assert!(!p.playing());
        assert!(
            (p.clip_secs_at(50.0) - (3.5 + 0.1)).abs() < 1e-4,
            "{}",
            p.clip_secs_at(50.0)
        );
        p.set_looping(false, 50.0);
        p.set_playing(true, 50.0);
        assert!(
            (p.clip_secs_at(500.0) - 8.0).abs() < 1e-5,
            "held at the end"
        );
        p.set_speed(f32::NAN, 500.0);
        assert!(p.clip_secs_at(600.0).is_finite());
        assert_eq!(Playback::new(0.0).clip_secs_at(5.0), 0.0);
    }
}
