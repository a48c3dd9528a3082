//! Batch grading: one submission per line (`{"id": …, "answers": {…}}`), graded with one
//! checker on every core, written in input order as it goes, with a summary of the verdicts
//! per quantity. What an instructor runs to regrade a class, or to test an exercise against a
//! set of answers. Memory is bounded by a chunk of lines, whatever the file's size.

use super::limits::{sanitize, strip_bom};
use super::{AnswerResult, CheckReport, Checker, DrawInfo, ExtraAnswer, Submission, Verdict};
use crate::error::{Error, ErrorKind};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};

/// The longest submission line read, in bytes; a longer one is reported, not graded.
pub const MAX_LINE: usize = 1024 * 1024;
/// Lines graded together (in parallel) before they are written.
const CHUNK_LINES: usize = 8192;
/// Bytes of lines held at once.
const CHUNK_BYTES: usize = 16 * 1024 * 1024;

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
    /// Lines that were not (not JSON, not UTF-8, no `answers` object…).
    pub not_graded: usize,
    /// Mean score over the graded submissions.
    pub mean_score: f64,
    /// Mean of the possible score over the graded submissions.
    pub max_score: f64,
    /// Verdict counts per quantity of the exercise.
    pub quantities: IndexMap<String, VerdictCounts>,
    /// Answers to names the exercise does not ask, over all submissions.
    pub extra_answers: usize,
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

/// What each line of a batch's output holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchFormat {
    /// `{"id", "score", "max_score", "answers"}` per line, then `{"summary"}`.
    Json,
    /// `{"id", "results"}` with Gradescope's results.json, then the summary.
    Gradescope,
    /// `{"id", "results"}` with PrairieLearn's results.json, then the summary.
    Prairielearn,
    /// A readable report per submission, then the summary.
    Text,
    /// A gradebook: `id,score,max_score,` one column per quantity, `error`.
    Csv,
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
                    format!("{path}.{}", sanitize(k, 80)),
                    "an answer is a number or a string holding a formula",
                ))
            }
        };
        out.insert(k.clone(), text);
    }
    Ok(out)
}

#[derive(Deserialize)]
struct Line {
    #[serde(default)]
    id: serde_json::Value,
    answers: Option<Submission>,
}

/// Grades one line: its id and the report, or why it cannot be graded.
fn grade_line(
    checker: &Checker,
    bytes: &[u8],
    first: bool,
) -> (serde_json::Value, Result<CheckReport, String>) {
    if bytes.len() > MAX_LINE {
        return (
            serde_json::Value::Null,
            Err(format!(
                "the line is longer than {MAX_LINE} bytes; it was not read"
            )),
        );
    }
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            return (
                serde_json::Value::Null,
                Err(format!(
                    "not UTF-8 text (an invalid byte at column {}); save the file as UTF-8",
                    e.valid_up_to() + 1
                )),
            )
        }
    };
    let text = if first { strip_bom(text) } else { text };
    let line: Line = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            // the id, where the line is JSON but not a submission (a short line only: this
            // second parse keeps every value)
            let id = (text.len() <= 64 * 1024)
                .then(|| serde_json::from_str::<serde_json::Value>(text).ok())
                .flatten()
                .and_then(|v| v.get("id").cloned())
                .unwrap_or(serde_json::Value::Null);
            return (
                id,
                Err(format!(
                    "not a submission: {}",
                    sanitize(&e.to_string(), 200)
                )),
            );
        }
    };
    match line.answers {
        Some(a) => (line.id, Ok(checker.check_submission(&a))),
        None => (line.id, Err("no \"answers\" object".to_string())),
    }
}

#[derive(Serialize)]
struct JsonLine<'a> {
    id: &'a serde_json::Value,
    score: f64,
    max_score: f64,
    answers: &'a [AnswerResult],
    #[serde(skip_serializing_if = "<[ExtraAnswer]>::is_empty")]
    extra: &'a [ExtraAnswer],
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    notes: &'a [String],
}

