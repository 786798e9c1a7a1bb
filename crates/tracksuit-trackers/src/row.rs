//! Parsing and formatting of one tracker log data row.

use std::fmt::Write as _;

use glam::{Quat, Vec3};

use crate::error::{RowError, shorten};
use crate::limits::{MAX_ABS_TIME_SECS, MAX_POSITION_M};
use crate::units::COLUMNS;
use crate::{TrackerPose, TrackerRole, TrackerSample};

/// Squared quaternion length below which a rotation is rejected as zero.
const MIN_QUAT_LENGTH_SQUARED: f32 = 1e-12;

/// Parses one data row (already stripped of its line ending).
///
/// `position_to_m` scales file positions to metres. Checks every bound that needs only the
/// row itself (absolute time, position magnitude); gap and span need the rows before.
pub(crate) fn parse_row(line: &str, position_to_m: f32) -> Result<TrackerSample, RowError> {
    let fields = split_fields(line)?;
    let [time, role, px, py, pz, qx, qy, qz, qw] = fields;
    let time_secs = parse_time(time)?;
    let role = TrackerRole::from_name(role).ok_or_else(|| RowError::UnknownRole {
        name: shorten(role),
    })?;
    let pos_world = Vec3::new(
        parse_position(px, 2, position_to_m)?,
        parse_position(py, 3, position_to_m)?,
        parse_position(pz, 4, position_to_m)?,
    );
    let quat = Quat::from_xyzw(
        parse_f32(qx, 5)?,
        parse_f32(qy, 6)?,
        parse_f32(qz, 7)?,
        parse_f32(qw, 8)?,
    );
    let rot_world = normalize_quat(quat)?;
    Ok(TrackerSample::new(
        time_secs,
        role,
        TrackerPose::new(pos_world, rot_world),
    ))
}

/// Appends one data row for `sample` (with trailing newline) to `out`.
pub(crate) fn format_row(sample: &TrackerSample, out: &mut String) {
    let p = sample.pose.pos_world;
    let q = sample.pose.rot_world;
    // Writing into a String cannot fail.
    let _ = writeln!(
        out,
        "{:.6},{},{:.6},{:.6},{:.6},{:.7},{:.7},{:.7},{:.7}",
        sample.time_secs,
        sample.role.name(),
        p.x,
        p.y,
        p.z,
        q.x,
        q.y,
        q.z,
        q.w
    );
}

/// Splits a row into exactly nine trimmed fields.
fn split_fields(line: &str) -> Result<[&str; 9], RowError> {
    let mut fields = [""; 9];
    let mut found = 0;
    for field in line.split(',') {
        if let Some(slot) = fields.get_mut(found) {
            *slot = field.trim();
        }
        found += 1;
    }
    if found == fields.len() {
        Ok(fields)
    } else {
        Err(RowError::ColumnCount { found })
    }
}

fn column_name(column: usize) -> &'static str {
    COLUMNS.get(column).copied().unwrap_or("?")
}

/// A number that parses and is finite (`f32` or `f64`).
trait FiniteNumber: std::str::FromStr + Copy {
    fn finite(self) -> bool;
}

