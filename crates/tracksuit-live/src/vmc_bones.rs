//! The character's joints as Unity's `HumanBodyBones`, the names VMC receivers (VSeeFace,
//! Warudo, VMC4B, EVMC4U) animate a humanoid by. Every joint the engine rotates has one (the end
//! joints carry only a length and are not sent); each bone's parent in Unity's humanoid is
//! its parent here, so a local rotation means the same on both sides (docs/vmc.md).

/// `(our joint, HumanBodyBones name)`, parents before children.
pub const VMC_BONES: [(&str, &str); 51] = [
    ("pelvis", "Hips"),
    ("spine", "Spine"),
    ("chest", "Chest"),
    ("neck", "Neck"),
    ("head", "Head"),
    ("left_shoulder", "LeftShoulder"),
    ("left_upper_arm", "LeftUpperArm"),
    ("left_lower_arm", "LeftLowerArm"),
    ("left_hand", "LeftHand"),
    ("left_thumb_1", "LeftThumbProximal"),
    ("left_thumb_2", "LeftThumbIntermediate"),
    ("left_thumb_3", "LeftThumbDistal"),
    ("left_index_1", "LeftIndexProximal"),
    ("left_index_2", "LeftIndexIntermediate"),
    ("left_index_3", "LeftIndexDistal"),
    ("left_middle_1", "LeftMiddleProximal"),
    ("left_middle_2", "LeftMiddleIntermediate"),
    ("left_middle_3", "LeftMiddleDistal"),
    ("left_ring_1", "LeftRingProximal"),
    ("left_ring_2", "LeftRingIntermediate"),
    ("left_ring_3", "LeftRingDistal"),
    ("left_pinky_1", "LeftLittleProximal"),
    ("left_pinky_2", "LeftLittleIntermediate"),
    ("left_pinky_3", "LeftLittleDistal"),
    ("right_shoulder", "RightShoulder"),
    ("right_upper_arm", "RightUpperArm"),
    ("right_lower_arm", "RightLowerArm"),
    ("right_hand", "RightHand"),
    ("right_thumb_1", "RightThumbProximal"),
    ("right_thumb_2", "RightThumbIntermediate"),
    ("right_thumb_3", "RightThumbDistal"),
    ("right_index_1", "RightIndexProximal"),
    ("right_index_2", "RightIndexIntermediate"),
    ("right_index_3", "RightIndexDistal"),
    ("right_middle_1", "RightMiddleProximal"),
    ("right_middle_2", "RightMiddleIntermediate"),
    ("right_middle_3", "RightMiddleDistal"),
    ("right_ring_1", "RightRingProximal"),
    ("right_ring_2", "RightRingIntermediate"),
    ("right_ring_3", "RightRingDistal"),
    ("right_pinky_1", "RightLittleProximal"),
    ("right_pinky_2", "RightLittleIntermediate"),
    ("right_pinky_3", "RightLittleDistal"),
    ("left_upper_leg", "LeftUpperLeg"),
    ("left_lower_leg", "LeftLowerLeg"),
    ("left_foot", "LeftFoot"),
    ("left_toes", "LeftToes"),
    ("right_upper_leg", "RightUpperLeg"),
    ("right_lower_leg", "RightLowerLeg"),
    ("right_foot", "RightFoot"),
    ("right_toes", "RightToes"),
];

/// The HumanBodyBones name of one of our joints, if it has one.
pub fn vmc_bone_name(joint: &str) -> Option<&'static str> {
    VMC_BONES.iter().find(|(j, _)| *j == joint).map(|(_, b)| *b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    /// The parent of a bone in Unity's humanoid (written from Unity's `HumanBodyBones`
    /// hierarchy, not from our skeleton).
    fn unity_parent(bone: &str) -> Option<String> {
        let trunk = match bone {
            "Hips" => return None,
            "Spine" | "LeftUpperLeg" | "RightUpperLeg" => Some("Hips"),
            "Chest" => Some("Spine"),
            "Neck" | "LeftShoulder" | "RightShoulder" => Some("Chest"),
            "Head" => Some("Neck"),
            _ => None,
        };
        if let Some(parent) = trunk {
            return Some(parent.to_owned());
        }
        let side = if bone.starts_with("Left") {
            "Left"
        } else {
            "Right"
        };
        let part = &bone[side.len()..];
        let limb = [
            ("UpperArm", "Shoulder"),
            ("LowerArm", "UpperArm"),
            ("Hand", "LowerArm"),
            ("LowerLeg", "UpperLeg"),
            ("Foot", "LowerLeg"),
            ("Toes", "Foot"),
        ];
        if let Some((_, up)) = limb.iter().find(|(p, _)| *p == part) {
            return Some(format!("{side}{up}"));
        }
        let finger = ["Thumb", "Index", "Middle", "Ring", "Little"]
            .into_iter()
            .find(|f| part.starts_with(f))?;
        match &part[finger.len()..] {
            "Proximal" => Some(format!("{side}Hand")),
            "Intermediate" => Some(format!("{side}{finger}Proximal")),
            "Distal" => Some(format!("{side}{finger}Intermediate")),
            _ => None,
        }
    }

    /// Every joint that rotates has a bone, and each bone's parent is the bone of the joint's
    /// parent.
    #[test]
    fn the_table_covers_every_rotating_joint_and_keeps_the_hierarchy() {
        let skeleton = character::skeleton();
        let rotating = (0..skeleton.len())
            .filter(|&j| skeleton.children(j).next().is_some())
            .count();
        assert_eq!(rotating, VMC_BONES.len());
        for (joint, bone) in VMC_BONES {
            let index = skeleton.index_of(joint).unwrap();
            let parent_bone = skeleton.parents()[index]
                .map(|p| vmc_bone_name(&skeleton.names()[p]).unwrap().to_owned());
            assert_eq!(parent_bone, unity_parent(bone), "{joint} -> {bone}");
        }
    }
}
