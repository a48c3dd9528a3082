//! What one submission may cost, and what the checker echoes back: a grader runs untrusted
//! text, so every answer, name and line is bounded before it is graded, and every string shown
//! has its control characters escaped (a key holding terminal escapes must not clear the
//! grader's screen) and its length bounded (a platform refuses results over 1 MiB).

/// Most answers read from one submission; the rest are counted, not graded or echoed.
pub const MAX_ANSWERS: usize = 100;
/// Longest answer graded, in bytes (a formula of some 500 operations).
pub const MAX_ANSWER_LEN: usize = 1000;
/// Most answer bytes graded in one submission: bounds its time at the draws.
pub const MAX_SUBMISSION_BYTES: usize = 8 * 1024;
/// Longest name echoed in full, in characters.
pub const MAX_NAME_ECHO: usize = 80;
/// Longest answer echoed in full, in characters.
pub const MAX_ANSWER_ECHO: usize = 200;
/// Largest answers file read (`--answers`), in bytes.
pub const MAX_ANSWERS_FILE: usize = 1024 * 1024;

/// `s` with control characters escaped (`\u{1b}`), bidirectional overrides too, and cut to
/// `max` characters with "…".
pub fn sanitize(s: &str, max: usize) -> String {
    // printable ASCII short enough: nothing to do
    if s.len() <= max && s.bytes().all(|b| (0x20..0x7f).contains(&b)) {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len().min(4 * max));
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push('…');
            break;
        }
        if c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}') {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// A name as echoed: escaped, at most [`MAX_NAME_ECHO`] characters.
pub fn echo_name(s: &str) -> String {
    sanitize(s, MAX_NAME_ECHO)
}

/// An answer as echoed: escaped, at most [`MAX_ANSWER_ECHO`] characters.
pub fn echo_answer(s: &str) -> String {
    sanitize(s, MAX_ANSWER_ECHO)
}

/// Text without a leading UTF-8 byte-order mark (editors on Windows write one).
pub fn strip_bom(s: &str) -> &str {
    s.strip_prefix('\u{feff}').unwrap_or(s)
}

/// Why a bounded read failed.
#[derive(Debug)]
pub enum ReadFault {
    /// The input could not be read.
    Io(std::io::Error),
    /// It is longer than the limit.
    TooLarge,
    /// It is not UTF-8: the first invalid byte's place (from 1).
    NotUtf8(usize),
}

/// At most `limit` bytes of UTF-8 text from `input`, a leading byte-order mark dropped.
///
/// # Errors
/// A [`ReadFault`]: unreadable, longer than `limit`, or not UTF-8.
pub fn read_bounded(input: impl std::io::Read, limit: usize) -> Result<String, ReadFault> {
    use std::io::Read;
    let mut bytes = Vec::new();
    input
        .take(limit as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadFault::Io)?;
    if bytes.len() > limit {
        return Err(ReadFault::TooLarge);
    }
    let text = String::from_utf8(bytes)
        .map_err(|e| ReadFault::NotUtf8(e.utf8_error().valid_up_to() + 1))?;
    Ok(strip_bom(&text).to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_controls_and_cuts() {
        assert_eq!(sanitize("a\u{1b}[2Jb", 10), "a\\u{1b}[2Jb");
        assert_eq!(sanitize("x\u{202e}y", 10), "x\\u{202e}y");
        assert_eq!(sanitize("abcdef", 3), "abc…");
        assert_eq!(sanitize("θ = 30°", 10), "θ = 30°");
        assert_eq!(strip_bom("\u{feff}{}"), "{}");
    }
}
