//! Runs the tiny test model (tests/data/tiny.onnx, made by tests/make_test_model.py) against
//! its numpy fixtures, and checks the error cases.

use std::path::{Path, PathBuf};

use tracksuit_infer::{
    BodyModel, HandModel, InferError, ModelOptions, OnnxModel, Runtime, fixture_check,
};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Loads tiny.onnx, or `None` (printing why) when the runtime library is not installed.
fn tiny() -> Option<OnnxModel> {
    if let Err(error) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("{error}"));
        return None;
    }
    match OnnxModel::load(&data("tiny.onnx"), &ModelOptions::default()) {
        Ok(model) => Some(model),
        Err(error) => panic!("tiny.onnx failed to load: {error}"),
    }
}

#[test]
fn tiny_matches_numpy() {
    let Some(mut model) = tiny() else { return };
    let check = fixture_check(
        &mut model,
        &data("tiny_input.npy"),
        &data("tiny_output.npy"),
    )
    .expect("fixture run");
    assert_eq!(check.rows, 5);
    assert!(
        check.max_abs_diff <= 1e-6,
        "max abs diff {}",
        check.max_abs_diff
    );
}

#[test]
fn tiny_declares_its_signature_and_metadata() {
    let Some(model) = tiny() else { return };
    assert_eq!(model.signature(), "x: f32[?, 4] -> y: f32[?, 3]");
    assert_eq!(model.input_row_size().ok(), Some(4));
    assert_eq!(model.output_row_size().ok(), Some(3));
    assert_eq!(
        model.metadata().get("tracksuit.kind").map(String::as_str),
        Some("tiny")
    );
    assert_eq!(
        model.metadata().get("tracksuit.in_dim").map(String::as_str),
        Some("4")
    );
}

#[test]
fn run_into_matches_run_and_rows_are_independent() {
    let Some(mut model) = tiny() else { return };
    let (_, input) = tracksuit_fs::npy::read_f32_array(&data("tiny_input.npy")).expect("fixture");
    let all = model.run_f32(&input, 5).expect("batch 5");
    let mut out = [0.0f32; 3];
    for row in 0..5 {
        model
            .run_f32_into(&input[row * 4..row * 4 + 4], 1, &mut out)
            .expect("batch 1");
        // Batched and single-row kernels may round differently in the last bit.
        for (a, b) in out.iter().zip(&all[row * 3..row * 3 + 3]) {
            assert!((a - b).abs() <= 1e-6, "row {row}: {a} vs {b}");
        }
    }
    assert_eq!(model.run_f32(&[], 0).expect("batch 0"), Vec::<f32>::new());
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let Some(mut model) = tiny() else { return };
    let error = model
        .run_f32(&[0.0; 7], 2)
        .expect_err("7 values for batch 2");
    assert!(
        matches!(
            error,
            InferError::ShapeMismatch {
                what: "input",
                expected: 8,
                got: 7
            }
        ),
        "{error}"
    );
    let mut out = [0.0f32; 2];
    let error = model
        .run_f32_into(&[0.0; 4], 1, &mut out)
        .expect_err("short output buffer");
    assert!(
        matches!(
            error,
            InferError::ShapeMismatch {
                what: "output buffer",
                expected: 3,
                got: 2
            }
        ),
        "{error}"
    );
}

#[test]
fn missing_file_is_model_missing() {
    let path = data("no_such_model.onnx");
    let error = OnnxModel::load(&path, &ModelOptions::default())
        .err()
        .expect("missing file");
    assert!(matches!(error, InferError::ModelMissing { .. }), "{error}");
    assert!(error.to_string().contains("no_such_model.onnx"));
}

#[test]
fn garbage_file_is_not_a_model() {
    if Runtime::get().is_err() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("garbage.onnx");
    std::fs::write(&path, b"this is not a protobuf \x00\xff\x13 at all").expect("write");
    let error = OnnxModel::load(&path, &ModelOptions::default())
        .err()
        .expect("garbage");
    assert!(matches!(error, InferError::NotAModel { .. }), "{error:?}");
    let empty = dir.path().join("empty.onnx");
    std::fs::write(&empty, b"").expect("write");
    let error = OnnxModel::load(&empty, &ModelOptions::default())
        .err()
        .expect("empty");
    assert!(matches!(error, InferError::NotAModel { .. }), "{error:?}");
}

