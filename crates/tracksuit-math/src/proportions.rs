//! [`BodyProportions`]: the user's body, segment by segment, in metres.
//!
//! Each [`Segment`] owns some bones of the character topology (a bone is a joint's offset in
//! its parent). A skeleton with other proportions keeps the base's bone *directions* and scales
//! every bone of a segment by that segment's length over the base's, so a segment made of
//! several bones (pelvis to neck: spine, chest, neck) is split in the base's ratios. Left and
//! right share one length (the mean of the base's two sides when measured): the trackers see
//! both sides, and a body is close to symmetric.
//!
//! Bones no segment owns follow their neighbours: the head's end with the neck-to-head
//! segment, the toes' end with the foot, the fingers with the whole arm (upper plus lower).
//! The root's rest height is set so that the lowest foot joint (the toes, on the sole) stays
//! where the base has it: the body stands on the same floor.

use crate::Skeleton;
use glam::Vec3;

/// One named length of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Segment {
    /// Half the hip width: the sideways distance from the pelvis joint to each hip joint
    /// (`pelvis` -> `*_upper_leg`; the bone scales as a whole, so the hip's drop follows).
    PelvisToHip,
    /// Hip to knee (`*_upper_leg` -> `*_lower_leg`).
    Thigh,
    /// Knee to ankle (`*_lower_leg` -> `*_foot`).
    Shin,
    /// Ankle joint above the sole: the vertical drop of `*_foot` -> `*_toes` (the whole foot
    /// bone is scaled to it, so the foot's length follows).
    AnkleHeight,
    /// Pelvis to the neck's base (`pelvis` -> `spine` -> `chest` -> `neck`), path length.
    PelvisToNeck,
    /// Neck to head (`neck` -> `head`); the head's end follows.
    NeckToHead,
    /// Half the shoulder width: the sideways distance from the chest's centre line to each
    /// shoulder joint (`chest` -> `*_shoulder` -> `*_upper_arm`; both bones scale as a whole).
    Shoulder,
    /// Shoulder to elbow (`*_upper_arm` -> `*_lower_arm`).
    UpperArm,
    /// Elbow to wrist (`*_lower_arm` -> `*_hand`); the fingers follow the whole arm.
    LowerArm,
}

impl Segment {
    /// Number of segments.
    pub const COUNT: usize = 9;

    /// Every segment, in [`Segment::index`] order.
    pub const ALL: [Segment; Segment::COUNT] = [
        Segment::PelvisToHip,
        Segment::Thigh,
        Segment::Shin,
        Segment::AnkleHeight,
        Segment::PelvisToNeck,
        Segment::NeckToHead,
        Segment::Shoulder,
        Segment::UpperArm,
        Segment::LowerArm,
    ];

    /// Position in [`Segment::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The key of the calibration file (`*_m`: metres).
    pub fn key(self) -> &'static str {
        match self {
            Segment::PelvisToHip => "pelvis_to_hip_m",
            Segment::Thigh => "thigh_m",
            Segment::Shin => "shin_m",
            Segment::AnkleHeight => "ankle_height_m",
            Segment::PelvisToNeck => "pelvis_to_neck_m",
            Segment::NeckToHead => "neck_to_head_m",
            Segment::Shoulder => "shoulder_m",
            Segment::UpperArm => "upper_arm_m",
            Segment::LowerArm => "lower_arm_m",
        }
    }

    /// A plain-words name for summaries.
    pub fn label(self) -> &'static str {
        match self {
            Segment::PelvisToHip => "half hip width",
            Segment::Thigh => "thigh",
            Segment::Shin => "shin",
            Segment::AnkleHeight => "ankle height",
            Segment::PelvisToNeck => "pelvis to neck",
            Segment::NeckToHead => "neck to head",
            Segment::Shoulder => "half shoulders",
            Segment::UpperArm => "upper arm",
            Segment::LowerArm => "lower arm",
        }
    }

    /// Accepted length, metres (inclusive): generous bounds of adult and child bodies.
    pub fn range_m(self) -> (f32, f32) {
        match self {
            Segment::PelvisToHip => (0.03, 0.25),
            Segment::Thigh | Segment::Shin => (0.15, 0.80),
            Segment::AnkleHeight => (0.02, 0.20),
            Segment::PelvisToNeck => (0.20, 1.00),
            Segment::NeckToHead => (0.03, 0.40),
            Segment::Shoulder => (0.05, 0.40),
            Segment::UpperArm | Segment::LowerArm => (0.10, 0.60),
        }
    }

    /// The joints whose bone (offset in the parent) this segment measures, left and right.
    fn bones(self) -> &'static [&'static str] {
        match self {
            Segment::PelvisToHip => &["left_upper_leg", "right_upper_leg"],
            Segment::Thigh => &["left_lower_leg", "right_lower_leg"],
            Segment::Shin => &["left_foot", "right_foot"],
            Segment::AnkleHeight => &["left_toes", "right_toes"],
            Segment::PelvisToNeck => &["spine", "chest", "neck"],
            Segment::NeckToHead => &["head"],
            Segment::Shoulder => &[
                "left_shoulder",
                "left_upper_arm",
                "right_shoulder",
                "right_upper_arm",
            ],
            Segment::UpperArm => &["left_lower_arm", "right_lower_arm"],
            Segment::LowerArm => &["left_hand", "right_hand"],
        }
    }

    /// Sides the bones are listed for (the length is the bones' sum over the sides).
    fn sides(self) -> f32 {
        match self {
            Segment::PelvisToNeck | Segment::NeckToHead => 1.0,
            _ => 2.0,
        }
    }

    /// How a bone counts toward the segment's length: its vertical drop for the ankle height,
    /// its sideways extent for the half widths (hips, shoulders), its length otherwise.
    fn measure(self, bone: Vec3) -> f32 {
        match self {
            Segment::AnkleHeight => -bone.y,
            Segment::PelvisToHip | Segment::Shoulder => bone.x.abs(),
            _ => bone.length(),
        }
    }
}

