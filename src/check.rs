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

use crate::elements::Action;
use crate::equilibrium::Equilibrium;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::{Expr, Func};
use crate::fmt::fmt_num;
use crate::format::{Exercise, Tolerance};
use crate::model::{Model, PointId, UnknownTarget};
use crate::sample::Rng;
use crate::solve::{equilibrium, NEAR_SINGULAR};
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

/// A configuration sample for checking Q, V and the equilibrium equation.
#[derive(Debug, Clone)]
struct Sample {
    /// Only the magnitudes differ from the equilibrium (the configuration is the equilibrium's).
    u_only: bool,
    q: Vec<f64>,
    u: Vec<f64>,
    forces: Vec<f64>,
    scales: Vec<f64>,
}

/// Everything the right answers are at one parameter draw: solved once, reused for every
/// submission.
#[derive(Debug, Clone)]
struct Truth {
    params: Vec<f64>,
    /// Unknown values, in `Model::unknowns` order.
    unknowns: Vec<f64>,
    /// ∂r/∂q_j of every model point: `[point][coord]`.
    velocity: Vec<Vec<[f64; 2]>>,
    samples: Vec<Sample>,
    /// Derivation-based wrong answers: (sentence, unknown values).
    variants: Vec<(String, Vec<f64>)>,
}

/// What a name asks for.
#[derive(Debug, Clone, PartialEq)]
enum Target {
    Unknown(usize),
    Velocity {
        pt: PointId,
        axis: usize,
        coord: usize,
        label: String,
    },
    Q(usize),
    V,
    Equation(usize),
}

