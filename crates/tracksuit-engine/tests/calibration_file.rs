//! The calibration JSON reader (issue 12): the saved format still reads, and hostile files get
//! a clear, escaped error (unknown fields, implausible numbers, huge or endless input).

use glam::{Quat, Vec3};
use tracksuit_engine::{BodyShape, Calibration, CalibrationError};
use tracksuit_trackers::{TrackerOffset, TrackerRole};

/// A file as `Calibration::save` wrote it before the serde structs (keys sorted by serde_json).
const SAVED_V1: &str = r#"{
  "format": "tracksuit calibration",
  "offsets": {
    "head": { "pos_local_m": [0.0, 0.1, 0.08], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] },
    "left_ankle": { "pos_local_m": [0.0, 0.05, 0.1], "rot_local_xyzw": [0.0, 0.7071068, 0.0, 0.7071068] },
    "left_wrist": { "pos_local_m": [0.02, 0.0, 0.0], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] },
    "pelvis": { "pos_local_m": [0.0, 0.0, 0.12], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] },
    "right_ankle": { "pos_local_m": [0.0, 0.05, 0.1], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] },
    "right_wrist": { "pos_local_m": [-0.02, 0.0, 0.0], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] }
  },
  "scale": 1.07,
  "version": 1
}"#;

fn error_of(text: &str) -> String {
    match Calibration::from_json_str(text, "me.json") {
        Err(error @ CalibrationError::File { .. }) => error.to_string(),
        Err(other) => panic!("unexpected error {other}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn the_saved_format_still_reads_and_round_trips() {
    let c = Calibration::from_json_str(SAVED_V1, "old.json").unwrap();
    assert_eq!(c.body, BodyShape::Scaled(1.07));
    let ankle = c.offsets[TrackerRole::LeftAnkle.index()];
    assert!((ankle.pos_local - Vec3::new(0.0, 0.05, 0.1)).length() < 1e-7);
    assert!(
        ankle
            .rot_local
            .dot(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2))
            > 1.0 - 1e-6
    );

    let text = c.to_json_string();
    assert!(
        text.contains("\"format\": \"tracksuit calibration\""),
        "{text}"
    );
    assert!(text.contains("\"version\": 3"), "{text}");
    assert_eq!(Calibration::from_json_str(&text, "new.json").unwrap(), c);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("me.calibration.json");
    let moved = Calibration {
        offsets: [TrackerOffset::new(Vec3::X * 0.1, Quat::IDENTITY); 6],
        ..c
    };
    moved.save(&path).unwrap();
    assert_eq!(Calibration::load(&path).unwrap(), moved);
}

#[test]
fn unknown_and_missing_fields_are_refused() {
    let message = error_of(&SAVED_V1.replace("\"scale\"", "\"sclae\": 1, \"scale\""));
    assert!(
        message.starts_with("me.json: unknown field `sclae`"),
        "{message}"
    );
    let message = error_of(&SAVED_V1.replace("\"pelvis\"", "\"nose\""));
    assert!(message.contains("unknown field `nose`"), "{message}");
    let without_head = SAVED_V1.replace(
        "\"head\": { \"pos_local_m\": [0.0, 0.1, 0.08], \"rot_local_xyzw\": [0.0, 0.0, 0.0, 1.0] },",
        "",
    );
    assert!(error_of(&without_head).contains("missing field `head`"));
    assert!(error_of("{\"version\": 1, \"scale\": 1.0}").contains("missing field `offsets`"));
    assert!(
        error_of(&SAVED_V1.replace("\"version\": 1", "\"version\": 4"))
            .contains("version 4 is not understood")
    );
    assert!(
        error_of(&SAVED_V1.replace("tracksuit calibration", "other")).contains("format is 'other'")
    );
    assert!(error_of("not json").starts_with("me.json: "));
}

#[test]
fn implausible_numbers_are_refused() {
    let cases = [
        (
            SAVED_V1.replace("1.07", "1e300"),
            "scale inf is outside 0.1 .. 10",
        ),
        (SAVED_V1.replace("1.07", "50"), "scale 50 is outside"),
        (SAVED_V1.replace("1.07", "-1"), "scale -1 is outside"),
        (
            SAVED_V1.replace("[0.0, 0.1, 0.08]", "[0.0, 1e30, 0.0]"),
            "offset of head is 1e30 m long, more than 2 m",
        ),
        (
            SAVED_V1.replace("[0.0, 0.1, 0.08]", "[0.0, 1e39, 0.0]"),
            "offset of head is inf m long",
        ),
        (
            SAVED_V1.replace("[0.0, 0.0, 0.12]", "[3.0, 0.0, 0.0]"),
            "offset of pelvis is 3 m long",
        ),
        (
            SAVED_V1.replace(
                "[0.0, 0.0, 0.0, 1.0] },\n    \"left_ankle\"",
                "[0.0, 0.0, 0.0, 0.0] },\n    \"left_ankle\"",
            ),
            "rotation of head has length 0,",
        ),
        (
            SAVED_V1.replace(
                "[0.0, 0.0, 0.0, 1.0] },\n    \"left_ankle\"",
                "[0.0, 0.0, 0.0, 1e20] },\n    \"left_ankle\"",
            ),
            "rotation of head has length 1e20",
        ),
    ];
    for (text, needle) in cases {
        let message = error_of(&text);
        assert!(message.contains(needle), "{needle}: {message}");
    }
}

#[test]
fn quoted_input_is_escaped() {
    let evil = SAVED_V1.replace(
        "\"scale\"",
        "\"\\u001b]0;PWNED\\u0007\\u001b[2J\": 1, \"scale\"",
    );
    let message = error_of(&evil);
    assert!(!message.chars().any(char::is_control), "{message:?}");
    assert!(message.contains("\\x1b]0;PWNED\\x07"), "{message}");
    let evil = SAVED_V1.replace("tracksuit calibration", "\\u001b[2J");
    let message = error_of(&evil);
    assert!(!message.chars().any(char::is_control), "{message:?}");
    let message = Calibration::from_json_str("{", "a\u{1b}[2J.json")
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("a\\x1b[2J.json: "), "{message}");
}

