//! One run of [`DampedNewton`] through argmin's Executor: the start, the stopping rules, the
//! deadline, and what comes back (the best iterate, the problem with what it carried, the
//! linear solve with what it kept). Both engines run their Newton iterations through it.

use super::{DampedNewton, LinearSolve, ScaledResidual};
use crate::error::{Error, ErrorKind};
use argmin::core::{CostFunction, Executor, Jacobian, Operator, State, TerminationReason};
use nalgebra::DVector;
use std::time::Instant;

/// What a run ends with.
pub(crate) struct Outcome<O, L> {
    /// The problem, handed back by the Executor (with what it carried).
    pub(crate) problem: O,
    /// The best iterate.
    pub(crate) x: DVector<f64>,
    /// Its cost.
    pub(crate) cost: f64,
    pub(crate) iters: u64,
    pub(crate) reason: Option<TerminationReason>,
    /// The relative residual after every iteration.
    pub(crate) history: Vec<f64>,
    /// The estimated error of the last iterate at the target (where the linear solve kept
    /// the factorization to make it).
    pub(crate) error_estimate: Option<f64>,
    /// The error estimate for which one more iteration was taken at the target, if any.
    pub(crate) extra_step_for: Option<f64>,
    /// The linear solve, with what it kept (a factorization's analysis).
    pub(crate) linear: L,
}

impl<O, L> Outcome<O, L> {
    /// Whether it stopped at its target or at round-off (the line search could not lower the
    /// residual) near it.
    pub(crate) fn reached(&self) -> bool {
        matches!(
            self.reason,
            Some(TerminationReason::TargetCostReached) | Some(TerminationReason::SolverConverged)
        )
    }
}

/// Runs [`DampedNewton`] with `linear` on `problem` from `x0`, stopping at the cost `tol`, after
/// `max_iters`, when the residual has not halved in `stall_window` iterations (0: never), or
/// at the deadline; an iterate the line search cannot improve is accepted below
/// `stall_accept`. With `accurate` (a run to the answer, not to a continuation stage), an
/// iterate at the target whose error estimate is above it gets one more step.
///
/// # Errors
/// The problem's own errors ([`Error`]s passed through argmin), else
/// [`ErrorKind::NoConvergence`] with argmin's message.
pub(crate) fn run<O, L>(
    problem: O,
    x0: DVector<f64>,
    linear: L,
    (tol, max_iters, stall_window): (f64, u64, usize),
    (stall_accept, accurate): (f64, bool),
    deadline: Instant,
) -> Result<Outcome<O, L>, Error>
where
    L: LinearSolve,
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = L::Matrix>
        + CostFunction<Param = DVector<f64>, Output = f64>
        + ScaledResidual,
{
    let solver = DampedNewton::with_linear(linear)
        .with_stall_accept(stall_accept)
        .map_err(|e| Error::new(ErrorKind::NoConvergence, "settings", e.to_string()))?
        .with_stall_window(stall_window)
        .with_accuracy_step(accurate);
    let left = deadline.saturating_duration_since(Instant::now());
    let mut res = Executor::new(problem, solver)
        .configure(|s| s.param(x0.clone()).max_iters(max_iters).target_cost(tol))
        .timeout(left.max(std::time::Duration::from_millis(1)))
        .run()
        .map_err(|e| match e.downcast_ref::<Error>() {
            Some(inner) => inner.clone(),
            None => Error::new(
                ErrorKind::NoConvergence,
                "",
                format!("Newton's method failed: {e}"),
            ),
        })?;
    let state = &res.state;
    let x = state
        .get_best_param()
        .or_else(|| state.get_param())
        .cloned()
        .unwrap_or(x0);
    let cost = state.get_best_cost();
    let iters = state.get_iter();
    let reason = state.get_termination_reason().cloned();
    let problem = res.problem.take_problem().ok_or_else(|| {
        Error::new(
            ErrorKind::NoConvergence,
            "",
            "the Executor did not hand the problem back",
        )
    })?;
    Ok(Outcome {
        problem,
        x,
        cost,
        iters,
        reason,
        history: res.solver.history().to_vec(),
        error_estimate: res.solver.error_estimate(),
        extra_step_for: res.solver.extra_step_for(),
        linear: res.solver.into_linear(),
    })
}
