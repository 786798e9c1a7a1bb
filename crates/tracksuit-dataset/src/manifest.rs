//! `skeleton.json` and `manifest.json`: what the arrays mean and how they were made.

use std::path::{Path, PathBuf};

use serde_json::json;

use tracksuit_features::{FEATURES_PER_TRACKER, FRAME_FEATURES, PoseEncoding, WINDOW_FRAMES};
use tracksuit_math::character;
use tracksuit_mocap::virtual_trackers::TRACKED_JOINTS;
use tracksuit_trackers::TrackerRole;

use crate::{DatasetError, DatasetOptions, DatasetSummary};

/// Format version of the dataset folder; bump on any change of meaning.
pub const DATASET_VERSION: u32 = 4;

/// One clip used.
#[derive(Debug, Clone)]
pub struct ClipRecord {
    /// Its file.
    pub path: PathBuf,
    /// Frames at the model rate.
    pub frames: usize,
}

fn json_error(path: &Path, e: serde_json::Error) -> DatasetError {
    DatasetError::Write {
        path: path.to_path_buf(),
        error: e.to_string(),
    }
}

/// Writes `skeleton.json`: the character, the encodings and the feature layout.
pub fn write_skeleton(out: &Path) -> Result<(), DatasetError> {
    let skeleton = character::skeleton();
    let missing = |e: tracksuit_math::MissingJoint| DatasetError::Options(e.to_string());
    let body = PoseEncoding::body(&skeleton).map_err(missing)?;
    let fingers = PoseEncoding::fingers(&skeleton).map_err(missing)?;
    let value = json!({
        "joints": skeleton.names(),
        "parents": skeleton.parents().iter().map(|p| p.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
        "offsets_m": skeleton.offsets_in_parent().iter().map(|v| v.to_array()).collect::<Vec<_>>(),
        "body_joints": character::BODY_JOINTS,
        "body_target_joints": body.names(),
        "finger_joints": fingers.names(),
        "rotation": "6D: first two columns of the local rotation matrix [m00, m10, m20, m01, m11, m21]",
        "tracker_roles": TrackerRole::ALL.iter().map(|r| r.name()).collect::<Vec<_>>(),
        "tracked_joints": TRACKED_JOINTS,
        "features_per_tracker": FEATURES_PER_TRACKER,
        "feature_layout": ["pos_in_root x3", "rot6d_in_root x6", "lin_vel_in_root x3", "ang_vel_in_root x3"],
        "frame_features": FRAME_FEATURES,
        "window_frames": WINDOW_FRAMES,
        "root_layout": ["pelvis rot6d_in_root x6", "pelvis pos minus pelvis tracker pos, in root x3 (m)"],
    });
    let path = out.join("skeleton.json");
    let text = serde_json::to_string_pretty(&value).map_err(|e| json_error(&path, e))?;
    Ok(tracksuit_fs::write_atomically(&path, text.as_bytes())?)
}

fn clips_json(clips: &[&ClipRecord]) -> serde_json::Value {
    clips
        .iter()
        .map(|c| json!({"file": c.path.file_name().map(|n| n.to_string_lossy()), "path": c.path.display().to_string(), "frames": c.frames}))
        .collect()
}

/// Writes `manifest.json`: version, options, counts, clips and failures.
pub fn write_manifest(
    out: &Path,
    options: &DatasetOptions,
    summary: &DatasetSummary,
    body: &[&ClipRecord],
    hands: &[&ClipRecord],
) -> Result<(), DatasetError> {
    let a = &options.augmentation;
    let value = json!({
        "version": DATASET_VERSION,
        "tool": format!("tracksuit-dataset {}", env!("CARGO_PKG_VERSION")),
        "options": {
            "fps": options.fps, "stride": options.stride, "copies": options.copies, "exact_copy": options.exact_copy, "seed": options.seed,
            "noise_pos_sigma_m": a.noise.pos_sigma_m, "noise_rot_sigma_rad": a.noise.rot_sigma_rad,
            "offset_pos_sigma_m": a.offset_sigma_m, "offset_rot_sigma_rad": a.offset_sigma_rad,
            "height_sigma": a.proportions.height_sigma, "limb_sigma": a.proportions.limb_sigma,
            "calibrated_body_length_sigma_m": options.calibrated_body.map(|b| b.length_sigma_m),
        },
        "counts": {
            "body_clips": summary.body_clips, "body_windows": summary.body_windows,
            "hand_clips": summary.hand_clips, "hand_samples": summary.hand_samples,
        },
        "body_clips": clips_json(body),
        "hand_clips": clips_json(hands),
        "failed": summary.failed.iter().map(|(p, e)| json!({"path": p.display().to_string(), "error": e})).collect::<Vec<_>>(),
        "build_seconds": summary.seconds,
    });
    let path = out.join("manifest.json");
    let text = serde_json::to_string_pretty(&value).map_err(|e| json_error(&path, e))?;
    Ok(tracksuit_fs::write_atomically(&path, text.as_bytes())?)
}
