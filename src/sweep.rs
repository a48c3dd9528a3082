//! Equilibrium paths: a parameter swept from one value to another, each step solved from the
//! previous step's solution (continuation), so that the answer follows one branch.
//!
//! Between steps the sweep watches three things, and locates each by bisection on the
//! parameter: a singular position (the equations for the unknown magnitudes lose rank — a
//! toggle; no finite answer holds the mechanism there: the branch stops and the sweep goes on
//! past it as a new branch), a fold (the branch turns back: continuation fails or jumps; the
//! sweep goes on at the stable equilibrium nearest the branch's end — where the mechanism
//! snaps to — or, without one, from the file's guesses) and a change of stability (an
//! eigenvalue of the reduced stiffness crosses zero).

use crate::error::{quoted_list, Error, ErrorKind};
use crate::model::Model;
use crate::solution::{Solution, StabilityKind};
use crate::solve::{solve_near, Search};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// Most steps a sweep may take.
pub const MAX_STEPS: usize = 10_000;

/// The longest a sweep may take: each step gives Newton up to 2 s and a fold a search for
/// every equilibrium, so the steps alone do not bound the time.
pub const TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(60);

/// One step of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The parameter's value.
    pub value: f64,
    /// Which branch (0, 1, …): a new one begins past a singular position or a fold.
    pub branch: usize,
    /// The unknowns found (empty where none was).
    pub unknowns: IndexMap<String, f64>,
    /// Each member's axial force, tension positive (a structure's; absent when there is none).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub members: IndexMap<String, f64>,
    /// The equilibrium's stability (absent where none was found).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stability: Option<StabilityKind>,
    /// Why no equilibrium was found at this step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// What happened between two steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A singular (toggle) position: the unknown magnitudes grow without bound; the branch
    /// stops here.
    Singular,
    /// The branch turns back (a limit point): beyond it there is no equilibrium on it.
    Fold,
    /// The stability of the branch changes.
    StabilityChange,
}

/// A singular position, fold or change of stability, located between two steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepEvent {
    /// What.
    pub kind: EventKind,
    /// Where, to the bisection's precision (1e-9 of the sweep's span).
    pub at: f64,
    /// The steps it lies between.
    pub between: [f64; 2],
    /// A sentence for the report.
    pub message: String,
}

/// An equilibrium path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The parameter swept.
    pub parameter: String,
    /// Whether the parameter is an angle (its values are radians).
    pub angle: bool,
    /// One row per step, in order.
    pub rows: Vec<SweepRow>,
    /// Singular positions, folds and changes of stability, in order.
    pub events: Vec<SweepEvent>,
}

/// A solved step to continue from.
struct Step {
    value: f64,
    q: Vec<f64>,
    p: Vec<f64>,
    sol: Solution,
    sign: f64,
}

/// Sweeps parameter `name` from `from` to `to` in `steps` equal steps.
///
/// # Errors
/// [`ErrorKind::Invalid`] for a parameter the problem does not have, FROM = TO, 0 steps or
/// more than [`MAX_STEPS`], values that are not finite; [`ErrorKind::Limit`] past
/// [`TIME_LIMIT`].
pub(crate) fn sweep(
    model: &Model,
    base: &[f64],
    name: &str,
    (from, to): (f64, f64),
    steps: usize,
) -> Result<Sweep, Error> {
    sweep_within(model, base, (name, (from, to), steps), TIME_LIMIT)
}