/// The user's segment lengths, metres, in [`Segment::ALL`] order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyProportions {
    lengths_m: [f32; Segment::COUNT],
}

/// The segment each joint's bone belongs to (scaled with), for one skeleton.
#[derive(Debug, Clone)]
pub struct SegmentMap {
    /// Per joint: the segment whose length scales its bone, if any.
    pub segment_of: Vec<Option<Segment>>,
    /// Per joint: its bone follows the whole arm (the fingers).
    pub follows_arm: Vec<bool>,
}

impl SegmentMap {
    /// Which segment owns each bone of `skeleton` (matched by name; a skeleton without the
    /// character's joint names owns none, and is never rescaled).
    pub fn of(skeleton: &Skeleton) -> Self {
        let names = skeleton.names();
        let mut segment_of = vec![None; names.len()];
        for segment in Segment::ALL {
            for bone in segment.bones() {
                if let Some(j) = skeleton.index_of(bone) {
                    segment_of[j] = Some(segment);
                }
            }
        }
        for (j, name) in names.iter().enumerate() {
            if name == "head_end" {
                segment_of[j] = Some(Segment::NeckToHead);
            } else if name.ends_with("_toes_end") {
                segment_of[j] = Some(Segment::AnkleHeight);
            }
        }
        let follows_arm = (0..names.len())
            .map(|j| segment_of[j].is_none() && under_a_hand(skeleton, j))
            .collect();
        Self {
            segment_of,
            follows_arm,
        }
    }
}

/// Whether joint `j` descends from a hand (a finger joint).
fn under_a_hand(skeleton: &Skeleton, j: usize) -> bool {
    let mut at = skeleton.parents()[j];
    while let Some(p) = at {
        if skeleton.names()[p].ends_with("_hand") {
            return true;
        }
        at = skeleton.parents()[p];
    }
    false
}

impl BodyProportions {
    /// Lengths given in [`Segment::ALL`] order (metres; checked by [`BodyProportions::check`]
    /// where they come from outside).
    pub fn from_lengths(lengths_m: [f32; Segment::COUNT]) -> Self {
        Self { lengths_m }
    }

    /// The lengths, metres, in [`Segment::ALL`] order.
    pub fn lengths_m(&self) -> &[f32; Segment::COUNT] {
        &self.lengths_m
    }

    /// One segment's length, metres.
    pub fn get(&self, segment: Segment) -> f32 {
        self.lengths_m[segment.index()]
    }

    /// Sets one segment's length, metres.
    pub fn set(&mut self, segment: Segment, length_m: f32) {
        self.lengths_m[segment.index()] = length_m;
    }

    /// The proportions of `skeleton` as it is (left and right averaged); a segment whose
    /// bones it lacks reads 0.
    pub fn of_skeleton(skeleton: &Skeleton) -> Self {
        let offsets = skeleton.offsets_in_parent();
        let lengths_m = Segment::ALL.map(|segment| {
            let total: f32 = segment
                .bones()
                .iter()
                .filter_map(|b| skeleton.index_of(b))
                .map(|j| segment.measure(offsets[j]))
                .sum();
            total / segment.sides()
        });
        Self { lengths_m }
    }

    /// Every length scaled by `factor` (a uniform scaling of the body).
    pub fn scaled(&self, factor: f32) -> Self {
        Self {
            lengths_m: self.lengths_m.map(|l| l * factor),
        }
    }

    /// The first length outside its [`Segment::range_m`] (or not finite), if any.
    pub fn check(&self) -> Result<(), String> {
        for segment in Segment::ALL {
            let length = self.get(segment);
            let (min, max) = segment.range_m();
            if !(length.is_finite() && (min..=max).contains(&length)) {
                return Err(format!(
                    "{} is {length} m, outside {min} .. {max} m",
                    segment.key()
                ));
            }
        }
        Ok(())
    }

    /// Each segment's length over `base`'s (1 where the base lacks the segment).
    pub fn factors(&self, base: &Skeleton) -> [f32; Segment::COUNT] {
        let base_lengths = Self::of_skeleton(base);
        Segment::ALL.map(|s| {
            let b = base_lengths.get(s);
            if b.abs() > 1e-6 { self.get(s) / b } else { 1.0 }
        })
    }

