//! [`Timeline`]: the bounds on a log's timestamps that need the rows before (gap, each
//! tracker's time order, span).

use crate::TrackerRole;
use crate::error::RowError;
use crate::limits::{MAX_TIME_GAP_SECS, MAX_TIME_SPAN_SECS};

/// The accepted rows' times so far: the previous one, the earliest and latest, and each
/// role's latest.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Timeline {
    /// Time of the previous accepted row (or the lenient reader's anchor).
    previous_secs: Option<f64>,
    /// Earliest and latest accepted times.
    range_secs: Option<(f64, f64)>,
    /// Latest accepted time of each role (by [`TrackerRole::index`]).
    latest_by_role_secs: [Option<f64>; TrackerRole::COUNT],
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

    /// Whether a row of `role` at `time_secs` keeps the gap and span within their limits and is
    /// not before the latest accepted row of that role (an equal time is fine; other roles'
    /// rows may interleave a little out of order, as asynchronous trackers write them).
    pub(crate) fn check(&self, role: TrackerRole, time_secs: f64) -> Result<(), RowError> {
        if let Some(previous_secs) = self.previous_secs
            && (time_secs - previous_secs).abs() > MAX_TIME_GAP_SECS
        {
            return Err(RowError::TimeGap {
                time_secs,
                previous_secs,
                limit_secs: MAX_TIME_GAP_SECS,
            });
        }
        if let Some(previous_secs) = self.latest_secs(role)
            && time_secs < previous_secs
        {
            return Err(RowError::TimeBackwards {
                role,
                time_secs,
                previous_secs,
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

    /// Records an accepted row of `role` at `time_secs`.
    pub(crate) fn accept(&mut self, role: TrackerRole, time_secs: f64) {
        self.previous_secs = Some(time_secs);
        if let Some(latest) = self.latest_by_role_secs.get_mut(role.index()) {
            *latest = Some(time_secs);
        }
        self.range_secs = Some(match self.range_secs {
            None => (time_secs, time_secs),
            Some((first, last)) => (first.min(time_secs), last.max(time_secs)),
        });
    }

    /// The latest accepted time of `role`, if any.
    fn latest_secs(&self, role: TrackerRole) -> Option<f64> {
        self.latest_by_role_secs
            .get(role.index())
            .copied()
            .flatten()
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

    const HEAD: TrackerRole = TrackerRole::Head;

    #[test]
    fn gap_is_measured_from_the_previous_accepted_row() {
        let mut timeline = Timeline::default();
        assert!(timeline.check(HEAD, 5.0).is_ok());
        timeline.accept(HEAD, 5.0);
        assert!(timeline.check(HEAD, 5.0 + MAX_TIME_GAP_SECS).is_ok());
        assert!(matches!(
            timeline.check(HEAD, 5.0 + MAX_TIME_GAP_SECS + 0.001),
            Err(RowError::TimeGap { .. })
        ));
        assert!(matches!(
            timeline.check(HEAD, 5.0 - MAX_TIME_GAP_SECS - 0.001),
            Err(RowError::TimeGap { .. })
        ));
        assert_eq!(timeline.range_secs(), Some((5.0, 5.0)));
    }

    /// Hostile corpus `csv/036_time_backwards_one_row.csv`: a row before the latest accepted
    /// one is refused, naming both times; equal times (one instant, several roles) are fine.
    #[test]
    fn time_must_not_go_backwards() {
        let mut timeline = Timeline::default();
        timeline.accept(HEAD, 0.8);
        timeline.accept(HEAD, 0.9);
        assert!(timeline.check(HEAD, 0.9).is_ok(), "an equal time is fine");
        let error = timeline.check(HEAD, 0.0).expect_err("time went backwards");
        assert_eq!(
            error,
            RowError::TimeBackwards {
                role: HEAD,
                time_secs: 0.0,
                previous_secs: 0.9
            }
        );
        assert_eq!(
            error.to_string(),
            "time 0 s is before the previous head row's 0.9 s: each tracker's rows must be in time order"
        );
        assert!(
            timeline.check(HEAD, 0.85).is_err(),
            "before the latest, not just the last"
        );
    }

    /// Asynchronous trackers: one role's row may be a little older than another's before it.
    #[test]
    fn roles_are_ordered_each_on_its_own() {
        let mut timeline = Timeline::default();
        timeline.accept(TrackerRole::LeftWrist, 0.000412);
        assert!(timeline.check(TrackerRole::RightWrist, 0.000390).is_ok());
        assert!(timeline.check(TrackerRole::LeftWrist, 0.000390).is_err());
    }

    #[test]
    fn an_anchor_alone_does_not_order() {
        let mut timeline = Timeline::default();
        timeline.anchor(5.0);
        assert!(
            timeline.check(HEAD, 4.0).is_ok(),
            "the anchor bounds the gap only"
        );
    }

    #[test]
    fn span_is_bounded() {
        let mut timeline = Timeline::default();
        timeline.accept(HEAD, 0.0);
        let mut time_secs = 0.0;
        while time_secs + 20.0 <= MAX_TIME_SPAN_SECS {
            time_secs += 20.0;
            assert!(timeline.check(HEAD, time_secs).is_ok());
            timeline.accept(HEAD, time_secs);
        }
        assert!(matches!(
            timeline.check(HEAD, time_secs + 20.0),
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
