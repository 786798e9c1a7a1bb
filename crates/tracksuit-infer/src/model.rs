//! A loaded ONNX model with one `f32` input and one or more `f32` outputs, all with a leading
//! batch axis.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ort::session::Session;
use ort::value::TensorRef;

use crate::{InferError, ModelOptions, Runtime, TensorInfo};

/// An ONNX Runtime session plus what the model declares about itself.
///
/// Any model can be loaded and inspected; running needs exactly one `f32` input and at least one
/// `f32` output, with fixed dimensions after the batch axis. [`OnnxModel::run_f32`] returns the
/// first output; [`OnnxModel::run_f32_outputs_into`] fills several.
pub struct OnnxModel {
    path: PathBuf,
    session: Session,
    inputs: Vec<TensorInfo>,
    outputs: Vec<TensorInfo>,
    metadata: BTreeMap<String, String>,
    /// The input shape with slot 0 rewritten to the batch size on each run.
    input_shape: Vec<usize>,
}

impl OnnxModel {
    /// Loads `path`, finding the ONNX Runtime library first if this is the first model.
    pub fn load(path: &Path, options: &ModelOptions) -> Result<Self, InferError> {
        if !path.is_file() {
            return Err(InferError::ModelMissing {
                path: path.to_path_buf(),
            });
        }
        let runtime = Runtime::get()?;
        let mut builder = Session::builder(runtime.environment())
            .map_err(InferError::ort("creating a session builder"))?
            .with_intra_threads(options.intra_threads.max(1))
            .map_err(|e| InferError::Ort {
                context: "setting intra-op threads",
                source: e.into(),
            })?;
        let session = builder
            .commit_from_file(path)
            .map_err(|e| model_load_error(path, e))?;
        let inputs: Vec<TensorInfo> = session
            .inputs()
            .iter()
            .map(TensorInfo::from_outlet)
            .collect();
        let outputs: Vec<TensorInfo> = session
            .outputs()
            .iter()
            .map(TensorInfo::from_outlet)
            .collect();
        let metadata = metadata_read(&session)?;
        let input_shape = inputs
            .first()
            .map(|info| info.shape.iter().map(|d| d.unwrap_or(1)).collect())
            .unwrap_or_default();
        tracing::debug!(
            path = %path.display(),
            inputs = ?inputs.iter().map(ToString::to_string).collect::<Vec<_>>(),
            outputs = ?outputs.iter().map(ToString::to_string).collect::<Vec<_>>(),
            "loaded ONNX model"
        );
        Ok(Self {
            path: path.to_path_buf(),
            session,
            inputs,
            outputs,
            metadata,
            input_shape,
        })
    }

    /// The file the model was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The declared inputs, in graph order.
    pub fn inputs(&self) -> &[TensorInfo] {
        &self.inputs
    }

    /// The declared outputs, in graph order.
    pub fn outputs(&self) -> &[TensorInfo] {
        &self.outputs
    }

    /// The model's custom metadata (`metadata_props`), e.g. training provenance.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// `f32` values per batch row of the single input (e.g. 900 for `[batch, 900]`).
    pub fn input_row_size(&self) -> Result<usize, InferError> {
        Ok(self.io_sizes()?.0)
    }

    /// `f32` values per batch row of the first output (e.g. 1200 for `[batch, 10, 120]`).
    pub fn output_row_size(&self) -> Result<usize, InferError> {
        Ok(self.io_sizes()?.1[0])
    }

    /// `f32` values per batch row of every output, in graph order.
    pub fn output_row_sizes(&self) -> Result<Vec<usize>, InferError> {
        Ok(self.io_sizes()?.1)
    }

    /// Runs `batch` rows of `input` (row-major, `batch * input_row_size` values) and returns
    /// `batch * output_row_size` values.
    pub fn run_f32(&mut self, input: &[f32], batch: usize) -> Result<Vec<f32>, InferError> {
        let (in_row, out_rows) = self.io_sizes()?;
        let out_row = out_rows[0];
        // Check the input before allocating an output sized from the caller's batch.
        length_check("input", rows_len(batch, in_row), input.len())?;
        let mut out = vec![0.0; rows_len(batch, out_row)];
        self.run_f32_into(input, batch, &mut out)?;
        Ok(out)
    }