    /// `base` with these lengths along its own bone directions, standing on its floor.
    pub fn apply(&self, base: &Skeleton) -> Skeleton {
        let factors = self.factors(base);
        let map = SegmentMap::of(base);
        let base_lengths = Self::of_skeleton(base);
        let arm_base = base_lengths.get(Segment::UpperArm) + base_lengths.get(Segment::LowerArm);
        let arm_factor = if arm_base > 1e-6 {
            (self.get(Segment::UpperArm) + self.get(Segment::LowerArm)) / arm_base
        } else {
            1.0
        };
        let offsets: Vec<Vec3> = base
            .offsets_in_parent()
            .iter()
            .enumerate()
            .map(|(j, o)| match map.segment_of[j] {
                Some(s) => *o * factors[s.index()],
                None if map.follows_arm[j] => *o * arm_factor,
                None => *o,
            })
            .collect();
        standing_on_floor_of(base, offsets)
    }

    /// The standing height of `base` with these proportions: its highest rest joint (the
    /// head's end) above the floor its feet stand on.
    pub fn height_m(&self, base: &Skeleton) -> f32 {
        let skeleton = self.apply(base);
        let rest = skeleton.rest_positions_world();
        let top = rest.iter().map(|p| p.y).fold(f32::MIN, f32::max);
        top - lowest_foot_y(&skeleton, skeleton.offsets_in_parent())
    }
}

/// `base` with `offsets` (its joints), the root raised or lowered so that the lowest foot
/// joint stands where `base`'s does (`base` unchanged if the offsets are unusable).
pub(crate) fn standing_on_floor_of(base: &Skeleton, mut offsets: Vec<Vec3>) -> Skeleton {
    let lift = lowest_foot_y(base, base.offsets_in_parent()) - lowest_foot_y(base, &offsets);
    if let Some(root) = offsets.first_mut() {
        root.y += lift;
    }
    base.with_offsets(offsets).unwrap_or_else(|_| base.clone())
}

/// Height of the lowest foot joint (`*_toes`, on the sole) at rest with `offsets`; 0 when the
/// skeleton has no toes.
fn lowest_foot_y(skeleton: &Skeleton, offsets: &[Vec3]) -> f32 {
    let mut world: Vec<Vec3> = Vec::with_capacity(offsets.len());
    for (j, offset) in offsets.iter().enumerate() {
        let parent = skeleton.parents()[j].map_or(Vec3::ZERO, |p| world[p]);
        world.push(parent + *offset);
    }
    let toes: Vec<f32> = ["left_toes", "right_toes"]
        .iter()
        .filter_map(|n| skeleton.index_of(n))
        .map(|j| world[j].y)
        .collect();
    toes.into_iter().reduce(f32::min).unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::character;

    #[test]
    fn the_character_measures_its_own_table() {
        let p = BodyProportions::of_skeleton(&character::skeleton());
        assert!((p.get(Segment::Thigh) - 0.42).abs() < 1e-6);
        assert!((p.get(Segment::Shin) - 0.40).abs() < 1e-6);
        assert!((p.get(Segment::AnkleHeight) - 0.07).abs() < 1e-6);
        assert!((p.get(Segment::PelvisToNeck) - 0.51).abs() < 1e-6);
        assert!((p.get(Segment::UpperArm) - 0.28).abs() < 1e-6);
        assert!(p.check().is_ok());
    }

    #[test]
    fn applying_its_own_lengths_gives_the_base_back() {
        let base = character::skeleton();
        let same = BodyProportions::of_skeleton(&base).apply(&base);
        for (a, b) in same
            .offsets_in_parent()
            .iter()
            .zip(base.offsets_in_parent())
        {
            assert!((*a - *b).length() < 1e-6);
        }
        assert!((BodyProportions::of_skeleton(&base).height_m(&base) - 1.74).abs() < 0.01);
    }

    #[test]
    fn longer_legs_raise_the_pelvis_and_keep_the_soles_on_the_floor() {
        let base = character::skeleton();
        let mut p = BodyProportions::of_skeleton(&base);
        p.set(Segment::Thigh, 0.50);
        p.set(Segment::LowerArm, 0.20);
        let s = p.apply(&base);
        let measured = BodyProportions::of_skeleton(&s);
        assert!((measured.get(Segment::Thigh) - 0.50).abs() < 1e-6);
        assert!((measured.get(Segment::LowerArm) - 0.20).abs() < 1e-6);
        assert!((s.offsets_in_parent()[0].y - 1.03).abs() < 1e-5);
        let toes = s.index_of("left_toes").unwrap();
        assert!(s.rest_positions_world()[toes].y.abs() < 1e-5);
        // The fingers follow the shorter arm (0.48 of 0.53).
        let tip = s.index_of("left_index_1").unwrap();
        let base_tip = base.offsets_in_parent()[tip];
        assert!((s.offsets_in_parent()[tip] - base_tip * (0.48 / 0.53)).length() < 1e-6);
    }
}
