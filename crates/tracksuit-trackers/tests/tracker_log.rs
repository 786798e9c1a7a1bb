//! Reading and writing tracker log files.

use std::io::{self, BufReader, Read};

use glam::{Quat, Vec3};
use tracksuit_trackers::{
    HeaderError, ReadMode, RowError, TrackerLogError, TrackerLogReader, TrackerLogWriter,
    TrackerPose, TrackerRole, TrackerSample,
};

const HEADER: &str = "# tracksuit tracker log v1\n\
# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed, metres\n\
time_s,role,px,py,pz,qx,qy,qz,qw\n";

fn synthetic_samples(instants: usize) -> Vec<TrackerSample> {
    let mut out = Vec::new();
    for i in 0..instants {
        let t = 12.5 + i as f64 / 90.0;
        for role in TrackerRole::ALL {
            let k = role.index() as f32;
            let pos = Vec3::new(0.1 * k + t as f32 * 0.37, 1.0 + 0.01 * k, -0.5 * t as f32);
            let axis = Vec3::new(0.3, 1.0, 0.2 * k).normalize();
            let rot = Quat::from_axis_angle(axis, 0.7 * t as f32 + k);
            out.push(TrackerSample::new(t, role, TrackerPose::new(pos, rot)));
        }
    }
    out
}

fn read_all(text: &str, mode: ReadMode) -> Result<Vec<TrackerSample>, TrackerLogError> {
    TrackerLogReader::from_reader(text.as_bytes(), "session.csv", mode)?.collect()
}

fn assert_close(read: &[TrackerSample], written: &[TrackerSample]) {
    assert_eq!(read.len(), written.len());
    for (a, b) in read.iter().zip(written) {
        assert_eq!(a.role, b.role);
        assert!(
            (a.time_secs - b.time_secs).abs() <= 5e-7,
            "time {} vs {}",
            a.time_secs,
            b.time_secs
        );
        assert!((a.pose.pos_world - b.pose.pos_world).abs().max_element() <= 1e-6);
        let q = if a.pose.rot_world.dot(b.pose.rot_world) < 0.0 {
            -a.pose.rot_world
        } else {
            a.pose.rot_world
        };
        assert!(
            (q - b.pose.rot_world).length() <= 1e-6,
            "{q:?} vs {:?}",
            b.pose.rot_world
        );
    }
}

#[test]
fn round_trip_in_memory() -> Result<(), TrackerLogError> {
    let samples = synthetic_samples(200);
    let mut bytes = Vec::new();
    let mut writer = TrackerLogWriter::from_writer(&mut bytes)?;
    for sample in &samples {
        writer.write_sample(sample)?;
    }
    assert_eq!(writer.rows_written(), samples.len() as u64);
    writer.finish()?;
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.starts_with(HEADER));
    let read = read_all(&text, ReadMode::Strict)?;
    assert_close(&read, &samples);
    Ok(())
}

#[test]
fn round_trip_through_file_is_atomic() -> Result<(), Box<dyn std::error::Error>> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("session.csv");
    let samples = synthetic_samples(50);
    let mut writer = TrackerLogWriter::create(&path)?;
    for sample in &samples {
        writer.write_sample(sample)?;
    }
    assert!(!path.exists(), "target must not appear before finish");
    writer.finish()?;
    let read: Vec<_> =
        TrackerLogReader::open(&path, ReadMode::Strict)?.collect::<Result<_, _>>()?;
    assert_close(&read, &samples);
    assert_eq!(
        std::fs::read_dir(dir.path())?.count(),
        1,
        "no temporary files left"
    );
    Ok(())
}

#[test]
fn dropped_writer_leaves_no_file_and_keeps_old_one() -> Result<(), Box<dyn std::error::Error>> {
    let dir = tempfile::tempdir()?;
    let fresh = dir.path().join("fresh.csv");
    let mut writer = TrackerLogWriter::create(&fresh)?;
    writer.write_sample(&synthetic_samples(1)[0])?;
    drop(writer);
    assert!(!fresh.exists());

    let existing = dir.path().join("existing.csv");
    std::fs::write(&existing, "old contents")?;
    let mut writer = TrackerLogWriter::create(&existing)?;
    writer.write_sample(&synthetic_samples(1)[0])?;
    drop(writer);
    assert_eq!(std::fs::read_to_string(&existing)?, "old contents");
    assert_eq!(std::fs::read_dir(dir.path())?.count(), 1);
    Ok(())
}