#[test]
fn size_is_bounded() {
    let padded = format!("{SAVED_V1}{}", " ".repeat(64 * 1024));
    assert!(error_of(&padded).contains("larger than 65536 bytes"));
    let start = std::time::Instant::now();
    let error = Calibration::load("/dev/zero".as_ref())
        .unwrap_err()
        .to_string();
    assert!(start.elapsed().as_secs() < 2);
    assert!(error.contains("larger than 65536 bytes"), "{error}");
}

/// Hostile corpus `calibration/046_offsets_array.json`: serde's derived `Deserialize` takes an
/// array of a struct's fields in order, which would bind offsets to roles by position. Arrays
/// are refused for the offsets, one offset and the whole file.
#[test]
fn objects_given_as_arrays_are_refused() {
    let offset = r#"{ "pos_local_m": [0.0, 0.1, 0.08], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] }"#;
    let offsets_array = format!(
        r#"{{"format": "tracksuit calibration", "version": 1, "scale": 1.07, "offsets": [{}]}}"#,
        [offset; 6].join(", ")
    );
    let error = error_of(&offsets_array);
    assert!(
        error.contains("expected an object keyed by role name (head, pelvis,"),
        "{error}"
    );
    let offset_array = SAVED_V1.replacen(
        r#"{ "pos_local_m": [0.0, 0.1, 0.08], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] }"#,
        "[[0.0, 0.1, 0.08], [0.0, 0.0, 0.0, 1.0]]",
        1,
    );
    let error = error_of(&offset_array);
    assert!(
        error.contains("expected an object with pos_local_m and rot_local_xyzw"),
        "{error}"
    );
    let top_level = r#"["tracksuit calibration", 1, 1.07, {}]"#;
    let error = error_of(top_level);
    assert!(error.contains("expected a JSON object"), "{error}");
    assert!(error_of(&format!("{SAVED_V1} x")).contains("trailing characters"));
    assert!(Calibration::from_json_str(&SAVED_V1.replace('\n', "\r"), "cr.json").is_ok());
}

/// Hostile corpus `calibration/084_utf16_le.json`, `085_utf16_be.json`: UTF-16 and binary
/// files are named as such, not as "not UTF-8".
#[test]
fn utf16_and_binary_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    for (name, big_endian, order) in [
        ("le.json", false, "little-endian"),
        ("be.json", true, "big-endian"),
    ] {
        let mut bytes = vec![];
        for unit in "\u{feff}".encode_utf16().chain(SAVED_V1.encode_utf16()) {
            bytes.extend(if big_endian {
                unit.to_be_bytes()
            } else {
                unit.to_le_bytes()
            });
        }
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let error = Calibration::load(&path).unwrap_err().to_string();
        assert!(
            error.contains(&format!("the file is UTF-16 ({order}): save it as UTF-8")),
            "{error}"
        );
    }
    let path = dir.path().join("nul.json");
    std::fs::write(&path, [0u8; 100]).unwrap();
    let error = Calibration::load(&path).unwrap_err().to_string();
    assert!(error.contains("binary"), "{error}");
}

