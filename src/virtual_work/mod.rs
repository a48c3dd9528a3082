//! Virtual work: each load's generalized force in maximal coordinates, its term in each Q_j,
//! and the scale of the terms (for tolerances relative to the problem).
//!
//! A load's term in Q_j is Σ f · ∂r/∂q_j over the forces it applies and Σ M ∂φ/∂q_j over its
//! couples: what the load applies comes from the load itself
//! ([`applied`](crate::elements::load::LoadKind::applied)), generic over the scalar so that
//! the Jacobian of Q is exact.

mod released;
pub(crate) use released::{released, Release};

use crate::elements::{Action, Actions};
use crate::kinematics::Kinematics;
use crate::model::LoadId;
use crate::scalar::Scalar;
use indexmap::IndexMap;

/// One row of the virtual-work table: a load, or one part of it (gravity on one body).
#[derive(Debug, Clone)]
pub(crate) struct Term {
    /// How the report names it: `F`, `gravity on OB`.
    pub(crate) label: String,
    /// The load.
    pub(crate) load: LoadId,
    /// Which part of the load (see [`crate::elements::load::LoadKind::parts`]).
    pub(crate) part: usize,
}

/// The terms of a problem, load by load (gravity expanded per body with a mass).
pub(crate) fn terms(k: &Kinematics) -> Vec<Term> {
    let mut out = Vec::new();
    for (i, l) in k.model.loads.iter().enumerate() {
        for (part, body) in k.inst.loads[i].parts().into_iter().enumerate() {
            let label = match body {
                Some(b) => format!("{} on {}", l.name, k.model.body(b).name),
                None => l.name.clone(),
            };
            out.push(Term {
                label,
                load: LoadId::new(i),
                part,
            });
        }
    }
    out
}

/// The magnitude factor of a load: `u[i]` when its magnitude is unknown number i, else 1.
fn factor<S: Scalar>(k: &Kinematics, load: LoadId, u: &[S]) -> S {
    match k.model.load(load).unknown {
        Some(i) => u[i],
        None => S::from(1.0),
    }
}

#[cfg(test)]
thread_local! {
    /// Test builds only: flip the sign of this load's virtual-work term, to prove that the
    /// Newton–Euler cross-check catches a broken term.
    pub(crate) static FLIP_TERM: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
}

/// What a term applies to the bodies at p, with the unknown magnitudes `u`.
pub(crate) fn applied_with<S: Scalar>(k: &Kinematics, term: &Term, p: &[S], u: &[S]) -> Actions<S> {
    let s = factor(k, term.load, u);
    k.inst.load(term.load).applied(term.part, k.layout(), p, s)
}

/// What a term applies to the bodies at p, with magnitude factor `s` for an unknown magnitude:
/// the loads as Newton–Euler and the report see them.
pub(crate) fn applied(k: &Kinematics, term: &Term, p: &[f64], s: f64) -> Actions {
    k.inst.load(term.load).applied(term.part, k.layout(), p, s)
}

/// A term's generalized force in maximal coordinates, f · ∂r/∂p (dense, length `dim`), with the
/// unknown magnitudes `u`.
pub(crate) fn term_force<S: Scalar>(k: &Kinematics, term: &Term, p: &[S], u: &[S]) -> Vec<S> {
    let mut out = vec![S::from(0.0); k.dim()];
    add_term_force(k, term, p, u, &mut out);
    out
}

/// Adds a term's generalized force in maximal coordinates (see [`term_force`]) into `out`
/// (length `dim`): no allocation.
pub(crate) fn add_term_force<S: Scalar>(
    k: &Kinematics,
    term: &Term,
    p: &[S],
    u: &[S],
    out: &mut [S],
) {
    let s = factor(k, term.load, u);
    #[cfg(test)]
    let before = out.to_vec();
    k.inst
        .load(term.load)
        .add_generalized(term.part, k.layout(), p, s, out);
    #[cfg(test)]
    if FLIP_TERM.with(|f| f.get()) == Some(term.load.index()) {
        for (x, b) in out.iter_mut().zip(before) {
            *x = b + b - *x;
        }
    }
}

/// Adds every term's generalized force at p into `out` (length `dim`): G = Σ f·∂r/∂p.
pub(crate) fn add_total_force<S: Scalar>(
    k: &Kinematics,
    terms: &[Term],
    p: &[S],
    u: &[S],
    out: &mut [S],
) {
    for t in terms {
        add_term_force(k, t, p, u, out);
    }
}