/// A cell of a CSV gradebook: quoted where needed, and a leading `'` before what a spreadsheet
/// would run as a formula.
fn csv_cell(s: &str) -> String {
    let s = sanitize(s, 200);
    let s = if s.starts_with(['=', '+', '-', '@']) {
        format!("'{s}")
    } else {
        s
    };
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

fn id_text(id: &serde_json::Value, line: usize) -> String {
    match id {
        serde_json::Value::String(s) => sanitize(s, 200),
        serde_json::Value::Null => format!("line {line}"),
        v => sanitize(&v.to_string(), 200),
    }
}

/// One line of output in `format`.
fn render(checker: &Checker, format: BatchFormat, line: &BatchLine) -> String {
    let mut out = match (&line.result, format) {
        (Ok(r), BatchFormat::Json) => serde_json::to_string(&JsonLine {
            id: &line.id,
            score: r.score,
            max_score: r.max_score,
            answers: &r.answers,
            extra: &r.extra,
            notes: &r.notes,
        })
        .unwrap_or_default(),
        (Ok(r), BatchFormat::Gradescope) => serde_json::json!({
            "id": line.id, "results": super::gradescope(r, checker.gradescope_options())
        })
        .to_string(),
        (Ok(r), BatchFormat::Prairielearn) => {
            serde_json::json!({ "id": line.id, "results": super::prairielearn(r) }).to_string()
        }
        (Ok(r), BatchFormat::Text) => {
            format!("== {}\n{}", id_text(&line.id, line.line), super::text(r))
        }
        (Err(e), BatchFormat::Text) => {
            format!("== {}\nnot graded: {e}\n", id_text(&line.id, line.line))
        }
        (Ok(r), BatchFormat::Csv) => {
            let mut cells = vec![
                csv_cell(&id_text(&line.id, line.line)),
                crate::fmt::fmt_num(r.score),
                crate::fmt::fmt_num(r.max_score),
            ];
            cells.extend(r.answers.iter().map(|a| crate::fmt::fmt_num(a.score)));
            cells.push(String::new());
            cells.join(",")
        }
        (Err(e), BatchFormat::Csv) => {
            let mut cells = vec![
                csv_cell(&id_text(&line.id, line.line)),
                String::new(),
                String::new(),
            ];
            cells.extend(checker.quantities().map(|_| String::new()));
            cells.push(csv_cell(e));
            cells.join(",")
        }
        (Err(e), _) => {
            serde_json::json!({ "line": line.line, "id": line.id, "error": e }).to_string()
        }
    };
    out.push('\n');
    out
}

/// Running totals of a batch.
struct Totals {
    submissions: usize,
    graded: usize,
    total: f64,
    max_total: f64,
    extra: usize,
    counts: IndexMap<String, VerdictCounts>,
}

impl Totals {
    fn new(checker: &Checker) -> Totals {
        Totals {
            submissions: 0,
            graded: 0,
            total: 0.0,
            max_total: 0.0,
            extra: 0,
            counts: checker
                .quantities()
                .map(|(n, _, _)| (super::limits::echo_name(n), VerdictCounts::default()))
                .collect(),
        }
    }

    fn add(&mut self, t: &Tally) {
        self.submissions += 1;
        if !t.graded {
            return;
        }
        self.graded += 1;
        self.total += t.score;
        self.max_total += t.max_score;
        self.extra += t.extra;
        for (name, verdict) in &t.verdicts {
            if let Some(c) = self.counts.get_mut(name) {
                match verdict {
                    Verdict::Correct => c.correct += 1,
                    Verdict::Incorrect => c.incorrect += 1,
                    Verdict::Invalid => c.invalid += 1,
                }
            }
        }
    }

    fn summary(self, checker: &Checker) -> BatchSummary {
        let mean = |t: f64| {
            if self.graded > 0 {
                t / self.graded as f64
            } else {
                0.0
            }
        };
        BatchSummary {
            submissions: self.submissions,
            graded: self.graded,
            not_graded: self.submissions - self.graded,
            mean_score: mean(self.total),
            max_score: mean(self.max_total),
            quantities: self.counts,
            extra_answers: self.extra,
            draws: checker.draw_info(),
        }
    }
}

/// Reads the next chunk of non-empty lines: (line number, bytes, whether it is line 1).
fn read_chunk(
    input: &mut impl BufRead,
    number: &mut usize,
    source: &str,
) -> Result<Vec<(usize, Vec<u8>)>, Error> {
    let mut chunk = Vec::new();
    let mut bytes = 0;
    while chunk.len() < CHUNK_LINES && bytes < CHUNK_BYTES {
        let mut buf = Vec::new();
        let n = read_bounded_line(input, &mut buf)
            .map_err(|e| Error::new(ErrorKind::Invalid, source, format!("cannot read: {e}")))?;
        if n == 0 {
            break;
        }
        *number += 1;
        if buf.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        bytes += buf.len();
        chunk.push((*number, buf));
    }
    Ok(chunk)
}

/// Calls `f` on each chunk of non-empty lines of `input`, in order.
fn each_chunk(
    input: &mut impl BufRead,
    source: &str,
    mut f: impl FnMut(&[(usize, Vec<u8>)]) -> Result<(), Error>,
) -> Result<(), Error> {
    let mut number = 0;
    loop {
        let chunk = read_chunk(input, &mut number, source)?;
        if chunk.is_empty() {
            return Ok(());
        }
        f(&chunk)?;
    }
}

/// Maps `f` over a chunk on every core; results in input order.
fn par_map<T: Send>(
    chunk: &[(usize, Vec<u8>)],
    f: &(dyn Fn(usize, &[u8]) -> T + Sync),
    failed: &(dyn Fn(usize) -> T + Sync),
) -> Vec<T> {
    let run = |part: &[(usize, Vec<u8>)]| -> Vec<T> {
        part.iter()
            .map(|(number, bytes)| f(*number, bytes))
            .collect()
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, usize::from)
        .min(16);
    if threads < 2 || chunk.len() < 64 {
        return run(chunk);
    }
    let size = chunk.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = chunk
            .chunks(size)
            .map(|part| s.spawn(move || run(part)))
            .collect();
        let mut out = Vec::with_capacity(chunk.len());
        for (h, part) in handles.into_iter().zip(chunk.chunks(size)) {
            // a grading thread that panicked leaves its lines reported, not lost
            match h.join() {
                Ok(lines) => out.extend(lines),
                Err(_) => out.extend(part.iter().map(|(number, _)| failed(*number))),
            }
        }
        out
    })
}

