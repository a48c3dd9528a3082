//! Continuation by a Newton homotopy: Q(z) − (1 − λ) Q(z0) = 0. At λ = 0 the guess z0 is the
//! solution; stages raise λ to 1, each starting where the last ended. One stage is this
//! problem at one λ; the offset is constant, so the Jacobian is the reduced problem's.

use super::{to_argmin, Reduced};
use crate::solver::ScaledResidual;
use argmin::core::{CostFunction, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};

/// One stage of the homotopy.
pub(crate) struct Homotopy<'e, 'a> {
    inner: Reduced<'e, 'a>,
    lambda: f64,
    /// Q at the guess z0 (unweighted).
    start: Vec<f64>,
}

impl<'e, 'a> Homotopy<'e, 'a> {
    /// The stage at `lambda` ∈ (0, 1] of the homotopy from the generalized forces `start` at
    /// the guess.
    pub(crate) fn new(inner: Reduced<'e, 'a>, lambda: f64, start: Vec<f64>) -> Self {
        Homotopy {
            inner,
            lambda,
            start,
        }
    }

    /// The reduced problem back (with its warm start), for the next stage.
    pub(crate) fn into_inner(self) -> Reduced<'e, 'a> {
        self.inner
    }

    /// Q(z) − (1 − λ) Q(z0), unweighted, and the evaluation at z.
    fn offset(&self, z: &[f64]) -> Result<(Vec<f64>, super::Evaluation), argmin::core::Error> {
        let ev = self.inner.evaluate(z).map_err(to_argmin)?;
        let forces = ev
            .forces
            .iter()
            .zip(&self.start)
            .map(|(f, q)| f - (1.0 - self.lambda) * q)
            .collect();
        Ok((forces, ev))
    }
}

impl Operator for Homotopy<'_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, z: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        let (forces, _) = self.offset(z.as_slice())?;
        Ok(self.inner.weighted(&forces))
    }
}

impl Jacobian for Homotopy<'_, '_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, z: &Self::Param) -> Result<Self::Jacobian, argmin::core::Error> {
        self.inner.jacobian(z)
    }
}

impl CostFunction for Homotopy<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        let (forces, ev) = self.offset(z.as_slice())?;
        Ok(self.inner.equilibrium().relative_of(&forces, &ev))
    }
}

impl ScaledResidual for Homotopy<'_, '_> {
    fn step_limits(&self) -> DVector<f64> {
        self.inner.step_limits()
    }

    fn accept(&mut self, z: &DVector<f64>) -> Result<(), argmin::core::Error> {
        self.inner.accept(z)
    }
}
