//! PrairieLearn's external-grader results.json.
//!
//! PrairieLearn reads the file only when the grader exits 0, refuses one over 1 MiB, needs
//! `score` a finite number in [0, 1] when `gradable`, shows `format_errors` in its error box,
//! and hides every test's points when one test lacks `points`/`max_points`: every test here
//! has both, and the file is bounded (see [`MAX_RESULTS`]).

use crate::check::{verdict_word, CheckReport, Verdict};
use crate::error::quoted_list;
use crate::fmt::fmt_num;

/// The largest results file written, in bytes (PrairieLearn refuses more than 1 MiB).
pub const MAX_RESULTS: usize = 1024 * 1024 - 4096;

/// PrairieLearn's external-grader results.json for a report.
pub fn prairielearn(r: &CheckReport) -> serde_json::Value {
    let invalid: Vec<&crate::check::AnswerResult> = r
        .answers
        .iter()
        .filter(|a| a.verdict == Verdict::Invalid)
        .collect();
    let gradable = invalid.is_empty();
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
    let mut format_errors: Vec<String> = invalid
        .iter()
        .map(|a| format!("{}: {}", a.name, a.feedback))
        .collect();
    format_errors.extend(r.notes.iter().cloned());
    let score = if r.max_score > 0.0 && r.score.is_finite() {
        (r.score / r.max_score).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut message = if gradable {
        format!("{} of {} points", fmt_num(r.score), fmt_num(r.max_score))
    } else {
        format!(
            "not gradable: fix {}",
            quoted_list(invalid.iter().map(|a| a.name.as_str()))
        )
    };
    for e in &r.extra {
        message.push_str(&format!("\n{}: {}", e.name, e.feedback));
    }
    let mut v = serde_json::json!({
        "succeeded": true,
        "gradable": gradable,
        "score": score,
        "message": message,
        "tests": tests,
    });
    if !format_errors.is_empty() {
        v["format_errors"] = serde_json::json!(format_errors);
    }
    bounded(v)
}

/// The results cut to [`MAX_RESULTS`] bytes: the messages shortened, never the points.
fn bounded(mut v: serde_json::Value) -> serde_json::Value {
    let size = |v: &serde_json::Value| v.to_string().len();
    if size(&v) <= MAX_RESULTS {
        return v;
    }
    let cut = |s: &mut serde_json::Value, n: usize| {
        if let Some(t) = s.as_str() {
            if t.chars().count() > n {
                *s = serde_json::json!(format!("{}…", t.chars().take(n).collect::<String>()));
            }
        }
    };
    for n in [2000, 200, 20] {
        cut(&mut v["message"], n);
        if let Some(tests) = v["tests"].as_array_mut() {
            for t in tests {
                cut(&mut t["message"], n);
                cut(&mut t["name"], n.min(80));
            }
        }
        if let Some(errs) = v["format_errors"].as_array_mut() {
            errs.truncate(50);
            for e in errs {
                cut(e, n);
            }
        }
        if size(&v) <= MAX_RESULTS {
            return v;
        }
    }
    v
}
