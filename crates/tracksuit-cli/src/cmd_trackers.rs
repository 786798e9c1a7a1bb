//! `tracksuit trackers MOTION.bvh -o LOG.csv`: virtual trackers of a motion as a tracker log.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use rand::SeedableRng;
use rand::rngs::StdRng;

use tracksuit_mocap::load_clip;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, frames_to_samples, tracker_frames};
use tracksuit_trackers::{TrackerLogWriter, TrackerOffset};

use crate::arg_bounds;
use crate::noise_args::NoiseArgs;
use crate::output::{prepare_output, seconds, shown};

/// Arguments of `tracksuit trackers`.
#[derive(clap::Args)]
pub struct Args {
    /// Motion file (BVH of a known rig: Bandai Namco, Mixamo or the tracksuit character).
    motion: PathBuf,
    /// Tracker log to write (CSV, docs/tracker-log.md).
    #[arg(short, long)]
    output: PathBuf,
    /// Tracker rate in Hz, 1..=2000 (Vive trackers report at about 90).
    #[arg(long, default_value_t = 90.0, value_parser = arg_bounds::tracker_rate_hz)]
    rate: f32,
    #[command(flatten)]
    noise: NoiseArgs,
    /// Seed of the noise and offsets.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Replace OUTPUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    prepare_output(&args.output, args.force)?;
    let clip = load_clip(&args.motion)?;
    let mut rng = StdRng::seed_from_u64(args.seed);
    let (offset_m, offset_rad) = args.noise.offset_sigmas();
    let offsets = (offset_m > 0.0 || offset_rad > 0.0)
        .then(|| std::array::from_fn(|_| TrackerOffset::random(offset_m, offset_rad, &mut rng)));
    let reading = args.noise.noise();
    let noise = (reading.pos_sigma_m > 0.0 || reading.rot_sigma_rad > 0.0).then_some(reading);
    let frames = tracker_frames(
        &clip,
        args.rate,
        &VirtualTrackerOptions { offsets, noise },
        &mut rng,
    )?;
    let mut writer = TrackerLogWriter::create(&args.output)?;
    for sample in frames_to_samples(&frames) {
        writer.write_sample(&sample)?;
    }
    let rows = writer.rows_written();
    writer
        .finish()
        .with_context(|| format!("writing {}", shown(&args.output)))?;
    println!(
        "{}: {} frames at {} Hz ({}), {rows} readings -> {}",
        shown(&args.motion),
        frames.len(),
        args.rate,
        seconds(f64::from(clip.duration_secs())),
        shown(&args.output)
    );
    Ok(ExitCode::SUCCESS)
}
