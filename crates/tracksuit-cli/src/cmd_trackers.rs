//! `tracksuit trackers MOTION.bvh -o LOG.csv`: virtual trackers of a motion as a tracker log.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;

use tracksuit_mocap::virtual_trackers::{frames_to_samples, tracker_frames, VirtualTrackerOptions};
use tracksuit_mocap::load_clip;
use tracksuit_trackers::{TrackerLogWriter, TrackerNoise, TrackerOffset};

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
    /// White position noise per reading and axis, millimetres (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    noise_mm: f32,
    /// White rotation noise per reading and axis, degrees (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    noise_deg: f32,
    /// Random rigid tracker-to-joint offset per tracker and axis, millimetres (std).
    #[arg(long, default_value_t = 0.0)]
    offset_mm: f32,
    /// Random rigid rotation offset per tracker and axis, degrees (std).
    #[arg(long, default_value_t = 0.0)]
    offset_deg: f32,
    /// Seed of the noise and offsets.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Replace OUTPUT if it exists.
    #[arg(long)]
    force: bool,
}

fn check_non_negative(values: &[(&str, f32)]) -> Result<()> {
    for (name, v) in values {
        anyhow::ensure!(v.is_finite() && *v >= 0.0, "--{name} must be a non-negative number, got {v}");
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    anyhow::ensure!(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 2000.0, "--rate must be in (0, 2000] Hz");
    check_non_negative(&[("noise-mm", args.noise_mm), ("noise-deg", args.noise_deg), ("offset-mm", args.offset_mm), ("offset-deg", args.offset_deg)])?;
    prepare_output(&args.output, args.force)?;
    let clip = load_clip(&args.motion)?;
    let mut rng = StdRng::seed_from_u64(args.seed);
    let offsets = (args.offset_mm > 0.0 || args.offset_deg > 0.0).then(|| {
        std::array::from_fn(|_| TrackerOffset::random(args.offset_mm * 1e-3, args.offset_deg.to_radians(), &mut rng))
    });
    let noise = (args.noise_mm > 0.0 || args.noise_deg > 0.0).then(|| TrackerNoise::new(args.noise_mm * 1e-3, args.noise_deg.to_radians()));
    let frames = tracker_frames(&clip, args.rate, &VirtualTrackerOptions { offsets, noise }, &mut rng)
        .map_err(|joint| anyhow::anyhow!("the motion's skeleton lacks the tracked joint {joint}"))?;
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
