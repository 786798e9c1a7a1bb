//! `tracksuit compare TRUTH.bvh OUT.bvh`: one animation scored against another on the
//! character's body joints (MPJPE, geodesic local rotation error, best time shift): the
//! user's path of `docs/metrics.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use tracksuit_eval::{DEFAULT_MAX_SHIFT_FRAMES, TimeShift, compare_clips};
use tracksuit_mocap::load_clip;

use crate::output::shown;

/// Largest `--shift`, frames either way.
const MAX_SHIFT_FRAMES: i64 = 10_000;

/// Arguments of `tracksuit compare`.
#[derive(clap::Args)]
pub struct Args {
    /// The reference motion (e.g. `tracksuit retarget CLIP.bvh -o GT.bvh --fps 30`).
    truth: PathBuf,
    /// The motion to score (e.g. `tracksuit convert LOG.csv -o OUT.bvh`), resampled to the
    /// reference's frame rate.
    output: PathBuf,
    /// Time shift: `auto` (the shift within +-15 frames with the lowest MPJPE) or a number of
    /// frames N (output frame k + N against reference frame k).
    #[arg(long, default_value = "auto")]
    shift: String,
    /// Print one JSON object instead of the sentence.
    #[arg(long)]
    json: bool,
}

fn parse_shift(text: &str) -> Result<TimeShift> {
    if text == "auto" {
        return Ok(TimeShift::Auto {
            max_frames: DEFAULT_MAX_SHIFT_FRAMES,
        });
    }
    let frames: i64 = text.parse().ok().with_context(|| {
        format!(
            "--shift must be auto or a whole number of frames, got {}",
            tracksuit_fs::escape::escaped(text)
        )
    })?;
    anyhow::ensure!(
        frames.abs() <= MAX_SHIFT_FRAMES,
        "--shift must be within +-{MAX_SHIFT_FRAMES} frames"
    );
    Ok(TimeShift::Frames(frames))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let shift = parse_shift(&args.shift)?;
    let truth = load_clip(&args.truth)?;
    let output = load_clip(&args.output)?;
    let c = compare_clips(&truth, &output, shift)?;
    if args.json {
        println!("{}", serde_json::to_string(&c)?);
    } else {
        println!(
            "{} against {}: MPJPE {:.2} cm, local rotations {:.2} deg (21 body joints), shift {} frames, {} frames at {} fps",
            shown(&args.output),
            shown(&args.truth),
            c.mpjpe_cm,
            c.mpjre_deg,
            c.shift_frames,
            c.frames,
            c.fps
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifts_parse() {
        assert!(matches!(
            parse_shift("auto").unwrap(),
            TimeShift::Auto { .. }
        ));
        assert_eq!(parse_shift("-3").unwrap(), TimeShift::Frames(-3));
        assert!(parse_shift("x").is_err() && parse_shift("99999999").is_err());
    }
}