#[test]
fn typed_wrappers_reject_the_wrong_model() {
    if Runtime::get().is_err() {
        return;
    }
    let error = BodyModel::load(&data("tiny.onnx"), &ModelOptions::default())
        .err()
        .expect("body");
    assert!(
        matches!(error, InferError::WrongSignature { .. }),
        "{error}"
    );
    let message = error.to_string();
    assert!(
        message.contains("features: f32[batch, 900] -> body_pose_6d: f32[batch, 10, 120]"),
        "{message}"
    );
    assert!(
        message.contains("x: f32[?, 4] -> y: f32[?, 3]"),
        "{message}"
    );
    let error = HandModel::load(&data("tiny.onnx"), &ModelOptions::default())
        .err()
        .expect("hand");
    assert!(
        matches!(error, InferError::WrongSignature { .. }),
        "{error}"
    );
}

#[test]
fn runtime_describes_itself() {
    let line = tracksuit_infer::describe();
    match Runtime::get() {
        Ok(runtime) => {
            assert!(
                line.contains(&runtime.path().display().to_string()),
                "{line}"
            );
            assert_ne!(runtime.version(), "unknown", "{}", runtime.build_info());
            println!("{line}");
        }
        Err(_) => assert!(line.contains("pip install"), "{line}"),
    }
}

#[test]
fn typed_wrappers_accept_their_signatures() {
    if Runtime::get().is_err() {
        return;
    }
    use tracksuit_infer::{BODY_FEATURES, BODY_OUTPUT_SIZE, HAND_CONTEXT, HAND_OUTPUT_SIZE};
    let mut body =
        BodyModel::load(&data("body_like.onnx"), &ModelOptions::default()).expect("body_like");
    let features: Vec<f32> = (0..2 * BODY_FEATURES).map(|i| i as f32).collect();
    let pose = body.run(&features, 2).expect("body run");
    assert_eq!(pose.len(), 2 * BODY_OUTPUT_SIZE);
    assert_eq!(&pose[..BODY_FEATURES], &features[..BODY_FEATURES]);
    assert_eq!(
        &pose[BODY_FEATURES..BODY_OUTPUT_SIZE],
        &features[..BODY_OUTPUT_SIZE - BODY_FEATURES]
    );
    assert!(matches!(
        body.run(&features, 1),
        Err(InferError::ShapeMismatch { .. })
    ));

    let mut hand = HandModel::load(&data("hand_like.onnx"), &ModelOptions { intra_threads: 2 })
        .expect("hand_like");
    let context: Vec<f32> = (0..HAND_CONTEXT).map(|i| i as f32).collect();
    let mut fingers = vec![0.0; HAND_OUTPUT_SIZE];
    hand.run_into(&context, 1, &mut fingers).expect("hand run");
    assert_eq!(&fingers[..], &context[..HAND_OUTPUT_SIZE]);
    assert!(hand.metadata().is_empty());
}

