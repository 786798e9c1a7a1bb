//! The engine the commands that run it build the same way (`convert`, `serve`): the shipped
//! models, the settings the common flags name, and the user's calibration file.

use std::path::Path;

use anyhow::Result;
use tracksuit_engine::{Calibration, EngineConfig, Models};
use tracksuit_infer::resolve_model_path as resolve;
use tracksuit_infer::{BodyModel, HandModel, ModelOptions};

/// The body model at `body` and, when `hands`, the hand model at `hand` (paths resolved
/// against the project's `models/`), each on `threads` ONNX Runtime threads.
pub fn load_models(body: &Path, hand: &Path, hands: bool, threads: usize) -> Result<Models> {
    let options = ModelOptions {
        intra_threads: threads,
    };
    let body = BodyModel::load(&resolve(body), &options)?;
    let hand = if hands {
        Some(HandModel::load(&resolve(hand), &options)?)
    } else {
        None
    };
    Ok(Models { body, hand })
}

/// The settings of `--delay`, `--no-hands`, `--no-filter` and `--no-ik` (foot and wrist IK).
pub fn engine_config(delay: usize, hands: bool, filter: bool, ik: bool) -> EngineConfig {
    EngineConfig {
        delay,
        hands,
        filter,
        foot_ik: ik,
        wrist_ik: ik,
        ..EngineConfig::default()
    }
}

/// The calibration file at `path` (its errors name the file), or the character's own body.
pub fn load_calibration(path: Option<&Path>) -> Result<Calibration> {
    match path {
        Some(path) => Ok(Calibration::load(path)?),
        None => Ok(Calibration::default()),
    }
}
