//! Batch grading: one submission per line (`{"id": …, "answers": {…}}`), graded with one
//! checker, with a summary of the verdicts per quantity. What an instructor runs to regrade a
//! class, or to test an exercise against a set of answers.

use super::{CheckReport, Checker, DrawInfo, Verdict};
use crate::error::{Error, ErrorKind};
use indexmap::IndexMap;
use serde::Serialize;
use std::io::BufRead;

/// The longest submission line read, in bytes; a longer one is reported, not graded.
pub const MAX_LINE: usize = 1024 * 1024;

/// One line of the submissions file: graded, or why not.
#[derive(Debug, Clone)]
pub struct BatchLine {
    /// The line number (from 1).
    pub line: usize,
    /// The submission's `id` (null when absent or unreadable).
    pub id: serde_json::Value,
    /// The graded submission, or why the line could not be graded.
    pub result: Result<CheckReport, String>,
}

/// How often each verdict was given for one quantity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct VerdictCounts {
    /// Right answers.
    pub correct: usize,
    /// Wrong answers.
    pub incorrect: usize,
    /// Answers that could not be graded.
    pub invalid: usize,
}

/// The summary of a batch.
#[derive(Debug, Clone, Serialize)]
pub struct BatchSummary {
    /// Non-empty lines.
    pub submissions: usize,
    /// Lines graded.
    pub graded: usize,
    /// Lines that were not (not JSON, no `answers` object…).
    pub not_graded: usize,
    /// Mean score over the graded submissions.
    pub mean_score: f64,
    /// Mean of the possible score over the graded submissions.
    pub max_score: f64,
    /// Verdict counts per quantity.
    pub quantities: IndexMap<String, VerdictCounts>,
    /// The draws formulas were checked at.
    pub draws: DrawInfo,
}

/// A graded batch.
#[derive(Debug, Clone)]
pub struct BatchReport {
    /// Every non-empty line, in order.
    pub lines: Vec<BatchLine>,
    /// The summary.
    pub summary: BatchSummary,
}

/// The answers of a submission: an object of name → a number or a string holding a formula.
///
/// # Errors
/// [`ErrorKind::Format`] for anything else; `path` names the place in messages.
pub fn answers_from_json(
    v: &serde_json::Value,
    path: &str,
) -> Result<IndexMap<String, String>, Error> {
    let obj = v.as_object().ok_or_else(|| {
        Error::new(
            ErrorKind::Format,
            path,
            "answers must be an object: {\"R\": \"F/(2*tan(theta))\"}",
        )
    })?;
    let mut out = IndexMap::new();
    for (k, a) in obj {
        let text = match a {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Number(n) => n.to_string(),
            _ => {
                return Err(Error::new(
                    ErrorKind::Format,
                    format!("{path}.{k}"),
                    "an answer is a number or a string holding a formula",
                ))
            }
        };
        out.insert(k.clone(), text);
    }
    Ok(out)
}

/// Grades one line: its id and the report, or why it cannot be graded.
fn grade_line(checker: &Checker, line: &str) -> (serde_json::Value, Result<CheckReport, String>) {
    let v: serde_json::Value = match serde_json::from_str(line) {
        Ok(v) => v,
        Err(e) => return (serde_json::Value::Null, Err(format!("not JSON: {e}"))),
    };
    let id = v.get("id").cloned().unwrap_or(serde_json::Value::Null);
    let Some(answers) = v.get("answers") else {
        return (id, Err("no \"answers\" object".to_string()));
    };
    match answers_from_json(answers, "answers") {
        Ok(a) => (id, Ok(checker.check(&a))),
        Err(e) => (id, Err(e.message)),
    }
}