#[test]
fn writer_rejects_non_finite_samples() -> Result<(), TrackerLogError> {
    let mut writer = TrackerLogWriter::from_writer(io::sink())?;
    let mut sample = synthetic_samples(1)[0];
    sample.pose.pos_world.y = f32::NAN;
    let err = writer.write_sample(&sample).unwrap_err();
    assert!(matches!(
        err,
        TrackerLogError::NonFiniteSample {
            role: TrackerRole::Head,
            ..
        }
    ));
    assert_eq!(writer.rows_written(), 0);
    Ok(())
}

#[test]
fn strict_errors_carry_source_and_line() {
    let text = format!("{HEADER}0.0,head,0,1.6,0,0,0,0,1\n# a comment\n0.1,head,0,1.6,0,0,0\n");
    let err = read_all(&text, ReadMode::Strict).unwrap_err();
    assert_eq!(
        err.to_string(),
        "session.csv:6: expected 9 columns, found 7"
    );
    assert_eq!(err.line(), Some(6));
}

#[test]
fn strict_mode_rejects_each_kind_of_bad_row() {
    let rows = [
        ("0,hand,0,0,0,0,0,0,1", "unknown tracker role 'hand'"),
        ("0,head,0,abc,0,0,0,0,1", "column 'py': cannot parse 'abc'"),
        (
            "0,head,0,0,0,NaN,0,0,1",
            "column 'qx': value 'NaN' is not finite",
        ),
        ("0,head,0,0,0,0,0,0,0", "rotation quaternion"),
        ("inf,head,0,0,0,0,0,0,1", "column 'time_s'"),
    ];
    for (row, needle) in rows {
        let err = read_all(&format!("{HEADER}{row}\n"), ReadMode::Strict).unwrap_err();
        let message = err.to_string();
        assert!(message.starts_with("session.csv:4: "), "{message}");
        assert!(message.contains(needle), "{message}");
    }
}

#[test]
fn strict_mode_stops_after_the_first_error() {
    let text = format!("{HEADER}0,head,0,0,0,0,0,0,1\nbad\n1,head,0,0,0,0,0,0,1\n");
    let items: Vec<_> = TrackerLogReader::from_reader(text.as_bytes(), "s", ReadMode::Strict)
        .map(|r| r.collect::<Vec<_>>())
        .unwrap_or_default();
    assert_eq!(items.len(), 2);
    assert!(items[0].is_ok());
    assert!(items[1].is_err());
}

#[test]
fn lenient_mode_skips_and_counts_bad_rows() -> Result<(), TrackerLogError> {
    let mut text = String::from(HEADER);
    text.push_str("0.0,head,0,1.6,0,0,0,0,1\n");
    for i in 0..12 {
        text.push_str(&format!("0.{i},head,0,1.6\n"));
    }
    text.push_str("0.5,nose,0,0,0,0,0,0,1\n");
    text.push_str("1.0,pelvis,0,1.0,0,0,0,0,1\n");
    let mut reader =
        TrackerLogReader::from_reader(text.as_bytes(), "session.csv", ReadMode::Lenient)?;
    let samples: Vec<_> = reader.by_ref().collect::<Result<_, _>>()?;
    assert_eq!(samples.len(), 2);
    assert_eq!(samples[1].role, TrackerRole::Pelvis);
    assert_eq!(reader.skipped_rows(), 13);
    assert_eq!(
        reader.skip_reasons().len(),
        tracksuit_trackers::MAX_SKIP_REASONS
    );
    assert_eq!(
        reader.skip_reasons()[0].to_string(),
        "session.csv:5: expected 9 columns, found 4"
    );
    let summary = reader.skip_summary().unwrap_or_default();
    assert!(
        summary.contains("skipped 13 malformed, implausible or out-of-order row(s)"),
        "{summary}"
    );
    Ok(())
}

#[test]
fn roles_may_interleave_but_each_keeps_time_order() -> Result<(), TrackerLogError> {
    let text = format!(
        "{HEADER}1.0,head,0,0,0,0,0,0,1\n0.5,pelvis,0,0,0,0,0,0,1\n0.5,pelvis,0,0,0,0,0,0,1\n1.0,pelvis,0,0,0,0,0,0,1\n0.7,head,0,0,0,0,0,0,1\n"
    );
    let err = read_all(&text, ReadMode::Strict).expect_err("head goes back from 1 s to 0.7 s");
    assert_eq!(err.line(), Some(8), "{err}");
    let times: Vec<f64> = read_all(&text, ReadMode::Lenient)?
        .iter()
        .map(|s| s.time_secs)
        .collect();
    assert_eq!(times, [1.0, 0.5, 0.5, 1.0]);
    Ok(())
}