/// [`sweep`] with the time limit `limit`.
fn sweep_within(
    model: &Model,
    base: &[f64],
    (name, (from, to), steps): (&str, (f64, f64), usize),
    limit: std::time::Duration,
) -> Result<Sweep, Error> {
    let deadline = std::time::Instant::now() + limit;
    let idx = model.param_index(name).ok_or_else(|| {
        Error::new(
            ErrorKind::Invalid,
            "parameter",
            format!("\"{name}\" is not a parameter of the problem"),
        )
        .hint(format!(
            "parameters are {}",
            quoted_list(model.params.iter().map(|p| p.name.as_str()))
        ))
    })?;
    check_range((from, to), steps, "parameter", MAX_STEPS)?;
    let at = |v: f64| {
        let mut p = base.to_vec();
        p[idx] = v;
        p
    };
    let mut out = Sweep {
        parameter: name.to_string(),
        angle: model.params[idx].in_degrees,
        rows: Vec::new(),
        events: Vec::new(),
    };
    let span = (to - from).abs();
    let mut branch = 0;
    let mut last: Option<Step> = None;
    for i in 0..=steps {
        if std::time::Instant::now() >= deadline {
            return Err(past_time_limit(
                ("sweep", "values (each one an equilibrium)"),
                limit,
                (i, steps + 1),
                "ask for fewer steps or a shorter range",
            ));
        }
        let v = from + (to - from) * i as f64 / steps as f64;
        let next = match &last {
            Some(l) => continued(model, l, &at, v),
            None => fresh(model, &at(v), v),
        };
        match (next, last.take()) {
            (Ok(s), Some(l)) => {
                if let Some(kind) = crossing(&l, &s) {
                    let e = locate(model, &l, &at, v, span, kind);
                    out.events.push(e);
                    if kind == EventKind::Singular {
                        branch += 1;
                    }
                }
                out.rows.push(row(&s, branch));
                last = Some(s);
            }
            (Ok(s), None) => {
                if !out.rows.is_empty() {
                    branch += 1;
                }
                out.rows.push(row(&s, branch));
                last = Some(s);
            }
            (Err(first), Some(l)) => {
                // the branch ends between l and v: where, and why
                let e = branch_end(model, &l, &at, (v, &first), span);
                let fold = e.kind == EventKind::Fold;
                out.events.push(e);
                // on past it where the mechanism allows
                let next = if fold {
                    snapped(model, &at(v), v, &l)
                } else {
                    fresh(model, &at(v), v)
                };
                match next {
                    Ok(s) => {
                        branch += 1;
                        out.rows.push(row(&s, branch));
                        last = Some(s);
                    }
                    Err(e) => out.rows.push(failed(v, branch, &e.message)),
                }
            }
            (Err(e), None) => out.rows.push(failed(v, branch, &e.message)),
        }
    }
    Ok(out)
}

/// The error of a `what` (a sweep, an energy curve) stopped at its time limit `limit` after
/// `done` of its `total` `points`; `hint` says what to ask for instead.
pub(crate) fn past_time_limit(
    (what, points): (&str, &str),
    limit: std::time::Duration,
    (done, total): (usize, usize),
    hint: &str,
) -> Error {
    Error::new(
        ErrorKind::Limit,
        "steps",
        format!(
            "the {what} reached the time limit of {} s after {done} of its {total} {points}",
            limit.as_secs()
        ),
    )
    .hint(hint)
}

/// FROM..TO and the number of steps, checked: `option` names the range in messages
/// (`parameter`, `range`), `max` is the most steps allowed.
pub(crate) fn check_range(
    (from, to): (f64, f64),
    steps: usize,
    option: &str,
    max: usize,
) -> Result<(), Error> {
    if !(from.is_finite() && to.is_finite()) {
        return Err(Error::new(
            ErrorKind::Invalid,
            option,
            "the range's ends must be finite numbers",
        ));
    }
    if from == to {
        return Err(Error::new(
            ErrorKind::Invalid,
            option,
            format!("the range is empty: FROM = TO = {from}"),
        )
        .hint("give two different ends, e.g. theta='10 deg..80 deg'"));
    }
    if steps == 0 || steps > max {
        return Err(Error::new(
            ErrorKind::Invalid,
            "steps",
            format!("{steps} steps: at least 1 and at most {max}"),
        ));
    }
    Ok(())
}

fn row(s: &Step, branch: usize) -> SweepRow {
    SweepRow {
        value: s.value,
        branch,
        unknowns: s.sol.unknowns.clone(),
        members: s
            .sol
            .members
            .iter()
            .filter_map(|(n, m)| m.force.map(|f| (n.clone(), f)))
            .collect(),
        stability: Some(s.sol.stability.kind),
        error: None,
    }
}

fn failed(v: f64, branch: usize, why: &str) -> SweepRow {
    SweepRow {
        value: v,
        branch,
        unknowns: IndexMap::new(),
        members: IndexMap::new(),
        stability: None,
        error: Some(why.to_string()),
    }
}

