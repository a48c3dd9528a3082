//! The readable report of a graded submission. Every string it echoes is already escaped
//! (names, answers and feedback carry no control characters).

use crate::check::{verdict_word, CheckReport};
use crate::fmt::fmt_num;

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
    for e in &r.extra {
        o.push_str(&format!("{}: not scored\n  {}\n", e.name, e.feedback));
    }
    for n in &r.notes {
        o.push_str(&format!("note: {n}\n"));
    }
    o.push_str(&format!(
        "score: {} of {}\n",
        fmt_num(r.score),
        fmt_num(r.max_score)
    ));
    let d = &r.draws;
    if d.used > 0 {
        o.push_str(&format!(
            "formulas graded at the file's parameters, {} corners of the ranges and {} random parameter draws",
            d.corners, d.used
        ));
        if d.skipped > 0 {
            o.push_str(&format!(
                "; {} skipped ({})",
                d.skipped,
                d.reasons.join("; ")
            ));
        }
        o.push('\n');
    }
    o
}
