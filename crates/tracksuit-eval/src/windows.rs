//! [`model_windows`]: a clip's tracker windows through the body model, offline and batched.

use tracksuit_engine::Calibration;
use tracksuit_features::{
    FRAME_FEATURES, FeatureWindow, PoseEncoding, RootPose, WINDOW_FEATURES, WINDOW_FRAMES,
    frame_features,
};
use tracksuit_infer::{BODY_OUTPUT_SIZE, BODY_ROOT_OUTPUT_SIZE, BodyModel};
use tracksuit_math::{Pose, Skeleton};
use tracksuit_trackers::{TrackerFilter, TrackerFrame, TrackerPose, TrackerRole};

use crate::EvalError;

/// Windows per model call.
const BATCH: usize = 256;

/// The body model's output for every full window of a clip.
#[derive(Debug, Clone)]
pub struct ModelWindows {
    /// `windows x 10 x 120` decoded 6D body poses, window `w` ending at tracker frame `w + 10`.
    pub outputs: Vec<f32>,
    /// `windows x 10 x 9` root outputs, for models that have them (`tracksuit_features::RootPose`).
    pub roots: Option<Vec<f32>>,
    /// Number of windows.
    pub windows: usize,
}

/// The six poses of a frame (a missing tracker holds identity).
fn poses(frame: &TrackerFrame) -> [TrackerPose; TrackerRole::COUNT] {
    std::array::from_fn(|k| frame.poses[k].unwrap_or(TrackerPose::IDENTITY))
}

/// `trackers` as the engine's tracker stages hand them to the features: each reading mapped to
/// its joint by the engine's own calibration (the identity one the engine uses without a
/// calibration file: it renormalises the rotation), then, with `filter`, smoothed by a fresh
/// copy of it at `fps`. The engine's guard passes virtual trackers as they are (never missing,
/// never jumping), so a window built from these is bit for bit the engine's.
pub fn engine_tracker_frames(
    trackers: &[TrackerFrame],
    filter: Option<&TrackerFilter>,
    fps: f32,
) -> Vec<TrackerFrame> {
    let calibration = Calibration::default();
    let mut filter = filter.cloned();
    filter.iter_mut().for_each(TrackerFilter::reset);
    trackers
        .iter()
        .map(|f| {
            let joints = calibration.joints_from_trackers(f);
            match filter.as_mut() {
                Some(filter) => filter.apply(&joints, 1.0 / fps),
                None => joints,
            }
        })
        .collect()
}

/// Runs every full window of `trackers` (the clip's frames at the model rate) through `model`.
/// Features of frame `k` use frame `k - 1` for velocities, so the first window ends at frame 10.
pub fn model_windows(
    model: &mut BodyModel,
    trackers: &[TrackerFrame],
    fps: f32,
) -> Result<ModelWindows, EvalError> {
    let mut window = FeatureWindow::new();
    let mut inputs: Vec<f32> = Vec::new();
    let mut buffer = [0.0; WINDOW_FEATURES];
    for k in 1..trackers.len() {
        let features: [f32; FRAME_FEATURES] =
            frame_features(&poses(&trackers[k - 1]), &poses(&trackers[k]), 1.0 / fps);
        window.push(&features);
        if window.is_full() {
            window.write_to(&mut buffer);
            inputs.extend_from_slice(&buffer);
        }
    }
    let windows = inputs.len() / WINDOW_FEATURES;
    let mut outputs = vec![0.0; windows * BODY_OUTPUT_SIZE];
    let root_row = if model.has_root() {
        BODY_ROOT_OUTPUT_SIZE
    } else {
        0
    };
    let mut roots = vec![0.0; windows * root_row];
    for (start, chunk) in (0..)
        .step_by(BATCH)
        .zip(inputs.chunks(BATCH * WINDOW_FEATURES))
    {
        let rows = start..start + chunk.len() / WINDOW_FEATURES;
        let out = &mut outputs[rows.start * BODY_OUTPUT_SIZE..rows.end * BODY_OUTPUT_SIZE];
        let root = &mut roots[rows.start * root_row..rows.end * root_row];
        model.run_with_root_into(chunk, rows.len(), out, root)?;
    }
    let roots = model.has_root().then_some(roots);
    Ok(ModelWindows {
        outputs,
        roots,
        windows,
    })
}

impl ModelWindows {
    /// Decoded 6D body pose of frame `frame` as seen with `delay` (1: the newest frame of the
    /// window ending at `frame`; `d`: slot `10 - d` of the window ending at `frame + d - 1`).
    pub fn body_6d(&self, frame: usize, delay: usize) -> Option<&[f32]> {
        let (w, slot) = self.window_slot(frame, delay)?;
        let size = BODY_OUTPUT_SIZE / WINDOW_FRAMES;
        let start = w * BODY_OUTPUT_SIZE + slot * size;
        self.outputs.get(start..start + size)
    }

    /// The root output (9 numbers) of frame `frame` as seen with `delay`, as [`Self::body_6d`];
    /// `None` for models without one.
    pub fn root(&self, frame: usize, delay: usize) -> Option<&[f32]> {
        let (w, slot) = self.window_slot(frame, delay)?;
        let size = BODY_ROOT_OUTPUT_SIZE / WINDOW_FRAMES;
        let start = w * BODY_ROOT_OUTPUT_SIZE + slot * size;
        self.roots.as_ref()?.get(start..start + size)
    }

    /// The window and slot that show `frame` at `delay`.
    fn window_slot(&self, frame: usize, delay: usize) -> Option<(usize, usize)> {
        let end = frame.checked_add(delay.checked_sub(1)?)?;
        let w = end.checked_sub(WINDOW_FRAMES)?;
        let slot = WINDOW_FRAMES.checked_sub(delay)?;
        (w < self.windows).then_some((w, slot))
    }
}

