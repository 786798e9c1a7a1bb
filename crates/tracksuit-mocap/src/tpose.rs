//! Deriving a rig's T-pose frames from standing motion, as the Bandai Namco table was.
//!
//! For each clip's first frame (an actor standing at the start of a take): turn the whole
//! body so it faces +Z (heading from the hips, left hip toward +X); for each mapped joint,
//! swing its bone onto the character's T-pose bone direction (joints without a bone take
//! their parent's swing); snap the result to the nearest of the 24 axis-aligned rotations.
//! The frame most clips agree on wins. Arms hang in such frames, so the swing does the work
//! of lifting them into the T; the snap removes the actor's small deviations.

use glam::{Mat3, Quat, Vec3};

use tracksuit_bvh::Bvh;
use tracksuit_math::character;

use crate::retarget::source_transforms_world;
use crate::rig::{SourceRig, strip_namespace};

/// The 24 rotations that map the axes onto signed axes.
pub fn axis_aligned_rotations() -> Vec<Mat3> {
    let axes = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::NEG_X,
        Vec3::NEG_Y,
        Vec3::NEG_Z,
    ];
    let mut out = Vec::with_capacity(24);
    for x in axes {
        for y in axes {
            if x.dot(y).abs() < 0.5 {
                out.push(Mat3::from_cols(x, y, x.cross(y)));
            }
        }
    }
    out
}

/// The axis-aligned rotation nearest to `q` (largest `trace(candidate^T * q)`).
pub fn snap_to_axes(q: Quat) -> Quat {
    let m = Mat3::from_quat(q);
    let score = |c: &Mat3| c.x_axis.dot(m.x_axis) + c.y_axis.dot(m.y_axis) + c.z_axis.dot(m.z_axis);
    let best = axis_aligned_rotations()
        .into_iter()
        .max_by(|a, b| score(a).total_cmp(&score(b)));
    best.map_or(Quat::IDENTITY, |m| Quat::from_mat3(&m).normalize())
}

/// T-pose frames of the rig's mapped source joints, voted over the first frames of `clips`.
/// Returns `(source joint, frame, votes)`, one per mapped joint found in the clips.
pub fn derive_tpose_frames(rig: &SourceRig, clips: &[Bvh]) -> Vec<(String, Quat, usize)> {
    let mut votes: Vec<(String, Vec<Quat>)> = Vec::new();
    for bvh in clips {
        for (name, q) in clip_tpose_frames(rig, bvh) {
            match votes.iter_mut().find(|(n, _)| *n == name) {
                Some((_, list)) => list.push(q),
                None => votes.push((name, vec![q])),
            }
        }
    }
    votes
        .into_iter()
        .map(|(name, list)| majority(name, &list))
        .collect()
}

fn majority(name: String, list: &[Quat]) -> (String, Quat, usize) {
    let count = |q: &Quat| list.iter().filter(|o| o.dot(*q).abs() > 0.99).count();
    let best = list
        .iter()
        .copied()
        .max_by_key(count)
        .unwrap_or(Quat::IDENTITY);
    let votes = count(&best);
    (name, best, votes)
}

/// One clip's snapped T-pose frame per mapped source joint.
fn clip_tpose_frames(rig: &SourceRig, bvh: &Bvh) -> Vec<(String, Quat)> {
    let canonical = character::skeleton();
    let Some(world) = source_transforms_world(bvh, 0, rig.metres_per_unit) else {
        return Vec::new();
    };
    let find = |char_joint: &str| -> Option<usize> {
        let (_, names) = rig.joint_map.iter().find(|(c, _)| c == char_joint)?;
        names.iter().find_map(|n| {
            bvh.joints
                .iter()
                .position(|j| strip_namespace(&j.name) == n)
        })
    };
    let (Some(l), Some(r)) = (find("left_upper_leg"), find("right_upper_leg")) else {
        return Vec::new();
    };
    let left = world[l].0 - world[r].0;
    let forward = Vec3::new(left.x, 0.0, left.z).cross(Vec3::Y);
    let unyaw = Quat::from_rotation_y(-forward.x.atan2(forward.z));
    let mut swings: Vec<Quat> = vec![Quat::IDENTITY; canonical.len()];
    let mut out = Vec::new();
    for (j, name) in canonical.names().iter().enumerate() {
        let Some(s) = find(name) else { continue };
        let inherited = canonical.parents()[j].map_or(Quat::IDENTITY, |p| swings[p]);
        let bone = canonical
            .children(j)
            .find(|&c| !name.ends_with("_hand") || canonical.names()[c].ends_with("middle_1"));
        let swing = bone
            .and_then(|c| Some((c, find(&canonical.names()[c])?)))
            .and_then(|(c, sc)| {
                let observed = unyaw * (world[sc].0 - world[s].0);
                let target = canonical.offsets_in_parent()[c];
                (observed.length() > 1e-4)
                    .then(|| Quat::from_rotation_arc(observed.normalize(), target.normalize()))
            })
            .unwrap_or(inherited);
        swings[j] = swing;
        out.push((
            strip_namespace(&bvh.joints[s].name).to_string(),
            snap_to_axes(swing * unyaw * world[s].1),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_24_proper_axis_rotations() {
        let all = axis_aligned_rotations();
        assert_eq!(all.len(), 24);
        assert!(all.iter().all(|m| (m.determinant() - 1.0).abs() < 1e-6));
    }

    #[test]
    fn snapping_recovers_a_perturbed_axis_rotation() {
        let exact = Quat::from_mat3(&Mat3::from_cols(Vec3::Y, Vec3::NEG_X, Vec3::Z));
        let noisy = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(-0.2) * exact;
        assert!(snap_to_axes(noisy).dot(exact).abs() > 1.0 - 1e-6);
    }
}