/// A continuation step's effort: Newton from the last solution, no fallbacks (they would land
/// on another branch), at most two seconds.
fn near_search() -> Search {
    Search {
        fallbacks: false,
        deadline: std::time::Instant::now() + std::time::Duration::from_secs(2),
    }
}

/// Where a mechanism goes past a fold: of the equilibria at `v` (Newton from a grid of
/// guesses, for one or two unknown coordinates), the stable one nearest the branch's last
/// configuration — where it snaps to; else the one the file's guesses lead to.
fn snapped(model: &Model, params: &[f64], v: f64, from: &Step) -> Result<Step, Error> {
    let all = crate::solve::all_equilibria(model, params).unwrap_or_default();
    let distance = |s: &Solution| -> f64 {
        model
            .coords
            .iter()
            .zip(&from.q)
            .filter(|(c, _)| c.unknown)
            .map(|(c, q)| (s.coordinates.get(&c.name).copied().unwrap_or(f64::NAN) - q).abs())
            .sum()
    };
    let nearest = all
        .into_iter()
        .filter(|s| s.stability.kind == StabilityKind::Stable)
        .min_by(|a, b| distance(a).total_cmp(&distance(b)));
    match nearest {
        Some(sol) => {
            let q = model
                .coords
                .iter()
                .map(|c| sol.coordinates.get(&c.name).copied().unwrap_or(0.0))
                .collect();
            let p = model.positions(&sol.poses);
            Ok(step(model, v, sol, q, p))
        }
        None => fresh(model, params, v),
    }
}

/// Solves at `v` from the file's guesses.
fn fresh(model: &Model, params: &[f64], v: f64) -> Result<Step, Error> {
    let (sol, q, p) = solve_near(model, params, None, &Search::default())?;
    Ok(step(model, v, sol, q, p))
}

fn step(model: &Model, value: f64, sol: Solution, q: Vec<f64>, p: Vec<f64>) -> Step {
    let sign = determinant_sign(model, &sol);
    Step {
        value,
        q,
        p,
        sol,
        sign,
    }
}

/// Solves at `v` by continuation from `l`: in one step, else in 2, 4, … 64 smaller ones; a
/// solution that jumped (an angle moved by more than half a radian in one small step) is not
/// on the branch.
fn continued(model: &Model, l: &Step, at: &dyn Fn(f64) -> Vec<f64>, v: f64) -> Result<Step, Error> {
    let mut last_err = None;
    for k in [1usize, 2, 4, 8, 16, 32, 64] {
        let mut cur: (Vec<f64>, Vec<f64>) = (l.q.clone(), l.p.clone());
        let mut found = None;
        for s in 1..=k {
            let w = l.value + (v - l.value) * s as f64 / k as f64;
            match solve_near(model, &at(w), Some((&cur.0, &cur.1)), &near_search()) {
                Ok((sol, q, p)) if !jumped(model, &cur.0, &q) => {
                    cur = (q.clone(), p.clone());
                    if s == k {
                        found = Some(step(model, v, sol, q, p));
                    }
                }
                Ok(_) => {
                    last_err = Some(Error::new(
                        ErrorKind::NoConvergence,
                        "",
                        "the solution jumped to another branch",
                    ));
                    break;
                }
                Err(e) => {
                    last_err = Some(e);
                    break;
                }
            }
        }
        if let Some(f) = found {
            return Ok(f);
        }
    }
    Err(last_err.unwrap_or_else(|| Error::new(ErrorKind::NoConvergence, "", "continuation failed")))
}

/// Whether an unknown coordinate moved too far for one continuation step.
fn jumped(model: &Model, q0: &[f64], q1: &[f64]) -> bool {
    model
        .coords
        .iter()
        .zip(q0.iter().zip(q1))
        .any(|(c, (a, b))| c.unknown && c.is_angle() && (a - b).abs() > 0.5)
}

