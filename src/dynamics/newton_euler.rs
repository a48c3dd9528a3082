//! The accelerations by Newton–Euler, independently of Lagrange's equations: every body's
//!
//! ```text
//!   ΣF = m a_G          ΣM_O = I α + (r_G − O) × m a_G      (O the body's origin)
//! ```
//!
//! with the loads (dashpots at the state's velocities), the joints' reactions as unknowns, and
//! a_G, α linear in q̈ (a_G = J_G q̈ + a_G⁰). One least-squares solve for (q̈, reactions): its
//! q̈ must be the one M q̈ + h = Q gives.

use super::{Dynamics, Motion};
use crate::elements::Action;
use crate::error::{Error, ErrorKind};
use crate::ids::BodyId;
use crate::kinematics::Kinematics;
use crate::pose::{cross, sub, Layout};
use crate::virtual_work;
use nalgebra::{DMatrix, DVector};

/// Each body's rows: (first row, whether it has a moment row).
fn rows(g: &Layout, nb: usize) -> (Vec<(usize, bool)>, usize) {
    let mut out = Vec::with_capacity(nb);
    let mut r = 0;
    for b in 0..nb {
        let rotates = g.angle_col(BodyId::new(b)).is_some();
        out.push((r, rotates));
        r += if rotates { 3 } else { 2 };
    }
    (out, r)
}

/// Adds the force and moment (about each body's origin) of `actions` into column `col` of
/// `a`, times `sign`.
fn add_actions(
    a: &mut DMatrix<f64>,
    col: usize,
    (g, p): (&Layout, &[f64]),
    rows: &[(usize, bool)],
    actions: &[Action],
    sign: f64,
) {
    for act in actions {
        match *act {
            Action::Force(pt, f) => {
                let Some(b) = g.body_of(pt) else {
                    continue;
                };
                let (r, rotates) = rows[b.index()];
                a[(r, col)] += sign * f[0];
                a[(r + 1, col)] += sign * f[1];
                if rotates {
                    let arm = sub(g.pos(pt, p), g.origin(b, p));
                    a[(r + 2, col)] += sign * cross(arm, f);
                }
            }
            Action::Couple(b, m) => {
                let (r, rotates) = rows[b.index()];
                if rotates {
                    a[(r + 2, col)] += sign * m;
                }
            }
        }
    }
}

/// q̈ at the state of `motion` ((q, q̇, t) as it was evaluated) by Newton–Euler.
///
/// # Errors
/// [`ErrorKind::Singular`] when the free-body equations do not determine q̈.
pub(crate) fn accelerations(d: &Dynamics, motion: &Motion, t: f64) -> Result<DVector<f64>, Error> {
    let model = d.model;
    let inst = model.instantiate_at(&d.params, t)?;
    let k = Kinematics::new(model, &inst);
    let g = k.layout();
    let p = &motion.p;
    let n = motion.dpdq.len();
    let (rows, neq) = rows(g, model.bodies.len());
    let joints: Vec<_> = inst
        .joints
        .iter()
        .flat_map(|j| j.unit_reactions(g, p))
        .collect();
    let ncols = n + joints.len();
    let mut a = DMatrix::zeros(neq, ncols);
    let mut rhs = DVector::zeros(neq);
    // the loads (at rest, and the dashpots at ṗ) on the right
    let mut applied: Vec<Action> = Vec::new();
    for term in virtual_work::terms(&k) {
        let s = model.load(term.load).unknown.map_or(1.0, |i| d.u[i]);
        applied.extend(virtual_work::applied(&k, &term, p, s));
        applied.extend(
            inst.load(term.load)
                .rate_applied(term.part, g, p, &motion.pdot),
        );
    }
    {
        let mut col = DMatrix::zeros(neq, 1);
        add_actions(&mut col, 0, (g, p), &rows, &applied, 1.0);
        for r in 0..neq {
            rhs[r] -= col[(r, 0)];
        }
    }
    // the reactions' unit forces as columns
    for (c, (_, actions)) in joints.iter().enumerate() {
        add_actions(&mut a, n + c, (g, p), &rows, actions, 1.0);
    }
    // −m a_G and −(I α + arm × m a_G), a_G = J_G q̈ + a_G⁰
    for (b, &(r, rotates)) in rows.iter().enumerate() {
        let Some((m, at)) = inst.masses[b] else {
            continue;
        };
        let inertia = inst.inertias[b].unwrap_or(0.0);
        let body = BodyId::new(b);
        let arm = sub(g.pos(at, p), g.origin(body, p));
        let inertial = |acc: [f64; 2], alpha: f64| {
            (
                [m * acc[0], m * acc[1]],
                inertia * alpha + cross(arm, [m * acc[0], m * acc[1]]),
            )
        };
        let angle = g.angle_col(body);
        for (j, col) in motion.dpdq.iter().enumerate() {
            let (f, mo) = inertial(g.velocity(at, p, col), angle.map_or(0.0, |c| col[c]));
            a[(r, j)] -= f[0];
            a[(r + 1, j)] -= f[1];
            if rotates {
                a[(r + 2, j)] -= mo;
            }
        }
        let (f0, m0) = inertial(
            g.acceleration(at, p, &motion.pdot, &motion.pddot0),
            angle.map_or(0.0, |c| motion.pddot0[c]),
        );
        rhs[r] += f0[0];
        rhs[r + 1] += f0[1];
        if rotates {
            rhs[r + 2] += m0;
        }
    }
    let singular = || {
        Error::new(
            ErrorKind::Singular,
            "bodies",
            "the free-body equations do not determine the accelerations here",
        )
    };
    let svd = crate::scalar::svd(a, true, true).ok_or_else(singular)?;
    let smax = svd.singular_values.iter().fold(0.0f64, |x, &y| x.max(y));
    let x = svd
        .solve(&rhs, 1e-12 * smax.max(f64::MIN_POSITIVE))
        .map_err(|_| singular())?;
    Ok(x.rows(0, n).into_owned())
}
