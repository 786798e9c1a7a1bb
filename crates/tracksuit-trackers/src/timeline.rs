//! [`Timeline`]: the bounds on a log's timestamps that need the rows before (gap and span).

use crate::error::RowError;
use crate::limits::{MAX_TIME_GAP_SECS, MAX_TIME_SPAN_SECS};

/// The accepted rows' times so far: the previous one and the earliest and latest.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Timeline {
    /// Time of the previous accepted row (or the lenient reader's anchor).
    previous_secs: Option<f64>,
    /// Earliest and latest accepted times.
    range_secs: Option<(f64, f64)>,
}

impl Timeline {
    /// Whether a previous time is known (a row was accepted or an anchor set).
    pub(crate) fn is_anchored(&self) -> bool {
        self.previous_secs.is_some()
    }

    /// Measures the next gap from `time_secs`, as if a row at that time had been accepted.
    pub(crate) fn anchor(&mut self, time_secs: f64) {
        self.previous_secs = Some(time_secs);
    }

    /// Whether a row at `time_secs` keeps the gap and span within their limits.
    pub(crate) fn check(&self, time_secs: f64) -> Result<(), RowError> {
        if let Some(previous_secs) = self.previous_secs
            && (time_secs - previous_secs).abs() > MAX_TIME_GAP_SECS
        {
            return Err(RowError::TimeGap {
                time_secs,
                previous_secs,
                limit_secs: MAX_TIME_GAP_SECS,
            });
        }
        if let Some((first_secs, last_secs)) = self.range_secs {
            let span_secs = last_secs.max(time_secs) - first_secs.min(time_secs);
            if span_secs > MAX_TIME_SPAN_SECS {
                return Err(RowError::TimeSpan {
                    time_secs,
                    first_secs,
                    limit_secs: MAX_TIME_SPAN_SECS,
                });
            }
        }
        Ok(())
    }

    /// Records an accepted row at `time_secs`.
    pub(crate) fn accept(&mut self, time_secs: f64) {
        self.previous_secs = Some(time_secs);
        self.range_secs = Some(match self.range_secs {
            None => (time_secs, time_secs),
            Some((first, last)) => (first.min(time_secs), last.max(time_secs)),
        });
    }

    /// Earliest and latest accepted times; `None` before any row was accepted.
    pub(crate) fn range_secs(&self) -> Option<(f64, f64)> {
        self.range_secs
    }
}

/// Of `times_secs`, the one with the most others within [`MAX_TIME_GAP_SECS`] (the first such),
/// so that one wild time among the first rows does not become the reference for the rest.
pub(crate) fn consensus_time(times_secs: impl Iterator<Item = f64> + Clone) -> Option<f64> {
    let mut best: Option<(usize, f64)> = None;
    for time_secs in times_secs.clone() {
        let near = times_secs
            .clone()
            .filter(|other| (other - time_secs).abs() <= MAX_TIME_GAP_SECS)
            .count();
        if best.is_none_or(|(best_near, _)| near > best_near) {
            best = Some((near, time_secs));
        }
    }
    best.map(|(_, time_secs)| time_secs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_is_measured_from_the_previous_accepted_row() {
        let mut timeline = Timeline::default();
        assert!(timeline.check(5.0).is_ok());
        timeline.accept(5.0);
        assert!(timeline.check(5.0 + MAX_TIME_GAP_SECS).is_ok());
        assert!(matches!(
            timeline.check(5.0 + MAX_TIME_GAP_SECS + 0.001),
            Err(RowError::TimeGap { .. })
        ));
        assert!(matches!(
            timeline.check(5.0 - MAX_TIME_GAP_SECS - 0.001),
            Err(RowError::TimeGap { .. })
        ));
        assert_eq!(timeline.range_secs(), Some((5.0, 5.0)));
    }

    #[test]
    fn span_is_bounded() {
        let mut timeline = Timeline::default();
        timeline.accept(0.0);
        let mut time_secs = 0.0;
        while time_secs + 20.0 <= MAX_TIME_SPAN_SECS {
            time_secs += 20.0;
            assert!(timeline.check(time_secs).is_ok());
            timeline.accept(time_secs);
        }
        assert!(matches!(
            timeline.check(time_secs + 20.0),
            Err(RowError::TimeSpan { .. })
        ));
    }

    #[test]
    fn consensus_ignores_one_wild_time() {
        let times = [1e6, 0.0, 0.011, 0.022, 0.033];
        assert_eq!(consensus_time(times.iter().copied()), Some(0.0));
        assert_eq!(consensus_time([7.0].iter().copied()), Some(7.0));
        assert_eq!(consensus_time([].iter().copied()), None);
    }
}
