//! [`TokenCursor`]: whitespace-separated tokens of BVH text, with line numbers.

use std::str::{Lines, SplitAsciiWhitespace};

/// Walks the tokens of a text line by line, tracking the 1-based line number.
///
/// Accepts `\n` and `\r\n` line endings and any ASCII whitespace between tokens.
pub(crate) struct TokenCursor<'a> {
    /// Lines not yet started.
    lines: Lines<'a>,
    /// 1-based number of the line `current` comes from (0 before the first line).
    line_number: usize,
    /// Tokens left on the current line.
    current: SplitAsciiWhitespace<'a>,
}

impl<'a> TokenCursor<'a> {
    /// A cursor at the start of `text`.
    pub(crate) fn new(text: &'a str) -> Self {
        TokenCursor {
            lines: text.lines(),
            line_number: 0,
            current: "".split_ascii_whitespace(),
        }
    }

    /// 1-based number of the line of the last token returned (or the last line, at the end).
    pub(crate) fn line_number(&self) -> usize {
        self.line_number.max(1)
    }

    /// The next token, moving to later lines as needed; `None` at the end of the text.
    pub(crate) fn next_token(&mut self) -> Option<&'a str> {
        loop {
            if let Some(token) = self.current.next() {
                return Some(token);
            }
            let line = self.lines.next()?;
            self.line_number += 1;
            self.current = line.split_ascii_whitespace();
        }
    }

    /// The tokens left on the current line; the cursor moves on to the next line.
    pub(crate) fn rest_of_line(&mut self) -> SplitAsciiWhitespace<'a> {
        std::mem::replace(&mut self.current, "".split_ascii_whitespace())
    }

    /// The lines after the current one, with the number of the current line.
    pub(crate) fn into_remaining_lines(self) -> (Lines<'a>, usize) {
        (self.lines, self.line_number)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_lines_across_crlf_tabs_and_blank_lines() {
        let mut cursor = TokenCursor::new("A b\r\n\r\n\tc  d \n\ne");
        assert_eq!(cursor.next_token(), Some("A"));
        assert_eq!(cursor.line_number(), 1);
        assert_eq!(cursor.rest_of_line().collect::<Vec<_>>(), ["b"]);
        assert_eq!(cursor.next_token(), Some("c"));
        assert_eq!(cursor.line_number(), 3);
        assert_eq!(cursor.next_token(), Some("d"));
        assert_eq!(cursor.next_token(), Some("e"));
        assert_eq!(cursor.line_number(), 5);
        assert_eq!(cursor.next_token(), None);
        assert_eq!(cursor.line_number(), 5);
    }
}
