//! Writing: text round trips, atomic file writes, I/O errors naming the path.

use glam::Vec3;
use tracksuit_bvh::{
    Bvh, BvhError, BvhJoint, Channel, parse_str, read_file, to_string, write_file,
};

/// A three-joint skeleton with awkward values.
fn sample() -> Bvh {
    use Channel::*;
    let mut hand = BvhJoint::new(
        "mixamorig:Hand",
        Some(1),
        Vec3::new(0.0, 2.5, -1.0),
        vec![Yrotation, Xrotation, Zrotation],
    );
    hand.end_site = Some(Vec3::new(0.0, 1.0, 0.0));
    let joints = vec![
        BvhJoint::new(
            "Hips",
            None,
            Vec3::ZERO,
            vec![
                Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
            ],
        ),
        BvhJoint::new(
            "Arm",
            Some(0),
            Vec3::new(1.0, 0.0, 0.0),
            vec![Zposition, Zrotation, Xrotation],
        ),
        hand,
    ];
    let values = vec![
        1.5,
        93.25,
        -452.125,
        1.87007e-05,
        -0.0,
        179.99,
        12345.678,
        -89.9999,
        90.0,
        0.1,
        0.2,
        0.3, //
        -1e-12,
        1e-3,
        3.0,
        4.0,
        5.0,
        6.0,
        7.0,
        8.0,
        9.0,
        10.0,
        11.0,
        12.0,
    ];
    Bvh {
        joints,
        frame_time_secs: 1.0 / 30.0,
        frame_count: 2,
        values,
    }
}

#[test]
fn text_round_trip_is_exact() {
    let bvh = sample();
    let text = to_string(&bvh);
    let frame_lines = text
        .lines()
        .skip_while(|line| !line.starts_with("Frame Time"))
        .skip(1);
    assert!(
        frame_lines.clone().all(|line| !line.contains(['e', 'E'])),
        "{text}"
    );
    assert_eq!(frame_lines.count(), 2);
    let back = parse_str(&text, "round.bvh").unwrap();
    assert_eq!(back.joints, bvh.joints);
    assert_eq!(back.frame_count, 2);
    assert_eq!(back.frame_time_secs, bvh.frame_time_secs);
    for (a, b) in back.values.iter().zip(&bvh.values) {
        assert!(a == b || (b.abs() < 1e-9 && *a == 0.0), "{a} vs {b}");
    }
}

#[test]
fn writes_tab_indented_hierarchy() {
    let text = to_string(&sample());
    assert!(text.starts_with("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition"));
    assert!(text.contains("\t\tJOINT mixamorig:Hand\n"));
    assert!(text.contains("\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 1 0\n\t\t\t}\n"));
    assert!(text.contains("MOTION\nFrames: 2\nFrame Time: 0.033333335\n"));
}

#[test]
fn joints_out_of_depth_first_order_keep_their_values() {
    use Channel::*;
    let joints = vec![
        BvhJoint::new("root", None, Vec3::ZERO, vec![Xrotation]),
        BvhJoint::new("a", Some(0), Vec3::X, vec![Yrotation]),
        BvhJoint::new("b", Some(0), Vec3::Y, vec![Zrotation]),
        BvhJoint::new("a_child", Some(1), Vec3::Z, vec![Xrotation]),
    ];
    let bvh = Bvh {
        joints,
        frame_time_secs: 0.5,
        frame_count: 1,
        values: vec![1.0, 2.0, 3.0, 4.0],
    };
    let back = parse_str(&to_string(&bvh), "reordered.bvh").unwrap();
    let names: Vec<&str> = back.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["root", "a", "a_child", "b"]);
    assert_eq!(back.values, [1.0, 2.0, 4.0, 3.0]);
    assert_eq!(back.joints[3].parent, Some(0));
}

#[test]
fn zero_frames_round_trip() {
    let mut bvh = sample();
    bvh.frame_count = 0;
    bvh.values.clear();
    let back = parse_str(&to_string(&bvh), "empty.bvh").unwrap();
    assert_eq!(back.frame_count, 0);
    assert_eq!(back.joints.len(), 3);
}

#[test]
fn write_file_is_atomic_and_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.bvh");
    std::fs::write(&path, "old contents").unwrap();
    write_file(&sample(), &path).unwrap();
    let back = read_file(&path).unwrap();
    assert_eq!(back.joints, sample().joints);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, [std::ffi::OsString::from("out.bvh")]);
}

#[test]
fn write_file_rejects_invalid_data() {
    let dir = tempfile::tempdir().unwrap();
    let mut bvh = sample();
    bvh.values[3] = f32::NAN;
    let error = write_file(&bvh, &dir.path().join("bad.bvh")).unwrap_err();
    assert!(matches!(error, BvhError::Invalid(_)), "{error}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn io_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.bvh");
    let error = read_file(&missing).unwrap_err();
    assert!(matches!(error, BvhError::Io { .. }));
    assert!(error.to_string().contains("missing.bvh"), "{error}");
    let unwritable = dir.path().join("no_such_dir").join("out.bvh");
    let error = write_file(&sample(), &unwritable).unwrap_err();
    assert!(error.to_string().contains("no_such_dir"), "{error}");
}

#[test]
fn parse_errors_from_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.bvh");
    std::fs::write(&path, "HIERARCHY\nROOT a\n{\n").unwrap();
    let message = read_file(&path).unwrap_err().to_string();
    assert!(message.contains("broken.bvh:3:"), "{message}");
}

#[test]
fn from_local_transforms_round_trips_through_text() {
    let bvh = sample();
    let mut frames = Vec::new();
    let mut out = Vec::new();
    for frame in 0..bvh.frame_count {
        assert!(bvh.frame_local_transforms(frame, &mut out));
        frames.push(out.clone());
    }
    let rebuilt = Bvh::from_local_transforms(
        bvh.joints.clone(),
        bvh.frame_time_secs,
        frames.iter().map(Vec::as_slice),
    )
    .unwrap();
    let back = parse_str(&to_string(&rebuilt), "rebuilt.bvh").unwrap();
    for (frame, expected) in frames.iter().enumerate() {
        assert!(back.frame_local_transforms(frame, &mut out));
        for (&(t, q), &(t2, q2)) in expected.iter().zip(&out) {
            assert!((t - t2).length() < 1e-3, "{t} vs {t2}");
            assert!(q.dot(q2).abs() >= 1.0 - 1e-6, "{q:?} vs {q2:?}");
        }
    }
}