impl Target {
    fn is_step_formula(&self) -> bool {
        matches!(self, Target::Q(_) | Target::V | Target::Equation(_))
    }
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
                if self.model.loads[li].name == name {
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
                if let Some(rest) = e.message.strip_prefix("unknown name '") {
                    let bad = rest.trim_end_matches('\'');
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
            } => t.velocity[pt.0][*coord][*axis],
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

    fn assess(
        &self,
        target: &Target,
        name: &str,
        answer: &str,
        tol: Tolerance,
    ) -> (Verdict, String, Option<Counterexample>) {
        if answer.is_empty() {
            let (v, m) = invalid("the answer is empty");
            return (v, m, None);
        }
        let step = target.is_step_formula();
        let text = match target {
            Target::Equation(_) => match answer.split_once('=') {
                Some((l, r)) if !r.contains('=') => format!("({l}) - ({r})"),
                Some(_) => {
                    let (v, m) = invalid("an equation has one '=': write lhs = rhs");
                    return (v, m, None);
                }
                None => answer.to_string(),
            },
            _ => answer.to_string(),
        };
        let expr = match self.parse(&text, step) {
            Ok(e) => e,
            Err(m) => return (Verdict::Invalid, m, None),
        };
        if step {
            let (v, m) = self.assess_step(target, name, &expr);
            return (v, m, None);
        }
        if expr.is_constant() {
            return self.assess_number(target, name, &expr, tol);
        }
        self.assess_formula(target, name, &expr)
    }

    fn assess_number(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
        tol: Tolerance,
    ) -> (Verdict, String, Option<Counterexample>) {
        let got = match expr.eval::<f64>(&[]) {
            Ok(v) => v,
            Err(e) => {
                let (v, m) = invalid(format!("the number is undefined: {e}"));
                return (v, m, None);
            }
        };
        let want = self.expected(target, &self.base);
        if number_matches(got, want, tol) {
            return (
                Verdict::Correct,
                format!("correct: {name} = {}", fmt_num(want)),
                None,
            );
        }
        let mut fb = format!(
            "{name} = {} is not right ({})",
            fmt_num(got),
            describe_tol(tol)
        );
        if let Some(why) = self.explain_values(
            target,
            name,
            &[got],
            &[want],
            std::slice::from_ref(&self.base),
            Some(tol),
        ) {
            fb = format!("{fb}: {why}");
        } else if let (Some(t), Target::Unknown(_)) = (&self.degrees_as_radians, target) {
            if number_matches(got, self.expected(target, t), tol) {
                fb = format!("{fb}: your value is what the formula gives with the angles' degrees taken as radians: set your calculator to degrees (or convert)");
            }
        }
        (Verdict::Incorrect, fb, None)
    }

    fn eval_at_draws(&self, expr: &Expr, truths: &[Truth]) -> Result<Vec<f64>, (usize, String)> {
        truths
            .iter()
            .enumerate()
            .map(|(d, t)| {
                expr.eval::<f64>(&self.vars(t, None))
                    .map_err(|e| (d, e.to_string()))
            })
            .collect()
    }

    fn assess_formula(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
    ) -> (Verdict, String, Option<Counterexample>) {
        let want: Vec<f64> = self
            .draws
            .iter()
            .map(|t| self.expected(target, t))
            .collect();
        let got = match self.eval_at_draws(expr, &self.draws) {
            Ok(g) => g,
            Err((d, why)) => {
                let ce = Counterexample {
                    parameters: self.param_map(&self.draws[d].params),
                    expected: want[d],
                    got: f64::NAN,
                };
                return (
                    Verdict::Invalid,
                    format!("the formula is undefined ({why}) at a draw where {name} is defined"),
                    Some(ce),
                );
            }
        };
        let floor = want.iter().fold(0.0f64, |a, v| a.max(v.abs())) * 1e-9;
        let bad = (0..want.len()).find(|&d| !close(got[d], want[d], self.formula_tol, floor));
        let Some(d) = bad else {
            let info = self.draw_info();
            let skipped = if info.skipped > 0 {
                format!(" ({} skipped: {})", info.skipped, info.reasons.join("; "))
            } else {
                String::new()
            };
            return (
                Verdict::Correct,
                format!(
                    "correct: agrees with the solver at {} random parameter draws{skipped}",
                    info.used
                ),
                None,
            );
        };
        let ce = Counterexample {
            parameters: self.param_map(&self.draws[d].params),
            expected: want[d],
            got: got[d],
        };
        let mut fb = format!(
            "{name} is not right: at {} the right value is {}, yours is {}",
            ce.parameters
                .iter()
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect::<Vec<_>>()
                .join(", "),
            fmt_num(want[d]),
            fmt_num(got[d])
        );
        let why = self
            .explain_values(target, name, &got, &want, &self.draws, None)
            .or_else(|| self.explain_transforms(target, name, expr, &want))
            .or_else(|| self.explain_scaling(target, name, expr));
        if let Some(w) = why {
            fb = format!("{fb}. {}", capitalize(&w));
        }
        (Verdict::Incorrect, fb, Some(ce))
    }

    /// (a) and (b) on values: constant factors, reciprocals, parameter factors, and the
    /// derivation-based wrong answers.
    fn explain_values(
        &self,
        target: &Target,
        name: &str,
        got: &[f64],
        want: &[f64],
        truths: &[Truth],
        tol: Option<Tolerance>,
    ) -> Option<String> {
        let same = |a: &[f64], b: &[f64]| -> bool {
            a.iter().zip(b).all(|(x, y)| match tol {
                Some(t) => number_matches(*x, *y, t),
                None => close(*x, *y, 1e-6, 0.0),
            })
        };
        let scaled = |c: f64| -> Vec<f64> { want.iter().map(|w| w * c).collect() };
        let hint = self.displacement_hint(target);
        // derivation-based wrong answers first: they name the mistake
        if let Target::Unknown(i) = target {
            if let Some(first) = truths.first() {
                for (k, (sentence, _)) in first.variants.iter().enumerate() {
                    let vals: Vec<f64> = truths
                        .iter()
                        .map(|t| t.variants.get(k).map_or(f64::NAN, |v| v.1[*i]))
                        .collect();
                    if same(got, &vals) && !same(got, want) {
                        return Some(format!("your {name} is what you get when {sentence}"));
                    }
                }
            }
        }
        if same(got, &scaled(-1.0)) {
            return Some(format!(
                "your {name} has the wrong sign; check the signs of the virtual-work terms{hint}"
            ));
        }
        for (c, words) in [
            (2.0, "twice"),
            (0.5, "half"),
            (-2.0, "minus twice"),
            (-0.5, "minus half"),
        ] {
            if same(got, &scaled(c)) {
                return Some(format!("your {name} is {words} the correct value{hint}"));
            }
        }
        let deg = std::f64::consts::PI / 180.0;
        if same(got, &scaled(1.0 / deg)) || same(got, &scaled(deg)) {
            return Some(format!(
                "your {name} is off by a factor of 180/π: degrees and radians are mixed"
            ));
        }
        let recip: Vec<f64> = want.iter().map(|w| 1.0 / w).collect();
        if same(got, &recip) {
            return Some(format!(
                "your {name} is the reciprocal of the correct value: it is upside down"
            ));
        }
        if tol.is_none() {
            for (pi, p) in self.model.params.iter().enumerate() {
                let extra: Vec<f64> = want
                    .iter()
                    .zip(truths)
                    .map(|(w, t)| w * t.params[pi])
                    .collect();
                let missing: Vec<f64> = want
                    .iter()
                    .zip(truths)
                    .map(|(w, t)| w / t.params[pi])
                    .collect();
                if same(got, &extra) {
                    return Some(format!("your {name} has an extra factor {}", p.name));
                }
                if same(got, &missing) {
                    return Some(format!("your {name} is missing a factor {}", p.name));
                }
            }
            // a constant factor, whatever it is
            let r0 = got[0] / want[0];
            if r0.is_finite() && r0 != 0.0 && same(got, &scaled(r0)) {
                return Some(format!(
                    "your {name} is {} times the correct value: a constant factor is off{hint}",
                    fmt_num(r0)
                ));
            }
        }
        None
    }

    /// tan↔cot and sin↔cos in the student's own formula; angles taken in degrees.
    fn explain_transforms(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
        want: &[f64],
    ) -> Option<String> {
        let floor = want.iter().fold(0.0f64, |a, v| a.max(v.abs())) * 1e-9;
        if self.angle_params.iter().any(|&a| a) {
            for (factor, words) in [
                (
                    180.0 / std::f64::consts::PI,
                    "treats the angles as degrees, but they are in radians",
                ),
                (
                    std::f64::consts::PI / 180.0,
                    "converts the angles from degrees, but they are already in radians",
                ),
            ] {
                let g: Option<Vec<f64>> = self
                    .draws
                    .iter()
                    .map(|t| {
                        let mut v = self.vars(t, None);
                        for (i, a) in self.angle_params.iter().enumerate() {
                            if *a {
                                v[i] *= factor;
                            }
                        }
                        expr.eval::<f64>(&v).ok()
                    })
                    .collect();
                if let Some(g) = g {
                    if g.iter()
                        .zip(want)
                        .all(|(x, y)| close(*x, *y, self.formula_tol, floor))
                    {
                        return Some(format!("your {name} {words}"));
                    }
                }
            }
        }
        for (a, b, words) in [
            (Func::Tan, Func::Cot, "tan and cot are swapped"),
            (Func::Sin, Func::Cos, "sin and cos are swapped"),
        ] {
            let t = swap_funcs(expr, a, b);
            if &t == expr {
                continue;
            }
            if let Ok(g) = self.eval_at_draws(&t, &self.draws) {
                if g.iter()
                    .zip(want)
                    .all(|(x, y)| close(*x, *y, self.formula_tol, floor))
                {
                    return Some(format!(
                        "in your {name}, {words}{}",
                        self.displacement_hint(target)
                    ));
                }
            }
        }
        None
    }

    /// (c): how the answer scales with each parameter, against how the right answer does.
    fn explain_scaling(&self, target: &Target, name: &str, expr: &Expr) -> Option<String> {
        let Target::Unknown(i) = target else {
            return None;
        };
        let t = &self.draws[0];
        let mut parts = Vec::new();
        for (pi, p) in self.model.params.iter().enumerate() {
            let kt = self.exponents[*i][pi];
            if !kt.is_finite() || t.params[pi] == 0.0 {
                continue;
            }
            if self.angle_params[pi] {
                // compare ∂ln|u|/∂θ (not log-log: an angle has no scale)
                let Some(ks) = student_exponent(expr, &self.vars(t, None), pi) else {
                    continue;
                };
                let (ks, kt) = (ks / t.params[pi], kt / t.params[pi]);
                if (ks - kt).abs() > 0.05 * kt.abs().max(0.1) {
                    parts.push(format!(
                        "your {name} varies with {} differently from the right answer; check the trigonometric factors of the virtual displacements",
                        p.name
                    ));
                }
                continue;
            }
            let Some(ks) = student_exponent(expr, &self.vars(t, None), pi) else {
                continue;
            };
            if (ks - kt).abs() > 0.05 {
                parts.push(format!(
                    "your {name} {} but should {}",
                    describe_exponent(&p.name, ks, true),
                    describe_exponent(&p.name, kt, false)
                ));
            }
            if parts.len() == 2 {
                break;
            }
        }
        if parts.is_empty() {
            None
        } else {
            Some(parts.join("; "))
        }
    }

    /// "; check δx_C" for the point where an unknown magnitude acts.
    fn displacement_hint(&self, target: &Target) -> String {
        let Target::Unknown(i) = target else {
            return String::new();
        };
        let UnknownTarget::Load(li) = self.model.unknowns[*i].1 else {
            return String::new();
        };
        let Some(pt) = self.model.loads[li].kind.point() else {
            return String::new();
        };
        let t = &self.base;
        let (mut best, mut axis) = (0.0, 0);
        for c in &t.velocity[pt.0] {
            for (a, v) in c.iter().enumerate() {
                if v.abs() > best {
                    best = v.abs();
                    axis = a;
                }
            }
        }
        let label = point_name(&self.model, pt);
        format!("; check δ{}_{label}", if axis == 0 { "x" } else { "y" })
    }

    fn assess_step(&self, target: &Target, name: &str, expr: &Expr) -> (Verdict, String) {
        let nc = self.model.coords.len();
        let np = self.n_params();
        for t in &self.draws {
            for s in &t.samples {
                let vars = self.vars(t, Some(s));
                let ok = match target {
                    Target::Q(j) => match expr.eval::<f64>(&vars) {
                        Ok(v) => close(v, s.forces[*j], self.formula_tol, s.scales[*j] * 1e-9),
                        Err(e) => {
                            return (Verdict::Invalid, format!("{name} is undefined here ({e})"))
                        }
                    },
                    Target::V => {
                        // −∂V/∂q_j must equal Q_j for every coordinate
                        let mut all = true;
                        for j in 0..nc {
                            let dv: Vec<Dual64> = vars
                                .iter()
                                .enumerate()
                                .map(|(k, &x)| Dual64::new(x, if k == np + j { 1.0 } else { 0.0 }))
                                .collect();
                            match expr.eval(&dv) {
                                Ok(v) => {
                                    all &= close(
                                        -v.eps,
                                        s.forces[j],
                                        self.formula_tol,
                                        s.scales[j] * 1e-9,
                                    )
                                }
                                Err(e) => {
                                    return (Verdict::Invalid, format!("V is undefined here ({e})"))
                                }
                            }
                        }
                        all
                    }
                    Target::Equation(j) => {
                        if !std::ptr::eq(s, &t.samples[0]) {
                            continue; // the whole draw is judged at once, below
                        }
                        match self.equation_holds(expr, t, *j) {
                            Ok(ok) => ok,
                            Err(e) => {
                                return (
                                    Verdict::Invalid,
                                    format!("the equation is undefined here ({e})"),
                                )
                            }
                        }
                    }
                    _ => true,
                };
                if !ok {
                    let what = match target {
                        Target::Q(j) => format!(
                            "{name} does not match the generalized force: at {} it is {}, yours gives {}",
                            self.describe_state(t, s),
                            fmt_num(s.forces[*j]),
                            fmt_num(expr.eval::<f64>(&vars).unwrap_or(f64::NAN))
                        ),
                        Target::V => format!(
                            "−∂V/∂q of your V does not equal the generalized forces (at {}); check each load's potential: m g y, ½ k s², −F·r",
                            self.describe_state(t, s)
                        ),
                        _ => format!(
                            "your equation is not the equilibrium equation of {} up to a constant factor (at {})",
                            self.model.coords[match target { Target::Equation(j) => *j, _ => 0 }].name,
                            self.describe_state(t, s)
                        ),
                    };
                    return (Verdict::Incorrect, what);
                }
            }
        }
        (
            Verdict::Correct,
            format!(
                "correct: {name} agrees with the solver's derivation at {} draws",
                self.draws.len()
            ),
        )
    }

    /// An equation g = 0 is the equilibrium equation of coordinate j up to a nonzero factor
    /// (which may depend on the configuration) when it holds at the equilibrium, does not vanish
    /// where Q_j does not, and, at the equilibrium configuration with other magnitudes, is
    /// proportional to Q_j by one factor.
    fn equation_holds(
        &self,
        expr: &Expr,
        t: &Truth,
        j: usize,
    ) -> Result<bool, crate::expr::EvalError> {
        let g: Vec<f64> = t
            .samples
            .iter()
            .map(|s| expr.eval::<f64>(&self.vars(t, Some(s))))
            .collect::<Result<_, _>>()?;
        let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if gmax == 0.0 {
            return Ok(false); // identically zero: not an equation
        }
        if g[0].abs() > 1e-6 * gmax {
            return Ok(false); // does not hold at the equilibrium
        }
        let mut ratio: Option<f64> = None;
        for (s, gv) in t.samples.iter().zip(&g).skip(1) {
            let q = s.forces[j];
            if q.abs() <= 1e-9 * s.scales[j] {
                continue;
            }
            if gv.abs() <= 1e-9 * gmax || !gv.is_finite() {
                return Ok(false);
            }
            if s.u_only {
                let r = gv / q;
                match ratio {
                    None => ratio = Some(r),
                    Some(r0) if !close(r, r0, self.formula_tol, 0.0) => return Ok(false),
                    _ => {}
                }
            }
        }
        Ok(true)
    }

    fn describe_state(&self, t: &Truth, s: &Sample) -> String {
        let mut parts: Vec<String> = self
            .model
            .params
            .iter()
            .zip(&t.params)
            .filter(|(p, _)| self.model.coord_index(&p.name).is_none())
            .map(|(p, v)| format!("{} = {}", p.name, fmt_num(*v)))
            .collect();
        for (c, v) in self.model.coords.iter().zip(&s.q) {
            parts.push(format!("{} = {}", c.name, fmt_num(*v)));
        }
        for (m, v) in self.model.magnitude_loads.iter().zip(&s.u) {
            parts.push(format!("{} = {}", self.model.loads[*m].name, fmt_num(*v)));
        }
        parts.join(", ")
    }
}

fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

fn check_tolerance(t: &Tolerance, path: &str) -> Result<(), Error> {
    let ok = match *t {
        Tolerance::Relative(r) => r > 0.0 && r < 1.0,
        Tolerance::Absolute(a) => a > 0.0 && a.is_finite(),
        Tolerance::Sigfigs(n) => (1..=15).contains(&n),
    };
    if ok {
        Ok(())
    } else {
        Err(Error::new(
            ErrorKind::Invalid,
            path,
            "relative must be in (0, 1), absolute positive, sigfigs in 1..=15",
        ))
    }
}

fn describe_tol(t: Tolerance) -> String {
    match t {
        Tolerance::Relative(r) => format!("to within {}%", fmt_num(r * 100.0)),
        Tolerance::Absolute(a) => format!("to within ±{}", fmt_num(a)),
        Tolerance::Sigfigs(n) => format!("to {n} significant figures"),
    }
}

/// Whether a number matches a right value under a tolerance mode.
pub fn number_matches(got: f64, want: f64, tol: Tolerance) -> bool {
    if !got.is_finite() || !want.is_finite() {
        return false;
    }
    match tol {
        Tolerance::Relative(r) => (got - want).abs() <= r * want.abs() || got == want,
        Tolerance::Absolute(a) => (got - want).abs() <= a,
        Tolerance::Sigfigs(n) => round_sig(got, n) == round_sig(want, n),
    }
}

fn round_sig(v: f64, n: u32) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let e = v.abs().log10().floor() as i32;
    let f = 10f64.powi(n as i32 - 1 - e);
    (v * f).round() / f
}

