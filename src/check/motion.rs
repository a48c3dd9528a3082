//! The lecture's dynamics steps: `T` (the kinetic energy), `Q_x` with the dashpots and the
//! forces in time, `V` of a problem in motion, and `eom_x` (an equation of motion). Each is
//! graded at random states (q, q̇, q̈, t) of every graded draw against Lagrange's equations
//! M q̈ + h = Q formed by [`crate::dynamics`]; an equation is right when it is the true one
//! times a nonzero constant factor. Slips printed derivations of the lecture's example make
//! are told by what they are: a velocity term lost, a dashpot written with the coordinate,
//! a potential with a rate in it, a term short of a parameter.

use super::*;
use crate::dynamics::Dynamics;
use crate::tolerances::CHECK_ZERO_FLOOR;

/// One random state of a draw and the right values there.
#[derive(Debug, Clone)]
pub(super) struct DynSample {
    pub(super) q: Vec<f64>,
    pub(super) qdot: Vec<f64>,
    pub(super) qddot: Vec<f64>,
    pub(super) t: f64,
    /// T = ½ q̇ᵀ M q̇.
    pub(super) kinetic: f64,
    /// Q(q, q̇, t), the dashpots and the forces in time included.
    pub(super) forces: Vec<f64>,
    /// The part of Q that stores energy: −∂V/∂q.
    pub(super) stored: Vec<f64>,
    /// M q̈ + h − Q: the equations of motion's residuals here.
    pub(super) eom: Vec<f64>,
    /// The same without h (the velocity terms lost).
    pub(super) eom_without_h: Vec<f64>,
    /// Q with each dashpot's rate replaced by its coordinate (−c x for −c ẋ).
    pub(super) forces_coordinate_dashpots: Vec<f64>,
    /// The size of each equation's terms.
    pub(super) scales: Vec<f64>,
}

/// Random states about the draw's equilibrium and the right values there.
pub(super) fn dyn_samples(model: &Model, t: &Truth) -> Result<Vec<DynSample>, String> {
    let d = Dynamics::new(model, &t.params).map_err(|e| e.message)?;
    let nc = model.coords.len();
    let mut rng = Rng::new(
        t.params
            .iter()
            .fold(29u64, |h, v| h.rotate_left(9) ^ v.to_bits()),
    );
    let mut out = Vec::new();
    for _ in 0..4 {
        let q: Vec<f64> =
            t.q.iter()
                .zip(&model.coords)
                .map(|(v, c)| {
                    v + if c.is_angle() {
                        rng.uniform(-0.4, 0.4)
                    } else {
                        rng.uniform(-0.1, 0.1) * t.length
                    }
                })
                .collect();
        let unit = |c: &crate::model::CoordDef| if c.is_angle() { 1.0 } else { t.length };
        let qdot: Vec<f64> = model
            .coords
            .iter()
            .map(|c| rng.uniform(-1.5, 1.5) * unit(c))
            .collect();
        let qddot: Vec<f64> = model
            .coords
            .iter()
            .map(|c| rng.uniform(-2.0, 2.0) * unit(c))
            .collect();
        let time = rng.uniform(0.0, 3.0);
        let m = d.motion((&q, &qdot, time), &t.p).map_err(|e| e.message)?;
        let with_coords = d.motion((&q, &q, time), &t.p).map_err(|e| e.message)?;
        let qdd = nalgebra::DVector::from_column_slice(&qddot);
        let mq = &m.mass * &qdd;
        let forces = &m.q_static + &m.q_rate;
        let qd = nalgebra::DVector::from_column_slice(&qdot);
        out.push(DynSample {
            kinetic: 0.5 * qd.dot(&(&m.mass * &qd)),
            stored: (&m.q_static - &m.q_external).iter().copied().collect(),
            eom: (&mq + &m.h - &forces).iter().copied().collect(),
            eom_without_h: (&mq - &forces).iter().copied().collect(),
            forces_coordinate_dashpots: (&m.q_static + &with_coords.q_rate)
                .iter()
                .copied()
                .collect(),
            scales: (0..nc)
                .map(|j| m.q_static[j].abs() + m.q_rate[j].abs() + m.h[j].abs() + mq[j].abs())
                .collect(),
            forces: forces.iter().copied().collect(),
            q,
            qdot,
            qddot,
            t: time,
        });
    }
    Ok(out)
}