/// The sign of the determinant of the equations for the unknowns: for unknown magnitudes the
/// matrix of their coefficients in Q, for unknown coordinates the reduced stiffness (the
/// product of its eigenvalues). 0 when there is none.
fn determinant_sign(model: &Model, sol: &Solution) -> f64 {
    let coords_unknown = model.coords.iter().any(|c| c.unknown);
    if coords_unknown {
        let e = &sol.stability.eigenvalues;
        if e.is_empty() {
            return 0.0;
        }
        return e.iter().map(|v| v.signum()).product();
    }
    let mags: Vec<&String> = sol.unknowns.keys().collect();
    let rows: Vec<&crate::solution::GeneralizedForce> = sol.generalized_forces.values().collect();
    let n = mags.len();
    if n == 0 || rows.len() != n {
        return 0.0;
    }
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        rows[i].coefficients.get(mags[j]).copied().unwrap_or(0.0)
    });
    m.determinant().signum()
}

/// What happened between two solved steps: with unknown coordinates, a change of the
/// stability; with unknown magnitudes only, a sign change of the determinant of their
/// equations (a singular position between).
fn crossing(l: &Step, s: &Step) -> Option<EventKind> {
    if has_unknown_coordinates(s) {
        (s.sol.stability.kind != l.sol.stability.kind).then_some(EventKind::StabilityChange)
    } else {
        (l.sign * s.sign < 0.0).then_some(EventKind::Singular)
    }
}

fn has_unknown_coordinates(s: &Step) -> bool {
    s.sol
        .unknowns
        .keys()
        .any(|k| s.sol.coordinates.contains_key(k))
}

