//! The engine's [`Solution`]: the same contract as the dense path's, read off the sparse
//! solution. The virtual-work table is given for the coordinates asked (or all of them when
//! there are few); `solver.condition_number` is 0 (not estimated) and `stability.eigenvalues`
//! is empty: stability comes from the inertia of the saddle-point matrix.

use super::saddle::Saddle;
use super::Found;
use crate::equilibrium::Evaluation;
use crate::error::{Error, ErrorKind};
use crate::ids::JointId;
use crate::kinematics::Kinematics;
use crate::model::{Model, UnknownTarget};
use crate::solution::{
    Dof, GeneralizedForce, Method, Solution, SolverReport, Stability, StabilityKind,
};
use crate::sparse::{SaddleSolve, Slot, SparseLu, Triplets};
use crate::tolerances::NEUTRAL_STIFFNESS;
use crate::tolerances::SHOWN_COORDINATES;
use crate::virtual_work::{self, Term};
use indexmap::IndexMap;

/// Builds the solution.
///
/// # Errors
/// A free-body system that is not finite; ∂p/∂q that cannot be solved for (a singular
/// parametrization at the answer).
pub(crate) fn solution(
    model: &Model,
    k: &Kinematics,
    terms: &[Term],
    sys: &Saddle,
    mut found: Found,
) -> Result<Solution, Error> {
    let g = k.layout();
    let p = &found.p;
    let q: Vec<f64> = k.coords.iter().map(|r| r.value(g, p)).collect();
    let unknowns: IndexMap<String, f64> = model
        .unknowns
        .iter()
        .map(|(n, t)| {
            let v = match *t {
                UnknownTarget::Coordinate(c) => q[c.index()],
                UnknownTarget::Load(l) => found.u[model.load(l).unknown.unwrap_or(0)],
            };
            (n.clone(), v)
        })
        .collect();
    let mut warnings = crate::notes::input_warnings(model, &k.inst.params, &q);
    let slack_tethers = crate::notes::slack_tethers(model, &unknowns, &mut warnings);
    let coordinates = model
        .coords
        .iter()
        .zip(&q)
        .map(|(c, v)| (c.name.clone(), *v))
        .collect();
    let shown = shown_coordinates(model);
    let columns = displacement_columns(k, p, &shown)?;
    let generalized_forces = generalized_forces(model, k, terms, p, &found.u, &shown, &columns);
    let named: Vec<(&str, &[f64])> = shown
        .iter()
        .zip(&columns)
        .map(|(&j, c)| (model.coords[j].name.as_str(), c.as_slice()))
        .collect();
    let virtual_displacements = virtual_work::displacements(k, terms, p, &named);
    if shown.len() < model.coords.len() {
        warnings.push(format!(
            "the virtual-work table is shown for {} of {} coordinates; ask for others with --displacements NAME,NAME (or \"settings\": {{\"displacements\": [...]}})",
            shown.len(),
            model.coords.len()
        ));
    }
    let stability = if model.dim == k.constraints.len() {
        // a rigid structure: nothing moves (the joints fix every body); one with elastic
        // members moves by deforming them, and its stiffness is judged like a mechanism's
        Stability {
            kind: StabilityKind::Rigid,
            eigenvalues: Vec::new(),
        }
    } else {
        let linear = &mut found.linear;
        stability(
            sys,
            &found.p,
            &found.lambda,
            &found.u,
            (linear, &model.kept.inertia),
        )
    };
    // the Newton steps' solve has done its last work: its analysis serves the next solve
    model.kept.newton.keep(found.linear);
    if stability.kind == StabilityKind::Unstable && model.coords.iter().any(|c| c.unknown) {
        warnings.push("this equilibrium is unstable (the reduced stiffness has a negative eigenvalue); another guess may lead to a stable one".to_string());
    }
    let by_virtual_work: Vec<(JointId, crate::elements::joint::Component, f64)> = k
        .constraints
        .iter()
        .zip(&found.lambda)
        .map(|(cr, &mu)| {
            let v = k.inst.joint(cr.joint).released(cr.component, mu, g, p);
            (cr.joint, cr.component, v)
        })
        .collect();
    let ev = Evaluation::configuration(found.p.clone(), q.clone(), found.u.clone());
    let (mut cross_check, members) =
        crate::newton_euler::cross_check(model, (k, terms), &ev, &unknowns, &by_virtual_work, 0.0)?;
    let mut unknowns = unknowns;
    let released = released(
        k,
        terms,
        (p, &found.u),
        (&mut cross_check, &mut unknowns),
        &members,
    )?;
    let poses = model.poses(p);
    let dof = model.dim - k.constraints.len();
    Ok(Solution {
        time: k.inst.time,
        time_dependent: Vec::new(),
        deformation: None,
        distributed_loads: crate::notes::distributed_loads(k, &ev.p),
        members,
        released,
        title: model.title.clone(),
        parameters: model.parameter_map(&k.inst.params),
        unknowns,
        coordinates,
        generalized_forces,
        virtual_displacements,
        degrees_of_freedom: Dof {
            count: dof,
            grubler: dof as i64,
            redundant: Vec::new(),
        },
        solver: SolverReport {
            method: Method::Newton,
            iterations: found.iterations,
            residual: found.cost,
            relative_residual: found.cost,
            tolerance: model.tolerance,
            stopping_reason: format!(
                "{} (Newton in maximal coordinates: positions, multipliers and magnitudes at once, one sparse factorization per step)",
                found.reason
            ),
            history: found.history,
            condition_number: 0.0,
            error_estimate: found.error_estimate,
        },
        stability,
        poses,
        warnings,
        slack_tethers,
        cross_check,
        displacements_left_out: model.coords.len().saturating_sub(shown.len()),
    })
}

