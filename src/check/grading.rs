//! Grading one answer: a number against the value at the file's parameters, a formula at every
//! graded draw, a step by its invariant; and the tolerances.

use super::*;
use crate::tolerances::{CHECK_ZERO_FLOOR, EQUATION_HOLDS, EQUATION_PARALLEL};

type Assessed = (Verdict, String, Option<Counterexample>);

/// Why an equation is not the equilibrium equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum EqFault {
    /// It does not hold at the equilibrium.
    NotHolding,
    /// It holds everywhere.
    Identity,
    /// It holds, but its gradient vanishes there (it does not determine the unknown).
    Degenerate,
    /// It holds, but its gradient is not Q_j's: another equation is mixed in.
    Mixed,
}

/// Where a formula fails among the graded points, in words that do not give the point away.
pub(super) fn where_graded(set: &DrawSet, i: usize) -> &'static str {
    if i == 0 {
        "at the file's own parameters"
    } else if i <= set.corners {
        "at a corner of the parameters' ranges (each parameter at an end of its range)"
    } else {
        "at some of the random parameter draws graded (which are not shown)"
    }
}

impl Checker {
    pub(super) fn assess(
        &self,
        target: &Target,
        name: &str,
        answer: &str,
        tol: Tolerance,
    ) -> Assessed {
        if answer.is_empty() {
            let (v, m) = invalid("the answer is empty");
            return (v, m, None);
        }
        let text = match target {
            Target::Equation(_) | Target::Eom(_) => match answer.split_once('=') {
                Some((l, r)) if !r.contains('=') => format!("({l}) - ({r})"),
                Some(_) => {
                    let (v, m) = invalid("an equation has one '=': write lhs = rhs");
                    return (v, m, None);
                }
                None => answer.to_string(),
            },
            _ => answer.to_string(),
        };
        // a zero-force member may be answered "zero"
        let text =
            if matches!(target, Target::Member(_)) && text.trim().eq_ignore_ascii_case("zero") {
                "0".to_string()
            } else {
                text
            };
        // in steps (and a virtual displacement is one) a coordinate's name is the coordinate
        let step = !matches!(target, Target::Unknown(_) | Target::Member(_));
        let expr = match self.parse(&text, step) {
            Ok(e) => e,
            Err(m) => return (Verdict::Invalid, m, None),
        };
        if target.is_step_formula() {
            let dynamic = matches!(target, Target::T | Target::Eom(_))
                || (matches!(target, Target::Q(_) | Target::V) && self.model.is_dynamic());
            let (v, m) = if dynamic {
                self.assess_dyn_step(target, name, &expr)
            } else {
                self.assess_step(target, name, &expr)
            };
            return (v, m, None);
        }
        if expr.is_constant() {
            return self.assess_number(target, name, &expr, tol);
        }
        self.assess_formula(target, name, &expr)
    }

    pub(super) fn assess_number(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
        tol: Tolerance,
    ) -> Assessed {
        let got = match expr.eval::<f64>(&[]) {
            Ok(v) => v,
            Err(e) => {
                let (v, m) = invalid(format!("the number is undefined: {e}"));
                return (v, m, None);
            }
        };
        let want = self.expected(target, &self.base);
        // a relative tolerance of a right value that vanishes (a zero-force member) is judged
        // against the quantity's own scale
        let near_zero = matches!(tol, Tolerance::Relative(_))
            && (got - want).abs() <= CHECK_ZERO_FLOOR * self.scale_of(target, &self.base);
        if number_matches(got, want, tol) || near_zero {
            return (
                Verdict::Correct,
                format!("{name} = {} ({})", fmt_num(want), describe_tol(tol)),
                None,
            );
        }
        let mut fb = format!(
            "{name} = {} is not right ({})",
            fmt_num(got),
            describe_tol(tol)
        );
        let base = std::slice::from_ref(&self.base);
        let why = self
            .explain_values(target, name, &[got], &[want], base, Some(tol))
            .or_else(|| self.other_equilibrium(target, name, &[got], base, Some(tol)))
            .or_else(|| match (self.degrees_as_radians(), target) {
                (Some(t), Target::Unknown(_)) if number_matches(got, self.expected(target, t), tol) => {
                    Some("your value is what the formula gives with the angles' degrees taken as radians: set your calculator to degrees (or convert)".to_string())
                }
                _ => None,
            });
        if let Some(why) = why {
            fb = format!("{fb}: {why}");
        }
        (Verdict::Incorrect, fb, None)
    }

