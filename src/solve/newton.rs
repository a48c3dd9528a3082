//! Unknown configurations: Newton's method on Q(z) = 0 through argmin's Executor, with two
//! fallbacks when it fails from the guess — Newton in maximal coordinates (positions,
//! multipliers and magnitudes at once), then continuation by a Newton homotopy.

use crate::equilibrium::{Equilibrium, Evaluation, Homotopy, Reduced};
use crate::error::{Error, ErrorKind};
use crate::fmt::fmt_num;
use crate::model::Model;
use crate::solution::{Method, SolverReport};
use crate::solver::{DenseLu, Outcome, ScaledResidual};
use crate::tolerances::STALL_ACCEPT_CAP;
use crate::tolerances::{CONTINUATION_STAGE_TOL, NEWTON_DIRECT_ITERATIONS, NEWTON_STALL_WINDOW};
use argmin::core::{CostFunction, Jacobian, Operator, TerminationReason};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

/// Longest a Newton solve (with its fallbacks) may run.
pub(crate) const TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(20);

/// One run of Newton's method, handed back in minimal coordinates.
struct Run {
    z: DVector<f64>,
    iters: u64,
    reason: Option<TerminationReason>,
    history: Vec<f64>,
    converged: bool,
    /// p at the end: where the next run, or the final evaluation, starts its position analysis.
    warm: Vec<f64>,
    /// The evaluation at z from `warm`, where the run made it (to test its residual): the
    /// final evaluation is the same one, not made again.
    ev: Option<Evaluation>,
}

/// Runs [`DampedNewton`] with a dense LU on `problem` from `x0`, stopping at the relative
/// residual `tol`, after `max_iters`, when the residual has not halved in `stall_window`
/// iterations (0: never), or at the deadline.
fn run_damped<O>(
    problem: O,
    x0: DVector<f64>,
    budget: (f64, u64, usize),
    model: &Model,
    deadline: Instant,
) -> Result<Outcome<O, DenseLu>, Error>
where
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>
        + CostFunction<Param = DVector<f64>, Output = f64>
        + ScaledResidual,
{
    let stall_accept = (model.tolerance * 1e3).min(STALL_ACCEPT_CAP);
    // a dense LU keeps no factorization to estimate the error by: no extra step either way
    crate::solver::run(problem, x0, DenseLu, budget, (stall_accept, true), deadline)
}

/// Whether a run stopped because it reached its target (or round-off) with the residual `rel`.
fn reached(reason: &Option<TerminationReason>, rel: f64, tol: f64, model: &Model) -> bool {
    matches!(
        reason,
        Some(TerminationReason::TargetCostReached) | Some(TerminationReason::SolverConverged)
    ) && rel <= (tol * 1e3).max(model.tolerance * 1e3)
}

/// Newton's method on Q(z) = 0 in minimal coordinates, from `z0` with the position analysis
/// starting at `warm`.
fn newton_run(
    eq: &Equilibrium,
    z0: DVector<f64>,
    warm: Vec<f64>,
    (tol, max_iters, stall_window): (f64, u64, usize),
    deadline: Instant,
) -> Result<Run, Error> {
    let model = eq.k.model;
    let out = run_damped(
        Reduced::new(eq, warm),
        z0,
        (tol, max_iters, stall_window),
        model,
        deadline,
    )?;
    let ev = out.problem.take_evaluation(&out.x)?;
    let rel = eq.relative(&ev);
    Ok(Run {
        converged: reached(&out.reason, rel, tol, model),
        warm: out.problem.warm().to_vec(),
        z: out.x,
        iters: out.iters,
        reason: out.reason,
        history: out.history,
        ev: Some(ev),
    })
}

/// One stage of the continuation: Newton on Q(z) − (1 − λ) Q(z0) = 0.
fn homotopy_stage(
    eq: &Equilibrium,
    stage: (f64, &[f64]),
    z: DVector<f64>,
    warm: Vec<f64>,
    tol: f64,
    deadline: Instant,
) -> Result<Run, Error> {
    let model = eq.k.model;
    let (lambda, start) = stage;
    let problem = Homotopy::new(Reduced::new(eq, warm), lambda, start.to_vec());
    // a stage starts near its equilibrium: Newton reaches it in a few iterations or the step
    // in λ was too long (it is halved), as for the direct run
    let budget = crate::engine::budget(model, tol);
    let out = run_damped(problem, z, budget, model, deadline)?;
    let rel = out
        .problem
        .cost(&out.x)
        .map_err(|e| Error::new(ErrorKind::NoConvergence, "", e.to_string()))?;
    let inner = out.problem.into_inner();
    Ok(Run {
        converged: reached(&out.reason, rel, tol, model),
        warm: inner.warm().to_vec(),
        z: out.x,
        iters: out.iters,
        reason: out.reason,
        history: out.history,
        ev: None,
    })
}

