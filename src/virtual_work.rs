//! Virtual work: each load's generalized force in maximal coordinates, its term in each Q_j,
//! its potential energy, and the scale of the terms (for tolerances relative to the problem).
//!
//! A load's term in Q_j is f · ∂r/∂q_j (a force), M ∂φ/∂q_j (a couple), or −∂V/∂q_j (springs).

use crate::elements::Action;
use crate::kinematics::Kinematics;
use crate::model::{BodyId, LoadNum, PointId};
use crate::scalar::Scalar;

/// One row of the virtual-work table: a load, or gravity on one body.
#[derive(Debug, Clone)]
pub(crate) struct Term {
    /// How the report names it: `F`, `gravity on OB`.
    pub(crate) label: String,
    /// The load (index into `Model::loads`).
    pub(crate) load: usize,
    /// For gravity: the body it acts on.
    pub(crate) body: Option<BodyId>,
}

/// The terms of a problem, load by load (gravity expanded per body with a mass).
pub(crate) fn terms(k: &Kinematics) -> Vec<Term> {
    let mut out = Vec::new();
    for (i, l) in k.model.loads.iter().enumerate() {
        if let LoadNum::Gravity(_) = k.inst.loads[i] {
            for (b, m) in k.inst.masses.iter().enumerate() {
                if m.is_some() {
                    out.push(Term {
                        label: format!("{} on {}", l.name, k.model.bodies[b].name),
                        load: i,
                        body: Some(BodyId(b)),
                    });
                }
            }
        } else {
            out.push(Term {
                label: l.name.clone(),
                load: i,
                body: None,
            });
        }
    }
    out
}

/// The magnitude factor of a load: `u[i]` when its magnitude is unknown number i, else 1.
fn factor<S: Scalar>(k: &Kinematics, load: usize, u: &[S]) -> S {
    match k.model.loads[load].unknown {
        Some(i) => u[i],
        None => S::from(1.0),
    }
}

fn add_force<S: Scalar>(k: &Kinematics, g: &mut [S], pt: PointId, f: [S; 2], p: &[S]) {
    for (col, d) in k.pos_grad(pt, p) {
        g[col] += f[0] * d[0] + f[1] * d[1];
    }
}

/// Unit vector from a to b and the distance.
fn direction<S: Scalar>(ra: [S; 2], rb: [S; 2]) -> ([S; 2], S) {
    crate::pose::unit_and_length(crate::pose::sub(rb, ra))
}

/// The spring's tension k (|d| − L0) and unit vector from its first end to its second.
pub(crate) fn spring_state<S: Scalar>(
    k: &Kinematics,
    a: PointId,
    b: PointId,
    stiff: f64,
    rest: f64,
    p: &[S],
) -> (S, [S; 2], S) {
    let (e, len) = direction(k.pos(a, p), k.pos(b, p));
    ((len - rest) * stiff, e, len)
}

#[cfg(test)]
thread_local! {
    /// Test builds only: flip the sign of this load's virtual-work term, to prove that the
    /// Newton–Euler cross-check catches a broken term.
    pub(crate) static FLIP_TERM: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
}

