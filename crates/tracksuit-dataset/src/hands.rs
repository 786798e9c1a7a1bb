//! [`hand_clip_arrays`]: one clip's body poses (hand-model input) and finger poses (target).

use tracksuit_features::PoseEncoding;
use tracksuit_mocap::Clip;

use crate::DatasetError;

/// Body frames the hand model reads around its frame: `t-1, t, t+1`.
pub const HAND_CONTEXT_FRAMES: usize = 3;

/// Per-frame arrays of one hand clip.
#[derive(Debug, Clone)]
pub struct HandClipArrays {
    /// Frames.
    pub frames: usize,
    /// `frames x 120` body poses (the body model's output encoding).
    pub body: Vec<f32>,
    /// `frames x 180` finger poses (6D local rotations of the 30 finger joints).
    pub fingers: Vec<f32>,
}

/// Body and finger encodings of every frame of `clip` (already at the model rate).
pub fn hand_clip_arrays(clip: &Clip) -> Result<HandClipArrays, DatasetError> {
    let body =
        PoseEncoding::body(&clip.skeleton).map_err(|e| DatasetError::Options(e.to_string()))?;
    let fingers =
        PoseEncoding::fingers(&clip.skeleton).map_err(|e| DatasetError::Options(e.to_string()))?;
    let frames = clip.poses.len();
    let mut out = HandClipArrays {
        frames,
        body: vec![0.0; frames * body.len()],
        fingers: vec![0.0; frames * fingers.len()],
    };
    for (k, pose) in clip.poses.iter().enumerate() {
        body.encode(pose, &mut out.body[k * body.len()..(k + 1) * body.len()]);
        fingers.encode(
            pose,
            &mut out.fingers[k * fingers.len()..(k + 1) * fingers.len()],
        );
    }
    Ok(out)
}