fn close(got: f64, want: f64, tol: f64, floor: f64) -> bool {
    got.is_finite() && (got - want).abs() <= tol * want.abs().max(floor)
}

fn describe_exponent(p: &str, k: f64, present: bool) -> String {
    let (grow, fall, none) = if present {
        ("grows with", "falls with", "does not depend on")
    } else {
        ("grow with", "fall with", "not depend on")
    };
    let round = |k: f64| {
        let r = (k * 2.0).round() / 2.0;
        if (k - r).abs() < 0.02 {
            fmt_num(r)
        } else {
            format!("{k:.2}")
        }
    };
    if k.abs() < 0.05 {
        format!("{none} {p}")
    } else if k > 0.0 {
        if (k - 1.0).abs() < 0.02 {
            format!("{grow} {p} (in proportion)")
        } else {
            format!("{grow} {p} (like {p}^{})", round(k))
        }
    } else if (k + 1.0).abs() < 0.02 {
        format!("{fall} {p} as 1/{p}")
    } else {
        format!("{fall} {p} as 1/{p}^{}", round(-k))
    }
}

fn student_exponent(expr: &Expr, vars: &[f64], pi: usize) -> Option<f64> {
    let mut d: Vec<Dual64> = vars.iter().map(|&v| Dual64::from(v)).collect();
    d[pi] = Dual64::new(vars[pi], 1.0);
    let v = expr.eval(&d).ok()?;
    if v.re == 0.0 {
        return None;
    }
    Some(v.eps * vars[pi] / v.re)
}

