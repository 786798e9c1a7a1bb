//! Hostile tracker logs (issue 12): wild timestamps, endless input, terminal escapes,
//! implausible positions, other encodings, logs with no valid rows.

use std::io::{self, BufReader, Read};
use std::time::{Duration, Instant};

use tracksuit_fs::encoding::TextEncodingProblem;
use tracksuit_trackers::{
    HeaderError, MAX_SKIPPED_LINE_BYTES, MAX_TIME_GAP_SECS, ReadMode, RowError, TrackerLogError,
    TrackerLogReader, TrackerRole, TrackerSample,
};

const HEADER: &str = "# tracksuit tracker log v1\n\
# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed, metres\n\
time_s,role,px,py,pz,qx,qy,qz,qw\n";

/// Line number of the first data row after [`HEADER`].
const FIRST_ROW_LINE: usize = 4;

/// A log of `rows` head rows at 90 Hz from t = 0, with `replace` rows swapped in by index.
fn log_with(rows: usize, replace: &[(usize, &str)]) -> String {
    let mut text = String::from(HEADER);
    for i in 0..rows {
        match replace.iter().find(|(at, _)| *at == i) {
            Some((_, row)) => text.push_str(row),
            None => text.push_str(&format!("{:.6},head,0,1.6,0,0,0,0,1", i as f64 / 90.0)),
        }
        text.push('\n');
    }
    text
}

struct Outcome {
    samples: Vec<TrackerSample>,
    skipped: u64,
    reasons: Vec<String>,
    range: Option<(f64, f64)>,
}

fn read_lenient(text: &str) -> Outcome {
    let mut reader =
        TrackerLogReader::from_reader(text.as_bytes(), "wild.csv", ReadMode::Lenient).unwrap();
    let samples = reader.by_ref().collect::<Result<Vec<_>, _>>().unwrap();
    Outcome {
        samples,
        skipped: reader.skipped_rows(),
        reasons: reader
            .skip_reasons()
            .iter()
            .map(|e| e.to_string())
            .collect(),
        range: reader.time_range_secs(),
    }
}

fn strict_error(text: &str) -> TrackerLogError {
    let reader =
        TrackerLogReader::from_reader(text.as_bytes(), "wild.csv", ReadMode::Strict).unwrap();
    match reader.collect::<Result<Vec<_>, _>>() {
        Err(err) => err,
        Ok(samples) => panic!("expected an error, read {} samples", samples.len()),
    }
}

#[test]
fn wild_timestamps_are_refused_with_their_line() {
    let wild = [
        ("1e300,head,0,1.6,0,0,0,0,1", "1e300 s is outside"),
        (
            "1000000.5,head,0,1.6,0,0,0,0,1",
            "rows more than 30 s apart",
        ),
        ("1e12,head,0,1.6,0,0,0,0,1", "1e12 s is outside"),
        ("-5e9,head,0,1.6,0,0,0,0,1", "rows more than 30 s apart"),
    ];
    for (row, needle) in wild {
        let text = log_with(100, &[(50, row)]);
        let err = strict_error(&text);
        let message = err.to_string();
        assert_eq!(err.line(), Some(FIRST_ROW_LINE + 50), "{message}");
        assert!(message.contains(needle), "{message}");
        assert!(message.len() < 200, "a recognisable number: {message}");

        let read = read_lenient(&text);
        assert_eq!(read.samples.len(), 99, "only the wild row is lost: {row}");
        assert_eq!(read.skipped, 1);
        assert!(
            read.reasons[0].starts_with("wild.csv:54: "),
            "{:?}",
            read.reasons
        );
        let (first, last) = read.range.unwrap();
        assert_eq!(first, 0.0);
        assert!((last - 99.0 / 90.0).abs() < 1e-6);
    }
}

#[test]
fn a_wild_first_row_is_the_one_dropped_in_lenient_mode() {
    for at in [0, 1, 3] {
        let text = log_with(100, &[(at, "1000000,head,0,1.6,0,0,0,0,1")]);
        let read = read_lenient(&text);
        assert_eq!(read.samples.len(), 99, "wild row {at}");
        assert_eq!(read.skipped, 1);
        assert!(read.samples.iter().all(|s| s.time_secs < 2.0));
    }
    // Fewer rows than the look-ahead: still anchored on the agreeing ones.
    let read = read_lenient(&log_with(3, &[(0, "500,head,0,1.6,0,0,0,0,1")]));
    assert_eq!((read.samples.len(), read.skipped), (2, 1));
}

#[test]
fn a_one_hour_gap_is_refused_not_filled() {
    let mut text = log_with(90, &[]);
    for i in 0..90 {
        text.push_str(&format!(
            "{:.6},head,0,1.6,0,0,0,0,1\n",
            3600.0 + i as f64 / 90.0
        ));
    }
    let message = strict_error(&text).to_string();
    assert!(
        message.starts_with("wild.csv:94: time 3600 s is 3599."),
        "{message}"
    );
    assert!(
        message.contains(&format!("{MAX_TIME_GAP_SECS} s apart")),
        "{message}"
    );

    let read = read_lenient(&text);
    assert_eq!(read.samples.len(), 90);
    assert_eq!(read.skipped, 90);
    assert!(read.range.unwrap().1 < 1.0);
}

