//! Numbers as the report and the messages print them.

/// Formats a number for messages: up to 10 significant digits.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    if v.abs() >= 1e-4 && v.abs() < 1e9 {
        let s = format!(
            "{:.*}",
            (9 - v.abs().log10().floor() as i64).max(0) as usize,
            v
        );
        if s.contains('.') {
            let s = s.trim_end_matches('0').trim_end_matches('.');
            return s.to_string();
        }
        return s;
    }
    format!("{v:.9e}")
}

/// Quotes what a user wrote for a message: at most about 80 characters around byte offset `at`
/// (with `…` where it is cut), control characters escaped, so that a huge or hostile input is
/// never echoed whole.
pub(crate) fn excerpt(s: &str, at: usize) -> String {
    const WIDTH: usize = 80;
    let chars: Vec<(usize, char)> = s.char_indices().collect();
    let pos = chars
        .iter()
        .position(|(i, _)| *i >= at)
        .unwrap_or(chars.len());
    let start = pos.saturating_sub(WIDTH / 2);
    let end = (start + WIDTH).min(chars.len());
    let start = end.saturating_sub(WIDTH).min(start);
    let mut out = String::new();
    if start > 0 {
        out.push('…');
    }
    for &(_, c) in &chars[start..end] {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    if end < chars.len() {
        out.push('…');
    }
    out
}

/// `a` + `sep` + `b` without the formatting machinery (a model of 10⁴ bodies builds ~10⁵ such
/// labels and paths).
pub(crate) fn joined(a: &str, sep: char, b: &str) -> String {
    let mut s = String::with_capacity(a.len() + sep.len_utf8() + b.len());
    s.push_str(a);
    s.push(sep);
    s.push_str(b);
    s
}

/// `list[i]`, a path into the file, without the formatting machinery.
pub(crate) fn indexed(list: &str, i: usize) -> String {
    let mut digits = [0u8; 20];
    let mut k = digits.len();
    let mut v = i;
    loop {
        k -= 1;
        // a decimal digit: v % 10 < 10
        digits[k] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    let mut s = String::with_capacity(list.len() + 2 + digits.len() - k);
    s.push_str(list);
    s.push('[');
    for &d in &digits[k..] {
        s.push(char::from(d));
    }
    s.push(']');
    s
}

#[cfg(test)]
mod tests {
    use super::{excerpt, indexed, joined};

    #[test]
    fn excerpts_are_short_and_escaped() {
        assert_eq!(excerpt("l/2", 0), "l/2");
        let deep = "(".repeat(100_000);
        let e = excerpt(&deep, 50_000);
        assert!(e.chars().count() <= 82, "{}", e.len());
        assert!(e.starts_with('…') && e.ends_with('…'));
        assert_eq!(excerpt("a\u{1b}[2Jb", 0), "a\\u{1b}[2Jb");
        // near the end the window ends at the end
        let long = "x".repeat(200) + "+";
        assert!(excerpt(&long, 200).ends_with('+'));
    }

    #[test]
    fn paths_and_labels_are_what_format_would_write() {
        for i in [0usize, 7, 10, 99, 12345, usize::MAX] {
            assert_eq!(indexed("bodies", i), format!("bodies[{i}]"));
        }
        assert_eq!(joined("bodies[3]", '.', "length"), "bodies[3].length");
        assert_eq!(joined("lïnk", '.', "start"), "lïnk.start");
    }
}
