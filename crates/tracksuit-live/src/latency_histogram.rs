//! [`LatencyHistogram`]: latencies counted in 5 us buckets up to 50 ms (and one bucket
//! beyond), so percentiles over any number of frames take constant memory.

use std::time::Duration;

/// Width of a bucket, microseconds.
const BUCKET_US: u64 = 5;
/// Buckets below the overflow bucket (50 ms).
const BUCKETS: usize = 10_000;

/// Counts of latencies by 5 us bucket.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LatencyHistogram {
    counts: Vec<u64>,
    total: u64,
    max_us: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self {
            counts: vec![0; BUCKETS + 1],
            total: 0,
            max_us: 0,
        }
    }
}

impl LatencyHistogram {
    /// Counts one latency.
    pub fn record(&mut self, latency: Duration) {
        let us = u64::try_from(latency.as_micros()).unwrap_or(u64::MAX);
        let bucket = ((us / BUCKET_US) as usize).min(BUCKETS);
        self.counts[bucket] += 1;
        self.total += 1;
        self.max_us = self.max_us.max(us);
    }

    /// Latencies counted.
    pub fn len(&self) -> u64 {
        self.total
    }

    /// Whether none was counted.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// The latency below which a fraction `q` (0..1) of them lie, milliseconds (the upper edge
    /// of its bucket; the largest seen for the overflow bucket); `None` when empty.
    pub fn quantile_ms(&self, q: f64) -> Option<f64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (bucket, count) in self.counts.iter().enumerate() {
            seen += count;
            if seen >= rank {
                let us = if bucket == BUCKETS {
                    self.max_us
                } else {
                    (bucket as u64 + 1) * BUCKET_US
                };
                return Some(us.min(self.max_us.max(BUCKET_US)) as f64 / 1000.0);
            }
        }
        Some(self.max_us as f64 / 1000.0)
    }

    /// The largest latency counted, milliseconds.
    pub fn max_ms(&self) -> f64 {
        self.max_us as f64 / 1000.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_come_from_the_buckets_and_the_overflow_keeps_the_largest() {
        let mut histogram = LatencyHistogram::default();
        assert_eq!(histogram.quantile_ms(0.5), None);
        for us in 1..=100 {
            histogram.record(Duration::from_micros(us * 10));
        }
        assert_eq!(histogram.len(), 100);
        assert_eq!(histogram.quantile_ms(0.5), Some(0.505));
        assert_eq!(histogram.quantile_ms(0.99), Some(0.995));
        histogram.record(Duration::from_secs(2));
        assert_eq!(histogram.quantile_ms(1.0), Some(2000.0));
        assert_eq!(histogram.max_ms(), 2000.0);
    }
}