impl FiniteNumber for f32 {
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl FiniteNumber for f64 {
    fn finite(self) -> bool {
        self.is_finite()
    }
}

fn parse_finite<T: FiniteNumber>(text: &str, column: usize) -> Result<T, RowError> {
    let value: T = text.parse().map_err(|_| RowError::BadNumber {
        column: column_name(column),
        text: shorten(text),
    })?;
    if value.finite() {
        Ok(value)
    } else {
        Err(RowError::NonFinite {
            column: column_name(column),
            text: shorten(text),
        })
    }
}

/// The time column, finite and within [`MAX_ABS_TIME_SECS`].
fn parse_time(text: &str) -> Result<f64, RowError> {
    let time_secs: f64 = parse_finite(text, 0)?;
    if time_secs.abs() <= MAX_ABS_TIME_SECS {
        Ok(time_secs)
    } else {
        Err(RowError::TimeOutOfRange {
            time_secs,
            limit_secs: MAX_ABS_TIME_SECS,
        })
    }
}

/// A position column in metres, within [`MAX_POSITION_M`].
fn parse_position(text: &str, column: usize, position_to_m: f32) -> Result<f32, RowError> {
    let position_m = parse_f32(text, column)? * position_to_m;
    if position_m.abs() <= MAX_POSITION_M {
        Ok(position_m)
    } else {
        Err(RowError::PositionOutOfRange {
            column: column_name(column),
            position_m,
            limit_m: MAX_POSITION_M,
        })
    }
}

fn parse_f32(text: &str, column: usize) -> Result<f32, RowError> {
    parse_finite(text, column)
}

/// Normalises a finite quaternion, rejecting (near-)zero length.
fn normalize_quat(quat: Quat) -> Result<Quat, RowError> {
    let length_squared = quat.length_squared();
    if length_squared.is_finite() && length_squared > MIN_QUAT_LENGTH_SQUARED {
        Ok(quat * length_squared.sqrt().recip())
    } else {
        Err(RowError::BadQuaternion)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_normalises() {
        let sample = parse_row("1.5,left_ankle,0.1,0.2,0.3,0,0,0,2", 1.0).unwrap();
        assert_eq!(sample.time_secs, 1.5);
        assert_eq!(sample.role, TrackerRole::LeftAnkle);
        assert_eq!(sample.pose.pos_world, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(sample.pose.rot_world, Quat::IDENTITY);
    }

    #[test]
    fn scales_positions() {
        let sample = parse_row("0, head , 10, 160, -5, 0, 0, 0, 1", 0.01).unwrap();
        assert!((sample.pose.pos_world - Vec3::new(0.1, 1.6, -0.05)).length() < 1e-6);
    }

    #[test]
    fn reports_row_problems() {
        let cases = [
            ("0,head,0,0,0,0,0,1", RowError::ColumnCount { found: 8 }),
            (
                "0,head,0,0,0,0,0,0,1,7",
                RowError::ColumnCount { found: 10 },
            ),
            (
                "0,hand,0,0,0,0,0,0,1",
                RowError::UnknownRole {
                    name: "hand".into(),
                },
            ),
            (
                "0,head,x,0,0,0,0,0,1",
                RowError::BadNumber {
                    column: "px",
                    text: "x".into(),
                },
            ),
            (
                "NaN,head,0,0,0,0,0,0,1",
                RowError::NonFinite {
                    column: "time_s",
                    text: "NaN".into(),
                },
            ),
            (
                "0,head,0,0,inf,0,0,0,1",
                RowError::NonFinite {
                    column: "pz",
                    text: "inf".into(),
                },
            ),
            ("0,head,0,0,0,0,0,0,0", RowError::BadQuaternion),
            (
                "1e300,head,0,0,0,0,0,0,1",
                RowError::TimeOutOfRange {
                    time_secs: 1e300,
                    limit_secs: MAX_ABS_TIME_SECS,
                },
            ),
            (
                "0,head,0,1e30,0,0,0,0,1",
                RowError::PositionOutOfRange {
                    column: "py",
                    position_m: 1e30,
                    limit_m: MAX_POSITION_M,
                },
            ),
            (
                "0,\x1b]0;PWNED\x07,0,0,0,0,0,0,1",
                RowError::UnknownRole {
                    name: "\\x1b]0;PWNED\\x07".into(),
                },
            ),
            ("0,head,0,0,0,3e38,3e38,0,0", RowError::BadQuaternion),
        ];
        for (line, expected) in cases {
            assert_eq!(parse_row(line, 1.0), Err(expected), "{line}");
        }
    }

    #[test]
    fn formats_with_fixed_precision() {
        let pose = TrackerPose::new(Vec3::new(0.0123, 1.6123, -0.0456), Quat::IDENTITY);
        let mut out = String::new();
        format_row(&TrackerSample::new(0.25, TrackerRole::Head, pose), &mut out);
        assert_eq!(
            out,
            "0.250000,head,0.012300,1.612300,-0.045600,0.0000000,0.0000000,0.0000000,1.0000000\n"
        );
    }
}
