//! `tracksuit trackers MOTION.bvh -o LOG.csv`: virtual trackers of a motion as a tracker log.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;

use tracksuit_mocap::virtual_trackers::{frames_to_samples, tracker_frames, VirtualTrackerOptions};
use tracksuit_mocap::load_clip;
use tracksuit_trackers::{TrackerLogWriter, TrackerOffset};

use crate::noise_args::NoiseArgs;
use crate::output::prepare_output;

/// Arguments of `tracksuit trackers`.
#[derive(clap::Args)]
pub struct Args {
    /// Motion file (BVH of a known rig: Bandai Namco, Mixamo or the tracksuit character).
    motion: PathBuf,
    /// Tracker log to write (CSV, docs/tracker-log.md).
    #[arg(short, long)]
    output: PathBuf,
    /// Tracker rate in Hz (Vive trackers report at about 90).
    #[arg(long, default_value_t = 90.0)]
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
    anyhow::ensure!(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 2000.0, "--rate must be in (0, 2000] Hz");
    args.noise.validate()?;
    prepare_output(&args.output, args.force)?;
    let clip = load_clip(&args.motion)?;
    let mut rng = StdRng::seed_from_u64(args.seed);
    let (offset_m, offset_rad) = args.noise.offset_sigmas();
    let offsets = (offset_m > 0.0 || offset_rad > 0.0).then(|| std::array::from_fn(|_| TrackerOffset::random(offset_m, offset_rad, &mut rng)));
    let reading = args.noise.noise();
    let noise = (reading.pos_sigma_m > 0.0 || reading.rot_sigma_rad > 0.0).then_some(reading);
    let frames = tracker_frames(&clip, args.rate, &VirtualTrackerOptions { offsets, noise }, &mut rng)?;
    let mut writer = TrackerLogWriter::create(&args.output)?;
    for sample in frames_to_samples(&frames) {
        writer.write_sample(&sample)?;
    }
    let rows = writer.rows_written();
    writer.finish().with_context(|| format!("writing {}", args.output.display()))?;
    println!(
        "{}: {} frames at {} Hz ({:.1} s), {rows} readings -> {}",
        args.motion.display(),
        frames.len(),
        args.rate,
        clip.duration_secs(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
