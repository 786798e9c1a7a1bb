//! `tracksuit retarget IN.bvh -o OUT.bvh`: any known rig onto the tracksuit character.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;

use tracksuit_mocap::{load_clip, save_clip};

use crate::arg_bounds;
use crate::output::{prepare_output, shown};

/// Arguments of `tracksuit retarget`.
#[derive(clap::Args)]
pub struct Args {
    /// Motion to read (BVH: Bandai Namco, Mixamo or the tracksuit character).
    input: PathBuf,
    /// BVH to write on the tracksuit character skeleton (centimetres).
    #[arg(short, long)]
    output: PathBuf,
    /// Resample to this frame rate, 1..=1000 (default: keep the input's).
    #[arg(long, value_parser = arg_bounds::fps_f32)]
    fps: Option<f32>,
    /// Replace OUTPUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    prepare_output(&args.output, args.force)?;
    let clip = load_clip(&args.input)?;
    let clip = match args.fps {
        Some(fps) => clip.resampled(fps),
        None => clip,
    };
    save_clip(&clip, &args.output)?;
    println!(
        "{}: {} frames at {:.2} fps -> {}",
        shown(&args.input),
        clip.len(),
        clip.fps,
        shown(&args.output)
    );
    Ok(ExitCode::SUCCESS)
}
