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
//! Problems with more than [`crate::tolerances::DENSE_BODIES`] bodies are solved here (up to
//! [`crate::tolerances::DENSE_FALLBACK_BODIES`] the dense path takes over what it refuses);
//! `settings.engine` chooses for any problem.

mod assemble;
mod elastic;
mod relax;
mod report;
mod saddle;

use crate::error::{Error, ErrorKind};
use crate::fmt::fmt_num;
use crate::kinematics::Kinematics;
use crate::model::{Instance, Model};
use crate::solution::Solution;
use crate::solver::ScaledResidual;
use crate::sparse::SaddleSolve;
use crate::tolerances::STALL_ACCEPT_CAP;
use crate::tolerances::{
    CONTINUATION_STAGE_TOL, NEWTON_DIRECT_ITERATIONS, NEWTON_STALL_WINDOW, NEWTON_STEP_RESIDUAL,
};
use crate::virtual_work;
use argmin::core::{CostFunction, Jacobian, Operator};
use nalgebra::DVector;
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
    /// The estimated error of the answer ([`crate::solution::SolverReport::error_estimate`]).
    pub(crate) error_estimate: Option<f64>,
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
    if model.is_elastic() {
        return solve_elastic(&k, &terms, &p0, force, deadline);
    }
    let sys = Saddle::new(&k, &terms, &inst.coords, force);
    let (found, sys) = std::thread::scope(|s| {
        if let Some(ev) = ahead(model, &k, &p0) {
            let (k, terms) = (&k, terms.as_slice());
            // where the system refuses a thread, the cross-check analyzes as it always did
            let _ = std::thread::Builder::new().spawn_scoped(s, move || {
                crate::newton_euler::analyze_ahead(model, (k, terms), &ev)
            });
        }
        newton(sys, &p0, model, deadline, (true, Some(&model.kept.newton)))
    })?;
    report::solution(model, &k, &terms, &sys, found)
}

/// Where the free-body equations' analysis is worth making on a second core while Newton runs
/// (a first solve of a large mechanism, with a core to spare): the configuration at the guess
/// to make it at.
fn ahead(model: &Model, k: &Kinematics, p0: &[f64]) -> Option<crate::equilibrium::Evaluation> {
    // more equations than reaction components and magnitudes: least squares, analyzed like the
    // Newton matrix (a square system, a structure's, has an LU of its own, not analyzed ahead)
    let tall = model.dim > k.constraints.len() + model.magnitude_loads.len();
    // the core count last: std reads it from the system (cgroups, affinity) at every call
    let wanted = model.bodies.len() >= AHEAD_BODIES && tall && model.kept.free_body.is_empty();
    if !wanted || !std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2) {
        return None;
    }
    let g = k.layout();
    Some(crate::equilibrium::Evaluation::configuration(
        p0.to_vec(),
        k.coords.iter().map(|r| r.value(g, p0)).collect(),
        vec![0.0; model.magnitude_loads.len()],
    ))
}

/// The fewest bodies for which [`ahead`] analyzes the free-body equations on a second core: a
/// new thread, with its own allocator heap to fill, costs about as much as the analysis of a
/// few hundred bodies' equations (measured: no gain at 300 links of a chain, 5–10 % of a first
/// solve at 10³, 13 % at 10⁴).
const AHEAD_BODIES: usize = 1000;

/// A structure with elastic members: from its undeformed shape, the small-displacement answer
/// (one step) and the exact one (Newton to convergence), reported side by side.
fn solve_elastic(
    k: &Kinematics,
    terms: &[virtual_work::Term],
    p0: &[f64],
    force: f64,
    deadline: Instant,
) -> Result<Solution, Error> {
    let model = k.model;
    let pu = elastic::undeformed(k, terms, p0, force, deadline)?;
    let sys = Saddle::new(k, terms, &[], force);
    let (group, ngroups) = sys.groups();
    let fresh = SaddleSolve::new(model.dim, group, ngroups);
    let small = model.kept.small_displacement.lend(fresh, |linear| {
        elastic::small_displacement(&sys, &pu, linear)
    });
    let Some(small) = small else {
        return Err(elastic::collapse(model, &k.inst.params));
    };
    let (found, sys) = newton(sys, &pu, model, deadline, (true, Some(&model.kept.newton)))?;
    let mut s = report::solution(model, k, terms, &sys, found)?;
    elastic::add_deformation(&mut s, k, terms, &pu, (&small.0, &small.1));
    Ok(s)
}

