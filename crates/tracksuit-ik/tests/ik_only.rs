//! The IK-only solver on the character: targets taken from a known pose are met, the elbows
//! and knees land near the known pose's (the pole derivation works), bad input stays finite.

use glam::{EulerRot, Quat, Vec3};
use tracksuit_ik::{IkOnly, JointTarget, LimbChain, LimbTargets};
use tracksuit_math::{JointTransform, Pose, Skeleton, character, forward_kinematics};

const TARGET_JOINTS: [&str; 6] = tracksuit_math::character::TRACKED_JOINTS;

fn index(s: &Skeleton, name: &str) -> usize {
    s.index_of(name).unwrap()
}

/// A pose with bent knees and elbows, a bent and twisted trunk, turned and moved.
fn known_pose(s: &Skeleton) -> Pose {
    let mut pose = Pose::rest(s.len(), Vec3::new(0.7, 0.86, -1.3));
    let mut set = |name: &str, q: Quat| pose.rot_local[index(s, name)] = q;
    set("pelvis", Quat::from_euler(EulerRot::YXZ, 0.7, 0.12, -0.05));
    set("spine", Quat::from_euler(EulerRot::YXZ, 0.05, 0.10, 0.02));
    set("chest", Quat::from_euler(EulerRot::YXZ, 0.10, 0.06, -0.03));
    set("neck", Quat::from_euler(EulerRot::YXZ, 0.05, 0.05, 0.0));
    set("head", Quat::from_euler(EulerRot::YXZ, 0.2, 0.1, 0.05));
    // Arms lowered, forward, elbows bent (left about -Y, right about +Y), wrists flexed.
    set(
        "left_upper_arm",
        Quat::from_euler(EulerRot::YZX, -0.5, -0.9, 0.3),
    );
    set("left_lower_arm", Quat::from_rotation_y(-1.1));
    set("left_hand", Quat::from_rotation_z(-0.3));
    set(
        "right_upper_arm",
        Quat::from_euler(EulerRot::YZX, 0.3, 1.1, -0.2),
    );
    set("right_lower_arm", Quat::from_rotation_y(0.7));
    set("right_hand", Quat::from_rotation_z(0.4));
    // Hips flexed (thigh forward = about -X), knees bent about +X, feet flexed and toed out.
    set(
        "left_upper_leg",
        Quat::from_euler(EulerRot::YXZ, 0.15, -0.6, 0.1),
    );
    set("left_lower_leg", Quat::from_rotation_x(0.9));
    set(
        "left_foot",
        Quat::from_euler(EulerRot::YXZ, 0.05, -0.2, 0.0),
    );
    set(
        "right_upper_leg",
        Quat::from_euler(EulerRot::YXZ, -0.1, -0.2, -0.05),
    );
    set("right_lower_leg", Quat::from_rotation_x(0.4));
    set(
        "right_foot",
        Quat::from_euler(EulerRot::YXZ, -0.05, 0.3, 0.0),
    );
    pose
}

fn targets_from(s: &Skeleton, fk: &[JointTransform]) -> LimbTargets {
    let t = |name: &str| {
        let j = fk[index(s, name)];
        JointTarget::new(j.pos_world, j.rot_world)
    };
    LimbTargets {
        head: t("head"),
        pelvis: t("pelvis"),
        left_wrist: t("left_hand"),
        right_wrist: t("right_hand"),
        left_ankle: t("left_foot"),
        right_ankle: t("right_foot"),
    }
}

/// A neutral pose: arms down a little, knees and elbows slightly bent.
fn slightly_bent(s: &Skeleton) -> Pose {
    let mut pose = Pose::rest(s.len(), Vec3::new(0.0, 0.93, 0.0));
    pose.rot_local[index(s, "left_upper_arm")] = Quat::from_rotation_z(-1.2);
    pose.rot_local[index(s, "right_upper_arm")] = Quat::from_rotation_z(1.2);
    pose.rot_local[index(s, "left_lower_arm")] = Quat::from_rotation_y(-0.2);
    pose.rot_local[index(s, "right_lower_arm")] = Quat::from_rotation_y(0.2);
    for side in ["left", "right"] {
        pose.rot_local[index(s, &format!("{side}_upper_leg"))] = Quat::from_rotation_x(-0.1);
        pose.rot_local[index(s, &format!("{side}_lower_leg"))] = Quat::from_rotation_x(0.2);
    }
    pose
}

#[test]
fn reaches_known_pose_targets_from_rest_and_from_bent_neutral() {
    let s = character::skeleton();
    let known = known_pose(&s);
    let fk_known = forward_kinematics(&s, &known);
    let targets = targets_from(&s, &fk_known);
    for neutral in [
        Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0)),
        slightly_bent(&s),
    ] {
        let solver = IkOnly::new(s.clone(), neutral).unwrap();
        let pose = solver.solve(&targets);
        assert!(pose.is_finite());
        let fk = forward_kinematics(&s, &pose);
        for name in TARGET_JOINTS {
            let j = index(&s, name);
            let err_mm = (fk[j].pos_world - fk_known[j].pos_world).length() * 1000.0;
            let err_deg = fk[j]
                .rot_world
                .angle_between(fk_known[j].rot_world)
                .to_degrees();
            println!("{name}: {err_mm:.4} mm, {err_deg:.4} deg");
            assert!(err_mm < 1.0, "{name} misses by {err_mm} mm");
            assert!(err_deg < 0.1, "{name} turned wrong by {err_deg} deg");
        }
        for name in [
            "left_lower_arm",
            "right_lower_arm",
            "left_lower_leg",
            "right_lower_leg",
            "left_upper_arm",
            "right_upper_arm",
        ] {
            let j = index(&s, name);
            let err_cm = (fk[j].pos_world - fk_known[j].pos_world).length() * 100.0;
            println!("{name}: {err_cm:.2} cm from the known pose");
            assert!(err_cm < 4.0, "{name} is {err_cm} cm off");
        }
    }
}

