//! Recognising a first line that is not UTF-8 text with LF or CRLF endings, to say so plainly.

use crate::error::HeaderError;

/// The UTF-8 byte-order mark, accepted and dropped at the start of a log.
const UTF8_BOM: &[u8] = b"\xef\xbb\xbf";

/// `line` without a leading UTF-8 byte-order mark.
pub(crate) fn strip_utf8_bom(line: &[u8]) -> &[u8] {
    line.strip_prefix(UTF8_BOM).unwrap_or(line)
}

/// What is wrong with the encoding of a log whose first line (or its start) is `line`, if it
/// is UTF-16, binary or has classic-Mac CR-only line endings.
pub(crate) fn sniff_first_line(line: &[u8]) -> Option<HeaderError> {
    match line {
        [0xff, 0xfe, ..] => return Some(utf16("little-endian")),
        [0xfe, 0xff, ..] => return Some(utf16("big-endian")),
        _ => {}
    }
    if line.contains(&0) {
        return Some(match line {
            [first, 0, ..] if *first != 0 => utf16("little-endian"),
            [0, second, ..] if *second != 0 => utf16("big-endian"),
            _ => HeaderError::Binary,
        });
    }
    let text_after_cr = line
        .iter()
        .position(|&byte| byte == b'\r')
        .is_some_and(|at| line.len() > at + 1);
    text_after_cr.then_some(HeaderError::CrOnlyLineEndings)
}

fn utf16(byte_order: &'static str) -> HeaderError {
    HeaderError::Utf16 { byte_order }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_utf16_binary_and_cr_only() {
        assert_eq!(
            sniff_first_line(b"\xff\xfe#\0 \0"),
            Some(utf16("little-endian"))
        );
        assert_eq!(
            sniff_first_line(b"\xfe\xff\0#\0 "),
            Some(utf16("big-endian"))
        );
        assert_eq!(sniff_first_line(b"#\0 \0t\0"), Some(utf16("little-endian")));
        assert_eq!(sniff_first_line(b"\0#\0 \0t"), Some(utf16("big-endian")));
        assert_eq!(sniff_first_line(&[0; 64]), Some(HeaderError::Binary));
        assert_eq!(
            sniff_first_line(b"# tracksuit tracker log v1\r# units: x"),
            Some(HeaderError::CrOnlyLineEndings)
        );
        assert_eq!(sniff_first_line(b"# tracksuit tracker log v1\r"), None);
        assert_eq!(sniff_first_line(b"# tracksuit tracker log v1"), None);
    }

    #[test]
    fn utf8_bom_is_dropped() {
        assert_eq!(strip_utf8_bom(b"\xef\xbb\xbf# x"), b"# x");
        assert_eq!(strip_utf8_bom(b"# x"), b"# x");
    }
}