/// Bisects between step `l` and the value `v` for where `same` stops holding of the
/// continuation from the last value where it held, to 1e-9 of the span; returns the place.
fn bisect(
    model: &Model,
    l: &Step,
    at: &dyn Fn(f64) -> Vec<f64>,
    v: f64,
    span: f64,
    same: &mut dyn FnMut(&Result<Step, Error>) -> bool,
) -> f64 {
    let (mut lo, mut hi) = (l.value, v);
    let mut from = None::<Step>;
    for _ in 0..60 {
        if (hi - lo).abs() <= 1e-9 * span {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let next = continued(model, from.as_ref().unwrap_or(l), at, mid);
        if same(&next) {
            lo = mid;
            from = next.ok();
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Locates where the determinant changes sign (`Singular`) or the stability does, between
/// `l` and `v`. A step with no answer is past it: at a singular position itself there is none.
fn locate(
    model: &Model,
    l: &Step,
    at: &dyn Fn(f64) -> Vec<f64>,
    v: f64,
    span: f64,
    kind: EventKind,
) -> SweepEvent {
    let place = bisect(model, l, at, v, span, &mut |next| match next {
        Ok(s) if kind == EventKind::Singular => s.sign == l.sign,
        Ok(s) => s.sol.stability.kind == l.sol.stability.kind,
        Err(_) => false,
    });
    event(kind, place, [l.value, v])
}

/// Locates where the branch from `l` ends before `v` (where continuation first failed, with
/// `first`): a singular position when the solver says so there, else a fold.
fn branch_end(
    model: &Model,
    l: &Step,
    at: &dyn Fn(f64) -> Vec<f64>,
    (v, first): (f64, &Error),
    span: f64,
) -> SweepEvent {
    // with the configuration given, only the equations for the magnitudes can fail: a
    // singular position, unless the mechanism no longer assembles
    let singular_error = |e: &Error| {
        e.kind == ErrorKind::Singular
            || (!has_unknown_coordinates(l) && e.kind != ErrorKind::Assembly)
    };
    let mut singular = singular_error(first);
    let place = bisect(model, l, at, v, span, &mut |next| match next {
        Ok(_) => true,
        Err(e) => {
            singular = singular_error(e);
            false
        }
    });
    let kind = if singular {
        EventKind::Singular
    } else {
        EventKind::Fold
    };
    event(kind, place, [l.value, v])
}

/// An event at `place`, with its sentence.
fn event(kind: EventKind, place: f64, between: [f64; 2]) -> SweepEvent {
    let x = crate::fmt::fmt_num(place);
    let message = match kind {
        EventKind::Singular => format!(
            "singular position at {x}: the unknowns grow without bound there (a toggle); the branch stops and the sweep goes on past it where an equilibrium exists"
        ),
        EventKind::StabilityChange => format!(
            "the stability changes at {x} (an eigenvalue of the reduced stiffness crosses zero)"
        ),
        EventKind::Fold => format!(
            "the branch turns back at {x} (a limit point): no equilibrium on it beyond; the mechanism snaps to the nearest stable equilibrium, where the sweep goes on"
        ),
    };
    SweepEvent {
        kind,
        at: place,
        between,
        message,
    }
}

impl SweepRow {
    /// An unknown's value, or a member's force, by name.
    pub fn value_of(&self, name: &str) -> Option<f64> {
        self.unknowns
            .get(name)
            .or_else(|| self.members.get(name))
            .copied()
    }
}

impl Sweep {
    /// The rows as CSV: the parameter, the branch, each unknown, the stability, the error.
    pub fn csv(&self) -> String {
        let names = self.columns();
        let mut out = format!("{},branch", csv_field(&self.parameter));
        for n in &names {
            out.push(',');
            out.push_str(&csv_field(n));
        }
        out.push_str(",stability,error\n");
        for r in &self.rows {
            out.push_str(&format!("{:e},{}", r.value, r.branch));
            for n in &names {
                out.push(',');
                if let Some(v) = r.value_of(n) {
                    out.push_str(&format!("{v:e}"));
                }
            }
            out.push(',');
            out.push_str(r.stability.map_or("", |s| s.as_str()));
            out.push(',');
            out.push_str(&csv_field(r.error.as_deref().unwrap_or("")));
            out.push('\n');
        }
        out
    }

    /// The names of the values the rows carry: the unknowns, then the members' forces (a
    /// member that is also an unknown once).
    pub fn columns(&self) -> Vec<&String> {
        let mut names: Vec<&String> = Vec::new();
        for r in &self.rows {
            for k in r.unknowns.keys().chain(r.members.keys()) {
                if !names.contains(&k) {
                    names.push(k);
                }
            }
        }
        names
    }

    /// A readable table and the events.
    pub fn text(&self) -> String {
        use crate::fmt::fmt_num;
        let mut out = format!("Equilibrium path over {}\n", self.parameter);
        for r in &self.rows {
            let deg = if self.angle {
                format!(" ({}°)", fmt_num(r.value.to_degrees()))
            } else {
                String::new()
            };
            let vals: Vec<String> = r
                .unknowns
                .iter()
                .chain(
                    r.members
                        .iter()
                        .filter(|(k, _)| !r.unknowns.contains_key(*k)),
                )
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect();
            let what = match (&r.error, r.stability) {
                (Some(e), _) => format!("no equilibrium: {e}"),
                (None, Some(s)) => format!("{}  {s}", vals.join(", ")),
                (None, None) => vals.join(", "),
            };
            out.push_str(&format!(
                "  {} = {}{deg}  [branch {}]  {what}\n",
                self.parameter,
                fmt_num(r.value),
                r.branch
            ));
        }
        if !self.events.is_empty() {
            out.push_str("\nEvents\n");
            for e in &self.events {
                out.push_str(&format!("  {}\n", e.message));
            }
        }
        out
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_past_its_time_limit_is_refused_saying_how_far_it_got() {
        let text = include_str!("../problems/rod_pivot.json");
        let problem = crate::Problem::from_json(text).expect("a bundled problem");
        let model = problem.model();
        let name = model.params[0].name.clone();
        let base = model.parameter_values(&[]).expect("its parameters");
        let range = (base[0], base[0] * 1.5 + 1.0);
        // within the limit: every value
        let s = sweep_within(model, &base, (&name, range, 4), TIME_LIMIT).expect("a sweep");
        assert_eq!(s.rows.len(), 5);
        // no time at all: refused, the values done and the way out named
        let e = sweep_within(model, &base, (&name, range, 4), std::time::Duration::ZERO)
            .expect_err("past the limit");
        assert_eq!(e.kind, ErrorKind::Limit);
        let text = e.to_string();
        assert!(text.contains("after 0 of its 5 values"), "{text}");
        assert!(text.contains("fewer steps"), "{text}");
    }
}
