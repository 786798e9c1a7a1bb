//! [`TrunkShapeArgs`]: where a calibrated body's hips, shoulders and trunk joints come from,
//! shared by `convert`, `calibrate` and `eval`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use tracksuit_math::TrunkShape;

use crate::output::shown;

/// The trunk shape a calibration gives the body (`tracksuit_math::TrunkShape`).
#[derive(clap::Args, Debug, Clone)]
pub struct TrunkShapeArgs {
    /// Where a calibrated body's hips, shoulders and spine joints sit, per metre of height:
    /// the mean of the body model's training bodies (what the trackers do not show).
    #[arg(long, default_value = "models/trunk_shape.json")]
    pub trunk_shape: PathBuf,
    /// Keep the character's own hips, shoulders and spine joints in a calibrated body.
    #[arg(long, conflicts_with = "trunk_shape")]
    pub no_trunk_shape: bool,
}

impl TrunkShapeArgs {
    /// The shape to calibrate with; `None` with `--no-trunk-shape`.
    pub fn load(&self) -> Result<Option<TrunkShape>> {
        if self.no_trunk_shape {
            return Ok(None);
        }
        let path = tracksuit_infer::resolve_model_path(&self.trunk_shape);
        TrunkShape::load(&path).map(Some).with_context(|| {
            format!(
                "reading the trunk shape {} (--no-trunk-shape calibrates without it)",
                shown(&path)
            )
        })
    }
}