#[test]
fn unreachable_wrist_points_the_arm_at_it() {
    let s = character::skeleton();
    let fk_known = forward_kinematics(&s, &known_pose(&s));
    let mut targets = targets_from(&s, &fk_known);
    let shoulder = fk_known[index(&s, "left_upper_arm")].pos_world;
    targets.left_wrist.pos_world = shoulder + Vec3::new(2.0, 0.3, 0.5);
    let solver = IkOnly::new(s.clone(), Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0))).unwrap();
    let pose = solver.solve(&targets);
    assert!(pose.is_finite());
    let fk = forward_kinematics(&s, &pose);
    let arm = LimbChain::left_arm(&s).unwrap();
    let (root, mid, end) = (
        fk[arm.root].pos_world,
        fk[arm.mid].pos_world,
        fk[arm.end].pos_world,
    );
    let to_target = (targets.left_wrist.pos_world - root).normalize();
    assert!(
        (end - root).normalize().angle_between(to_target) < 1e-3,
        "arm points at the target"
    );
    assert!(
        (mid - root).normalize().angle_between(to_target) < 1e-3,
        "arm is straight"
    );
    // The clavicle helped, but no more than its limit.
    let clavicle = index(&s, "left_shoulder");
    let swing = pose.rot_local[clavicle].angle_between(Quat::IDENTITY);
    assert!(
        swing > 0.01 && swing <= 20f32.to_radians() + 1e-4,
        "clavicle swing {swing}"
    );
    // The other limbs still reach.
    for name in ["right_hand", "left_foot", "right_foot", "head"] {
        let j = index(&s, name);
        assert!(
            (fk[j].pos_world - fk_known[j].pos_world).length() < 1e-3,
            "{name}"
        );
    }
}

#[test]
fn nan_and_degenerate_targets_give_finite_poses() {
    let s = character::skeleton();
    let neutral = slightly_bent(&s);
    let solver = IkOnly::new(s.clone(), neutral.clone()).unwrap();
    let nan = JointTarget::new(Vec3::NAN, Quat::NAN);
    let all_nan = LimbTargets {
        head: nan,
        pelvis: nan,
        left_wrist: nan,
        right_wrist: nan,
        left_ankle: nan,
        right_ankle: nan,
    };
    assert_eq!(solver.solve(&all_nan), neutral);

    let fk_known = forward_kinematics(&s, &known_pose(&s));
    let good = targets_from(&s, &fk_known);
    let pelvis = good.pelvis.pos_world;
    let zero_rot = JointTarget::new(pelvis, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0));
    let cases = [
        LimbTargets {
            left_wrist: nan,
            right_ankle: nan,
            ..good
        },
        LimbTargets { head: nan, ..good },
        LimbTargets {
            pelvis: nan,
            ..good
        },
        // Every target on the pelvis, rotations degenerate.
        LimbTargets {
            head: zero_rot,
            pelvis: zero_rot,
            left_wrist: zero_rot,
            right_wrist: zero_rot,
            left_ankle: zero_rot,
            right_ankle: zero_rot,
        },
        // Far away and huge.
        LimbTargets {
            left_ankle: JointTarget::new(Vec3::splat(1e20), Quat::IDENTITY),
            head: JointTarget::new(Vec3::new(0.0, -1e6, 0.0), Quat::IDENTITY),
            ..good
        },
        LimbTargets {
            right_wrist: JointTarget::new(Vec3::INFINITY, Quat::from_xyzw(1e30, 0.0, 0.0, 1.0)),
            ..good
        },
    ];
    for (i, targets) in cases.iter().enumerate() {
        let pose = solver.solve(targets);
        assert!(pose.is_finite(), "case {i}");
        assert_eq!(pose.rot_local.len(), s.len());
    }
    // A NaN wrist leaves that arm at the neutral pose while the rest still solves.
    let pose = solver.solve(&cases[0]);
    let lower_arm = index(&s, "left_lower_arm");
    assert_eq!(pose.rot_local[lower_arm], neutral.rot_local[lower_arm]);
    let fk = forward_kinematics(&s, &pose);
    let right_hand = index(&s, "right_hand");
    assert!((fk[right_hand].pos_world - fk_known[right_hand].pos_world).length() < 1e-3);
}

#[test]
fn bad_neutral_and_skeleton_are_errors() {
    let s = character::skeleton();
    let mut bad = Pose::rest(s.len(), Vec3::ZERO);
    bad.rot_local[3] = Quat::NAN;
    assert_eq!(
        IkOnly::new(s.clone(), bad).unwrap_err(),
        tracksuit_ik::IkError::NonFiniteNeutral
    );
    let tiny = Skeleton::new(vec!["pelvis".into()], vec![None], vec![Vec3::ZERO]).unwrap();
    assert!(matches!(
        IkOnly::new(tiny, Pose::rest(1, Vec3::ZERO)),
        Err(tracksuit_ik::IkError::MissingJoint(_))
    ));
    // A short neutral pose is padded with rest rotations.
    let solver = IkOnly::new(s.clone(), Pose::rest(4, Vec3::ZERO)).unwrap();
    assert_eq!(solver.neutral_pose().rot_local.len(), s.len());
}
