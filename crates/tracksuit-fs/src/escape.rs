//! Text from outside (file contents, names, arguments) made safe to print: every control
//! character (C0, DEL, C1) and every Unicode bidirectional override becomes a visible escape,
//! so a hostile file cannot send terminal escape sequences or reorder a message when an error
//! quotes it. Use [`escaped`] wherever a message quotes input.

use std::fmt::{self, Write};

/// Quoted text with its control characters escaped (`\n`, `\t`, `\r`, `\0`, `\x1b`, `\u{202e}`);
/// a backslash is kept as it is. Display it with `{}`.
#[derive(Debug, Clone, Copy)]
pub struct Escaped<'a>(pub &'a str);

/// `text` with its control characters escaped, for quoting in a message.
pub fn escaped(text: &str) -> String {
    Escaped(text).to_string()
}

/// Bytes that may not be UTF-8 (a line of a binary file), with invalid bytes as `\xNN` and
/// control characters escaped as in [`escaped`].
pub fn escaped_bytes(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len());
    for chunk in bytes.utf8_chunks() {
        // Writing to a String cannot fail.
        let _ = write!(out, "{}", Escaped(chunk.valid()));
        for byte in chunk.invalid() {
            let _ = write!(out, "\\x{byte:02x}");
        }
    }
    out
}

/// Whether `c` would be escaped by [`Escaped`].
pub fn needs_escape(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

impl fmt::Display for Escaped<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            match c {
                '\n' => f.write_str("\\n")?,
                '\r' => f.write_str("\\r")?,
                '\t' => f.write_str("\\t")?,
                '\0' => f.write_str("\\0")?,
                c if needs_escape(c) && (c as u32) < 0x100 => write!(f, "\\x{:02x}", c as u32)?,
                c if needs_escape(c) => write!(f, "\\u{{{:x}}}", c as u32)?,
                c => f.write_char(c)?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_escapes_become_visible() {
        assert_eq!(
            escaped("\x1b]0;PWNED\x07\x1b[2J"),
            "\\x1b]0;PWNED\\x07\\x1b[2J"
        );
        assert_eq!(escaped("a\tb\r\n\0"), "a\\tb\\r\\n\\0");
        assert_eq!(escaped("\u{9b}x\u{7f}"), "\\x9bx\\x7f");
        assert_eq!(escaped("abc\u{202e}def"), "abc\\u{202e}def");
    }

    #[test]
    fn ordinary_text_is_unchanged() {
        assert_eq!(
            escaped("left_wrist 1.5 Hüfte \\ é"),
            "left_wrist 1.5 Hüfte \\ é"
        );
    }

    #[test]
    fn invalid_bytes_are_hex() {
        assert_eq!(escaped_bytes(b"ok\xff\xfe\x1b"), "ok\\xff\\xfe\\x1b");
    }
}