fn swap_funcs(e: &Expr, a: Func, b: Func) -> Expr {
    let f = |x: &Expr| Box::new(swap_funcs(x, a, b));
    match e {
        Expr::Num(_) | Expr::Var(_) => e.clone(),
        Expr::Neg(x) => Expr::Neg(f(x)),
        Expr::Add(x, y) => Expr::Add(f(x), f(y)),
        Expr::Sub(x, y) => Expr::Sub(f(x), f(y)),
        Expr::Mul(x, y) => Expr::Mul(f(x), f(y)),
        Expr::Div(x, y) => Expr::Div(f(x), f(y)),
        Expr::Pow(x, y) => Expr::Pow(f(x), f(y)),
        Expr::Call(g, args) => {
            let g2 = if *g == a {
                b
            } else if *g == b {
                a
            } else {
                *g
            };
            Expr::Call(g2, args.iter().map(|x| swap_funcs(x, a, b)).collect())
        }
    }
}

/// Parameters that are angles: written with `deg`, or giving an angle coordinate's value.
fn angle_parameters(model: &Model) -> Vec<bool> {
    let mut out = vec![false; model.params.len()];
    for c in &model.coords {
        if c.is_angle() {
            if let Some(Expr::Var(i)) = &c.value {
                if *i < out.len() {
                    out[*i] = true;
                }
            }
        }
    }
    out
}

