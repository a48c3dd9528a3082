//! Finding the equilibrium: Q(q, u) = 0.
//!
//! - Only load magnitudes unknown: Q is affine in them, Q = Q0 + A u; one linear solve, with a
//!   conditioning test relative to the problem's scale (a toggle position makes A singular).
//! - Coordinates unknown (with or without magnitudes): Newton's method through argmin
//!   ([`crate::solver::DampedNewton`]) with the exact Jacobian ∂Q/∂z. The Jacobian includes how
//!   the virtual displacements change with the configuration (∂²r/∂q²): the position analysis
//!   is differentiated through one Newton step in dual numbers, then ∂p/∂q is solved in dual
//!   numbers too.

mod linear;
mod newton;
mod search;
mod stability;

pub(crate) use search::all_equilibria;

use crate::equilibrium::{Equilibrium, Evaluation};
use crate::error::Error;
use crate::fmt::fmt_num;
use crate::model::Model;
use crate::solution::{Dof, GeneralizedForce, Solution, SolverReport, StabilityKind};
use crate::virtual_work;
use indexmap::IndexMap;

use crate::error::ErrorKind;
use crate::tolerances::{AMPLIFICATION, DENSE_BODIES, DENSE_FALLBACK_BODIES, NEAR_COLLINEAR};
pub(crate) use crate::tolerances::{NEAR_SINGULAR, SINGULAR};

/// "; O, B and C are nearly collinear" where joints line up near a toggle, else nothing.
fn near_collinear(eq: &Equilibrium, p: &[f64]) -> String {
    let lines = crate::kinematics::collinear_joints(&eq.k, p, NEAR_COLLINEAR);
    if lines.is_empty() {
        String::new()
    } else {
        format!(
            "; {} {} nearly collinear (a toggle position)",
            lines.join("; "),
            if lines.len() == 1 { "are" } else { "are each" }
        )
    }
}

/// A warning when the unknown magnitudes are more than [`AMPLIFICATION`] times the applied
/// loads (each measured as Σ |f| + Σ |M|/L of what it applies): a reaction far larger than the
/// loads means a position near a toggle, where small changes alter it greatly.
fn amplification_warning(eq: &Equilibrium, ev: &Evaluation) -> Option<String> {
    let model = eq.k.model;
    let size = |t: &virtual_work::Term, s: f64| eq.load_size_of(t, &ev.p, s);
    let known: f64 = eq
        .terms
        .iter()
        .filter(|t| model.load(t.load).unknown.is_none())
        .map(|t| size(t, 1.0))
        .sum();
    if known <= 0.0 {
        return None;
    }
    let (name, worst) = eq
        .terms
        .iter()
        .filter_map(|t| model.load(t.load).unknown.map(|i| (t, ev.u[i])))
        .map(|(t, u)| (t.label.clone(), size(t, u) / known))
        .fold(
            (String::new(), 0.0f64),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    (worst > AMPLIFICATION).then(|| {
        format!(
            "{name} is {} times the applied loads: the mechanism is near a singular (toggle) position, where the answer holds for the exact geometry but small changes alter it greatly{}",
            fmt_num(worst),
            near_collinear(eq, &ev.p)
        )
    })
}

/// Whether the sparse maximal-coordinate engine solves this problem (`settings.engine`; by
/// default above [`DENSE_BODIES`] bodies).
pub(crate) fn uses_sparse_engine(model: &Model) -> bool {
    if model.is_elastic() {
        return true; // its nodes' displacements are the unknowns (the model refuses "reduced")
    }
    match model.engine {
        crate::format::Engine::Auto => model.bodies.len() > DENSE_BODIES,
        crate::format::Engine::Reduced => false,
        crate::format::Engine::Maximal => true,
    }
}

/// Solves the problem at the parameter values `params`.
///
/// # Errors
/// Any input, counting, assembly, singularity or convergence failure, typed by [`ErrorKind`].
pub(crate) fn solve(model: &Model, params: &[f64]) -> Result<Solution, Error> {
    solve_with(model, params, &Search::default())
}

/// How hard Newton tries for unknown configurations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    /// Whether the maximal-coordinate run and continuation follow a failed Newton run.
    pub(crate) fallbacks: bool,
    /// When to stop, whatever the progress.
    pub(crate) deadline: std::time::Instant,
}

