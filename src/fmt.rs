//! Numbers as the report and the messages print them.

/// Formats a number for messages: up to 10 significant digits.
pub(crate) fn fmt_num(v: f64) -> String {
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
