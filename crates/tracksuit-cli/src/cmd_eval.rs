//! `tracksuit eval --data DIR --model body.onnx`: the body model on virtual trackers of a
//! motion folder, per delay (MPJPE, MPJRE, jitter); writes `metrics.json` and `report.md`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use tracksuit_eval::{evaluate_body, BodyEvalOptions, BodyReport, TrackerCondition};
use tracksuit_infer::{BodyModel, ModelOptions};
use tracksuit_mocap::bvh_files;

/// Arguments of `tracksuit eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of BVH motion (e.g. $TRACKSUIT_DATA/bandai-namco/test).
    #[arg(long)]
    data: PathBuf,
    /// Body model (ONNX).
    #[arg(long, default_value = "models/body.onnx")]
    model: PathBuf,
    /// Delays to report: a list (`1,5`) or a range (`1..10`).
    #[arg(long, default_value = "1,5")]
    delays: String,
    /// Tracker condition: `exact` (at the joints) or `noisy` (5 mm / 1 deg noise, 1 cm / 3 deg offsets).
    #[arg(long, default_value = "noisy")]
    trackers: String,
    /// Seed of the noisy condition.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// ONNX Runtime intra-op threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Folder for metrics.json and report.md (default: print only).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `1,5` or `1..10` as a list of delays.
pub fn parse_delays(text: &str) -> Result<Vec<usize>> {
    let parse = |s: &str| s.trim().parse::<usize>().with_context(|| format!("bad delay {s:?} in {text:?}"));
    if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (parse(a)?, parse(b.trim_start_matches('='))?);
        anyhow::ensure!(a <= b, "empty delay range {text:?}");
        return Ok((a..=b).collect());
    }
    text.split(',').map(parse).collect()
}

fn bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} clips ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let condition = TrackerCondition::from_name(&args.trackers)
        .with_context(|| format!("--trackers must be exact or noisy, got {:?}", args.trackers))?;
    let options = BodyEvalOptions { delays: parse_delays(&args.delays)?, condition, seed: args.seed, fps: 30.0 };
    let files = bvh_files(&args.data);
    anyhow::ensure!(!files.is_empty(), "no .bvh files in {}", args.data.display());
    let mut model = BodyModel::load(&args.model, &ModelOptions { intra_threads: args.threads, ..ModelOptions::default() })?;
    let progress = bar(files.len());
    let report = evaluate_body(&mut model, &files, &options, &mut || progress.inc(1))?;
    progress.finish_and_clear();
    let markdown = markdown(&report, &args.model, &args.data);
    println!("{markdown}");
    if let Some(out) = &args.out {
        write_outputs(out, &report, &markdown, &args.model, &args.data)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn markdown(report: &BodyReport, model: &Path, data: &Path) -> String {
    let mut text = format!(
        "# Body model evaluation\n\nmodel `{}`, data `{}`, trackers `{}`, {} clips, {} frames at {} fps\n\n| delay | MPJPE (cm) | MPJRE (deg, geodesic) | jitter (10^2 m/s^3) | data jitter |\n| --- | --- | --- | --- | --- |\n",
        model.display(), data.display(), report.trackers, report.clips, report.frames, report.fps
    );
    for d in &report.delays {
        text.push_str(&format!("| {} | {:.2} | {:.2} | {:.4} | {:.4} |\n", d.delay, d.mpjpe_cm, d.mpjre_deg, d.jitter, d.data_jitter));
    }
    if !report.skipped.is_empty() {
        text.push_str(&format!("\n{} files skipped (listed in metrics.json)\n", report.skipped.len()));
    }
    text
}

fn write_outputs(out: &Path, report: &BodyReport, markdown: &str, model: &Path, data: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let json = serde_json::json!({ "model": model.display().to_string(), "data": data.display().to_string(), "report": report });
    tracksuit_fs::write_atomically(&out.join("metrics.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    tracksuit_fs::write_atomically(&out.join("report.md"), markdown.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_parse_as_lists_and_ranges() {
        assert_eq!(parse_delays("1,5").unwrap(), vec![1, 5]);
        assert_eq!(parse_delays("1..4").unwrap(), vec![1, 2, 3, 4]);
        assert!(parse_delays("x").is_err());
        assert!(parse_delays("5..1").is_err());
    }
}