#[test]
fn body_model_with_root_output_runs_both() {
    if Runtime::get().is_err() {
        return;
    }
    use tracksuit_infer::{BODY_FEATURES, BODY_OUTPUT_SIZE, BODY_ROOT_OUTPUT_SIZE};
    let features: Vec<f32> = (0..2 * BODY_FEATURES).map(|i| i as f32 * 0.5).collect();
    let mut plain =
        BodyModel::load(&data("body_like.onnx"), &ModelOptions::default()).expect("body_like");
    assert!(!plain.has_root());
    let mut pose = vec![0.0; 2 * BODY_OUTPUT_SIZE];
    let mut root = vec![-1.0; 2 * BODY_ROOT_OUTPUT_SIZE];
    assert!(
        !plain
            .run_with_root_into(&features, 2, &mut pose, &mut root)
            .expect("run")
    );
    assert!(
        root.iter().all(|v| *v == -1.0),
        "no root output: buffer untouched"
    );

    let mut body = BodyModel::load(&data("body_root_like.onnx"), &ModelOptions::default())
        .expect("body_root_like");
    assert!(body.has_root());
    let mut pose_root = vec![0.0; 2 * BODY_OUTPUT_SIZE];
    assert!(
        body.run_with_root_into(&features, 2, &mut pose_root, &mut root)
            .expect("run")
    );
    assert_eq!(
        pose_root, pose,
        "the pose output is the same graph as body_like's"
    );
    for row in 0..2 {
        let want = &features[row * BODY_FEATURES..row * BODY_FEATURES + BODY_ROOT_OUTPUT_SIZE];
        assert_eq!(
            &root[row * BODY_ROOT_OUTPUT_SIZE..(row + 1) * BODY_ROOT_OUTPUT_SIZE],
            want
        );
    }
    // The single-output call still returns the pose alone.
    assert_eq!(body.run(&features, 2).expect("run"), pose);
    let mut short = vec![0.0; BODY_ROOT_OUTPUT_SIZE];
    assert!(matches!(
        body.run_with_root_into(&features, 2, &mut pose_root, &mut short),
        Err(InferError::ShapeMismatch {
            what: "output buffer",
            ..
        })
    ));
    // A body model whose second output is something else is refused.
    let error = HandModel::load(&data("body_root_like.onnx"), &ModelOptions::default())
        .err()
        .expect("not a hand model");
    assert!(
        matches!(error, InferError::WrongSignature { .. }),
        "{error}"
    );
}

#[test]
fn body_aware_model_appends_the_measurements_to_every_window() {
    if Runtime::get().is_err() {
        return;
    }
    use tracksuit_infer::{
        BODY_FEATURES, BODY_MEASUREMENTS, BODY_OUTPUT_SIZE, BODY_ROOT_OUTPUT_SIZE,
    };
    assert!(
        !BodyModel::load(&data("body_like.onnx"), &ModelOptions::default())
            .expect("body_like")
            .reads_body()
    );
    let mut body = BodyModel::load(&data("body_aware_like.onnx"), &ModelOptions::default())
        .expect("body_aware_like");
    assert!(body.reads_body() && body.has_root());
    let features: Vec<f32> = (0..2 * BODY_FEATURES).map(|i| i as f32).collect();
    let mut pose = vec![0.0; 2 * BODY_OUTPUT_SIZE];
    let mut root = vec![0.0; 2 * BODY_ROOT_OUTPUT_SIZE];
    let error = body
        .run_with_root_into(&features, 2, &mut pose, &mut root)
        .expect_err("no measurements yet");
    assert!(error.to_string().contains("body measurements"), "{error}");

    let measurements: [f32; BODY_MEASUREMENTS] = std::array::from_fn(|k| -1.0 - k as f32);
    body.set_body_measurements(&measurements);
    assert!(
        body.run_with_root_into(&features, 2, &mut pose, &mut root)
            .expect("run")
    );
    for row in 0..2 {
        let window = &features[row * BODY_FEATURES..(row + 1) * BODY_FEATURES];
        let out = &pose[row * BODY_OUTPUT_SIZE..(row + 1) * BODY_OUTPUT_SIZE];
        assert_eq!(&out[..BODY_FEATURES], window);
        assert_eq!(
            &out[BODY_FEATURES..BODY_FEATURES + BODY_MEASUREMENTS],
            &measurements
        );
        let root_row = &root[row * BODY_ROOT_OUTPUT_SIZE..(row + 1) * BODY_ROOT_OUTPUT_SIZE];
        assert_eq!(
            &root_row[BODY_ROOT_OUTPUT_SIZE - BODY_MEASUREMENTS..],
            &measurements
        );
    }
    assert_eq!(body.run(&features, 2).expect("run"), pose);
    assert!(matches!(
        body.run(&features, 3),
        Err(InferError::ShapeMismatch { .. })
    ));
}
