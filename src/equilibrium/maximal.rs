//! Equilibrium in maximal coordinates (../shared/DESIGN.md §5): the same virtual-work
//! principle written as
//!
//! ```text
//!   g(p, u) + Φ_p(p)ᵀ λ = 0      (every body's generalized applied force balanced)
//!   Φ(p) = 0                     (the joints hold)
//!   s_known(p) − q_known = 0     (the given coordinates)
//! ```
//!
//! for p, the multipliers λ (the reactions) and the unknown magnitudes u at once. Its Newton
//! step needs no position analysis, which makes it robust where the minimal-coordinate
//! iteration struggles: long closed chains whose closure amplifies every step. It is the
//! fallback of [`crate::solve`] when Newton on Q(q) fails, before continuation; the result is
//! handed back to the minimal-coordinate path, which recomputes Q there and must find it zero.
//! The same damped Newton solver ([`crate::newton::DampedNewton`]) runs it through argmin.

use super::Equilibrium;
use crate::kinematics::Row;
use crate::scalar::Scalar;
use crate::solver::ScaledResidual;
use crate::tolerances::LEAST_SQUARES_CUTOFF;
use crate::virtual_work;
use argmin::core::{CostFunction, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// The saddle-point system of one equilibrium problem.
pub(crate) struct MaximalSystem<'e, 'a> {
    eq: &'e Equilibrium<'a>,
    /// Known coordinates (indices into the model's coordinates) and their values.
    known: Vec<(usize, f64)>,
    /// Row weights that make the residual dimensionless.
    weights: Vec<f64>,
    dim: usize,
    m: usize,
    nu: usize,
}

impl<'e, 'a> MaximalSystem<'e, 'a> {
    /// Sets up the system; `force_scale` is a typical load (forces), `q` the coordinate values.
    pub(crate) fn new(
        eq: &'e Equilibrium<'a>,
        q: &[f64],
        known: &[usize],
        force_scale: f64,
    ) -> Self {
        let k = &eq.k;
        let dim = k.dim();
        let l = k.inst.length_scale;
        let f = force_scale.max(f64::MIN_POSITIVE);
        let mut weights = Vec::new();
        for body in &k.model.bodies {
            weights.push(1.0 / f);
            weights.push(1.0 / f);
            if body.dim() == 3 {
                weights.push(1.0 / (f * l));
            }
        }
        for &r in &eq.used {
            weights.push(k.weight(&k.constraints[r].row));
        }
        for &c in known {
            weights.push(k.weight(&k.coords[c]));
        }
        MaximalSystem {
            eq,
            known: known.iter().map(|&c| (c, q[c])).collect(),
            weights,
            dim,
            m: eq.used.len(),
            nu: eq.nu(),
        }
    }

    /// Size of x = (p, λ, u).
    pub(crate) fn len(&self) -> usize {
        self.dim + self.m + self.nu
    }

    /// The weighted residual at x, in any scalar type.
    fn residual<S: Scalar>(&self, x: &[S]) -> Vec<S> {
        let k = &self.eq.k;
        let (p, rest) = x.split_at(self.dim);
        let (lambda, u) = rest.split_at(self.m);
        let mut out = vec![S::from(0.0); self.dim];
        for t in &self.eq.terms {
            for (o, g) in out.iter_mut().zip(virtual_work::term_force(k, t, p, u)) {
                *o += g;
            }
        }
        let rows: Vec<&Row> = self
            .eq
            .used
            .iter()
            .map(|&r| &k.constraints[r].row)
            .collect();
        for (row, lam) in rows.iter().zip(lambda) {
            for (o, g) in out.iter_mut().zip(k.row_grad(row, p)) {
                *o += g * *lam;
            }
        }
        for row in &rows {
            out.push(k.row_value(row, p));
        }
        for &(c, v) in &self.known {
            out.push(k.row_value(&k.coords[c], p) - v);
        }
        out.iter()
            .zip(&self.weights)
            .map(|(r, w)| *r * *w)
            .collect()
    }

    /// A starting point: p, then λ and u by least squares on the force balance at p.
    pub(crate) fn start(&self, p: &[f64]) -> DVector<f64> {
        let k = &self.eq.k;
        let n = self.m + self.nu;
        let mut a = DMatrix::zeros(self.dim, n);
        let mut g0 = DVector::zeros(self.dim);
        let u0 = vec![0.0; self.nu];
        for t in &self.eq.terms {
            for (i, g) in virtual_work::term_force(k, t, p, &u0).iter().enumerate() {
                g0[i] += g;
            }
            if let Some(j) = k.model.load(t.load).unknown {
                let mut unit = vec![0.0; self.nu];
                unit[j] = 1.0;
                for (i, g) in virtual_work::term_force(k, t, p, &unit).iter().enumerate() {
                    a[(i, self.m + j)] += g;
                }
            }
        }
        for (c, &r) in self.eq.used.iter().enumerate() {
            for (i, g) in k.row_grad(&k.constraints[r].row, p).iter().enumerate() {
                a[(i, c)] += g;
            }
        }
        let sol = crate::scalar::svd(a, true, true)
            .and_then(|svd| svd.solve(&(-g0), LEAST_SQUARES_CUTOFF).ok())
            .unwrap_or_else(|| DVector::zeros(n));
        let mut x = DVector::zeros(self.len());
        x.rows_mut(0, self.dim).copy_from_slice(p);
        x.rows_mut(self.dim, n).copy_from(&sol);
        x
    }

    /// Splits a solution into p and u.
    pub(crate) fn split(&self, x: &DVector<f64>) -> (Vec<f64>, Vec<f64>) {
        let p = x.rows(0, self.dim).iter().copied().collect();
        let u = x.rows(self.dim + self.m, self.nu).iter().copied().collect();
        (p, u)
    }
}

impl Operator for MaximalSystem<'_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, x: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        let r = self.residual(x.as_slice());
        Ok(DVector::from_vec(r))
    }
}

impl Jacobian for MaximalSystem<'_, '_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, x: &Self::Param) -> Result<Self::Jacobian, argmin::core::Error> {
        let n = self.len();
        let mut j = DMatrix::zeros(n, n);
        for c in 0..n {
            let xd: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(i, &v)| Dual64::new(v, if i == c { 1.0 } else { 0.0 }))
                .collect();
            for (r, v) in self.residual(&xd).iter().enumerate() {
                j[(r, c)] = v.eps;
            }
        }
        Ok(j)
    }
}

impl CostFunction for MaximalSystem<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        Ok(self
            .residual(x.as_slice())
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs())))
    }
}

impl ScaledResidual for MaximalSystem<'_, '_> {
    fn step_limits(&self) -> DVector<f64> {
        let k = &self.eq.k;
        let l = k.inst.length_scale;
        let mut lim = DVector::from_element(self.len(), f64::INFINITY);
        for body in &k.model.bodies {
            let o = body.offset;
            lim[o] = 0.5 * l;
            lim[o + 1] = 0.5 * l;
            if body.dim() == 3 {
                lim[o + 2] = 0.5;
            }
        }
        lim
    }
}
