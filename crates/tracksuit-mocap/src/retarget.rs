//! [`Retargeter`]: BVH motion onto the character skeleton, through world space.
//!
//! For a character joint `j` driven by source joint `s`, the world rotation is
//! `rot_world(j) = rot_world_src(s) * tpose_src(s)^-1`, where `tpose_src(s)` is the source
//! joint's frame in the T-pose (the rig's axis-aligned frame, swung so that the bone to the
//! joint's main child points exactly along the character's bone). In the T-pose every
//! character frame is then world-aligned, as the character's convention requires.
//!
//! The retargeted skeleton keeps the *source's* proportions (offsets taken from the source
//! T-pose), so mapped joints land exactly on the source joints. Where the character skips a
//! source joint (Mixamo's `Spine1` between `spine` and `chest`), the parent is turned so its
//! bone still points at the source child; that bone's length is the T-pose chord.

use glam::{Quat, Vec3};

use tracksuit_bvh::Bvh;
use tracksuit_math::{MissingJoint, Pose, Skeleton, character};

use crate::rig::{SourceRig, strip_namespace};
use crate::{Clip, MocapError};

/// Bones shorter than this (metres) give no direction.
const MIN_BONE_M: f32 = 1e-4;

/// Retargets the motion of one source hierarchy onto the character skeleton.
#[derive(Debug, Clone)]
pub struct Retargeter {
    /// Source joint driving each character joint.
    source_of: Vec<Option<usize>>,
    /// Inverse T-pose frame of each source joint.
    tpose_src_inv: Vec<Quat>,
    /// Character joints whose main bone skips source joints: (joint, main child).
    folded: Vec<(usize, usize)>,
    /// The character topology with the source's proportions.
    skeleton: Skeleton,
    /// Source joint positions in the T-pose (metres, source root at the origin).
    tpose_pos_src: Vec<Vec3>,
    metres_per_unit: f32,
}

/// World transforms of source joints (positions in metres).
struct SourceWorld {
    pos: Vec<Vec3>,
    rot: Vec<Quat>,
}

impl Retargeter {
    /// Prepares retargeting from `bvh`'s hierarchy with `rig`.
    pub fn new(rig: &SourceRig, bvh: &Bvh, source_name: &str) -> Result<Self, MocapError> {
        let canonical = character::skeleton();
        let source_of = map_joints(rig, bvh, &canonical, source_name)?;
        let parents: Vec<Option<usize>> = bvh.joints.iter().map(|j| j.parent).collect();
        let frames: Vec<Quat> = bvh
            .joints
            .iter()
            .map(|j| rig.tpose_frame(strip_namespace(&j.name)))
            .collect();
        let pos_tpose = tpose_positions(bvh, &frames, rig.metres_per_unit);
        let mut tpose = frames.clone();
        let mut folded = Vec::new();
        for j in 0..canonical.len() {
            let (Some(s), Some(mc)) = (source_of[j], main_child(&canonical, j)) else {
                continue;
            };
            let Some(smc) = source_of[mc].filter(|&smc| is_descendant(&parents, smc, s)) else {
                continue;
            };
            let dir_src = pos_tpose[smc] - pos_tpose[s];
            let dir_char = canonical.offsets_in_parent()[mc];
            if dir_src.length() > MIN_BONE_M && dir_char.length() > MIN_BONE_M {
                tpose[s] = (Quat::from_rotation_arc(dir_src.normalize(), dir_char.normalize())
                    * frames[s])
                    .normalize();
            }
            if parents[smc] != Some(s) {
                folded.push((j, mc));
            }
        }
        // Unmapped source joints (Mixamo's `Spine1`) turn with their parent's swing.
        for (u, parent) in parents.iter().enumerate() {
            if let (Some(p), false) = (*parent, source_of.contains(&Some(u))) {
                tpose[u] = (tpose[p] * frames[p].inverse() * frames[u]).normalize();
            }
        }
        let offsets = character_offsets(
            &canonical, &source_of, &parents, &frames, &tpose, &pos_tpose,
        );
        let skeleton = canonical
            .with_offsets(offsets)
            .map_err(|error| MocapError::Skeleton {
                source_name: source_name.to_string(),
                error,
            })?;
        let tpose_pos_src = tpose_positions(bvh, &tpose, rig.metres_per_unit);
        let tpose_src_inv = tpose.iter().map(|q| q.inverse()).collect();
        Ok(Self {
            source_of,
            tpose_src_inv,
            folded,
            skeleton,
            tpose_pos_src,
            metres_per_unit: rig.metres_per_unit,
        })
    }

