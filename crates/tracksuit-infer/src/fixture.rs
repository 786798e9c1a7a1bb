//! Comparing a model against its `.npy` input/output fixtures.

use std::path::Path;

use crate::{InferError, OnnxModel};

/// The result of running a model on a fixture input.
#[derive(Debug, Clone, PartialEq)]
pub struct FixtureCheck {
    /// Rows (batch size) in the fixture.
    pub rows: usize,
    /// Largest absolute difference between the model's output and the fixture output.
    pub max_abs_diff: f32,
}

/// Runs `model` on the fixture at `input_npy` (shape `[rows, ...]`) and compares with
/// `output_npy`. NaN anywhere counts as an infinite difference.
pub fn fixture_check(
    model: &mut OnnxModel,
    input_npy: &Path,
    output_npy: &Path,
) -> Result<FixtureCheck, InferError> {
    fixture_check_output(model, input_npy, output_npy, 0)
}

/// Like [`fixture_check`] for output `output` (graph order) of a model with several.
pub fn fixture_check_output(
    model: &mut OnnxModel,
    input_npy: &Path,
    output_npy: &Path,
    output: usize,
) -> Result<FixtureCheck, InferError> {
    let (input_shape, input) = npy_read(input_npy)?;
    let (_, expected) = npy_read(output_npy)?;
    let rows = input_shape.first().copied().unwrap_or(0);
    let outputs = model.output_row_sizes()?.len();
    if output >= outputs {
        return Err(InferError::ShapeMismatch {
            what: "fixture output index",
            expected: outputs,
            got: output,
        });
    }
    let actual = model.run_f32_outputs(&input, rows)?.swap_remove(output);
    if actual.len() != expected.len() {
        return Err(InferError::ShapeMismatch {
            what: "fixture output",
            expected: actual.len(),
            got: expected.len(),
        });
    }
    let max_abs_diff = actual
        .iter()
        .zip(&expected)
        .map(|(a, e)| {
            let d = (a - e).abs();
            if d.is_nan() { f32::INFINITY } else { d }
        })
        .fold(0.0f32, f32::max);
    Ok(FixtureCheck { rows, max_abs_diff })
}

fn npy_read(path: &Path) -> Result<(Vec<usize>, Vec<f32>), InferError> {
    tracksuit_fs::npy::read_f32_array(path).map_err(|source| InferError::Fixture {
        path: path.to_path_buf(),
        source,
    })
}
