//! [`ProportionSpread`]: random body sizes and limb lengths for augmentation copies, so that a
//! model trained on one actor's skeleton also sees shorter, taller, longer-armed bodies.

use rand::Rng;
use rand_distr::StandardNormal;

use tracksuit_math::Pose;
use tracksuit_mocap::Clip;

/// Spread of the random body proportions of an augmented copy (log-normal scale factors).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ProportionSpread {
    /// Standard deviation of the log of the whole body's scale (0.05: about 5 % of height).
    pub height_sigma: f32,
    /// Standard deviation of the log of each limb group's extra scale (legs, arms, and the trunk:
    /// spine, neck and head; left and right alike).
    pub limb_sigma: f32,
}

/// Which scale factor a joint's offset takes (an index into the factors of [`ProportionSpread::resized`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Limb {
    Legs = 0,
    Arms = 1,
    Trunk = 2,
}

/// The limb of a character joint (`docs/skeleton.md` names).
fn limb_of(joint_name: &str) -> Limb {
    if ["leg", "foot", "toe"]
        .iter()
        .any(|k| joint_name.contains(k))
    {
        Limb::Legs
    } else if [
        "shoulder", "arm", "hand", "thumb", "index", "middle", "ring", "pinky",
    ]
    .iter()
    .any(|k| joint_name.contains(k))
    {
        Limb::Arms
    } else {
        Limb::Trunk
    }
}

impl ProportionSpread {
    /// True when it changes nothing.
    pub fn is_none(&self) -> bool {
        self.height_sigma == 0.0 && self.limb_sigma == 0.0
    }

    /// `clip` on a randomly resized skeleton: every bone offset times the body's and its limb's
    /// factor, the root trajectory times the legs' (the pelvis height follows the legs). The local
    /// rotations, and so the body targets, are unchanged.
    pub fn resized<R: Rng>(&self, clip: &Clip, rng: &mut R) -> Clip {
        let body = log_normal(self.height_sigma, rng);
        let factors: [f32; 3] = std::array::from_fn(|_| body * log_normal(self.limb_sigma, rng));
        let skeleton = &clip.skeleton;
        let offsets = skeleton
            .names()
            .iter()
            .zip(skeleton.offsets_in_parent())
            .map(|(name, o)| *o * factors[limb_of(name) as usize])
            .collect();
        let Ok(resized) = skeleton.with_offsets(offsets) else {
            return clip.clone();
        };
        let legs = factors[Limb::Legs as usize];
        let poses = clip
            .poses
            .iter()
            .map(|p| Pose {
                root_pos_world: p.root_pos_world * legs,
                ..p.clone()
            })
            .collect();
        Clip {
            skeleton: resized,
            fps: clip.fps,
            poses,
        }
    }
}

/// `exp(N(0, sigma))`, the normal draw clamped to 3 sigma (no giants).
fn log_normal<R: Rng>(sigma: f32, rng: &mut R) -> f32 {
    let unit: f32 = rng.sample(StandardNormal);
    (unit.clamp(-3.0, 3.0) * sigma).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use rand::SeedableRng;
    use tracksuit_math::Skeleton;

    #[test]
    fn bones_scale_by_limb_and_the_root_follows_the_legs() {
        let names = [
            "pelvis",
            "left_upper_leg",
            "left_lower_leg",
            "chest",
            "left_upper_arm",
        ]
        .map(String::from)
        .to_vec();
        let parents = vec![None, Some(0), Some(1), Some(0), Some(3)];
        let offsets = vec![
            Vec3::new(0.0, 0.9, 0.0),
            Vec3::new(0.1, -0.1, 0.0),
            Vec3::new(0.0, -0.4, 0.0),
            Vec3::new(0.0, 0.3, 0.0),
            Vec3::new(0.2, 0.0, 0.0),
        ];
        let skeleton = Skeleton::new(names, parents, offsets.clone()).unwrap();
        let poses = vec![Pose::rest(5, Vec3::new(1.0, 0.9, 2.0))];
        let clip = Clip {
            skeleton,
            fps: 30.0,
            poses,
        };
        let proportions = ProportionSpread {
            height_sigma: 0.1,
            limb_sigma: 0.1,
        };
        let resized = proportions.resized(&clip, &mut rand::rngs::StdRng::seed_from_u64(3));
        let ratio =
            |j: usize| resized.skeleton.offsets_in_parent()[j].length() / offsets[j].length();
        assert!(
            (ratio(1) - ratio(2)).abs() < 1e-6,
            "one factor for the whole leg"
        );
        assert!((ratio(1) - ratio(4)).abs() > 1e-4, "arms and legs differ");
        assert!((0.5..2.0).contains(&ratio(3)));
        let root = resized.poses[0].root_pos_world;
        assert!(
            (root / Vec3::new(1.0, 0.9, 2.0) - Vec3::splat(ratio(1)))
                .abs()
                .max_element()
                < 1e-5,
            "root moves with the legs"
        );
        assert_eq!(resized.poses[0].rot_local, clip.poses[0].rot_local);
    }

    #[test]
    fn limbs_are_read_from_the_character_names() {
        assert_eq!(limb_of("left_upper_leg"), Limb::Legs);
        assert_eq!(limb_of("right_toes_end"), Limb::Legs);
        assert_eq!(limb_of("left_lower_arm"), Limb::Arms);
        assert_eq!(limb_of("right_index_2"), Limb::Arms);
        assert_eq!(limb_of("chest"), Limb::Trunk);
        assert_eq!(limb_of("head_end"), Limb::Trunk);
    }
}