impl Default for Search {
    fn default() -> Self {
        Search {
            fallbacks: true,
            deadline: std::time::Instant::now() + newton::TIME_LIMIT,
        }
    }
}

/// [`solve`] with the effort given by `search`.
///
/// # Errors
/// As [`solve`].
pub(crate) fn solve_with(
    model: &Model,
    params: &[f64],
    search: &Search,
) -> Result<Solution, Error> {
    let inst = model.instantiate(params)?;
    if uses_sparse_engine(model) {
        match crate::engine::solve(model, &inst, search.deadline) {
            // the dense path names redundant joints and has its own fallbacks: let it try
            // where it is affordable and the engine was not asked for by name
            Err(e)
                if model.engine == crate::format::Engine::Auto
                    && !model.is_elastic()
                    && model.bodies.len() <= DENSE_FALLBACK_BODIES
                    && matches!(
                        e.kind,
                        ErrorKind::Singular | ErrorKind::IllPosed | ErrorKind::NoConvergence
                    ) => {}
            other => return other,
        }
    }
    let eq = Equilibrium::new(model, &inst)?;
    let (ev, report, warnings) = equilibrium_with(&eq, search)?;
    finish(model, &eq, ev, report, warnings)
}

/// Solves at `params` starting from a nearby configuration (coordinates q, positions p) —
/// continuation — or from the file's guesses without one; returns the solution with its q and
/// p, to continue from.
///
/// # Errors
/// As [`solve`].
pub(crate) fn solve_near(
    model: &Model,
    params: &[f64],
    near: Option<(&[f64], &[f64])>,
    search: &Search,
) -> Result<(Solution, Vec<f64>, Vec<f64>), Error> {
    let inst = model.instantiate(params)?;
    let Some((q, p)) = near.filter(|_| !uses_sparse_engine(model)) else {
        let s = solve_with(model, params, search)?;
        let q = model
            .coords
            .iter()
            .map(|c| s.coordinates.get(&c.name).copied().unwrap_or(0.0))
            .collect();
        let p = model.positions(&s.poses);
        return Ok((s, q, p));
    };
    let eq = Equilibrium::new_near(model, &inst, q, p)?;
    let (ev, report, warnings) = equilibrium_with(&eq, search)?;
    let (q, p) = (ev.q.clone(), ev.p.clone());
    let s = finish(model, &eq, ev, report, warnings)?;
    Ok((s, q, p))
}

/// Finds the equilibrium of a set-up problem: the evaluation there, how it was found, and the
/// warnings (near-singular positions). No cross-check, no report: the fast path the checker uses.
///
/// # Errors
/// As [`solve`].
pub(crate) fn equilibrium(
    eq: &Equilibrium,
) -> Result<(Evaluation, SolverReport, Vec<String>), Error> {
    equilibrium_with(eq, &Search::default())
}

/// [`equilibrium`] with the effort given by `search`.
///
/// # Errors
/// As [`solve`].
pub(crate) fn equilibrium_with(
    eq: &Equilibrium,
    search: &Search,
) -> Result<(Evaluation, SolverReport, Vec<String>), Error> {
    let mut warnings = Vec::new();
    let (ev, report) = if eq.z_coords.is_empty() {
        linear::solve_linear(eq, &mut warnings)?
    } else {
        let (ev, report) = newton::solve_newton(eq, search)?;
        if report.condition_number > NEAR_SINGULAR {
            warnings.push(format!(
                "the Jacobian of the generalized forces is nearly singular here (condition number {:.3e}): a nearly neutral equilibrium or a position near a singular one; the answer is sensitive to the loads",
                report.condition_number
            ));
        }
        (ev, report)
    };
    // the conditioning warning, where given, already says how sensitive the answer is
    if report.condition_number <= NEAR_SINGULAR {
        if let Some(w) = amplification_warning(eq, &ev) {
            warnings.push(w);
        }
    }
    // a structure has no virtual displacement at all: nothing to warn about
    if !eq.k.coords.is_empty() && eq.loads_do_no_work(&ev) {
        warnings.push("no load does work in any virtual displacement here: every loaded point is at a dead point of its motion, so the generalized forces vanish whatever the loads (their scale vanishes too, and convergence is judged against the size of the loads instead)".to_string());
    }
    Ok((ev, report, warnings))
}

