//! Declared name, element type and shape of a model input or output.

use std::fmt;

/// A model input or output as the model declares it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TensorInfo {
    /// The tensor's name in the graph.
    pub name: String,
    /// The element type as `ort` names it (`"f32"`), or a description for non-tensors.
    pub element_type: String,
    /// The declared dimensions; `None` for a dynamic (symbolic) dimension such as the batch.
    pub shape: Vec<Option<usize>>,
    /// Whether the element type is `f32`.
    pub is_f32: bool,
}

impl TensorInfo {
    /// Reads an `ort` outlet description.
    pub(crate) fn from_outlet(outlet: &ort::value::Outlet) -> Self {
        let dtype = outlet.dtype();
        let shape = dtype
            .tensor_shape()
            .map(|shape| shape.iter().map(|&d| usize::try_from(d).ok()).collect())
            .unwrap_or_default();
        let (element_type, is_f32) = match dtype.tensor_type() {
            Some(ty) => (ty.to_string(), ty == ort::value::TensorElementType::Float32),
            None => (dtype.to_string(), false),
        };
        Self {
            name: outlet.name().to_string(),
            element_type,
            shape,
            is_f32,
        }
    }

    /// The product of all dimensions after the first (the batch axis), or `None` when one of
    /// them is dynamic or the tensor has no dimensions.
    pub fn row_size(&self) -> Option<usize> {
        let (_, rest) = self.shape.split_first()?;
        rest.iter()
            .try_fold(1usize, |acc, d| d.and_then(|d| acc.checked_mul(d)))
    }

    /// Whether this is `name` with shape `[any, dims...]`.
    pub fn matches(&self, name: &str, row_dims: &[usize]) -> bool {
        self.name == name
            && self.is_f32
            && self.shape.len() == row_dims.len() + 1
            && self
                .shape
                .iter()
                .skip(1)
                .zip(row_dims)
                .all(|(d, want)| *d == Some(*want))
    }
}

impl fmt::Display for TensorInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}[", self.name, self.element_type)?;
        for (i, d) in self.shape.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            match d {
                Some(d) => write!(f, "{d}")?,
                None => f.write_str("?")?,
            }
        }
        f.write_str("]")
    }
}
