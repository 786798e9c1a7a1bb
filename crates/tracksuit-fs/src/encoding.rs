//! Recognising bytes that are not UTF-8 text with LF or CRLF line endings, to say so plainly:
//! one sniffing rule for every text reader (BVH, tracker logs, calibration JSON).

use std::fmt;

/// How much of the start of a file is looked at for NUL bytes (as `git` and `diff` do).
pub const SNIFF_BYTES: usize = 8000;

/// The UTF-8 byte-order mark, accepted and dropped at the start of a text file.
const UTF8_BOM: &[u8] = b"\xef\xbb\xbf";

/// Why bytes are not UTF-8 text with LF or CRLF line endings; displays as the message a user
/// sees (each reader wraps it in its own error, which names the file and line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextEncodingProblem {
    /// A UTF-16 byte-order mark, or NUL-interleaved text.
    Utf16 {
        /// `"little-endian"` or `"big-endian"`.
        byte_order: &'static str,
    },
    /// NUL bytes that are not UTF-16 text.
    Binary,
    /// The first line holds a carriage return followed by more text (classic Mac endings).
    CrOnlyLineEndings,
}

impl fmt::Display for TextEncodingProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Utf16 { byte_order } => {
                write!(f, "the file is UTF-16 ({byte_order}): save it as UTF-8")
            }
            Self::Binary => f.write_str("the file holds NUL bytes: it is binary, not text"),
            Self::CrOnlyLineEndings => f.write_str(
                "lines end with CR only (classic Mac): save the file with LF or CRLF line endings",
            ),
        }
    }
}

impl std::error::Error for TextEncodingProblem {}

/// `bytes` without a leading UTF-8 byte-order mark.
pub fn strip_utf8_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes)
}

/// What is wrong with the encoding of text that starts with `head` (a UTF-8 BOM already
/// stripped): a UTF-16 byte-order mark or NUL-interleaved UTF-16, NUL bytes in the first
/// [`SNIFF_BYTES`] (binary), or a CR followed by more text on the first line (CR-only endings).
/// `None` for anything else, UTF-8 or not (the reader decides about the rest).
pub fn sniff(head: &[u8]) -> Option<TextEncodingProblem> {
    let head = head.get(..SNIFF_BYTES).unwrap_or(head);
    match head {
        [0xff, 0xfe, ..] => return Some(utf16("little-endian")),
        [0xfe, 0xff, ..] => return Some(utf16("big-endian")),
        _ => {}
    }
    if head.contains(&0) {
        return Some(match head {
            [first, 0, ..] if *first != 0 => utf16("little-endian"),
            [0, second, ..] if *second != 0 => utf16("big-endian"),
            _ => TextEncodingProblem::Binary,
        });
    }
    let first_line = head.split(|&byte| byte == b'\n').next().unwrap_or_default();
    let text_after_cr = first_line
        .iter()
        .position(|&byte| byte == b'\r')
        .is_some_and(|at| first_line.len() > at + 1);
    text_after_cr.then_some(TextEncodingProblem::CrOnlyLineEndings)
}

fn utf16(byte_order: &'static str) -> TextEncodingProblem {
    TextEncodingProblem::Utf16 { byte_order }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_utf16_binary_and_cr_only() {
        assert_eq!(sniff(b"\xff\xfeH\0"), Some(utf16("little-endian")));
        assert_eq!(sniff(b"\xfe\xff\0H"), Some(utf16("big-endian")));
        assert_eq!(sniff(b"H\0I\0"), Some(utf16("little-endian")));
        assert_eq!(sniff(b"\0H\0I"), Some(utf16("big-endian")));
        assert_eq!(sniff(&[0; 100]), Some(TextEncodingProblem::Binary));
        assert_eq!(
            sniff(b"HIERARCHY\rROOT a"),
            Some(TextEncodingProblem::CrOnlyLineEndings)
        );
    }

    #[test]
    fn accepts_lf_crlf_and_a_late_cr() {
        assert_eq!(sniff(b"HIERARCHY\r\nROOT a\r\n"), None);
        assert_eq!(sniff(b"HIERARCHY\nROOT a\rb\n"), None);
        assert_eq!(sniff(b"# tracksuit tracker log v1\r"), None);
        assert_eq!(sniff(b"{\"version\": 1}"), None);
        assert_eq!(sniff(b""), None);
        let mut late_nul = vec![b'a'; SNIFF_BYTES];
        late_nul.push(0);
        assert_eq!(sniff(&late_nul), None, "only the head is looked at");
    }

    #[test]
    fn messages_name_the_problem() {
        assert_eq!(
            utf16("big-endian").to_string(),
            "the file is UTF-16 (big-endian): save it as UTF-8"
        );
        assert!(TextEncodingProblem::Binary.to_string().contains("binary"));
        assert!(
            TextEncodingProblem::CrOnlyLineEndings
                .to_string()
                .contains("lines end with CR only (classic Mac)")
        );
    }

    #[test]
    fn utf8_bom_is_dropped() {
        assert_eq!(strip_utf8_bom(b"\xef\xbb\xbf# x"), b"# x");
        assert_eq!(strip_utf8_bom(b"# x"), b"# x");
    }
}
