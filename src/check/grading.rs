//! Grading one answer: a number against the value at the file's parameters, a formula at every
//! draw, a step by its invariant; and the tolerances.

use super::*;
use crate::tolerances::{CHECK_ZERO_FLOOR, EQUATION_HOLDS};

impl Checker {
    pub(super) fn assess(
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

    pub(super) fn assess_number(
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

    pub(super) fn eval_at_draws(
        &self,
        expr: &Expr,
        truths: &[Truth],
    ) -> Result<Vec<f64>, (usize, String)> {
        truths
            .iter()
            .enumerate()
            .map(|(d, t)| {
                expr.eval::<f64>(&self.vars(t, None))
                    .map_err(|e| (d, e.to_string()))
            })
            .collect()
    }

    pub(super) fn assess_formula(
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
        let floor = want.iter().fold(0.0f64, |a, v| a.max(v.abs())) * CHECK_ZERO_FLOOR;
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

    pub(super) fn assess_step(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
    ) -> (Verdict, String) {
        let nc = self.model.coords.len();
        let np = self.n_params();
        for t in &self.draws {
            for s in &t.samples {
                let vars = self.vars(t, Some(s));
                let ok = match target {
                    Target::Q(j) => match expr.eval::<f64>(&vars) {
                        Ok(v) => close(
                            v,
                            s.forces[*j],
                            self.formula_tol,
                            s.scales[*j] * CHECK_ZERO_FLOOR,
                        ),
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
                                        s.scales[j] * CHECK_ZERO_FLOOR,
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
    pub(super) fn equation_holds(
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
        if g[0].abs() > EQUATION_HOLDS * gmax {
            return Ok(false); // does not hold at the equilibrium
        }
        let mut ratio: Option<f64> = None;
        for (s, gv) in t.samples.iter().zip(&g).skip(1) {
            let q = s.forces[j];
            if q.abs() <= CHECK_ZERO_FLOOR * s.scales[j] {
                continue;
            }
            if gv.abs() <= CHECK_ZERO_FLOOR * gmax || !gv.is_finite() {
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