/// The coordinates whose virtual-work table is shown: those asked, else all when few.
fn shown_coordinates(model: &Model) -> Vec<usize> {
    if !model.displacements.is_empty() {
        let mut shown: Vec<usize> = Vec::new();
        for j in model
            .displacements
            .iter()
            .filter_map(|n| model.coord_index(n))
        {
            if !shown.contains(&j) {
                shown.push(j);
            }
        }
        return shown;
    }
    if model.coords.len() <= SHOWN_COORDINATES {
        (0..model.coords.len()).collect()
    } else {
        Vec::new()
    }
}

/// [Φ_p; s_p], each row dimensionless (lengths per L, so that the pivots do not depend on the
/// units): its row i times ṗ is row i's rate times its weight.
fn square_system(k: &Kinematics, p: &[f64]) -> Triplets {
    let g = k.layout();
    let np = k.dim();
    let nc = k.constraints.len();
    let mut a = Triplets::new(np, np, 6 * np);
    for (r, cr) in k.constraints.iter().enumerate() {
        let w = k.weight(&cr.row);
        for (c, v) in cr.row.grad_sparse(g, p).0 {
            a.push(r, c, v * w);
        }
    }
    for (j, row) in k.coords.iter().enumerate() {
        let w = k.weight(row);
        for (c, v) in row.grad_sparse(g, p).0 {
            a.push(nc + j, c, v * w);
        }
    }
    a
}

/// Each reaction or member force listed in `unknowns`, by releasing its constraint: one
/// sparse factorization of [Φ_p; s_p] and one solve each (the engine keeps every row, so a
/// constraint's place is its index).
fn released(
    k: &Kinematics,
    terms: &[Term],
    (p, u): (&[f64], &[f64]),
    listed: (&mut crate::solution::CrossCheck, &mut IndexMap<String, f64>),
    members: &IndexMap<String, crate::solution::Member>,
) -> Result<IndexMap<String, crate::solution::Released>, Error> {
    if k.model.released_names().next().is_none() {
        return Ok(IndexMap::new());
    }
    let np = k.dim();
    let a = square_system(k, p);
    k.model.kept.motions.lend(SparseLu::default(), |slu| {
        let lu = slu.factor(&a);
        let row = |c: usize| (c < k.constraints.len()).then_some(c);
        let motion = |i: usize| {
            let mut e = vec![0.0; np];
            e[i] = k.weight(&k.constraints[i].row);
            lu.as_ref()?.solve(&e)
        };
        crate::virtual_work::released(
            k,
            terms,
            (p, u),
            &crate::virtual_work::Release {
                row: &row,
                motion: &motion,
            },
            listed,
            members,
        )
    })
}

