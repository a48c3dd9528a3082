//! Gradescope's autograder results.json.

use super::text::verdict_word;
use crate::check::{CheckReport, Verdict};
use crate::fmt::fmt_num;

/// Gradescope's autograder results.json for a report.
pub fn gradescope(r: &CheckReport) -> serde_json::Value {
    let tests: Vec<serde_json::Value> = r
        .answers
        .iter()
        .map(|a| {
            serde_json::json!({
                "name": a.name,
                "score": a.score,
                "max_score": a.max_score,
                "status": if a.verdict == Verdict::Correct { "passed" } else { "failed" },
                "output": format!("{}: {}", verdict_word(a.verdict), a.feedback),
            })
        })
        .collect();
    serde_json::json!({
        "score": r.score,
        "output": format!("{} of {} points", fmt_num(r.score), fmt_num(r.max_score)),
        "tests": tests,
    })
}
