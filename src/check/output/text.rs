//! The readable report of a graded submission.

use crate::check::{CheckReport, Verdict};
use crate::fmt::fmt_num;

pub(super) fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Correct => "correct",
        Verdict::Incorrect => "incorrect",
        Verdict::Invalid => "invalid",
    }
}

/// The text report.
pub fn text(r: &CheckReport) -> String {
    let mut o = String::new();
    for a in &r.answers {
        o.push_str(&format!(
            "{}: {} ({}/{})\n  {}\n",
            a.name,
            verdict_word(a.verdict),
            fmt_num(a.score),
            fmt_num(a.max_score),
            a.feedback
        ));
    }
    o.push_str(&format!(
        "score: {} of {}\n",
        fmt_num(r.score),
        fmt_num(r.max_score)
    ));
    let d = &r.draws;
    o.push_str(&format!(
        "formulas checked at {} random parameter draws",
        d.used
    ));
    if d.skipped > 0 {
        o.push_str(&format!(
            "; {} skipped ({})",
            d.skipped,
            d.reasons.join("; ")
        ));
    }
    o.push('\n');
    o
}
