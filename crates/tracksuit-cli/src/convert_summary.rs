//! The outcome of `tracksuit convert`: each log's [`Outcome`], and the [`Summary`] printed at
//! the end (and as `--stats` JSON).

use std::path::PathBuf;
use std::process::ExitCode;

use tracksuit_convert::FileReport;
use tracksuit_export::OutputFormat;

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
    /// Written; what it took.
    Converted(FileReport),
    /// Not written, and why.
    Failed(String),
    /// Stopped by Ctrl-C before or while converting.
    Interrupted,
}

/// What was repaired or skipped in a file, as `, ...` clauses (empty when the log was clean).
fn notes(report: &FileReport) -> String {
    let r = &report.repairs;
    let counts = [
        (report.skipped_rows, "malformed rows skipped"),
        (r.invalid_samples, "non-finite readings dropped"),
        (r.out_of_order_samples, "readings going back in time dropped"),
        (r.missing_readings, "missing readings held"),
        (r.rejected_jumps, "tracker jumps rejected"),
    ];
    counts.iter().filter(|(n, _)| *n > 0).map(|(n, what)| format!(", {n} {what}")).collect()
}

/// What the run did, for the summary and `--stats`.
pub struct Summary<'a> {
    converted: Vec<(&'a Task, &'a FileReport)>,
    failed: Vec<(&'a Task, &'a str)>,
    skipped: Vec<(&'a Task, &'a str)>,
    interrupted: usize,
    wall_secs: f64,
    load_secs: f64,
}

impl<'a> Summary<'a> {
    pub fn of(tasks: &'a [Task], outcomes: &'a [Outcome], skipped: &'a [Skipped], wall_secs: f64, load_secs: f64) -> Self {
        let skipped = skipped.iter().map(|(t, r)| (t, r.as_str())).collect();
        let mut summary = Summary { converted: Vec::new(), failed: Vec::new(), skipped, interrupted: 0, wall_secs, load_secs };
        for (task, outcome) in tasks.iter().zip(outcomes) {
            match outcome {
                Outcome::Converted(report) => summary.converted.push((task, report)),
                Outcome::Failed(reason) => summary.failed.push((task, reason)),
                Outcome::Interrupted => summary.interrupted += 1,
            }
        }
        summary
    }

    pub fn model_frames(&self) -> u64 {
        self.converted.iter().map(|(_, r)| r.model_frames).sum()
    }

    pub fn print(&self, single: bool) {
        for (task, report) in &self.converted {
            let notes = notes(report);
            if single || !notes.is_empty() {
                println!("{} -> {}: {} frames, {:.1} s{notes}", task.input.display(), task.output.display(), report.output_frames, report.duration_secs);
            }
        }
        let frames = self.model_frames();
        let rate = frames as f64 / self.wall_secs.max(1e-9);
        println!("converted {} file(s), {frames} model frames in {:.1} s ({rate:.0} frames/s)", self.converted.len(), self.wall_secs);
        if !self.skipped.is_empty() {
            println!("skipped {}:", self.skipped.len());
            self.skipped.iter().for_each(|(t, why)| println!("  {}: {why}", t.output.display()));
        }
        if !self.failed.is_empty() {
            eprintln!("failed {}:", self.failed.len());
            self.failed.iter().for_each(|(t, why)| eprintln!("  {}: {why}", t.input.display()));
        }
        if self.interrupted > 0 {
            eprintln!("interrupted: {} file(s) not converted, no partial output left", self.interrupted);
        }
    }

    pub fn stats_json(&self, jobs: usize, threads: usize) -> serde_json::Value {
        let frames = self.model_frames();
        serde_json::json!({
            "files_converted": self.converted.len(),
            "files_failed": self.failed.len(),
            "files_skipped": self.skipped.len(),
            "model_frames": frames,
            "output_frames": self.converted.iter().map(|(_, r)| r.output_frames).sum::<usize>(),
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
