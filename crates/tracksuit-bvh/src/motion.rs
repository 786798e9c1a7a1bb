//! [`MotionParser`]: the `MOTION` section of BVH text (header and frame lines).

use std::str::Lines;

use crate::error::{BvhError, ParseErrorKind};
use crate::limits::{MAX_FRAME_TIME_SECS, MAX_FRAMES, MAX_TOKEN_BYTES, MIN_FRAME_TIME_SECS};
use crate::parse::{bounded, parse_finite_f32};

/// The parsed `MOTION` section.
pub(crate) struct Motion {
    /// Seconds per frame.
    pub(crate) frame_time_secs: f32,
    /// Number of frames.
    pub(crate) frame_count: usize,
    /// `frame_count * channel_count` values, row-major.
    pub(crate) values: Vec<f32>,
}

/// Reads the lines after `MOTION`: `Frames:`, `Frame Time:`, then one line per frame.
pub(crate) struct MotionParser<'a> {
    /// Lines not yet read.
    lines: Lines<'a>,
    /// 1-based number of the last line read.
    line_number: usize,
    /// File name for error messages.
    source_name: &'a str,
    /// Length of the whole text, an upper bound for sizing `values`.
    text_len: usize,
}

impl<'a> MotionParser<'a> {
    /// A parser for `lines`, which follow line `line_number` of a text of `text_len` bytes.
    pub(crate) fn new(
        lines: Lines<'a>,
        line_number: usize,
        source_name: &'a str,
        text_len: usize,
    ) -> Self {
        MotionParser {
            lines,
            line_number,
            source_name,
            text_len,
        }
    }

    /// Parses the header and `channel_count` values per frame line.
    pub(crate) fn parse(mut self, channel_count: usize) -> Result<Motion, BvhError> {
        let frame_count = self.read_frame_count()?;
        let frame_time_secs = self.read_frame_time()?;
        let values = self.read_frames(frame_count, channel_count)?;
        self.expect_only_blank_lines(frame_count)?;
        Ok(Motion {
            frame_time_secs,
            frame_count,
            values,
        })
    }

    /// A parse error at the last line read.
    fn error(&self, kind: ParseErrorKind) -> BvhError {
        BvhError::Parse {
            source_name: self.source_name.to_owned(),
            line: self.line_number.max(1),
            kind,
        }
    }

    /// The next line that holds more than whitespace.
    fn next_non_blank(&mut self) -> Option<&'a str> {
        for line in self.lines.by_ref() {
            self.line_number += 1;
            if !line.trim_ascii().is_empty() {
                return Some(line);
            }
        }
        None
    }

    /// The value after `label:` on the next non-blank line, whitespace anywhere ignored.
    fn header_value(&mut self, label: &'static str) -> Result<String, BvhError> {
        let Some(line) = self.next_non_blank() else {
            return Err(self.error(ParseErrorKind::TruncatedMotionHeader { expected: label }));
        };
        if line.len() > MAX_TOKEN_BYTES {
            return Err(self.error(ParseErrorKind::Unexpected {
                expected: label,
                found: bounded(line.trim_ascii()),
            }));
        }
        let compact: String = line.split_ascii_whitespace().collect();
        let key: String = label.split_ascii_whitespace().collect();
        match compact.get(..key.len()) {
            Some(prefix) if prefix.eq_ignore_ascii_case(&key) => {
                Ok(compact.get(key.len()..).unwrap_or("").to_owned())
            }
            _ => Err(self.error(ParseErrorKind::Unexpected {
                expected: label,
                found: bounded(line.trim_ascii()),
            })),
        }
    }

    /// Reads `Frames: N`, at most [`MAX_FRAMES`].
    fn read_frame_count(&mut self) -> Result<usize, BvhError> {
        let value = self.header_value("Frames:")?;
        let Ok(found) = value.parse::<u64>() else {
            return Err(self.error(ParseErrorKind::BadNumber { token: value }));
        };
        match usize::try_from(found) {
            Ok(count) if found <= MAX_FRAMES => Ok(count),
            _ => Err(self.error(ParseErrorKind::TooManyFrames { found })),
        }
    }

    /// Reads `Frame Time: t`, within [`MIN_FRAME_TIME_SECS`] ..= [`MAX_FRAME_TIME_SECS`].
    fn read_frame_time(&mut self) -> Result<f32, BvhError> {
        let value = self.header_value("Frame Time:")?;
        let seconds = match value.parse::<f64>() {
            Ok(seconds) if seconds.is_finite() => seconds,
            Ok(_) => return Err(self.error(ParseErrorKind::NonFinite { token: value })),
            Err(_) => return Err(self.error(ParseErrorKind::BadNumber { token: value })),
        };
        if !(MIN_FRAME_TIME_SECS..=MAX_FRAME_TIME_SECS).contains(&seconds) {
            return Err(self.error(ParseErrorKind::BadFrameTime { value: seconds }));
        }
        Ok(seconds as f32)
    }

    /// Reads `frame_count` non-blank lines of `channel_count` values each.
    fn read_frames(
        &mut self,
        frame_count: usize,
        channel_count: usize,
    ) -> Result<Vec<f32>, BvhError> {
        if channel_count == 0 {
            return Ok(Vec::new());
        }
        // Every value takes at least two bytes ("0 "), so this bounds a lying `Frames:`.
        let capacity = frame_count
            .saturating_mul(channel_count)
            .min(self.text_len / 2 + channel_count);
        let mut values = Vec::with_capacity(capacity);
        for found in 0..frame_count {
            let Some(line) = self.next_non_blank() else {
                return Err(self.error(ParseErrorKind::MissingFrames {
                    expected: frame_count,
                    found,
                }));
            };
            self.read_frame_line(line, channel_count, &mut values)?;
        }
        Ok(values)
    }

    /// Appends the values of one frame line, which must hold exactly `channel_count`.
    fn read_frame_line(
        &self,
        line: &str,
        channel_count: usize,
        values: &mut Vec<f32>,
    ) -> Result<(), BvhError> {
        let mut tokens = line.split_ascii_whitespace();
        let mut found = 0;
        for token in tokens.by_ref().take(channel_count) {
            values.push(parse_finite_f32(token).map_err(|kind| self.error(kind))?);
            found += 1;
        }
        // Extra values are counted, not parsed or kept.
        let found = found + tokens.count();
        if found != channel_count {
            return Err(self.error(ParseErrorKind::WrongValueCount {
                expected: channel_count,
                found,
            }));
        }
        Ok(())
    }

    /// Checks that no frame lines follow the last one.
    fn expect_only_blank_lines(&mut self, frame_count: usize) -> Result<(), BvhError> {
        match self.next_non_blank() {
            Some(_) => Err(self.error(ParseErrorKind::ExtraFrames {
                expected: frame_count,
            })),
            None => Ok(()),
        }
    }
}
