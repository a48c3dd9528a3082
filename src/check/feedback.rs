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
        // values near zero compare against the quantity's own scale at each draw
        let floors: Vec<f64> = truths
            .iter()
            .map(|t| CHECK_ZERO_FLOOR * self.scale_of(target, t))
            .collect();
        // a[k] against b[k] at draws from `from` on
        let same = |a: &[f64], b: &[f64], from: usize| -> bool {
            a.iter()
                .zip(b)
                .zip(&floors[from..])
                .all(|((x, y), floor)| match tol {
                    Some(t) => number_matches(*x, *y, t) || (x - y).abs() <= *floor,
                    None => close(*x, *y, SAME_ANSWER, *floor),
                })
        };
        let scaled = |c: f64| -> Vec<f64> { want.iter().map(|w| w * c).collect() };
        let hint = self.displacement_hint(target);
        // derivation-based wrong answers first: they name the mistake
        if let Target::Unknown(i) = target {
            if let Some(first) = truths.first() {
                for (sentence, _) in first.variants(&self.model) {
                    // the same mistake at every draw (a variant that did not solve at one is
                    // missing there, so they are matched by their sentence)
                    let vals: Vec<f64> = truths
                        .iter()
                        .map(|t| {
                            t.variants(&self.model)
                                .iter()
                                .find(|v| v.0 == *sentence)
                                .map_or(f64::NAN, |v| v.1[*i])
                        })
                        .collect();
                    // a variant's Newton solve may miss at a draw or land on another root
                    // there: the mistake is named where it matches at nine in ten of the draws
                    // it solved at, and those are at least half of them
                    let defined: Vec<usize> =
                        (0..vals.len()).filter(|&d| vals[d].is_finite()).collect();
                    let matching = defined
                        .iter()
                        .filter(|&&d| same(&got[d..=d], &vals[d..=d], d))
                        .count();
                    let enough = 2 * defined.len() >= vals.len()
                        && 10 * matching >= 9 * defined.len()
                        && !defined.is_empty();
                    if enough && !(0..want.len()).all(|d| same(&got[d..=d], &want[d..=d], d)) {
                        return Some(format!("your {name} is what you get when {sentence}"));
                    }
                }
            }
        }
        if let (Target::Member(m), true) = (target, same(got, &scaled(-1.0), 0)) {
            let state = if want.first().is_some_and(|w| *w > 0.0) {
                "tension"
            } else {
                "compression"
            };
            return Some(format!(
                "right magnitude, but {m} is in {state} (tension is positive, compression negative)"
            ));
        }
        if same(got, &scaled(-1.0), 0) {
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
            if same(got, &scaled(c), 0) {
                return Some(format!("your {name} is {words} the correct value{hint}"));
            }
        }
        let deg = std::f64::consts::PI / 180.0;
        if same(got, &scaled(1.0 / deg), 0) || same(got, &scaled(deg), 0) {
            return Some(format!(
                "your {name} is off by a factor of 180/π: degrees and radians are mixed"
            ));
        }
        let recip: Vec<f64> = want.iter().map(|w| 1.0 / w).collect();
        if same(got, &recip, 0) {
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
                // the right answer's own exponent in p says whether p belongs above or below
                let k = self.consistent_exponent(target, pi);
                if same(got, &extra, 0) {
                    return Some(match k {
                        Some(k) if k < -0.5 => format!(
                            "your {name} is missing the division by {0}: divide by {0}",
                            p.name
                        ),
                        _ => format!("your {name} has an extra factor {}", p.name),
                    });
                }
                if same(got, &missing, 0) {
                    return Some(match k {
                        Some(k) if k > 0.5 => format!("your {name} is missing a factor {}", p.name),
                        _ => format!(
                            "your {name} divides by {0} once too often: multiply by {0}",
                            p.name
                        ),
                    });
                }
            }
            // a constant factor, whatever it is
            let r0 = got[0] / want[0];
            if r0.is_finite() && r0 != 0.0 && same(got, &scaled(r0), 0) {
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
        let shown = &self.shown().truths;
        let floor = want.iter().fold(0.0f64, |a, v| a.max(v.abs())) * CHECK_ZERO_FLOOR;
        if self.angle_params.iter().any(|&a| a) && self.depends_on_angles(target) {
            // g(θ·f) = right(θ): with f = π/180 the student's formula takes θ in degrees, so it
            // converts the angles to degrees itself; with f = 180/π it converts from degrees
            for (factor, words) in [
                (
                    std::f64::consts::PI / 180.0,
                    "converts the angles to degrees (×180/π), but the functions take radians",
                ),
                (
                    180.0 / std::f64::consts::PI,
                    "converts the angles from degrees (×π/180), but they are already in radians",
                ),
            ] {
                let g: Option<Vec<f64>> = shown
                    .iter()
                    .map(|t| {
                        let mut v = t.param_vars(&self.model);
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
            let g = self.values_at(&t, self.shown());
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
        None
    }

    /// The right answer's exponent ∂ln|u|/∂ln p in parameter `pi`, where it is the same (to
    /// 0.02) at every shown draw it was measured at.
    pub(super) fn consistent_exponent(&self, target: &Target, pi: usize) -> Option<f64> {
        let Target::Unknown(i) = target else {
            return None;
        };
        let ks: Vec<f64> = self.exponents().iter().map(|e| e[*i][pi]).collect();
        let first = *ks.first()?;
        (ks.iter().all(|k| k.is_finite() && (k - first).abs() < 0.02)).then_some(first)
    }

    /// Whether the right answer depends on an angle parameter (at the shown draws): only then
    /// can degrees and radians be mixed up in it.
    fn depends_on_angles(&self, target: &Target) -> bool {
        let Target::Unknown(i) = target else {
            return true;
        };
        self.exponents().iter().any(|e| {
            e[*i]
                .iter()
                .zip(&self.angle_params)
                .any(|(k, &a)| a && !(k.is_finite() && k.abs() < 1e-6))
        })
    }

    /// (c): how the answer varies with each parameter, against how the right answer does. A
    /// clause is said only where it holds at every shown draw measured: the two values of one
    /// sign, the student's exponent off the right one's at each, and the words about the right
    /// answer true at each ("does not depend on L" only where it does not at every one).
    pub(super) fn explain_scaling(
        &self,
        target: &Target,
        name: &str,
        expr: &Expr,
    ) -> Option<String> {
        let Target::Unknown(i) = target else {
            return None;
        };
        let shown = &self.shown().truths;
        let exps = self.exponents();
        let draws: Vec<(&Truth, &Vec<Vec<f64>>)> = shown.iter().zip(exps).collect();
        if draws.is_empty() {
            return None;
        }
        let mut negative = false;
        for (t, _) in &draws {
            let got = expr.eval::<f64>(&t.param_vars(&self.model)).ok()?;
            let want = t.unknowns[*i];
            if got == 0.0 || want == 0.0 || got.signum() != want.signum() {
                return None; // of opposite signs, "grows" and "falls" say nothing true
            }
            negative = want < 0.0;
        }
        let mut parts = Vec::new();
        for (pi, p) in self.model.params.iter().enumerate() {
            let mut pairs = Vec::with_capacity(draws.len());
            for (t, e) in &draws {
                let kt = e[*i][pi];
                let x = t.params[pi];
                if !kt.is_finite() || x == 0.0 {
                    break;
                }
                let Some(ks) = student_exponent(expr, &t.param_vars(&self.model), pi) else {
                    break;
                };
                // an angle has no scale: compare ∂ln|u|/∂θ, not the log-log slope
                if self.angle_params[pi] {
                    pairs.push((ks / x, kt / x));
                } else {
                    pairs.push((ks, kt));
                }
            }
            if pairs.len() < draws.len() {
                continue;
            }
            if self.angle_params[pi] {
                if pairs
                    .iter()
                    .all(|(ks, kt)| kt.abs() < 1e-6 && ks.abs() > 1e-3)
                {
                    parts.push(format!(
                        "your {name} depends on {}, but the right answer does not",
                        p.name
                    ));
                } else if pairs
                    .iter()
                    .all(|(ks, kt)| (ks - kt).abs() > 0.05 * kt.abs().max(0.1))
                {
                    parts.push(format!(
                        "your {name} varies with {} differently from the right answer; check the trigonometric factors of the virtual displacements",
                        p.name
                    ));
                }
            } else if pairs.iter().all(|(ks, kt)| (ks - kt).abs() > 0.05) {
                let ks: Vec<f64> = pairs.iter().map(|x| x.0).collect();
                let kt: Vec<f64> = pairs.iter().map(|x| x.1).collect();
                // said where the directions differ, or where both follow one power each
                let direction = |k: &[f64]| -> i8 {
                    if k.iter().all(|k| k.abs() < 0.05) {
                        0
                    } else if k.iter().all(|&k| k >= 0.05) {
                        1
                    } else if k.iter().all(|&k| k <= -0.05) {
                        -1
                    } else {
                        2
                    }
                };
                let power = |k: &[f64]| k.iter().all(|x| (x - k[0]).abs() < 0.02);
                let (ds, dt) = (direction(&ks), direction(&kt));
                let telling = ds != 2 && dt != 2 && (ds != dt || (power(&ks) && power(&kt)));
                if let (true, Some(a), Some(b)) = (
                    telling,
                    describe_exponents(&p.name, &ks, true, negative),
                    describe_exponents(&p.name, &kt, false, negative),
                ) {
                    parts.push(format!("your {name} {a} but should {b}"));
                }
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
            .map(|(p, v)| param_text(p, *v))
            .collect();
        for (c, v) in self.model.coords.iter().zip(&s.q) {
            if c.is_angle() {
                parts.push(format!(
                    "{} = {} rad ({}°)",
                    c.name,
                    fmt_num(*v),
                    fmt_num(v.to_degrees())
                ));
            } else {
                parts.push(format!("{} = {}", c.name, fmt_num(*v)));
            }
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

/// How a value varies with p, from its exponents ∂ln|u|/∂ln p at several draws: a power where
/// they agree, a direction where only their signs do, nothing where not even those agree.
/// `present`: "grows with" (the student's) or "grow with" (after "should"); `negative`: the
/// values are negative, so the words are about the magnitude.
pub(super) fn describe_exponents(
    p: &str,
    ks: &[f64],
    present: bool,
    negative: bool,
) -> Option<String> {
    let (grow, fall, none) = match (present, negative) {
        (true, false) => ("grows with", "falls with", "does not depend on"),
        (false, false) => ("grow with", "fall with", "not depend on"),
        (true, true) => (
            "grows in magnitude with",
            "falls in magnitude with",
            "does not depend on",
        ),
        (false, true) => (
            "grow in magnitude with",
            "fall in magnitude with",
            "not depend on",
        ),
    };
    let first = *ks.first()?;
    let agree = ks.iter().all(|k| (k - first).abs() < 0.02);
    let round = |k: f64| {
        let r = (k * 2.0).round() / 2.0;
        if (k - r).abs() < 0.02 {
            fmt_num(r)
        } else {
            format!("{k:.2}")
        }
    };
    if ks.iter().all(|k| k.abs() < 0.05) {
        return Some(format!("{none} {p}"));
    }
    if ks.iter().all(|&k| k >= 0.05) {
        return Some(if !agree {
            format!("{grow} {p}")
        } else if (first - 1.0).abs() < 0.02 {
            format!("{grow} {p} (in proportion)")
        } else {
            format!("{grow} {p} (like {p}^{})", round(first))
        });
    }
    if ks.iter().all(|&k| k <= -0.05) {
        return Some(if !agree {
            format!("{fall} {p}")
        } else if (first + 1.0).abs() < 0.02 {
            format!("{fall} {p} as 1/{p}")
        } else {
            format!("{fall} {p} as 1/{p}^{}", round(-first))
        });
    }
    None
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

impl Checker {
    /// (d) For an unknown configuration: is the student's value another equilibrium (or the
    /// right one a whole number of turns away)? Checked at up to five draws; `formula` says
    /// "at every draw shown" instead of "here".
    pub(super) fn other_equilibrium(
        &self,
        target: &Target,
        name: &str,
        got: &[f64],
        truths: &[Truth],
        tol: Option<Tolerance>,
    ) -> Option<String> {
        let formula = tol.is_none();
        let Target::Unknown(i) = target else {
            return None;
        };
        let UnknownTarget::Coordinate(c) = self.model.unknowns[*i].1 else {
            return None;
        };
        let c = c.index();
        let angle = self.model.coords[c].is_angle();
        let turn = 2.0 * std::f64::consts::PI;
        let pairs: Vec<(&Truth, f64)> = truths.iter().zip(got.iter().copied()).take(5).collect();
        if pairs.is_empty() || pairs.iter().any(|(_, g)| !g.is_finite()) {
            return None;
        }
        if angle {
            let k: Vec<f64> = pairs
                .iter()
                .map(|(t, g)| (g - t.unknowns[*i]) / turn)
                .collect();
            if k.iter()
                .all(|x| (x - x.round()).abs() < 1e-6 && x.round() != 0.0)
            {
                return Some(format!(
                    "your {name} is the right position {} full turn(s) (2π each) away: give the angle the exercise's guess points to",
                    fmt_num(k[0].round().abs())
                ));
            }
        }
        if self.model.unknowns.len() != 1 || self.model.coords.len() != 1 {
            return None; // another equilibrium is judged with one coordinate only
        }
        // (stiffness of the student's equilibrium, of the right one) at each draw: Newton from
        // the student's value finds the equilibrium there, if there is one
        let mut stiff = Vec::with_capacity(pairs.len());
        for (t, g) in &pairs {
            let inst = self.model.instantiate(&t.params).ok()?;
            let mut q = t.q.clone();
            q[c] = *g;
            let eq = Equilibrium::new_near(&self.model, &inst, &q, &t.p).ok()?;
            let (ev, _, _) = quick_equilibrium(&eq).ok()?;
            let root = ev.q[c];
            let scale = if angle { 1.0 } else { t.length };
            let same_as_theirs = match tol {
                Some(tol) => number_matches(*g, root, tol),
                None => close(*g, root, self.formula_tol, CHECK_ZERO_FLOOR * scale),
            };
            if !same_as_theirs || close(root, t.unknowns[*i], SAME_ANSWER, CHECK_ZERO_FLOOR * scale)
            {
                return None; // not an equilibrium, or the right one after all
            }
            let d = eq.derivatives(&ev).ok()?;
            let right = t.dq.get(c).and_then(|row| row.get(c)).copied()?;
            stiff.push((-d[(c, c)], -right));
        }
        let stable = |k: f64| k > 0.0;
        let (theirs, right) = stiff[0];
        if stiff
            .iter()
            .any(|(a, b)| stable(*a) != stable(theirs) || stable(*b) != stable(right))
        {
            return None;
        }
        let word = |k: f64| if stable(k) { "stable" } else { "unstable" };
        let at = if formula {
            "at every draw shown"
        } else {
            "here"
        };
        Some(match (stable(theirs), stable(right)) {
            (false, true) => format!(
                "your {name} is an equilibrium too ({at}), but an unstable one: a small displacement from it grows. The exercise asks for the stable equilibrium, the one its guess selects"
            ),
            (true, false) => format!(
                "your {name} is an equilibrium too ({at}), the stable one; the exercise asks for the unstable equilibrium its guess selects"
            ),
            _ => format!(
                "your {name} is an equilibrium too ({at}, {}), but not the one the exercise asks for: it asks for the equilibrium its guess selects, which is {} as well",
                word(theirs),
                word(right)
            ),
        })
    }
}
