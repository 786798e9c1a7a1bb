//! `tracksuit eval --data DIR`: the shipped engine (the one `tracksuit convert` runs) on the
//! virtual trackers of a motion folder, fed as a 90 Hz tracker stream: the IK-only baseline,
//! the model, and the model with IK, per body condition (`given`: the clip's own skeleton;
//! `calibrated`: the character calibrated from the trackers) and delay; writes `metrics.json`
//! (with every clip's numbers), `report.md` (the paper's Tables 1 and 2) and `figure5.svg`
//! (tracker-to-joint distance per delay).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use tracksuit_engine::EngineConfig;
use tracksuit_eval::{
    BodyCondition, BodyEvalOptions, BodyReport, CalibrationSource, TrackerCondition, evaluate_body,
    mean_pose,
};
use tracksuit_ik::KneeDamping;
use tracksuit_infer::{BodyModel, ModelOptions};
use tracksuit_mocap::bvh_files;

use crate::arg_bounds::{self, capped_threads};
use crate::output::shown;
use crate::report_svg::{Series, line_chart};
use crate::trunk_shape_args::TrunkShapeArgs;
use tracksuit_infer::resolve_model_path as resolve;

/// Arguments of `tracksuit eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of BVH motion (e.g. $TRACKSUIT_DATA/bandai-namco/test).
    #[arg(long)]
    data: PathBuf,
    /// Body model (ONNX; the default is the int8 fast path of models/body.onnx).
    #[arg(long, default_value = "models/body_int8.onnx")]
    model: PathBuf,
    /// Delays to report: a list (`1,5`) or a range (`1..10`).
    #[arg(long, default_value = "1..10")]
    delays: String,
    /// Tracker condition: `noisy` (5 mm / 1 deg noise, 1 cm / 3 deg per-clip offsets) or `exact`.
    #[arg(long, default_value = "noisy")]
    trackers: String,
    /// Seed of the noisy condition.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Training folder whose mean pose is the IK-only baseline's neutral pose
    /// (default: the `train` folder beside DATA, if there is one).
    #[arg(long)]
    neutral_from: Option<PathBuf>,
    /// Leave the hands where the network put them in `model_ik` (the engine pins them to the
    /// wrist trackers by default).
    #[arg(long)]
    no_wrist_ik: bool,
    /// Let the foot IK follow the ankle trackers even while a foot is planted (no foot lock).
    #[arg(long)]
    no_foot_lock: bool,
    /// Feed the trackers unfiltered (the engine smooths them with its One Euro filter by default).
    #[arg(long)]
    no_filter: bool,
    /// Body conditions: `given` (the engine poses the clip's own skeleton, trackers at its
    /// joints: an oracle), `calibrated` (the character calibrated from the tracker stream
    /// alone, as `tracksuit convert` calibrates a log), or both.
    #[arg(long, default_value = "given,calibrated")]
    body: String,
    /// Calibrate `calibrated` from a T-pose second synthesised at the clip's start (the clip's
    /// skeleton at rest, with its trackers' offsets and noise) instead of from the motion.
    #[arg(long)]
    tpose: bool,
    /// The trunk shape the `calibrated` body gets (as `convert` calibrates).
    #[command(flatten)]
    trunk: TrunkShapeArgs,
    /// Rate of the tracker stream fed to the engine, Hz (`tracksuit trackers` writes 90).
    #[arg(long, default_value_t = 90.0, value_parser = arg_bounds::tracker_rate_hz)]
    tracker_rate: f32,
    /// Knee damping of the foot IK: `straightening` (default), `integral` (eq. 4 both ways) or `off`.
    #[arg(long, default_value = "straightening")]
    knee_damping: String,
    /// ONNX Runtime intra-op threads (capped at twice the cores).
    #[arg(long, default_value_t = 2, value_parser = arg_bounds::thread_count)]
    threads: usize,
    /// Folder for metrics.json, report.md, figure5.svg and, for `calibrated`, each clip's
    /// calibration under calibrations/ (a file `convert --calibration` reads) (default: print
    /// only).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `1,5` or `1..10` as a list of delays, each 1..=10.
pub fn parse_delays(text: &str) -> Result<Vec<usize>> {
    let parse = |s: &str| {
        arg_bounds::delay_frames(s).map_err(|e| {
            anyhow::anyhow!(
                "bad delay in --delays {}: {e}",
                tracksuit_fs::escape::escaped(text)
            )
        })
    };
    if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (parse(a)?, parse(b.trim_start_matches('='))?);
        anyhow::ensure!(
            a <= b,
            "empty delay range {}",
            tracksuit_fs::escape::escaped(text)
        );
        return Ok((a..=b).collect());
    }
    text.split(',').map(parse).collect()
}