#[test]
fn tolerates_crlf_blank_lines_comments_and_spaces() -> Result<(), TrackerLogError> {
    let text = "# tracksuit tracker log v1\r\n# recorded by a test\r\n\r\n# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed\r\n\
time_s, role, px, py, pz, qx, qy, qz, qw\r\n\r\n0.0, head, 1, 2, 3, 0, 0, 0, 1\r\n# gap\r\n0.1,pelvis,1,2,3,0,0,0,1";
    let samples = read_all(text, ReadMode::Strict)?;
    assert_eq!(samples.len(), 2);
    assert_eq!(samples[0].pose.pos_world, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(samples[1].role, TrackerRole::Pelvis);
    Ok(())
}

#[test]
fn quaternions_are_normalised_on_read() -> Result<(), TrackerLogError> {
    let samples = read_all(&format!("{HEADER}0,head,0,0,0,0,3,0,4\n"), ReadMode::Strict)?;
    let q = samples[0].pose.rot_world;
    assert!((q - Quat::from_xyzw(0.0, 0.6, 0.0, 0.8)).length() < 1e-6);
    Ok(())
}

#[test]
fn centimetre_logs_are_scaled_to_metres() -> Result<(), TrackerLogError> {
    let text = "# tracksuit tracker log v1\n# units: time=s position=cm rotation=quaternion(xyzw) frame=+Y-up right-handed\n\
time_s,role,px,py,pz,qx,qy,qz,qw\n0,head,10,160,-5,0,0,0,1\n";
    let samples = read_all(text, ReadMode::Strict)?;
    assert!((samples[0].pose.pos_world - Vec3::new(0.1, 1.6, -0.05)).length() < 1e-6);
    Ok(())
}

fn header_error(text: &str) -> (usize, HeaderError, String) {
    match TrackerLogReader::from_reader(text.as_bytes(), "session.csv", ReadMode::Lenient) {
        Err(err @ TrackerLogError::Header { .. }) => {
            let message = err.to_string();
            match err {
                TrackerLogError::Header { line, kind, .. } => (line, kind, message),
                _ => unreachable!(),
            }
        }
        Err(other) => panic!("expected a header error, got {other}"),
        Ok(_) => panic!("expected a header error for {text:?}"),
    }
}

#[test]
fn header_problems_are_reported_on_their_line() {
    let units = "# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed\n";
    let columns = "time_s,role,px,py,pz,qx,qy,qz,qw\n";
    let (line, kind, _) = header_error("");
    assert_eq!((line, kind), (1, HeaderError::UnexpectedEnd));
    let (line, kind, _) = header_error(columns);
    assert_eq!(line, 1);
    assert!(matches!(kind, HeaderError::MissingFormatLine { .. }));
    let (line, kind, _) = header_error("# tracksuit tracker log v2\n");
    assert_eq!(
        (line, kind),
        (1, HeaderError::UnsupportedVersion { found: "v2".into() })
    );
    let (line, kind, _) = header_error(&format!("# tracksuit tracker log v1\n# note\n{columns}"));
    assert_eq!((line, kind), (3, HeaderError::MissingUnits));
    let (line, kind, message) = header_error(&format!(
        "# tracksuit tracker log v1\n# units: time=s position=ft rotation=quaternion(xyzw) frame=+Y-up right-handed\n{columns}"
    ));
    assert_eq!(line, 2);
    assert!(matches!(kind, HeaderError::BadUnits { .. }));
    assert!(
        message.starts_with("session.csv:2: bad units line: unsupported position unit 'ft'"),
        "{message}"
    );
    let (line, kind, _) = header_error(&format!(
        "# tracksuit tracker log v1\n{units}{units}{columns}"
    ));
    assert_eq!((line, kind), (3, HeaderError::DuplicateUnits));
    let (line, kind, _) = header_error(&format!(
        "# tracksuit tracker log v1\n{units}0,head,0,0,0,0,0,0,1\n"
    ));
    assert_eq!(line, 3);
    assert!(matches!(kind, HeaderError::BadColumnHeader { .. }));
    let (line, kind, _) = header_error(&format!("# tracksuit tracker log v1\n{units}"));
    assert_eq!((line, kind), (2, HeaderError::UnexpectedEnd));
}

#[test]
fn header_only_log_has_no_samples() -> Result<(), TrackerLogError> {
    assert!(read_all(HEADER, ReadMode::Strict)?.is_empty());
    Ok(())
}

#[test]
fn overlong_and_non_utf8_lines_are_row_errors() -> Result<(), TrackerLogError> {
    let mut bytes = HEADER.as_bytes().to_vec();
    bytes.extend_from_slice(&vec![b'7'; 100_000]);
    bytes.extend_from_slice(b"\n0,head,0,0,0,0,0,0,1\n");
    bytes.extend_from_slice(b"0,he\xffd,0,0,0,0,0,0,1\n1,head,0,0,0,0,0,0,1\n");

    let strict: Vec<_> =
        TrackerLogReader::from_reader(bytes.as_slice(), "big.csv", ReadMode::Strict)?.collect();
    assert!(matches!(
        strict.as_slice(),
        [Err(TrackerLogError::Row {
            line: 4,
            kind: RowError::LineTooLong { .. },
            ..
        })]
    ));

    let mut lenient =
        TrackerLogReader::from_reader(bytes.as_slice(), "big.csv", ReadMode::Lenient)?;
    let samples: Vec<_> = lenient.by_ref().collect::<Result<_, _>>()?;
    assert_eq!(samples.len(), 2);
    assert_eq!(lenient.skipped_rows(), 2);
    assert!(matches!(
        lenient.skip_reasons()[1],
        TrackerLogError::Row {
            line: 6,
            kind: RowError::NotUtf8,
            ..
        }
    ));
    Ok(())
}

#[test]
fn open_reports_missing_file() {
    let err = TrackerLogReader::open("/nonexistent/dir/session.csv", ReadMode::Strict).err();
    let message = err.map(|e| e.to_string()).unwrap_or_default();
    assert!(
        message.starts_with("/nonexistent/dir/session.csv: cannot open tracker log"),
        "{message}"
    );
}

/// Generates a long log lazily, so reading it proves the reader streams.
struct LazyLog {
    rows_left: usize,
    row_index: usize,
    pending: Vec<u8>,
    offset: usize,
}

impl Read for LazyLog {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        if self.offset == self.pending.len() {
            if self.rows_left == 0 {
                return Ok(0);
            }
            self.rows_left -= 1;
            let role = TrackerRole::ALL[self.row_index % 6];
            let t = (self.row_index / 6) as f64 / 90.0;
            self.pending = format!("{t:.6},{role},0.1,1.2,0.3,0,0,0,1\n").into_bytes();
            self.offset = 0;
            self.row_index += 1;
        }
        let n = out.len().min(self.pending.len() - self.offset);
        out[..n].copy_from_slice(&self.pending[self.offset..self.offset + n]);
        self.offset += n;
        Ok(n)
    }
}

