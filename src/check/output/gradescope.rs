//! Gradescope's autograder results.json.
//!
//! Gradescope reads `score` (here at the top level and on every scored test), `output`,
//! `tests[]` (`name`, `score`, `max_score`, `status`, `output`, `visibility`), and the
//! top-level `visibility` and `stdout_visibility`. It has no "not gradable" state: an invalid
//! answer scores 0 and its test says what to fix.

use crate::check::{verdict_word, CheckReport, Verdict};
use crate::fmt::fmt_num;
use crate::format::{GradescopeOptions, Visibility};

fn vis(v: Visibility) -> &'static str {
    match v {
        Visibility::Hidden => "hidden",
        Visibility::AfterDueDate => "after_due_date",
        Visibility::AfterPublished => "after_published",
        Visibility::Visible => "visible",
    }
}

/// Gradescope's autograder results.json for a report, with the exercise's visibility options.
pub fn gradescope(r: &CheckReport, options: &GradescopeOptions) -> serde_json::Value {
    let mut tests: Vec<serde_json::Value> = Vec::new();
    for a in &r.answers {
        tests.push(serde_json::json!({
            "name": a.name,
            "score": a.score,
            "max_score": a.max_score,
            "status": if a.verdict == Verdict::Correct { "passed" } else { "failed" },
            "output": format!("{}: {}", verdict_word(a.verdict), a.feedback),
        }));
        if let Some(ce) = &a.counterexample {
            let at: Vec<String> = ce
                .parameters
                .iter()
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect();
            tests.push(serde_json::json!({
                "name": format!("{}: counterexample", a.name),
                "status": "failed",
                "output": format!(
                    "at {} the right value is {}, yours is {}",
                    at.join(", "),
                    fmt_num(ce.expected),
                    fmt_num(ce.got)
                ),
                "visibility": vis(options.counterexamples.unwrap_or(Visibility::Visible)),
            }));
        }
    }
    let mut output = format!("{} of {} points", fmt_num(r.score), fmt_num(r.max_score));
    for e in &r.extra {
        output.push_str(&format!("\n{}: {}", e.name, e.feedback));
    }
    for n in &r.notes {
        output.push_str(&format!("\nnote: {n}"));
    }
    serde_json::json!({
        "score": r.score,
        "output": output,
        "visibility": vis(options.visibility.unwrap_or(Visibility::Visible)),
        "stdout_visibility": vis(options.stdout_visibility.unwrap_or(Visibility::Hidden)),
        "tests": tests,
    })
}
