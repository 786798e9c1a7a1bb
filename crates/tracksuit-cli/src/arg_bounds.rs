//! Value parsers for the numeric arguments: every number a user types is checked by clap
//! against a plausible range (a usage error, exit status 2, naming the argument and its range),
//! and [`capped_threads`] keeps thread counts to what the machine can use.

use std::fmt::Display;
use std::ops::Range;
use std::str::FromStr;

use tracksuit_fs::escape::escaped;

/// Most threads (or parallel jobs) ever started, whatever the machine.
pub const MAX_THREADS: usize = 256;

/// `text` as a number in `min..=max` (NaN is never in range), or why not.
fn number<T: FromStr + PartialOrd + Display>(
    text: &str,
    min: T,
    max: T,
    unit: &str,
) -> Result<T, String> {
    let value: T = text
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number", escaped(text)))?;
    if value >= min && value <= max {
        Ok(value)
    } else {
        Err(format!(
            "must be from {min} to {max}{unit}, got {}",
            escaped(text)
        ))
    }
}

/// Output delay, frames.
pub fn delay_frames(text: &str) -> Result<usize, String> {
    number(text, 1, 10, " frames")
}

/// A replay speed (0: as fast as possible).
pub fn replay_speed(text: &str) -> Result<f64, String> {
    number(text, 0.0, 1000.0, "x")
}

/// A running time, seconds (up to a week).
pub fn duration_secs(text: &str) -> Result<f64, String> {
    number(text, 0.0, 7.0 * 24.0 * 3600.0, " s")
}

/// An animation or model frame rate, frames per second.
pub fn fps(text: &str) -> Result<f64, String> {
    number(text, 1.0, 1000.0, " fps")
}

/// As [`fps`], single precision.
pub fn fps_f32(text: &str) -> Result<f32, String> {
    number(text, 1.0, 1000.0, " fps")
}

/// A tracker rate, Hz.
pub fn tracker_rate_hz(text: &str) -> Result<f32, String> {
    number(text, 1.0, 2000.0, " Hz")
}

/// A position noise or offset spread, millimetres: at most a metre.
pub fn spread_mm(text: &str) -> Result<f32, String> {
    number(text, 0.0, 1000.0, " mm")
}

/// A rotation noise or offset spread, degrees: at most a half turn.
pub fn spread_deg(text: &str) -> Result<f32, String> {
    number(text, 0.0, 180.0, " degrees")
}

/// A log-scale body-size spread (`tracksuit-dataset` takes up to 0.3).
pub fn log_scale_sigma(text: &str) -> Result<f32, String> {
    number(text, 0.0, 0.3, "")
}

/// A calibration's segment-length error for `tracksuit dataset` (up to 100 mm).
pub fn calibration_error_mm(text: &str) -> Result<f32, String> {
    number(text, 0.0, 100.0, " mm")
}

/// Frames between dataset windows (`tracksuit-dataset` takes up to 100).
pub fn stride_frames(text: &str) -> Result<usize, String> {
    number(text, 1, 100, " frames")
}

/// Augmented copies per clip (`tracksuit-dataset` takes up to 100).
pub fn copies(text: &str) -> Result<usize, String> {
    number(text, 1, 100, "")
}

/// Frames to time in `bench`.
pub fn bench_frames(text: &str) -> Result<usize, String> {
    number(text, 1, 10_000_000, " frames")
}

/// A thread or job count: at least one; more than the machine can use is capped later
/// ([`capped_threads`]) with a message.
pub fn thread_count(text: &str) -> Result<usize, String> {
    number(text, 1, usize::MAX, "")
}

/// Longest T-pose range accepted by `--tpose`, seconds.
pub const MAX_TPOSE_SECS: f64 = tracksuit_convert::MAX_TPOSE_SECS;

/// A T-pose time range `START..END`, seconds from the log's first reading: both within a
/// day (the longest log the reader takes), START before END, at most [`MAX_TPOSE_SECS`] long.
pub fn tpose_range_secs(text: &str) -> Result<Range<f64>, String> {
    let (start, end) = text
        .split_once("..")
        .ok_or_else(|| format!("`{}` is not a range START..END (seconds)", escaped(text)))?;
    let day_secs = tracksuit_trackers::MAX_TIME_SPAN_SECS;
    let start = number(start, 0.0, day_secs, " s").map_err(|e| format!("start {e}"))?;
    let end = number(end, 0.0, day_secs, " s").map_err(|e| format!("end {e}"))?;
    if end <= start {
        return Err(format!(
            "the range {} must end after it starts",
            escaped(text)
        ));
    }
    if end - start > MAX_TPOSE_SECS {
        return Err(format!(
            "the range {} is longer than {MAX_TPOSE_SECS} s (a T-pose takes a second or two)",
            escaped(text)
        ));
    }
    Ok(start..end)
}

/// A person's height, metres.
pub fn height_m(text: &str) -> Result<f32, String> {
    number(text, 0.5, 2.5, " m")
}

/// The cores this process may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The most threads worth starting: twice the cores, at most [`MAX_THREADS`].
pub fn thread_limit() -> usize {
    (2 * cores()).min(MAX_THREADS)
}

/// `asked` threads for `--{flag}`, capped to [`thread_limit`] with a message on stderr.
pub fn capped_threads(flag: &str, asked: usize) -> usize {
    let limit = thread_limit();
    if asked > limit {
        eprintln!(
            "--{flag} {asked} capped to {limit} (twice the {} cores, at most {MAX_THREADS})",
            cores()
        );
    }
    asked.min(limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_outside_their_range_are_refused_with_the_range() {
        assert_eq!(fps("30").unwrap(), 30.0);
        assert!(fps("1e-300").unwrap_err().contains("from 1 to 1000 fps"));
        assert!(fps("NaN").is_err() && fps("inf").is_err() && fps("-5").is_err());
        assert!(spread_mm("1e30").unwrap_err().contains("to 1000 mm"));
        assert!(spread_deg("181").is_err() && spread_deg("180").is_ok());
        assert!(
            delay_frames("0").is_err() && delay_frames("11").is_err() && delay_frames("5").is_ok()
        );
        assert!(thread_count("0").is_err() && thread_count("100000").is_ok());
        assert!(
            fps("\x1b[2J").unwrap_err().contains("\\x1b[2J"),
            "quoted input is escaped"
        );
    }

    #[test]
    fn tpose_ranges_and_heights_are_checked() {
        assert_eq!(tpose_range_secs("0.5..2").unwrap(), 0.5..2.0);
        assert_eq!(tpose_range_secs(" 1 .. 3 ").unwrap(), 1.0..3.0);
        for bad in [
            "2..1", "1..1", "1", "..2", "a..b", "-1..2", "0..61", "NaN..1", "0..1e99",
        ] {
            assert!(tpose_range_secs(bad).is_err(), "{bad}");
        }
        assert!(
            tpose_range_secs("0..100")
                .unwrap_err()
                .contains("longer than 60")
        );
        assert!(height_m("1.75").is_ok() && height_m("175").is_err() && height_m("0").is_err());
    }

    #[test]
    fn thread_counts_are_capped() {
        assert_eq!(capped_threads("threads", 100_000), thread_limit());
        assert_eq!(capped_threads("threads", 1), 1);
        assert!(thread_limit() <= MAX_THREADS);
    }
}
