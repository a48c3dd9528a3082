//! PrairieLearn's external-grader results.json.

use super::text::verdict_word;
use crate::check::{CheckReport, Verdict};
use crate::error::quoted_list;
use crate::fmt::fmt_num;

/// PrairieLearn's external-grader results.json for a report.
pub fn prairielearn(r: &CheckReport) -> serde_json::Value {
    let gradable = r.answers.iter().all(|a| a.verdict != Verdict::Invalid);
    let tests: Vec<serde_json::Value> = r
        .answers
        .iter()
        .map(|a| {
            serde_json::json!({
                "name": a.name,
                "points": a.score,
                "max_points": a.max_score,
                "message": format!("{}: {}", verdict_word(a.verdict), a.feedback),
            })
        })
        .collect();
    let invalid: Vec<&str> = r
        .answers
        .iter()
        .filter(|a| a.verdict == Verdict::Invalid)
        .map(|a| a.name.as_str())
        .collect();
    serde_json::json!({
        "succeeded": true,
        "gradable": gradable,
        "score": if r.max_score > 0.0 { r.score / r.max_score } else { 0.0 },
        "message": if gradable {
            format!("{} of {} points", fmt_num(r.score), fmt_num(r.max_score))
        } else {
            format!("not gradable: fix {}", quoted_list(invalid))
        },
        "tests": tests,
    })
}
