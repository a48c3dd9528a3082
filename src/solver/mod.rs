//! Solvers of our own, written as argmin [`Solver`](argmin::core::Solver)s so that argmin's
//! Executor, observers and termination drive them: [`DampedNewton`] for a square system
//! r(x) = 0 with an exact Jacobian.

mod damped_newton;

pub(crate) use damped_newton::DampedNewton;
use nalgebra::DVector;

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
}
