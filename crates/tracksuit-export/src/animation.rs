//! [`Animation`]: a character animation at a fixed rate, in flat arrays.

use glam::{Quat, Vec3};
use tracksuit_math::{Pose, Skeleton};

use crate::ExportError;

/// Shortest accepted rotation quaternion before normalising (anything shorter is not a rotation).
const MIN_QUAT_LENGTH: f32 = 1e-6;

/// A character animation at a fixed frame rate: the converter's output held in memory.
///
/// Storage is flat: `rot_local` holds `frames x joints` unit quaternions (`[x, y, z, w]`, the
/// glTF order), `root_pos_world` one position per frame (metres). Rotations are normalised on
/// [`Animation::push`], so every stored frame is finite and valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    skeleton: Skeleton,
    fps: f32,
    rot_local: Vec<[f32; 4]>,
    root_pos_world: Vec<[f32; 3]>,
}

impl Animation {
    /// An empty animation of `skeleton` at `fps` frames per second (finite, positive).
    pub fn new(skeleton: Skeleton, fps: f32) -> Result<Self, ExportError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(ExportError::BadFps(fps));
        }
        Ok(Self {
            skeleton,
            fps,
            rot_local: Vec::new(),
            root_pos_world: Vec::new(),
        })
    }

    /// An animation holding `poses`, checked as [`Animation::push`] does.
    pub fn from_poses<'a>(
        skeleton: Skeleton,
        fps: f32,
        poses: impl IntoIterator<Item = &'a Pose>,
    ) -> Result<Self, ExportError> {
        let mut out = Self::new(skeleton, fps)?;
        for pose in poses {
            out.push(pose)?;
        }
        Ok(out)
    }

    /// Reserves room for `frames` more frames.
    pub fn reserve(&mut self, frames: usize) {
        self.rot_local.reserve(frames * self.skeleton.len());
        self.root_pos_world.reserve(frames);
    }

    /// Appends a frame. The pose must have one rotation per joint, all finite and non-zero
    /// (they are stored normalised), and a finite root position.
    pub fn push(&mut self, pose: &Pose) -> Result<(), ExportError> {
        let frame = self.len();
        let expected = self.skeleton.len();
        if pose.rot_local.len() != expected {
            return Err(ExportError::JointCountMismatch {
                frame,
                expected,
                found: pose.rot_local.len(),
            });
        }
        if !pose.root_pos_world.is_finite() {
            return Err(ExportError::NonFinitePose {
                frame,
                what: "root position".into(),
            });
        }
        for (q, name) in pose.rot_local.iter().zip(self.skeleton.names()) {
            if !q.is_finite() || q.length() < MIN_QUAT_LENGTH {
                return Err(ExportError::NonFinitePose {
                    frame,
                    what: name.clone(),
                });
            }
        }
        self.rot_local
            .extend(pose.rot_local.iter().map(|q| q.normalize().to_array()));
        self.root_pos_world.push(pose.root_pos_world.to_array());
        Ok(())
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.root_pos_world.len()
    }

    /// True when there are no frames.
    pub fn is_empty(&self) -> bool {
        self.root_pos_world.is_empty()
    }

    /// Frames per second.
    pub fn fps(&self) -> f32 {
        self.fps
    }

    /// Length in seconds from the first to the last frame (`(len - 1) / fps`).
    pub fn duration_secs(&self) -> f32 {
        self.len().saturating_sub(1) as f32 / self.fps
    }

    /// The skeleton (its offsets are the rest pose of the exported character).
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Local rotations of frame `frame` (`[x, y, z, w]`, one per joint).
    pub fn rotations(&self, frame: usize) -> Option<&[[f32; 4]]> {
        let n = self.skeleton.len();
        self.rot_local.get(frame * n..(frame + 1) * n)
    }

    /// Root world position of frame `frame` (metres).
    pub fn root_position(&self, frame: usize) -> Option<[f32; 3]> {
        self.root_pos_world.get(frame).copied()
    }

    /// All root positions, one per frame.
    pub fn root_positions(&self) -> &[[f32; 3]] {
        &self.root_pos_world
    }

    /// Frame `frame` as a [`Pose`].
    pub fn pose(&self, frame: usize) -> Option<Pose> {
        let rot_local = self
            .rotations(frame)?
            .iter()
            .map(|q| Quat::from_array(*q))
            .collect();
        let root_pos_world = Vec3::from_array(self.root_position(frame)?);
        Some(Pose {
            rot_local,
            root_pos_world,
        })
    }

    /// This animation on `target`, a skeleton of the same joints with other proportions (a
    /// fixed avatar): every local rotation as it is, the root's translation scaled by the ratio
    /// of the hip heights ([`hip_height_m`], target over own) about the world origin, so steps
    /// keep their length relative to the legs (no sliding feet) and the floor (y = 0) stays.
    /// In place: no second copy of the frames.
    pub fn with_proportions_of(mut self, target: Skeleton) -> Result<Self, ExportError> {
        if target.names() != self.skeleton.names() || target.parents() != self.skeleton.parents() {
            return Err(ExportError::SkeletonMismatch(format!(
                "{} joints against the animation's {} (or named or linked otherwise)",
                target.len(),
                self.skeleton.len()
            )));
        }
        let (own_m, target_m) = (hip_height_m(&self.skeleton), hip_height_m(&target));
        if !(own_m > MIN_HIP_HEIGHT_M && target_m > MIN_HIP_HEIGHT_M) {
            return Err(ExportError::SkeletonMismatch(format!(
                "hip heights {own_m:.3} m and {target_m:.3} m: a skeleton standing on its feet has its root above them"
            )));
        }
        let scale = target_m / own_m;
        for p in &mut self.root_pos_world {
            *p = (Vec3::from_array(*p) * scale).to_array();
        }
        self.skeleton = target;
        Ok(self)
    }

    /// Every frame's rotation of joint `joint`, in frame order.
    pub fn joint_rotations(&self, joint: usize) -> impl Iterator<Item = [f32; 4]> + '_ {
        let n = self.skeleton.len();
        self.rot_local.iter().skip(joint).step_by(n.max(1)).copied()
    }
}