/// One parameter draw: inside the declared ranges; where none is declared, a default that
/// respects physics: positive values stay positive (×0.5…1.5), angles move ±10°, zero stays.
fn draw_params(
    model: &Model,
    given: &[f64],
    angles: &[bool],
    rng: &mut Rng,
) -> Result<Vec<f64>, Error> {
    let mut values: Vec<f64> = Vec::with_capacity(model.params.len());
    for (i, p) in model.params.iter().enumerate() {
        let v = match &p.range {
            Some([lo, hi]) => {
                let lo = lo
                    .eval(&values)
                    .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?;
                let hi = hi
                    .eval(&values)
                    .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?;
                rng.uniform(lo.min(hi), lo.max(hi))
            }
            None if angles[i] => given[i] + rng.uniform(-10f64.to_radians(), 10f64.to_radians()),
            None if p.value.is_constant() => given[i] * rng.uniform(0.5, 1.5),
            None => p
                .value
                .eval(&values)
                .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?,
        };
        values.push(v);
    }
    Ok(values)
}

fn skip_reason(e: &Error) -> String {
    match e.kind {
        ErrorKind::Singular => "at or near a singular position".to_string(),
        ErrorKind::Assembly => "the mechanism does not assemble there".to_string(),
        ErrorKind::NoConvergence => "Newton's method did not converge there".to_string(),
        _ => format!("not solvable there ({})", e.message),
    }
}

/// What a quantity name asks for.
fn resolve_target(model: &Model, name: &str) -> Result<Target, String> {
    if let Some(i) = model.unknowns.iter().position(|(n, _)| n == name) {
        return Ok(Target::Unknown(i));
    }
    let coord = |s: &str| model.coord_index(s);
    if let Some(c) = name.strip_prefix("Q_").and_then(coord) {
        return Ok(Target::Q(c));
    }
    if name == "V" {
        return Ok(Target::V);
    }
    if name == "equilibrium" && model.coords.len() == 1 {
        return Ok(Target::Equation(0));
    }
    if let Some(c) = name.strip_prefix("equilibrium_").and_then(coord) {
        return Ok(Target::Equation(c));
    }
    for (prefix, axis) in [("dx_", 0), ("dy_", 1)] {
        if let Some(rest) = name.strip_prefix(prefix) {
            if let Some((p, q)) = rest.rsplit_once("/d") {
                let c = coord(q).ok_or_else(|| {
                    format!(
                        "\"{q}\" in {name} is not a coordinate; the coordinates are {}",
                        quoted_list(model.coords.iter().map(|c| c.name.as_str()))
                    )
                })?;
                let pt = resolve_point(model, p)?;
                return Ok(Target::Velocity {
                    pt,
                    axis,
                    coord: c,
                    label: p.to_string(),
                });
            }
        }
    }
    let mut names: Vec<String> = model.unknowns.iter().map(|(n, _)| n.clone()).collect();
    for c in &model.coords {
        names.push(format!("Q_{}", c.name));
    }
    names.push("V".to_string());
    if model.coords.len() == 1 {
        names.push("equilibrium".to_string());
    } else {
        names.extend(
            model
                .coords
                .iter()
                .map(|c| format!("equilibrium_{}", c.name)),
        );
    }
    let q = model
        .coords
        .first()
        .map_or("q".to_string(), |c| c.name.clone());
    names.push(format!("dx_P/d{q}"));
    names.push(format!("dy_P/d{q}"));
    Err(format!(
        "\"{name}\" is not a quantity of this problem; it has {}",
        quoted_list(names.iter().map(String::as_str))
    ))
}