    /// The student's values at a set of draws (non-finite where the formula is undefined).
    pub(super) fn values_at(&self, expr: &Expr, set: &DrawSet) -> Vec<f64> {
        expr.eval_many(&set.cols(), set.truths.len())
    }

    /// Why the formula is undefined at a draw (its equilibrium values in the slots).
    fn undefined_why(&self, expr: &Expr, t: &Truth) -> String {
        match expr.eval::<f64>(&t.sample_vars(&t.samples[0])) {
            Err(e) => e.to_string(),
            Ok(_) => "the value is not a finite number".to_string(),
        }
    }

    pub(super) fn assess_formula(&self, target: &Target, name: &str, expr: &Expr) -> Assessed {
        let set = match self.graded() {
            Ok(s) => s,
            Err(e) => {
                let (v, m) = invalid(format!(
                    "formula answers cannot be graded in this exercise ({}); ask the instructor",
                    e.message
                ));
                return (v, m, None);
            }
        };
        let got = self.values_at(expr, set);
        let tol = self.formula_tol;
        let (wants, floors) = self.right_values(target, set);
        // the first graded point where the formula is undefined or off, if any
        let bad = got
            .iter()
            .zip(wants.iter())
            .zip(floors.iter())
            .position(|((g, w), f)| !close(*g, *w, tol, *f));
        if let Some(i) = bad.filter(|&i| !got[i].is_finite()) {
            let why = self.undefined_why(expr, &set.truths[i]);
            let at = self.shown_undefined(expr).map_or_else(
                || where_graded(set, i).to_string(),
                |t| format!("at {}", self.describe_params(&t.params)),
            );
            return (
                Verdict::Invalid,
                format!("the formula is undefined ({why}) {at}, where {name} is defined"),
                None,
            );
        }
        let Some(i) = bad else {
            let info = self.draw_info();
            let skipped = if info.skipped > 0 {
                format!(" ({} skipped: {})", info.skipped, info.reasons.join("; "))
            } else {
                String::new()
            };
            return (
                Verdict::Correct,
                format!(
                    "agrees with the solver at the file's parameters, {} corners of the ranges and {} random parameter draws{skipped}",
                    info.corners, info.used
                ),
                None,
            );
        };
        // what is shown comes from the shown draws only
        let shown = self.shown();
        let sgot = self.values_at(expr, shown);
        let (swant, sfloor) = self.right_values(target, shown);
        let differs = (0..swant.len()).find(|&d| !close(sgot[d], swant[d], tol, sfloor[d]));
        let (mut fb, ce) = match differs {
            Some(d) => {
                let ce = Counterexample {
                    parameters: self.param_map(&shown.truths[d].params),
                    expected: swant[d],
                    got: sgot[d],
                };
                (
                    format!(
                        "{name} is not right: at {} the right value is {}, yours is {}",
                        self.describe_params(&shown.truths[d].params),
                        fmt_num(swant[d]),
                        fmt_num(sgot[d])
                    ),
                    Some(ce),
                )
            }
            None => (
                format!("{name} is not right {}", where_graded(set, i)),
                None,
            ),
        };
        if differs.is_some() {
            let why = self
                .explain_values(target, name, &sgot, &swant, &shown.truths, None)
                .or_else(|| self.other_equilibrium(target, name, &sgot, &shown.truths, None))
                .or_else(|| self.explain_transforms(target, name, expr, &swant))
                .or_else(|| self.explain_scaling(target, name, expr));
            if let Some(w) = why {
                fb = format!("{fb}. {}", capitalize(&w));
            }
        } else if shown.truths.is_empty() {
            // nothing to show
        } else {
            fb.push_str(", though it agrees at the draws shown in feedback: it is wrong in part of the ranges only");
        }
        (Verdict::Incorrect, fb, ce)
    }

