//! Derivation-based wrong answers: the equilibrium re-solved with one load's term flipped,
//! dropped, or with sin and cos swapped in its virtual displacement.

use super::*;
use crate::scalar::Scalar;
use crate::tolerances::{SAME_ANSWER, VARIANT_CONVERGED};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// The derivation-based wrong answers of a problem whose unknowns are all load magnitudes:
/// from the virtual-work table at the equilibrium, re-solve the linear system with one known
/// term's sign flipped, one known term dropped, or sin and cos swapped in one load's virtual
/// displacement ((δx, δy) → (−δy, −δx), exact for a point on a rotating bar).
pub(super) fn wrong_variants(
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
                        let v = eq.k.layout().velocity(pt, &unit.p, col);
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
                match model.load(term.load).unknown {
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
                    UnknownTarget::Load(l) => u[model.load(l).unknown.unwrap_or(0)],
                    UnknownTarget::Coordinate(_) => f64::NAN,
                })
                .collect()
        })
    };
    let mut out = Vec::new();
    for (t, term) in terms.iter().enumerate() {
        let known = model.load(term.load).unknown.is_none();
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
    out.retain(|(_, u)| {
        u.iter()
            .zip(&right)
            .any(|(a, b)| !close(*a, *b, SAME_ANSWER, 0.0))
    });
    out
}

/// A change to one term of the virtual-work equations: the mistakes a student makes.
#[derive(Clone, Copy)]
enum Change {
    /// The term's sign is wrong.
    Flip,
    /// The term is left out.
    Drop,
    /// Sin and cos are swapped in its virtual displacement: (δx, δy) → (−δy, −δx).
    Swap,
}

/// The weighted residual w_j (Q_j + δ_j) of the equilibrium with one term changed, at a
/// configuration p with magnitudes u and virtual displacements ∂p/∂q, in any scalar type (dual
/// numbers give its exact derivative). `None` when the change does not apply (a swap needs a
/// force at one point).
fn changed_residual<S: Scalar>(
    eq: &Equilibrium,
    t: usize,
    change: Change,
    (p, u, dpdq): (&[S], &[S], &[Vec<S>]),
) -> Option<Vec<S>> {
    let table = virtual_work::term_table(&eq.k, &eq.terms, p, u, dpdq);
    let forces = virtual_work::generalized_forces(&table, dpdq.len());
    let row = &table[t];
    let delta: Vec<S> = match change {
        Change::Flip => row.iter().map(|v| *v * (-2.0)).collect(),
        Change::Drop => row.iter().map(|v| -*v).collect(),
        Change::Swap => {
            let [Action::Force(pt, f)] = virtual_work::applied_with(&eq.k, &eq.terms[t], p, u)[..]
            else {
                return None;
            };
            let grad = eq.k.layout().pos_grad(pt, p);
            dpdq.iter()
                .zip(row)
                .map(|(col, v)| {
                    let mut w = [S::from(0.0), S::from(0.0)];
                    for (c, d) in &grad {
                        w[0] += d[0] * col[*c];
                        w[1] += d[1] * col[*c];
                    }
                    f[0] * (-w[1]) + f[1] * (-w[0]) - *v
                })
                .collect()
        }
    };
    Some(
        forces
            .iter()
            .zip(delta)
            .enumerate()
            .map(|(j, (a, b))| (*a + b) * eq.weight(j))
            .collect(),
    )
}

/// The same library of wrong answers where coordinates are unknown: each changed equilibrium
/// Q(z) + δ(z) = 0 (one known term's sign flipped, one dropped, sin and cos swapped in one
/// virtual displacement) is solved by Newton's method from the right answer, with its exact
/// Jacobian (dual numbers through the position analysis and the virtual displacements).
/// Variants that do not converge nearby are left out.
pub(super) fn wrong_variants_nonlinear(
    model: &Model,
    eq: &Equilibrium,
    ev: &crate::equilibrium::Evaluation,
    deadline: std::time::Instant,
) -> Vec<(String, Vec<f64>)> {
    let n = eq.k.coords.len();
    let l = eq.k.inst.length_scale;
    // z: the unknowns in Model::unknowns order; a direction of z as dual q and u
    let to_qu = |z: &[f64], dir: Option<usize>| -> (Vec<Dual64>, Vec<Dual64>) {
        let mut q: Vec<Dual64> = ev.q.iter().map(|&v| Dual64::from(v)).collect();
        let mut u: Vec<Dual64> = ev.u.iter().map(|&v| Dual64::from(v)).collect();
        for (i, ((_, t), v)) in model.unknowns.iter().zip(z).enumerate() {
            let d = Dual64::new(*v, if dir == Some(i) { 1.0 } else { 0.0 });
            match *t {
                UnknownTarget::Coordinate(c) => q[c.index()] = d,
                UnknownTarget::Load(li) => u[model.load(li).unknown.unwrap_or(0)] = d,
            }
        }
        (q, u)
    };
    // the residual at z and its Jacobian ∂r/∂z
    let linearize = |z: &[f64], t: usize, change: Change| -> Option<(Vec<f64>, DMatrix<f64>)> {
        let (q, u) = to_qu(z, None);
        let re = |v: &[Dual64]| v.iter().map(|x| x.re).collect::<Vec<f64>>();
        let e = eq.evaluate_at(&re(&q), &re(&u), &ev.p).ok()?;
        let r = changed_residual(eq, t, change, (&e.p, &e.u, &e.dpdq))?;
        let mut jac = DMatrix::zeros(n, z.len());
        for c in 0..z.len() {
            let (q, u) = to_qu(z, Some(c));
            let p = eq.k.lift(&e.p, &q, &eq.used)?;
            let dpdq = eq.k.dp_dq(&p, &eq.used)?;
            let rd = changed_residual(eq, t, change, (&p, &u, &dpdq))?;
            for (j, v) in rd.iter().enumerate() {
                jac[(j, c)] = v.eps;
            }
        }
        Some((r, jac))
    };
    let z0 = ev.unknown_values(model);
    let scale = eq.scale(ev).max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for (t, term) in eq.terms.iter().enumerate() {
        let known = model.load(term.load).unknown.is_none();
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
            if std::time::Instant::now() > deadline {
                break;
            }
            let mut z = z0.clone();
            for _ in 0..30 {
                let Some((r, jac)) = linearize(&z, t, change) else {
                    continue 'variant;
                };
                if r.iter().fold(0.0f64, |a, v| a.max(v.abs())) <= VARIANT_CONVERGED * scale {
                    out.push((sentence, z));
                    continue 'variant;
                }
                let rhs = DVector::from_iterator(n, r.iter().map(|v| -v));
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
    out.retain(|(_, u)| {
        u.iter()
            .zip(&z0)
            .any(|(a, b)| !close(*a, *b, SAME_ANSWER, 0.0))
    });
    out
}

/// The point and force of a term that acts at one point (forces, tethers, gravity).
pub(super) fn term_point_force(
    eq: &Equilibrium,
    t: &virtual_work::Term,
    p: &[f64],
    u: &[f64],
) -> Option<(PointId, [f64; 2])> {
    let s = eq.k.model.load(t.load).unknown.map_or(1.0, |i| u[i]);
    match virtual_work::applied(&eq.k, t, p, s).as_slice() {
        [Action::Force(pt, f)] => Some((*pt, *f)),
        _ => None,
    }
}
