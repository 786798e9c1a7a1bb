//! Parsing: accepted variations of real-world BVH text, and every error kind.

mod common;

use glam::Vec3;
use tracksuit_bvh::{Channel, ParseErrorKind, parse_str};

use common::{SMALL, parse_error_parts};

/// Parses, panicking with the error message on failure.
fn parse_ok(text: &str) -> tracksuit_bvh::Bvh {
    match parse_str(text, "test.bvh") {
        Ok(bvh) => bvh,
        Err(error) => panic!("{error}"),
    }
}

/// Parses expecting an error; returns its line, kind and message.
fn parse_err(text: &str) -> (usize, ParseErrorKind, String) {
    parse_error_parts(parse_str(text, "walk.bvh"), text)
}

#[test]
fn parses_small_file() {
    let bvh = parse_ok(SMALL);
    assert_eq!(bvh.joints.len(), 2);
    assert_eq!(bvh.joints[0].name, "Hips");
    assert_eq!(bvh.joints[1].parent, Some(0));
    assert_eq!(bvh.joints[1].offset, Vec3::new(0.0, 10.0, 0.0));
    assert_eq!(bvh.joints[1].end_site, Some(Vec3::new(0.0, 5.0, 0.0)));
    assert_eq!(
        bvh.joints[1].channels,
        [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
    );
    assert_eq!(bvh.channel_count(), 9);
    assert_eq!(bvh.frame_count, 2);
    assert!((bvh.frame_time_secs - 0.0333333).abs() < 1e-7);
    assert_eq!(
        bvh.frame(1).unwrap(),
        [-1.0, -2.0, -3.0, -10.0, -20.0, -30.0, -4.0, -5.0, -6.0]
    );
}

#[test]
fn accepts_crlf_line_endings() {
    let bvh = parse_ok(&SMALL.replace('\n', "\r\n"));
    assert_eq!(bvh, parse_ok(SMALL));
}

#[test]
fn accepts_tabs_blank_lines_and_trailing_whitespace() {
    let messy: String = SMALL
        .lines()
        .map(|line| format!("{}\t  \n\n", line.replace("  ", "\t").replace(' ', " \t ")))
        .collect();
    assert_eq!(parse_ok(&messy), parse_ok(SMALL));
}

#[test]
fn accepts_missing_trailing_newline() {
    assert_eq!(parse_ok(SMALL.trim_end()), parse_ok(SMALL));
}

#[test]
fn accepts_frame_header_spacing_variants() {
    for header in [
        "Frames: 2\nFrame Time: 0.5",
        "Frames:\t2\nFrame Time:\t0.5",
        "Frames:2\nFrame Time:0.5",
        "Frames :  2\nFrame   Time :   0.5",
    ] {
        let text = SMALL.replace("Frames: 2\nFrame Time: 0.0333333", header);
        let bvh = parse_ok(&text);
        assert_eq!(
            (bvh.frame_count, bvh.frame_time_secs),
            (2, 0.5),
            "{header:?}"
        );
    }
}

#[test]
fn accepts_channels_in_any_order_and_on_every_joint() {
    let text = SMALL
        .replace(
            "CHANNELS 3 Zrotation Xrotation Yrotation",
            "CHANNELS 6 Yrotation Zposition Xrotation Xposition Zrotation Yposition",
        )
        .replace("4 5 6\n", "4 5 6 7 8 9\n")
        .replace("-4 -5 -6\n", "-4 -5 -6 -7 -8 -9\n");
    let bvh = parse_ok(&text);
    assert_eq!(bvh.joints[1].channels[1], Channel::Zposition);
    assert_eq!(bvh.channel_count(), 12);
    let (translation, _) = bvh.local_transform(0, 1).unwrap();
    assert_eq!(translation, Vec3::new(7.0, 9.0, 5.0));
}

#[test]
fn accepts_colon_names_exponents_and_negative_zero() {
    let text = SMALL
        .replace("ROOT Hips", "ROOT mixamorig:Hips")
        .replace("4 5 6\n", "1.87007e-05 -0 -0.000000\n");
    let bvh = parse_ok(&text);
    assert_eq!(bvh.joint_index("mixamorig:Hips"), Some(0));
    let frame = bvh.frame(0).unwrap();
    assert_eq!(frame[6], 1.87007e-05);
    assert_eq!(frame[7], 0.0);
}

#[test]
fn accepts_brace_on_name_line_and_names_with_spaces() {
    let text = SMALL.replace("JOINT Spine\n  {", "JOINT Lower Spine {");
    assert_eq!(parse_ok(&text).joints[1].name, "Lower Spine");
}

#[test]
fn accepts_zero_frames() {
    let text =
        SMALL.split("Frames:").next().unwrap().to_owned() + "Frames: 0\nFrame Time: 0.0333333\n";
    let bvh = parse_ok(&text);
    assert_eq!(bvh.frame_count, 0);
    assert!(bvh.values.is_empty());
    assert!(bvh.frame(0).is_none());
}

#[test]
fn accepts_joints_without_channels() {
    let text = "HIERARCHY\nROOT a\n{\nOFFSET 1 2 3\nCHANNELS 0\nJOINT b\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n90\n";
    let bvh = parse_ok(text);
    assert_eq!(bvh.joints[1].parent, Some(0));
    assert_eq!(
        bvh.local_transform(0, 0).unwrap().0,
        Vec3::new(1.0, 2.0, 3.0)
    );
}

#[test]
fn error_empty_file() {
    for text in ["", "  \n\r\n\t\n"] {
        let (_, kind, _) = parse_err(text);
        assert_eq!(kind, ParseErrorKind::EmptyFile);
    }
}

#[test]
fn error_truncated_hierarchy() {
    let text: String = SMALL
        .lines()
        .take(9)
        .map(|line| format!("{line}\n"))
        .collect();
    let (line, kind, _) = parse_err(&text);
    assert!(
        matches!(kind, ParseErrorKind::TruncatedHierarchy { .. }),
        "{kind:?}"
    );
    assert_eq!(line, 9);
}

#[test]
fn error_missing_motion() {
    let text = SMALL.split("MOTION").next().unwrap();
    let (line, kind, _) = parse_err(text);
    assert_eq!(kind, ParseErrorKind::MissingMotion);
    assert_eq!(line, 15);
}

#[test]
fn error_truncated_motion_header() {
    let text = SMALL.split("Frame Time").next().unwrap();
    let (_, kind, _) = parse_err(text);
    assert_eq!(
        kind,
        ParseErrorKind::TruncatedMotionHeader {
            expected: "Frame Time:"
        }
    );
}

#[test]
fn error_fewer_frames_than_declared() {
    let text = SMALL.replace("Frames: 2", "Frames: 3");
    let (line, kind, message) = parse_err(&text);
    assert_eq!(
        kind,
        ParseErrorKind::MissingFrames {
            expected: 3,
            found: 2
        }
    );
    assert_eq!(line, 20);
    assert_eq!(message, "walk.bvh:20: file ended after 2 of 3 frames");
}

#[test]
fn error_more_frames_than_declared() {
    let text = SMALL.replace("Frames: 2", "Frames: 1");
    let (line, kind, _) = parse_err(&text);
    assert_eq!(kind, ParseErrorKind::ExtraFrames { expected: 1 });
    assert_eq!(line, 20);
}

#[test]
fn error_wrong_value_count() {
    let text = SMALL.replace("4 5 6\n", "4 5\n");
    let (line, kind, message) = parse_err(&text);
    assert_eq!(
        kind,
        ParseErrorKind::WrongValueCount {
            expected: 9,
            found: 8
        }
    );
    assert_eq!(line, 19);
    assert_eq!(message, "walk.bvh:19: expected 9 channel values, found 8");
    let text = SMALL.replace("4 5 6\n", "4 5 6 7\n");
    assert_eq!(
        parse_err(&text).1,
        ParseErrorKind::WrongValueCount {
            expected: 9,
            found: 10
        }
    );
}

#[test]
fn error_non_finite_values() {
    for token in ["nan", "inf", "-inf", "NaN", "infinity"] {
        let text = SMALL.replace("4 5 6\n", &format!("4 {token} 6\n"));
        let (line, kind, _) = parse_err(&text);
        assert_eq!(
            kind,
            ParseErrorKind::NonFinite {
                token: token.to_owned()
            }
        );
        assert_eq!(line, 19);
    }
    let text = SMALL.replace("OFFSET 0 10 0", "OFFSET 0 nan 0");
    assert_eq!(parse_err(&text).0, 8);
}

#[test]
fn error_unparsable_number() {
    for (text, line) in [
        (SMALL.replace("4 5 6\n", "4 5,0 6\n"), 19),
        (SMALL.replace("OFFSET 0 10 0", "OFFSET 0 1o 0"), 8),
        (SMALL.replace("Frames: 2", "Frames: two"), 17),
        (
            SMALL.replace("Frame Time: 0.0333333", "Frame Time: fast"),
            18,
        ),
    ] {
        let (found_line, kind, _) = parse_err(&text);
        assert!(matches!(kind, ParseErrorKind::BadNumber { .. }), "{kind:?}");
        assert_eq!(found_line, line);
    }
}

#[test]
fn error_unknown_keyword() {
    let text = SMALL.replace("  JOINT Spine", "  BONE Spine");
    let (line, kind, message) = parse_err(&text);
    assert_eq!(
        kind,
        ParseErrorKind::UnknownKeyword {
            keyword: "BONE".to_owned()
        }
    );
    assert_eq!(line, 6);
    assert_eq!(message, "walk.bvh:6: unknown keyword `BONE` in HIERARCHY");
}

#[test]
fn error_bad_channel_count() {
    for channels in [
        "CHANNELS 4 Zrotation Xrotation Yrotation",
        "CHANNELS 2 Zrotation Xrotation Yrotation",
        "CHANNELS x Zrotation",
        "CHANNELS",
    ] {
        let text = SMALL.replace("CHANNELS 3 Zrotation Xrotation Yrotation", channels);
        let (line, kind, _) = parse_err(&text);
        assert!(
            matches!(kind, ParseErrorKind::BadChannelCount { .. }),
            "{channels}: {kind:?}"
        );
        assert_eq!(line, 9);
    }
    let seven = "CHANNELS 7 Xposition Yposition Zposition Zrotation Xrotation Yrotation Xrotation";
    let text = SMALL.replace("CHANNELS 3 Zrotation Xrotation Yrotation", seven);
    assert!(matches!(
        parse_err(&text).1,
        ParseErrorKind::BadChannelCount { .. }
    ));
}

#[test]
fn error_unknown_and_duplicate_channels() {
    let text = SMALL.replace(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 3 Zrotation Xrotation Wrotation",
    );
    assert_eq!(
        parse_err(&text).1,
        ParseErrorKind::UnknownChannel {
            name: "Wrotation".to_owned()
        }
    );
    let text = SMALL.replace(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 3 Zrotation Xrotation Zrotation",
    );
    assert_eq!(
        parse_err(&text).1,
        ParseErrorKind::DuplicateChannel { name: "Zrotation" }
    );
}

#[test]
fn error_unbalanced_braces() {
    let extra_close = SMALL.replace("}\nMOTION", "}\n}\nMOTION");
    let (line, kind, _) = parse_err(&extra_close);
    assert!(
        matches!(kind, ParseErrorKind::UnbalancedBraces { .. }),
        "{kind:?}"
    );
    assert_eq!(line, 16);
    let missing_close = SMALL.replace("  }\n}\nMOTION", "  }\nMOTION");
    let (line, kind, _) = parse_err(&missing_close);
    assert!(
        matches!(kind, ParseErrorKind::UnbalancedBraces { .. }),
        "{kind:?}"
    );
    assert_eq!(line, 15);
}

#[test]
fn error_structure() {
    let no_header = SMALL.replace("HIERARCHY", "HIERARCHIES");
    assert!(matches!(
        parse_err(&no_header).1,
        ParseErrorKind::Unexpected {
            expected: "HIERARCHY",
            ..
        }
    ));
    let no_offset = SMALL.replace("    OFFSET 0 10 0\n", "");
    assert_eq!(
        parse_err(&no_offset).1,
        ParseErrorKind::MissingOffset {
            joint: "Spine".to_owned()
        }
    );
    let short_offset = SMALL.replace("OFFSET 0 10 0", "OFFSET 0 10");
    assert!(matches!(
        parse_err(&short_offset).1,
        ParseErrorKind::Unexpected { .. }
    ));
    let zero_time = SMALL.replace("Frame Time: 0.0333333", "Frame Time: 0");
    assert!(matches!(
        parse_err(&zero_time).1,
        ParseErrorKind::BadFrameTime { .. }
    ));
    let no_joints = "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n";
    assert!(matches!(
        parse_err(no_joints).1,
        ParseErrorKind::Unexpected {
            expected: "ROOT",
            ..
        }
    ));
}

#[test]
fn huge_frame_count_does_not_overallocate() {
    let text = SMALL.replace(
        "Frames: 2",
        &format!("Frames: {}", tracksuit_bvh::MAX_FRAMES),
    );
    assert!(matches!(
        parse_err(&text).1,
        ParseErrorKind::MissingFrames { found: 2, .. }
    ));
    let text = SMALL.replace("Frames: 2", &format!("Frames: {}", usize::MAX));
    assert!(matches!(
        parse_err(&text).1,
        ParseErrorKind::TooManyFrames { .. }
    ));
}
