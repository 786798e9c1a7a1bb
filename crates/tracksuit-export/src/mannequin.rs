//! [`mannequin`]: the project's own character mesh, generated for any proportions.
//!
//! A wooden-artist's-mannequin look: one rounded, tapered [`Capsule`] per bone (a pelvis, belly
//! and chest block, neck, an egg-shaped head with a nose so the facing shows, arms, flat palms
//! with three segments on every finger, legs, feet and toes), each smooth-skinned across the
//! joints at its ends. Shapes are placed from the skeleton's rest joint positions and sized by
//! its height, so an actor's proportions get a mannequin that fits. Joints of a skeleton that
//! is not the character get a plain capsule to their first child.

use glam::{Vec2, Vec3};
use tracksuit_math::{Skeleton, character};

use crate::SkinnedMesh;
use crate::capsule::{Capsule, Resolution, Skin};

/// The mannequin's colour: a light warm sand (linear RGB; sRGB about #d2b99b).
pub const MANNEQUIN_COLOR: [f32; 4] = [0.64, 0.49, 0.33, 1.0];

const TRUNK: Resolution = Resolution {
    around: 16,
    cap_rings: 4,
    body_rings: 4,
};
const LIMB: Resolution = Resolution {
    around: 12,
    cap_rings: 3,
    body_rings: 4,
};
const FINGER: Resolution = Resolution {
    around: 8,
    cap_rings: 2,
    body_rings: 1,
};

/// The mannequin for `skeleton` in its rest pose (world space, metres), skinned to its joints.
pub fn mannequin(skeleton: &Skeleton) -> SkinnedMesh {
    let mut builder = Builder::new(skeleton);
    builder.trunk();
    for side in ["left", "right"] {
        builder.arm(side);
        builder.hand(side);
        builder.leg(side);
    }
    builder.unowned_bones();
    let mut mesh = builder.mesh;
    mesh.base_color = MANNEQUIN_COLOR;
    mesh
}

/// Height of the default character from the floor to the top of the head (metres).
fn default_height() -> f32 {
    height_of(&character::skeleton()).unwrap_or(1.74)
}

/// Top of `head_end` above the lowest joint, if the skeleton has a `head_end`.
fn height_of(skeleton: &Skeleton) -> Option<f32> {
    let rest = skeleton.rest_positions_world();
    let top = rest.get(skeleton.index_of("head_end")?)?.y;
    let bottom = rest.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    Some(top - bottom).filter(|h| h.is_finite() && *h > 0.0)
}

/// One part to build: the owner joint, the shape and how it blends into its neighbours.
struct Part<'a> {
    owner: &'a str,
    /// The joint the bone points to (the skin's child), or `None` for a part with no bone
    /// direction of its own (it then uses the capsule's axis).
    toward: Option<&'a str>,
    blend_parent: Option<f32>,
    blend_child: Option<f32>,
    capsule: Capsule,
}

struct Builder<'a> {
    skeleton: &'a Skeleton,
    rest: Vec<Vec3>,
    scale: f32,
    owned: Vec<bool>,
    mesh: SkinnedMesh,
}

impl<'a> Builder<'a> {
    fn new(skeleton: &'a Skeleton) -> Self {
        let scale = height_of(skeleton).map_or(1.0, |h| h / default_height());
        Self {
            skeleton,
            rest: skeleton.rest_positions_world(),
            scale,
            owned: vec![false; skeleton.len()],
            mesh: SkinnedMesh::default(),
        }
    }

    fn at(&self, name: &str) -> Option<Vec3> {
        self.skeleton.index_of(name).map(|i| self.rest[i])
    }

