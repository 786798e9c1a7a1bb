//! HID reports decoded with their profiles, on recorded report bytes (there is no /dev/uhid
//! here to make a virtual device). Two kinds of bytes: a literal report for the example
//! profile (assets/hid/example-6dof.toml), written byte by byte from poses chosen by hand and
//! checked against values worked out by hand; and reports encoded from known poses by
//! [`encode`], the profile's layout run backwards (value / scale, rounded, in the field's type
//! and byte order), checked against the same poses converted to our axes.

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};
use tracksuit_live::{
    Axes, Endian, FieldType, HidProfile, HidProfileError, PoseRefused, ReportError,
};
use tracksuit_trackers::{TrackerPose, TrackerRole};

fn example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hid/example-6dof.toml")
}

fn example() -> HidProfile {
    HidProfile::load(&example_path()).unwrap()
}

/// A report for `profile` carrying `poses` (device axes, metres), made by writing each field
/// as `value / scale` rounded to its type, in its byte order; other bytes 0.
fn encode(profile: &HidProfile, poses: &[(TrackerRole, Vec3, Quat)]) -> Vec<u8> {
    let mut report = vec![0u8; profile.report_length()];
    if let Some(id) = profile.report_id() {
        report[0] = id;
    }
    for layout in profile.trackers() {
        let (_, pos, rot) = poses.iter().find(|p| p.0 == layout.role).unwrap();
        let values = [pos.x, pos.y, pos.z, rot.x, rot.y, rot.z, rot.w];
        let fields = layout.position.iter().chain(&layout.rotation);
        for (field, value) in fields.zip(values) {
            let bytes = encode_value(field.kind, field.endian, f64::from(value) / field.scale);
            report[field.offset..field.end()].copy_from_slice(&bytes);
        }
    }
    report
}

fn encode_value(kind: FieldType, endian: Endian, raw: f64) -> Vec<u8> {
    let be = endian == Endian::Big;
    let pick = |le: Vec<u8>, be_bytes: Vec<u8>| if be { be_bytes } else { le };
    match kind {
        FieldType::I16 => {
            let v = raw.round() as i16;
            pick(v.to_le_bytes().into(), v.to_be_bytes().into())
        }
        FieldType::U16 => {
            let v = raw.round() as u16;
            pick(v.to_le_bytes().into(), v.to_be_bytes().into())
        }
        FieldType::I32 => {
            let v = raw.round() as i32;
            pick(v.to_le_bytes().into(), v.to_be_bytes().into())
        }
        FieldType::U32 => {
            let v = raw.round() as u32;
            pick(v.to_le_bytes().into(), v.to_be_bytes().into())
        }
        FieldType::F32 => {
            let v = raw as f32;
            pick(v.to_le_bytes().into(), v.to_be_bytes().into())
        }
        FieldType::F16 => panic!("the tests encode no f16 fields"),
    }
}

fn assert_pose(got: &TrackerPose, pos: Vec3, rot: Quat, pos_tol: f32) {
    assert!(
        got.pos_world.abs_diff_eq(pos, pos_tol),
        "position {} != {pos}",
        got.pos_world
    );
    assert!(
        got.rot_world.dot(rot).abs() > 1.0 - 1e-6,
        "rotation {} != {rot}",
        got.rot_world
    );
    assert!(got.rot_world.is_normalized());
}

