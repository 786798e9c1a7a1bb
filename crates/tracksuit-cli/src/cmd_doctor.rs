//! `tracksuit doctor`: what tracksuit found on this machine (ONNX Runtime, models, the trunk
//! shape).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;

use tracksuit_infer::{ModelOptions, OnnxModel, Runtime, describe, runtime_search_paths};
use tracksuit_math::TrunkShape;

use crate::output::shown;
use tracksuit_infer::resolve_model_path as resolve;

/// Arguments of `tracksuit doctor`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of the models.
    #[arg(long, default_value = "models")]
    models: PathBuf,
}

/// The models tracksuit needs: the default body model (int8), its fp32 original and the hand model.
const REQUIRED_MODELS: [&str; 3] = ["body_int8.onnx", "body.onnx", "hand.onnx"];
/// Models checked when present: the paper baseline, not shipped, rebuilt by training/scripts/train_shipped.sh.
const OPTIONAL_MODELS: [&str; 1] = ["body_paper.onnx"];

/// Prints one model's line; true when it loads.
fn report_model(path: &Path, required: bool) -> bool {
    if !path.is_file() && !required {
        println!(
            "  {:<18} optional, not installed (the paper baseline: training/scripts/train_shipped.sh rebuilds it)",
            file_name(path)
        );
        return true;
    }
    if !path.is_file() {
        println!("  {:<18} missing ({})", file_name(path), shown(path));
        return false;
    }
    match OnnxModel::load(path, &ModelOptions::default()) {
        Ok(model) => {
            let meta = model.metadata();
            let config = meta.get("tracksuit.config").map_or("?", String::as_str);
            let date = meta.get("tracksuit.created").map_or("?", String::as_str);
            let size_mb = std::fs::metadata(path)
                .map(|m| m.len() as f64 / 1e6)
                .unwrap_or(0.0);
            println!(
                "  {:<18} ok: {} ({size_mb:.1} MB, config {config}, trained {date})",
                file_name(path),
                model.signature()
            );
            true
        }
        Err(e) => {
            println!(
                "  {:<18} unusable: {}",
                file_name(path),
                crate::error_message(&e.into())
            );
            false
        }
    }
}

/// Prints the trunk shape's line (`convert`, `calibrate` and `eval` need it unless told
/// `--no-trunk-shape`); true when it reads.
fn report_trunk_shape(path: &Path) -> bool {
    match TrunkShape::load(path) {
        Ok(_) => {
            println!(
                "  {:<18} ok: where a calibrated body's hips, shoulders and spine joints sit",
                file_name(path)
            );
            true
        }
        Err(e) => {
            println!("  {:<18} unusable: {e}", file_name(path));
            false
        }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| tracksuit_fs::escape::escaped(&n.to_string_lossy()))
        .unwrap_or_default()
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    println!("tracksuit {}", env!("CARGO_PKG_VERSION"));
    println!("ONNX Runtime: {}", describe());
    let runtime_ok = Runtime::get().is_ok();
    if !runtime_ok {
        println!(
            "  searched: {}",
            runtime_search_paths()
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let folder = resolve(&args.models);
    let folder_shown = std::fs::canonicalize(&folder)
        .or_else(|_| std::path::absolute(&folder))
        .unwrap_or_else(|_| folder.clone());
    println!("models in {}:", shown(&folder_shown));
    let trunk_ok = report_trunk_shape(&folder.join("trunk_shape.json"));
    if !runtime_ok {
        println!("  not checked: the models need ONNX Runtime");
        return Ok(ExitCode::FAILURE);
    }
    let required_ok = REQUIRED_MODELS
        .iter()
        .map(|m| report_model(&folder.join(m), true))
        .fold(true, |a, b| a & b);
    for model in OPTIONAL_MODELS {
        report_model(&folder.join(model), false);
    }
    Ok(if required_ok && trunk_ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