/// A term's generalized force in maximal coordinates as sparse entries (the columns of the
/// bodies it acts on): the sparse engine's form of [`term_force`].
pub(crate) fn term_force_sparse<S: Scalar>(
    k: &Kinematics,
    term: &Term,
    p: &[S],
    u: &[S],
) -> crate::pose::SparseGrad<S> {
    let mut out = crate::pose::SparseGrad(Vec::with_capacity(6));
    term_force_sparse_into(k, term, p, u, &mut out);
    out
}

/// [`term_force_sparse`] into `out` (emptied first).
pub(crate) fn term_force_sparse_into<S: Scalar>(
    k: &Kinematics,
    term: &Term,
    p: &[S],
    u: &[S],
    out: &mut crate::pose::SparseGrad<S>,
) {
    out.0.clear();
    let s = factor(k, term.load, u);
    k.inst
        .load(term.load)
        .add_generalized(term.part, k.layout(), p, s, out);
    #[cfg(test)]
    if FLIP_TERM.with(|f| f.get()) == Some(term.load.index()) {
        for x in out.0.iter_mut() {
            x.1 = -x.1;
        }
    }
}

/// A term's generalized force at p appended to `grad` and, when `hess` is given, its derivative
/// in p to `hess`, when what it applies is fixed in space
/// ([`crate::elements::load::Load::fixed_in_space`]): a force f at a point that turns with its
/// body adds f · ∂²r/∂φ² = −f · R(φ)ρ at (φ, φ), and nothing else depends on p. Each entry
/// (c, v) of `hess` is at (c, c). From the bodies' sines and cosines `trig`
/// ([`crate::pose::Layout::trig_into`] at p). `false` (and the outputs untouched) for a load
/// whose actions move with the bodies, which the caller evaluates otherwise.
pub(crate) fn fixed_term_force(
    k: &Kinematics,
    term: &Term,
    (p, u): (&[f64], &[f64]),
    trig: &[(f64, f64)],
    grad: &mut crate::pose::SparseGrad<f64>,
    mut hess: Option<&mut crate::pose::SparseGrad<f64>>,
) -> bool {
    let load = k.inst.load(term.load);
    if !load.fixed_in_space() {
        return false;
    }
    #[cfg(test)]
    let from = (grad.0.len(), hess.as_deref().map_or(0, |h| h.0.len()));
    let g = k.layout();
    for action in applied_with(k, term, p, u) {
        match action {
            Action::Force(pt, f) => g.at(pt, p, trig).add_force(grad, hess.as_deref_mut(), f),
            Action::Couple(b, m) => g.add_couple(grad, b, m),
        }
    }
    #[cfg(test)]
    if FLIP_TERM.with(|f| f.get()) == Some(term.load.index()) {
        let hess = hess.map(|h| h.0[from.1..].iter_mut()).into_iter().flatten();
        for x in grad.0[from.0..].iter_mut().chain(hess) {
            x.1 = -x.1;
        }
    }
    true
}

/// A term's potential energy V (for a load whose `conservative()` holds): what `energy` draws,
/// and the independent route that tests compare −∂V/∂q with.
pub(crate) fn term_potential<S: Scalar>(k: &Kinematics, term: &Term, p: &[S], u: &[S]) -> S {
    let s = factor(k, term.load, u);
    k.inst
        .load(term.load)
        .potential(term.part, k.layout(), p, s)
}