/// A term's generalized force in maximal coordinates, f · ∂r/∂p (dense, length `dim`), with the
/// unknown magnitudes `u`.
pub(crate) fn term_force<S: Scalar>(k: &Kinematics, term: &Term, p: &[S], u: &[S]) -> Vec<S> {
    let mut g = vec![S::from(0.0); k.dim()];
    let s = factor(k, term.load, u);
    match k.inst.loads[term.load] {
        LoadNum::Force(pt, f) => add_force(k, &mut g, pt, [s * f[0], s * f[1]], p),
        LoadNum::Couple(b, m) => {
            if let Some(c) = k.angle_col(b) {
                g[c] += s * m;
            }
        }
        LoadNum::Gravity(gv) => {
            if let Some(b) = term.body {
                if let Some((m, pt)) = k.inst.masses[b.0] {
                    add_force(k, &mut g, pt, [S::from(0.0), S::from(-m * gv)], p);
                }
            }
        }
        LoadNum::Spring(a, b, stiff, rest) => {
            let (t, e, _) = spring_state(k, a, b, stiff, rest, p);
            add_force(k, &mut g, a, [t * e[0], t * e[1]], p);
            add_force(k, &mut g, b, [-t * e[0], -t * e[1]], p);
        }
        LoadNum::Torsion(a, b, stiff, rest) => {
            let rel = k.angle(b, p) - a.map_or(S::from(0.0), |a| k.angle(a, p));
            let m = -(rel - rest) * stiff;
            if let Some(c) = k.angle_col(b) {
                g[c] += m;
            }
            if let Some(c) = a.and_then(|a| k.angle_col(a)) {
                g[c] -= m;
            }
        }
        LoadNum::Tether(pt, anchor, t) => {
            let r = k.pos(pt, p);
            let (e, _) = direction(r, [S::from(anchor[0]), S::from(anchor[1])]);
            add_force(k, &mut g, pt, [s * t * e[0], s * t * e[1]], p);
        }
    }
    #[cfg(test)]
    if FLIP_TERM.with(|f| f.get()) == Some(term.load) {
        for x in g.iter_mut() {
            *x = -*x;
        }
    }
    g
}

/// What a term applies to the bodies at p, with magnitude factor `s` for an unknown magnitude
/// (forces at points and couples): the loads as Newton–Euler and the report see them.
pub(crate) fn applied(k: &Kinematics, term: &Term, p: &[f64], s: f64) -> Vec<Action> {
    let mut out = Vec::new();
    match k.inst.loads[term.load] {
        LoadNum::Force(pt, f) => out.push(Action::Force(pt, [s * f[0], s * f[1]])),
        LoadNum::Couple(b, m) => out.push(Action::Couple(b, s * m)),
        LoadNum::Gravity(g) => {
            if let Some((m, pt)) = term.body.and_then(|b| k.inst.masses[b.0]) {
                out.push(Action::Force(pt, [0.0, -m * g]));
            }
        }
        LoadNum::Spring(a, b, stiff, rest) => {
            let (ra, rb) = (k.pos(a, p), k.pos(b, p));
            let d = [rb[0] - ra[0], rb[1] - ra[1]];
            let len = d[0].hypot(d[1]);
            if len > 0.0 {
                let t = stiff * (len - rest);
                let e = [d[0] / len, d[1] / len];
                out.push(Action::Force(a, [t * e[0], t * e[1]]));
                out.push(Action::Force(b, [-t * e[0], -t * e[1]]));
            }
        }
        LoadNum::Torsion(a, b, stiff, rest) => {
            let rel = k.angle(b, p) - a.map_or(0.0, |a| k.angle(a, p));
            let m = -stiff * (rel - rest);
            out.push(Action::Couple(b, m));
            if let Some(a) = a {
                out.push(Action::Couple(a, -m));
            }
        }
        LoadNum::Tether(pt, anchor, t) => {
            let r = k.pos(pt, p);
            let d = [anchor[0] - r[0], anchor[1] - r[1]];
            let len = d[0].hypot(d[1]);
            if len > 0.0 {
                out.push(Action::Force(pt, [s * t * d[0] / len, s * t * d[1] / len]));
            }
        }
    }
    out
}

/// A term's potential energy V (every load here is conservative): −F·r for a constant force,
/// −M φ for a couple, m g y for gravity, ½ k s² for springs, T·|anchor − r| for a tether.
#[cfg(test)]
pub(crate) fn term_potential<S: Scalar>(k: &Kinematics, term: &Term, p: &[S], u: &[S]) -> S {
    let s = factor(k, term.load, u);
    match k.inst.loads[term.load] {
        LoadNum::Force(pt, f) => {
            let r = k.pos(pt, p);
            -(r[0] * f[0] + r[1] * f[1]) * s
        }
        LoadNum::Couple(b, m) => -k.angle(b, p) * m * s,
        LoadNum::Gravity(gv) => match term.body.and_then(|b| k.inst.masses[b.0]) {
            Some((m, pt)) => k.pos(pt, p)[1] * (m * gv),
            None => S::from(0.0),
        },
        LoadNum::Spring(a, b, stiff, rest) => {
            let (_, _, len) = spring_state(k, a, b, stiff, rest, p);
            (len - rest) * (len - rest) * (0.5 * stiff)
        }
        LoadNum::Torsion(a, b, stiff, rest) => {
            let rel = k.angle(b, p) - a.map_or(S::from(0.0), |a| k.angle(a, p)) - rest;
            rel * rel * (0.5 * stiff)
        }
        LoadNum::Tether(pt, anchor, t) => {
            let r = k.pos(pt, p);
            let (_, d) = direction(r, [S::from(anchor[0]), S::from(anchor[1])]);
            d * t * s
        }
    }
}