fn resolve_point(model: &Model, p: &str) -> Result<PointId, String> {
    if let Some(l) = model.load_index(p) {
        if let Some(point) = model.loads[l].kind.point() {
            return Ok(point);
        }
    }
    if let Some(j) = model.joints.iter().find(|j| j.name == p) {
        if let Some(pt) = j.kind.points().first() {
            return Ok(*pt);
        }
    }
    let full: Vec<usize> = model
        .points
        .iter()
        .enumerate()
        .filter(|(_, pd)| {
            pd.body.is_some() && (pd.label == p || pd.label.split_once('.').map(|x| x.1) == Some(p))
        })
        .map(|(i, _)| i)
        .collect();
    let exact: Vec<usize> = full
        .iter()
        .copied()
        .filter(|&i| model.points[i].label == p)
        .collect();
    if let [i] = exact.as_slice() {
        return Ok(PointId(*i));
    }
    if let [i] = full.as_slice() {
        return Ok(PointId(*i));
    }
    if full.len() > 1 {
        return Err(format!(
            "point \"{p}\" is ambiguous: {}",
            quoted_list(full.iter().map(|&i| model.points[i].label.as_str()))
        ));
    }
    Err(format!(
        "\"{p}\" is not a point, load or joint of this problem; write a load's or joint's name, or body.point"
    ))
}

/// A short name for a point: a joint's name if a joint sits at it, else `body.point`.
fn point_name(model: &Model, pt: PointId) -> String {
    use crate::model::JointKind;
    model
        .joints
        .iter()
        .find(|j| !matches!(j.kind, JointKind::Slider { .. }) && j.kind.points().contains(&pt))
        .map_or_else(|| model.points[pt.0].label.clone(), |j| j.name.clone())
}

/// Solves one draw and records everything the checks need.
fn truth(model: &Model, params: &[f64], is_base: bool) -> Result<Truth, Error> {
    let inst = model.instantiate(params)?;
    let eq = Equilibrium::new(model, &inst)?;
    let (ev, report, _) = equilibrium(&eq)?;
    if !is_base && report.condition_number > NEAR_SINGULAR {
        return Err(Error::new(
            ErrorKind::Singular,
            "",
            "near a singular position",
        ));
    }
    let unknowns = ev.unknown_values(model);
    let velocity: Vec<Vec<[f64; 2]>> = (0..model.points.len())
        .map(|i| {
            ev.dpdq
                .iter()
                .map(|col| virtual_work::point_velocity(&eq.k, PointId(i), &ev.p, col))
                .collect()
        })
        .collect();
    // samples: the equilibrium, and configurations and magnitudes around it
    let mut rng = Rng::new(
        params
            .iter()
            .fold(17u64, |h, v| h.rotate_left(7) ^ v.to_bits()),
    );
    let mut samples = Vec::new();
    let l = inst.length_scale;
    let n_samples = if ev.u.is_empty() { 3 } else { 5 };
    for k in 0..n_samples {
        let u_only = k >= 3;
        let q: Vec<f64> =
            ev.q.iter()
                .zip(&model.coords)
                .map(|(v, c)| {
                    if k == 0 || u_only {
                        *v
                    } else if c.is_angle() {
                        v + rng.uniform(-0.15, 0.15)
                    } else {
                        v + rng.uniform(-0.05, 0.05) * l
                    }
                })
                .collect();
        let u: Vec<f64> =
            ev.u.iter()
                .map(|v| {
                    if k == 0 {
                        *v
                    } else {
                        v * rng.uniform(0.5, 1.5) + rng.uniform(-1.0, 1.0)
                    }
                })
                .collect();
        match eq.evaluate_at(&q, &u, &ev.p) {
            Ok(e) => samples.push(Sample {
                u_only,
                q,
                u,
                forces: e.forces,
                scales: e.scales,
            }),
            // the first sample is the equilibrium itself: the steps are judged against it
            Err(e) if k == 0 => return Err(e),
            Err(_) => {}
        }
    }
    let variants = if !model.magnitude_loads.is_empty()
        && model.unknowns.len() == model.magnitude_loads.len()
    {
        wrong_variants(model, &eq, &ev)
    } else if !model.unknowns.is_empty() {
        wrong_variants_nonlinear(model, &eq, &ev)
    } else {
        Vec::new()
    };
    Ok(Truth {
        params: params.to_vec(),
        unknowns,
        velocity,
        samples,
        variants,
    })
}