/// The character pose of one frame: the body joints from the model's 6D output, the root from
/// the model's root output seen from the frame's pelvis tracker (`root`, when the model has
/// one) or else the pelvis tracker itself, everything else at rest.
pub fn pose_from_window(
    skeleton: &Skeleton,
    body: &PoseEncoding,
    body_6d: &[f32],
    root: Option<&[f32]>,
    pelvis: &TrackerPose,
) -> Pose {
    let root = root
        .and_then(|r| RootPose::decode(r, pelvis))
        .unwrap_or_else(|| RootPose::from_tracker(pelvis));
    let mut pose = Pose::rest(skeleton.len(), root.pos_world);
    pose.rot_local[0] = root.rot_world;
    body.decode(body_6d, &mut pose);
    pose
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};
    use tracksuit_math::character;
    use tracksuit_math::rotation::rot6d_from_quat;

    /// Windows whose every slot holds its own (window, slot) number in the first value.
    fn numbered(windows: usize) -> ModelWindows {
        let size = BODY_OUTPUT_SIZE / WINDOW_FRAMES;
        let mut outputs = vec![0.0; windows * BODY_OUTPUT_SIZE];
        for w in 0..windows {
            for s in 0..WINDOW_FRAMES {
                outputs[w * BODY_OUTPUT_SIZE + s * size] = (w * 100 + s) as f32;
            }
        }
        ModelWindows {
            outputs,
            roots: None,
            windows,
        }
    }

    #[test]
    fn delay_picks_the_slot_that_shows_the_frame() {
        let m = numbered(20);
        // Frame 10 at delay 1: window 0 (ends at frame 10), newest slot 9.
        assert_eq!(m.body_6d(10, 1).unwrap()[0], 9.0);
        // Frame 10 at delay 5: the window ending at frame 14 (window 4), slot 5.
        assert_eq!(m.body_6d(10, 5).unwrap()[0], 405.0);
        // Frame 12 at delay 10: the window ending at 21 (window 11), oldest slot 0.
        assert_eq!(m.body_6d(12, 10).unwrap()[0], 1100.0);
        assert!(
            m.body_6d(9, 1).is_none(),
            "no full window ends before frame 10"
        );
        assert!(m.body_6d(29, 2).is_none(), "past the last window");
        assert!(m.body_6d(10, 0).is_none() && m.body_6d(10, 11).is_none());
    }

    #[test]
    fn pose_takes_the_pelvis_from_its_tracker() {
        let skeleton = character::skeleton();
        let body = PoseEncoding::body(&skeleton).unwrap();
        let bend = Quat::from_rotation_x(0.4);
        let values: Vec<f32> = (0..body.joints().len())
            .flat_map(|_| rot6d_from_quat(bend))
            .collect();
        let pelvis = TrackerPose::new(Vec3::new(1.0, 0.9, 2.0), Quat::from_rotation_y(1.0));
        let pose = pose_from_window(&skeleton, &body, &values, None, &pelvis);
        assert_eq!(pose.root_pos_world, pelvis.pos_world);
        assert_eq!(pose.rot_local[0], pelvis.rot_world);
        assert!(pose.rot_local[body.joints()[3]].dot(bend).abs() > 1.0 - 1e-5);
        let finger = skeleton.index_of("left_index_1").unwrap();
        assert_eq!(pose.rot_local[finger], Quat::IDENTITY);
    }

    #[test]
    fn pose_takes_the_root_from_the_root_output_when_there_is_one() {
        let skeleton = character::skeleton();
        let body = PoseEncoding::body(&skeleton).unwrap();
        let values: Vec<f32> = (0..body.joints().len())
            .flat_map(|_| rot6d_from_quat(Quat::IDENTITY))
            .collect();
        let pelvis = TrackerPose::new(
            Vec3::new(1.0, 0.9, 2.0),
            Quat::from_rotation_y(1.0) * Quat::from_rotation_x(0.05),
        );
        let truth = RootPose {
            pos_world: Vec3::new(1.01, 0.88, 2.02),
            rot_world: Quat::from_rotation_y(1.0),
        };
        let root = truth.encode(&pelvis);
        let pose = pose_from_window(&skeleton, &body, &values, Some(&root), &pelvis);
        assert!((pose.root_pos_world - truth.pos_world).length() < 1e-5);
        assert!(pose.rot_local[0].dot(truth.rot_world).abs() > 1.0 - 1e-6);
        let bad = [f32::NAN; 9];
        assert_eq!(
            pose_from_window(&skeleton, &body, &values, Some(&bad), &pelvis).root_pos_world,
            pelvis.pos_world,
            "undecodable: the tracker"
        );
    }

    #[test]
    fn root_follows_the_same_window_and_slot_as_the_pose() {
        let mut m = numbered(20);
        assert!(m.root(10, 1).is_none(), "no root output");
        let size = BODY_ROOT_OUTPUT_SIZE / WINDOW_FRAMES;
        let mut roots = vec![0.0; 20 * BODY_ROOT_OUTPUT_SIZE];
        for w in 0..20 {
            for s in 0..WINDOW_FRAMES {
                roots[w * BODY_ROOT_OUTPUT_SIZE + s * size] = (w * 100 + s) as f32;
            }
        }
        m.roots = Some(roots);
        assert_eq!(m.root(10, 5).unwrap()[0], 405.0);
        assert_eq!(m.root(12, 10).unwrap()[0], 1100.0);
        assert!(m.root(29, 2).is_none());
    }
}