/// Newton in maximal coordinates from the poses `p0`, the known coordinates held at their
/// values in `q`: the fallback of the minimal-coordinate path when Newton on Q(q) fails there
/// (its closure amplifies every step on long closed chains; this iteration has no position
/// analysis). Dimensionless like the engine, so whether it rescues a guess does not depend on
/// the units. With `continued`, where Newton stalls, the engine's continuation and relaxation
/// follow (the minimal-coordinate path's last resort).
///
/// # Errors
/// [`ErrorKind::NoConvergence`] when it does not converge by the deadline.
pub(crate) fn maximal_newton(
    k: &Kinematics,
    terms: &[virtual_work::Term],
    q: &[f64],
    p0: &[f64],
    (deadline, continued): (Instant, bool),
) -> Result<Found, Error> {
    let force = force_scale(k, terms, p0);
    let sys = Saddle::new(k, terms, q, force);
    // the minimal-coordinate path has its own continuation to follow: the engine's own
    // (continuation in t, then relaxation) only where that has failed too
    newton(sys, p0, k.model, deadline, (continued, None)).map(|(found, _)| found)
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
    if model.is_elastic() {
        // a structure that deforms: its elastic members hold the degrees of freedom that the
        // joints leave (the model allows no coordinates and no unknowns here); a collapse
        // mode they do not hold shows as a singular system
        return Ok(());
    }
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

/// One run of the damped Newton solver: where it ended and whether that is converged.
struct Run {
    x: DVector<f64>,
    cost: f64,
    converged: bool,
    reason: String,
    iterations: u64,
    history: Vec<f64>,
    error_estimate: Option<f64>,
    linear: SaddleSolve,
}

/// Runs DampedNewton with the linear solve `linear` on `problem` from `x0` to the target `tol`,
/// for at most `max_iters` iterations, stopping when the residual has not halved in
/// `stall_window` iterations (0: never) or at the deadline. The problem comes back beside it.
fn run<O>(
    problem: O,
    x0: DVector<f64>,
    linear: SaddleSolve,
    budget: (f64, u64, usize),
    model: &Model,
    deadline: Instant,
) -> Result<(O, Run), Error>
where
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = crate::sparse::Triplets>
        + CostFunction<Param = DVector<f64>, Output = f64>
        + ScaledResidual,
{
    let tol = budget.0;
    let stall_accept = (model.tolerance * 1e3).min(STALL_ACCEPT_CAP);
    // a stage of the continuation is a point on the way, not the answer
    let accurate = tol <= model.tolerance;
    let out = crate::solver::run(
        problem,
        x0,
        linear,
        budget,
        (stall_accept, accurate),
        deadline,
    )?;
    let run = Run {
        converged: out.reached()
            && out.cost.is_finite()
            && out.cost <= tol.max(model.tolerance) * 1e3,
        reason: match (out.reason.as_ref(), out.extra_step_for) {
            (None, _) => "stopped".to_string(),
            (Some(r), None) => r.text().to_string(),
            (Some(r), Some(e)) => format!(
                "{}, and one more step taken: where the residual first met the tolerance the estimated error was {e:.1e}, above it (a small residual of an ill-conditioned system is not a small error)",
                r.text(),
            ),
        },
        iterations: out.iters,
        cost: out.cost,
        x: out.x,
        history: out.history,
        error_estimate: out.error_estimate,
        linear: out.linear,
    };
    Ok((out.problem, run))
}

/// The iteration budget of one Newton run that starts near its answer (from the guess, or a
/// continuation stage, on either path): the tolerance, a few iterations (Newton with an exact
/// Jacobian converges in a few or not at all), the stall window.
pub(crate) fn budget(model: &Model, tol: f64) -> (f64, u64, usize) {
    (
        tol,
        model.max_iterations.min(NEWTON_DIRECT_ITERATIONS),
        NEWTON_STALL_WINDOW,
    )
}

/// Damped Newton with a sparse factorization per step from the guess p0 (multipliers by least
/// squares there); when it stalls and `continue_on_stall`, continuation (a Newton homotopy from
/// the guess). With `kept`, the linear solve starts from the one kept there by the last solve
/// (its analysis of the pattern); [`Found::linear`] goes back there after its last use (the
/// stability's inertia, in [`report::solution`]; the undeformed shape's caller).
fn newton<'k, 'a>(
    sys: Saddle<'k, 'a>,
    p0: &[f64],
    model: &Model,
    deadline: Instant,
    (continue_on_stall, kept): (bool, Option<&crate::sparse::Slot<SaddleSolve>>),
) -> Result<(Found, Saddle<'k, 'a>), Error> {
    let (group, ngroups) = sys.groups();
    let fresh = SaddleSolve::new(model.dim, group, ngroups)
        .inexact(NEWTON_STEP_RESIDUAL)
        .bordered(sys.border());
    let mut linear = match kept {
        Some(slot) => slot.take_or(fresh),
        None => fresh,
    };
    let x0 = sys.start(p0, &mut linear);
    let tol = model.tolerance;
    let (sys, direct) = run(sys, x0.clone(), linear, budget(model, tol), model, deadline)?;
    // where the guess does not meet the joints (a known coordinate far from the bodies'
    // guesses), Newton from it stalls more often than not: Newton from the guess assembled
    let assembled = (!direct.converged && continue_on_stall)
        .then(|| assemble::assembled(&sys, p0))
        .flatten();
    let (sys, direct) = match assembled {
        Some(pa) => {
            let mut linear = direct.linear.clone();
            let xa = sys.start(&pa, &mut linear);
            let (sys, r) = run(sys, xa, linear, budget(model, tol), model, deadline)?;
            let r = Run {
                iterations: r.iterations + direct.iterations,
                reason: format!(
                    "{}, from the guess assembled first (the joints and the known coordinates met by minimum-norm steps) after Newton from the guess itself stalled",
                    r.reason
                ),
                ..r
            };
            (sys, if r.converged { r } else { direct })
        }
        _ => (sys, direct),
    };
    let done = if direct.converged {
        direct
    } else if !continue_on_stall {
        return Err(not_converged(&direct, deadline, false));
    } else {
        // continuation in t, then relaxation where the homotopy's path turns back in t
        let in_t = continuation(&sys, x0.clone(), direct.linear.clone(), model, deadline)?;
        let found = match in_t {
            Some(r) => Some(r),
            None => relax::relax(&sys, x0, direct.linear.clone(), model, deadline)?,
        };
        match found {
            Some(r) => r,
            None => return Err(not_converged(&direct, deadline, true)),
        }
    };
    let (p, lambda, u) = sys.split(done.x.as_slice());
    let found = Found {
        p,
        lambda,
        u,
        iterations: done.iterations,
        cost: done.cost,
        history: done.history,
        error_estimate: done.error_estimate,
        reason: done.reason,
        linear: done.linear,
    };
    Ok((found, sys))
}

/// Continuation: r(x) − (1 − t) r(x0) = 0 for t from 0 to 1, each stage from the last, halving
/// the increment when a stage fails. The run that reached t = 1, or `None`.
fn continuation(
    sys: &Saddle,
    x0: DVector<f64>,
    mut linear: SaddleSolve,
    model: &Model,
    deadline: Instant,
) -> Result<Option<Run>, Error> {
    let r0 = DVector::from_vec(sys.scaled_residual(x0.as_slice()));
    let (mut t, mut step, mut x) = (0.0f64, 0.25f64, x0);
    let (mut iterations, mut stages) = (0u64, 0usize);
    let mut history = Vec::new();
    while t < 1.0 && step >= 1.0 / 1024.0 && Instant::now() < deadline {
        let target = (t + step).min(1.0);
        let tol = if target >= 1.0 {
            model.tolerance
        } else {
            CONTINUATION_STAGE_TOL
        };
        let stage = Offset {
            sys,
            r0: &r0,
            keep: 1.0 - target,
        };
        let (_, r) = run(
            stage,
            x.clone(),
            linear,
            budget(model, tol),
            model,
            deadline,
        )?;
        iterations += r.iterations;
        if r.converged {
            stages += 1;
            t = target;
            history.extend_from_slice(&r.history);
            step *= 1.5;
            if t >= 1.0 {
                let reason = format!(
                    "{}, by continuation in {stages} stages (a Newton homotopy from the guess, after Newton from it stalled)",
                    r.reason
                );
                return Ok(Some(Run {
                    reason,
                    iterations,
                    history,
                    ..r
                }));
            }
            x = r.x;
        } else {
            step *= 0.5;
        }
        // the next stage keeps the factorization's analysis
        linear = r.linear;
    }
    Ok(None)
}

/// One continuation stage: the residual minus the part `keep` of the residual at the guess.
struct Offset<'s, 'k, 'a> {
    sys: &'s Saddle<'k, 'a>,
    r0: &'s DVector<f64>,
    keep: f64,
}