/// Newton's method in maximal coordinates (p, λ, u) by the sparse engine, handed back to
/// minimal coordinates: the fallback when Newton on Q(q) fails. `warm` is where the
/// minimal-coordinate run ended; with `continued`, the engine's continuation and relaxation
/// follow where its Newton stalls (the last resort, after the homotopy in Q).
fn maximal_run(
    eq: &Equilibrium,
    z0: &DVector<f64>,
    warm: &[f64],
    (deadline, continued): (Instant, bool),
) -> Result<Run, Error> {
    let model = eq.k.model;
    // the start: the configuration at z0 (the engine needs no derivatives there)
    let (q0, _) = eq.split(z0.as_slice());
    let p0 = eq.assembled_at(&q0, warm)?;
    let found = crate::engine::maximal_newton(&eq.k, &eq.terms, &q0, &p0, (deadline, continued))?;
    // back to minimal coordinates: read the unknown coordinates off p, then re-evaluate Q
    let mut z = z0.clone();
    for &(zi, c) in &eq.z_coords {
        z[zi] = eq.k.row_value(&eq.k.coords[c], &found.p);
    }
    for &(zi, m) in &eq.z_mags {
        z[zi] = found.u[m];
    }
    let ev = eq.evaluate(z.as_slice(), &found.p)?;
    if eq.relative(&ev) <= (model.tolerance * 1e3).max(model.tolerance) {
        return Ok(Run {
            z,
            iters: found.iterations,
            reason: Some(TerminationReason::TargetCostReached),
            history: found.history,
            converged: true,
            warm: found.p,
            ev: Some(ev),
        });
    }
    // the joints hold there to round-off in maximal coordinates, which a long closed chain's
    // position analysis amplifies in Q: finish with Newton on Q(q) from that point
    let mut polish = newton_run(
        eq,
        z,
        found.p,
        (
            model.tolerance,
            NEWTON_DIRECT_ITERATIONS,
            NEWTON_STALL_WINDOW,
        ),
        deadline,
    )?;
    polish.iters += found.iterations;
    let mut history = found.history;
    history.append(&mut polish.history);
    polish.history = history;
    Ok(polish)
}

/// How the equilibrium was reached, for the stopping reason.
enum Path {
    Direct,
    Maximal,
    /// Continuation, in this many stages.
    Continuation(usize),
    /// The engine's continuation or relaxation, after the homotopy in Q failed.
    Relaxed,
}

/// Continuation: a Newton homotopy from the guess, Q(z) − (1 − λ) Q(z0) = 0 for λ from 0 to 1,
/// each stage starting from the last, halving the increment when a stage fails. The run that
/// reached λ = 1 and the number of stages, or `None`.
fn continuation(
    eq: &Equilibrium,
    z0: &DVector<f64>,
    deadline: Instant,
) -> Result<Option<(Run, usize)>, Error> {
    let model = eq.k.model;
    let start = eq.evaluate(z0.as_slice(), &eq.assembly.p)?.forces;
    let (mut lam, mut step, mut z) = (0.0f64, 0.25f64, z0.clone());
    let mut warm = eq.assembly.p.clone();
    let (mut total, mut stages) = (0u64, 0usize);
    let mut last: Option<Run> = None;
    while lam < 1.0 && step >= 1.0 / 1024.0 && Instant::now() < deadline {
        let target = (lam + step).min(1.0);
        // intermediate stages need only be near their equilibrium
        let tol = if target >= 1.0 {
            model.tolerance
        } else {
            CONTINUATION_STAGE_TOL
        };
        match homotopy_stage(eq, (target, &start), z.clone(), warm.clone(), tol, deadline) {
            Ok(r) if r.converged => {
                total += r.iters;
                stages += 1;
                lam = target;
                z.clone_from(&r.z);
                warm.clone_from(&r.warm);
                step *= 1.5;
                last = Some(r);
            }
            _ => step *= 0.5,
        }
    }
    Ok(match last {
        Some(mut r) if lam >= 1.0 => {
            r.iters = total;
            Some((r, stages))
        }
        _ => None,
    })
}

