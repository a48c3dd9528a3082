//! The teaching-exercise checker: is a student's answer right, and if not, how is it wrong?
//!
//! An answer is a number or a formula in the problem's parameters. A number is compared with
//! the value at the file's parameters. A formula is graded at the file's own parameters, at the
//! corners of the parameters' ranges and at random draws inside them (135 by default: a formula
//! wrong on 5 % of the ranges is caught with 99.9 %), from the exercise's seed mixed with a
//! course secret; the points graded are never shown, and feedback takes its values from other
//! draws ([`draws`](self) module). Steps are checked by their invariant, not their form:
//!
//! | name | what | invariant |
//! | --- | --- | --- |
//! | an unknown (`R`, `x`) | the answer | value at every draw |
//! | `dx_P/dq`, `dy_P/dq` | the virtual-displacement coefficient of point P | value at every draw (at equilibrium) |
//! | `Q_q` | the generalized force of coordinate q, in the parameters, coordinates and unknown magnitudes | value at random configurations and magnitudes |
//! | `V` | the potential energy | −∂V/∂q_j = Q_j at random configurations (so any additive constant) |
//! | `equilibrium_q` (`equilibrium` with one coordinate) | the equilibrium equation `lhs = rhs` | holds at the equilibrium and determines it: its gradient is Q_q's times a nonzero factor |
//!
//! P is a load's name (its point), a joint's name (its first point), a body's name (its
//! origin), `body.point`, or a point name that only one body has. In steps, a coordinate's name
//! means the coordinate (even where a parameter of the same name gives its value).
//!
//! Only the exercise's quantities score; another answer is checked for the student's
//! information and reported apart (`extra`), scoring nothing.
//!
//! Wrong answers get feedback from (a) a library of wrong answers derived from the solver's own
//! virtual-work table (one load's term with its sign flipped, one dropped, sin and cos swapped in
//! one virtual displacement), (b) simple transformations of the right answer (−1, 2, ½, the
//! reciprocal, a missing or extra parameter, tan↔cot, sin↔cos in the student's formula, degrees
//! for radians), (c) how the answer varies with each parameter, and (d) for an unknown
//! configuration, whether the answer is another equilibrium.

mod batch;
mod draws;
mod feedback;
mod grading;
pub mod limits;
mod memo;
mod mistakes;
mod motion;
mod output;
pub mod platform;
mod submission;
mod targets;
mod truth;

pub use batch::{
    answers_from_json, grade_batch, grade_stream, BatchFormat, BatchLine, BatchReport,
    BatchSummary, VerdictCounts, MAX_LINE as MAX_SUBMISSION_LINE,
};
use draws::*;
pub use draws::{MAX_CORNERS, SHOWN_DRAWS};
use feedback::*;
pub use grading::number_matches;
use grading::*;
use mistakes::*;
use motion::*;
pub use output::{gradescope, prairielearn, text};
pub use submission::Submission;
use targets::*;
use truth::*;

use crate::elements::Action;
use crate::equilibrium::Equilibrium;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::{Expr, Func};
use crate::fmt::fmt_num;
use crate::format::{Exercise, GradescopeOptions, Tolerance};
use crate::model::{Model, PointId, UnknownTarget};
use crate::sample::Rng;
use crate::solve::equilibrium;
use crate::virtual_work;
use indexmap::IndexMap;
use limits::{echo_answer, echo_name};
use num_dual::Dual64;
use serde::Serialize;
use std::sync::OnceLock;

/// Fewest random draws a formula is graded at.
pub const MIN_DRAWS: usize = 20;
/// Random draws a formula is graded at by default: (1 − 0.05)^135 < 0.001, so a formula wrong
/// on 5 % of the ranges is caught with 99.9 %.
pub const DEFAULT_DRAWS: usize = 135;
/// Default relative tolerance of formula answers at the draws.
pub const FORMULA_TOL: f64 = 1e-6;
/// Default tolerance of numeric answers: 0.1 % relative, as WeBWorK.
pub const NUMBER_TOL: Tolerance = Tolerance::Relative(1e-3);

/// The draws needed to catch, with probability `confidence`, a formula that is wrong on a
/// fraction `p` of the ranges: the least N with (1 − p)^N ≤ 1 − confidence.
pub fn draws_for(p: f64, confidence: f64) -> usize {
    ((1.0 - confidence).ln() / (1.0 - p).ln()).ceil() as usize
}

