//! Loading HID profiles: the forms a profile may take (hex or decimal ids, fields as offsets
//! or tables, defaults at three levels, named or signed axes) and the errors that name the
//! field and its line for what a profile must not be.

use tracksuit_live::{Axes, Endian, FieldType, HidProfile, HidProfileError};
use tracksuit_trackers::TrackerRole;

/// A small valid profile; tests change one thing in it.
const BASE: &str = r#"vendor_id = "0x28de"
product_id = 8960
report_id = 3
report_length = 16
type = "i16"
rotation_scale = 3.0518509e-5
position_scale = 0.0001
[[tracker]]
role = "right_wrist"
position = { x = 1, y = 3, z = 5 }
rotation = { w = 7, x = 9, y = 11, z = 13 }
"#;

fn error(text: &str) -> String {
    HidProfile::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn the_base_profile_reads_with_its_defaults() {
    let profile = HidProfile::from_toml_str(BASE).unwrap();
    assert_eq!(
        (profile.vendor_id(), profile.product_id()),
        (0x28de, 0x2300)
    );
    assert_eq!(profile.axes(), Axes::OURS);
    assert_eq!(
        (profile.usage_page(), profile.usage(), profile.path()),
        (None, None, None)
    );
    let layout = &profile.trackers()[0];
    assert_eq!(layout.role, TrackerRole::RightWrist);
    let w = layout.rotation[3];
    assert_eq!(
        (w.offset, w.kind, w.endian),
        (7, FieldType::I16, Endian::Little)
    );
    assert!((w.scale - 3.0518509e-5).abs() < 1e-12);
    assert_eq!(layout.position[0].scale, 0.0001);
}

#[test]
fn a_tracker_and_a_field_override_the_profile_defaults() {
    let text = BASE.replace(
        "position = { x = 1",
        "endian = \"be\"\nposition_scale = 0.001\nposition = { x = { offset = 1, type = \"u16\", endian = \"le\", scale = 2 }",
    );
    let profile = HidProfile::from_toml_str(&text).unwrap();
    let layout = &profile.trackers()[0];
    let x = layout.position[0];
    assert_eq!(
        (x.kind, x.endian, x.scale),
        (FieldType::U16, Endian::Little, 2.0)
    );
    let y = layout.position[1];
    assert_eq!(
        (y.kind, y.endian, y.scale),
        (FieldType::I16, Endian::Big, 0.001)
    );
}

#[test]
fn axes_may_be_named_or_signed() {
    let with = |axes: &str| BASE.replace("type = ", &format!("axes = {axes}\ntype = "));
    let unity = HidProfile::from_toml_str(&with("\"unity\"")).unwrap();
    assert_eq!(unity.axes(), Axes::UNITY);
    let signed = HidProfile::from_toml_str(&with("[\"x\", \"z\", \"-y\"]")).unwrap();
    assert_eq!(signed.axes(), Axes::Z_UP_RIGHT_HANDED);
    let err = error(&with("\"left_handed\""));
    assert!(
        err.starts_with("line 5: axes: \"left_handed\" is not a convention"),
        "{err}"
    );
    let err = error(&with("[\"x\", \"x\", \"y\"]"));
    assert!(err.contains("axes") && err.contains("twice"), "{err}");
}

#[test]
fn errors_name_the_line_and_the_field() {
    let cases = [
        (
            BASE.replace("x = 9", "x = 15"),
            "line 11: tracker 1 (right_wrist): rotation.x: bytes 15..17 lie beyond the report's 16 bytes",
        ),
        (
            BASE.replace("w = 7", "w = 0"),
            "line 11: tracker 1 (right_wrist): rotation.w: offset 0 is the report id byte",
        ),
        (
            BASE.replace("\"right_wrist\"", "\"left_hand\""),
            "line 9: tracker 1: role: \"left_hand\" is not a tracker role",
        ),
        (
            BASE.replace("\"0x28de\"", "\"28de\""),
            "line 1: vendor_id: \"28de\" is not a 16-bit id",
        ),
        (
            BASE.replace("8960", "70000"),
            "line 2: product_id: 70000 is not a 16-bit id",
        ),
        (
            BASE.replace("report_id = 3", "report_id = 0"),
            "line 3: report_id: 0 is not a report id",
        ),
        (
            BASE.replace("= 16", "= 2000"),
            "line 4: report_length: 2000 is not a report length (1 to 1024 bytes)",
        ),
        (
            BASE.replace("\"i16\"", "\"i24\""),
            "line 5: type: \"i24\" is not a field type",
        ),
        (
            BASE.replace("rotation_scale = 3.0518509e-5\n", ""),
            "line 10: tracker 1 (right_wrist): rotation.x: an integer field needs a scale",
        ),
        (
            BASE.replace("position_scale = 0.0001", "position_scale = 0"),
            "line 7: position_scale: 0 is not a scale",
        ),
        (
            BASE.replace("x = 1,", "x = -1,"),
            "line 10: tracker 1 (right_wrist): position.x: -1 is not a byte offset",
        ),
        (
            BASE.replace("x = 1,", "x = { offset = 1, sign = true },"),
            "line 10: tracker 1 (right_wrist): position.x: unknown key \"sign\"",
        ),
        (
            BASE.replace("type = \"i16\"\n", ""),
            "line 9: tracker 1 (right_wrist): position.x: no type",
        ),
    ];
    for (text, want) in cases {
        let err = error(&text);
        assert!(err.starts_with(want), "wanted {want}\n   got {err}");
    }
}

#[test]
fn toml_shape_errors_give_toml_s_line_and_column() {
    let err = error(&BASE.replace("report_length", "report_lenght"));
    assert!(err.contains("line 4"), "{err}");
    assert!(err.contains("report_lenght"), "{err}");
    let err = error(&BASE.replace("rotation = { w = 7", "rotation = { v = 7"));
    assert!(err.contains("line 11"), "{err}");
    let err = error("vendor_id = \"0x28de\"\nproduct_id = \"\u{1b}[2J\n");
    assert!(!err.contains('\u{1b}'), "{err}");
    assert!(err.contains("line 2"), "{err}");
}

#[test]
fn a_profile_needs_trackers_but_not_too_many_and_one_per_role() {
    let header: String = BASE.lines().take(7).map(|l| format!("{l}\n")).collect();
    assert!(error(&header).contains("no [[tracker]] entries"));
    let tracker = |role: &str| {
        format!(
            "[[tracker]]\nrole = \"{role}\"\nposition = {{ x = 1, y = 1, z = 1 }}\nrotation = {{ w = 1, x = 1, y = 1, z = 1 }}\n"
        )
    };
    let twice = format!("{header}{}{}", tracker("head"), tracker("head"));
    let err = error(&twice);
    assert!(
        err.starts_with("line 13: tracker 2: role: a second tracker for head"),
        "{err}"
    );
    let roles = TrackerRole::ALL.map(|r| r.name());
    let many: String = (0..17).map(|i| tracker(roles[i % 6])).collect();
    let err = error(&format!("{header}{many}"));
    assert!(err.contains("more than 16 [[tracker]] entries"), "{err}");
}

#[test]
fn a_profile_error_from_a_file_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, BASE.replace("= 16", "= 0")).unwrap();
    let err = HidProfile::load(&path).unwrap_err();
    assert!(matches!(err, HidProfileError::InFile { .. }));
    let text = err.to_string();
    assert!(text.contains("bad.toml: line 4: report_length"), "{text}");
}