/// Each term's contribution to each Q_j: `out[term][j]` = G_term · ∂p/∂q_j.
pub(crate) fn term_table<S: Scalar>(
    k: &Kinematics,
    terms: &[Term],
    p: &[S],
    u: &[S],
    dpdq: &[Vec<S>],
) -> Vec<Vec<S>> {
    terms
        .iter()
        .map(|t| {
            let g = term_force(k, t, p, u);
            dpdq.iter()
                .map(|col| {
                    g.iter()
                        .zip(col)
                        .fold(S::from(0.0), |a, (x, y)| a + *x * *y)
                })
                .collect()
        })
        .collect()
}

/// Q_j = Σ over terms.
pub(crate) fn generalized_forces<S: Scalar>(table: &[Vec<S>], n: usize) -> Vec<S> {
    (0..n)
        .map(|j| table.iter().fold(S::from(0.0), |a, row| a + row[j]))
        .collect()
}

/// The velocity of a point along ∂p/∂q_j: ∂r/∂q_j.
pub(crate) fn point_velocity(k: &Kinematics, pt: PointId, p: &[f64], col: &[f64]) -> [f64; 2] {
    k.layout().velocity(pt, p, col)
}

/// The scale of the terms that make up Q_j: Σ |load| · |∂r/∂q_j| over the loads' points
/// (a force's magnitude times how far its point moves), never the terms themselves (those can
/// vanish at equilibrium). Tolerances on Q_j are relative to it.
pub(crate) fn term_scales(
    k: &Kinematics,
    terms: &[Term],
    p: &[f64],
    u: &[f64],
    dpdq: &[Vec<f64>],
) -> Vec<f64> {
    let speed = |pt: PointId, col: &[f64]| {
        let v = point_velocity(k, pt, p, col);
        v[0].hypot(v[1])
    };
    dpdq.iter()
        .map(|col| {
            terms
                .iter()
                .map(|t| {
                    let s = factor(k, t.load, u).abs();
                    match k.inst.loads[t.load] {
                        LoadNum::Force(pt, f) => s * f[0].hypot(f[1]) * speed(pt, col),
                        LoadNum::Couple(b, m) => {
                            s * m.abs() * k.angle_col(b).map_or(0.0, |c| col[c].abs())
                        }
                        LoadNum::Gravity(gv) => match t.body.and_then(|b| k.inst.masses[b.0]) {
                            Some((m, pt)) => (m * gv).abs() * speed(pt, col),
                            None => 0.0,
                        },
                        LoadNum::Spring(a, b, stiff, rest) => {
                            let (tension, _, len) = spring_state(k, a, b, stiff, rest, p);
                            // a spring at its rest length still sets a scale: k·L
                            (tension.abs() + stiff.abs() * len.max(rest) * 1e-3)
                                * (speed(a, col) + speed(b, col))
                        }
                        LoadNum::Torsion(a, b, stiff, rest) => {
                            let rel = k.angle(b, p) - a.map_or(0.0, |a| k.angle(a, p)) - rest;
                            let w = k.angle_col(b).map_or(0.0, |c| col[c])
                                - a.and_then(|a| k.angle_col(a)).map_or(0.0, |c| col[c]);
                            (stiff * rel).abs().max(stiff.abs() * 1e-3) * w.abs()
                        }
                        LoadNum::Tether(pt, _, tn) => s * tn.abs() * speed(pt, col),
                    }
                })
                .sum()
        })
        .collect()
}