#[test]
fn streams_a_long_generated_log() -> Result<(), TrackerLogError> {
    let rows = 300_000;
    let log = LazyLog {
        rows_left: rows,
        row_index: 0,
        pending: HEADER.as_bytes().to_vec(),
        offset: 0,
    };
    let reader = TrackerLogReader::from_reader(BufReader::new(log), "lazy", ReadMode::Strict)?;
    let mut count = 0;
    let mut last_time = 0.0;
    for sample in reader {
        last_time = sample?.time_secs;
        count += 1;
    }
    assert_eq!(count, rows);
    assert!((last_time - ((rows - 1) / 6) as f64 / 90.0).abs() < 1e-6);
    Ok(())
}

/// The example in `docs/tracker-log.md`.
const DOC_EXAMPLE: &str = "# tracksuit tracker log v1\n\
# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed, metres\n\
time_s,role,px,py,pz,qx,qy,qz,qw\n\
0.000000,head,0.012300,1.612300,0.045600,0.0000000,0.0000000,0.0000000,1.0000000\n\
0.000000,pelvis,0.001000,0.981000,0.020000,0.0000000,0.0998334,0.0000000,0.9950042\n\
0.000412,left_wrist,-0.301000,1.102000,0.150000,0.0000000,0.0000000,0.0000000,1.0000000\n\
0.000390,right_wrist,0.299000,1.098000,0.148000,0.0000000,0.0000000,0.0000000,1.0000000\n\
0.000000,left_ankle,-0.100000,0.080000,0.000000,0.0000000,0.0000000,0.0000000,1.0000000\n\
0.000000,right_ankle,0.100000,0.080000,0.000000,0.0000000,0.0000000,0.0000000,1.0000000\n\
0.011111,head,0.012400,1.612200,0.045700,0.0000000,0.0017453,0.0000000,0.9999985\n\
# a comment may appear anywhere\n\
0.011111,pelvis,0.001100,0.981000,0.020100,0.0000000,0.0998334,0.0000000,0.9950042\n\
";

#[test]
fn documented_example_parses() -> Result<(), TrackerLogError> {
    let samples = read_all(DOC_EXAMPLE, ReadMode::Strict)?;
    assert_eq!(samples.len(), 8);
    assert_eq!(samples[2].role, TrackerRole::LeftWrist);
    assert!((samples[1].pose.rot_world.length() - 1.0).abs() < 1e-6);
    Ok(())
}
