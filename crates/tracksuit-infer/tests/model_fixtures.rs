//! Parity of the trained models (workspace `models/`) with their Python fixtures.
//! A model that is not trained yet is skipped; a model without fixtures fails. A body model
//! with the root output (`root_pose`) also needs `<name>_root_output.npy` and matches it.

use std::path::{Path, PathBuf};

use tracksuit_infer::{
    BodyModel, FixtureCheck, HandModel, InferError, ModelOptions, Runtime, fixture_check,
    fixture_check_output,
};

/// Float models against their PyTorch fixtures (measured: at most 6.3e-7).
const TOLERANCE: f32 = 1e-4;

/// The int8 model against its own onnxruntime fixture, made on another machine. Its integer
/// sums are exact on every CPU (u8u8 weights: no saturating u8s8 kernel; measured on an AVX2
/// EPYC without VNNI, onnxruntime equals the onnx reference evaluator bit for bit,
/// `training/tests/test_quantize.py`), so a CPU can only differ in float rounding (Elu's exp,
/// the scale products), by an ulp here and there. Measured how far an ulp moves the output:
/// nudging every input by one ulp changed the fixture rows by at most 0.0023 and 264 rows by at
/// most 0.011 (a rounding flip to the next uint8 code, carried through the layers). Twice that
/// worst case; the old batch-scaled model's saturation gave 0.030 here, full-range int8 codes 0.22.
const INT8_TOLERANCE: f32 = 0.02;

fn tolerance(name: &str) -> f32 {
    if name.ends_with("_int8") {
        INT8_TOLERANCE
    } else {
        TOLERANCE
    }
}

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// Loads through the typed wrapper that checks each model's signature, then runs the fixture.
fn fixture_run(
    name: &str,
    path: &Path,
    input: &Path,
    output: &Path,
) -> Result<FixtureCheck, InferError> {
    let options = ModelOptions::default();
    if name.starts_with("hand") {
        fixture_check(HandModel::load(path, &options)?.model(), input, output)
    } else {
        fixture_check(BodyModel::load(path, &options)?.model(), input, output)
    }
}

fn parity(name: &str) {
    let dir = models_dir();
    let model_path = dir.join(format!("{name}.onnx"));
    if !model_path.is_file() {
        tracksuit_testkit::skip(format_args!("models/{name}.onnx not trained yet"));
        return;
    }
    let input = dir.join(format!("fixtures/{name}_input.npy"));
    let output = dir.join(format!("fixtures/{name}_output.npy"));
    assert!(
        input.is_file() && output.is_file(),
        "models/{name}.onnx has no fixtures: expected {} and {}",
        input.display(),
        output.display()
    );
    if let Err(error) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("models/{name}.onnx: {error}"));
        return;
    }
    let check = fixture_run(name, &model_path, &input, &output).unwrap_or_else(|e| panic!("{e}"));
    report(
        name,
        if name.starts_with("hand") {
            "finger_pose_6d"
        } else {
            "body_pose_6d"
        },
        &check,
    );
    if !name.starts_with("hand") {
        root_parity(name, &model_path, &input);
    }
}

fn report(name: &str, output: &str, check: &FixtureCheck) {
    println!(
        "models/{name}.onnx {output}: {} rows, max abs diff {:e}",
        check.rows, check.max_abs_diff
    );
    let tolerance = tolerance(name);
    assert!(
        check.max_abs_diff <= tolerance,
        "models/{name}.onnx {output}: max abs diff {} > {tolerance}",
        check.max_abs_diff
    );
}

/// The root output, when the model has one, against `<name>_root_output.npy`; a model without
/// it must not ship a root fixture (a stale one would mean the files do not belong together).
fn root_parity(name: &str, model_path: &Path, input: &Path) {
    let root_fixture = models_dir().join(format!("fixtures/{name}_root_output.npy"));
    let mut body =
        BodyModel::load(model_path, &ModelOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    if !body.has_root() {
        assert!(
            !root_fixture.is_file(),
            "models/{name}.onnx has no root output but {} exists",
            root_fixture.display()
        );
        return;
    }
    assert!(
        root_fixture.is_file(),
        "models/{name}.onnx has a root output but no {}",
        root_fixture.display()
    );
    let check = fixture_check_output(body.model(), input, &root_fixture, 1)
        .unwrap_or_else(|e| panic!("{e}"));
    report(name, "root_pose", &check);
}

#[test]
fn body_matches_fixtures() {
    parity("body");
}

#[test]
fn hand_matches_fixtures() {
    parity("hand");
}

#[test]
fn body_paper_matches_fixtures() {
    parity("body_paper");
}

#[test]
fn hand_paper_matches_fixtures() {
    parity("hand_paper");
}

#[test]
fn body_int8_matches_fixtures() {
    parity("body_int8");
}
