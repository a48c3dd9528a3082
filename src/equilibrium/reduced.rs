//! Newton on the generalized forces, Q(z) = 0, as argmin sees it: the residual is Q weighted
//! to moments, the cost its size relative to the scale of its terms, the Jacobian exact.

use super::{to_argmin, Equilibrium, Evaluation};
use crate::error::Error;
use crate::solver::ScaledResidual;
use argmin::core::{CostFunction, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;

/// The reduced (minimal-coordinate) problem.
pub(crate) struct Reduced<'e, 'a> {
    eq: &'e Equilibrium<'a>,
    /// Where position analysis starts: p at the last iterate the solver accepted, never at a
    /// rejected trial point, so that a trial on another assembly branch cannot drag the
    /// iteration onto it. Changed only by [`ScaledResidual::accept`].
    warm: Vec<f64>,
    /// The evaluation at the last accepted iterate (its Jacobian is taken there next).
    last: Option<(DVector<f64>, Evaluation)>,
    /// The evaluation of the last residual, from the same warm start: the cost at that point
    /// and its acceptance read it instead of evaluating again.
    recent: RefCell<Option<(DVector<f64>, Evaluation)>>,
}

impl<'e, 'a> Reduced<'e, 'a> {
    /// The problem, its position analysis starting from `warm`.
    pub(crate) fn new(eq: &'e Equilibrium<'a>, warm: Vec<f64>) -> Self {
        Reduced {
            eq,
            warm,
            last: None,
            recent: RefCell::new(None),
        }
    }

    /// The equilibrium problem.
    pub(crate) fn equilibrium(&self) -> &'e Equilibrium<'a> {
        self.eq
    }

    /// Evaluates at z from the warm start.
    ///
    /// # Errors
    /// As [`Equilibrium::evaluate`].
    pub(crate) fn evaluate(&self, z: &[f64]) -> Result<Evaluation, Error> {
        self.eq.evaluate(z, &self.warm)
    }

    /// The evaluation at z from the warm start: the last residual's when it was at z (the
    /// same z from the same warm start), else made now.
    ///
    /// # Errors
    /// As [`Equilibrium::evaluate`].
    pub(crate) fn take_evaluation(&self, z: &DVector<f64>) -> Result<Evaluation, Error> {
        match self.recent.take() {
            Some((at, ev)) if at == *z => Ok(ev),
            _ => self.evaluate(z.as_slice()),
        }
    }

    /// The warm start: p at the last accepted iterate.
    pub(crate) fn warm(&self) -> &[f64] {
        &self.warm
    }

    /// The weighted residual w_j Q_j.
    pub(crate) fn weighted(&self, forces: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            forces.len(),
            forces
                .iter()
                .enumerate()
                .map(|(j, q)| q * self.eq.weight(j)),
        )
    }

    /// The Jacobian of the weighted residual at z.
    pub(crate) fn jacobian_at(&self, z: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        match &self.last {
            Some((at, ev)) if at == z => self.eq.z_jacobian(ev),
            _ => self.eq.z_jacobian(&self.evaluate(z.as_slice())?),
        }
    }
}

impl Operator for Reduced<'_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, z: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        let ev = self.evaluate(z.as_slice()).map_err(to_argmin)?;
        let r = self.weighted(&ev.forces);
        *self.recent.borrow_mut() = Some((z.clone(), ev));
        Ok(r)
    }
}

impl Jacobian for Reduced<'_, '_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, z: &Self::Param) -> Result<Self::Jacobian, argmin::core::Error> {
        self.jacobian_at(z).map_err(to_argmin)
    }
}

impl CostFunction for Reduced<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        let ev = self.evaluate(z.as_slice()).map_err(to_argmin)?;
        Ok(self.eq.relative(&ev))
    }
}

impl ScaledResidual for Reduced<'_, '_> {
    fn step_limits(&self) -> DVector<f64> {
        self.eq.step_limits()
    }

    fn cost_from_residual(&self, z: &DVector<f64>, _r: &DVector<f64>) -> Option<f64> {
        match &*self.recent.borrow() {
            Some((at, ev)) if at == z => Some(self.eq.relative(ev)),
            _ => None,
        }
    }

    fn accept(&mut self, z: &DVector<f64>) -> Result<(), argmin::core::Error> {
        // the warm start changes here: what was evaluated from the old one is spent
        let ev = match self.recent.take() {
            Some((at, ev)) if at == *z => ev,
            _ => self.evaluate(z.as_slice()).map_err(to_argmin)?,
        };
        self.warm.clone_from(&ev.p);
        self.last = Some((z.clone(), ev));
        Ok(())
    }
}