/// Grades one line into its [`BatchLine`].
fn graded_line(checker: &Checker, number: usize, bytes: &[u8], source: &str) -> BatchLine {
    let (id, result) = grade_line(checker, bytes, number == 1);
    BatchLine {
        line: number,
        id,
        result: result.map_err(|e| format!("{source}: line {number}: {e}")),
    }
}

fn internal_error(number: usize, source: &str) -> BatchLine {
    BatchLine {
        line: number,
        id: serde_json::Value::Null,
        result: Err(format!(
            "{source}: line {number}: internal error while grading"
        )),
    }
}

/// What the summary needs of one line (the line itself is written and dropped).
struct Tally {
    graded: bool,
    score: f64,
    max_score: f64,
    extra: usize,
    verdicts: Vec<(String, Verdict)>,
}

impl Tally {
    fn of(line: &BatchLine) -> Tally {
        match &line.result {
            Ok(r) => Tally {
                graded: true,
                score: r.score,
                max_score: r.max_score,
                extra: r.extra.len(),
                verdicts: r
                    .answers
                    .iter()
                    .map(|a| (a.name.clone(), a.verdict))
                    .collect(),
            },
            Err(_) => Tally {
                graded: false,
                score: 0.0,
                max_score: 0.0,
                extra: 0,
                verdicts: Vec::new(),
            },
        }
    }
}

