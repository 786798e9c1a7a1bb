//! `tracksuit dataset --body DIR --hands DIR -o OUT`: the training arrays of docs/dataset.md.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};

use tracksuit_dataset::{
    CalibratedBody, DatasetInputs, DatasetOptions, ProportionSpread, TrackerAugmentation,
    build_dataset,
};

use crate::arg_bounds;
use crate::noise_args::NoiseArgs;
use crate::output::shown;

/// Arguments of `tracksuit dataset`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of BVH motion for the body model (repeatable).
    #[arg(long = "body", value_name = "DIR")]
    body: Vec<PathBuf>,
    /// Folder of BVH motion with fingers for the hand model (repeatable).
    #[arg(long = "hands", value_name = "DIR")]
    hands: Vec<PathBuf>,
    /// Output folder (created; its dataset files are replaced).
    #[arg(short, long)]
    output: PathBuf,
    /// Model frame rate.
    #[arg(long, default_value_t = 30.0, value_parser = arg_bounds::fps_f32)]
    fps: f32,
    /// Frames between consecutive windows, 1..=100.
    #[arg(long, default_value_t = 1, value_parser = arg_bounds::stride_frames)]
    stride: usize,
    /// Augmented copies of every body clip (each with fresh offsets and noise), 1..=100.
    #[arg(long, default_value_t = 1, value_parser = arg_bounds::copies)]
    copies: usize,
    /// Also write one copy of every body clip with exact trackers (no noise or offsets).
    #[arg(long)]
    exact_copy: bool,
    #[command(flatten)]
    noise: NoiseArgs,
    /// Random body size per augmented copy: standard deviation of the log scale (0.05: about 5 % of height; 0..=0.3)
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::log_scale_sigma)]
    height_sigma: f32,
    /// Random extra length of the legs, the arms and the trunk per augmented copy: standard deviation of each log scale (0..=0.3)
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::log_scale_sigma)]
    limb_sigma: f32,
    /// Train for a calibrated engine: tell and pose every copy on the skeleton a calibration
    /// would give (the copy's segment lengths, each off by a normal error of this many
    /// millimetres, on the character's bones) while its trackers and targets stay its own, 0..=100
    #[arg(long, value_name = "MM", value_parser = arg_bounds::calibration_error_mm)]
    calibrated_body_mm: Option<f32>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn options(args: &Args) -> DatasetOptions {
    DatasetOptions {
        fps: args.fps,
        stride: args.stride,
        copies: args.copies,
        exact_copy: args.exact_copy,
        augmentation: TrackerAugmentation {
            noise: args.noise.noise(),
            offset_sigma_m: args.noise.offset_sigmas().0,
            offset_sigma_rad: args.noise.offset_sigmas().1,
            proportions: ProportionSpread {
                height_sigma: args.height_sigma,
                limb_sigma: args.limb_sigma,
            },
        },
        calibrated_body: args.calibrated_body_mm.map(|mm| CalibratedBody {
            length_sigma_m: mm / 1000.0,
        }),
        seed: args.seed,
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    anyhow::ensure!(
        !args.body.is_empty() || !args.hands.is_empty(),
        "give at least one --body or --hands folder"
    );
    let inputs = DatasetInputs {
        body_dirs: args.body.clone(),
        hand_dirs: args.hands.clone(),
    };
    let (body, hands) = inputs.files()?;
    let bar = ProgressBar::new((body.len() + hands.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} files ({per_sec}, {eta} left) {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let summary = build_dataset(&inputs, &args.output, &options(&args), &|_| bar.inc(1))?;
    bar.finish_and_clear();
    println!(
        "{}: {} body clips -> {} windows, {} hand clips -> {} samples, in {:.1} s",
        shown(&args.output),
        summary.body_clips,
        summary.body_windows,
        summary.hand_clips,
        summary.hand_samples,
        summary.seconds
    );
    if summary.failed.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "{} files could not be used (listed in manifest.json):",
        summary.failed.len()
    );
    for (path, error) in summary.failed.iter().take(20) {
        eprintln!(
            "  {}: {}",
            shown(path),
            tracksuit_fs::escape::escaped(&error.to_string())
        );
    }
    Ok(ExitCode::from(2))
}