/// Hostile corpus `csv/036_time_backwards_one_row.csv`: a row whose time goes back is an
/// error with its line in strict mode, and dropped and counted in lenient mode.
#[test]
fn a_row_going_back_in_time_is_refused_or_dropped() {
    let text = log_with(20, &[(10, "0.000000,head,0,1.6,0,0,0,0,1")]);
    let err = strict_error(&text);
    assert_eq!(err.line(), Some(FIRST_ROW_LINE + 10), "{err}");
    assert!(
        err.to_string()
            .ends_with("time 0 s is before the previous head row's 0.1 s: each tracker's rows must be in time order"),
        "{err}"
    );
    let read = read_lenient(&text);
    assert_eq!((read.samples.len(), read.skipped), (19, 1));
    assert!(
        read.reasons[0].contains("rows must be in time order"),
        "{:?}",
        read.reasons
    );
    let times: Vec<f64> = read.samples.iter().map(|s| s.time_secs).collect();
    assert!(times.is_sorted(), "{times:?}");
}

/// Hostile corpus `csv/037_time_backwards_all.csv`: in reverse order only the first row (the
/// latest time) is kept in lenient mode; rows of one instant stay fine.
#[test]
fn rows_in_reverse_order_are_refused_and_equal_times_kept() {
    let rows: Vec<String> = (0..20)
        .rev()
        .map(|i| format!("{:.6},head,0,1.6,0,0,0,0,1", i as f64 / 90.0))
        .collect();
    let text = format!("{HEADER}{}\n", rows.join("\n"));
    assert_eq!(strict_error(&text).line(), Some(FIRST_ROW_LINE + 1));
    let read = read_lenient(&text);
    assert_eq!((read.samples.len(), read.skipped), (1, 19));

    let one_instant = TrackerRole::ALL
        .map(|role| format!("0.500000,{},0,1,0,0,0,0,1", role.name()))
        .join("\n");
    let text = format!("{HEADER}{one_instant}\n");
    let reader =
        TrackerLogReader::from_reader(text.as_bytes(), "instant.csv", ReadMode::Strict).unwrap();
    assert_eq!(reader.collect::<Result<Vec<_>, _>>().unwrap().len(), 6);
}

#[test]
fn the_whole_span_is_bounded() {
    let mut text = String::from(HEADER);
    let rows = (25.0 * 3600.0 / 20.0) as usize;
    for i in 0..rows {
        text.push_str(&format!("{},head,0,1.6,0,0,0,0,1\n", i * 20));
    }
    let message = strict_error(&text).to_string();
    assert!(
        message.contains("makes the log span more than 86400 s"),
        "{message}"
    );
    let read = read_lenient(&text);
    assert_eq!(read.samples.len(), 24 * 3600 / 20 + 1);
    assert_eq!(read.skipped, (rows - read.samples.len()) as u64);
}

fn within_a_second<T>(what: &str, run: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = run();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{what} took {:?}",
        start.elapsed()
    );
    out
}

#[test]
fn endless_input_ends_with_an_error() {
    let zeros = BufReader::new(io::repeat(0));
    let err = within_a_second("/dev/zero", || {
        TrackerLogReader::from_reader(zeros, "/dev/zero", ReadMode::Lenient).err()
    });
    assert!(
        matches!(
            err,
            Some(TrackerLogError::Header {
                line: 1,
                kind: HeaderError::Encoding(TextEncodingProblem::Binary),
                ..
            })
        ),
        "{err:?}"
    );

    for mode in [ReadMode::Strict, ReadMode::Lenient] {
        let endless = BufReader::new(HEADER.as_bytes().chain(io::repeat(b'7')));
        let result: Vec<_> = within_a_second("an endless line", || {
            TrackerLogReader::from_reader(endless, "endless", mode)
                .unwrap()
                .collect()
        });
        let [Err(err)] = result.as_slice() else {
            panic!("{mode:?}: expected one error, got {} items", result.len());
        };
        assert_eq!(err.line(), Some(FIRST_ROW_LINE));
        match mode {
            ReadMode::Strict => assert!(
                matches!(
                    err,
                    TrackerLogError::Row {
                        kind: RowError::LineTooLong { .. },
                        ..
                    }
                ),
                "{err}"
            ),
            ReadMode::Lenient => assert!(
                matches!(err, TrackerLogError::RunawayLine { limit, .. } if *limit == MAX_SKIPPED_LINE_BYTES),
                "{err}"
            ),
        }
        assert!(err.to_string().contains("is longer than"), "{err}");
    }
}