/// The verdict on one answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Right.
    Correct,
    /// Wrong (the feedback says how, where it can).
    Incorrect,
    /// Not gradable: does not parse, uses a name the problem does not have, is undefined where
    /// the right answer is defined, is given twice, is too long.
    Invalid,
}

/// Where a formula answer and the right one differ: always a shown draw, never a graded one.
#[derive(Debug, Clone, Serialize)]
pub struct Counterexample {
    /// The parameter values of the draw, in the file's units (degrees where a parameter was
    /// given in degrees).
    pub parameters: IndexMap<String, f64>,
    /// The right value.
    pub expected: f64,
    /// The student's value.
    pub got: f64,
}

/// The result for one answer.
#[derive(Debug, Clone, Serialize)]
pub struct AnswerResult {
    /// The quantity (control characters escaped, long names cut).
    pub name: String,
    /// What the student wrote (escaped and cut the same way).
    pub answer: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Points earned.
    pub score: f64,
    /// Points possible.
    pub max_score: f64,
    /// A sentence for the student.
    pub feedback: String,
    /// A shown draw where a formula is wrong.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub counterexample: Option<Counterexample>,
}

/// An answer to something the exercise does not ask: checked where it is a quantity of the
/// problem, for the student's information, and never scored.
#[derive(Debug, Clone, Serialize)]
pub struct ExtraAnswer {
    /// The name given (escaped, cut).
    pub name: String,
    /// The answer (escaped, cut).
    pub answer: String,
    /// The verdict it would get, when the name is a quantity of this problem.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// "not part of this exercise", a "did you mean …?", and the check's sentence.
    pub feedback: String,
}

/// How many draws were used and why some were skipped.
#[derive(Debug, Clone, Serialize)]
pub struct DrawInfo {
    /// Random draws formulas were graded at (0 when no formula needed them).
    pub used: usize,
    /// Draws skipped.
    pub skipped: usize,
    /// Why, one line per reason with its count.
    pub reasons: Vec<String>,
    /// Corners of the ranges graded at (beside the file's own parameters).
    pub corners: usize,
}

/// The graded submission.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// Each quantity of the exercise, in the exercise's order.
    pub answers: Vec<AnswerResult>,
    /// Points earned.
    pub score: f64,
    /// Points possible.
    pub max_score: f64,
    /// The draws.
    pub draws: DrawInfo,
    /// Answers to names the exercise does not ask (scoring nothing).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra: Vec<ExtraAnswer>,
    /// What was wrong with the submission as a whole: lines that are not `NAME = ANSWER`,
    /// answers beyond the limits.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// One quantity of the exercise.
#[derive(Debug, Clone)]
pub(crate) struct Asked {
    pub(crate) name: String,
    pub(crate) points: f64,
    pub(crate) tolerance: Option<Tolerance>,
    /// The field name in PrairieLearn's `submitted_answers`.
    pub(crate) input: String,
    /// A member's force is also answered as F_ and its name: that name.
    pub(crate) alias: Option<String>,
}

/// A checker for one problem: the file's point is solved at construction, the draws when a
/// formula first needs them.
#[derive(Debug, Clone)]
pub struct Checker {
    model: Model,
    base: Truth,
    n_draws: usize,
    seed: u64,
    /// The course secret's bits (0 without one).
    key: u64,
    graded: OnceLock<Result<DrawSet, Error>>,
    shown: OnceLock<DrawSet>,
    degrees_as_radians: OnceLock<Option<Truth>>,
    exponents: OnceLock<Vec<Vec<Vec<f64>>>>,
    formula_tol: f64,
    default_tol: Tolerance,
    quantities: Vec<Asked>,
    angle_params: Vec<bool>,
    gradescope: GradescopeOptions,
    /// Verdicts by (quantity, answer text), for a batch's repeated answers.
    memo: memo::Memo,
}

fn invalid(e: impl Into<String>) -> (Verdict, String) {
    (Verdict::Invalid, e.into())
}

