//! Structures with elastic members: the undeformed shape, the small-displacement answer and
//! the deformation report.
//!
//! An elastic link is a load (its tension k·(|AB| − L)), so the engine's equations already
//! are the geometrically exact equilibrium on the deformed shape. What this adds:
//!
//! - the **undeformed shape**: the positions where every elastic member has its length and
//!   every joint holds, found by Newton with the elastic members as the only loads from the
//!   bodies' guesses (no iterations when the guesses are that shape);
//! - the **small-displacement answer**: one Newton step from the undeformed shape with every
//!   multiplier zero. There the Jacobian is the linear stiffness (each member's k e eᵀ, no
//!   geometric stiffness since no member is stressed yet) bordered by the joints' rows, and
//!   the residual is the loads: the step solves K u + Bᵀλ = f, B u = 0, the textbook linear
//!   analysis (the displacement method) in one sparse factorization.

use super::saddle::Saddle;
use crate::error::{Error, ErrorKind};
use crate::kinematics::Kinematics;
use crate::model::Model;
use crate::pose::sub;
use crate::solution::{BodyDisplacement, Deformation, Solution};
use crate::solver::LinearSolve;
use crate::sparse::SaddleSolve;
use crate::tolerances::DENSE_FALLBACK_BODIES;
use crate::virtual_work::Term;
use indexmap::IndexMap;
use nalgebra::DVector;
use std::time::Instant;

/// The undeformed shape from the guesses `p0`: Newton with only the elastic members loading.
///
/// # Errors
/// [`ErrorKind::IllPosed`] when no such shape is found (the members' lengths do not fit
/// together: a lack of fit).
pub(super) fn undeformed(
    k: &Kinematics,
    terms: &[Term],
    p0: &[f64],
    force: f64,
    deadline: Instant,
) -> Result<Vec<f64>, Error> {
    let model = k.model;
    let elastic: Vec<Term> = terms
        .iter()
        .filter(|t| model.load(t.load).kind.is_elastic_link())
        .cloned()
        .collect();
    let sys = Saddle::new(k, &elastic, &[], force);
    let kept = &model.kept.undeformed;
    match super::newton(sys, p0, model, deadline, (true, Some(kept))) {
        Ok((found, _)) => {
            kept.keep(found.linear);
            Ok(found.p)
        }
        Err(e) if e.kind == ErrorKind::Singular => Err(e),
        Err(e) => Err(Error::new(
            ErrorKind::IllPosed,
            "joints",
            format!(
                "the elastic members cannot all have their lengths at once (no undeformed shape near the bodies' guesses: {})",
                e.message
            ),
        )
        .hint("give each elastic link the distance between its ends in the undeformed structure, and the nodes' guesses there")),
    }
}

/// The small-displacement answer: poses and multipliers after one Newton step from the
/// undeformed shape `pu` with zero multipliers. `None` when that system is singular: the
/// structure moves without stretching a member ([`collapse`] says how).
pub(super) fn small_displacement(
    sys: &Saddle,
    pu: &[f64],
    linear: &mut SaddleSolve,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let nc = sys.constraint_rows();
    let x0 = sys.scaled(pu, &vec![0.0; nc], &[]);
    let j = sys.scaled_jacobian(x0.as_slice());
    // the undeformed shape is stress-free by definition: the members' forces there (their
    // round-off, about ε·k·L each) are left out of the right-hand side
    let r = DVector::from_vec(sys.scaled_residual_without_elastic(x0.as_slice()));
    let dx = linear.solve(&j, &(-r))?;
    let (p, lambda, _) = sys.split((x0 + dx).as_slice());
    Some((p, lambda))
}

/// The members' small-displacement forces and the deformation, added to the solution:
/// an elastic link's force is k e·(Δd) on the undeformed shape (e its direction there, Δd the
/// change of the vector between its ends), a rigid link's its multiplier from the same step.
pub(super) fn add_deformation(
    s: &mut Solution,
    k: &Kinematics,
    terms: &[Term],
    pu: &[f64],
    (p1, lambda1): (&[f64], &[f64]),
) {
    let model = k.model;
    let g = k.layout();
    for t in terms {
        let load = k.inst.load(t.load);
        let (Some((a, b)), Some((_, stiffness, _))) =
            (load.member_ends(), load.elastic_member(g, pu))
        else {
            continue;
        };
        let d0 = sub(g.pos(b, pu), g.pos(a, pu));
        let d1 = sub(g.pos(b, p1), g.pos(a, p1));
        let len = d0[0].hypot(d0[1]);
        let stretch = (d0[0] * (d1[0] - d0[0]) + d0[1] * (d1[1] - d0[1])) / len;
        if let Some(m) = s.members.get_mut(&model.load(t.load).name) {
            m.small_displacement = Some(stiffness * stretch);
        }
    }
    for (cr, &mu) in k.constraints.iter().zip(lambda1) {
        let joint = k.inst.joint(cr.joint);
        if joint.kind() != "link" {
            continue;
        }
        let axial = joint.released(cr.component, mu, g, p1);
        if let Some(m) = s.members.get_mut(&model.joints[cr.joint.index()].name) {
            m.small_displacement = Some(axial);
        }
    }
    let p = model.positions(&s.poses);
    let exact = displacements(model, pu, &p);
    let l = k.inst.length_scale;
    let largest = exact.values().fold(0.0f64, |m, d| m.max(d.dx.hypot(d.dy))) / l;
    s.deformation = Some(Deformation {
        displacements: exact,
        small_displacements: displacements(model, pu, p1),
        largest_relative: largest,
    });
}

/// Each body's displacement from the poses `from` to `to`.
fn displacements(model: &Model, from: &[f64], to: &[f64]) -> IndexMap<String, BodyDisplacement> {
    model
        .bodies
        .iter()
        .map(|b| {
            let o = b.offset;
            let d = BodyDisplacement {
                dx: to[o] - from[o],
                dy: to[o + 1] - from[o + 1],
                rotation: (b.dim() == 3).then(|| to[o + 2] - from[o + 2]),
            };
            (b.name.clone(), d)
        })
        .collect()
}

/// The error for a structure whose elastic members do not hold it (its stiffness is singular
/// at the undeformed shape): the collapse mode of the same structure with its members rigid,
/// named by the dense path's count (affordable up to [`DENSE_FALLBACK_BODIES`] bodies).
pub(super) fn collapse(model: &Model, params: &[f64]) -> Error {
    let base = "the elastic members do not hold this structure: it can move without stretching any of them (its stiffness is singular at the undeformed shape)";
    let generic = || {
        Error::new(ErrorKind::IllPosed, "joints", base)
            .hint("add a member or a support across the motion")
    };
    if model.bodies.len() > DENSE_FALLBACK_BODIES {
        return generic();
    }
    let rigid = model.with_rigid_members();
    let Ok(inst) = rigid.instantiate(params) else {
        return generic();
    };
    match crate::equilibrium::Equilibrium::new(&rigid, &inst) {
        Err(e) if e.kind == ErrorKind::IllPosed && e.path == "coordinates" => Error::new(
            ErrorKind::IllPosed,
            "joints",
            format!("{base}; with every member rigid, {}", e.message),
        )
        .hint("add a member or a support across that motion"),
        _ => generic(),
    }
}
