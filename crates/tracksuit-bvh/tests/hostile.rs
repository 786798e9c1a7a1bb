//! Hostile BVH files (issue 12): endless or huge input, binary bytes and terminal escapes in
//! messages, implausible values, two ROOTs, other encodings, tiny frame times.

mod common;

use std::time::{Duration, Instant};

use tracksuit_bvh::{
    BvhError, MAX_JOINTS, MAX_TOKEN_BYTES, ParseErrorKind, parse_bytes, parse_str, read_file,
};
use tracksuit_fs::encoding::TextEncodingProblem;

use common::{SMALL, parse_error_parts};

/// The error's line, kind and message for `bytes`.
fn error_of(bytes: &[u8]) -> (usize, ParseErrorKind, String) {
    parse_error_parts(
        parse_bytes(bytes, "evil.bvh"),
        &String::from_utf8_lossy(bytes),
    )
}

fn assert_printable(message: &str) {
    assert!(!message.chars().any(char::is_control), "{message:?}");
}

#[test]
fn dev_zero_is_refused_at_once() {
    let start = Instant::now();
    let error = read_file("/dev/zero".as_ref()).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
    assert!(
        matches!(
            error,
            BvhError::Parse {
                line: 1,
                kind: ParseErrorKind::Encoding(TextEncodingProblem::Binary),
                ..
            }
        ),
        "{error}"
    );
}

#[test]
fn a_file_over_the_size_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.bvh");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(tracksuit_bvh::MAX_FILE_BYTES as u64 + 1)
        .unwrap();
    drop(file);
    // A sparse file: refused from its size, before anything is read.
    let error = read_file(&path).unwrap_err();
    assert!(
        matches!(
            error,
            BvhError::Parse {
                line: 1,
                kind: ParseErrorKind::FileTooLarge,
                ..
            }
        ),
        "{error}"
    );
}

#[test]
fn messages_escape_binary_bytes_and_terminal_escapes() {
    let cases = [
        SMALL.replace("JOINT Spine", "\x1b]0;PWNED\x07\x1b[2J"),
        SMALL.replace(
            "Zrotation Xrotation Yrotation\n    End",
            "Zrotation Xrot\x1b[2J Yrotation\n    End",
        ),
        SMALL.replace("OFFSET 0 10 0", "OFFSET 0 \x1b[31m 0"),
        SMALL.replace("-1 -2", "-1 \u{9b}2J"),
        SMALL.replace("Frames: 2", "Frames: \x07"),
    ];
    for text in &cases {
        let (_, _, message) = error_of(text.as_bytes());
        assert_printable(&message);
        assert!(
            message.contains("\\x1b") || message.contains("\\x9b") || message.contains("\\x07"),
            "{message}"
        );
    }
    // Bytes that are not UTF-8 are replaced, never echoed raw.
    let bytes = SMALL.replace("MOTION", "MOTION \x1b\u{1}").into_bytes();
    let mut bytes = bytes;
    bytes.extend_from_slice(b"\xff\xfe");
    let (_, _, message) = error_of(&bytes);
    assert_printable(&message);
    let message = parse_str("HIERARCHY x", "a\x1b[2Jb.bvh")
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("a\\x1b[2Jb.bvh:1: "), "{message}");
}

#[test]
fn implausible_values_are_refused_with_their_line() {
    let (line, kind, message) = error_of(SMALL.replace("-10 -20", "1e20 -20").as_bytes());
    assert_eq!(line, 20);
    assert!(
        matches!(kind, ParseErrorKind::ValueOutOfRange { .. }),
        "{kind:?}"
    );
    assert!(
        message.contains("`1e20` is beyond the accepted ±1000000"),
        "{message}"
    );
    let (line, kind, _) = error_of(SMALL.replace("OFFSET 0 10 0", "OFFSET 0 -3e7 0").as_bytes());
    assert_eq!(line, 8);
    assert!(
        matches!(kind, ParseErrorKind::ValueOutOfRange { .. }),
        "{kind:?}"
    );
    // Rotations past ±360 (unwrapped exporters) are fine.
    assert!(parse_str(&SMALL.replace("-10 -20", "-720 -20"), "ok.bvh").is_ok());
}

#[test]
fn a_second_root_is_refused_on_its_line() {
    let text = format!(
        "{}ROOT Other\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n}}\n{}",
        SMALL.split("MOTION").next().unwrap_or_default(),
        "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0 0 0 0\n"
    );
    let (line, kind, message) = error_of(text.as_bytes());
    assert_eq!((line, kind), (16, ParseErrorKind::SecondRoot));
    assert!(message.contains("one ROOT"), "{message}");
}