/// Solves for unknown coordinates (and magnitudes): Newton from the guess, then the fallbacks.
///
/// # Errors
/// [`ErrorKind::NoConvergence`] when neither Newton nor its fallbacks reach the tolerance,
/// with the last iterate; errors of the evaluations on the way.
pub(super) fn solve_newton(
    eq: &Equilibrium,
    search: &super::Search,
) -> Result<(Evaluation, SolverReport), Error> {
    let model = eq.k.model;
    let deadline = search.deadline;
    let z0 = DVector::from_vec(eq.z0());
    // Newton with an exact Jacobian converges in a few iterations or not at all: give the
    // direct run a few, and stop it when its residual has not halved in a few more, before the
    // fallbacks get their turn
    let direct = newton_run(
        eq,
        z0.clone(),
        eq.assembly.p.clone(),
        crate::engine::budget(model, model.tolerance),
        deadline,
    );
    let (mut run, path) = match direct {
        Ok(r) if r.converged => (r, Path::Direct),
        first if !search.fallbacks => return Err(not_converged(eq, first?, deadline)),
        first => {
            let warm = match &first {
                Ok(r) => r.warm.clone(),
                Err(_) => eq.assembly.p.clone(),
            };
            match maximal_run(eq, &z0, &warm, (deadline, false)) {
                Ok(r) if r.converged => (r, Path::Maximal),
                _ => match continuation(eq, &z0, deadline)? {
                    Some((r, stages)) => (r, Path::Continuation(stages)),
                    // the engine's continuation and relaxation, from the guess
                    None => match maximal_run(eq, &z0, &eq.assembly.p, (deadline, true)) {
                        Ok(r) if r.converged => (r, Path::Relaxed),
                        _ => return Err(not_converged(eq, first?, deadline)),
                    },
                },
            }
        }
    };
    let ev = match run.ev.take() {
        Some(ev) => ev,
        None => eq.evaluate(run.z.as_slice(), &run.warm)?,
    };
    let condition_number = condition_number(eq, &ev)?;
    let mut stop = match run.reason {
        Some(TerminationReason::SolverConverged) => {
            "converged to round-off (the line search could not lower the residual further)"
                .to_string()
        }
        _ => format!(
            "relative residual below the tolerance {:.1e}",
            model.tolerance
        ),
    };
    match path {
        Path::Direct => {}
        Path::Maximal => stop = format!(
            "{stop}, by Newton's method in maximal coordinates (positions, reactions and magnitudes at once) after Newton on Q(q) from the guess failed"
        ),
        Path::Relaxed => stop = format!(
            "{stop}, by the sparse engine's continuation and relaxation in maximal coordinates (the bodies moved by their unbalanced forces against a drag that fades) after Newton on Q(q) and the homotopy from the guess failed"
        ),
        Path::Continuation(stages) => stop = format!(
            "{stop}, by continuation: Newton from the guess failed, so the residual at the guess was scaled away in {stages} stages (a Newton homotopy)"
        ),
    }
    let report = SolverReport {
        method: Method::Newton,
        iterations: run.iters,
        residual: eq.residual_norm(&ev),
        relative_residual: eq.relative(&ev),
        tolerance: model.tolerance,
        stopping_reason: stop,
        history: run.history,
        condition_number,
        // the minimal-coordinate path reports the condition number of ∂Q/∂z instead
        error_estimate: None,
    };
    Ok((ev, report))
}

/// The condition number of ∂Q/∂z with its columns equilibrated first (unknowns in different
/// units), so that it does not depend on the units of the file.
fn condition_number(eq: &Equilibrium, ev: &Evaluation) -> Result<f64, Error> {
    let mut jac = eq.answer_z_jacobian(ev)?;
    for mut col in jac.column_iter_mut() {
        let m = col.amax();
        if m > 0.0 {
            col /= m;
        }
    }
    let sv = crate::scalar::svd(jac, false, false)
        .map(|svd| svd.singular_values)
        .unwrap_or_else(|| DVector::from_element(1, 0.0)); // not finite: infinitely ill-conditioned
    let smax = sv.iter().fold(0.0f64, |a, &b| a.max(b));
    let smin = sv.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    Ok(if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    })
}

/// The error when neither Newton nor its fallbacks converged: the direct run's last iterate.
fn not_converged(eq: &Equilibrium, r: Run, deadline: Instant) -> Error {
    let model = eq.k.model;
    let rel = match r
        .ev
        .map_or_else(|| eq.evaluate(r.z.as_slice(), &r.warm), Ok)
    {
        Ok(ev) => eq.relative(&ev),
        Err(e) => return e,
    };
    let last_iterate = model
        .unknowns
        .iter()
        .zip(r.z.iter())
        .map(|((n, _), v)| format!("{n} = {}", fmt_num(*v)))
        .collect::<Vec<_>>()
        .join(", ");
    let why = if Instant::now() >= deadline {
        format!("the time limit of {} s was reached", TIME_LIMIT.as_secs())
    } else {
        r.reason
            .map(|r| r.text().to_string())
            .unwrap_or_else(|| "stopped".to_string())
    };
    Error::new(
        ErrorKind::NoConvergence,
        "unknowns",
        format!(
            "Newton's method did not converge: {why} after {} iterations; relative residual {rel:.3e} (tolerance {:.1e}); last iterate {last_iterate}; continuation from the guess did not reach it either",
            r.iters,
            model.tolerance
        ),
    )
    .hint("start nearer the equilibrium: change the coordinates' \"guess\"")
    .hint("or raise settings.max_iterations")
}