#[test]
fn terminal_escapes_in_a_log_are_not_echoed() {
    let text = log_with(3, &[(1, "0.1,\x1b]0;PWNED\x07\x1b[2J,0,1.6,0,0,0,0,1")]);
    let message = strict_error(&text).to_string();
    assert!(
        !message.contains('\x1b') && !message.contains('\x07'),
        "{message:?}"
    );
    assert!(message.contains("\\x1b]0;PWNED\\x07\\x1b[2J"), "{message}");
    let read = read_lenient(&text);
    assert!(
        read.reasons
            .iter()
            .all(|r| !r.chars().any(char::is_control)),
        "{:?}",
        read.reasons
    );

    let bad_header = "\x1b[2J# tracksuit tracker log v1\n";
    let message =
        TrackerLogReader::from_reader(bad_header.as_bytes(), "a\x1bb.csv", ReadMode::Strict)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
    assert!(message.starts_with("a\\x1bb.csv:1: "), "{message}");
    assert!(!message.chars().any(char::is_control), "{message:?}");

    let not_utf8 = b"# tracksuit tracker log v1\n\x1b[31m\xff\n";
    let message = TrackerLogReader::from_reader(&not_utf8[..], "x", ReadMode::Strict)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert_eq!(message, "x:2: line is not valid UTF-8: '\\x1b[31m\\xff'");
}

#[test]
fn implausible_positions_are_refused() {
    for row in [
        "0.5,head,1e30,1.6,0,0,0,0,1",
        "0.5,head,0,1.6,-10001,0,0,0,1",
    ] {
        let text = log_with(90, &[(45, row)]);
        let message = strict_error(&text).to_string();
        assert!(message.starts_with("wild.csv:49: column 'p"), "{message}");
        assert!(
            message.contains("beyond the accepted ±10000 m"),
            "{message}"
        );
        assert!(
            !message.contains("00000001"),
            "a recognisable number: {message}"
        );
        let read = read_lenient(&text);
        assert_eq!((read.samples.len(), read.skipped), (89, 1));
    }
    // Centimetres are converted before the check: 1e6 cm is exactly 10 km.
    let cm = HEADER.replace("position=m", "position=cm");
    let ok = format!("{cm}0,head,1e6,0,0,0,0,0,1\n");
    assert!(
        TrackerLogReader::from_reader(ok.as_bytes(), "cm", ReadMode::Strict)
            .unwrap()
            .all(|r| r.is_ok())
    );
}

fn header_kind(bytes: &[u8]) -> HeaderError {
    match TrackerLogReader::from_reader(bytes, "enc.csv", ReadMode::Lenient) {
        Err(TrackerLogError::Header { kind, line: 1, .. }) => kind,
        Err(other) => panic!("expected a header error on line 1, got {other}"),
        Ok(_) => panic!("expected a header error"),
    }
}

fn utf16(text: &str, big_endian: bool, bom: bool) -> Vec<u8> {
    let mut out = Vec::new();
    if bom {
        out.extend_from_slice(if big_endian {
            &[0xfe, 0xff]
        } else {
            &[0xff, 0xfe]
        });
    }
    for unit in text.encode_utf16() {
        out.extend_from_slice(&if big_endian {
            unit.to_be_bytes()
        } else {
            unit.to_le_bytes()
        });
    }
    out
}

#[test]
fn encodings_are_named() {
    let with_bom = format!("\u{feff}{}", log_with(2, &[]));
    let read = read_lenient(&with_bom);
    assert_eq!((read.samples.len(), read.skipped), (2, 0));

    let text = log_with(2, &[]);
    for (big_endian, bom, order) in [
        (false, true, "little-endian"),
        (true, true, "big-endian"),
        (false, false, "little-endian"),
        (true, false, "big-endian"),
    ] {
        let kind = header_kind(&utf16(&text, big_endian, bom));
        assert_eq!(
            kind,
            HeaderError::Encoding(TextEncodingProblem::Utf16 { byte_order: order })
        );
        assert!(kind.to_string().contains("the file is UTF-16"), "{kind}");
        assert!(kind.to_string().contains("save it as UTF-8"), "{kind}");
    }

    let classic_mac = text.replace('\n', "\r");
    let kind = header_kind(classic_mac.as_bytes());
    assert_eq!(
        kind,
        HeaderError::Encoding(TextEncodingProblem::CrOnlyLineEndings)
    );
    assert!(
        kind.to_string()
            .contains("lines end with CR only (classic Mac)")
    );
    let long_mac = log_with(500, &[]).replace('\n', "\r");
    assert_eq!(
        header_kind(long_mac.as_bytes()),
        HeaderError::Encoding(TextEncodingProblem::CrOnlyLineEndings)
    );

    let crlf = text.replace('\n', "\r\n");
    assert_eq!(read_lenient(&crlf).samples.len(), 2);
}

#[test]
fn a_log_without_valid_rows_says_so() {
    let mut text = String::from(HEADER);
    text.push_str("0,nose,0,0,0,0,0,0,1\nbad row\n");
    let mut reader =
        TrackerLogReader::from_reader(text.as_bytes(), "none.csv", ReadMode::Lenient).unwrap();
    assert_eq!(reader.by_ref().count(), 0);
    assert_eq!(reader.time_range_secs(), None);
    assert_eq!(reader.accepted_rows(), 0);
    assert_eq!(reader.skipped_rows(), 2);

    let (first, last) = read_lenient(&log_with(5, &[])).range.unwrap();
    assert_eq!(first, 0.0);
    assert!((last - 4.0 / 90.0).abs() < 1e-6);
}