    /// A capsule of radii and caps given for the default height (scaled here).
    #[allow(clippy::too_many_arguments)]
    fn capsule(
        &self,
        start: Vec3,
        end: Vec3,
        r0: [f32; 2],
        r1: [f32; 2],
        hint: Vec3,
        caps: [f32; 2],
        squareness: f32,
        resolution: Resolution,
    ) -> Capsule {
        let s = self.scale;
        Capsule {
            start,
            end,
            radius_start: Vec2::from_array(r0) * s,
            radius_end: Vec2::from_array(r1) * s,
            width_hint: hint,
            caps: Vec2::from_array(caps) * s,
            squareness,
            resolution,
        }
    }

    fn add(&mut self, part: Part) {
        let Some(owner) = self.skeleton.index_of(part.owner) else {
            return;
        };
        let origin = self.rest[owner];
        let child = part.toward.and_then(|name| self.skeleton.index_of(name));
        let axis = (part.capsule.end - part.capsule.start).normalize_or(Vec3::Y);
        let (dir, length) = match child {
            Some(c) if (self.rest[c] - origin).length() > 1e-6 => (
                (self.rest[c] - origin).normalize(),
                (self.rest[c] - origin).length(),
            ),
            _ => (axis, (part.capsule.end - origin).dot(axis)),
        };
        let parent = self.skeleton.parents()[owner];
        let s = self.scale;
        let skin = Skin {
            owner: owner as u16,
            origin,
            dir,
            length,
            parent: parent
                .zip(part.blend_parent)
                .map(|(p, b)| (p as u16, b * s)),
            child: child.zip(part.blend_child).map(|(c, b)| (c as u16, b * s)),
        };
        self.owned[owner] = true;
        self.mesh.append(&part.capsule.mesh(&skin));
    }