/// Lowest hip height [`Animation::with_proportions_of`] scales by, metres.
const MIN_HIP_HEIGHT_M: f32 = 0.05;

/// How high `skeleton`'s root (the hips) stands above its lowest joint in the rest pose, metres.
pub fn hip_height_m(skeleton: &Skeleton) -> f32 {
    let rest = skeleton.rest_positions_world();
    let lowest = rest.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    rest.first().map_or(0.0, |root| root.y - lowest)
}

/// A one-frame animation of `skeleton` standing in its rest pose (root at its rest offset),
/// at 30 fps: what `assets/mannequin/mannequin.glb` holds.
pub fn rest_pose_animation(skeleton: &Skeleton) -> Animation {
    let root = skeleton
        .offsets_in_parent()
        .first()
        .copied()
        .unwrap_or(Vec3::ZERO);
    let rot_local = vec![[0.0, 0.0, 0.0, 1.0]; skeleton.len()];
    Animation {
        skeleton: skeleton.clone(),
        fps: 30.0,
        rot_local,
        root_pos_world: vec![root.to_array()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    #[test]
    fn push_checks_and_normalises() {
        let skeleton = character::skeleton();
        let n = skeleton.len();
        let mut a = Animation::new(skeleton, 30.0).unwrap();
        let mut pose = Pose::rest(n, Vec3::new(0.0, 0.9, 0.0));
        pose.rot_local[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
        a.push(&pose).unwrap();
        assert_eq!(a.len(), 1);
        assert_eq!(a.rotations(0).unwrap()[3], [0.0, 0.0, 0.0, 1.0]);
        let short = Pose::rest(n - 1, Vec3::ZERO);
        assert!(matches!(
            a.push(&short),
            Err(ExportError::JointCountMismatch { frame: 1, .. })
        ));
        pose.rot_local[5] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
        assert!(
            matches!(a.push(&pose), Err(ExportError::NonFinitePose { frame: 1, ref what }) if what == "head_end")
        );
        pose.rot_local[5] = Quat::IDENTITY;
        pose.root_pos_world.y = f32::INFINITY;
        assert!(matches!(
            a.push(&pose),
            Err(ExportError::NonFinitePose { .. })
        ));
        assert_eq!(a.len(), 1, "rejected frames are not stored");
        assert!(matches!(
            Animation::new(character::skeleton(), 0.0),
            Err(ExportError::BadFps(_))
        ));
        assert!(matches!(
            Animation::new(character::skeleton(), f32::NAN),
            Err(ExportError::BadFps(_))
        ));
    }

    #[test]
    fn other_proportions_keep_the_rotations_and_scale_the_root_by_the_hips() {
        let base = character::skeleton();
        let n = base.len();
        let small = base
            .with_offsets(base.offsets_in_parent().iter().map(|o| *o * 0.8).collect())
            .unwrap();
        let mut a = Animation::new(small.clone(), 30.0).unwrap();
        let mut pose = Pose::rest(n, Vec3::new(0.4, 0.8, -0.2));
        pose.rot_local[9] = Quat::from_rotation_x(0.5);
        a.push(&pose).unwrap();
        let ratio = hip_height_m(&base) / hip_height_m(&small);
        assert!((ratio - 1.25).abs() < 1e-4, "{ratio}");
        let big = a.with_proportions_of(base.clone()).unwrap();
        assert_eq!(big.skeleton(), &base);
        assert_eq!(
            big.pose(0).unwrap().rot_local,
            pose.rot_local
                .iter()
                .map(|q| q.normalize())
                .collect::<Vec<_>>()
        );
        let root = Vec3::from_array(big.root_position(0).unwrap());
        assert!(root.distance(pose.root_pos_world * 1.25) < 1e-5, "{root}");
        let fingerless = tracksuit_math::Skeleton::new(
            vec!["pelvis".into()],
            vec![None],
            vec![Vec3::new(0.0, 1.0, 0.0)],
        )
        .unwrap();
        assert!(matches!(
            big.with_proportions_of(fingerless),
            Err(ExportError::SkeletonMismatch(_))
        ));
    }

    #[test]
    fn joint_rotations_walk_one_joint() {
        let skeleton = character::skeleton();
        let n = skeleton.len();
        let mut a = Animation::new(skeleton, 10.0).unwrap();
        for k in 0..3 {
            let mut pose = Pose::rest(n, Vec3::ZERO);
            pose.rot_local[7] = Quat::from_rotation_z(k as f32 * 0.1);
            a.push(&pose).unwrap();
        }
        let z: Vec<f32> = a.joint_rotations(7).map(|q| q[2]).collect();
        assert_eq!(z.len(), 3);
        assert!(z[0] == 0.0 && z[1] > 0.0 && z[2] > z[1]);
        assert!((a.duration_secs() - 0.2).abs() < 1e-6);
        assert_eq!(
            a.pose(2).unwrap().rot_local[7],
            Quat::from_array(a.rotations(2).unwrap()[7])
        );
    }
}
