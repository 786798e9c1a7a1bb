//! The outcome of `tracksuit convert`: each log's [`Outcome`], and the [`Summary`] printed at
//! the end (and as `--stats` JSON).

use std::path::PathBuf;
use std::process::ExitCode;

use tracksuit_convert::{CalibrationEstimate, FileReport, GAP_NOTE_SECS};
use tracksuit_export::OutputFormat;
use tracksuit_math::Skeleton;

use crate::output::{seconds, shown};

/// One log to convert.
pub struct Task {
    /// The tracker log.
    pub input: PathBuf,
    /// The animation file to write.
    pub output: PathBuf,
    /// Its type.
    pub format: OutputFormat,
    /// Size of the log (for the progress bar).
    pub bytes: u64,
}

/// A task not run (its output exists), and why.
pub type Skipped = (Task, String);

/// How a task ended.
pub enum Outcome {
    /// Written; what it took, and the calibration fitted to the log (when it calibrated itself).
    Converted(FileReport, Option<CalibrationEstimate>),
    /// Not written, and why.
    Failed(String),
    /// Stopped by Ctrl-C before or while converting.
    Interrupted,
}

/// What was repaired or skipped in a file, as `, ...` clauses (empty when the log was clean).
fn notes(report: &FileReport) -> String {
    let r = &report.repairs;
    let counts = [
        (
            report.skipped_rows,
            "rows skipped (malformed, implausible or out of order)",
        ),
        (r.invalid_samples, "non-finite readings dropped"),
        (
            r.out_of_order_samples,
            "readings going back in time dropped",
        ),
        (r.missing_readings, "missing readings held"),
        (r.rejected_jumps, "tracker jumps rejected"),
    ];
    let mut text: String = counts
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!(", {n} {what}"))
        .collect();
    let gaps = &report.gaps;
    if gaps.count > 0 {
        text += &format!(
            ", {} gap(s) of {GAP_NOTE_SECS} s or more in the readings (longest {}, {} in all: the last poses were held through them)",
            gaps.count,
            seconds(gaps.longest_secs),
            seconds(gaps.total_secs)
        );
    }
    text
}

/// What the run did, for the summary and `--stats`.
pub struct Summary<'a> {
    converted: Vec<(&'a Task, &'a FileReport, Option<&'a CalibrationEstimate>)>,
    failed: Vec<(&'a Task, &'a str)>,
    skipped: Vec<(&'a Task, &'a str)>,
    interrupted: usize,
    wall_secs: f64,
    load_secs: f64,
}

impl<'a> Summary<'a> {
    pub fn of(
        tasks: &'a [Task],
        outcomes: &'a [Outcome],
        skipped: &'a [Skipped],
        wall_secs: f64,
        load_secs: f64,
    ) -> Self {
        let skipped = skipped.iter().map(|(t, r)| (t, r.as_str())).collect();
        let mut summary = Summary {
            converted: Vec::new(),
            failed: Vec::new(),
            skipped,
            interrupted: 0,
            wall_secs,
            load_secs,
        };
        for (task, outcome) in tasks.iter().zip(outcomes) {
            match outcome {
                Outcome::Converted(report, estimate) => {
                    summary.converted.push((task, report, estimate.as_ref()))
                }
                Outcome::Failed(reason) => summary.failed.push((task, reason)),
                Outcome::Interrupted => summary.interrupted += 1,
            }
        }
        summary
    }

    pub fn model_frames(&self) -> u64 {
        self.converted.iter().map(|(_, r, _)| r.model_frames).sum()
    }