fn knee_damping(name: &str) -> Result<KneeDamping> {
    match name {
        "straightening" => Ok(KneeDamping::StraighteningOnly),
        "integral" => Ok(KneeDamping::Integral),
        "off" => Ok(KneeDamping::Off),
        other => {
            anyhow::bail!("--knee-damping must be straightening, integral or off, got {other:?}")
        }
    }
}

fn bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} clips ({eta} left) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn neutral_folder(args: &Args) -> Option<PathBuf> {
    args.neutral_from.clone().or_else(|| {
        let sibling = args.data.parent()?.join("train");
        (sibling.is_dir() && sibling != args.data).then_some(sibling)
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let condition = TrackerCondition::from_name(&args.trackers)
        .with_context(|| format!("--trackers must be exact or noisy, got {:?}", args.trackers))?;
    let files = bvh_files(&args.data);
    anyhow::ensure!(!files.is_empty(), "no .bvh files in {}", shown(&args.data));
    let neutral_dir = neutral_folder(&args);
    let neutral = match &neutral_dir {
        Some(dir) => {
            let train = bvh_files(dir);
            anyhow::ensure!(
                !train.is_empty(),
                "no .bvh files in {} (--neutral-from)",
                shown(dir)
            );
            eprintln!(
                "IK-only neutral pose: the mean pose of {} ({} files)",
                shown(dir),
                train.len()
            );
            Some(mean_pose(&train, 30.0)?)
        }
        None => {
            eprintln!(
                "no training folder for the IK-only neutral pose (--neutral-from): ik_only is left out"
            );
            None
        }
    };
    let config = EngineConfig {
        wrist_ik: !args.no_wrist_ik,
        foot_lock: !args.no_foot_lock,
        knee_damping: knee_damping(&args.knee_damping)?,
        filter: !args.no_filter,
        ..EngineConfig::default()
    };
    let options = BodyEvalOptions {
        delays: parse_delays(&args.delays)?,
        condition,
        bodies: parse_bodies(&args.body, source(&args))?,
        seed: args.seed,
        fps: 30.0,
        tracker_rate_hz: args.tracker_rate,
        config,
        neutral,
        calibrations_dir: args.out.as_ref().map(|o| o.join("calibrations")),
        trunk: args.trunk.load()?,
    };
    let threads = capped_threads("threads", args.threads);
    let model = BodyModel::load(
        &resolve(&args.model),
        &ModelOptions {
            intra_threads: threads,
        },
    )?;
    let progress = bar(files.len());
    let started = Instant::now();
    let report = evaluate_body(model, &files, &options, &mut || progress.inc(1))?;
    let elapsed_secs = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let markdown = markdown(&report, &args, neutral_dir.as_deref(), elapsed_secs);
    println!("{markdown}");
    if let Some(out) = &args.out {
        write_outputs(out, &report, &markdown, &args, elapsed_secs)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn source(args: &Args) -> CalibrationSource {
    if args.tpose {
        CalibrationSource::TPose
    } else {
        CalibrationSource::Motion
    }
}

/// `given`, `calibrated` or both, comma-separated.
fn parse_bodies(text: &str, source: CalibrationSource) -> Result<Vec<BodyCondition>> {
    let mut bodies = Vec::new();
    for name in text.split(',') {
        let body = BodyCondition::from_name(name.trim(), source).with_context(|| {
            format!(
                "--body must list given and/or calibrated, got {}",
                tracksuit_fs::escape::escaped(text)
            )
        })?;
        if !bodies.contains(&body) {
            bodies.push(body);
        }
    }
    Ok(bodies)
}

fn markdown(report: &BodyReport, args: &Args, neutral: Option<&Path>, elapsed_secs: f64) -> String {
    let mut text = format!(
        "# Evaluation\n\nThe shipped engine fed each clip's virtual trackers as a {} Hz tracker stream (as `tracksuit convert` runs a log). model `{}`, data `{}`, trackers `{}` (seed {}), {} clips, {} frames per row at {} fps (every frame from the first), {:.1} s; IK-only neutral pose: {}; model_ik: foot IK ({} knee damping){}; trackers {}. Bodies: `given` = the clip's own skeleton and true measurements (an oracle), `calibrated` = the character calibrated from {}.\n\n",
        report.tracker_rate_hz,
        shown(&args.model),
        shown(&args.data),
        report.trackers,
        args.seed,
        report.clips,
        report.frames,
        report.fps,
        elapsed_secs,
        neutral.map_or("none".to_string(), |p| format!("mean of `{}`", p.display())),
        args.knee_damping,
        if args.no_wrist_ik {
            ""
        } else {
            " and wrist IK"
        },
        if args.no_filter {
            "unfiltered"
        } else {
            "smoothed by the One Euro filter"
        },
        match source(args) {
            CalibrationSource::Motion =>
                "the tracker stream alone (`fit_calibration` on the whole clip, as `convert` calibrates a log)",
            CalibrationSource::TPose =>
                "a T-pose second synthesised at the clip's start with the clip's tracker offsets and noise",
        }
    );
    text += "## Table 1: accuracy and smoothness\n\nMPJPE and MPJRE over the 21 body joints, world positions (MPJRE: geodesic angle of the local rotation error); jitter in 10^2 m/s^3.\n\n| body | method | delay | MPJPE (cm) | MPJRE (deg) | jitter | tracker-to-joint (cm) |\n| --- | --- | --- | --- | --- | --- | --- |\n";
    for (body, methods) in &report.bodies {
        for (method, delays) in methods {
            for (delay, m) in delays {
                text += &format!(
                    "| {body} | {method} | {delay} | {:.2} | {:.2} | {:.4} | {:.2} |\n",
                    m.mpjpe_cm, m.mpjre_deg, m.jitter, m.tracker_dist_cm
                );
            }
        }
    }
    text += &format!("| motion data | | | | | {:.4} | |\n\n", report.data.jitter);
    text += "## Table 2: foot skating (cm per frame)\n\n| body | method | delay | FS1 (H = 25 cm) | FS2 (contact from the data) |\n| --- | --- | --- | --- | --- |\n";
    for (body, methods) in &report.bodies {
        for (method, delays) in methods {
            for (delay, m) in delays {
                text += &format!(
                    "| {body} | {method} | {delay} | {:.4} | {:.4} |\n",
                    m.fs1, m.fs2
                );
            }
        }
    }
    text += &format!(
        "| motion data | | | {:.4} | {:.4} |\n\n",
        report.data.fs1, report.data.fs2
    );
    text += "## Figure 5: mean distance between the live trackers and their joints, per delay\n\n![figure 5](figure5.svg)\n";
    if !report.skipped.is_empty() {
        text += &format!(
            "\n{} files skipped (listed in metrics.json)\n",
            report.skipped.len()
        );
    }
    text
}

fn figure5(report: &BodyReport) -> String {
    let colours = [
        ("ik_only", "#888888", "#bbbbbb"),
        ("model", "#d62728", "#ff9896"),
        ("model_ik", "#1f77b4", "#aec7e8"),
    ];
    let names: Vec<(String, &str, &str, &str)> = report
        .bodies
        .keys()
        .flat_map(|body| {
            colours.iter().map(move |(method, given, calibrated)| {
                let colour = if body == "given" { *given } else { *calibrated };
                (format!("{body} {method}"), body.as_str(), *method, colour)
            })
        })
        .collect();
    let series: Vec<Series<'_>> = names
        .iter()
        .filter_map(|(name, body, method, colour)| {
            let delays = report.bodies.get(*body)?.get(*method)?;
            Some(Series {
                name,
                colour,
                points: delays
                    .iter()
                    .map(|(d, m)| (*d as f64, m.tracker_dist_cm))
                    .collect(),
            })
        })
        .collect();
    line_chart(
        "Tracker-to-joint distance per delay",
        "delay (frames)",
        "distance (cm)",
        &series,
    )
}

fn write_outputs(
    out: &Path,
    report: &BodyReport,
    markdown: &str,
    args: &Args,
    elapsed_secs: f64,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", shown(out)))?;
    let json = serde_json::json!({
        "model": args.model.display().to_string(),
        "data": args.data.display().to_string(),
        "seed": args.seed,
        "knee_damping": args.knee_damping,
        "wrist_ik": !args.no_wrist_ik,
        "foot_lock": !args.no_foot_lock,
        "filter": !args.no_filter,
        "calibration": source(args).name(),
        "trackers": report.trackers,
        "tracker_rate_hz": report.tracker_rate_hz,
        "clips": report.clips,
        "frames": report.frames,
        "fps": report.fps,
        "seconds": elapsed_secs,
        "bodies": report.bodies,
        "data_metrics": report.data,
        "per_clip": report.per_clip,
        "skipped": report.skipped,
    });
    tracksuit_fs::write_atomically(
        &out.join("metrics.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    tracksuit_fs::write_atomically(&out.join("report.md"), markdown.as_bytes())?;
    tracksuit_fs::write_atomically(&out.join("figure5.svg"), figure5(report).as_bytes())?;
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
        assert!(
            parse_delays("0,5").is_err() && parse_delays("1..11").is_err(),
            "delays are 1..=10"
        );
    }

    #[test]
    fn bodies_parse_once_each() {
        assert_eq!(
            parse_bodies("given,calibrated,given", CalibrationSource::Motion).unwrap(),
            vec![
                BodyCondition::Given,
                BodyCondition::Calibrated(CalibrationSource::Motion)
            ]
        );
        assert!(parse_bodies("oracle", CalibrationSource::TPose).is_err());
    }
}
