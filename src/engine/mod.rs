//! The sparse engine: equilibrium in maximal coordinates (../shared/DESIGN.md §5), for
//! mechanisms of any size.
//!
//! The unknowns are every body's pose p, one multiplier λ per constraint row and the unknown
//! magnitudes u; the equations g(p, u) + Φ_pᵀλ = 0, Φ(p) = 0 and s(p) = q for the known
//! coordinates ([`saddle`]). Each Newton step is one sparse LU factorization
//! ([`crate::sparse`]), run
//! by the same damped Newton solver as the minimal-coordinate path
//! ([`crate::solver::DampedNewton`], generic over its linear solve) with the same step limit,
//! so that a guess stays on its branch. Stability comes from the inertia of the saddle-point
//! matrix ([`crate::sparse::saddle_inertia`]), the reactions by virtual work are the multipliers, the
//! virtual-displacement table comes from sparse solves with [Φ_p; s_p] (one per coordinate
//! shown), and the Newton–Euler cross-check is the same independent free-body solution as
//! everywhere, solved sparse. Nothing here is quadratic in the number of bodies.
//!
//! Problems with more than [`crate::tolerances::DENSE_BODIES`] bodies are solved here;
//! `settings.engine` chooses for any problem.

mod report;
mod saddle;

use crate::error::{Error, ErrorKind};
use crate::fmt::fmt_num;
use crate::kinematics::Kinematics;
use crate::model::{Instance, Model};
use crate::solution::Solution;
use crate::solver::DampedNewton;
use crate::sparse::SaddleSolve;
use crate::tolerances::STALL_ACCEPT_CAP;
use crate::virtual_work;
use argmin::core::{Executor, State, TerminationReason};
use saddle::Saddle;
use std::time::Instant;

/// The equilibrium found: poses, multipliers, magnitudes, and how.
pub(crate) struct Found {
    pub(crate) p: Vec<f64>,
    pub(crate) lambda: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) iterations: u64,
    pub(crate) cost: f64,
    pub(crate) history: Vec<f64>,
    pub(crate) reason: String,
    /// The Newton steps' linear solve, with its analysis of the saddle-point pattern.
    pub(crate) linear: SaddleSolve,
}

/// Solves the problem at the instance `inst` with the sparse engine.
///
/// # Errors
/// Counting errors, a singular system, no convergence by the deadline.
pub(crate) fn solve(model: &Model, inst: &Instance, deadline: Instant) -> Result<Solution, Error> {
    let k = Kinematics::new(model, inst);
    let terms = virtual_work::terms(&k);
    count(model, &k)?;
    let p0 = k.initial_guess();
    let force = force_scale(&k, &terms, &p0);
    let sys = Saddle::new(&k, &terms, &inst.coords, force);
    let (found, sys) = newton(sys, &p0, model, deadline)?;
    report::solution(model, &k, &terms, &sys, found)
}

/// Newton in maximal coordinates from the poses `p0`, the known coordinates held at their
/// values in `q`: the fallback of the minimal-coordinate path when Newton on Q(q) fails there
/// (its closure amplifies every step on long closed chains; this iteration has no position
/// analysis). Dimensionless like the engine, so whether it rescues a guess does not depend on
/// the units.
///
/// # Errors
/// [`ErrorKind::NoConvergence`] when it does not converge by the deadline.
pub(crate) fn maximal_newton(
    k: &Kinematics,
    terms: &[virtual_work::Term],
    q: &[f64],
    p0: &[f64],
    deadline: Instant,
) -> Result<Found, Error> {
    let force = force_scale(k, terms, p0);
    let sys = Saddle::new(k, terms, q, force);
    newton(sys, p0, k.model, deadline).map(|(found, _)| found)
}