/// Version 2: named segment lengths in metres, each within its plausible range; the default
/// calibration (the base as it is) writes neither a scale nor segments.
#[test]
fn version_2_segments_read_and_implausible_lengths_are_refused() {
    use tracksuit_engine::{BodyProportions, Segment};
    let base = tracksuit_math::character::skeleton();
    let mut proportions = BodyProportions::of_skeleton(&base);
    proportions.set(Segment::Thigh, 0.47);
    let c = Calibration {
        body: BodyShape::Measured(proportions),
        ..Calibration::default()
    };
    let text = c.to_json_string();
    assert!(text.contains("\"thigh_m\": 0.47"), "{text}");
    assert!(!text.contains("scale"), "{text}");
    assert_eq!(Calibration::from_json_str(&text, "v2.json").unwrap(), c);

    let plain = Calibration::default().to_json_string();
    assert!(
        !plain.contains("segments_m") && !plain.contains("scale"),
        "{plain}"
    );
    assert_eq!(
        Calibration::from_json_str(&plain, "plain.json").unwrap(),
        Calibration::default()
    );

    for (edit, expected) in [
        (("0.47", "4.7"), "thigh_m is 4.7 m, outside"),
        (("0.47", "-0.47"), "thigh_m is -0.47 m, outside"),
        (
            ("\"thigh_m\"", "\"tigh_m\": 1, \"thigh_m\""),
            "unknown field `tigh_m`",
        ),
    ] {
        let message = error_of(&text.replace(edit.0, edit.1));
        assert!(message.contains(expected), "{message}");
    }
    let without_shin = text.replace("\"shin_m\": 0.4,", "");
    assert!(error_of(&without_shin).contains("missing field `shin_m`"));
    let both = text.replace("\"version\": 3,", "\"version\": 3, \"scale\": 1.0,");
    assert!(error_of(&both).contains("not both"));
    let v1_segments = text.replace("\"version\": 3,", "\"version\": 1, \"scale\": 1.0,");
    assert!(error_of(&v1_segments).contains("needs version 2"));
    let as_array = text
        .replace("\"segments_m\": {", "\"segments_m\": [{")
        .replace("\n  },\n  \"offsets\"", "\n  }],\n  \"offsets\"");
    assert!(
        error_of(&as_array).contains("segment lengths"),
        "{}",
        error_of(&as_array)
    );
}

/// Version 3 keeps the trunk shape the body was calibrated with (the body models'
/// `models/trunk_shape.json`), so a saved body poses as it was fitted; version 2 files, which
/// have none, still read, and a trunk in one is refused.
#[test]
fn version_3_keeps_the_trunk_shape_and_its_bones_are_checked() {
    use tracksuit_engine::{BodyProportions, Segment};
    use tracksuit_math::TrunkShape;
    let base = tracksuit_math::character::skeleton();
    let mut mocap = base.offsets_in_parent().to_vec();
    mocap[base.index_of("spine").unwrap()].y += 0.06;
    let trunk = TrunkShape::of_skeleton(&base.with_offsets(mocap).unwrap()).unwrap();
    let mut proportions = BodyProportions::of_skeleton(&base);
    proportions.set(Segment::Thigh, 0.47);
    let c = Calibration {
        body: BodyShape::Measured(proportions),
        trunk: Some(trunk),
        ..Calibration::default()
    };
    let text = c.to_json_string();
    assert!(text.contains("\"trunk_bones_per_m_height\""), "{text}");
    assert_eq!(Calibration::from_json_str(&text, "v3.json").unwrap(), c);
    let skeleton = c.skeleton(&base);
    let spine =
        |s: &tracksuit_math::Skeleton| s.offsets_in_parent()[s.index_of("spine").unwrap()].y;
    assert!(
        spine(&skeleton) > spine(&base) + 0.04,
        "the trunk shape was not applied"
    );
    let thigh = BodyProportions::of_skeleton(&skeleton).get(Segment::Thigh);
    assert!((thigh - 0.47).abs() < 1e-5, "thigh {thigh}");

    let v2 = text.replace("\"version\": 3,", "\"version\": 2,");
    assert!(error_of(&v2).contains("trunk_bones_per_m_height needs version 3"));
    let unknown = text.replace("\"spine\":", "\"tail\":");
    assert!(
        error_of(&unknown).contains("tail is not a trunk bone"),
        "{}",
        error_of(&unknown)
    );
    let as_array = text.replace(
        "\"trunk_bones_per_m_height\": {",
        "\"trunk_bones_per_m_height\": [{",
    );
    assert!(
        error_of(&as_array).contains("trunk bones"),
        "{}",
        error_of(&as_array)
    );
}
