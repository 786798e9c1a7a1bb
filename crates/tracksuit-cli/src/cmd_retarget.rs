//! `tracksuit retarget IN.bvh -o OUT.bvh`: any known rig onto the tracksuit character.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;

use tracksuit_mocap::{load_clip, save_clip};

use crate::output::prepare_output;

/// Arguments of `tracksuit retarget`.
#[derive(clap::Args)]
pub struct Args {
    /// Motion to read (BVH: Bandai Namco, Mixamo or the tracksuit character).
    input: PathBuf,
    /// BVH to write on the tracksuit character skeleton (centimetres).
    #[arg(short, long)]
    output: PathBuf,
    /// Resample to this frame rate (default: keep the input's).
    #[arg(long)]
    fps: Option<f32>,
    /// Replace OUTPUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    if let Some(fps) = args.fps {
        anyhow::ensure!(fps.is_finite() && fps > 0.0 && fps <= 1000.0, "--fps must be in (0, 1000]");
    }
    prepare_output(&args.output, args.force)?;
    let clip = load_clip(&args.input)?;
    let clip = match args.fps {
        Some(fps) => clip.resampled(fps),
        None => clip,
    };
    save_clip(&clip, &args.output)?;
    println!("{}: {} frames at {:.2} fps -> {}", args.input.display(), clip.len(), clip.fps, args.output.display());
    Ok(ExitCode::SUCCESS)
}
