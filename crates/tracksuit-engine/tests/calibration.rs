//! Calibration recovers random tracker offsets and the body scale from a T-pose capture.

use glam::{Quat, Vec3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{
    BodyProportions, BodyShape, Calibration, CalibrationError, CalibrationOptions, Segment,
};
use tracksuit_math::rotation::geodesic_angle;
use tracksuit_math::{Pose, Skeleton, character, forward_kinematics};
use tracksuit_trackers::{TrackerFrame, TrackerNoise, TrackerOffset, TrackerPose, TrackerRole};

fn scaled(scale: f32) -> Skeleton {
    let base = character::skeleton();
    base.with_offsets(
        base.offsets_in_parent()
            .iter()
            .map(|o| *o * scale)
            .collect(),
    )
    .unwrap()
}

/// Frames of `skeleton` standing in the T-pose at `at`, turned by `yaw`, seen by trackers with `offsets` and noise.
fn capture(
    skeleton: &Skeleton,
    at: Vec3,
    yaw: f32,
    offsets: &[TrackerOffset; 6],
    rng: &mut StdRng,
) -> Vec<TrackerFrame> {
    let mut pose = Pose::rest(
        skeleton.len(),
        at + Vec3::new(0.0, skeleton.offsets_in_parent()[0].y, 0.0),
    );
    pose.rot_local[0] = Quat::from_rotation_y(yaw);
    let world = forward_kinematics(skeleton, &pose);
    let noise = TrackerNoise::new(0.001, 0.2f32.to_radians());
    (0..60)
        .map(|k| {
            let mut f = TrackerFrame::empty(k as f64 / 90.0);
            for role in TrackerRole::ALL {
                let j = world[skeleton
                    .index_of(character::TRACKED_JOINTS[role.index()])
                    .unwrap()];
                let tracker =
                    offsets[role.index()].apply(TrackerPose::new(j.pos_world, j.rot_world));
                f.set_pose(role, Some(noise.apply(tracker, rng)));
            }
            f
        })
        .collect()
}

/// The uniform size a T-pose calibration found (every segment is the base's at one scale).
fn scale_of(found: &Calibration) -> f32 {
    let base = character::skeleton();
    found.proportions(&base).get(Segment::Thigh)
        / BodyProportions::of_skeleton(&base).get(Segment::Thigh)
}

fn worst_errors(found: &Calibration, truth: &[TrackerOffset; 6]) -> (f32, f32) {
    let mut pos = 0.0f32;
    let mut rot = 0.0f32;
    for (found, truth) in found.offsets.iter().zip(truth) {
        pos = pos.max((found.pos_local - truth.pos_local).length());
        rot = rot.max(geodesic_angle(found.rot_local, truth.rot_local));
    }
    (pos, rot.to_degrees())
}

/// Random offsets of 3 cm and 10 degrees per axis on five trackers; the headset's place on the
/// head is known, as it is for a real headset.
#[test]
fn recovers_random_offsets_within_1cm_and_3deg_with_a_known_headset() {
    let mut rng = StdRng::seed_from_u64(5);
    for trial in 0..20 {
        let scale = 0.9 + 0.01 * trial as f32;
        let skeleton = scaled(scale);
        let mut truth: [TrackerOffset; 6] =
            std::array::from_fn(|_| TrackerOffset::random(0.03, 10f32.to_radians(), &mut rng));
        let headset = TrackerOffset::new(Vec3::new(0.0, 0.08, 0.11), Quat::from_rotation_x(-0.1));
        truth[TrackerRole::Head.index()] = headset;
        let frames = capture(
            &skeleton,
            Vec3::new(1.5, 0.0, -2.0),
            0.3 * trial as f32,
            &truth,
            &mut rng,
        );
        let options = CalibrationOptions {
            trunk: None,
            height_m: None,
            head_offset: Some(headset),
        };
        let found = Calibration::from_tpose(&frames, &character::skeleton(), &options).unwrap();
        let (pos, rot) = worst_errors(&found, &truth);
        assert!(
            pos < 0.01 && rot < 3.0,
            "trial {trial}: offsets off by {:.1} mm, {rot:.2} deg",
            pos * 1e3
        );
        assert!(
            (scale_of(&found) - scale).abs() < 0.005,
            "trial {trial}: scale {} vs {scale}",
            scale_of(&found)
        );
    }
}

/// Without an anchor, the common shift is split over the trackers: with offsets of 1 cm and
/// 3 degrees per axis the errors stay around that size (printed), and the scale within 2 %.
#[test]
fn without_an_anchor_errors_stay_at_the_offsets_size() {
    let mut rng = StdRng::seed_from_u64(9);
    let (mut worst_pos, mut worst_scale) = (0.0f32, 0.0f32);
    for trial in 0..20 {
        let scale = 0.9 + 0.01 * trial as f32;
        let truth: [TrackerOffset; 6] =
            std::array::from_fn(|_| TrackerOffset::random(0.01, 3f32.to_radians(), &mut rng));
        let frames = capture(
            &scaled(scale),
            Vec3::new(-0.5, 0.0, 0.7),
            -0.2 * trial as f32,
            &truth,
            &mut rng,
        );
        let found = Calibration::from_tpose(
            &frames,
            &character::skeleton(),
            &CalibrationOptions::default(),
        )
        .unwrap();
        let (pos, rot) = worst_errors(&found, &truth);
        assert!(rot < 3.0);
        worst_pos = worst_pos.max(pos);
        worst_scale = worst_scale.max((scale_of(&found) / scale - 1.0).abs());
    }
    eprintln!(
        "no anchor: worst offset error {:.1} mm, worst scale error {:.2} %",
        worst_pos * 1e3,
        worst_scale * 100.0
    );
    assert!(
        worst_pos < 0.025 && worst_scale < 0.02,
        "offsets {worst_pos} m, scale {worst_scale}"
    );
}

#[test]
fn joint_from_tracker_undoes_the_offset() {
    let offset = TrackerOffset::new(Vec3::new(0.02, -0.05, 0.1), Quat::from_rotation_z(0.4));
    let mut c = Calibration::default();
    c.offsets[TrackerRole::Head.index()] = offset;
    let joint = TrackerPose::new(Vec3::new(0.3, 1.6, -0.2), Quat::from_rotation_y(1.1));
    let back = c.joint_from_tracker(TrackerRole::Head, &offset.apply(joint));
    assert!((back.pos_world - joint.pos_world).length() < 1e-5);
    assert!(back.rot_world.dot(joint.rot_world).abs() > 1.0 - 1e-6);
}

#[test]
fn save_load_round_trip_and_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = StdRng::seed_from_u64(1);
    let base = character::skeleton();
    let mut proportions = BodyProportions::of_skeleton(&base).scaled(1.07);
    proportions.set(Segment::Shin, 0.47);
    let c = Calibration {
        trunk: None,
        body: BodyShape::Measured(proportions),
        offsets: std::array::from_fn(|_| TrackerOffset::random(0.02, 0.1, &mut rng)),
    };
    let path = dir.path().join("me.calibration.json");
    c.save(&path).unwrap();
    let back = Calibration::load(&path).unwrap();
    assert_eq!(back.body, c.body);
    let shin = back.skeleton(&base);
    assert!((BodyProportions::of_skeleton(&shin).get(Segment::Shin) - 0.47).abs() < 1e-6);
    let (pos, rot) = worst_errors(&back, &c.offsets);
    assert!(pos < 1e-6 && rot < 1e-3);
    std::fs::write(&path, "{\"version\": 1, \"scale\": 1.0}").unwrap();
    assert!(matches!(
        Calibration::load(&path),
        Err(CalibrationError::File { .. })
    ));
    std::fs::write(&path, "not json").unwrap();
    assert!(Calibration::load(&path).is_err());
    assert!(Calibration::load(&dir.path().join("missing.json")).is_err());
}

#[test]
fn rejects_captures_that_are_not_a_tpose() {
    let mut rng = StdRng::seed_from_u64(2);
    let skeleton = character::skeleton();
    let mut frames = capture(
        &skeleton,
        Vec3::ZERO,
        0.0,
        &[TrackerOffset::IDENTITY; 6],
        &mut rng,
    );
    for f in &mut frames {
        f.set_pose(
            TrackerRole::LeftWrist,
            f.pose(TrackerRole::RightWrist).copied(),
        );
    }
    assert!(matches!(
        Calibration::from_tpose(&frames, &skeleton, &CalibrationOptions::default()),
        Err(CalibrationError::NotATPose(_))
    ));
    for f in &mut frames {
        f.set_pose(TrackerRole::Head, None);
    }
    assert!(matches!(
        Calibration::from_tpose(&frames, &skeleton, &CalibrationOptions::default()),
        Err(CalibrationError::MissingTracker("head"))
    ));
}
