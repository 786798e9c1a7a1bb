//! The tracker log format line, units line and column header.

use crate::error::{HeaderError, shorten};

/// First line of every v1 tracker log.
pub const FORMAT_LINE: &str = "# tracksuit tracker log v1";
/// Units line written by [`crate::TrackerLogWriter`].
pub const UNITS_LINE: &str =
    "# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed, metres";
/// Column header line.
pub const COLUMN_HEADER: &str = "time_s,role,px,py,pz,qx,qy,qz,qw";
/// Column names in order.
pub const COLUMNS: [&str; 9] = ["time_s", "role", "px", "py", "pz", "qx", "qy", "qz", "qw"];

const FORMAT_PREFIX: &str = "# tracksuit tracker log ";
const FRAME_VALUE: &str = "+Y-up right-handed";

/// Units declared by a log's `# units:` line, reduced to what the reader needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogUnits {
    /// Factor converting file positions to metres (1 for m, 0.01 for cm, 0.001 for mm).
    pub position_to_m: f32,
}

impl LogUnits {
    /// Parses the text after `units:` (e.g. `time=s position=m ...`).
    pub fn parse(text: &str) -> Result<Self, HeaderError> {
        let pairs = split_pairs(text)?;
        let mut seen = [false; 4];
        let mut position_to_m = 1.0;
        for (key, value) in &pairs {
            let slot = match key.as_str() {
                "time" => check_time(value).map(|()| 0),
                "position" => position_scale(value).map(|s| {
                    position_to_m = s;
                    1
                }),
                "rotation" => check_rotation(value).map(|()| 2),
                "frame" => check_frame(value).map(|()| 3),
                other => Err(bad(format!("unknown key '{}'", shorten(other)))),
            }?;
            if std::mem::replace(&mut seen[slot], true) {
                return Err(bad(format!("duplicate key '{key}'")));
            }
        }
        for (present, key) in seen.iter().zip(["time", "position", "rotation", "frame"]) {
            if !present {
                return Err(bad(format!("missing key '{key}'")));
            }
        }
        Ok(Self { position_to_m })
    }
}

/// Returns the content of a `# units:` comment line, if `line` is one.
pub(crate) fn units_payload(line: &str) -> Option<&str> {
    line.strip_prefix('#')?.trim_start().strip_prefix("units:")
}

/// Checks the first line of a log.
pub(crate) fn check_format_line(line: &str) -> Result<(), HeaderError> {
    if line == FORMAT_LINE {
        return Ok(());
    }
    match line.strip_prefix(FORMAT_PREFIX) {
        Some(version) => Err(HeaderError::UnsupportedVersion {
            found: shorten(version),
        }),
        None => Err(HeaderError::MissingFormatLine {
            found: shorten(line),
        }),
    }
}

/// Checks the column header line (fields may carry surrounding spaces).
pub(crate) fn check_column_header(line: &str) -> Result<(), HeaderError> {
    let mut fields = line.split(',').map(str::trim);
    let matches = COLUMNS.iter().all(|c| fields.next() == Some(*c)) && fields.next().is_none();
    if matches {
        Ok(())
    } else {
        Err(HeaderError::BadColumnHeader {
            found: shorten(line),
        })
    }
}

fn bad(reason: String) -> HeaderError {
    HeaderError::BadUnits { reason }
}

/// Splits `k=v k=v words...` into pairs; words without `=` extend the previous value.
fn split_pairs(text: &str) -> Result<Vec<(String, String)>, HeaderError> {
    let mut pairs: Vec<(String, String)> = Vec::new();
    for token in text.split_whitespace() {
        if let Some((key, value)) = token.split_once('=') {
            pairs.push((key.to_owned(), value.to_owned()));
        } else if let Some((_, value)) = pairs.last_mut() {
            value.push(' ');
            value.push_str(token);
        } else {
            return Err(bad(format!(
                "expected key=value, found '{}'",
                shorten(token)
            )));
        }
    }
    Ok(pairs)
}