impl Checker {
    /// Solves the problem at its given parameters; the draws are solved when a formula first
    /// needs them.
    ///
    /// ```
    /// use indexmap::IndexMap;
    /// let text = std::fs::read_to_string("problems/tethered_cart.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let c = virtwork::check::Checker::new(&p, None).unwrap();
    /// let mut answers = IndexMap::new();
    /// answers.insert("R".to_string(), "F*cot(theta)/2".to_string());
    /// let report = c.check(&answers);
    /// assert_eq!(report.answers[0].verdict, virtwork::check::Verdict::Correct);
    /// answers.insert("R".to_string(), "F/tan(theta)".to_string());
    /// let report = c.check(&answers);
    /// assert!(report.answers[0].feedback.contains("twice the correct value"));
    /// ```
    ///
    /// # Errors
    /// When the problem cannot be solved at its own parameters, or when the exercise names a
    /// quantity the problem does not have or sets a tolerance out of range.
    pub fn new(problem: &crate::Problem, exercise: Option<&Exercise>) -> Result<Checker, Error> {
        let params = &problem.parameter_values()?;
        let model = problem.model();
        let ex = exercise.cloned().unwrap_or_default();
        let n_draws = ex.draws.unwrap_or(DEFAULT_DRAWS).max(MIN_DRAWS);
        if n_draws > 100_000 {
            return Err(Error::new(
                ErrorKind::Limit,
                "exercise.draws",
                "at most 100000 draws",
            ));
        }
        let seed = ex.seed.unwrap_or(1);
        let formula_tol = ex.formula_tolerance.unwrap_or(FORMULA_TOL);
        if !(formula_tol > 0.0 && formula_tol < 1.0) {
            return Err(Error::new(
                ErrorKind::Invalid,
                "exercise.formula_tolerance",
                "must be in (0, 1)",
            ));
        }
        let default_tol = ex.tolerance.unwrap_or(NUMBER_TOL);
        check_tolerance(&default_tol, "exercise.tolerance")?;
        let angle_params = angle_parameters(model);
        let base = truth(model, params, true, None).map_err(|e| {
            Error::new(
                e.kind,
                e.path.clone(),
                format!(
                    "the exercise cannot be solved at its own parameters: {}",
                    e.message
                ),
            )
        })?;
        let mut quantities: Vec<Asked> = Vec::new();
        for (i, q) in ex.quantities.iter().enumerate() {
            let path = format!("exercise.quantities[{i}]");
            if let Err(msg) = resolve_target(model, &q.name) {
                return Err(Error::new(ErrorKind::Invalid, format!("{path}.name"), msg));
            }
            if quantities.iter().any(|a| a.name == q.name) {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    format!("{path}.name"),
                    format!("\"{}\" is asked twice", q.name),
                ));
            }
            let points = q.points.unwrap_or(1.0);
            if !(points.is_finite() && points >= 0.0) {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    format!("{path}.points"),
                    "points must be a number ≥ 0",
                ));
            }
            if let Some(t) = &q.tolerance {
                check_tolerance(t, &format!("{path}.tolerance"))?;
            }
            quantities.push(Asked {
                name: q.name.clone(),
                points,
                tolerance: q.tolerance,
                input: q.input.clone().unwrap_or_else(|| html_safe(&q.name)),
                alias: None,
            });
        }
        if quantities.is_empty() && model.unknowns.is_empty() {
            // a structure: what its file lists to find, else every member
            let names: Vec<String> = if model.released_names().next().is_none() {
                base.member_values(model).keys().cloned().collect()
            } else {
                model.released_names().map(str::to_string).collect()
            };
            quantities = names
                .into_iter()
                .map(|n| Asked {
                    input: html_safe(&n),
                    name: n,
                    points: 1.0,
                    tolerance: None,
                    alias: None,
                })
                .collect();
        }
        if quantities.is_empty() {
            quantities = model
                .unknowns
                .iter()
                .map(|(n, _)| Asked {
                    name: n.clone(),
                    points: 1.0,
                    tolerance: None,
                    input: html_safe(n),
                    alias: None,
                })
                .collect();
        }
        for q in &mut quantities {
            if matches!(resolve_target(model, &q.name), Ok(Target::Member(_))) {
                q.alias = Some(format!("F_{}", q.name));
            }
        }
        Ok(Checker {
            model: model.clone(),
            base,
            n_draws,
            seed,
            key: 0,
            graded: OnceLock::new(),
            shown: OnceLock::new(),
            degrees_as_radians: OnceLock::new(),
            exponents: OnceLock::new(),
            formula_tol,
            default_tol,
            quantities,
            angle_params,
            gradescope: ex.gradescope.unwrap_or_default(),
            memo: memo::Memo::new(),
        })
    }

    /// The same checker with its graded draws drawn from the exercise's seed mixed with a
    /// course secret (any bytes; keep it out of what students see): without one, anyone with
    /// the problem file can compute the graded draws.
    pub fn with_secret(mut self, secret: &[u8]) -> Checker {
        self.key = if secret.is_empty() {
            0
        } else {
            secret_key(secret)
        };
        self.graded = OnceLock::new();
        self.memo = memo::Memo::new();
        self
    }

    /// The quantities asked: (name, points, PrairieLearn input name).
    pub fn quantities(&self) -> impl Iterator<Item = (&str, f64, &str)> {
        self.quantities
            .iter()
            .map(|q| (q.name.as_str(), q.points, q.input.as_str()))
    }

    /// The exercise's Gradescope options.
    pub fn gradescope_options(&self) -> &GradescopeOptions {
        &self.gradescope
    }

    /// The draws used and skipped so far (the random draws are solved when a formula first
    /// needs them).
    pub fn draw_info(&self) -> DrawInfo {
        let Some(Ok(set)) = self.graded.get() else {
            return DrawInfo {
                used: 0,
                skipped: 0,
                reasons: Vec::new(),
                corners: 0,
            };
        };
        let mut counts: IndexMap<&str, usize> = IndexMap::new();
        for r in &set.skipped {
            *counts.entry(r.as_str()).or_insert(0) += 1;
        }
        DrawInfo {
            used: set.random,
            skipped: set.skipped.len(),
            reasons: counts.iter().map(|(r, n)| format!("{n} × {r}")).collect(),
            corners: set.corners,
        }
    }

    /// Solves the draws now (a batch grader does it once before grading in parallel).
    ///
    /// # Errors
    /// When too few random draws can be solved for formulas to be graded.
    pub fn prepare(&self) -> Result<(), Error> {
        self.graded().map(|_| ())
    }

    /// Grades a set of answers (name → number or formula).
    pub fn check(&self, answers: &IndexMap<String, String>) -> CheckReport {
        self.check_submission(&Submission::from_pairs(
            answers.iter().map(|(k, v)| (k.clone(), v.clone())),
        ))
    }

    /// Grades a submission: each quantity of the exercise, then the answers it does not ask.
    pub fn check_submission(&self, sub: &Submission) -> CheckReport {
        let mut budget = limits::MAX_SUBMISSION_BYTES;
        let mut results = Vec::with_capacity(self.quantities.len());
        let mut notes = sub.notes.clone();
        for q in &self.quantities {
            // a member's force may be answered as F_ and its name
            let given: Vec<&str> = sub
                .answers_to(&q.name)
                .chain(q.alias.iter().flat_map(|a| sub.answers_to(a)))
                .collect();
            let tol = q.tolerance.unwrap_or(self.default_tol);
            let r = match given.as_slice() {
                [] => AnswerResult {
                    name: echo_name(&q.name),
                    answer: String::new(),
                    verdict: Verdict::Incorrect,
                    score: 0.0,
                    max_score: q.points,
                    feedback: "no answer given".to_string(),
                    counterexample: None,
                },
                [a] => self.check_bounded(&q.name, a, q.points, tol, &mut budget),
                many => {
                    let mut r = self.result(
                        &q.name,
                        many[0],
                        q.points,
                        invalid(format!(
                            "{} is answered {} times ({}): give one answer",
                            echo_name(&q.name),
                            many.len(),
                            many.iter()
                                .take(3)
                                .map(|a| format!("'{}'", limits::sanitize(a, 40)))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )),
                    );
                    r.counterexample = None;
                    r
                }
            };
            results.push(r);
        }
        let mut extra: Vec<ExtraAnswer> = Vec::new();
        let mut told: Vec<&str> = Vec::new();
        for (name, a) in sub.entries() {
            let asked = self
                .quantities
                .iter()
                .any(|q| &q.name == name || q.alias.as_ref() == Some(name));
            if asked || told.contains(&name.as_str()) {
                continue;
            }
            told.push(name);
            extra.push(self.extra_answer(name, a, &mut budget));
        }
        if sub.dropped > 0 {
            notes.push(format!(
                "{} answers were given; the first {} were read",
                sub.dropped + sub.len(),
                limits::MAX_ANSWERS
            ));
        }
        let score = results.iter().map(|r| r.score).sum();
        let max_score = results.iter().map(|r| r.max_score).sum();
        CheckReport {
            answers: results,
            score,
            max_score,
            draws: self.draw_info(),
            extra,
            notes,
        }
    }

    /// Grades an answer within the submission's byte budget and the answer length limit.
    fn check_bounded(
        &self,
        name: &str,
        answer: &str,
        points: f64,
        tol: Tolerance,
        budget: &mut usize,
    ) -> AnswerResult {
        if answer.len() > limits::MAX_ANSWER_LEN {
            return self.result(
                name,
                answer,
                points,
                invalid(format!(
                    "the answer is {} bytes long; at most {} are graded: simplify it",
                    answer.len(),
                    limits::MAX_ANSWER_LEN
                )),
            );
        }
        if answer.len() > *budget {
            return self.result(name, answer, points, invalid(format!(
                "the submission's answers are longer than {} bytes together; this one was not graded",
                limits::MAX_SUBMISSION_BYTES
            )));
        }
        *budget -= answer.len();
        // within one checker a quantity's points and tolerance are fixed: the verdict is a
        // function of the name and the text alone
        self.memo
            .get_or(name, answer, || self.check_one(name, answer, points, tol))
    }

    fn result(
        &self,
        name: &str,
        answer: &str,
        points: f64,
        (verdict, feedback): (Verdict, String),
    ) -> AnswerResult {
        AnswerResult {
            name: echo_name(name),
            answer: echo_answer(answer),
            verdict,
            score: 0.0,
            max_score: points,
            feedback: limits::sanitize(&feedback, 4000),
            counterexample: None,
        }
    }

    /// An answer the exercise does not ask.
    fn extra_answer(&self, name: &str, answer: &str, budget: &mut usize) -> ExtraAnswer {
        let asked = quoted_list(self.quantities.iter().map(|q| q.name.as_str()));
        let mut feedback = format!(
            "\"{}\" is not part of this exercise (it asks for {asked}), so it scores nothing",
            echo_name(name)
        );
        if let Some(m) = did_you_mean(name, self.quantities.iter().map(|q| q.name.as_str())) {
            feedback.push_str(&format!("; did you mean \"{m}\"?"));
        }
        let verdict = match resolve_target(&self.model, name) {
            Ok(_) => {
                let r = self.check_bounded(name, answer, 0.0, self.default_tol, budget);
                feedback.push_str(&format!(
                    "; checked for your information: {} — {}",
                    verdict_word(r.verdict),
                    r.feedback
                ));
                Some(r.verdict)
            }
            Err(why) => {
                feedback.push_str(&format!("; {}", limits::sanitize(&why, 400)));
                None
            }
        };
        ExtraAnswer {
            name: echo_name(name),
            answer: echo_answer(answer),
            verdict,
            feedback,
        }
    }

    /// Grades one answer.
    pub fn check_one(&self, name: &str, answer: &str, points: f64, tol: Tolerance) -> AnswerResult {
        let (verdict, feedback, counterexample) = match resolve_target(&self.model, name) {
            Err(msg) => (Verdict::Invalid, msg, None),
            Ok(target) => self.assess(&target, name, answer.trim(), tol),
        };
        let mut r = self.result(name, answer, points, (verdict, feedback));
        if verdict == Verdict::Correct {
            r.score = points;
        }
        r.counterexample = counterexample;
        r
    }

    fn n_params(&self) -> usize {
        self.model.params.len()
    }

    /// Slot layout for student formulas: parameters, then coordinates, then magnitudes. In a
    /// step (`step`), a coordinate's name means the coordinate and a magnitude's name the
    /// magnitude.
    fn slot_of(&self, name: &str, step: bool) -> Option<usize> {
        let np = self.n_params();
        let nc = self.model.coords.len();
        if step {
            if let Some(c) = self.model.coord_index(name) {
                return Some(np + c);
            }
        }
        if let Some(p) = self.model.param_index(name) {
            return Some(p);
        }
        if step {
            let nu = self.model.magnitude_loads.len();
            for (m, &li) in self.model.magnitude_loads.iter().enumerate() {
                if self.model.load(li).name == name {
                    return Some(np + nc + m);
                }
            }
            // the motion: a coordinate's rate (`xdot`) and acceleration (`xddot`), the time
            if let Some(c) = name
                .strip_suffix("ddot")
                .and_then(|n| self.model.coord_index(n))
            {
                return Some(np + nc + nu + nc + c);
            }
            if let Some(c) = name
                .strip_suffix("dot")
                .and_then(|n| self.model.coord_index(n))
            {
                return Some(np + nc + nu + c);
            }
            if name == "t" && self.model.time_slot {
                return Some(np + nc + nu + 2 * nc);
            }
        }
        None
    }

    fn parse(&self, text: &str, step: bool) -> Result<Expr, String> {
        match Expr::parse(text, &|n| self.slot_of(n, step)) {
            Ok(e) => Ok(e),
            Err(e) => {
                if let Some(bad) = e.unknown_name.as_deref() {
                    let bad = echo_name(bad);
                    let asked = self.model.unknowns.iter().any(|(n, _)| *n == bad)
                        || self.model.coord_index(&bad).is_some();
                    let names = self.model.params.iter().map(|p| p.name.as_str());
                    return Err(if asked && !step {
                        format!(
                            "the answer uses '{bad}' (at position {}), which is not a parameter: write it in the parameters {} only",
                            e.position + 1,
                            quoted_list(names)
                        )
                    } else {
                        format!(
                            "'{bad}' (at position {}) is not a name in this problem; the parameters are {}{}",
                            e.position + 1,
                            quoted_list(names),
                            if step { ", with the coordinates and the unknown magnitudes" } else { "" }
                        )
                    });
                }
                Err(format!("the answer does not parse: {e}"))
            }
        }
    }

    fn expected(&self, target: &Target, t: &Truth) -> f64 {
        match target {
            Target::Unknown(i) => t.unknowns[*i],
            Target::Velocity {
                pt, axis, coord, ..
            } => t.velocity[pt.index()][*coord][*axis],
            Target::Member(m) => t
                .member_values(&self.model)
                .get(m)
                .copied()
                .unwrap_or(f64::NAN),
            _ => f64::NAN,
        }
    }

    /// The size a quantity is judged against near zero at a draw.
    fn scale_of(&self, target: &Target, t: &Truth) -> f64 {
        match target {
            Target::Unknown(i) => t.unknown_scales[*i],
            Target::Velocity { coord, .. } if self.model.coords[*coord].is_angle() => t.length,
            Target::Member(_) => t.force_scale.max(f64::MIN_POSITIVE),
            _ => 1.0,
        }
    }

    /// A draw's parameters as shown: in the file's units (degrees where it gave degrees).
    fn param_map(&self, params: &[f64]) -> IndexMap<String, f64> {
        self.model
            .params
            .iter()
            .zip(params)
            .map(|(p, v)| {
                (
                    p.name.clone(),
                    if p.in_degrees { v.to_degrees() } else { *v },
                )
            })
            .collect()
    }

    /// "F = 100, theta = 30°" for a draw's parameters.
    fn describe_params(&self, params: &[f64]) -> String {
        self.model
            .params
            .iter()
            .zip(params)
            .map(|(p, v)| param_text(p, *v))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// "theta = 30°" (in degrees where the file writes degrees), "F = 100".
fn param_text(p: &crate::model::ParamDef, v: f64) -> String {
    if p.in_degrees {
        format!("{} = {}°", p.name, fmt_num(v.to_degrees()))
    } else {
        format!("{} = {}", p.name, fmt_num(v))
    }
}

/// A quantity's default PrairieLearn input name: letters, digits and `_` only.
fn html_safe(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The asked name closest to `name` (case aside, or within a third of its length in edits).
fn did_you_mean<'a>(name: &str, asked: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    if name.chars().count() > 64 {
        return None;
    }
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for a in asked {
        let d = edit_distance(&lower, &a.to_lowercase());
        // a third of the name in edits (none for a name of one or two characters: "V" is not
        // a misspelt "R"), any difference of case
        let limit = a.chars().count() / 3;
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, a));
        }
    }
    best.map(|(_, a)| a)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(row[j]).min(row[j + 1])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// The word for a verdict.
pub(crate) fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Correct => "correct",
        Verdict::Incorrect => "incorrect",
        Verdict::Invalid => "invalid",
    }
}
