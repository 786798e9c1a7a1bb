//! `tracksuit calibrate LOG.csv -o me.json`: the user's body (proportions and each tracker's
//! offset) from a tracker log, written as a calibration file for `convert --calibration`.
//! From a T-pose range of the log (`--tpose START..END`), or from the motion itself.

use std::ops::Range;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use glam::Vec3;

use tracksuit_convert::{CALIBRATION_RATE_HZ, CalibrationSample, ConvertError, SampleOptions};
use tracksuit_engine::{
    Calibration, CalibrationOptions, Engine, EngineConfig, FitOptions, Models, fit_calibration,
};
use tracksuit_infer::{BodyModel, ModelOptions};
use tracksuit_math::{Skeleton, character};
use tracksuit_trackers::{ReadMode, TrackerFrame, TrackerRole};

use crate::arg_bounds::{self, capped_threads, cores};
use crate::interrupt;
use crate::output::{prepare_output, seconds, shown};
use crate::trunk_shape_args::TrunkShapeArgs;
use tracksuit_infer::resolve_model_path as resolve;
use tracksuit_math::TrunkShape;

/// Fewest frames of a T-pose (a third of a second at 30 fps).
const MIN_TPOSE_FRAMES: usize = 10;

/// Shortest motion a calibration is fitted to, seconds.
const MIN_MOTION_SECS: f64 = 3.0;

/// Trackers moving less than this (RMS about their mean, metres) hold no motion to fit.
const MOVING_RMS_M: f32 = 0.05;

/// Trackers moving more than this during the T-pose (RMS about their mean, metres) make the
/// T-pose estimate doubtful.
const TPOSE_STILL_RMS_M: f32 = 0.02;

/// Arguments of `tracksuit calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// The tracker log (docs/tracker-log.md).
    log: PathBuf,
    /// The calibration file to write (JSON, docs/engine.md).
    #[arg(short, long)]
    output: PathBuf,
    /// Seconds from the log's first reading where the user stands in the T-pose (arms out,
    /// palms down), e.g. `0.5..2`; without it the body is fitted to the motion.
    #[arg(long, value_parser = arg_bounds::tpose_range_secs, value_name = "START..END")]
    tpose: Option<Range<f64>>,
    /// The user's height (top of the head above the floor), metres, if known.
    #[arg(long, value_parser = arg_bounds::height_m, value_name = "M")]
    height: Option<f32>,
    /// Replace the output if it exists.
    #[arg(long)]
    force: bool,
    /// Skip malformed, implausible and out-of-order rows (counted) instead of failing at the
    /// first one.
    #[arg(long)]
    lenient: bool,
    /// The trunk shape the calibrated body gets.
    #[command(flatten)]
    trunk: TrunkShapeArgs,
    /// Body model that poses the motion for the fit.
    #[arg(long, default_value = "models/body_int8.onnx")]
    model: PathBuf,
    /// ONNX Runtime threads (default: one per core; capped at twice the cores).
    #[arg(long, value_parser = arg_bounds::thread_count)]
    threads: Option<usize>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    anyhow::ensure!(args.log.exists(), "{} does not exist", shown(&args.log));
    prepare_output(&args.output, args.force)?;
    interrupt::install();
    let Some(sample) = read_sample(&args)? else {
        return Ok(interrupted());
    };
    let base = character::skeleton();
    let trunk = args.trunk.load()?;
    let estimate = check_trackers(&sample)
        .and_then(|()| estimate(&args, &sample, &base, trunk))
        .with_context(|| shown(&args.log))?;
    if interrupt::requested() {
        return Ok(interrupted());
    }
    estimate.calibration.save(&args.output)?;
    report(&args, &sample, &estimate);
    Ok(ExitCode::SUCCESS)
}

/// Exit status 130, nothing written.
fn interrupted() -> ExitCode {
    eprintln!("interrupted: nothing written");
    ExitCode::from(130)
}