/// Hostile corpus `bvh/063_duplicate_joint_name.bvh`: two joints of one name are refused at
/// the second, with the name quoted (escaped); the same name in another case is a new name.
#[test]
fn a_second_joint_of_the_same_name_is_refused() {
    let text = SMALL.replace("JOINT Spine", "JOINT Hips");
    let (line, kind, message) = error_of(text.as_bytes());
    let name = "Hips".to_owned();
    assert_eq!(
        (line, kind),
        (6, ParseErrorKind::DuplicateJointName { name })
    );
    assert!(
        message.starts_with("evil.bvh:6: a second joint named `Hips`"),
        "{message}"
    );
    let escapes = SMALL
        .replace("ROOT Hips", "ROOT a\x1b[2J")
        .replace("JOINT Spine", "JOINT a\x1b[2J");
    let (line, _, message) = error_of(escapes.as_bytes());
    assert_eq!(line, 6);
    assert!(message.contains("`a\\x1b[2J`"), "{message}");
    assert!(!message.contains('\x1b'), "{message}");
    assert!(parse_str(&SMALL.replace("JOINT Spine", "JOINT hips"), "case.bvh").is_ok());
}

#[test]
fn encodings_are_named() {
    let with_bom = format!("\u{feff}{SMALL}");
    assert!(parse_bytes(with_bom.as_bytes(), "bom.bvh").is_ok());
    assert!(parse_str(&with_bom, "bom.bvh").is_ok());
    for (big_endian, bom, order) in [
        (false, true, "little-endian"),
        (true, true, "big-endian"),
        (false, false, "little-endian"),
        (true, false, "big-endian"),
    ] {
        let mut bytes: Vec<u8> = Vec::new();
        if bom {
            bytes.extend_from_slice(if big_endian {
                &[0xfe, 0xff]
            } else {
                &[0xff, 0xfe]
            });
        }
        for unit in SMALL.encode_utf16() {
            bytes.extend_from_slice(&if big_endian {
                unit.to_be_bytes()
            } else {
                unit.to_le_bytes()
            });
        }
        let (line, kind, message) = error_of(&bytes);
        assert_eq!(
            (line, kind),
            (
                1,
                ParseErrorKind::Encoding(TextEncodingProblem::Utf16 { byte_order: order })
            )
        );
        assert!(message.contains("the file is UTF-16"), "{message}");
        assert!(message.contains("save it as UTF-8"), "{message}");
    }
    let classic_mac = SMALL.replace('\n', "\r");
    let (line, kind, message) = error_of(classic_mac.as_bytes());
    assert_eq!(
        (line, kind),
        (
            1,
            ParseErrorKind::Encoding(TextEncodingProblem::CrOnlyLineEndings)
        )
    );
    assert!(
        message.contains("lines end with CR only (classic Mac)"),
        "{message}"
    );
    assert!(parse_str(&SMALL.replace('\n', "\r\n"), "crlf.bvh").is_ok());
}

#[test]
fn frame_times_are_bounded_and_printed_recognisably() {
    for (time, shown) in [
        ("1e-300", "1e-300"),
        ("0.00001", "1e-5"),
        ("11", "11"),
        ("0", "0"),
        ("-1", "-1"),
    ] {
        let (line, kind, message) = error_of(SMALL.replace("0.0333333", time).as_bytes());
        assert_eq!(line, 18);
        assert!(
            matches!(kind, ParseErrorKind::BadFrameTime { .. }),
            "{kind:?}"
        );
        assert!(
            message.ends_with(&format!(
                "frame time must be between 0.0001 and 10 s, found {shown}"
            )),
            "{message}"
        );
    }
    assert!(parse_str(&SMALL.replace("0.0333333", "0.0001"), "fast.bvh").is_ok());
}

#[test]
fn joint_count_and_name_length_are_bounded() {
    let mut text = String::from("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n");
    for joint in 1..=MAX_JOINTS {
        text.push_str(&format!("JOINT j{joint}\n{{\nOFFSET 0 1 0\n}}\n"));
    }
    text.push_str("}\nMOTION\nFrames: 0\nFrame Time: 0.1\n");
    let (line, kind, _) = error_of(text.as_bytes());
    assert_eq!(kind, ParseErrorKind::TooManyJoints);
    assert_eq!(line, 4 + 4 * (MAX_JOINTS - 1) + 1);

    let long_name = "n".repeat(MAX_TOKEN_BYTES + 1);
    let (line, kind, message) = error_of(SMALL.replace("Spine", &long_name).as_bytes());
    assert_eq!(line, 6);
    assert!(
        matches!(kind, ParseErrorKind::TokenTooLong { .. }),
        "{kind:?}"
    );
    assert!(message.len() < 200, "{message}");
}

#[test]
fn endless_lines_are_not_kept() {
    let start = Instant::now();
    let many = " 1".repeat(5_000_000);
    let (line, kind, _) = error_of(
        SMALL
            .replace("4 5 6\n", &format!("4 5 6{many}\n"))
            .as_bytes(),
    );
    assert_eq!(line, 19);
    assert_eq!(
        kind,
        ParseErrorKind::WrongValueCount {
            expected: 9,
            found: 9 + 5_000_000
        }
    );
    let (_, kind, _) = error_of(
        SMALL
            .replace("OFFSET 0 10 0", &format!("OFFSET 0 10 0{many}"))
            .as_bytes(),
    );
    assert!(
        matches!(kind, ParseErrorKind::Unexpected { .. }),
        "{kind:?}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}