/// The degrees of freedom (joints as independent rows) against the unknowns and coordinates.
fn count(model: &Model, k: &Kinematics) -> Result<(), Error> {
    let (np, nc) = (model.dim, k.constraints.len());
    let plural = crate::error::plural;
    if nc > np {
        return Err(Error::new(
            ErrorKind::IllPosed,
            "joints",
            format!(
                "the joints lock {nc} directions but the bodies have only {np}: the structure is statically indeterminate or the joints are redundant"
            ),
        )
        .hint("the sparse engine needs independent joints; with at most 200 bodies the dense path (\"settings\": {\"engine\": \"reduced\"}) names the redundant ones"));
    }
    let dof = np - nc;
    let nq = model.coords.len();
    if nq != dof {
        return Err(Error::new(
            ErrorKind::IllPosed,
            "coordinates",
            format!(
                "{} but {}",
                plural(dof, "degree of freedom"),
                plural(nq, "coordinate")
            ),
        )
        .hint(
            "give one coordinate per degree of freedom (an angle of a body, a position of a point)",
        ));
    }
    let nz = model.unknowns.len();
    if nz != dof {
        return Err(Error::new(
            ErrorKind::IllPosed,
            "unknowns",
            format!(
                "{} but {}",
                plural(dof, "degree of freedom"),
                plural(nz, "unknown")
            ),
        )
        .hint("virtual work gives one equation per degree of freedom: list as many unknowns (load magnitudes or coordinates)"));
    }
    Ok(())
}

/// The size of the known loads at p: the largest force, or couple over L.
fn force_scale(k: &Kinematics, terms: &[virtual_work::Term], p: &[f64]) -> f64 {
    let l = k.inst.length_scale;
    let mut f: f64 = 0.0;
    for t in terms {
        if k.model.load(t.load).unknown.is_some() {
            continue;
        }
        for a in virtual_work::applied(k, t, p, 1.0) {
            f = f.max(match a {
                crate::elements::Action::Force(_, v) => v[0].hypot(v[1]),
                crate::elements::Action::Couple(_, m) => m.abs() / l,
            });
        }
    }
    f
}

/// Damped Newton with a sparse LU from the guess p0 (multipliers by least squares there).
fn newton<'k, 'a>(
    sys: Saddle<'k, 'a>,
    p0: &[f64],
    model: &Model,
    deadline: Instant,
) -> Result<(Found, Saddle<'k, 'a>), Error> {
    let (group, ngroups) = sys.groups();
    let mut linear = SaddleSolve::new(model.dim, group, ngroups);
    let x0 = sys.start(p0, &mut linear);
    let solver = DampedNewton::with_linear(linear)
        .with_stall_accept((model.tolerance * 1e3).min(STALL_ACCEPT_CAP))
        .map_err(|e| Error::new(ErrorKind::NoConvergence, "settings", e.to_string()))?;
    let left = deadline.saturating_duration_since(Instant::now());
    let tol = model.tolerance;
    let mut res = Executor::new(sys, solver)
        .configure(|s| {
            s.param(x0.clone())
                .max_iters(model.max_iterations)
                .target_cost(tol)
        })
        .timeout(left.max(std::time::Duration::from_millis(1)))
        .run()
        .map_err(|e| {
            Error::new(
                ErrorKind::NoConvergence,
                "",
                format!("Newton's method in maximal coordinates failed: {e}"),
            )
        })?;
    let sys = res.problem.take_problem().ok_or_else(|| {
        Error::new(
            ErrorKind::NoConvergence,
            "",
            "the Executor did not hand the problem back",
        )
    })?;
    let state = &res.state;
    let x = state
        .get_best_param()
        .or_else(|| state.get_param())
        .cloned()
        .unwrap_or(x0);
    let cost = state.get_best_cost();
    let stop = state.get_termination_reason();
    let reason = stop.map_or_else(|| "stopped".to_string(), |r| r.text().to_string());
    let iterations = state.get_iter();
    // reached the target, or round-off (the line search could not lower the residual) near it
    let reached = matches!(
        stop,
        Some(TerminationReason::TargetCostReached) | Some(TerminationReason::SolverConverged)
    );
    let converged = reached && cost.is_finite() && cost <= tol * 1e3;
    if !converged {
        let mut e = Error::new(
            ErrorKind::NoConvergence,
            "unknowns",
            format!(
                "Newton's method in maximal coordinates did not converge ({reason}) after {iterations} iterations: relative residual {}",
                fmt_num(cost)
            ),
        );
        if Instant::now() >= deadline {
            e = e.hint("it ran out of time; give better guesses for the bodies' angles");
        } else {
            e = e.hint("give guesses closer to the answer (each body's \"guess\", or --guess NAME=VALUE for a coordinate)");
        }
        return Err(e);
    }
    let (p, lambda, u) = sys.split(x.as_slice());
    let history = res.solver.history().to_vec();
    let found = Found {
        p,
        lambda,
        u,
        iterations,
        cost,
        history,
        reason,
        linear: res.solver.into_linear(),
    };
    Ok((found, sys))
}
