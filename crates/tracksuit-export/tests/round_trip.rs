//! Animation -> glTF (.glb and .gltf) and BVH -> read back recovers every joint's local
//! rotation, the root translation and the forward-kinematics world transforms within 1e-4
//! (issue 5). glTF is read with the `gltf` crate, an implementation independent of our writer.

mod common;

use tracksuit_export::{
    Animation, OutputFormat, bvh_string, glb_bytes, gltf_json_embedded, mannequin,
    read_animation_file, read_glb_animation, write_animation,
};
use tracksuit_math::forward_kinematics;

/// Largest accepted difference: metres for positions, radians for rotations.
const TOLERANCE: f32 = 1e-4;

/// Worst (position, rotation) difference between two animations, after checking that their
/// skeletons, lengths and rates agree.
fn worst_difference(a: &Animation, b: &Animation) -> (f32, f32) {
    assert_eq!(a.skeleton().names(), b.skeleton().names(), "joint names");
    assert_eq!(a.skeleton().parents(), b.skeleton().parents(), "hierarchy");
    for (oa, ob) in a
        .skeleton()
        .offsets_in_parent()
        .iter()
        .zip(b.skeleton().offsets_in_parent())
    {
        assert!((*oa - *ob).length() < TOLERANCE, "offsets {oa:?} vs {ob:?}");
    }
    assert_eq!(a.len(), b.len(), "frame count");
    assert!(
        (a.fps() - b.fps()).abs() < 1e-3,
        "fps {} vs {}",
        a.fps(),
        b.fps()
    );
    let (mut pos, mut rot) = (0.0f32, 0.0f32);
    for k in 0..a.len() {
        let (pa, pb) = (a.pose(k).unwrap(), b.pose(k).unwrap());
        pos = pos.max((pa.root_pos_world - pb.root_pos_world).length());
        for (qa, qb) in pa.rot_local.iter().zip(&pb.rot_local) {
            rot = rot.max(angle_between(*qa, *qb));
        }
        let (fa, fb) = (
            forward_kinematics(a.skeleton(), &pa),
            forward_kinematics(b.skeleton(), &pb),
        );
        for (ta, tb) in fa.iter().zip(&fb) {
            pos = pos.max((ta.pos_world - tb.pos_world).length());
            rot = rot.max(angle_between(ta.rot_world, tb.rot_world));
        }
    }
    (pos, rot)
}

/// The angle between two rotations, accurate near zero (`acos` of the dot product is not in f32).
fn angle_between(a: glam::Quat, b: glam::Quat) -> f32 {
    let d = a.inverse() * b;
    2.0 * glam::Vec3::new(d.x, d.y, d.z).length().atan2(d.w.abs())
}

fn assert_close(label: &str, a: &Animation, b: &Animation) {
    let (pos, rot) = worst_difference(a, b);
    eprintln!(
        "{label}: worst position difference {:.2e} m, rotation {:.2e} rad",
        pos, rot
    );
    assert!(
        pos < TOLERANCE && rot < TOLERANCE,
        "{label}: {pos} m, {rot} rad"
    );
}

#[test]
fn glb_round_trip_recovers_the_animation() {
    let animation = common::synthetic_animation();
    let bytes = glb_bytes(&animation, &mannequin(animation.skeleton())).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let back = read_glb_animation(&bytes).unwrap();
    assert_close("glb", &animation, &back);
    assert_eq!(
        back.fps(),
        animation.fps(),
        "the stated rate is kept exactly"
    );
}

#[test]
fn embedded_gltf_round_trip_recovers_the_animation() {
    let animation = common::synthetic_animation();
    let text = gltf_json_embedded(&animation, &mannequin(animation.skeleton())).unwrap();
    assert!(text.contains("data:application/octet-stream;base64,"));
    let back = read_glb_animation(text.as_bytes()).unwrap();
    assert_close("gltf", &animation, &back);
}

#[test]
fn bvh_round_trip_recovers_the_animation() {
    let animation = common::synthetic_animation();
    let text = bvh_string(&animation).unwrap();
    assert!(
        text.contains("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
    );
    let bvh = tracksuit_bvh::parse_str(&text, "synthetic.bvh").unwrap();
    let back = tracksuit_export::animation_from_bvh(&bvh).unwrap();
    assert_close("bvh", &animation, &back);
}

#[test]
fn files_of_every_format_read_back() {
    let animation = common::synthetic_animation();
    let work = tempfile::tempdir().unwrap();
    for format in OutputFormat::ALL {
        let path = work.path().join(format!("walk.{}", format.extension()));
        write_animation(&path, &animation, format).unwrap();
        let back = read_animation_file(&path).unwrap();
        assert_close(format.extension(), &animation, &back);
    }
}

#[test]
fn a_different_rate_and_a_single_frame_survive() {
    let full = common::synthetic_animation();
    let skeleton = full.skeleton().clone();
    let poses: Vec<_> = (0..full.len()).map(|k| full.pose(k).unwrap()).collect();
    let at_90 = Animation::from_poses(skeleton.clone(), 90.0, &poses).unwrap();
    let back = read_glb_animation(&glb_bytes(&at_90, &mannequin(&skeleton)).unwrap()).unwrap();
    assert_close("90 fps", &at_90, &back);
    let one = Animation::from_poses(skeleton.clone(), 24.0, &poses[..1]).unwrap();
    let back = read_glb_animation(&glb_bytes(&one, &mannequin(&skeleton)).unwrap()).unwrap();
    assert_close("one frame", &one, &back);
}