    /// Prints a line per file (all of them for a single file, else those with notes), the
    /// calibration each log gave itself (one line; every line of it with `details`, on `base`)
    /// and the totals, for output at `fps` and a model delay of `delay` frames.
    pub fn print(&self, single: bool, fps: f64, delay: usize, details: Option<&Skeleton>) {
        if let ([], [(_, why)], true) = (self.converted.as_slice(), self.failed.as_slice(), single)
        {
            eprintln!("error: {why}");
            return;
        }
        if single && self.converted.is_empty() && self.interrupted > 0 {
            eprintln!("interrupted: nothing written, no partial output left");
            return;
        }
        for (task, report, estimate) in &self.converted {
            let notes = notes(report);
            let (input, output) = (shown(&task.input), shown(&task.output));
            if single || !notes.is_empty() {
                println!(
                    "{input} -> {output}: {} frames at {fps} fps ({}){notes}",
                    report.output_frames,
                    seconds(report.duration_secs)
                );
            }
            if let Some(estimate) = estimate {
                print_estimate(&input, estimate, single, details);
            }
        }
        println!("{}", self.totals_line(delay));
        if !self.skipped.is_empty() {
            println!("skipped {}:", self.skipped.len());
            self.skipped
                .iter()
                .for_each(|(t, why)| println!("  {}: {why}", shown(&t.output)));
        }
        if !self.failed.is_empty() {
            eprintln!("failed {}:", self.failed.len());
            self.failed
                .iter()
                .for_each(|(t, why)| eprintln!("  {}: {why}", shown(&t.input)));
        }
        if self.interrupted > 0 {
            eprintln!(
                "interrupted: {} file(s) not converted, no partial output left",
                self.interrupted
            );
        }
    }

    /// `converted N file(s) in S s: ...`, with the model frames explained: the engine runs at
    /// its own rate, plus `delay - 1` frames of held readings after each log's end.
    fn totals_line(&self, delay: usize) -> String {
        let frames = self.model_frames();
        let tail: u64 = self.converted.iter().map(|(_, r, _)| r.tail_frames).sum();
        let output: usize = self.converted.iter().map(|(_, r, _)| r.output_frames).sum();
        let rate_hz = self
            .converted
            .first()
            .map_or(30.0, |(_, r, _)| r.model_rate_hz);
        let speed = frames as f64 / self.wall_secs.max(1e-9);
        let mut line = format!(
            "converted {} file(s) in {:.1} s: {output} output frames",
            self.converted.len(),
            self.wall_secs
        );
        if frames > 0 {
            line += &format!(
                "; the engine ran {frames} model frames at {rate_hz} Hz ({speed:.0} frames/s)"
            );
        }
        if tail > 0 {
            line += &format!(
                ", {tail} of them after the end of the log(s), the last readings held so that the {delay}-frame delay reaches the last moment"
            );
        }
        line
    }

    pub fn stats_json(&self, jobs: usize, threads: usize) -> serde_json::Value {
        let frames = self.model_frames();
        serde_json::json!({
            "files_converted": self.converted.len(),
            "files_failed": self.failed.len(),
            "files_skipped": self.skipped.len(),
            "model_frames": frames,
            "output_frames": self.converted.iter().map(|(_, r, _)| r.output_frames).sum::<usize>(),
            "wall_secs": self.wall_secs,
            "model_load_secs": self.load_secs,
            "model_frames_per_sec": frames as f64 / self.wall_secs.max(1e-9),
            "model_frames_per_sec_after_load": frames as f64 / (self.wall_secs - self.load_secs).max(1e-9),
            "jobs": jobs,
            "threads_per_job": threads,
        })
    }

    pub fn exit_code(&self) -> ExitCode {
        if self.interrupted > 0 {
            ExitCode::from(130)
        } else if self.failed.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        }
    }
}

/// The calibration a log gave itself: a line (prefixed with the log's name for a folder), or
/// every line of it on `details` (the base skeleton); each line at debug level in the log.
fn print_estimate(
    input: &str,
    estimate: &CalibrationEstimate,
    single: bool,
    details: Option<&Skeleton>,
) {
    let prefix = if single {
        "  ".to_string()
    } else {
        format!("{input}: ")
    };
    println!("{prefix}{}", estimate.line());
    if let Some(base) = details {
        for line in estimate.summary_lines(base) {
            println!("    {line}");
        }
    }
    for line in estimate.summary_lines(&tracksuit_math::character::skeleton()) {
        tracing::debug!("{input}: calibration: {line}");
    }
}