    /// The right values of a quantity at every draw of a set, and the floor each is compared
    /// with near zero (kept per set for the unknowns, computed for the other quantities).
    fn right_values<'s>(
        &self,
        target: &Target,
        set: &'s DrawSet,
    ) -> (std::borrow::Cow<'s, [f64]>, std::borrow::Cow<'s, [f64]>) {
        use std::borrow::Cow;
        if let Target::Unknown(u) = target {
            let (w, f) = &set.unknown_cols[*u];
            return (Cow::Borrowed(w), Cow::Borrowed(f));
        }
        let (w, f): (Vec<f64>, Vec<f64>) = set
            .truths
            .iter()
            .map(|t| {
                (
                    self.expected(target, t),
                    CHECK_ZERO_FLOOR * self.scale_of(target, t),
                )
            })
            .unzip();
        (Cow::Owned(w), Cow::Owned(f))
    }

    /// A shown draw where the formula is undefined.
    fn shown_undefined(&self, expr: &Expr) -> Option<&Truth> {
        let shown = self.shown();
        let got = self.values_at(expr, shown);
        let d = got.iter().position(|v| !v.is_finite())?;
        shown.truths.get(d)
    }

    /// Whether a step holds at one draw: `Ok(None)` when it does, `Ok(Some(sample))` at the
    /// first sample where it does not, `Err` where it is undefined.
    fn step_fails(
        &self,
        target: &Target,
        expr: &Expr,
        t: &Truth,
    ) -> Result<Option<usize>, crate::expr::EvalError> {
        let nc = self.model.coords.len();
        let np = self.n_params();
        let tol = self.formula_tol;
        if let Target::Equation(j) = target {
            return Ok(self.equation_fault(expr, t, *j)?.map(|_| 0));
        }
        for (k, s) in t.samples.iter().enumerate() {
            let vars = t.sample_vars(s);
            let ok = match target {
                Target::Q(j) => {
                    let v = expr.eval::<f64>(&vars)?;
                    close(v, s.forces[*j], tol, s.scales[*j] * CHECK_ZERO_FLOOR)
                }
                Target::V => {
                    // −∂V/∂q_j must equal Q_j for every coordinate
                    let mut all = true;
                    for j in 0..nc {
                        let dv: Vec<Dual64> = vars
                            .iter()
                            .enumerate()
                            .map(|(k, &x)| Dual64::new(x, if k == np + j { 1.0 } else { 0.0 }))
                            .collect();
                        let v = expr.eval(&dv)?;
                        all &= close(-v.eps, s.forces[j], tol, s.scales[j] * CHECK_ZERO_FLOOR);
                    }
                    all
                }
                _ => true,
            };
            if !ok {
                return Ok(Some(k));
            }
        }
        Ok(None)
    }

    pub(super) fn assess_step(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
    ) -> (Verdict, String) {
        let set = match self.graded() {
            Ok(s) => s,
            Err(e) => {
                return invalid(format!(
                    "steps cannot be graded in this exercise ({}); ask the instructor",
                    e.message
                ))
            }
        };
        let mut failed = None;
        for (i, t) in set.truths.iter().enumerate() {
            match self.step_fails(target, expr, t) {
                Err(e) => {
                    return invalid(format!(
                        "{name} is undefined {} ({e})",
                        where_graded(set, i)
                    ))
                }
                Ok(Some(_)) => {
                    failed = Some(i);
                    break;
                }
                Ok(None) => {}
            }
        }
        let Some(i) = failed else {
            return (
                Verdict::Correct,
                format!(
                    "{name} agrees with the solver's derivation at the file's parameters, {} corners and {} random draws",
                    set.corners, set.random
                ),
            );
        };
        // describe a failing state from the shown draws
        let shown = self.shown();
        let found = shown
            .truths
            .iter()
            .find_map(|t| match self.step_fails(target, expr, t) {
                Ok(Some(k)) => Some((t, k)),
                _ => None,
            });
        let Some((t, k)) = found else {
            return (
                Verdict::Incorrect,
                format!(
                    "{name} does not match the solver's derivation {}",
                    where_graded(set, i)
                ),
            );
        };
        let s = &t.samples[k];
        let what = match target {
            Target::Q(j) => format!(
                "{name} does not match the generalized force: at {} it is {}, yours gives {}",
                self.describe_state(t, s),
                fmt_num(s.forces[*j]),
                fmt_num(expr.eval::<f64>(&t.sample_vars(s)).unwrap_or(f64::NAN))
            ),
            Target::V => format!(
                "−∂V/∂q of your V does not equal the generalized forces (at {}); check each load's potential: m g y, ½ k s², −F·r",
                self.describe_state(t, s)
            ),
            Target::Equation(j) => {
                let why = match self.equation_fault(expr, t, *j) {
                    Ok(Some(EqFault::Identity)) => "your equation holds everywhere (it is 0 = 0 rearranged): it determines nothing",
                    Ok(Some(EqFault::Degenerate)) => "your equation holds at the equilibrium, but its derivative in the unknown vanishes there (a squared equation?): it does not determine the unknown",
                    Ok(Some(EqFault::Mixed)) => "your equation holds at the equilibrium, but it mixes in another coordinate's equation",
                    _ => "your equation does not hold at the equilibrium",
                };
                format!(
                    "{why} (the equilibrium equation of {}; at {})",
                    self.model.coords[*j].name,
                    self.describe_state(t, s)
                )
            }
            _ => format!("{name} does not match"),
        };
        (Verdict::Incorrect, what)
    }

    /// An equation g = 0 is the equilibrium equation of coordinate j (up to any nonzero factor,
    /// which may depend on the unknowns) when it holds at the equilibrium and determines it as
    /// Q_j = 0 does: its gradient in the coordinates and magnitudes is Q_j's times a nonzero
    /// number, so it does not vanish identically nor to second order, and is not mixed with
    /// another coordinate's equation.
    pub(super) fn equation_fault(
        &self,
        expr: &Expr,
        t: &Truth,
        j: usize,
    ) -> Result<Option<EqFault>, crate::expr::EvalError> {
        let g: Vec<f64> = t
            .samples
            .iter()
            .map(|s| expr.eval::<f64>(&t.sample_vars(s)))
            .collect::<Result<_, _>>()?;
        let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if gmax == 0.0 || !gmax.is_finite() {
            return Ok(Some(EqFault::Identity));
        }
        if g[0].abs() > EQUATION_HOLDS * gmax {
            return Ok(Some(EqFault::NotHolding));
        }
        let Some(b) = t.dq.get(j) else {
            return Ok(None);
        };
        // the gradient of g at the equilibrium in every coordinate and magnitude, scaled
        let np = self.n_params();
        let nc = self.model.coords.len();
        let vars = t.sample_vars(&t.samples[0]);
        let zscale = self.z_scales(t);
        let mut a = Vec::with_capacity(b.len());
        for (z, scale) in zscale.iter().enumerate().take(b.len()) {
            let d: Vec<Dual64> = vars
                .iter()
                .enumerate()
                .map(|(k, &x)| Dual64::new(x, if k == np + z { 1.0 } else { 0.0 }))
                .collect();
            a.push(expr.eval(&d)?.eps * scale);
        }
        let b: Vec<f64> = b.iter().zip(&zscale).map(|(v, s)| v * s).collect();
        let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let na = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        let nb = b.iter().map(|x| x * x).sum::<f64>().sqrt();
        if nb == 0.0 {
            return Ok(None); // Q_j itself is degenerate here: holding is all that can be asked
        }
        if na == 0.0 || !na.is_finite() {
            return Ok(Some(EqFault::Degenerate));
        }
        // it must move with an unknown: its derivative in the asked quantity is not zero
        let unknown_part: f64 = self
            .model
            .unknowns
            .iter()
            .map(|(_, u)| match *u {
                UnknownTarget::Coordinate(c) => a[c.index()].abs(),
                UnknownTarget::Load(li) => {
                    self.model.load(li).unknown.map_or(0.0, |m| a[nc + m].abs())
                }
            })
            .sum();
        Ok(if unknown_part <= 1e-9 * na {
            Some(EqFault::Degenerate)
        } else if 1.0 - (dot / (na * nb)).abs() > EQUATION_PARALLEL {
            Some(EqFault::Mixed)
        } else {
            None
        })
    }

    /// The size of each coordinate and magnitude at a draw (for comparing gradients).
    fn z_scales(&self, t: &Truth) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .model
            .coords
            .iter()
            .map(|c| if c.is_angle() { 1.0 } else { t.length })
            .collect();
        for &li in &self.model.magnitude_loads {
            let s = self
                .model
                .unknowns
                .iter()
                .position(|(_, u)| *u == UnknownTarget::Load(li))
                .map_or(1.0, |i| t.unknown_scales[i]);
            out.push(s);
        }
        out
    }
}

pub(super) fn check_tolerance(t: &Tolerance, path: &str) -> Result<(), Error> {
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

pub(super) fn describe_tol(t: Tolerance) -> String {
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

pub(super) fn round_sig(v: f64, n: u32) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let e = v.abs().log10().floor() as i32;
    let f = 10f64.powi(n as i32 - 1 - e);
    (v * f).round() / f
}

pub(super) fn close(got: f64, want: f64, tol: f64, floor: f64) -> bool {
    got.is_finite() && (got - want).abs() <= tol * want.abs().max(floor)
}