impl Operator for Offset<'_, '_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, x: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        Ok(self.sys.apply(x)? - self.r0 * self.keep)
    }
}

impl Jacobian for Offset<'_, '_, '_> {
    type Param = DVector<f64>;
    type Jacobian = crate::sparse::Triplets;
    fn jacobian(&self, x: &Self::Param) -> Result<Self::Jacobian, argmin::core::Error> {
        self.sys.jacobian(x)
    }
}

impl CostFunction for Offset<'_, '_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        let r = self.apply(x)?;
        Ok(self.sys.cost_of(x.as_slice(), r.as_slice()))
    }
}

impl ScaledResidual for Offset<'_, '_, '_> {
    fn step_limits(&self) -> DVector<f64> {
        self.sys.step_limits()
    }
    fn cost_from_residual(&self, x: &DVector<f64>, r: &DVector<f64>) -> Option<f64> {
        Some(self.sys.cost_of(x.as_slice(), r.as_slice()))
    }
    fn recycle(&self, jac: &mut dyn std::any::Any) {
        self.sys.recycle(jac);
    }
    fn singular(&self) -> &'static str {
        self.sys.singular()
    }
}

/// The error of a run that did not converge (`continued`: continuation was tried too).
fn not_converged(r: &Run, deadline: Instant, continued: bool) -> Error {
    let e = Error::new(
        ErrorKind::NoConvergence,
        "unknowns",
        format!(
            "Newton's method in maximal coordinates did not converge ({}) after {} iterations: relative residual {}{}",
            r.reason,
            r.iterations,
            fmt_num(r.cost),
            if continued {
                "; continuation from the guess and relaxation did not reach it either"
            } else {
                ""
            }
        ),
    );
    if Instant::now() >= deadline {
        e.hint("it ran out of time; give better guesses for the bodies' angles")
    } else {
        e.hint("give guesses closer to the answer (each body's \"guess\", or --guess NAME=VALUE for a coordinate)")
    }
}
