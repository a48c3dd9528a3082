//! The teaching-exercise checker: is a student's answer right, and if not, how is it wrong?
//!
//! An answer is a number or a formula in the problem's parameters. A formula is checked across
//! the problem, at ≥ 20 seeded random parameter draws inside the declared ranges, against the
//! solver's own answer; a number against the value at the file's parameters. Steps are checked
//! by their invariant, not their form:
//!
//! | name | what | invariant |
//! | --- | --- | --- |
//! | an unknown (`R`, `x`) | the answer | value at every draw |
//! | `dx_P/dq`, `dy_P/dq` | the virtual-displacement coefficient of point P | value at every draw (at equilibrium) |
//! | `Q_q` | the generalized force of coordinate q, in the parameters, coordinates and unknown magnitudes | value at random configurations and magnitudes |
//! | `V` | the potential energy | −∂V/∂q_j = Q_j at random configurations (so any additive constant) |
//! | `equilibrium_q` (`equilibrium` with one coordinate) | the equilibrium equation `lhs = rhs` | proportional to Q_q, by a nonzero factor |
//!
//! P is a load's name (its point), a joint's name (its first point), `body.point`, or a point
//! name that only one body has. In steps, a coordinate's name means the coordinate (even where a
//! parameter of the same name gives its value).
//!
//! Wrong answers get feedback from (a) a library of wrong answers derived from the solver's own
//! virtual-work table (one load's term with its sign flipped, one dropped, sin and cos swapped in
//! one virtual displacement), (b) simple transformations of the right answer (−1, 2, ½, the
//! reciprocal, a missing or extra parameter, tan↔cot, sin↔cos in the student's formula, degrees
//! for radians), and (c) how the answer scales with each parameter (∂ln R/∂ln p).

mod batch;
mod feedback;
mod grading;
mod mistakes;
mod output;
mod targets;
mod truth;

pub use batch::{
    answers_from_json, grade_batch, BatchLine, BatchReport, BatchSummary, VerdictCounts,
    MAX_LINE as MAX_SUBMISSION_LINE,
};
use feedback::*;
pub use grading::number_matches;
use grading::*;
use mistakes::*;
pub use output::{gradescope, prairielearn, text};
use targets::*;
use truth::*;

use crate::elements::Action;
use crate::equilibrium::Equilibrium;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::{Expr, Func};
use crate::fmt::fmt_num;
use crate::format::{Exercise, Tolerance};
use crate::model::{Model, PointId, UnknownTarget};
use crate::sample::Rng;
use crate::solve::equilibrium;
use crate::virtual_work;
use indexmap::IndexMap;
use num_dual::Dual64;
use serde::Serialize;

/// Fewest draws a formula is checked at.
pub const MIN_DRAWS: usize = 20;
/// Default relative tolerance of formula answers at the draws.
pub const FORMULA_TOL: f64 = 1e-6;
/// Default tolerance of numeric answers: 0.1 % relative, as WeBWorK.
pub const NUMBER_TOL: Tolerance = Tolerance::Relative(1e-3);

/// The verdict on one answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Right.
    Correct,
    /// Wrong (the feedback says how, where it can).
    Incorrect,
    /// Not gradable: does not parse, uses a name the problem does not have, is undefined where
    /// the right answer is defined.
    Invalid,
}

/// Where a formula answer and the right one differ.
#[derive(Debug, Clone, Serialize)]
pub struct Counterexample {
    /// The parameter values of the draw.
    pub parameters: IndexMap<String, f64>,
    /// The right value.
    pub expected: f64,
    /// The student's value.
    pub got: f64,
}

/// The result for one answer.
#[derive(Debug, Clone, Serialize)]
pub struct AnswerResult {
    /// The quantity.
    pub name: String,
    /// What the student wrote.
    pub answer: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Points earned.
    pub score: f64,
    /// Points possible.
    pub max_score: f64,
    /// A sentence for the student.
    pub feedback: String,
    /// A draw where a formula is wrong.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub counterexample: Option<Counterexample>,
}