/// What is wrong with a dynamics step at one state, when something is.
pub(super) enum DynFault {
    /// It does not match; the state.
    Wrong(usize),
    /// A slip named by its sentence.
    Slip(usize, String),
}

impl Checker {
    /// The slot values at a state: parameters, coordinates, magnitudes (none), rates,
    /// accelerations, the time.
    pub(super) fn dyn_vars(&self, t: &Truth, s: &DynSample) -> Vec<f64> {
        let mut v = t.params.clone();
        v.extend(&s.q);
        v.extend(std::iter::repeat_n(0.0, self.model.magnitude_loads.len()));
        v.extend(&s.qdot);
        v.extend(&s.qddot);
        v.push(s.t);
        v
    }

    /// The states of a draw, found once.
    pub(super) fn dyn_states<'t>(&self, t: &'t Truth) -> Result<&'t [DynSample], String> {
        t.dynamic
            .get_or_init(|| dyn_samples(&self.model, t))
            .as_deref()
            .map_err(|e| e.clone())
    }

    /// Whether a dynamics step holds at every state of a draw (`Ok(None)`), else how not.
    pub(super) fn dyn_step_fault(
        &self,
        target: &Target,
        expr: &Expr,
        t: &Truth,
    ) -> Result<Option<DynFault>, String> {
        let states = self.dyn_states(t)?;
        let tol = self.formula_tol;
        let eval = |s: &DynSample| {
            expr.eval::<f64>(&self.dyn_vars(t, s))
                .map_err(|e| e.to_string())
        };
        let nc = self.model.coords.len();
        let rate_slot = |j: usize| self.n_params() + nc + self.model.magnitude_loads.len() + j;
        match target {
            Target::T | Target::V => {
                // T is in the rates and V is not: each is judged by its derivatives
                for (k, s) in states.iter().enumerate() {
                    let vars = self.dyn_vars(t, s);
                    for j in 0..nc {
                        let d = |slot: usize| -> Result<f64, String> {
                            let dv: Vec<Dual64> = vars
                                .iter()
                                .enumerate()
                                .map(|(i, &x)| Dual64::new(x, if i == slot { 1.0 } else { 0.0 }))
                                .collect();
                            expr.eval(&dv).map(|v| v.eps).map_err(|e| e.to_string())
                        };
                        let by_rate = d(rate_slot(j))?;
                        let by_coord = d(self.n_params() + j)?;
                        let scale = s.scales[j] * CHECK_ZERO_FLOOR;
                        if *target == Target::V {
                            if !close(by_rate, 0.0, tol, scale.max(1e-12)) {
                                return Ok(Some(DynFault::Slip(k, format!(
                                    "your V depends on the rate {}dot: the potential energy depends on the positions only (½ k x², not ½ k ẋ²)",
                                    self.model.coords[j].name
                                ))));
                            }
                            if !close(-by_coord, s.stored[j], tol, scale) {
                                return Ok(Some(DynFault::Wrong(k)));
                            }
                        }
                    }
                    if *target == Target::T {
                        let v = eval(s)?;
                        if !close(v, s.kinetic, tol, s.kinetic.abs() * CHECK_ZERO_FLOOR) {
                            return Ok(Some(DynFault::Wrong(k)));
                        }
                    }
                }
                Ok(None)
            }
            Target::Q(j) => {
                for (k, s) in states.iter().enumerate() {
                    let v = eval(s)?;
                    let scale = s.scales[*j] * CHECK_ZERO_FLOOR;
                    if !close(v, s.forces[*j], tol, scale) {
                        if states.iter().all(|s| {
                            eval(s).is_ok_and(|v| {
                                close(
                                    v,
                                    s.forces_coordinate_dashpots[*j],
                                    tol,
                                    s.scales[*j] * CHECK_ZERO_FLOOR,
                                )
                            })
                        }) {
                            return Ok(Some(DynFault::Slip(k, DASHPOT_SLIP.to_string())));
                        }
                        return Ok(Some(DynFault::Wrong(k)));
                    }
                }
                Ok(None)
            }
            Target::Eom(j) => {
                let g: Vec<f64> = states.iter().map(eval).collect::<Result<_, _>>()?;
                let proportional = |r: &dyn Fn(&DynSample) -> f64, g: &[f64]| {
                    proportional_to(
                        g,
                        &states.iter().map(r).collect::<Vec<_>>(),
                        states,
                        *j,
                        tol,
                    )
                };
                if proportional(&|s| s.eom[*j], &g) {
                    return Ok(None);
                }
                let fault = if proportional(&|s| s.eom_without_h[*j], &g) {
                    Some(VELOCITY_SLIP.to_string())
                } else if proportional(
                    &|s| s.eom[*j] + s.forces[*j] - s.forces_coordinate_dashpots[*j],
                    &g,
                ) {
                    Some(DASHPOT_SLIP.to_string())
                } else {
                    self.missing_factor(expr, t, states, *j)
                };
                Ok(Some(match fault {
                    Some(f) => DynFault::Slip(0, f),
                    None => DynFault::Wrong(0),
                }))
            }
            _ => Ok(None),
        }
    }

    /// Grades a dynamics step over the graded draws; feedback from a shown draw's state.
    pub(super) fn assess_dyn_step(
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
            match self.dyn_step_fault(target, expr, t) {
                Err(e) => {
                    return invalid(format!(
                        "{name} cannot be evaluated {} ({e})",
                        where_graded(set, i)
                    ))
                }
                Ok(Some(f)) => {
                    failed = Some((i, f));
                    break;
                }
                Ok(None) => {}
            }
        }
        let Some((i, fault)) = failed else {
            return (
                Verdict::Correct,
                format!(
                    "{name} agrees with Lagrange's equations at random states (q, q̇, q̈, t) of the file's parameters, {} corners and {} random draws",
                    set.corners, set.random
                ),
            );
        };
        // describe it at a shown draw where it fails the same way
        let shown = self.shown();
        let at_shown =
            shown
                .truths
                .iter()
                .find_map(|t| match self.dyn_step_fault(target, expr, t) {
                    Ok(Some(f)) => Some((t, f)),
                    _ => None,
                });
        let Some((t, fault)) = at_shown else {
            let what = match fault {
                DynFault::Slip(_, why) => capitalize(&why),
                DynFault::Wrong(_) => format!("{name} does not match Lagrange's equations"),
            };
            return (
                Verdict::Incorrect,
                format!("{what} ({})", where_graded(set, i)),
            );
        };
        let states = self.dyn_states(t).unwrap_or(&[]);
        let (k, slip) = match fault {
            DynFault::Slip(k, why) => (k, Some(why)),
            DynFault::Wrong(k) => (k, None),
        };
        let Some(s) = states.get(k) else {
            return (Verdict::Incorrect, format!("{name} does not match"));
        };
        let at = self.describe_motion(t, s);
        let got = expr
            .eval::<f64>(&self.dyn_vars(t, s))
            .map_or("undefined".to_string(), fmt_num);
        let what = match (slip, target) {
            (Some(why), _) => format!("{} (at {at})", capitalize(&why)),
            (None, Target::T) => format!(
                "{name} is not the kinetic energy: at {at} it is {}, yours gives {got}",
                fmt_num(s.kinetic)
            ),
            (None, Target::Q(j)) => format!(
                "{name} does not match the generalized force in motion (the dashpots and the forces in time included): at {at} it is {}, yours gives {got}",
                fmt_num(s.forces[*j])
            ),
            (None, Target::V) => format!(
                "−∂V/∂q of your V does not equal the generalized forces of the springs and gravity (at {at}); check each potential: m g y, ½ k s²"
            ),
            (None, Target::Eom(j)) => format!(
                "your equation is not the equation of motion of {} times a constant factor (at {at})",
                self.model.coords[*j].name
            ),
            (None, _) => format!("{name} does not match"),
        };
        (Verdict::Incorrect, what)
    }

    /// A state in motion as feedback shows it.
    fn describe_motion(&self, t: &Truth, s: &DynSample) -> String {
        let mut parts = vec![self.describe_params(&t.params)];
        for (i, c) in self.model.coords.iter().enumerate() {
            parts.push(format!("{} = {}", c.name, fmt_num(s.q[i])));
            parts.push(format!("{}dot = {}", c.name, fmt_num(s.qdot[i])));
            parts.push(format!("{}ddot = {}", c.name, fmt_num(s.qddot[i])));
        }
        parts.push(format!("t = {}", fmt_num(s.t)));
        parts.join(", ")
    }

    /// A term of the equation short of a parameter's factor (or with one too many): the
    /// sentence naming the parameter, when multiplying or dividing one top-level term of
    /// lhs − rhs by it makes the equation right.
    fn missing_factor(
        &self,
        expr: &Expr,
        t: &Truth,
        states: &[DynSample],
        j: usize,
    ) -> Option<String> {
        let mut terms = Vec::new();
        summands(expr, 1.0, &mut terms);
        if terms.len() < 2 || terms.len() > 12 {
            return None;
        }
        let total: Vec<Vec<f64>> = terms
            .iter()
            .map(|(sign, e)| {
                states
                    .iter()
                    .map(|s| {
                        e.eval::<f64>(&self.dyn_vars(t, s))
                            .map_or(f64::NAN, |v| sign * v)
                    })
                    .collect()
            })
            .collect();
        let want: Vec<f64> = states.iter().map(|s| s.eom[j]).collect();
        for (pi, p) in self.model.params.iter().enumerate() {
            let value = t.params[pi];
            if value == 0.0 || !value.is_finite() || (value - 1.0).abs() < 1e-9 {
                continue;
            }
            for (ti, _) in terms.iter().enumerate() {
                for (factor, word) in [
                    (value, "lacks"),
                    (1.0 / value, "has one factor too many of"),
                ] {
                    let g: Vec<f64> = (0..states.len())
                        .map(|k| {
                            total
                                .iter()
                                .enumerate()
                                .map(|(i, col)| if i == ti { col[k] * factor } else { col[k] })
                                .sum()
                        })
                        .collect();
                    if proportional_to(&g, &want, states, j, self.formula_tol) {
                        return Some(format!(
                            "one term of your equation {word} a factor {}: check each term's dimensions",
                            p.name
                        ));
                    }
                }
            }
        }
        None
    }
}