fn check_time(value: &str) -> Result<(), HeaderError> {
    if value == "s" {
        Ok(())
    } else {
        Err(bad(format!(
            "unsupported time unit '{}' (expected s)",
            shorten(value)
        )))
    }
}

fn position_scale(value: &str) -> Result<f32, HeaderError> {
    match value {
        "m" => Ok(1.0),
        "cm" => Ok(0.01),
        "mm" => Ok(0.001),
        other => Err(bad(format!(
            "unsupported position unit '{}' (expected m, cm or mm)",
            shorten(other)
        ))),
    }
}

fn check_rotation(value: &str) -> Result<(), HeaderError> {
    if value == "quaternion(xyzw)" {
        Ok(())
    } else {
        Err(bad(format!(
            "unsupported rotation encoding '{}' (expected quaternion(xyzw))",
            shorten(value)
        )))
    }
}

/// The frame must be `+Y-up right-handed`; an informational `, ...` suffix is ignored.
fn check_frame(value: &str) -> Result<(), HeaderError> {
    let frame = value.split(',').next().unwrap_or_default().trim();
    if frame == FRAME_VALUE {
        Ok(())
    } else {
        Err(bad(format!(
            "unsupported frame '{}' (expected {FRAME_VALUE})",
            shorten(value)
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_units_line_parses_as_metres() {
        let payload = units_payload(UNITS_LINE).unwrap_or_default();
        assert_eq!(
            LogUnits::parse(payload),
            Ok(LogUnits { position_to_m: 1.0 })
        );
    }

    #[test]
    fn centimetres_and_millimetres_scale() {
        let cm = "time=s position=cm rotation=quaternion(xyzw) frame=+Y-up right-handed";
        assert_eq!(LogUnits::parse(cm).map(|u| u.position_to_m), Ok(0.01));
        let mm = "frame=+Y-up right-handed position=mm time=s rotation=quaternion(xyzw)";
        assert_eq!(LogUnits::parse(mm).map(|u| u.position_to_m), Ok(0.001));
    }

    #[test]
    fn bad_units_are_rejected() {
        let cases = [
            (
                "time=ms position=m rotation=quaternion(xyzw) frame=+Y-up right-handed",
                "time unit",
            ),
            (
                "time=s position=ft rotation=quaternion(xyzw) frame=+Y-up right-handed",
                "position unit",
            ),
            (
                "time=s position=m rotation=quaternion(wxyz) frame=+Y-up right-handed",
                "rotation",
            ),
            (
                "time=s position=m rotation=quaternion(xyzw) frame=+Z-up right-handed",
                "frame",
            ),
            (
                "time=s position=m rotation=quaternion(xyzw)",
                "missing key 'frame'",
            ),
            (
                "time=s time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed",
                "duplicate",
            ),
            (
                "time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed fps=90",
                "unknown key",
            ),
            ("metres", "expected key=value"),
        ];
        for (text, needle) in cases {
            let err = LogUnits::parse(text).map(|_| ()).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn format_line_versions() {
        assert!(check_format_line(FORMAT_LINE).is_ok());
        assert!(matches!(
            check_format_line("# tracksuit tracker log v2"),
            Err(HeaderError::UnsupportedVersion { .. })
        ));
        assert!(matches!(
            check_format_line("time_s,role"),
            Err(HeaderError::MissingFormatLine { .. })
        ));
    }

    #[test]
    fn column_header_tolerates_spaces_only() {
        assert!(check_column_header(COLUMN_HEADER).is_ok());
        assert!(check_column_header("time_s, role, px,py,pz,qx,qy,qz,qw").is_ok());
        assert!(check_column_header("time_s,role,px,py,pz,qw,qx,qy,qz").is_err());
        assert!(check_column_header("time_s,role,px,py,pz,qx,qy,qz,qw,extra").is_err());
    }
}