/// How many draws were used and why some were skipped.
#[derive(Debug, Clone, Serialize)]
pub struct DrawInfo {
    /// Draws the formulas were checked at.
    pub used: usize,
    /// Draws skipped.
    pub skipped: usize,
    /// Why, one line per reason with its count.
    pub reasons: Vec<String>,
}

/// The graded submission.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// Each answer.
    pub answers: Vec<AnswerResult>,
    /// Points earned.
    pub score: f64,
    /// Points possible.
    pub max_score: f64,
    /// The draws.
    pub draws: DrawInfo,
}

/// A checker for one problem: the draws are solved once at construction.
#[derive(Debug, Clone)]
pub struct Checker {
    model: Model,
    base: Truth,
    draws: Vec<Truth>,
    skipped: Vec<String>,
    /// Truth with every angle parameter's number taken as radians (a calculator in the wrong mode).
    degrees_as_radians: Option<Truth>,
    /// Exponents ∂ln|u|/∂ln p at the first draw: `[unknown][param]` (NaN where undefined).
    exponents: Vec<Vec<f64>>,
    formula_tol: f64,
    default_tol: Tolerance,
    quantities: Vec<(String, f64, Option<Tolerance>)>,
    angle_params: Vec<bool>,
}

fn invalid(e: impl Into<String>) -> (Verdict, String) {
    (Verdict::Invalid, e.into())
}