/// ∂p/∂q_j for the coordinates `shown`: [Φ_p; s_p] ∂p/∂q_j = e_j, one sparse factorization
/// and one solve per coordinate.
fn displacement_columns(
    k: &Kinematics,
    p: &[f64],
    shown: &[usize],
) -> Result<Vec<Vec<f64>>, Error> {
    if shown.is_empty() {
        return Ok(Vec::new());
    }
    let np = k.dim();
    let nc = k.constraints.len();
    let a = square_system(k, p);
    let singular = || {
        Error::new(
            ErrorKind::Singular,
            "coordinates",
            "the coordinates stop parametrizing the mechanism here (a singular position)",
        )
    };
    k.model.kept.motions.lend(SparseLu::default(), |slu| {
        let lu = slu.factor(&a).ok_or_else(singular)?;
        shown
            .iter()
            .map(|&j| {
                let mut e = vec![0.0; np];
                e[nc + j] = k.weight(&k.coords[j]);
                lu.solve(&e).ok_or_else(singular)
            })
            .collect()
    })
}

/// Q_j with each term's share and the coefficients of the unknown magnitudes.
fn generalized_forces(
    model: &Model,
    k: &Kinematics,
    terms: &[Term],
    p: &[f64],
    u: &[f64],
    shown: &[usize],
    columns: &[Vec<f64>],
) -> IndexMap<String, GeneralizedForce> {
    let g = k.layout();
    let mut out = IndexMap::new();
    if shown.is_empty() {
        return out; // no term's force is needed
    }
    let dot = |force: &[(usize, f64)], col: &[f64]| -> f64 {
        force.iter().map(|&(c, v)| v * col[c]).sum()
    };
    let forces: Vec<Vec<(usize, f64)>> = terms
        .iter()
        .map(|t| virtual_work::term_force_sparse(k, t, p, u).0)
        .collect();
    // the generalized force per unit magnitude of each term whose magnitude is unknown
    let unit_forces: Vec<Option<Vec<(usize, f64)>>> = terms
        .iter()
        .map(|t| {
            model.load(t.load).unknown.map(|i| {
                let mut unit = vec![0.0; u.len()];
                unit[i] = 1.0;
                virtual_work::term_force_sparse(k, t, p, &unit).0
            })
        })
        .collect();
    for (&j, col) in shown.iter().zip(columns) {
        let mut terms_map = IndexMap::new();
        let mut coefficients = IndexMap::new();
        let (mut value, mut scale) = (0.0, 0.0);
        for (t, term) in terms.iter().enumerate() {
            let v = dot(&forces[t], col);
            value += v;
            *terms_map.entry(term.label.clone()).or_insert(0.0) += v;
            let s = model.load(term.load).unknown.map_or(1.0, |i| u[i]);
            scale += k.inst.load(term.load).scale(term.part, g, p, s.abs(), col);
            if let Some(f) = &unit_forces[t] {
                coefficients.insert(term.label.clone(), dot(f, col));
            }
        }
        out.insert(
            model.coords[j].name.clone(),
            GeneralizedForce {
                value,
                scale,
                terms: terms_map,
                rate_terms: IndexMap::new(),
                coefficients,
            },
        );
    }
    out
}

/// Stable, unstable or neutral from the inertia of the saddle-point matrix [[K, Bᵀ], [B, 0]]
/// (K = −the stiffness): stable iff it has exactly as many positive eigenvalues as B has rows
/// and none zero. Factorized on the Newton steps' analysis (`linear`), which has this
/// pattern in a pure configuration problem, and as its saddle block where the Newton matrix
/// is bordered (as many unknown magnitudes as known coordinates); otherwise (another pattern)
/// by the solve kept in `own`.
fn stability(
    sys: &Saddle,
    p: &[f64],
    lambda: &[f64],
    u: &[f64],
    (linear, own): (&mut SaddleSolve, &Slot<SaddleSolve>),
) -> Stability {
    let x = sys.scaled(p, lambda, u);
    let j = sys.saddle_block(x.as_slice());
    let m = sys.constraint_rows();
    let inertia = linear
        .inertia_of_block(&j, NEUTRAL_STIFFNESS)
        .unwrap_or_else(|| {
            let (group, ngroups) = sys.groups();
            let fresh = SaddleSolve::new(group.len(), group, ngroups);
            own.lend(fresh, |s| s.inertia(&j, NEUTRAL_STIFFNESS))
        });
    let kind = match inertia {
        Some(i) if i.positive > m => StabilityKind::Unstable,
        Some(i) if i.positive == m && i.zero == 0 => StabilityKind::Stable,
        Some(i) if i.positive == m => StabilityKind::Neutral,
        _ => StabilityKind::Unknown,
    };
    Stability {
        kind,
        eigenvalues: Vec::new(),
    }
}