    /// The source joint driving each character joint (`None`: rest rotation).
    pub fn source_of(&self) -> &[Option<usize>] {
        &self.source_of
    }

    /// Source joint positions with the source standing in the character's T-pose
    /// (metres, source root at the origin): the T-pose "built from the source".
    pub fn source_tpose_positions(&self) -> &[Vec3] {
        &self.tpose_pos_src
    }

    /// The character skeleton with the source's proportions.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The whole motion of `bvh` (which must have the hierarchy this was built for).
    pub fn retarget(&self, bvh: &Bvh) -> Clip {
        let mut locals = Vec::new();
        let poses = (0..bvh.frame_count)
            .filter_map(|f| self.retarget_frame(bvh, f, &mut locals))
            .collect();
        let fps = if bvh.frame_time_secs > 0.0 {
            1.0 / bvh.frame_time_secs
        } else {
            30.0
        };
        Clip {
            skeleton: self.skeleton.clone(),
            fps,
            poses,
        }
    }

    /// One frame of `bvh` as a character pose; `None` if the frame is out of range.
    pub fn retarget_frame(
        &self,
        bvh: &Bvh,
        frame: usize,
        locals: &mut Vec<(Vec3, Quat)>,
    ) -> Option<Pose> {
        let src = source_world(bvh, frame, self.metres_per_unit, locals)?;
        let parents = self.skeleton.parents();
        let mut rot_world: Vec<Quat> = Vec::with_capacity(parents.len());
        for (j, parent) in parents.iter().enumerate() {
            let inherited = parent.map_or(Quat::IDENTITY, |p| rot_world[p]);
            let mut rot =
                self.source_of[j].map_or(inherited, |s| src.rot[s] * self.tpose_src_inv[s]);
            if let Some(&(_, mc)) = self.folded.iter().find(|(fj, _)| *fj == j) {
                rot = self.aim_folded_bone(&src, j, mc, rot);
            }
            rot_world.push(rot.normalize());
        }
        let rot_local = parents
            .iter()
            .zip(&rot_world)
            .map(|(parent, rot)| parent.map_or(*rot, |p| rot_world[p].inverse() * *rot))
            .collect();
        let root_pos_world = self.source_of[0].map_or(Vec3::ZERO, |s| src.pos[s]);
        Some(Pose {
            rot_local,
            root_pos_world,
        })
    }

    /// Turns a joint whose bone skips source joints so the bone points at the source child.
    fn aim_folded_bone(&self, src: &SourceWorld, j: usize, mc: usize, rot: Quat) -> Quat {
        let (Some(s), Some(smc)) = (self.source_of[j], self.source_of[mc]) else {
            return rot;
        };
        let target = src.pos[smc] - src.pos[s];
        let current = rot * self.skeleton.offsets_in_parent()[mc];
        if target.length() < MIN_BONE_M || current.length() < MIN_BONE_M {
            return rot;
        }
        Quat::from_rotation_arc(current.normalize(), target.normalize()) * rot
    }
}

/// The joint a bone of `j` points to: the middle finger for hands, else the first child.
fn main_child(skeleton: &Skeleton, j: usize) -> Option<usize> {
    let name = skeleton.names()[j].as_str();
    if let Some(side) = name.strip_suffix("_hand") {
        return skeleton.index_of(&format!("{side}_middle_1"));
    }
    skeleton.children(j).next()
}

fn is_descendant(parents: &[Option<usize>], mut joint: usize, ancestor: usize) -> bool {
    while let Some(p) = parents.get(joint).copied().flatten() {
        if p == ancestor {
            return true;
        }
        joint = p;
    }
    false
}