/// The frames of the log the calibration needs; `None` when interrupted.
fn read_sample(args: &Args) -> Result<Option<CalibrationSample>> {
    let options = SampleOptions {
        tpose_secs: args.tpose.clone(),
        mode: if args.lenient {
            ReadMode::Lenient
        } else {
            ReadMode::Strict
        },
        ..SampleOptions::default()
    };
    match CalibrationSample::read(&args.log, &options, &interrupt::requested) {
        Ok(sample) => Ok(Some(sample)),
        Err(ConvertError::Interrupted) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// The calibration: from the T-pose, refined by the motion when the log holds some (the
/// T-pose's alone, with a warning, when the refinement fails); else from the motion alone.
fn estimate(
    args: &Args,
    sample: &CalibrationSample,
    base: &Skeleton,
    trunk: Option<TrunkShape>,
) -> Result<Estimate> {
    let Some(range) = &args.tpose else {
        return from_motion(args, sample, base, trunk, None);
    };
    let tpose = from_tpose(sample, range, base, args.height, trunk)?;
    if !has_motion(sample) {
        return Ok(tpose);
    }
    match from_motion(args, sample, base, trunk, Some(tpose.clone())) {
        Ok(refined) => Ok(refined),
        Err(e) => {
            let mut kept = tpose;
            kept.warnings.push(format!(
                "the motion after the T-pose could not refine it ({}): the T-pose's calibration is written",
                crate::error_message(&e)
            ));
            Ok(kept)
        }
    }
}

/// Prints what was found (stdout) and the warnings (stderr).
fn report(args: &Args, sample: &CalibrationSample, estimate: &Estimate) {
    println!(
        "{} -> {}: {}",
        shown(&args.log),
        shown(&args.output),
        estimate.source
    );
    for line in &estimate.lines {
        println!("  {line}");
    }
    for warning in &estimate.warnings {
        eprintln!("warning: {warning}");
    }
    if sample.skipped_rows > 0 {
        eprintln!(
            "note: {} malformed, implausible or out-of-order rows skipped",
            sample.skipped_rows
        );
    }
    if sample.dropped_readings > 0 {
        eprintln!(
            "note: {} non-finite or out-of-order readings dropped",
            sample.dropped_readings
        );
    }
}

/// A calibration and what it was made from.
#[derive(Clone)]
struct Estimate {
    calibration: Calibration,
    /// E.g. `from the T-pose at 0.5 .. 2.0 s (46 frames)`.
    source: String,
    /// What it found: height, segments, offsets, residual (and the fit's warnings).
    lines: Vec<String>,
    /// What the user should know about its quality, beyond the lines.
    warnings: Vec<String>,
}

/// Whether the log holds enough motion beside the T-pose to refine the proportions: at
/// least [`MIN_MOTION_SECS`] of frames in which the trackers move.
fn has_motion(sample: &CalibrationSample) -> bool {
    sample.motion.len() as f64 >= MIN_MOTION_SECS * CALIBRATION_RATE_HZ
        && movement_rms_m(&sample.motion) > MOVING_RMS_M
}

/// The calibration that best explains the motion (regularised toward the T-pose's, if any):
/// the body model poses the frames, a least-squares fit finds the lengths and offsets.
fn from_motion(
    args: &Args,
    sample: &CalibrationSample,
    base: &Skeleton,
    trunk: Option<TrunkShape>,
    tpose: Option<Estimate>,
) -> Result<Estimate> {
    let motion_secs = sample.motion.len() as f64 / CALIBRATION_RATE_HZ;
    if motion_secs < MIN_MOTION_SECS {
        bail!(
            "the log holds {} of readings: too short to calibrate from the motion (at least {} \
             of ordinary movement, 10 s or more is better), or give a T-pose with --tpose START..END",
            seconds(motion_secs),
            seconds(MIN_MOTION_SECS)
        );
    }
    let threads = args
        .threads
        .map_or_else(cores, |n| capped_threads("threads", n));
    let body = BodyModel::load(
        &resolve(&args.model),
        &ModelOptions {
            intra_threads: threads,
        },
    )?;
    let config = EngineConfig {
        hands: false,
        ..EngineConfig::default()
    };
    let models = Models { body, hand: None };
    let mut engine = Engine::with_calibration(models, base, Calibration::default(), config)?;
    let options = FitOptions {
        height_m: args.height,
        prior: tpose.as_ref().map(|t| t.calibration),
        trunk,
        ..FitOptions::default()
    };
    let fit = fit_calibration(&mut engine, &sample.motion, &options)?;
    let what = format!(
        "the motion of its first {} ({} frames used)",
        seconds(motion_secs),
        fit.frames_used
    );
    let source = match &tpose {
        Some(t) => format!("{}, proportions refined from {what}", t.source),
        None => format!("from {what}"),
    };
    Ok(Estimate {
        lines: fit.summary_lines(base),
        calibration: fit.calibration,
        source,
        warnings: tpose.map(|t| t.warnings).unwrap_or_default(),
    })
}

/// Refuses a log that lacks a tracker: a calibration needs all six.
fn check_trackers(sample: &CalibrationSample) -> Result<()> {
    let missing = sample.missing_roles();
    if !missing.is_empty() {
        let names: Vec<&str> = missing.iter().map(|r| r.name()).collect();
        bail!(
            "the log has no readings of {} (read {}): a calibration needs all six trackers",
            names.join(", "),
            seconds(sample.read_secs)
        );
    }
    Ok(())
}

/// The calibration from the T-pose frames of `range`.
fn from_tpose(
    sample: &CalibrationSample,
    range: &Range<f64>,
    base: &Skeleton,
    height_m: Option<f32>,
    trunk: Option<TrunkShape>,
) -> Result<Estimate> {
    let frames = &sample.tpose;
    if frames.len() < MIN_TPOSE_FRAMES {
        if sample.whole_log && range.start > sample.read_secs {
            bail!(
                "the T-pose {} .. {} starts after the log's end ({} after its first reading)",
                seconds(range.start),
                seconds(range.end),
                seconds(sample.read_secs)
            );
        }
        bail!(
            "the T-pose {} .. {} holds {} frame(s) at 30 fps: too short, it needs at least \
             {MIN_TPOSE_FRAMES} (a third of a second)",
            seconds(range.start),
            seconds(range.end),
            frames.len()
        );
    }
    let options = CalibrationOptions {
        height_m,
        trunk,
        ..CalibrationOptions::default()
    };
    let calibration = Calibration::from_tpose(frames, base, &options)?;
    let mut warnings = Vec::new();
    let movement_m = movement_rms_m(frames);
    if movement_m > TPOSE_STILL_RMS_M {
        warnings.push(format!(
            "the trackers moved {:.1} cm (RMS) during the T-pose: the estimate is doubtful; \
             stand still, arms out, for the range given",
            movement_m * 100.0
        ));
    }
    Ok(Estimate {
        lines: calibration.summary_lines(base),
        calibration,
        source: format!(
            "from the T-pose at {} .. {} ({} frames, trackers still to {:.1} cm RMS)",
            seconds(range.start),
            seconds(range.end),
            frames.len(),
            movement_m * 100.0
        ),
        warnings,
    })
}

/// How much the trackers moved over `frames`: the RMS distance of each reading from its
/// tracker's mean position, metres.
fn movement_rms_m(frames: &[TrackerFrame]) -> f32 {
    let mut squares = 0.0f64;
    let mut count = 0usize;
    for role in TrackerRole::ALL {
        let positions: Vec<Vec3> = frames
            .iter()
            .filter_map(|f| f.pose(role).map(|p| p.pos_world))
            .collect();
        if positions.is_empty() {
            continue;
        }
        let mean = positions.iter().copied().sum::<Vec3>() / positions.len() as f32;
        squares += positions
            .iter()
            .map(|p| f64::from(p.distance_squared(mean)))
            .sum::<f64>();
        count += positions.len();
    }
    (squares / count.max(1) as f64).sqrt() as f32
}

#[cfg(test)]
mod tests {
    use glam::Quat;
    use tracksuit_trackers::TrackerPose;

    use super::*;

    #[test]
    fn movement_is_the_rms_distance_from_the_mean() {
        let frame = |x: f32| {
            let mut f = TrackerFrame::empty(0.0);
            for role in TrackerRole::ALL {
                f.set_pose(
                    role,
                    Some(TrackerPose::new(Vec3::new(x, 1.0, 0.0), Quat::IDENTITY)),
                );
            }
            f
        };
        assert!(movement_rms_m(&[frame(0.0), frame(0.0)]) < 1e-6);
        let moved = movement_rms_m(&[frame(-0.03), frame(0.03)]);
        assert!((moved - 0.03).abs() < 1e-5, "{moved}");
    }
}
