//! How a wrong answer is wrong: a derivation-based mistake, a simple transformation of the
//! right answer, or how it scales with each parameter.

use super::*;
use crate::tolerances::{CHECK_ZERO_FLOOR, SAME_ANSWER};

impl Checker {
    /// (a) and (b) on values: constant factors, reciprocals, parameter factors, and the
    /// derivation-based wrong answers.
    pub(super) fn explain_values(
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
                None => close(*x, *y, SAME_ANSWER, 0.0),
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
    pub(super) fn explain_transforms(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
        want: &[f64],
    ) -> Option<String> {
        let floor = want.iter().fold(0.0f64, |a, v| a.max(v.abs())) * CHECK_ZERO_FLOOR;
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
    pub(super) fn explain_scaling(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
    ) -> Option<String> {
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
    pub(super) fn displacement_hint(&self, target: &Target) -> String {
        let Target::Unknown(i) = target else {
            return String::new();
        };
        let UnknownTarget::Load(li) = self.model.unknowns[*i].1 else {
            return String::new();
        };
        let Some(pt) = self.model.load(li).kind.point() else {
            return String::new();
        };
        let t = &self.base;
        let (mut best, mut axis) = (0.0, 0);
        for c in &t.velocity[pt.index()] {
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

    pub(super) fn describe_state(&self, t: &Truth, s: &Sample) -> String {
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
            parts.push(format!("{} = {}", self.model.load(*m).name, fmt_num(*v)));
        }
        parts.join(", ")
    }
}

pub(super) fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

pub(super) fn describe_exponent(p: &str, k: f64, present: bool) -> String {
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

pub(super) fn student_exponent(expr: &Expr, vars: &[f64], pi: usize) -> Option<f64> {
    let mut d: Vec<Dual64> = vars.iter().map(|&v| Dual64::from(v)).collect();
    d[pi] = Dual64::new(vars[pi], 1.0);
    let v = expr.eval(&d).ok()?;
    if v.re == 0.0 {
        return None;
    }
    Some(v.eps * vars[pi] / v.re)
}

pub(super) fn swap_funcs(e: &Expr, a: Func, b: Func) -> Expr {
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