/// The derivation-based wrong answers of a problem whose unknowns are all load magnitudes:
/// from the virtual-work table at the equilibrium, re-solve the linear system with one known
/// term's sign flipped, one known term dropped, or sin and cos swapped in one load's virtual
/// displacement ((δx, δy) → (−δy, −δx), exact for a point on a rotating bar).
fn wrong_variants(
    model: &Model,
    eq: &Equilibrium,
    ev: &crate::equilibrium::Evaluation,
) -> Vec<(String, Vec<f64>)> {
    let n = eq.k.coords.len();
    let nu = eq.nu();
    let ones = vec![1.0; nu];
    let Ok(unit) = eq.evaluate_at(&ev.q, &ones, &ev.p) else {
        return Vec::new();
    };
    // term rows: contributions per unit magnitude for unknown terms
    let terms = &eq.terms;
    let mut rows: Vec<Vec<f64>> = unit.table.clone();
    // the sin↔cos version of each term that acts at a point
    let swapped: Vec<Option<Vec<f64>>> = terms
        .iter()
        .map(|t| {
            let (pt, f) = term_point_force(eq, t, &unit.p, &ones)?;
            Some(
                unit.dpdq
                    .iter()
                    .map(|col| {
                        let v = virtual_work::point_velocity(&eq.k, pt, &unit.p, col);
                        f[0] * (-v[1]) + f[1] * (-v[0])
                    })
                    .collect(),
            )
        })
        .collect();
    let solve = |rows: &[Vec<f64>]| -> Option<Vec<f64>> {
        let mut a = nalgebra::DMatrix::zeros(n, nu);
        let mut q0 = nalgebra::DVector::zeros(n);
        for (t, term) in terms.iter().enumerate() {
            for j in 0..n {
                match model.loads[term.load].unknown {
                    Some(i) => a[(j, i)] += rows[t][j],
                    None => q0[j] += rows[t][j],
                }
            }
        }
        let u: nalgebra::DVector<f64> = a.lu().solve(&(-q0))?;
        u.iter().all(|v| v.is_finite()).then(|| {
            // in Model::unknowns order (all are magnitudes here)
            model
                .unknowns
                .iter()
                .map(|(_, t)| match *t {
                    UnknownTarget::Load(l) => u[model.loads[l].unknown.unwrap_or(0)],
                    UnknownTarget::Coordinate(_) => f64::NAN,
                })
                .collect()
        })
    };
    let mut out = Vec::new();
    for (t, term) in terms.iter().enumerate() {
        let known = model.loads[term.load].unknown.is_none();
        if known {
            let saved = rows[t].clone();
            rows[t] = saved.iter().map(|v| -v).collect();
            if let Some(u) = solve(&rows) {
                out.push((
                    format!("the virtual work of {} has the wrong sign", term.label),
                    u,
                ));
            }
            rows[t] = vec![0.0; n];
            if let Some(u) = solve(&rows) {
                out.push((format!("you leave out the work of {}", term.label), u));
            }
            rows[t] = saved;
        }
        if let Some(sw) = &swapped[t] {
            let saved = std::mem::replace(&mut rows[t], sw.clone());
            if let Some(u) = solve(&rows) {
                let pt = term_point_force(eq, term, &unit.p, &ones).map(|x| x.0);
                let label = pt.map_or(term.label.clone(), |p| point_name(model, p));
                out.push((format!("sin and cos are swapped in the virtual displacement of {label} (where {} acts)", term.label), u));
            }
            rows[t] = saved;
        }
    }
    // keep only variants that differ from the right answer
    let right = ev.unknown_values(model);
    out.retain(|(_, u)| u.iter().zip(&right).any(|(a, b)| !close(*a, *b, 1e-6, 0.0)));
    out
}