/// The example profile's report, byte by byte. Poses in the device's (Unity's) axes:
/// head at (0.1, 1.6, -0.2) m, not turned; pelvis at (0, 1, 0) turned 90 degrees about +Y
/// (w = y = 23170 = 0x5a82, i.e. 0.70711 after 1/32767); left wrist at (-0.8, 1.4, 0) (Unity's
/// -X is the character's left); right wrist at (0.8, 1.4, 0) with w = -32767 (0x8001: minus the
/// identity, the same rotation); left ankle at (-0.15, 0.1, 0.05) turned 180 degrees about +X
/// (x = 32767); right ankle at (0.15, 0.1, 0.05) turned 90 degrees about +Z (w = z = 23170).
/// Millimetres as little-endian i16: 100 = 64 00, 1600 = 40 06, -200 = 38 ff, 1000 = e8 03,
/// -800 = e0 fc, 800 = 20 03, 1400 = 78 05, -150 = 6a ff, 150 = 96 00, 50 = 32 00.
#[rustfmt::skip]
const EXAMPLE_REPORT: [u8; 86] = [
    0x01, 0x2a, // report id 1, sequence counter
    // rotation w, x, y, z;                     position x, y, z
    0xff, 0x7f, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x64, 0x00, 0x40, 0x06, 0x38, 0xff, // head
    0x82, 0x5a, 0x00, 0x00, 0x82, 0x5a, 0x00, 0x00, 0x00, 0x00, 0xe8, 0x03, 0x00, 0x00, // pelvis
    0xff, 0x7f, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0xfc, 0x78, 0x05, 0x00, 0x00, // l wrist
    0x01, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x03, 0x78, 0x05, 0x00, 0x00, // r wrist
    0x00, 0x00, 0xff, 0x7f, 0x00, 0x00, 0x00, 0x00, 0x6a, 0xff, 0x64, 0x00, 0x32, 0x00, // l ankle
    0x82, 0x5a, 0x00, 0x00, 0x00, 0x00, 0x82, 0x5a, 0x96, 0x00, 0x64, 0x00, 0x32, 0x00, // r ankle
];

/// In our axes (Unity's mirrored in x: positions (-x, y, z), quaternions (x, -y, -z, w)):
/// worked out by hand from the poses above.
#[test]
fn the_literal_example_report_decodes_to_the_hand_computed_poses() {
    let poses = example().parse_report(&EXAMPLE_REPORT).unwrap();
    let roles: Vec<TrackerRole> = poses.iter().map(|(r, _)| *r).collect();
    assert_eq!(roles, TrackerRole::ALL);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let expected = [
        (Vec3::new(-0.1, 1.6, -0.2), Quat::IDENTITY),
        (Vec3::new(0.0, 1.0, 0.0), Quat::from_xyzw(0.0, -h, 0.0, h)),
        (Vec3::new(0.8, 1.4, 0.0), Quat::IDENTITY),
        (Vec3::new(-0.8, 1.4, 0.0), Quat::IDENTITY),
        (
            Vec3::new(0.15, 0.1, 0.05),
            Quat::from_xyzw(1.0, 0.0, 0.0, 0.0),
        ),
        (
            Vec3::new(-0.15, 0.1, 0.05),
            Quat::from_xyzw(0.0, 0.0, -h, h),
        ),
    ];
    for ((_, got), (pos, rot)) in poses.iter().zip(expected) {
        assert_pose(got, pos, rot, 1e-6);
    }
    // The left wrist is on the character's left (+X), and the pelvis, turned right in Unity
    // (its forward +Z to Unity's right +X), is turned right in ours too (forward to -X).
    let pelvis = poses[1].1.rot_world;
    assert!((pelvis * Vec3::Z).abs_diff_eq(Vec3::NEG_X, 1e-5));
}

#[test]
fn encoded_example_reports_decode_to_their_poses_in_our_axes() {
    let profile = example();
    let device_poses: Vec<(TrackerRole, Vec3, Quat)> = TrackerRole::ALL
        .into_iter()
        .enumerate()
        .map(|(i, role)| {
            let i = i as f32;
            let pos = Vec3::new(0.3 * i - 0.7, 0.2 + 0.25 * i, -0.1 * i);
            let rot = Quat::from_euler(glam::EulerRot::YXZ, 0.9 * i - 2.0, 0.3 - 0.1 * i, 0.2);
            (role, pos, rot)
        })
        .collect();
    let poses = profile
        .parse_report(&encode(&profile, &device_poses))
        .unwrap();
    for ((role, got), (want_role, pos, rot)) in poses.iter().zip(&device_poses) {
        assert_eq!(role, want_role);
        let (pos, rot) = (Axes::UNITY.pos_to_ours(*pos), Axes::UNITY.rot_to_ours(*rot));
        // Millimetres and 1/32767 steps: within half a step, and the rotation within ~1e-4.
        assert!(got.pos_world.abs_diff_eq(pos, 0.0006), "{role}");
        assert!(got.rot_world.dot(rot).abs() > 1.0 - 1e-7, "{role}");
    }
}

