//! The default int8 body model (workspace `models/body_int8.onnx`) gives a window the same
//! output alone as inside a batch of many different windows, so the batched converter, the
//! frame-by-frame engine and `tracksuit eval` see the same numbers for the same window. (The
//! earlier int8 model took its activation scale over the whole batch: up to 2.34 degrees apart.)
//! Skipped when the model or ONNX Runtime is missing.

use std::path::{Path, PathBuf};

use tracksuit_infer::{
    BODY_FEATURES, BODY_MEASUREMENTS, BodyModel, ModelOptions, OnnxModel, Runtime,
};

/// Largest difference allowed between a window's outputs alone and in a batch (issue 12:
/// 1e-4 in the network's outputs; measured 0 on an AVX2 EPYC, 1 and 2 threads).
const BATCH_TOLERANCE: f32 = 1e-4;
/// Windows in the batch: the 8 fixture rows and blends of them.
const WINDOWS: usize = 64;

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// The model path and the fixture rows (`[8, 910]`), or None (with a line saying why) to skip.
fn setup() -> Option<(PathBuf, Vec<f32>)> {
    let path = models_dir().join("body_int8.onnx");
    if !path.is_file() {
        tracksuit_testkit::skip("models/body_int8.onnx not made yet");
        return None;
    }
    if let Err(error) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("models/body_int8.onnx: {error}"));
        return None;
    }
    let fixture = models_dir().join("fixtures/body_int8_input.npy");
    let (_, rows) = tracksuit_fs::npy::read_f32_array(&fixture)
        .unwrap_or_else(|e| panic!("{}: {e}", fixture.display()));
    Some((path, rows))
}

/// `WINDOWS` different rows of `width` values: the fixture rows, then blends of two of them
/// with a growing weight (every one different, every one a plausible window).
fn blended_rows(fixture: &[f32], width: usize) -> Vec<f32> {
    let rows: Vec<&[f32]> = fixture.chunks_exact(width).collect();
    assert!(rows.len() >= 2, "the fixture has {} rows", rows.len());
    let mut out = Vec::with_capacity(WINDOWS * width);
    for k in 0..WINDOWS {
        let (a, b) = (rows[k % rows.len()], rows[(3 * k + 1) % rows.len()]);
        let t = if k < rows.len() {
            0.0
        } else {
            k as f32 / WINDOWS as f32
        };
        out.extend(a.iter().zip(b).map(|(x, y)| x * (1.0 - t) + y * t));
    }
    out
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Every output of every row of `input` run alone against the same row in the whole batch.
fn alone_vs_batch(model: &mut OnnxModel, input: &[f32], width: usize) -> f32 {
    let batch = input.len() / width;
    let together = model
        .run_f32_outputs(input, batch)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut worst = 0.0f32;
    for (row, window) in input.chunks_exact(width).enumerate() {
        let alone = model
            .run_f32_outputs(window, 1)
            .unwrap_or_else(|e| panic!("{e}"));
        for (one, all) in alone.iter().zip(&together) {
            worst = worst.max(max_abs_diff(
                one,
                &all[row * one.len()..(row + 1) * one.len()],
            ));
        }
    }
    worst
}

#[test]
fn int8_window_alone_equals_it_in_a_batch_of_different_windows() {
    let Some((path, fixture)) = setup() else {
        return;
    };
    let width = BODY_FEATURES + BODY_MEASUREMENTS;
    let input = blended_rows(&fixture, width);
    for threads in [1, 2] {
        let options = ModelOptions {
            intra_threads: threads,
        };
        let mut body = BodyModel::load(&path, &options).unwrap_or_else(|e| panic!("{e}"));
        let worst = alone_vs_batch(body.model(), &input, width);
        println!(
            "{threads} threads: window alone vs in a batch of {WINDOWS}: max abs diff {worst:e}"
        );
        assert!(
            worst <= BATCH_TOLERANCE,
            "{threads} threads: max abs diff {worst} > {BATCH_TOLERANCE}"
        );
    }
}

/// The engine's path (one 900-value window at a time, the body measurements appended by
/// `BodyModel`) against the converter's (all windows in one batch), root output included.
#[test]
fn int8_frame_by_frame_equals_batched_through_body_model() {
    let Some((path, fixture)) = setup() else {
        return;
    };
    let width = BODY_FEATURES + BODY_MEASUREMENTS;
    let rows = blended_rows(&fixture, width);
    let mut measurements = [0.0f32; BODY_MEASUREMENTS];
    measurements.copy_from_slice(&fixture[BODY_FEATURES..width]);
    let windows: Vec<f32> = rows
        .chunks_exact(width)
        .flat_map(|r| r[..BODY_FEATURES].to_vec())
        .collect();
    let mut body =
        BodyModel::load(&path, &ModelOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(body.reads_body() && body.has_root());
    body.set_body_measurements(&measurements);
    let (pose_size, root_size) = (
        tracksuit_infer::BODY_OUTPUT_SIZE,
        tracksuit_infer::BODY_ROOT_OUTPUT_SIZE,
    );
    let mut pose = vec![0.0; WINDOWS * pose_size];
    let mut root = vec![0.0; WINDOWS * root_size];
    body.run_with_root_into(&windows, WINDOWS, &mut pose, &mut root)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut worst = 0.0f32;
    for (k, window) in windows.chunks_exact(BODY_FEATURES).enumerate() {
        let (mut one_pose, mut one_root) = (vec![0.0; pose_size], vec![0.0; root_size]);
        body.run_with_root_into(window, 1, &mut one_pose, &mut one_root)
            .unwrap_or_else(|e| panic!("{e}"));
        worst = worst.max(max_abs_diff(
            &one_pose,
            &pose[k * pose_size..(k + 1) * pose_size],
        ));
        worst = worst.max(max_abs_diff(
            &one_root,
            &root[k * root_size..(k + 1) * root_size],
        ));
    }
    println!("frame by frame vs batched: max abs diff {worst:e}");
    assert!(
        worst <= BATCH_TOLERANCE,
        "max abs diff {worst} > {BATCH_TOLERANCE}"
    );
}