    /// Runs `batch` rows of `input` and returns every output, in graph order (output `k` has
    /// `batch * output_row_sizes()[k]` values).
    pub fn run_f32_outputs(
        &mut self,
        input: &[f32],
        batch: usize,
    ) -> Result<Vec<Vec<f32>>, InferError> {
        let (in_row, out_rows) = self.io_sizes()?;
        // Check the input before allocating outputs sized from the caller's batch.
        length_check("input", rows_len(batch, in_row), input.len())?;
        let mut buffers: Vec<Vec<f32>> = out_rows
            .iter()
            .map(|row| vec![0.0; rows_len(batch, *row)])
            .collect();
        let mut outs: Vec<&mut [f32]> = buffers.iter_mut().map(Vec::as_mut_slice).collect();
        self.run_f32_outputs_into(input, batch, &mut outs)?;
        Ok(buffers)
    }

    /// Like [`OnnxModel::run_f32`] but writes into `out` (`batch * output_row_size` values),
    /// so the Rust side allocates nothing per call. ONNX Runtime still allocates its output
    /// tensor internally; `ort` cannot bind a borrowed caller buffer as an output.
    pub fn run_f32_into(
        &mut self,
        input: &[f32],
        batch: usize,
        out: &mut [f32],
    ) -> Result<(), InferError> {
        self.run_f32_outputs_into(input, batch, &mut [out])
    }

    /// Runs `batch` rows of `input` and writes output `k` (graph order) into `outs[k]`
    /// (`batch * output_row_sizes()[k]` values); outputs past `outs.len()` are dropped.
    pub fn run_f32_outputs_into(
        &mut self,
        input: &[f32],
        batch: usize,
        outs: &mut [&mut [f32]],
    ) -> Result<(), InferError> {
        let (in_row, out_rows) = self.io_sizes()?;
        length_check("input", rows_len(batch, in_row), input.len())?;
        length_check(
            "outputs asked for",
            outs.len().min(out_rows.len()),
            outs.len(),
        )?;
        for (out, row) in outs.iter().zip(&out_rows) {
            length_check("output buffer", rows_len(batch, *row), out.len())?;
        }
        self.batch_check(batch)?;
        if batch == 0 {
            return Ok(());
        }
        if let Some(first) = self.input_shape.first_mut() {
            *first = batch;
        }
        let tensor = TensorRef::from_array_view((self.input_shape.as_slice(), input))
            .map_err(InferError::ort("wrapping the input"))?;
        let results = self
            .session
            .run(ort::inputs![tensor])
            .map_err(InferError::ort("running the model"))?;
        for (out, info) in outs.iter_mut().zip(&self.outputs) {
            let value =
                results
                    .get(info.name.as_str())
                    .ok_or_else(|| InferError::UnsupportedModel {
                        path: self.path.clone(),
                        reason: format!("output `{}` missing from the run's results", info.name),
                    })?;
            let (_, data) = value
                .try_extract_tensor::<f32>()
                .map_err(InferError::ort("reading the output"))?;
            length_check("model output", out.len(), data.len())?;
            out.copy_from_slice(data);
        }
        Ok(())
    }

    /// Fails with [`InferError::WrongSignature`] unless the model has exactly one input
    /// `input_name: f32[batch, input_dims...]` and one output `output_name: f32[batch, output_dims...]`.
    pub fn signature_check(
        &self,
        input_name: &str,
        input_dims: &[usize],
        output_name: &str,
        output_dims: &[usize],
    ) -> Result<(), InferError> {
        self.signature_check_outputs(input_name, input_dims, &[(output_name, output_dims)])
    }

