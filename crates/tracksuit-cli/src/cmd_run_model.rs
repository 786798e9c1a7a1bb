//! `tracksuit run-model --model M.onnx --input in.npy --output out.npy`: runs any tracksuit
//! model on a batch of rows, through the same Rust path the engine uses (parity checks,
//! debugging).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use tracksuit_fs::npy::{read_f32_array, write_f32_array};
use tracksuit_infer::{ModelOptions, OnnxModel};

/// Arguments of `tracksuit run-model`.
#[derive(clap::Args)]
pub struct Args {
    /// Model (ONNX, one input and one output, a dynamic batch axis first).
    #[arg(long)]
    model: PathBuf,
    /// Input rows (`.npy`, f32, first axis the batch).
    #[arg(long)]
    input: PathBuf,
    /// Output rows (`.npy`, f32), written atomically.
    #[arg(long)]
    output: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let (shape, values) = read_f32_array(&args.input)?;
    let batch = *shape.first().context("the input array has no batch axis")?;
    let mut model = OnnxModel::load(&args.model, &ModelOptions::default())?;
    let out = model.run_f32(&values, batch)?;
    let out_shape: Vec<usize> = match model.outputs().first() {
        Some(info) => std::iter::once(batch).chain(info.shape.iter().skip(1).map(|d| d.unwrap_or(1))).collect(),
        None => vec![batch, out.len() / batch.max(1)],
    };
    write_f32_array(&args.output, &out_shape, &out)?;
    println!("{}: {} rows -> {}", args.model.display(), batch, args.output.display());
    Ok(ExitCode::SUCCESS)
}