/// Grades every submission read from `input` (`source` names it in messages).
///
/// # Errors
/// [`ErrorKind::Invalid`] when `input` cannot be read. A line that is not a submission is not
/// an error: it is reported in its [`BatchLine`] and counted as not graded.
pub fn grade_batch(
    checker: &Checker,
    mut input: impl BufRead,
    source: &str,
) -> Result<BatchReport, Error> {
    let mut lines = Vec::new();
    let mut counts: IndexMap<String, VerdictCounts> = IndexMap::new();
    let (mut total, mut max_total, mut graded) = (0.0, 0.0, 0usize);
    let mut buf = Vec::new();
    let mut number = 0usize;
    loop {
        buf.clear();
        // bounded read: a line longer than MAX_LINE is consumed but not kept
        let n = read_bounded_line(&mut input, &mut buf)
            .map_err(|e| Error::new(ErrorKind::Invalid, source, format!("cannot read: {e}")))?;
        if n == 0 {
            break;
        }
        number += 1;
        let text = String::from_utf8_lossy(&buf);
        if text.trim().is_empty() {
            continue;
        }
        let (id, result) = if n > MAX_LINE {
            (
                serde_json::Value::Null,
                Err(format!(
                    "the line is {n} bytes; at most {MAX_LINE} are read"
                )),
            )
        } else {
            grade_line(checker, &text)
        };
        let result = result.map_err(|e| format!("{source}: line {number}: {e}"));
        if let Ok(r) = &result {
            graded += 1;
            total += r.score;
            max_total += r.max_score;
            for a in &r.answers {
                let c = counts.entry(a.name.clone()).or_default();
                match a.verdict {
                    Verdict::Correct => c.correct += 1,
                    Verdict::Incorrect => c.incorrect += 1,
                    Verdict::Invalid => c.invalid += 1,
                }
            }
        }
        lines.push(BatchLine {
            line: number,
            id,
            result,
        });
    }
    let mean = |t: f64| if graded > 0 { t / graded as f64 } else { 0.0 };
    let summary = BatchSummary {
        submissions: lines.len(),
        graded,
        not_graded: lines.len() - graded,
        mean_score: mean(total),
        max_score: mean(max_total),
        quantities: counts,
        draws: checker.draw_info(),
    };
    Ok(BatchReport { lines, summary })
}

/// Reads one line (through `\n`) into `buf`, keeping at most `MAX_LINE + 1` bytes; returns the
/// line's full length (0 at the end of the input).
fn read_bounded_line(input: &mut impl BufRead, buf: &mut Vec<u8>) -> std::io::Result<usize> {
    let mut len = 0;
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            return Ok(len);
        }
        let (part, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (&chunk[..=i], true),
            None => (chunk, false),
        };
        let room = (MAX_LINE + 1).saturating_sub(buf.len());
        buf.extend_from_slice(&part[..part.len().min(room)]);
        let used = part.len();
        len += used;
        input.consume(used);
        if done {
            return Ok(len);
        }
    }
}

impl BatchReport {
    /// One JSON object per line: `{"id", "score", "max_score", "answers"}` for a graded line,
    /// `{"line", "error"}` for one that was not; `wrap` turns a report into what the line holds
    /// beside its id (`None`: the report's own fields). Then `{"summary": …}`.
    fn jsonl(&self, wrap: Option<&dyn Fn(&CheckReport) -> serde_json::Value>) -> String {
        let mut out = String::new();
        for l in &self.lines {
            let v = match (&l.result, wrap) {
                (Ok(r), None) => serde_json::json!({
                    "id": l.id, "score": r.score, "max_score": r.max_score, "answers": r.answers
                }),
                (Ok(r), Some(f)) => serde_json::json!({ "id": l.id, "results": f(r) }),
                (Err(e), _) => serde_json::json!({ "line": l.line, "error": e }),
            };
            out.push_str(&v.to_string());
            out.push('\n');
        }
        out.push_str(&serde_json::json!({ "summary": self.summary }).to_string());
        out.push('\n');
        out
    }

    /// JSON Lines: every graded submission with its answers, then the summary.
    pub fn to_json_lines(&self) -> String {
        self.jsonl(None)
    }

    /// JSON Lines with each submission's Gradescope results.json under `results`.
    pub fn to_gradescope_lines(&self) -> String {
        self.jsonl(Some(&super::gradescope))
    }

    /// JSON Lines with each submission's PrairieLearn results.json under `results`.
    pub fn to_prairielearn_lines(&self) -> String {
        self.jsonl(Some(&super::prairielearn))
    }

    /// A readable report: each submission, then the summary.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for l in &self.lines {
            let id = match &l.id {
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Null => format!("line {}", l.line),
                v => v.to_string(),
            };
            out.push_str(&format!("== {id}\n"));
            match &l.result {
                Ok(r) => out.push_str(&super::text(r)),
                Err(e) => out.push_str(&format!("not graded: {e}\n")),
            }
            out.push('\n');
        }
        let s = &self.summary;
        out.push_str(&format!(
            "{} submissions, {} graded, {} not graded; mean score {} of {}\n",
            s.submissions,
            s.graded,
            s.not_graded,
            crate::fmt::fmt_num(s.mean_score),
            crate::fmt::fmt_num(s.max_score)
        ));
        for (q, c) in &s.quantities {
            out.push_str(&format!(
                "  {q}: {} correct, {} incorrect, {} invalid\n",
                c.correct, c.incorrect, c.invalid
            ));
        }
        out
    }
}