impl Checker {
    /// Solves the problem at its given parameters and at the draws.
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
    /// When the problem cannot be solved at its own parameters, when too few draws can be
    /// solved, or when the exercise names a quantity the problem does not have.
    pub fn new(problem: &crate::Problem, exercise: Option<&Exercise>) -> Result<Checker, Error> {
        let params = &problem.parameter_values()?;
        let model = problem.model();
        let ex = exercise.cloned().unwrap_or_default();
        let n_draws = ex.draws.unwrap_or(MIN_DRAWS).max(MIN_DRAWS);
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
        let base = truth(model, params, true).map_err(|e| {
            Error::new(
                e.kind,
                e.path.clone(),
                format!(
                    "the exercise cannot be solved at its own parameters: {}",
                    e.message
                ),
            )
        })?;
        let mut rng = Rng::new(seed);
        let mut draws = Vec::with_capacity(n_draws);
        let mut skipped = Vec::new();
        let mut attempts = 0;
        while draws.len() < n_draws && attempts < 10 * n_draws {
            attempts += 1;
            let Ok(p) = draw_params(model, params, &angle_params, &mut rng) else {
                skipped.push("a parameter range could not be evaluated".to_string());
                continue;
            };
            match truth(model, &p, false) {
                Ok(t) => draws.push(t),
                Err(e) => skipped.push(skip_reason(&e)),
            }
        }
        if draws.len() < n_draws.min(MIN_DRAWS) {
            return Err(Error::new(
                ErrorKind::NoConvergence,
                "parameters",
                format!(
                    "only {} of {attempts} random parameter draws could be solved; formula answers cannot be checked",
                    draws.len()
                ),
            )
            .hint("narrow the parameters' ranges to where the mechanism assembles away from singular positions"));
        }
        // degrees taken for radians: angle parameters' numbers in degrees, used as radians
        let degrees_as_radians = if angle_params.iter().any(|&a| a) {
            let p: Vec<f64> = params
                .iter()
                .zip(&angle_params)
                .map(|(v, &a)| if a { v.to_degrees() } else { *v })
                .collect();
            truth(model, &p, false).ok()
        } else {
            None
        };
        let exponents = truth_exponents(model, &draws[0].params, &draws[0].unknowns);
        let mut quantities = Vec::new();
        for (i, q) in ex.quantities.iter().enumerate() {
            let path = format!("exercise.quantities[{i}]");
            if let Err(msg) = resolve_target(model, &q.name) {
                return Err(Error::new(ErrorKind::Invalid, format!("{path}.name"), msg));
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
            quantities.push((q.name.clone(), points, q.tolerance));
        }
        if quantities.is_empty() {
            quantities = model
                .unknowns
                .iter()
                .map(|(n, _)| (n.clone(), 1.0, None))
                .collect();
        }
        Ok(Checker {
            model: model.clone(),
            base,
            draws,
            skipped,
            degrees_as_radians,
            exponents,
            formula_tol,
            default_tol,
            quantities,
            angle_params,
        })
    }

    /// The draws used and skipped.
    pub fn draw_info(&self) -> DrawInfo {
        let mut counts: IndexMap<&str, usize> = IndexMap::new();
        for r in &self.skipped {
            *counts.entry(r.as_str()).or_insert(0) += 1;
        }
        DrawInfo {
            used: self.draws.len(),
            skipped: self.skipped.len(),
            reasons: counts.iter().map(|(r, n)| format!("{n} × {r}")).collect(),
        }
    }

    /// Grades a set of answers (name → number or formula).
    pub fn check(&self, answers: &IndexMap<String, String>) -> CheckReport {
        let mut results = Vec::new();
        let mut seen = Vec::new();
        for (name, points, tol) in &self.quantities {
            seen.push(name.clone());
            let r = match answers.get(name) {
                Some(a) => self.check_one(name, a, *points, tol.unwrap_or(self.default_tol)),
                None => AnswerResult {
                    name: name.clone(),
                    answer: String::new(),
                    verdict: Verdict::Incorrect,
                    score: 0.0,
                    max_score: *points,
                    feedback: "no answer given".to_string(),
                    counterexample: None,
                },
            };
            results.push(r);
        }
        for (name, a) in answers {
            if !seen.contains(name) {
                results.push(self.check_one(name, a, 1.0, self.default_tol));
            }
        }
        let score = results.iter().map(|r| r.score).sum();
        let max_score = results.iter().map(|r| r.max_score).sum();
        CheckReport {
            answers: results,
            score,
            max_score,
            draws: self.draw_info(),
        }
    }

    /// Grades one answer.
    pub fn check_one(&self, name: &str, answer: &str, points: f64, tol: Tolerance) -> AnswerResult {
        let (verdict, feedback, counterexample) = match resolve_target(&self.model, name) {
            Err(msg) => (Verdict::Invalid, msg, None),
            Ok(target) => self.assess(&target, name, answer.trim(), tol),
        };
        AnswerResult {
            name: name.to_string(),
            answer: answer.to_string(),
            verdict,
            score: if verdict == Verdict::Correct {
                points
            } else {
                0.0
            },
            max_score: points,
            feedback,
            counterexample,
        }
    }

    fn n_params(&self) -> usize {
        self.model.params.len()
    }

    /// Slot layout for student formulas: parameters, then coordinates, then magnitudes.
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
            for (m, &li) in self.model.magnitude_loads.iter().enumerate() {
                if self.model.load(li).name == name {
                    return Some(np + nc + m);
                }
            }
        }
        None
    }

    fn parse(&self, text: &str, step: bool) -> Result<Expr, String> {
        match Expr::parse(text, &|n| self.slot_of(n, step)) {
            Ok(e) => Ok(e),
            Err(e) => {
                if let Some(bad) = e.unknown_name.as_deref() {
                    let asked = self.model.unknowns.iter().any(|(n, _)| n == bad)
                        || self.model.coord_index(bad).is_some();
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

    fn vars(&self, t: &Truth, s: Option<&Sample>) -> Vec<f64> {
        let mut v = t.params.clone();
        match s {
            Some(s) => {
                v.extend(&s.q);
                v.extend(&s.u);
            }
            None => {
                v.extend(std::iter::repeat_n(
                    f64::NAN,
                    self.model.coords.len() + self.model.magnitude_loads.len(),
                ));
            }
        }
        v
    }

    fn expected(&self, target: &Target, t: &Truth) -> f64 {
        match target {
            Target::Unknown(i) => t.unknowns[*i],
            Target::Velocity {
                pt, axis, coord, ..
            } => t.velocity[pt.index()][*coord][*axis],
            _ => f64::NAN,
        }
    }

    fn param_map(&self, params: &[f64]) -> IndexMap<String, f64> {
        self.model
            .params
            .iter()
            .zip(params)
            .map(|(p, v)| (p.name.clone(), *v))
            .collect()
    }
}