/// Grades every submission read from `input` (`source` names it in messages) and writes each
/// result to `out` in `format` as its chunk is done, then the summary (JSON formats and text).
/// The draws are solved once, before the grading starts.
///
/// # Errors
/// [`ErrorKind::Invalid`] when `input` cannot be read or `out` written. A line that is not a
/// submission is not an error: it is reported in its place and counted as not graded.
pub fn grade_stream(
    checker: &Checker,
    mut input: impl BufRead,
    source: &str,
    format: BatchFormat,
    out: &mut dyn Write,
) -> Result<BatchSummary, Error> {
    let write_err =
        |e: std::io::Error| Error::new(ErrorKind::Invalid, "output", format!("cannot write: {e}"));
    // formulas need the draws: solving them here keeps the threads from waiting on one another
    let _ = checker.prepare();
    let mut totals = Totals::new(checker);
    if format == BatchFormat::Csv {
        let mut header = vec![
            "id".to_string(),
            "score".to_string(),
            "max_score".to_string(),
        ];
        header.extend(checker.quantities().map(|(n, _, _)| csv_cell(n)));
        header.push("error".to_string());
        writeln!(out, "{}", header.join(",")).map_err(write_err)?;
    }
    each_chunk(&mut input, source, |chunk| {
        // grade and render on every core; tally and write here, in input order
        let done = par_map(
            chunk,
            &|number, bytes| {
                let l = graded_line(checker, number, bytes, source);
                (Tally::of(&l), render(checker, format, &l))
            },
            &|number| {
                let l = internal_error(number, source);
                (Tally::of(&l), render(checker, format, &l))
            },
        );
        let mut text = String::new();
        for (tally, line) in &done {
            totals.add(tally);
            text.push_str(line);
        }
        out.write_all(text.as_bytes()).map_err(write_err)
    })?;
    let summary = totals.summary(checker);
    match format {
        BatchFormat::Csv => {}
        BatchFormat::Text => out
            .write_all(summary_text(&summary).as_bytes())
            .map_err(write_err)?,
        _ => writeln!(out, "{}", serde_json::json!({ "summary": summary })).map_err(write_err)?,
    }
    out.flush().map_err(write_err)?;
    Ok(summary)
}

/// Grades every submission read from `input` and keeps every result (for a library caller;
/// [`grade_stream`] bounds memory for large files).
///
/// # Errors
/// As [`grade_stream`].
pub fn grade_batch(
    checker: &Checker,
    mut input: impl BufRead,
    source: &str,
) -> Result<BatchReport, Error> {
    let _ = checker.prepare();
    let mut totals = Totals::new(checker);
    let mut lines = Vec::new();
    each_chunk(&mut input, source, |chunk| {
        let done = par_map(
            chunk,
            &|number, bytes| graded_line(checker, number, bytes, source),
            &|number| internal_error(number, source),
        );
        for l in done {
            totals.add(&Tally::of(&l));
            lines.push(l);
        }
        Ok(())
    })?;
    Ok(BatchReport {
        lines,
        summary: totals.summary(checker),
    })
}

fn summary_text(s: &BatchSummary) -> String {
    let mut out = format!(
        "{} submissions, {} graded, {} not graded; mean score {} of {}\n",
        s.submissions,
        s.graded,
        s.not_graded,
        crate::fmt::fmt_num(s.mean_score),
        crate::fmt::fmt_num(s.max_score)
    );
    for (q, c) in &s.quantities {
        out.push_str(&format!(
            "  {q}: {} correct, {} incorrect, {} invalid\n",
            c.correct, c.incorrect, c.invalid
        ));
    }
    if s.extra_answers > 0 {
        out.push_str(&format!(
            "  {} answers to names outside the exercise (not scored)\n",
            s.extra_answers
        ));
    }
    out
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
    fn render_all(&self, checker: &Checker, format: BatchFormat) -> String {
        let mut out = String::new();
        for l in &self.lines {
            out.push_str(&render(checker, format, l));
        }
        match format {
            BatchFormat::Csv => {}
            BatchFormat::Text => out.push_str(&summary_text(&self.summary)),
            _ => {
                out.push_str(&serde_json::json!({ "summary": self.summary }).to_string());
                out.push('\n');
            }
        }
        out
    }

    /// JSON Lines: every graded submission with its answers, then the summary.
    pub fn to_json_lines(&self, checker: &Checker) -> String {
        self.render_all(checker, BatchFormat::Json)
    }

    /// A readable report: each submission, then the summary.
    pub fn to_text(&self, checker: &Checker) -> String {
        self.render_all(checker, BatchFormat::Text)
    }
}