fn finish(
    model: &Model,
    eq: &Equilibrium,
    ev: Evaluation,
    report: SolverReport,
    mut warnings: Vec<String>,
) -> Result<Solution, Error> {
    let k = &eq.k;
    warnings.extend(crate::notes::input_warnings(model, &k.inst.params, &ev.q));
    let coord_names: Vec<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let unknowns: IndexMap<String, f64> = model
        .unknowns
        .iter()
        .map(|(n, _)| n.clone())
        .zip(ev.unknown_values(model))
        .collect();
    let slack_tethers = crate::notes::slack_tethers(model, &unknowns, &mut warnings);
    let coordinates: IndexMap<String, f64> = model
        .coords
        .iter()
        .zip(&ev.q)
        .map(|(c, v)| (c.name.clone(), *v))
        .collect();
    // coefficients of the unknown magnitudes: their terms per unit magnitude
    let mut generalized_forces = IndexMap::new();
    for (j, name) in coord_names.iter().enumerate() {
        let mut terms_map = IndexMap::new();
        let mut coefficients = IndexMap::new();
        for (t, term) in eq.terms.iter().enumerate() {
            *terms_map.entry(term.label.clone()).or_insert(0.0) += ev.table[t][j];
            if let Some(i) = model.load(term.load).unknown {
                let u = ev.u[i];
                let c = if u != 0.0 {
                    ev.table[t][j] / u
                } else {
                    // recompute the unit term
                    let mut unit = vec![0.0; eq.nu()];
                    unit[i] = 1.0;
                    let g = virtual_work::term_force(k, term, &ev.p, &unit);
                    g.iter().zip(&ev.dpdq[j]).map(|(a, b)| a * b).sum()
                };
                coefficients.insert(term.label.clone(), c);
            }
        }
        generalized_forces.insert(
            name.to_string(),
            GeneralizedForce {
                value: ev.forces[j],
                scale: ev.scales[j],
                terms: terms_map,
                rate_terms: virtual_work::rate_terms(k, &eq.terms, &ev.p, &ev.dpdq, j),
                coefficients,
            },
        );
    }
    let columns: Vec<(&str, &[f64])> = coord_names
        .iter()
        .zip(&ev.dpdq)
        .map(|(n, c)| (*n, c.as_slice()))
        .collect();
    let virtual_displacements = virtual_work::displacements(k, &eq.terms, &ev.p, &columns);
    let scale = eq.scale(&ev);
    let stab = stability::stability(eq, &ev, scale);
    if stab.kind == StabilityKind::Unstable && !eq.z_coords.is_empty() {
        warnings.push("this equilibrium is unstable (the reduced stiffness has a negative eigenvalue); another guess may lead to a stable one".to_string());
    }
    let poses = model.poses(&ev.p);
    let dof = Dof {
        count: eq.assembly.dof,
        grubler: eq.assembly.grubler,
        redundant: eq
            .assembly
            .redundant
            .iter()
            .map(|&r| {
                let c = &k.constraints[r];
                format!("{}.{}", model.joint(c.joint).name, c.component.name())
            })
            .collect(),
    };
    let (mut cross_check, members) = crate::newton_euler::cross_check(
        model,
        (k, &eq.terms),
        &ev,
        &unknowns,
        &eq.released_reactions(&ev),
        report.condition_number,
    )?;
    // reactions and member forces asked by name, each by releasing its constraint
    let mut unknowns = unknowns;
    let released = if model.released_names().next().is_none() {
        IndexMap::new()
    } else {
        let lu = k.square_lu(&ev.p, &eq.used);
        let n = k.dim();
        let row = |c: usize| eq.used.iter().position(|&u| u == c);
        let motion = |i: usize| {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            lu.as_ref().map(|lu| lu.solve(&e))
        };
        crate::virtual_work::released(
            k,
            &eq.terms,
            (&ev.p, &ev.u),
            &crate::virtual_work::Release {
                row: &row,
                motion: &motion,
            },
            (&mut cross_check, &mut unknowns),
            &members,
        )?
    };
    Ok(Solution {
        time: k.inst.time,
        time_dependent: virtual_work::time_dependent(k, &eq.terms, (&ev.p, &ev.u))?,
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
        degrees_of_freedom: dof,
        solver: report,
        stability: stab,
        poses,
        warnings,
        slack_tethers,
        cross_check,
        displacements_left_out: 0,
    })
}
