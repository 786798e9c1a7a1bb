//! Recognising BVH bytes that are not UTF-8 text with LF or CRLF endings, to say so plainly.

use crate::error::ParseErrorKind;

/// How much of the start of a file is looked at for NUL bytes (as `git` and `diff` do).
pub(crate) const SNIFF_BYTES: usize = 8000;

/// What is wrong with the encoding of bytes that start with `head`: a UTF-16 byte-order mark
/// or NUL-interleaved UTF-16, NUL bytes (binary), or CR-only line endings.
pub(crate) fn sniff(head: &[u8]) -> Option<ParseErrorKind> {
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
            _ => ParseErrorKind::Binary,
        });
    }
    let first_line = head.split(|&byte| byte == b'\n').next().unwrap_or_default();
    let text_after_cr = first_line
        .iter()
        .position(|&byte| byte == b'\r')
        .is_some_and(|at| first_line.len() > at + 1);
    text_after_cr.then_some(ParseErrorKind::CrOnlyLineEndings)
}

fn utf16(byte_order: &'static str) -> ParseErrorKind {
    ParseErrorKind::Utf16 { byte_order }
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
        assert_eq!(sniff(&[0; 100]), Some(ParseErrorKind::Binary));
        assert_eq!(
            sniff(b"HIERARCHY\rROOT a"),
            Some(ParseErrorKind::CrOnlyLineEndings)
        );
        assert_eq!(sniff(b"HIERARCHY\r\nROOT a\r\n"), None);
        assert_eq!(sniff(b"HIERARCHY\nROOT a\rb\n"), None);
    }
}