#[test]
fn short_reports_and_other_report_ids_are_malformed() {
    let profile = example();
    for n in [0, 1, 2, 85] {
        let err = profile.parse_report(&EXAMPLE_REPORT[..n]).unwrap_err();
        assert_eq!(
            err,
            ReportError::Short {
                expected: 86,
                got: n
            }
        );
        assert!(err.is_malformed());
    }
    let mut other = EXAMPLE_REPORT;
    other[0] = 2;
    let err = profile.parse_report(&other).unwrap_err();
    assert_eq!(
        err,
        ReportError::WrongReportId {
            expected: 1,
            got: 2
        }
    );
    assert!(err.to_string().contains("report id 2"));
    // A longer report is read as far as the profile goes.
    let mut longer = EXAMPLE_REPORT.to_vec();
    longer.extend([0xee; 10]);
    assert_eq!(profile.parse_report(&longer).unwrap().len(), 6);
}

#[test]
fn an_all_zero_quaternion_or_a_position_out_of_range_is_refused() {
    let profile = example();
    let mut zero_rotation = EXAMPLE_REPORT;
    zero_rotation[16..24].fill(0); // the pelvis's w, x, y, z
    let err = profile.parse_report(&zero_rotation).unwrap_err();
    assert_eq!(
        err,
        ReportError::Refused {
            role: TrackerRole::Pelvis,
            reason: PoseRefused::RotationNotUnit(0.0)
        }
    );
    assert!(!err.is_malformed());

    let profile = HidProfile::from_toml_str(&f32_profile("le")).unwrap();
    let far = (
        TrackerRole::Head,
        Vec3::new(11_000.0, 0.0, 0.0),
        Quat::IDENTITY,
    );
    let err = profile.parse_report(&encode(&profile, &[far])).unwrap_err();
    assert_eq!(
        err,
        ReportError::Refused {
            role: TrackerRole::Head,
            reason: PoseRefused::PositionOutOfRange(11_000.0)
        }
    );
    let mut nan = encode(&profile, &[(TrackerRole::Head, Vec3::ZERO, Quat::IDENTITY)]);
    nan[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
    let err = profile.parse_report(&nan).unwrap_err();
    assert!(err.to_string().contains("position not finite"), "{err}");
}

/// A profile of one head tracker in f32 fields of byte order `endian`, our axes, no report id.
fn f32_profile(endian: &str) -> String {
    format!(
        r#"
        vendor_id = 4660
        product_id = "0xABCD"
        report_length = 32
        type = "f32"
        endian = "{endian}"
        position_scale = 1.0
        [[tracker]]
        role = "head"
        position = {{ x = 0, y = 4, z = 8 }}
        rotation = {{ w = 12, x = 16, y = 20, z = 24 }}
        "#
    )
}

/// Big-endian f32, by hand: 1.5 = 3f c0 00 00, 1.0 = 3f 80 00 00, 0.5 = 3f 00 00 00,
/// -0.5 = bf 00 00 00. The head at (1.5, 1.0, -0.5), quaternion (w, x, y, z) =
/// (0.5, 0.5, -0.5, 0.5): after the scale its length is 1.
#[test]
fn big_endian_float_fields_decode() {
    let profile = HidProfile::from_toml_str(&f32_profile("be")).unwrap();
    assert_eq!(profile.report_id(), None);
    assert_eq!(profile.device_ids(), "1234:abcd");
    #[rustfmt::skip]
    let report: [u8; 32] = [
        0x3f, 0xc0, 0, 0, 0x3f, 0x80, 0, 0, 0xbf, 0x00, 0, 0, // position x, y, z
        0x3f, 0x00, 0, 0, 0x3f, 0x00, 0, 0, 0xbf, 0x00, 0, 0, 0x3f, 0x00, 0, 0, // w, x, y, z
        0xde, 0xad, 0xbe, 0xef, // not read
    ];
    let poses = profile.parse_report(&report).unwrap();
    let want = Quat::from_xyzw(0.5, -0.5, 0.5, 0.5);
    assert_pose(&poses[0].1, Vec3::new(1.5, 1.0, -0.5), want, 0.0);
    // The same report read little-endian is garbage, refused, not a panic.
    let le = HidProfile::from_toml_str(&f32_profile("le")).unwrap();
    assert!(le.parse_report(&report).is_err());
}

#[test]
fn mixed_field_types_and_a_z_up_device_decode() {
    let text = r#"
        vendor_id = 1
        product_id = 2
        report_id = 0x10
        report_length = 30
        axes = "z_up_right_handed"
        [[tracker]]
        role = "left_ankle"
        position = { x = { offset = 1, type = "i32", scale = 1e-4 }, y = { offset = 5, type = "u16", endian = "be", scale = 0.001 }, z = { offset = 7, type = "f32" } }
        rotation_scale = 3.0518509475997192e-5
        type = "i16"
        rotation = { x = 11, y = 13, z = 15, w = 17 }
    "#;
    let profile = HidProfile::from_toml_str(text).unwrap();
    // Device (Blender-like: +Z up, facing -Y, left +X): the ankle 0.2 m to the left, 0.3 m
    // back (+Y), 0.1 m up; turned 90 degrees about the device's up (+Z).
    let rot = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let report = encode(
        &profile,
        &[(TrackerRole::LeftAnkle, Vec3::new(0.2, 0.3, 0.1), rot)],
    );
    let poses = profile.parse_report(&report).unwrap();
    // Ours: left +X, back is -Z, up +Y; the turn is about our +Y.
    let want_rot = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    assert_pose(&poses[0].1, Vec3::new(0.2, 0.1, -0.3), want_rot, 1e-4);
}

/// Random bytes of every length up to past the report: never a panic; an error, or poses
/// that are finite, within range and of unit rotation. A simple xorshift makes the bytes.
#[test]
fn garbled_reports_give_errors_or_sane_poses_never_a_panic() {
    let profiles = [
        example(),
        HidProfile::from_toml_str(&f32_profile("le")).unwrap(),
        HidProfile::from_toml_str(&f32_profile("le").replace("\"f32\"", "\"f16\"")).unwrap(),
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut decoded = 0;
    for profile in &profiles {
        for i in 0..20_000 {
            let len = (next() % 100) as usize;
            let mut bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
            if i % 2 == 0 && !bytes.is_empty() {
                bytes[0] = profile.report_id().unwrap_or(bytes[0]);
            }
            if let Ok(poses) = profile.parse_report(&bytes) {
                decoded += 1;
                for (_, pose) in poses {
                    assert!(pose.is_finite());
                    assert!(pose.pos_world.length() <= 10_000.0);
                    assert!(pose.rot_world.is_normalized());
                }
            }
        }
    }
    assert!(decoded > 0, "some random reports should decode");
}

#[test]
fn the_example_profile_is_what_its_comments_say() {
    let profile = example();
    assert_eq!(profile.device_ids(), "1209:0001");
    assert_eq!(profile.report_id(), Some(1));
    assert_eq!(profile.report_length(), 86);
    assert_eq!(profile.axes(), Axes::UNITY);
    assert_eq!(profile.trackers().len(), 6);
    let head = &profile.trackers()[0];
    assert_eq!(head.rotation[3].offset, 2); // w first
    assert_eq!(head.position[2].end(), 16);
}

#[test]
fn a_profile_file_too_large_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big\u{1b}.toml");
    std::fs::write(&path, vec![b'#'; 64 * 1024 + 1]).unwrap();
    let err = HidProfile::load(&path).unwrap_err();
    assert!(matches!(err, HidProfileError::TooLarge { .. }), "{err}");
    assert!(!err.to_string().contains('\u{1b}'));
    let err = HidProfile::load(&dir.path().join("missing.toml")).unwrap_err();
    assert!(err.to_string().contains("missing.toml"), "{err}");
}
