//! Per-call overhead of `OnnxModel::run_f32` (batch 1) on the tiny test model, and on
//! `models/body.onnx` when it has been trained. Skips (printing why) without the runtime.

use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use tracksuit_infer::{ModelOptions, OnnxModel};

fn bench_model(c: &mut Criterion, label: &str, path: &Path) {
    let mut model = match OnnxModel::load(path, &ModelOptions::default()) {
        Ok(model) => model,
        Err(error) => {
            eprintln!("skipping {label}: {error}");
            return;
        }
    };
    let (Ok(in_row), Ok(out_row)) = (model.input_row_size(), model.output_row_size()) else {
        eprintln!("skipping {label}: not a single-input, single-output model");
        return;
    };
    let input: Vec<f32> = (0..in_row).map(|i| (i as f32 * 0.37).sin()).collect();
    let mut out = vec![0.0f32; out_row];
    c.bench_function(&format!("{label}/run_f32/batch1"), |b| {
        b.iter(|| model.run_f32(std::hint::black_box(&input), 1))
    });
    c.bench_function(&format!("{label}/run_f32_into/batch1"), |b| {
        b.iter(|| model.run_f32_into(std::hint::black_box(&input), 1, &mut out))
    });
}

fn onnx_run(c: &mut Criterion) {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    bench_model(c, "tiny", &crate_dir.join("tests/data/tiny.onnx"));
    let body: PathBuf = crate_dir.join("../../models/body.onnx");
    if body.is_file() {
        bench_model(c, "body", &body);
    } else {
        eprintln!("skipping body: models/body.onnx not trained yet");
    }
}

criterion_group!(benches, onnx_run);
criterion_main!(benches);