/// A velocity term lost.
const VELOCITY_SLIP: &str = "your equation misses the velocity terms: d/dt(∂T/∂q̇) has terms in the rates squared (such as −m l θ̇² sin θ) where a body's direction changes";

/// A dashpot written with the coordinate.
const DASHPOT_SLIP: &str = "a dashpot's force is proportional to a rate: −c_t θ̇, not −c_t θ";

/// Whether g = λ r at every state for one nonzero λ (the equation times a constant factor).
fn proportional_to(g: &[f64], r: &[f64], states: &[DynSample], j: usize, tol: f64) -> bool {
    let Some(k) = (0..r.len()).max_by(|&a, &b| r[a].abs().total_cmp(&r[b].abs())) else {
        return false;
    };
    if r[k] == 0.0 || !g[k].is_finite() {
        return false;
    }
    let lambda = g[k] / r[k];
    if lambda == 0.0 || !lambda.is_finite() {
        return false;
    }
    g.iter().zip(r).zip(states).all(|((g, r), s)| {
        close(
            *g,
            lambda * r,
            tol,
            lambda.abs() * s.scales[j] * CHECK_ZERO_FLOOR,
        )
    })
}

/// The top-level terms of an expression, with their signs.
fn summands<'e>(e: &'e Expr, sign: f64, out: &mut Vec<(f64, &'e Expr)>) {
    match e {
        Expr::Add(a, b) => {
            summands(a, sign, out);
            summands(b, sign, out);
        }
        Expr::Sub(a, b) => {
            summands(a, sign, out);
            summands(b, -sign, out);
        }
        Expr::Neg(a) => summands(a, -sign, out),
        _ => out.push((sign, e)),
    }
}
