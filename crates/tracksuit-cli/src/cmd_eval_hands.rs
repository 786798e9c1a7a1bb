//! `tracksuit eval-hands --data DIR --model hand.onnx --mean-from TRAIN_DIR`: the hand model
//! against the mean-pose and flat-hand baselines.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use crate::output::shown;
use tracksuit_eval::{evaluate_hands, mean_finger_pose};
use tracksuit_infer::resolve_model_path as resolve;
use tracksuit_infer::{HandModel, ModelOptions};
use tracksuit_mocap::bvh_files;

/// Arguments of `tracksuit eval-hands`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of BVH motion with fingers (e.g. $TRACKSUIT_DATA/mixamo/test).
    #[arg(long)]
    data: PathBuf,
    /// Hand model (ONNX).
    #[arg(long, default_value = "models/hand.onnx")]
    model: PathBuf,
    /// Training folder whose mean finger pose is the baseline (e.g. $TRACKSUIT_DATA/mixamo/train).
    #[arg(long)]
    mean_from: PathBuf,
    /// Folder for hand_metrics.json (default: print only).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let files = bvh_files(&args.data);
    anyhow::ensure!(!files.is_empty(), "no .bvh files in {}", shown(&args.data));
    let train = bvh_files(&args.mean_from);
    anyhow::ensure!(
        !train.is_empty(),
        "no .bvh files in {}",
        shown(&args.mean_from)
    );
    let mean = mean_finger_pose(&train, 30.0)?;
    let mut model = HandModel::load(&resolve(&args.model), &ModelOptions::default())?;
    let report = evaluate_hands(&mut model, &files, &mean, 30.0, &mut || {})?;
    println!(
        "hand model `{}` on `{}`: {} clips, {} frames at 30 fps",
        shown(&args.model),
        shown(&args.data),
        report.clips,
        report.frames
    );
    println!(
        "| method | finger rotation (deg, geodesic) | fingertip vs wrist (cm) |\n| --- | --- | --- |"
    );
    for (name, m) in [
        ("hand model", &report.model),
        ("training mean pose", &report.mean_pose),
        ("flat T-pose hand", &report.flat_hand),
    ] {
        println!(
            "| {name} | {:.2} | {:.2} |",
            m.finger_rot_deg, m.fingertip_cm
        );
    }
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", shown(out)))?;
        let json = serde_json::json!({ "model": args.model.display().to_string(), "data": args.data.display().to_string(), "report": report });
        tracksuit_fs::write_atomically(
            &out.join("hand_metrics.json"),
            serde_json::to_string_pretty(&json)?.as_bytes(),
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