    fn trunk(&mut self) {
        let (Some(pelvis), Some(spine), Some(chest), Some(neck), Some(head), Some(head_end)) = (
            self.at("pelvis"),
            self.at("spine"),
            self.at("chest"),
            self.at("neck"),
            self.at("head"),
            self.at("head_end"),
        ) else {
            return;
        };
        let s = self.scale;
        let up = Vec3::Y * s;
        let c = self.capsule(
            pelvis - 0.05 * up,
            pelvis + 0.04 * up,
            [0.14, 0.095],
            [0.135, 0.09],
            Vec3::X,
            [0.06, 0.05],
            2.5,
            TRUNK,
        );
        self.add(Part {
            owner: "pelvis",
            toward: Some("spine"),
            blend_parent: None,
            blend_child: Some(0.05),
            capsule: c,
        });
        let c = self.capsule(
            spine,
            chest,
            [0.13, 0.088],
            [0.145, 0.092],
            Vec3::X,
            [0.06, 0.06],
            2.5,
            TRUNK,
        );
        self.add(Part {
            owner: "spine",
            toward: Some("chest"),
            blend_parent: Some(0.05),
            blend_child: Some(0.05),
            capsule: c,
        });
        let c = self.capsule(
            chest + 0.02 * up,
            neck - 0.05 * up,
            [0.15, 0.095],
            [0.17, 0.1],
            Vec3::X,
            [0.07, 0.06],
            2.5,
            TRUNK,
        );
        self.add(Part {
            owner: "chest",
            toward: Some("neck"),
            blend_parent: Some(0.05),
            blend_child: None,
            capsule: c,
        });
        let c = self.capsule(
            neck - 0.02 * up,
            head,
            [0.045, 0.045],
            [0.042, 0.042],
            Vec3::X,
            [0.03, 0.03],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: "neck",
            toward: Some("head"),
            blend_parent: Some(0.03),
            blend_child: Some(0.03),
            capsule: c,
        });
        let centre = head.lerp(head_end, 0.55) + Vec3::Z * 0.01 * s;
        let c = self.capsule(
            centre - 0.03 * up,
            centre + 0.03 * up,
            [0.075, 0.09],
            [0.085, 0.1],
            Vec3::X,
            [0.07, 0.08],
            2.0,
            TRUNK,
        );
        self.add(Part {
            owner: "head",
            toward: None,
            blend_parent: None,
            blend_child: None,
            capsule: c,
        });
        let nose = centre + Vec3::new(0.0, -0.01, 0.093) * s;
        let c = self.capsule(
            nose + 0.012 * up,
            nose - 0.012 * up,
            [0.009, 0.012],
            [0.011, 0.016],
            Vec3::X,
            [0.01, 0.012],
            2.0,
            FINGER,
        );
        self.add(Part {
            owner: "head",
            toward: None,
            blend_parent: None,
            blend_child: None,
            capsule: c,
        });
    }

    fn arm(&mut self, side: &str) {
        let j = |n: &str| format!("{side}_{n}");
        let (Some(shoulder), Some(upper), Some(lower), Some(hand)) = (
            self.at(&j("shoulder")),
            self.at(&j("upper_arm")),
            self.at(&j("lower_arm")),
            self.at(&j("hand")),
        ) else {
            return;
        };
        let c = self.capsule(
            shoulder,
            upper,
            [0.045, 0.05],
            [0.055, 0.055],
            Vec3::Y,
            [0.04, 0.04],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("shoulder"),
            toward: Some(&j("upper_arm")),
            blend_parent: Some(0.03),
            blend_child: Some(0.04),
            capsule: c,
        });
        let c = self.capsule(
            upper,
            lower,
            [0.055, 0.055],
            [0.04, 0.043],
            Vec3::Y,
            [0.045, 0.038],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("upper_arm"),
            toward: Some(&j("lower_arm")),
            blend_parent: Some(0.04),
            blend_child: Some(0.035),
            capsule: c,
        });
        let c = self.capsule(
            lower,
            hand,
            [0.036, 0.042],
            [0.024, 0.033],
            Vec3::Y,
            [0.035, 0.025],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("lower_arm"),
            toward: Some(&j("hand")),
            blend_parent: Some(0.035),
            blend_child: Some(0.025),
            capsule: c,
        });
    }

    fn hand(&mut self, side: &str) {
        let j = |n: &str| format!("{side}_{n}");
        let Some(wrist) = self.at(&j("hand")) else {
            return;
        };
        let knuckles: Vec<Vec3> = ["index", "middle", "ring", "pinky"]
            .iter()
            .filter_map(|f| self.at(&j(&format!("{f}_1"))))
            .collect();
        if knuckles.len() == 4 {
            let k = knuckles.iter().sum::<Vec3>() / 4.0;
            let c = self.capsule(
                wrist.lerp(k, 0.2),
                wrist.lerp(k, 0.85),
                [0.017, 0.036],
                [0.014, 0.046],
                Vec3::Y,
                [0.02, 0.014],
                4.0,
                LIMB,
            );
            self.add(Part {
                owner: &j("hand"),
                toward: None,
                blend_parent: Some(0.02),
                blend_child: None,
                capsule: c,
            });
        }
        for (finger, radius) in character::FINGERS
            .iter()
            .zip([0.011, 0.0088, 0.0092, 0.0086, 0.0076])
        {
            for k in 1..=3 {
                self.finger_segment(side, finger, k, radius);
            }
        }
    }

    fn finger_segment(&mut self, side: &str, finger: &str, k: usize, radius: f32) {
        let owner = format!("{side}_{finger}_{k}");
        let next = if k < 3 {
            format!("{side}_{finger}_{}", k + 1)
        } else {
            format!("{side}_{finger}_tip")
        };
        let (Some(a), Some(b)) = (self.at(&owner), self.at(&next)) else {
            return;
        };
        let taper = [1.0, 0.9, 0.8, 0.72];
        let thumb_base = if finger == "thumb" && k == 1 {
            1.35
        } else {
            1.0
        };
        let r0 = radius * taper[k - 1] * thumb_base;
        let r1 = radius * taper[k];
        let tip = k == 3;
        let end = if tip {
            b - (b - a).normalize_or(Vec3::X) * r1 * self.scale * 0.9
        } else {
            b
        };
        let c = self.capsule(
            a,
            end,
            [r0 * 0.85, r0],
            [r1 * 0.85, r1],
            Vec3::Y,
            [r0, r1],
            2.0,
            FINGER,
        );
        let blend_parent = if k == 1 { 0.012 } else { 0.008 };
        let blend_child = (!tip).then_some(0.008);
        self.add(Part {
            owner: &owner,
            toward: Some(&next),
            blend_parent: Some(blend_parent),
            blend_child,
            capsule: c,
        });
    }

    fn leg(&mut self, side: &str) {
        let j = |n: &str| format!("{side}_{n}");
        let (Some(hip), Some(knee), Some(ankle), Some(toes), Some(toes_end)) = (
            self.at(&j("upper_leg")),
            self.at(&j("lower_leg")),
            self.at(&j("foot")),
            self.at(&j("toes")),
            self.at(&j("toes_end")),
        ) else {
            return;
        };
        let s = self.scale;
        let c = self.capsule(
            hip,
            knee,
            [0.085, 0.088],
            [0.056, 0.058],
            Vec3::X,
            [0.06, 0.05],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("upper_leg"),
            toward: Some(&j("lower_leg")),
            blend_parent: Some(0.05),
            blend_child: Some(0.05),
            capsule: c,
        });
        let c = self.capsule(
            knee,
            ankle + Vec3::Y * 0.03 * s,
            [0.056, 0.06],
            [0.036, 0.038],
            Vec3::X,
            [0.05, 0.03],
            2.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("lower_leg"),
            toward: Some(&j("foot")),
            blend_parent: Some(0.05),
            blend_child: Some(0.035),
            capsule: c,
        });
        let heel = ankle + Vec3::new(0.0, -0.035, -0.045) * s;
        let ball = toes + Vec3::new(0.0, 0.03, -0.005) * s;
        let c = self.capsule(
            heel,
            ball,
            [0.04, 0.032],
            [0.045, 0.022],
            Vec3::X,
            [0.035, 0.02],
            3.0,
            LIMB,
        );
        self.add(Part {
            owner: &j("foot"),
            toward: Some(&j("toes")),
            blend_parent: None,
            blend_child: Some(0.02),
            capsule: c,
        });
        let c = self.capsule(
            toes + Vec3::new(0.0, 0.022, 0.0) * s,
            toes_end + Vec3::new(0.0, 0.018, -0.025) * s,
            [0.045, 0.02],
            [0.04, 0.016],
            Vec3::X,
            [0.015, 0.02],
            3.0,
            FINGER,
        );
        self.add(Part {
            owner: &j("toes"),
            toward: Some(&j("toes_end")),
            blend_parent: Some(0.015),
            blend_child: None,
            capsule: c,
        });
    }

    /// A plain capsule from every joint that has children but no part yet to its first child.
    fn unowned_bones(&mut self) {
        for joint in 0..self.skeleton.len() {
            let Some(child) = self.skeleton.children(joint).next() else {
                continue;
            };
            if self.owned[joint] {
                continue;
            }
            let (a, b) = (self.rest[joint], self.rest[child]);
            let length = (b - a).length();
            if length < 1e-4 {
                continue;
            }
            let r = 0.12 * length / self.scale;
            let c = self.capsule(
                a,
                b,
                [r, r],
                [0.8 * r, 0.8 * r],
                Vec3::Y,
                [r, 0.8 * r],
                2.0,
                LIMB,
            );
            let names = self.skeleton.names();
            let (owner, toward) = (names[joint].clone(), names[child].clone());
            self.add(Part {
                owner: &owner,
                toward: Some(&toward),
                blend_parent: Some(0.3 * r),
                blend_child: Some(0.3 * r),
                capsule: c,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn character_mannequin_is_valid_and_small() {
        let skeleton = character::skeleton();
        let mesh = mannequin(&skeleton);
        mesh.validate(skeleton.len()).unwrap();
        assert!(
            mesh.triangle_count() > 2000 && mesh.triangle_count() < 12000,
            "{} triangles",
            mesh.triangle_count()
        );
        assert!(mesh.vertex_count() < 65536, "indices fit u16");
        let (lo, hi) = mesh.bounds();
        assert!(
            lo[1].abs() < 0.02,
            "feet on the floor: lowest point {}",
            lo[1]
        );
        assert!(hi[1] > 1.72 && hi[1] < 1.8, "head top at {}", hi[1]);
        assert!(
            hi[0] > 0.85 && lo[0] < -0.85,
            "arms span the T: {} {}",
            lo[0],
            hi[0]
        );
    }

    #[test]
    fn every_moving_joint_has_skin_and_fingers_bend_their_own_vertices() {
        let skeleton = character::skeleton();
        let mesh = mannequin(&skeleton);
        let mut influence = vec![0.0f32; skeleton.len()];
        for (j, w) in mesh.joints.iter().zip(&mesh.weights) {
            for k in 0..4 {
                influence[usize::from(j[k])] += w[k];
            }
        }
        for (i, name) in skeleton.names().iter().enumerate() {
            let end = character::is_end_joint(name);
            assert_eq!(
                influence[i] > 1.0,
                !end,
                "{name}: total weight {}",
                influence[i]
            );
        }
    }

    /// A calibrated body is not a uniform scaling: shorter forearms and longer shins move the
    /// mesh's hands and soles with their joints.
    #[test]
    fn the_mesh_follows_non_uniform_proportions() {
        let base = character::skeleton();
        let factor = |name: &str| {
            if name.ends_with("lower_arm") || name.ends_with("_hand") {
                0.8
            } else if name.ends_with("_foot") {
                1.15
            } else {
                1.0
            }
        };
        let offsets = base
            .names()
            .iter()
            .zip(base.offsets_in_parent())
            .map(|(name, o)| *o * factor(name))
            .collect();
        let user = base.with_offsets(offsets).unwrap();
        let extent = |s: &Skeleton| {
            let rest = s.rest_positions_world();
            let right = rest.iter().map(|p| p.x).fold(f32::NEG_INFINITY, f32::max);
            let low = rest.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
            (right, low)
        };
        let ((base_right, base_low), (user_right, user_low)) = (extent(&base), extent(&user));
        let ((base_lo, base_hi), (user_lo, user_hi)) =
            (mannequin(&base).bounds(), mannequin(&user).bounds());
        assert!(base_right - user_right > 0.08, "the hands moved in");
        assert!(
            ((base_hi[0] - user_hi[0]) - (base_right - user_right)).abs() < 0.01,
            "mesh hands {} -> {}, joints {base_right} -> {user_right}",
            base_hi[0],
            user_hi[0]
        );
        assert!(base_low - user_low > 0.05, "the ankles moved down");
        assert!(
            ((base_lo[1] - user_lo[1]) - (base_low - user_low)).abs() < 0.01,
            "mesh soles {} -> {}, joints {base_low} -> {user_low}",
            base_lo[1],
            user_lo[1]
        );
    }

    #[test]
    fn other_proportions_and_other_skeletons_get_a_mesh() {
        let skeleton = character::skeleton();
        let tall = skeleton
            .with_offsets(
                skeleton
                    .offsets_in_parent()
                    .iter()
                    .map(|o| *o * 1.2)
                    .collect(),
            )
            .unwrap();
        let (_, hi) = mannequin(&tall).bounds();
        assert!(hi[1] > 1.2 * 1.72, "scaled head top {}", hi[1]);
        let chain = Skeleton::new(
            vec!["a".into(), "b".into()],
            vec![None, Some(0)],
            vec![Vec3::ZERO, Vec3::X],
        )
        .unwrap();
        let mesh = mannequin(&chain);
        mesh.validate(2).unwrap();
        assert!(mesh.triangle_count() > 0);
    }
}
