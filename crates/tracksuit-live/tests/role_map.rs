//! Serials to roles: role names need no map, a map file is read strictly (hostile files refused
//! with a clear error), and auto-assign finds the six roles of a T-pose, whatever order the
//! trackers come in and whichever way the user faces.

use glam::{Quat, Vec3};
use tracksuit_live::{RoleMap, auto_assign};
use tracksuit_trackers::{TrackerPose, TrackerRole};

#[test]
fn role_names_map_themselves_and_a_file_maps_the_rest() {
    let map = RoleMap::from_json_str(
        r#"{"format": "tracksuit-tracker-map", "version": 1,
            "trackers": {"LHR-1A2B3C4D": "left_wrist", "HMD": "head"}}"#,
    )
    .unwrap();
    assert_eq!(map.role_of("LHR-1A2B3C4D"), Some(TrackerRole::LeftWrist));
    assert_eq!(map.role_of("HMD"), Some(TrackerRole::Head));
    assert_eq!(map.role_of("Pelvis"), Some(TrackerRole::Pelvis));
    assert_eq!(map.role_of("right_ankle"), Some(TrackerRole::RightAnkle));
    assert_eq!(map.role_of("LHR-FFFFFFFF"), None);
    let again = RoleMap::from_json_str(&map.to_json_string()).unwrap();
    assert_eq!(again, map);
}

#[test]
fn a_hostile_map_file_is_refused_with_a_reason() {
    let cases = [
        ("{", "EOF"),
        (
            r#"{"format": "other", "version": 1, "trackers": {}}"#,
            "not a tracksuit-tracker-map",
        ),
        (
            r#"{"format": "tracksuit-tracker-map", "version": 9, "trackers": {}}"#,
            "version 9",
        ),
        (
            r#"{"format": "tracksuit-tracker-map", "version": 1, "trackers": {"a": "tail"}}"#,
            "unknown role \"tail\"",
        ),
        (
            r#"{"format": "tracksuit-tracker-map", "version": 1, "trackers": {"a\u001b[2J": "tail"}}"#,
            "\\x1b",
        ),
        (
            r#"{"format": "tracksuit-tracker-map", "version": 1, "trackers": {"": "head"}}"#,
            "empty",
        ),
    ];
    for (text, says) in cases {
        let error = RoleMap::from_json_str(text).unwrap_err();
        assert!(error.contains(says), "{text}: {error}");
        assert!(!error.contains('\u{1b}'), "{error}");
    }
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.json");
    std::fs::write(&big, vec![b' '; 100_000]).unwrap();
    let error = RoleMap::load(&big).unwrap_err().to_string();
    assert!(error.contains("larger than"), "{error}");
}

/// Six trackers of a T-pose facing `facing` (a yaw, radians), named by `names`.
fn tpose(facing: f32, names: [&str; 6]) -> Vec<(String, TrackerPose)> {
    let turn = Quat::from_rotation_y(facing);
    // Ours: facing +Z, left toward +X.
    let places = [
        Vec3::new(0.0, 1.65, 0.05),  // head
        Vec3::new(0.0, 0.95, -0.05), // pelvis
        Vec3::new(0.8, 1.40, 0.0),   // left wrist
        Vec3::new(-0.8, 1.40, 0.0),  // right wrist
        Vec3::new(0.1, 0.08, 0.0),   // left ankle
        Vec3::new(-0.1, 0.08, 0.0),  // right ankle
    ];
    places
        .iter()
        .zip(names)
        .map(|(p, n)| (n.to_owned(), TrackerPose::new(turn * *p, turn)))
        .collect()
}

#[test]
fn auto_assign_finds_the_roles_of_a_tpose_facing_any_way() {
    let names = ["hmd", "waist", "lw", "rw", "lf", "rf"];
    for facing in [0.0f32, 1.0, 2.5, -2.0] {
        let mut seen = tpose(facing, names);
        seen.rotate_left(2);
        let map = auto_assign(&seen, None).unwrap();
        for (name, role) in names.iter().zip(TrackerRole::ALL) {
            assert_eq!(map.role_of(name), Some(role), "facing {facing}: {name}");
        }
    }
}

#[test]
fn auto_assign_refuses_what_is_not_a_tpose_of_six() {
    let names = ["a", "b", "c", "d", "e", "f"];
    let mut five = tpose(0.0, names);
    five.pop();
    assert!(auto_assign(&five, None).unwrap_err().contains("exactly 6"));
    let mut arms_down = tpose(0.0, names);
    arms_down[2].1.pos_world = Vec3::new(0.2, 0.9, 0.0);
    arms_down[3].1.pos_world = Vec3::new(-0.2, 0.9, 0.0);
    assert!(
        auto_assign(&arms_down, None)
            .unwrap_err()
            .contains("T-pose")
    );
}