    /// Like [`OnnxModel::signature_check`] for a model whose outputs are exactly `outputs`
    /// (name and dimensions after the batch axis), in graph order.
    pub fn signature_check_outputs(
        &self,
        input_name: &str,
        input_dims: &[usize],
        outputs: &[(&str, &[usize])],
    ) -> Result<(), InferError> {
        let ok = matches!(self.inputs.as_slice(), [i] if i.matches(input_name, input_dims))
            && self.outputs.len() == outputs.len()
            && self
                .outputs
                .iter()
                .zip(outputs)
                .all(|(o, (name, dims))| o.matches(name, dims));
        if ok {
            return Ok(());
        }
        let dims = |d: &[usize]| d.iter().map(|d| format!(", {d}")).collect::<String>();
        let expected_outputs = outputs
            .iter()
            .map(|(name, d)| format!("{name}: f32[batch{}]", dims(d)))
            .collect::<Vec<_>>()
            .join(", ");
        Err(InferError::WrongSignature {
            path: self.path.clone(),
            expected: format!(
                "{input_name}: f32[batch{}] -> {expected_outputs}",
                dims(input_dims)
            ),
            found: self.signature(),
        })
    }

    /// The model's inputs and outputs as text, e.g. `x: f32[?, 4] -> y: f32[?, 3]`.
    pub fn signature(&self) -> String {
        let list = |infos: &[TensorInfo]| {
            infos
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!("{} -> {}", list(&self.inputs), list(&self.outputs))
    }

    /// Per-row sizes of the single input and of every output (at least one), or why the model
    /// cannot be run as such.
    fn io_sizes(&self) -> Result<(usize, Vec<usize>), InferError> {
        let unsupported = |reason: String| InferError::UnsupportedModel {
            path: self.path.clone(),
            reason,
        };
        let [input] = self.inputs.as_slice() else {
            return Err(unsupported(format!(
                "needs one input and at least one output, has {}",
                self.signature()
            )));
        };
        if self.outputs.is_empty() {
            return Err(unsupported(format!(
                "needs one input and at least one output, has {}",
                self.signature()
            )));
        }
        if !input.is_f32 || self.outputs.iter().any(|o| !o.is_f32) {
            return Err(unsupported(format!(
                "needs f32 tensors, has {}",
                self.signature()
            )));
        }
        let fixed = |reason: &TensorInfo| {
            reason.row_size().ok_or_else(|| {
                unsupported(format!(
                    "needs fixed dimensions after the batch axis, has {}",
                    self.signature()
                ))
            })
        };
        let in_row = fixed(input)?;
        let out_rows = self
            .outputs
            .iter()
            .map(fixed)
            .collect::<Result<Vec<_>, _>>()?;
        Ok((in_row, out_rows))
    }

    /// A model exported with a fixed batch size only accepts that size.
    fn batch_check(&self, batch: usize) -> Result<(), InferError> {
        match self
            .inputs
            .first()
            .and_then(|i| i.shape.first().copied().flatten())
        {
            Some(fixed) if fixed != batch => Err(InferError::ShapeMismatch {
                what: "batch size",
                expected: fixed,
                got: batch,
            }),
            _ => Ok(()),
        }
    }
}

/// Reads `metadata_props` into a map.
fn metadata_read(session: &Session) -> Result<BTreeMap<String, String>, InferError> {
    let metadata = session
        .metadata()
        .map_err(InferError::ort("reading model metadata"))?;
    let keys = metadata
        .custom_keys()
        .map_err(InferError::ort("reading model metadata keys"))?;
    Ok(keys
        .into_iter()
        .filter_map(|key| metadata.custom(&key).map(|value| (key, value)))
        .collect())
}

/// Sorts a session-creation error into missing file, not a model, or other.
fn model_load_error(path: &Path, error: ort::Error) -> InferError {
    use ort::ErrorCode;
    match error.code() {
        ErrorCode::NoSuchFile => InferError::ModelMissing {
            path: path.to_path_buf(),
        },
        ErrorCode::InvalidProtobuf
        | ErrorCode::InvalidGraph
        | ErrorCode::NoModel
        | ErrorCode::InvalidArgument
        | ErrorCode::GenericFailure => InferError::NotAModel {
            path: path.to_path_buf(),
            message: error.message().to_string(),
        },
        _ => InferError::Ort {
            context: "loading the model",
            source: error,
        },
    }
}

/// `batch * row`, saturating so an absurd batch fails the length check instead of overflowing.
fn rows_len(batch: usize, row: usize) -> usize {
    batch.saturating_mul(row)
}

fn length_check(what: &'static str, expected: usize, got: usize) -> Result<(), InferError> {
    if expected == got {
        Ok(())
    } else {
        Err(InferError::ShapeMismatch {
            what,
            expected,
            got,
        })
    }
}
