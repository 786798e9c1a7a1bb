//! `tracksuit run-model --model M.onnx --input in.npy --output out.npy`: runs any tracksuit
//! model on a batch of rows, through the same Rust path the engine uses (parity checks,
//! debugging). A model's further outputs (the body model's `root_pose`) go beside the first,
//! as `out_<name>.npy`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use tracksuit_fs::npy::{read_f32_array, write_f32_array};
use tracksuit_infer::{ModelOptions, OnnxModel};

use crate::output::shown;

/// Arguments of `tracksuit run-model`.
#[derive(clap::Args)]
pub struct Args {
    /// Model (ONNX, one input and one or more outputs, a dynamic batch axis first).
    #[arg(long)]
    model: PathBuf,
    /// Input rows (`.npy`, f32, first axis the batch).
    #[arg(long)]
    input: PathBuf,
    /// Output rows (`.npy`, f32) of the first output, written atomically; output `name` after
    /// the first goes to the same path with `_<name>` before `.npy`.
    #[arg(long)]
    output: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let (shape, values) = read_f32_array(&args.input)?;
    let batch = *shape.first().context("the input array has no batch axis")?;
    let mut model = OnnxModel::load(&args.model, &ModelOptions::default())?;
    let buffers = model.run_f32_outputs(&values, batch)?;
    for (k, (info, out)) in model.outputs().iter().zip(&buffers).enumerate() {
        let out_shape: Vec<usize> = std::iter::once(batch)
            .chain(info.shape.iter().skip(1).map(|d| d.unwrap_or(1)))
            .collect();
        let path = if k == 0 {
            args.output.clone()
        } else {
            beside(&args.output, &info.name)
        };
        write_f32_array(&path, &out_shape, out)?;
        println!(
            "{}: {} rows -> {} ({})",
            shown(&args.model),
            batch,
            shown(&path),
            tracksuit_fs::escape::escaped(&info.name)
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `dir/out.npy` and `name` -> `dir/out_name.npy`.
fn beside(first: &std::path::Path, name: &str) -> PathBuf {
    let stem = first
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    first.with_file_name(format!("{stem}_{name}.npy"))
}
