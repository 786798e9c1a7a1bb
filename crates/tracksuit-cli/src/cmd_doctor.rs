//! `tracksuit doctor`: what tracksuit found on this machine (ONNX Runtime, models).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;

use tracksuit_infer::{describe, runtime_search_paths, ModelOptions, OnnxModel, Runtime};
use crate::model_path::resolve;

/// Arguments of `tracksuit doctor`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of the models.
    #[arg(long, default_value = "models")]
    models: PathBuf,
}

const MODELS: [&str; 3] = ["body.onnx", "hand.onnx", "body_paper.onnx"];

fn report_model(path: &Path) -> bool {
    if !path.is_file() {
        println!("  {:<18} missing ({})", file_name(path), path.display());
        return false;
    }
    match OnnxModel::load(path, &ModelOptions::default()) {
        Ok(model) => {
            let meta = model.metadata();
            let config = meta.get("tracksuit.config").map_or("?", String::as_str);
            let date = meta.get("tracksuit.created").map_or("?", String::as_str);
            let size_mb = std::fs::metadata(path).map(|m| m.len() as f64 / 1e6).unwrap_or(0.0);
            println!("  {:<18} ok: {} ({size_mb:.1} MB, config {config}, trained {date})", file_name(path), model.signature());
            true
        }
        Err(e) => {
            println!("  {:<18} unusable: {e}", file_name(path));
            false
        }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    println!("tracksuit {}", env!("CARGO_PKG_VERSION"));
    println!("ONNX Runtime: {}", describe());
    let runtime_ok = Runtime::get().is_ok();
    if !runtime_ok {
        println!("  searched: {}", runtime_search_paths().iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "));
    }
    println!("models in {}:", args.models.display());
    let models_ok = runtime_ok && MODELS.iter().take(2).map(|m| report_model(&resolve(&args.models).join(m))).fold(true, |a, b| a & b);
    if runtime_ok {
        report_model(&resolve(&args.models).join(MODELS[2]));
    }
    Ok(if runtime_ok && models_ok { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
