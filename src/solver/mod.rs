//! Solvers of our own, written as argmin [`Solver`](argmin::core::Solver)s so that argmin's
//! Executor, observers and termination drive them: [`DampedNewton`] for a square system
//! r(x) = 0 with an exact Jacobian, generic over the [`LinearSolve`] of its steps.

mod damped_newton;
mod run;

pub(crate) use damped_newton::{step_fraction, DampedNewton};
use nalgebra::{DMatrix, DVector};
pub(crate) use run::{run, Outcome};

/// How a Newton step's linear system J δ = b is solved: dense or sparse, keeping what it may
/// reuse between steps (a symbolic factorization).
pub(crate) trait LinearSolve {
    /// The Jacobian's type.
    type Matrix: 'static;
    /// δ with J δ = b, or `None` when J is singular (to the solve's own pivot test).
    fn solve(&mut self, jac: &Self::Matrix, b: &DVector<f64>) -> Option<DVector<f64>>;

    /// δ with J δ = b by the factorization that the last [`LinearSolve::solve`] made, where
    /// that solve was of `jac` and its factorization is still held (nothing factorized since):
    /// a back-substitution, no new factorization. `None` where the solve keeps none.
    fn resolve(&mut self, _jac: &Self::Matrix, _b: &DVector<f64>) -> Option<DVector<f64>> {
        None
    }
}

/// nalgebra's dense LU with partial pivoting, for small systems.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct DenseLu;

impl LinearSolve for DenseLu {
    type Matrix = DMatrix<f64>;
    fn solve(&mut self, jac: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
        jac.clone().lu().solve(b)
    }
}

/// A residual that limits its Newton steps (its cost, from argmin's `CostFunction`, is the
/// residual relative to the scale of the terms that make it up).
pub(crate) trait ScaledResidual {
    /// The largest change allowed in one step, component by component.
    fn step_limits(&self) -> DVector<f64>;

    /// The solver takes `x` as its iterate (before the Jacobian there): the problem may keep
    /// what trial points near `x` should start from. The only way a problem's state changes.
    ///
    /// # Errors
    /// When the problem cannot be evaluated at `x`.
    fn accept(&mut self, _x: &DVector<f64>) -> Result<(), argmin::core::Error> {
        Ok(())
    }

    /// The cost at `x` from its residual `r` (just evaluated there), when the cost is a
    /// function of the residual: spares the solver a second evaluation. `None`: evaluate the
    /// cost itself.
    fn cost_from_residual(&self, _x: &DVector<f64>, _r: &DVector<f64>) -> Option<f64> {
        None
    }

    /// The solver is done with the Jacobian `jac` of a step: the problem may keep its storage
    /// for the next one (a large sparse Jacobian is tens of megabytes, fresh pages each time
    /// otherwise).
    fn recycle(&self, _jac: &mut dyn std::any::Any) {}

    /// What a singular Jacobian means for this problem, for the stopping reason.
    fn singular(&self) -> &'static str {
        "the Jacobian of the generalized forces is singular here (a neutral equilibrium or a singular position)"
    }
}