/// For each character joint, the source joint driving it; errors if a body joint is missing.
fn map_joints(
    rig: &SourceRig,
    bvh: &Bvh,
    canonical: &Skeleton,
    source_name: &str,
) -> Result<Vec<Option<usize>>, MocapError> {
    let find = |name: &str| {
        bvh.joints
            .iter()
            .position(|j| strip_namespace(&j.name) == name)
    };
    let mut out = Vec::with_capacity(canonical.len());
    for name in canonical.names() {
        let candidates = rig
            .joint_map
            .iter()
            .find(|(c, _)| c == name)
            .map(|(_, s)| s.as_slice())
            .unwrap_or(&[]);
        let found = candidates.iter().find_map(|c| find(c));
        if found.is_none() && character::BODY_JOINTS.contains(&name.as_str()) {
            let joint = candidates.first().cloned().unwrap_or_else(|| name.clone());
            return Err(MocapError::MissingJoint {
                source_name: source_name.to_string(),
                rig: rig.kind.name(),
                joint: MissingJoint::new(joint),
            });
        }
        out.push(found);
    }
    Ok(out)
}

/// Source joint positions in the rig's T-pose (frames `frames`), metres, root at the origin.
fn tpose_positions(bvh: &Bvh, frames: &[Quat], metres_per_unit: f32) -> Vec<Vec3> {
    let mut pos: Vec<Vec3> = Vec::with_capacity(bvh.joints.len());
    for joint in &bvh.joints {
        let p = joint.parent.map_or(Vec3::ZERO, |p| {
            pos[p] + frames[p] * (joint.offset * metres_per_unit)
        });
        pos.push(p);
    }
    pos
}

/// Offsets of the character joints with the source's proportions.
fn character_offsets(
    canonical: &Skeleton,
    source_of: &[Option<usize>],
    parents_src: &[Option<usize>],
    frames: &[Quat],
    tpose: &[Quat],
    pos_tpose: &[Vec3],
) -> Vec<Vec3> {
    let from_source = |c: usize| -> Option<Vec3> {
        let p = canonical.parents()[c]?;
        let (sp, sc) = (source_of[p]?, source_of[c]?);
        if !is_descendant(parents_src, sc, sp) {
            return None;
        }
        let offset = tpose[sp] * (frames[sp].inverse() * (pos_tpose[sc] - pos_tpose[sp]));
        (offset.length() > MIN_BONE_M).then_some(offset)
    };
    let measured: Vec<Option<Vec3>> = (0..canonical.len()).map(from_source).collect();
    let scale = proportion_scale(canonical, &measured);
    canonical
        .offsets_in_parent()
        .iter()
        .zip(&measured)
        .map(|(canon, m)| m.unwrap_or(*canon * scale))
        .collect()
}

/// Source leg length over the character's, to size the joints the source lacks.
fn proportion_scale(canonical: &Skeleton, measured: &[Option<Vec3>]) -> f32 {
    let leg = ["left_lower_leg", "left_foot"];
    let mut src = 0.0;
    let mut canon = 0.0;
    for name in leg {
        let Some(i) = canonical.index_of(name) else {
            return 1.0;
        };
        let Some(m) = measured[i] else { return 1.0 };
        src += m.length();
        canon += canonical.offsets_in_parent()[i].length();
    }
    if canon > 0.0 { src / canon } else { 1.0 }
}

/// World transforms of every source joint at `frame`.
fn source_world(
    bvh: &Bvh,
    frame: usize,
    metres_per_unit: f32,
    locals: &mut Vec<(Vec3, Quat)>,
) -> Option<SourceWorld> {
    if !bvh.frame_local_transforms(frame, locals) {
        return None;
    }
    let mut pos: Vec<Vec3> = Vec::with_capacity(locals.len());
    let mut rot: Vec<Quat> = Vec::with_capacity(locals.len());
    for (joint, (t, r)) in bvh.joints.iter().zip(locals.iter()) {
        let t = *t * metres_per_unit;
        match joint.parent {
            Some(p) if p < pos.len() => {
                pos.push(pos[p] + rot[p] * t);
                rot.push(rot[p] * *r);
            }
            _ => {
                pos.push(t);
                rot.push(*r);
            }
        }
    }
    Some(SourceWorld { pos, rot })
}

/// World transforms (positions in metres) of every source joint at `frame`, for checks.
pub fn source_transforms_world(
    bvh: &Bvh,
    frame: usize,
    metres_per_unit: f32,
) -> Option<Vec<(Vec3, Quat)>> {
    let mut locals = Vec::new();
    source_world(bvh, frame, metres_per_unit, &mut locals)
        .map(|w| w.pos.into_iter().zip(w.rot).collect())
}
