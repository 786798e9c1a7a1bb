//! [`GapReport`]: the long gaps in a log's readings, for the summary. The readers reject a gap
//! over their limit; a shorter one still turns into many frames of held poses, and the user
//! should hear of it.

/// A gap between consecutive readings (any tracker) at least this long is noted, seconds.
pub const GAP_NOTE_SECS: f64 = 1.0;

/// The gaps of at least [`GAP_NOTE_SECS`] between consecutive readings of a log.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GapReport {
    /// How many.
    pub count: u64,
    /// The longest, seconds.
    pub longest_secs: f64,
    /// All of them together, seconds (the engine held the last poses through them).
    pub total_secs: f64,
}

impl GapReport {
    /// Notes the time from one reading to the next (negative or short steps are ignored).
    pub fn note(&mut self, step_secs: f64) {
        if step_secs >= GAP_NOTE_SECS {
            self.count += 1;
            self.longest_secs = self.longest_secs.max(step_secs);
            self.total_secs += step_secs;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_long_steps_count() {
        let mut gaps = GapReport::default();
        for step in [0.0, 1.0 / 90.0, -5.0, 0.99, 2.0, 3600.0] {
            gaps.note(step);
        }
        assert_eq!(
            gaps,
            GapReport {
                count: 2,
                longest_secs: 3600.0,
                total_secs: 3602.0
            }
        );
    }
}