/// Each term's contribution to each Q_j: `out[term][j]` = G_term · ∂p/∂q_j.
pub(crate) fn term_table<S: Scalar>(
    k: &Kinematics,
    terms: &[Term],
    p: &[S],
    u: &[S],
    dpdq: &[Vec<S>],
) -> Vec<Vec<S>> {
    let mut g = vec![S::from(0.0); k.dim()];
    terms
        .iter()
        .map(|t| {
            g.fill(S::from(0.0));
            add_term_force(k, t, p, u, &mut g);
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
    dpdq.iter()
        .map(|col| {
            terms
                .iter()
                .map(|t| {
                    let s = factor(k, t.load, u).abs();
                    k.inst.load(t.load).scale(t.part, k.layout(), p, s, col)
                })
                .sum()
        })
        .collect()
}

/// The virtual-displacement table: for every term, where each load's virtual work is read
/// (its sites: a point's δx, δy; a body's δφ), per unit δq_j, for the coordinates in `columns`
/// (name, ∂p/∂q_j).
pub(crate) fn displacements(
    k: &Kinematics,
    terms: &[Term],
    p: &[f64],
    columns: &[(&str, &[f64])],
) -> Vec<crate::solution::Displacement> {
    use crate::elements::load::Site;
    let model = k.model;
    let g = k.layout();
    let mut out = Vec::with_capacity(terms.len());
    for term in terms {
        for site in k.inst.load(term.load).sites(term.part, g) {
            let mut d = crate::solution::Displacement {
                load: term.label.clone(),
                point: String::new(),
                dx: IndexMap::new(),
                dy: IndexMap::new(),
                dphi: IndexMap::new(),
            };
            match site {
                Site::Point(pt) => {
                    d.point = model.point(pt).label.clone();
                    d.dx.reserve(columns.len());
                    d.dy.reserve(columns.len());
                    for (name, col) in columns {
                        let v = g.velocity(pt, p, col);
                        d.dx.insert(name.to_string(), v[0]);
                        d.dy.insert(name.to_string(), v[1]);
                    }
                }
                Site::Turn {
                    body,
                    against,
                    relative,
                } => {
                    let name = |b: crate::ids::BodyId| model.body(b).name.clone();
                    d.point = if relative {
                        format!(
                            "{} relative to {}",
                            name(body),
                            against.map_or("ground".to_string(), name)
                        )
                    } else {
                        name(body)
                    };
                    d.dphi.reserve(columns.len());
                    for (name, col) in columns {
                        let turn = |b| g.angle_col(b).map_or(0.0, |c| col[c]);
                        let w = turn(body) - against.map_or(0.0, turn);
                        d.dphi.insert(name.to_string(), w);
                    }
                }
            }
            out.push(d);
        }
    }
    out
}

/// In motion, each dashpot term's share of Q_j per unit of each coordinate's rate (`xdot`):
/// the virtual work along ∂p/∂q_j of what it applies when the mechanism moves at ∂p/∂q_k.
pub(crate) fn rate_terms(
    k: &Kinematics,
    terms: &[Term],
    p: &[f64],
    dpdq: &[Vec<f64>],
    j: usize,
) -> IndexMap<String, IndexMap<String, f64>> {
    let g = k.layout();
    let mut out = indexmap::IndexMap::new();
    for t in terms {
        let load = k.inst.load(t.load);
        let mut per_rate = indexmap::IndexMap::new();
        for (c, col) in dpdq.iter().enumerate() {
            let actions = load.rate_applied(t.part, g, p, col);
            if actions.is_empty() {
                continue;
            }
            let w = work(g, &actions, p, &dpdq[j]);
            if w != 0.0 {
                per_rate.insert(format!("{}dot", k.model.coords[c].name), w);
            }
        }
        if !per_rate.is_empty() {
            out.insert(t.label.clone(), per_rate);
        }
    }
    out
}

/// The labels of the terms that depend on the time: what they apply at p changes when t
/// does (the model read at settings.time and at a time an irrational step later).
///
/// # Errors
/// An expression undefined at the later time.
pub(crate) fn time_dependent(
    k: &Kinematics,
    terms: &[Term],
    (p, u): (&[f64], &[f64]),
) -> Result<Vec<String>, crate::error::Error> {
    let model = k.model;
    if !model.uses_time {
        return Ok(Vec::new());
    }
    let later = model.instantiate_at(&k.inst.params, k.inst.time + 0.739_085_133_215_160_6)?;
    let k2 = Kinematics::new(model, &later);
    let mut out = Vec::new();
    for t in terms {
        let s = factor(k, t.load, u);
        let (a, b) = (applied(k, t, p, s), applied(&k2, t, p, s));
        let same = a.len() == b.len()
            && a.iter().zip(&b).all(|(x, y)| match (x, y) {
                (Action::Force(_, f), Action::Force(_, h)) => f == h,
                (Action::Couple(_, m), Action::Couple(_, n)) => m == n,
                _ => false,
            });
        if !same && !out.contains(&t.label) {
            out.push(t.label.clone());
        }
    }
    Ok(out)
}

/// The virtual work of `actions` along the motion ṗ = `col`.
pub(crate) fn work(g: &crate::pose::Layout, actions: &[Action], p: &[f64], col: &[f64]) -> f64 {
    actions
        .iter()
        .map(|a| match a {
            Action::Force(pt, f) => {
                let v = g.velocity(*pt, p, col);
                f[0] * v[0] + f[1] * v[1]
            }
            Action::Couple(b, m) => g.angle_col(*b).map_or(0.0, |c| m * col[c]),
        })
        .sum()
}