/// The same library of wrong answers where coordinates are unknown: each modified equilibrium
/// Q(z) + δ(z) = 0 (one known term's sign flipped, one dropped, sin and cos swapped in one
/// virtual displacement) is solved by Newton's method from the right answer, with a
/// finite-difference Jacobian (a few unknowns, a few variants per draw). Variants that do not
/// converge nearby are left out.
fn wrong_variants_nonlinear(
    model: &Model,
    eq: &Equilibrium,
    ev: &crate::equilibrium::Evaluation,
) -> Vec<(String, Vec<f64>)> {
    #[derive(Clone, Copy)]
    enum Change {
        Flip,
        Drop,
        Swap,
    }
    let n = eq.k.coords.len();
    let l = eq.k.inst.length_scale;
    // z: the unknowns in Model::unknowns order
    let to_qu = |z: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let (mut q, mut u) = (ev.q.clone(), ev.u.clone());
        for ((_, t), v) in model.unknowns.iter().zip(z) {
            match *t {
                UnknownTarget::Coordinate(c) => q[c] = *v,
                UnknownTarget::Load(li) => u[model.loads[li].unknown.unwrap_or(0)] = *v,
            }
        }
        (q, u)
    };
    let residual = |z: &[f64], t: usize, change: Change| -> Option<Vec<f64>> {
        let (q, u) = to_qu(z);
        let e = eq.evaluate_at(&q, &u, &ev.p).ok()?;
        let row = &e.table[t];
        let delta: Vec<f64> = match change {
            Change::Flip => row.iter().map(|v| -2.0 * v).collect(),
            Change::Drop => row.iter().map(|v| -v).collect(),
            Change::Swap => {
                let (pt, f) = term_point_force(eq, &eq.terms[t], &e.p, &e.u)?;
                e.dpdq
                    .iter()
                    .zip(row)
                    .map(|(col, v)| {
                        let w = virtual_work::point_velocity(&eq.k, pt, &e.p, col);
                        f[0] * (-w[1]) + f[1] * (-w[0]) - v
                    })
                    .collect()
            }
        };
        Some(
            e.forces
                .iter()
                .zip(delta)
                .enumerate()
                .map(|(j, (a, b))| (a + b) * eq.weight(j))
                .collect(),
        )
    };
    let z0 = ev.unknown_values(model);
    let scale = eq.scale(ev).max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for (t, term) in eq.terms.iter().enumerate() {
        let known = model.loads[term.load].unknown.is_none();
        let mut changes = Vec::new();
        if known {
            changes.push((
                Change::Flip,
                format!("the virtual work of {} has the wrong sign", term.label),
            ));
            changes.push((
                Change::Drop,
                format!("you leave out the work of {}", term.label),
            ));
        }
        if term_point_force(eq, term, &ev.p, &ev.u).is_some() {
            changes.push((Change::Swap, format!("sin and cos are swapped in the virtual displacement of the point where {} acts", term.label)));
        }
        'variant: for (change, sentence) in changes {
            let mut z = z0.clone();
            for _ in 0..30 {
                let Some(r) = residual(&z, t, change) else {
                    continue 'variant;
                };
                if r.iter().fold(0.0f64, |a, v| a.max(v.abs())) <= 1e-11 * scale {
                    out.push((sentence, z));
                    continue 'variant;
                }
                // finite-difference Jacobian in z
                let mut jac = nalgebra::DMatrix::zeros(n, z.len());
                for (c, (_, tgt)) in model.unknowns.iter().enumerate() {
                    let h = 1e-7
                        * match *tgt {
                            UnknownTarget::Coordinate(ci) if !model.coords[ci].is_angle() => l,
                            UnknownTarget::Coordinate(_) => 1.0,
                            UnknownTarget::Load(_) => z[c].abs().max(1.0),
                        };
                    let mut zp = z.clone();
                    zp[c] += h;
                    let Some(rp) = residual(&zp, t, change) else {
                        continue 'variant;
                    };
                    for j in 0..n {
                        jac[(j, c)] = (rp[j] - r[j]) / h;
                    }
                }
                let rhs = nalgebra::DVector::from_iterator(n, r.iter().map(|v| -v));
                let Some(step) = jac.lu().solve(&rhs) else {
                    continue 'variant;
                };
                // stay near the right answer: a wrong answer a student writes is a small change
                let big = step
                    .iter()
                    .any(|s| !s.is_finite() || s.abs() > 2.0 * l.max(1.0));
                if big {
                    continue 'variant;
                }
                for (zi, s) in z.iter_mut().zip(step.iter()) {
                    *zi += s;
                }
            }
        }
    }
    out.retain(|(_, u)| u.iter().zip(&z0).any(|(a, b)| !close(*a, *b, 1e-6, 0.0)));
    out
}

/// The point and force of a term that acts at one point (forces, tethers, gravity).
fn term_point_force(
    eq: &Equilibrium,
    t: &virtual_work::Term,
    p: &[f64],
    u: &[f64],
) -> Option<(PointId, [f64; 2])> {
    let s = eq.k.model.loads[t.load].unknown.map_or(1.0, |i| u[i]);
    match virtual_work::applied(&eq.k, t, p, s).as_slice() {
        [Action::Force(pt, f)] => Some((*pt, *f)),
        _ => None,
    }
}

/// ∂ln|u_i|/∂ln p_k of the right answers at one draw, by central differences of re-solves.
fn truth_exponents(model: &Model, params: &[f64], unknowns: &[f64]) -> Vec<Vec<f64>> {
    let h = 1e-5;
    let mut out = vec![vec![f64::NAN; params.len()]; unknowns.len()];
    for k in 0..params.len() {
        if params[k] == 0.0 {
            continue;
        }
        let at = |f: f64| -> Option<Vec<f64>> {
            let mut p = params.to_vec();
            p[k] *= f;
            // only the answers are needed here, not the samples and variants of a draw
            let inst = model.instantiate(&p).ok()?;
            let eq = Equilibrium::new(model, &inst).ok()?;
            let (ev, _, _) = equilibrium(&eq).ok()?;
            Some(ev.unknown_values(model))
        };
        let (Some(up), Some(down)) = (at(1.0 + h), at(1.0 - h)) else {
            continue;
        };
        for i in 0..unknowns.len() {
            if up[i] != 0.0 && down[i] != 0.0 && up[i].signum() == down[i].signum() {
                out[i][k] =
                    (up[i].abs().ln() - down[i].abs().ln()) / ((1.0 + h).ln() - (1.0 - h).ln());
            }
        }
    }
    out
}

/// Parses `--answer` text: `NAME = EXPR`.
///
/// # Errors
/// When there is no `=`.
pub fn parse_answer(s: &str) -> Result<(String, String), Error> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.trim().to_string())),
        _ => Err(Error::new(
            ErrorKind::Invalid,
            "--answer",
            format!("\"{s}\" is not NAME = ANSWER"),
        )
        .hint("for example --answer 'R = F/(2*tan(theta))'")),
    }
}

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

fn verdict_word(v: Verdict) -> &'static str {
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
