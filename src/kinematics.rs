//! Kinematics in maximal coordinates: constraint equations Φ(p) with their analytic Jacobian,
//! the generalized coordinates s(p), position analysis (assembly) by Newton's method, and the
//! virtual displacements ∂p/∂q.
//!
//! Every body has a pose (x, y, φ) (a particle only (x, y)); a point fixed at local ρ sits at
//! r = (x, y) + R(φ) ρ. Every function here is generic over [`Scalar`] so that dual numbers
//! give the derivatives of the Jacobians (the geometric stiffness) exactly.

use crate::elements::joint::{Component, Hinge, Joint, Placement};
pub(crate) use crate::elements::row::Row;
use crate::error::{Error, ErrorKind};
use crate::model::{BodyId, BodyKind, CoordKind, Instance, JointId, Model, PointId};
use crate::scalar::{DenseLu, Scalar};
use crate::tolerances::{
    ASSEMBLY_STALL_WINDOW, ASSEMBLY_TOL, LEAST_SQUARES_CUTOFF, MOTION_NEGLIGIBLE, NUDGE,
    OPEN_FRACTION, PIVOT_TOL, RANK_TOL, STEP_LIMIT_ANGLE, STEP_LIMIT_LENGTH,
};
use nalgebra::DMatrix;

/// A constraint row and where it comes from.
#[derive(Debug, Clone)]
pub(crate) struct ConstraintRow {
    pub(crate) row: Row,
    /// The joint it belongs to.
    pub(crate) joint: JointId,
    /// The reaction component it carries.
    pub(crate) component: Component,
}

/// The mechanism's equations at one instance.
pub(crate) struct Kinematics<'a> {
    pub(crate) model: &'a Model,
    pub(crate) inst: &'a Instance,
    /// Constraint rows, joint by joint.
    pub(crate) constraints: Vec<ConstraintRow>,
    /// One row per coordinate (its value is not subtracted).
    pub(crate) coords: Vec<Row>,
}

/// Pose and point helpers.
impl<'a> Kinematics<'a> {
    /// Builds the equations.
    pub(crate) fn new(model: &'a Model, inst: &'a Instance) -> Self {
        let mut constraints = Vec::new();
        for (j, joint) in inst.joints.iter().enumerate() {
            for (row, component) in joint.rows(&inst.layout) {
                constraints.push(ConstraintRow {
                    row,
                    joint: JointId::new(j),
                    component,
                });
            }
        }
        let coords = model
            .coords
            .iter()
            .enumerate()
            .map(|(i, c)| match c.kind {
                CoordKind::Angle { body, .. } => Row::Angle {
                    a: None,
                    b: body,
                    offset: inst.references[i],
                },
                CoordKind::X(pt) => Row::Position { pt, axis: 0 },
                CoordKind::Y(pt) => Row::Position { pt, axis: 1 },
                CoordKind::Relative(a, b) => Row::Angle {
                    a: Some(a),
                    b,
                    offset: 0.0,
                },
                CoordKind::Distance(a, b) => Row::Distance { a, b, len: 0.0 },
            })
            .collect();
        Kinematics {
            model,
            inst,
            constraints,
            coords,
        }
    }

    /// Where bodies and points sit in p.
    pub(crate) fn layout(&self) -> &crate::pose::Layout {
        &self.inst.layout
    }

    /// Size of p.
    pub(crate) fn dim(&self) -> usize {
        self.model.dim
    }

    /// Global position of a point.
    pub(crate) fn pos<S: Scalar>(&self, pt: PointId, p: &[S]) -> [S; 2] {
        self.inst.layout.pos(pt, p)
    }

    /// Value of a row.
    pub(crate) fn row_value<S: Scalar>(&self, row: &Row, p: &[S]) -> S {
        row.value(&self.inst.layout, p)
    }

    /// Gradient of a row (dense, length `dim`) into `out` (overwritten): no allocation.
    pub(crate) fn row_grad_into<S: Scalar>(&self, row: &Row, p: &[S], out: &mut [S]) {
        row.grad_dense_into(&self.inst.layout, p, out);
    }

    /// The rows of the square system: the constraint rows in `used`, then the coordinates.
    pub(crate) fn system_rows<'s>(
        &'s self,
        used: &'s [usize],
    ) -> impl Iterator<Item = &'s Row> + Clone + 's {
        used.iter()
            .map(|&i| &self.constraints[i].row)
            .chain(self.coords.iter())
    }

    /// The number of [`Kinematics::system_rows`].
    fn system_len(&self, used: &[usize]) -> usize {
        used.len() + self.coords.len()
    }

    /// Residual weight of a row: 1/L for lengths, 1 for angles.
    pub(crate) fn weight(&self, row: &Row) -> f64 {
        if row.is_length() {
            1.0 / self.inst.length_scale
        } else {
            1.0
        }
    }

    /// The initial guess for p: each body's `guess`, completed by walking the joints from the
    /// ground (each joint places a body it fixes relative to one already placed: a pivot its
    /// body, a pin the body on its far side, a slider or a curve puts the point on its line),
    /// with angles taken from angle coordinates.
    pub(crate) fn initial_guess(&self) -> Vec<f64> {
        let model = self.model;
        let inst = self.inst;
        let mut p = vec![0.0; self.dim()];
        let mut angle: Vec<Option<f64>> = inst.guesses.iter().map(|g| g[2]).collect();
        for (i, c) in model.coords.iter().enumerate() {
            if let CoordKind::Angle { body, .. } = c.kind {
                if angle[body.index()].is_none() {
                    angle[body.index()] = Some(inst.coords[i] + inst.references[i]);
                }
            }
        }
        // point coordinates from x / y coordinates (the first one of a point's axis, looked
        // up at once: a placement asks for them joint by joint)
        let mut given: std::collections::HashMap<(PointId, usize), f64> =
            std::collections::HashMap::new();
        for (i, c) in model.coords.iter().enumerate() {
            let key = match c.kind {
                CoordKind::X(q) => (q, 0),
                CoordKind::Y(q) => (q, 1),
                _ => continue,
            };
            given.entry(key).or_insert(inst.coords[i]);
        }
        let coord_of =
            |pt: PointId, axis: usize| -> Option<f64> { given.get(&(pt, axis)).copied() };
        let mut placed = vec![false; model.bodies.len()];
        // explicit position guesses place a body first
        for (b, g) in inst.guesses.iter().enumerate() {
            if let (Some(x), Some(y)) = (g[0], g[1]) {
                let body = &model.bodies[b];
                p[body.offset] = x;
                p[body.offset + 1] = y;
                if body.kind != BodyKind::Particle {
                    p[body.offset + 2] = angle[b].unwrap_or(0.0);
                }
                placed[b] = true;
            }
        }
        {
            let mut s = Placement {
                layout: &inst.layout,
                p: &mut p,
                placed: &mut placed,
                angles: &angle,
                coordinate: &coord_of,
            };
            place_in_passes(model, &inst.joints, &mut s);
        }
        for (b, body) in model.bodies.iter().enumerate() {
            if !placed[b] {
                let g = inst.guesses[b];
                p[body.offset] = g[0].unwrap_or(0.0);
                p[body.offset + 1] = g[1].unwrap_or(0.0);
                if body.kind != BodyKind::Particle {
                    p[body.offset + 2] = angle[b].unwrap_or(0.0);
                }
            }
        }
        p
    }

    /// Largest weighted residual of [Φ(p); s(p) − q] and the row where it is.
    pub(crate) fn residual(&self, p: &[f64], q: &[f64]) -> (f64, Option<usize>) {
        let mut worst = (0.0, None);
        for (i, c) in self.constraints.iter().enumerate() {
            let v = (self.row_value(&c.row, p) * self.weight(&c.row)).abs();
            if v > worst.0 || v.is_nan() {
                worst = (v, Some(i));
            }
        }
        for (i, r) in self.coords.iter().enumerate() {
            let v = ((self.row_value(r, p) - q[i]) * self.weight(r)).abs();
            if v > worst.0 || v.is_nan() {
                worst = (v, None);
            }
        }
        worst
    }

    /// Dense Jacobian of all constraint rows (and coordinates) made dimensionless: length rows
    /// divided by L, position columns times L (a unit step is one length scale), angle rows and
    /// columns as they are. Every entry is then O(1) whatever the units, so that ranks and
    /// condition numbers do not depend on them.
    pub(crate) fn scaled_jacobian(&self, p: &[f64], with_coords: bool) -> DMatrix<f64> {
        let rows: Vec<&Row> = self
            .constraints
            .iter()
            .map(|c| &c.row)
            .chain(self.coords.iter().filter(|_| with_coords))
            .collect();
        let n = self.dim();
        let l = self.inst.length_scale;
        let mut m = DMatrix::zeros(rows.len(), n);
        let mut g = vec![0.0; n];
        for (i, r) in rows.iter().enumerate() {
            self.row_grad_into(r, p, &mut g);
            let w = self.weight(r);
            for (j, v) in g.iter().enumerate() {
                m[(i, j)] = v * w * self.col_scale(j, l);
            }
        }
        m
    }

    /// The unit of column `col` of p in the dimensionless Jacobian: L for a position, 1 for an
    /// angle (p = scale ⊙ p̂).
    fn col_scale(&self, col: usize, l: f64) -> f64 {
        if self.inst.layout.is_angle_col(col) {
            1.0
        } else {
            l
        }
    }

    /// The size of a motion's column in length units: positions as they are, angles times L.
    fn length_units(&self, col: usize, l: f64) -> f64 {
        if self.inst.layout.is_angle_col(col) {
            l
        } else {
            1.0
        }
    }

    /// Position analysis: solves [Φ(p); s(p) − q] = 0 by damped Newton (least squares where the
    /// system is not square) from `p0`. Returns p and whether it converged.
    pub(crate) fn assemble(&self, q: &[f64], p0: &[f64], max_iter: usize) -> (Vec<f64>, bool) {
        self.assemble_masked(q, p0, max_iter, &vec![false; q.len()])
    }

    /// [`Kinematics::assemble`] from `near` in at most `max_iter` steps, or the error that
    /// names the coordinate values where the loops do not close.
    ///
    /// # Errors
    /// [`ErrorKind::Assembly`] when the mechanism cannot be assembled at `q`.
    pub(crate) fn assemble_at(
        &self,
        q: &[f64],
        near: &[f64],
        max_iter: usize,
    ) -> Result<Vec<f64>, Error> {
        let (p, ok) = self.assemble(q, near, max_iter);
        if ok {
            return Ok(p);
        }
        let at: Vec<String> = self
            .model
            .coords
            .iter()
            .zip(q)
            .map(|(c, v)| format!("{} = {v}", c.name))
            .collect();
        Err(Error::new(
            ErrorKind::Assembly,
            "coordinates",
            format!("the mechanism cannot be assembled at {}", at.join(", ")),
        ))
    }

    /// Position analysis with the coordinates marked in `skip` left free: the joints and the
    /// other coordinates are met, by minimum-norm Gauss–Newton steps from `p0`.
    pub(crate) fn assemble_masked(
        &self,
        q: &[f64],
        p0: &[f64],
        max_iter: usize,
        skip: &[bool],
    ) -> (Vec<f64>, bool) {
        let mut p = p0.to_vec();
        let l = self.inst.length_scale;
        let targets: Vec<(&Row, f64)> = self
            .constraints
            .iter()
            .map(|c| (&c.row, 0.0))
            .chain(
                self.coords
                    .iter()
                    .zip(q)
                    .zip(skip)
                    .filter(|(_, s)| !**s)
                    .map(|((r, v), _)| (r, *v)),
            )
            .collect();
        let rows: Vec<&Row> = targets.iter().map(|(r, _)| *r).collect();
        let m = rows.len();
        let resid = |p: &[f64], out: &mut Vec<f64>| {
            out.clear();
            out.extend(
                targets
                    .iter()
                    .map(|(r, target)| (self.row_value(r, p) - target) * self.weight(r)),
            );
        };
        let norm = |v: &[f64]| v.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let mut f = Vec::with_capacity(m);
        resid(&p, &mut f);
        let mut fnorm = norm(&f);
        // the line search's trial point and residual, and a row's gradient: kept from step to
        // step (an accepted trial trades places with the iterate), allocated when first used
        let (mut trial, mut ft, mut g) = (Vec::new(), Vec::new(), Vec::new());
        // a square system keeps its LU while it converges fast (a chord step), and refactors
        // when it slows down or a stale step is refused
        let mut lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>> = None;
        // the residual the last halving reached, and the iterations since: Gauss–Newton that
        // has not halved it in a window has stalled at a least-squares point the joints do
        // not meet (guesses that cannot close the loops, a trial point out of reach)
        let (mut halved_to, mut since) = (fnorm, 0usize);
        for _ in 0..max_iter {
            if !(fnorm.is_finite()) {
                return (p, false);
            }
            if fnorm <= ASSEMBLY_TOL {
                return (p, true);
            }
            if fnorm <= 0.5 * halved_to {
                (halved_to, since) = (fnorm, 0);
            } else if since >= ASSEMBLY_STALL_WINDOW {
                break;
            }
            since += 1;
            let rhs = nalgebra::DVector::from_iterator(m, f.iter().map(|v| -v));
            let fresh = lu.is_none();
            let mut step = lu.as_ref().and_then(|lu| lu.solve(&rhs));
            if step.is_none() {
                step = self.fresh_step(&rows, &p, &mut g, &rhs, &mut lu);
            }
            let Some(step) = step else {
                return (p, false);
            };
            // cap the step: at most STEP_LIMIT_ANGLE of rotation, STEP_LIMIT_LENGTH·L of travel
            let mut cap: f64 = 1.0;
            for (j, v) in step.iter().enumerate() {
                let lim = if self.inst.layout.is_angle_col(j) {
                    STEP_LIMIT_ANGLE
                } else {
                    STEP_LIMIT_LENGTH * l
                };
                if v.abs() > lim {
                    cap = cap.min(lim / v.abs());
                }
            }
            let mut t = cap;
            let mut accepted = false;
            for _ in 0..40 {
                trial.clear();
                trial.extend(p.iter().zip(step.iter()).map(|(a, b)| a + t * b));
                resid(&trial, &mut ft);
                let nt = norm(&ft);
                if nt < fnorm || nt <= ASSEMBLY_TOL {
                    if nt > 0.25 * fnorm {
                        lu = None; // slow: take a fresh Jacobian next time
                    }
                    std::mem::swap(&mut p, &mut trial);
                    std::mem::swap(&mut f, &mut ft);
                    fnorm = nt;
                    accepted = true;
                    break;
                }
                t *= 0.5;
                if !fresh {
                    break; // a stale Jacobian's step: refactor rather than backtrack
                }
            }
            if !accepted {
                if !fresh {
                    lu = None;
                    continue;
                }
                return (p, fnorm <= ASSEMBLY_TOL * 100.0);
            }
            // a fresh step that lowered the residual only when cut to 1/4096 of its length:
            // the linearization says nothing here (a configuration the joints cannot reach,
            // where Φ_p is nearly singular), and the next steps would crawl the same way
            if fresh && t < cap / 4096.0 {
                break;
            }
        }
        (p, fnorm <= ASSEMBLY_TOL * 100.0)
    }

    /// A Gauss–Newton step of [`Kinematics::assemble_masked`] from a fresh Jacobian of `rows`
    /// at p: by LU when square (kept in `lu` for the chord steps after it), by Cholesky of
    /// J Jᵀ when underdetermined, by the SVD (minimum norm, least squares) where those fail.
    /// `None` when the Jacobian is not finite. `g` is a row's gradient buffer.
    fn fresh_step(
        &self,
        rows: &[&Row],
        p: &[f64],
        g: &mut Vec<f64>,
        rhs: &nalgebra::DVector<f64>,
        lu: &mut Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    ) -> Option<nalgebra::DVector<f64>> {
        let (m, n) = (rows.len(), self.dim());
        let mut jm = DMatrix::zeros(m, n);
        g.resize(n, 0.0);
        for (i, r) in rows.iter().enumerate() {
            self.row_grad_into(r, p, g);
            let w = self.weight(r);
            for (j, v) in g.iter().enumerate() {
                jm[(i, j)] = v * w;
            }
        }
        let mut step = None;
        if m == n {
            let f = jm.clone().lu();
            step = f.solve(rhs);
            *lu = Some(f);
        } else if m < n {
            step = min_norm_step(&jm, rhs);
        }
        match step {
            Some(s) if s.iter().all(|v| v.is_finite()) => Some(s),
            _ => {
                *lu = None;
                let svd = crate::scalar::svd(jm, true, true)?;
                let smax = svd.singular_values.iter().fold(0.0f64, |a, &b| a.max(b));
                svd.solve(rhs, smax * LEAST_SQUARES_CUTOFF).ok()
            }
        }
    }

    /// Indices of a maximal independent set of constraint rows at p (Gram–Schmidt on the
    /// dimensionless rows, in joint order).
    pub(crate) fn independent_rows(&self, p: &[f64]) -> Vec<usize> {
        let jm = self.scaled_jacobian(p, false);
        let n = jm.ncols();
        // the orthonormal rows found so far, one after the other, and the row at hand
        let mut basis: Vec<f64> = Vec::with_capacity(n * jm.nrows().min(n));
        let mut v = vec![0.0; n];
        let mut used = Vec::new();
        for i in 0..jm.nrows() {
            for (x, y) in v.iter_mut().zip(jm.row(i).iter()) {
                *x = *y;
            }
            let n0 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n0 == 0.0 {
                continue;
            }
            for b in basis.chunks_exact(n.max(1)) {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                for (x, y) in v.iter_mut().zip(b) {
                    *x -= d * y;
                }
            }
            let n1 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n1 > RANK_TOL * n0 {
                basis.extend(v.iter().map(|x| x / n1));
                used.push(i);
            }
        }
        used
    }

    /// The square Jacobian J = [Φ_p(used); s_p] at p, row-major.
    pub(crate) fn square_jacobian<S: Scalar>(&self, p: &[S], used: &[usize]) -> Vec<S> {
        let mut out = Vec::new();
        self.square_jacobian_into(p, used, &mut out);
        out
    }

    /// [`Kinematics::square_jacobian`] into `out` (its storage reused).
    pub(crate) fn square_jacobian_into<S: Scalar>(
        &self,
        p: &[S],
        used: &[usize],
        out: &mut Vec<S>,
    ) {
        let n = self.dim();
        out.clear();
        out.resize(self.system_len(used) * n, S::from(0.0));
        for (r, slot) in self.system_rows(used).zip(out.chunks_exact_mut(n.max(1))) {
            self.row_grad_into(r, p, slot);
        }
    }

    /// The square system made dimensionless, M = W J C (W: 1/L for length rows; C: L for
    /// position columns), factorized, with W's and C's diagonals: every entry of M is O(1)
    /// whatever the units, so that the pivot test and the round-off do not depend on them.
    /// J x = b is then x = C M⁻¹ W b.
    pub(crate) fn square_lu<S: Scalar>(&self, p: &[S], used: &[usize]) -> Option<SquareLu<S>> {
        let n = self.dim();
        if self.system_len(used) != n {
            return None;
        }
        let (w, c) = self.square_scaling(used);
        let mut m = vec![S::from(0.0); n * n];
        let rows = self.system_rows(used);
        for (i, (r, slot)) in rows.zip(m.chunks_exact_mut(n.max(1))).enumerate() {
            self.row_grad_into(r, p, slot);
            for (v, cj) in slot.iter_mut().zip(&c) {
                *v *= w[i] * cj;
            }
        }
        Some(SquareLu {
            lu: DenseLu::new(n, m, PIVOT_TOL)?,
            w,
            c,
        })
    }

    /// The transposed square system's dimensionless form Mᵀ = C Jᵀ W, factorized by an LU of
    /// its own: its `solve` gives y with Jᵀ y = b, y = W M⁻ᵀ (C b). The same answer as
    /// [`SquareLu::solve_transposed`] of [`Kinematics::square_lu`] but not the same round-off,
    /// which a Newton run on a closed mechanism near a singular position can amplify: the
    /// derivatives' adjoint solve keeps this one, as the releases before.
    pub(crate) fn transposed_square_lu(&self, p: &[f64], used: &[usize]) -> Option<SquareLu<f64>> {
        let n = self.dim();
        if self.system_len(used) != n {
            return None;
        }
        let jac = self.square_jacobian(p, used);
        let (w, c) = self.square_scaling(used);
        let mut mt = vec![0.0; n * n];
        for r in 0..n {
            for j in 0..n {
                mt[j * n + r] = jac[r * n + j] * w[r] * c[j];
            }
        }
        // Mᵀ's rows are J's columns: scaled by C before the solve, its solution by W after
        Some(SquareLu {
            lu: DenseLu::new(n, mt, PIVOT_TOL)?,
            w: c,
            c: w,
        })
    }

    /// The diagonals of W (row weights: 1/L for length rows) and C (column units: L for
    /// positions) that make the square system [Φ_p(used); s_p] dimensionless.
    pub(crate) fn square_scaling(&self, used: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let l = self.inst.length_scale;
        let w = self.system_rows(used).map(|r| self.weight(r)).collect();
        let c = (0..self.dim()).map(|j| self.col_scale(j, l)).collect();
        (w, c)
    }

    /// ∂p/∂q: n columns, each of length `dim`, from J ∂p/∂q = [0; I].
    ///
    /// # Errors
    /// `None` when J is singular at p.
    pub(crate) fn dp_dq<S: Scalar>(&self, p: &[S], used: &[usize]) -> Option<Vec<Vec<S>>> {
        self.dp_dq_with_lu(p, used).map(|(cols, _)| cols)
    }

    /// [`Kinematics::dp_dq`] with the factorized square system it solved (which also serves
    /// the transposed solves at the same p).
    pub(crate) fn dp_dq_with_lu<S: Scalar>(
        &self,
        p: &[S],
        used: &[usize],
    ) -> Option<(Vec<Vec<S>>, SquareLu<S>)> {
        let n = self.dim();
        if used.len() + self.coords.len() != n {
            return None;
        }
        let lu = self.square_lu(p, used)?;
        let mut cols = Vec::with_capacity(self.coords.len());
        let mut e = vec![S::from(0.0); n];
        for j in 0..self.coords.len() {
            e[used.len() + j] = S::from(1.0);
            cols.push(lu.solve(&e));
            e[used.len() + j] = S::from(0.0);
        }
        Some((cols, lu))
    }

    /// One Newton step of position analysis in the scalar type S, from a converged `p`: its
    /// derivative parts are exactly ∂p/∂(whatever q carries derivatives in).
    pub(crate) fn lift<S: Scalar>(&self, p: &[f64], q: &[S], used: &[usize]) -> Option<Vec<S>> {
        let ps: Vec<S> = p.iter().map(|&v| S::from(v)).collect();
        let mut f = Vec::with_capacity(self.system_len(used));
        for (i, r) in self.system_rows(used).enumerate() {
            let v = self.row_value(r, &ps);
            f.push(if i >= used.len() {
                v - q[i - used.len()]
            } else {
                v
            });
        }
        let d = self.square_lu(&ps, used)?.solve(&f);
        Some(ps.iter().zip(d).map(|(a, b)| *a - b).collect())
    }

    /// The name of the joint at a point, if one sits there.
    fn site_name(&self, pt: PointId) -> Option<String> {
        self.model.joints.iter().find_map(|j| {
            (j.kind.hinge().is_some() && j.kind.points().contains(&pt)).then(|| j.name.clone())
        })
    }

    /// Describes a motion δp (a null vector of the Jacobian) in words: which bodies move and
    /// how ("\"BC\" can still rotate about BC.start").
    pub(crate) fn describe_motion(&self, v: &[f64], p: &[f64]) -> String {
        let l = self.inst.length_scale;
        let vmax = v
            .iter()
            .enumerate()
            .map(|(j, x)| (x * self.length_units(j, l)).abs())
            .fold(0.0f64, f64::max);
        let mut parts = Vec::new();
        for (bi, body) in self.model.bodies.iter().enumerate() {
            let o = body.offset;
            let tr = v[o].hypot(v[o + 1]);
            let w = if body.kind == BodyKind::Particle {
                0.0
            } else {
                v[o + 2]
            };
            if vmax == 0.0 || tr.max(w.abs() * l) < MOTION_NEGLIGIBLE * vmax {
                continue;
            }
            if w.abs() * l < MOTION_NEGLIGIBLE * vmax {
                parts.push(format!("\"{}\" can still translate", body.name));
                continue;
            }
            // instantaneous centre c: v_o + ω k × (c − o) = 0
            let c = [p[o] - v[o + 1] / w, p[o + 1] + v[o] / w];
            let about = self
                .model
                .points
                .iter()
                .enumerate()
                .filter(|(_, pd)| pd.body == Some(BodyId::new(bi)))
                .find(|(i, _)| {
                    let r = self.pos(PointId::new(*i), p);
                    (r[0] - c[0]).hypot(r[1] - c[1]) < MOTION_NEGLIGIBLE * l
                })
                .map(|(i, pd)| {
                    format!(
                        " about {}",
                        self.site_name(PointId::new(i))
                            .unwrap_or_else(|| pd.label.clone())
                    )
                })
                .unwrap_or_default();
            parts.push(format!("\"{}\" can still rotate{about}", body.name));
        }
        if parts.is_empty() {
            return "no body moves".to_string();
        }
        // a long mechanism's every body would make a message of pages: the first few name it
        let more = parts.len().saturating_sub(MOTION_LISTED);
        parts.truncate(MOTION_LISTED);
        let listed = parts.join(", ");
        match more {
            0 => listed,
            1 => format!("{listed} and 1 more body"),
            _ => format!("{listed} and {more} more bodies"),
        }
    }
}

/// Triples of joints on two bodies that share a pin, lying on one line at p (a toggle or
/// dead-centre position) to `tol` (the sine of the angle between the arms): `["O, B and C"]`.
pub(crate) fn collinear_joints(k: &Kinematics, p: &[f64], tol: f64) -> Vec<String> {
    let model = k.model;
    // sites: (body, joint index, point)
    let mut sites: Vec<(BodyId, usize, PointId)> = Vec::new();
    for (j, jd) in model.joints.iter().enumerate() {
        for pt in jd.kind.points() {
            if let Some(b) = model.point(pt).body {
                sites.push((b, j, pt));
            }
        }
    }
    let mut out = Vec::new();
    for (j, jd) in model.joints.iter().enumerate() {
        let Some(Hinge::Bodies(a, b)) = jd.kind.hinge() else {
            continue;
        };
        let (a, b) = (&a, &b);
        let (Some(b1), Some(b2)) = (model.point(*a).body, model.point(*b).body) else {
            continue;
        };
        let s = k.pos(*a, p);
        for &(ba, ja, pa) in &sites {
            if ba != b1 || ja == j {
                continue;
            }
            for &(bc, jc, pc) in &sites {
                if bc != b2 || jc == j || jc == ja {
                    continue;
                }
                let (ra, rc) = (k.pos(pa, p), k.pos(pc, p));
                let u = [ra[0] - s[0], ra[1] - s[1]];
                let v = [rc[0] - s[0], rc[1] - s[1]];
                let (nu, nv) = (u[0].hypot(u[1]), v[0].hypot(v[1]));
                if nu > 0.0 && nv > 0.0 && (u[0] * v[1] - u[1] * v[0]).abs() <= tol * nu * nv {
                    let text = format!(
                        "{}, {} and {}",
                        model.joints[ja].name, jd.name, model.joints[jc].name
                    );
                    if !out.contains(&text) {
                        out.push(text);
                    }
                }
            }
        }
    }
    out
}

/// The outcome of assembly: p, the independent constraint rows, and the degree-of-freedom count.
#[derive(Debug, Clone)]
pub(crate) struct Assembly {
    /// The coordinates (unknown ones moved off their guesses where those did not assemble).
    pub(crate) q: Vec<f64>,
    /// Maximal coordinates.
    pub(crate) p: Vec<f64>,
    /// Independent constraint rows used in the square system.
    pub(crate) used: Vec<usize>,
    /// Degrees of freedom (dim − rank Φ_p).
    pub(crate) dof: usize,
    /// The Grübler–Kutzbach count (dim − number of constraint rows).
    pub(crate) grubler: i64,
    /// Constraint rows that are redundant here.
    pub(crate) redundant: Vec<usize>,
}

/// Position analysis with every check: counts, closure, and the parametrization.
///
/// # Errors
/// [`ErrorKind::IllPosed`] when the coordinates do not match the degrees of freedom,
/// [`ErrorKind::Assembly`] when the loops cannot be closed, [`ErrorKind::Singular`] when the
/// coordinates do not parametrize the mechanism at this configuration.
pub(crate) fn assemble_checked(k: &Kinematics, q: &[f64], p0: &[f64]) -> Result<Assembly, Error> {
    // the unknown coordinates' values are only guesses: where they do not let the loops close,
    // close them with the known coordinates alone and start from the configuration found
    let free: Vec<bool> = k.model.coords.iter().map(|c| c.unknown).collect();
    let first_try = if free.iter().any(|&f| f) { 40 } else { 200 };
    let (mut p, mut ok) = k.assemble(q, p0, first_try);
    let mut q = q.to_vec();
    if !ok && free.iter().any(|&f| f) {
        let (p2, ok2) = k.assemble_masked(&q, p0, 200, &free);
        if ok2 {
            for (c, r) in k.coords.iter().enumerate() {
                if free[c] {
                    q[c] = k.row_value(r, &p2);
                }
            }
            (p, ok) = k.assemble(&q, &p2, 200);
        }
    }
    let q = q.as_slice();
    let used = k.independent_rows(&p);
    let dim = k.dim();
    let dof = dim - used.len();
    let grubler = dim as i64 - k.constraints.len() as i64;
    let redundant: Vec<usize> = (0..k.constraints.len())
        .filter(|i| !used.contains(i))
        .collect();
    let nc = k.coords.len();
    // more coordinates than degrees of freedom cannot all be met: say that, not that the
    // loop stays open (the rank of Φ_p does not depend on the coordinates)
    if nc > dof {
        return Err(count_error(k, &p, dof, nc, grubler));
    }
    if !ok {
        return Err(open_loop_error(k, &p, q, dof));
    }
    if nc != dof {
        return Err(count_error(k, &p, dof, nc, grubler));
    }
    if let Some(v) = square_null_vector(k, &p, &used) {
        return Err(singular_error(k, &p, q, &used, &v));
    }
    Ok(Assembly {
        q: q.to_vec(),
        p,
        used,
        dof,
        grubler,
        redundant,
    })
}

/// Why the loops do not close: the joints that stay open (worst first) or the coordinates that
/// cannot all take their values, with the gap.
fn open_loop_error(k: &Kinematics, p: &[f64], q: &[f64], dof: usize) -> Error {
    let nc = k.coords.len();
    let (worst, row) = k.residual(p, q);
    // every joint whose equations are not met, worst first
    let mut open: Vec<(f64, JointId)> = Vec::new();
    for c in &k.constraints {
        let v = (k.row_value(&c.row, p) * k.weight(&c.row)).abs();
        if v > OPEN_FRACTION * worst && v > ASSEMBLY_TOL {
            match open.iter_mut().find(|(_, j)| *j == c.joint) {
                Some(e) => e.0 = e.0.max(v),
                None => open.push((v, c.joint)),
            }
        }
    }
    open.sort_by(|a, b| b.0.total_cmp(&a.0));
    let conflicting: Vec<&str> = k
        .coords
        .iter()
        .zip(q)
        .zip(&k.model.coords)
        .filter(|((r, v), _)| {
            ((k.row_value(r, p) - **v) * k.weight(r)).abs()
                > (OPEN_FRACTION * worst).max(ASSEMBLY_TOL)
        })
        .map(|(_, c)| c.name.as_str())
        .collect();
    let place = if !conflicting.is_empty() {
        format!(
            "the coordinates {} cannot all take the values given (are they independent, and consistent with the joints?)",
            crate::error::quoted_list(conflicting.iter().copied())
        )
    } else if open.is_empty() {
        "the coordinates cannot take the values given".to_string()
    } else {
        let names: Vec<String> = open
            .iter()
            .map(|(_, j)| {
                format!(
                    "\"{}\" ({})",
                    k.model.joint(*j).name,
                    k.model.joint(*j).path
                )
            })
            .collect();
        format!(
            "the loop does not close; joint{} {} stay{} open",
            if names.len() == 1 { "" } else { "s" },
            names.join(", "),
            if names.len() == 1 { "s" } else { "" }
        )
    };
    let mut e = Error::new(
        ErrorKind::Assembly,
        row.map(|r| k.model.joint(k.constraints[r].joint).path.clone())
            .unwrap_or_else(|| "coordinates".to_string()),
        format!(
            "the mechanism cannot be assembled at the given coordinates: {place} (gap {worst:.3e} of the length scale)"
        ),
    )
    .hint("check lengths and coordinate values; a loop closes only if its links are long enough")
    .hint("where the loop can close, give bodies a \"guess\" near the intended assembly");
    if nc != dof {
        e = e.hint(format!(
            "also, at the closest configuration found the mechanism has {} and {} are given",
            crate::error::plural(dof, "degree of freedom"),
            crate::error::plural(nc, "coordinate")
        ));
    }
    e
}

/// The square Jacobian is singular at p (null motion `v`): the coordinates are dependent when
/// it stays singular a little away from here, else this configuration is singular.
fn singular_error(k: &Kinematics, p: &[f64], q: &[f64], used: &[usize], v: &[f64]) -> Error {
    let motion = k.describe_motion(v, p);
    let names = crate::error::quoted_list(k.model.coords.iter().map(|c| c.name.as_str()));
    // the same coordinates a little away from here: still singular means they are
    // dependent (bad input); regular means this configuration is special
    let l = k.inst.length_scale;
    let nudged: Vec<f64> = q
        .iter()
        .zip(&k.model.coords)
        .map(|(v, c)| v + if c.is_angle() { NUDGE } else { NUDGE * l })
        .collect();
    let (pn, okn) = k.assemble(&nudged, p, 100);
    let dependent = okn && square_null_vector(k, &pn, used).is_some();
    if dependent {
        return Error::new(
            ErrorKind::IllPosed,
            "coordinates",
            format!("the coordinates {names} are not independent: with them held, {motion}"),
        )
        .hint("replace one coordinate with one that measures that motion (e.g. the angle of the body that can still move)");
    }
    Error::new(
        ErrorKind::Singular,
        "coordinates",
        format!(
            "the coordinates {names} do not parametrize the mechanism at this configuration (a singular, toggle or dead-centre position): with them held, {motion}"
        ),
    )
    .hint("move the mechanism away from this position, or choose other coordinates")
}

/// The index and value of the smallest singular value.
pub(crate) fn smallest_singular(values: &nalgebra::DVector<f64>) -> (usize, f64) {
    values.iter().enumerate().fold(
        (0, f64::INFINITY),
        |acc, (i, &s)| if s < acc.1 { (i, s) } else { acc },
    )
}

/// The minimum-norm solution of the underdetermined J s = r (J of full row rank): s = Jᵀ y
/// with (J Jᵀ) y = r by Cholesky, far cheaper than the SVD. Kept only when it solves J s = r
/// to [`MIN_NORM_CHECK`] of r (a rank-deficient or badly conditioned J fails that, or the
/// Cholesky, and the SVD decides); the step lies in J's row space, so it is the minimum-norm
/// solution of what it solves.
fn min_norm_step(jm: &DMatrix<f64>, r: &nalgebra::DVector<f64>) -> Option<nalgebra::DVector<f64>> {
    let chol = (jm * jm.transpose()).cholesky()?;
    let s = jm.tr_mul(&chol.solve(r));
    let scale = r.amax();
    let off = (jm * &s - r).amax();
    (s.iter().all(|v| v.is_finite()) && off <= MIN_NORM_CHECK * scale).then_some(s)
}

/// How closely a minimum-norm step by Cholesky must solve its system (relative to the
/// right-hand side's largest entry).
const MIN_NORM_CHECK: f64 = 1e-10;

/// A null vector of the dimensionless square Jacobian [Φ_p(used); s_p] at p, if it is singular.
fn square_null_vector(k: &Kinematics, p: &[f64], used: &[usize]) -> Option<Vec<f64>> {
    let n = k.dim();
    if used.len() + k.coords.len() != n {
        return None;
    }
    // the dimensionless square system W J C
    let (w, c) = k.square_scaling(used);
    let jac = k.square_jacobian(p, used);
    let m = DMatrix::from_fn(n, n, |i, j| jac[i * n + j] * w[i] * c[j]);
    if crate::scalar::clear_lu(&m, RANK_TOL).is_some() {
        return None; // far from singular
    }
    // a Jacobian that is not finite here (a zero-length link) counts as singular
    let Some(svd) = crate::scalar::svd(m, false, true) else {
        return Some(vec![0.0; n]);
    };
    let smax = svd.singular_values.iter().fold(0.0f64, |a, &b| a.max(b));
    let (i, smin) = smallest_singular(&svd.singular_values);
    if smin > RANK_TOL * smax && !smin.is_nan() {
        return None;
    }
    // back to p's units: p = C p̂
    let vt = svd.v_t?;
    Some((0..n).map(|j| vt[(i, j)] * c[j]).collect())
}

/// The bodies no joint reaches.
fn loose_bodies<'m>(k: &Kinematics<'m>) -> Vec<&'m str> {
    let g = k.layout();
    let joined: std::collections::HashSet<usize> = k
        .model
        .joints
        .iter()
        .flat_map(|j| j.kind.points())
        .filter_map(|pt| g.body_of(pt).map(|b| b.index()))
        .collect();
    k.model
        .bodies
        .iter()
        .enumerate()
        .filter(|(i, _)| !joined.contains(i))
        .map(|(_, b)| b.name.as_str())
        .collect()
}

/// The most bodies that [`Kinematics::describe_motion`] names; the others are counted.
const MOTION_LISTED: usize = 8;

fn count_error(k: &Kinematics, p: &[f64], dof: usize, nc: usize, grubler: i64) -> Error {
    let model = k.model;
    let names = crate::error::quoted_list(model.coords.iter().map(|c| c.name.as_str()));
    let plural = crate::error::plural;
    let mut e = if dof == 0 {
        Error::new(
            ErrorKind::IllPosed,
            "coordinates",
            format!(
                "the mechanism has 0 degrees of freedom (it is a structure) but {} given",
                plural(nc, "coordinate")
            ),
        )
        .hint("a structure has no coordinates: write \"coordinates\": [] (its reactions and member forces are solved; list a member or JOINT.COMPONENT in \"unknowns\" to find it by virtual work)")
    } else if nc < dof {
        let mut e = Error::new(
            ErrorKind::IllPosed,
            "coordinates",
            if nc == 0 {
                // no coordinates: meant as a structure, but it can move
                format!(
                    "this structure is a mechanism ({}): it collapses",
                    plural(dof, "degree of freedom")
                )
            } else {
                format!(
                    "{} but {} ({names})",
                    plural(dof, "degree of freedom"),
                    plural(nc, "coordinate")
                )
            },
        );
        // one SVD of [Φ_p; s_p] (padded square, so that V is whole): its null space names a
        // motion the coordinates do not cover, and a body's angle (or x) would add rank where
        // its unit row leaves that null space, i.e. where its column of the null vectors is not
        // zero (a rank test per body, each an SVD, cost seconds at 200 bodies)
        let base = k.scaled_jacobian(p, true);
        let add = dof - nc;
        let n = base.ncols();
        let mut sq = DMatrix::zeros(n.max(base.nrows()), n);
        sq.view_mut((0, 0), (base.nrows(), n)).copy_from(&base);
        let svd = crate::scalar::svd(sq, false, true);
        let suggestion = svd.as_ref().and_then(|svd| {
            let vt = svd.v_t.as_ref()?;
            let s = &svd.singular_values;
            let smax = s.iter().fold(0.0f64, |a, &b| a.max(b));
            let null: Vec<usize> = (0..s.len()).filter(|&i| s[i] <= RANK_TOL * smax).collect();
            // a unit row's component outside the row space: the singular value it would add
            let adds = |col: usize| {
                let out = null
                    .iter()
                    .map(|&i| vt[(i, col)].powi(2))
                    .sum::<f64>()
                    .sqrt();
                out > RANK_TOL * smax.max(1.0)
            };
            let bodies = &model.bodies;
            let angle = bodies
                .iter()
                .find(|b| b.kind != BodyKind::Particle && adds(b.offset + 2));
            match angle {
                Some(b) => Some(format!("the angle of {}", b.name)),
                None => bodies
                    .iter()
                    .find(|b| adds(b.offset))
                    .map(|b| format!("the x of {}", b.name)),
            }
        });
        if let Some(vt) = svd.and_then(|svd| {
            let (i, _) = smallest_singular(&svd.singular_values);
            svd.v_t.map(|vt| (i, vt))
        }) {
            let (i, vt) = vt;
            let l = k.inst.length_scale;
            let v: Vec<f64> = (0..n).map(|j| vt[(i, j)] * k.col_scale(j, l)).collect();
            // a body no joint reaches (a truss node without a member) is the likeliest cause
            let loose = loose_bodies(k);
            e.message = if nc == 0 && !loose.is_empty() {
                format!(
                    "{}: {} {} joined to nothing (no member or support reaches {})",
                    e.message,
                    crate::error::quoted_list(loose.iter().copied()),
                    if loose.len() == 1 { "is" } else { "are" },
                    if loose.len() == 1 { "it" } else { "them" }
                )
            } else if nc == 0 {
                format!("{}: {}", e.message, k.describe_motion(&v, p))
            } else {
                format!(
                    "{}: with them held, {}",
                    e.message,
                    k.describe_motion(&v, p)
                )
            };
        }
        e = e.hint(format!(
            "{}{}{}",
            if nc == 0 {
                "add a member or a support where it moves; or, to study it as a mechanism, give it "
            } else {
                "add "
            },
            match (add, nc) {
                (1, 0) => "one coordinate".to_string(),
                (1, _) => "one".to_string(),
                (n, 0) => format!("{n} coordinates"),
                (n, _) => format!("{n}"),
            },
            suggestion
                .map(|s| format!(", e.g. {s}"))
                .unwrap_or_default()
        ));
        e
    } else {
        let mut e = Error::new(
            ErrorKind::IllPosed,
            "coordinates",
            format!(
                "{} but {} ({names})",
                plural(dof, "degree of freedom"),
                plural(nc, "coordinate")
            ),
        );
        e = e.hint(format!(
            "remove {}: coordinates must be independent, one per degree of freedom",
            nc - dof
        ));
        e
    };
    if grubler != dof as i64 {
        e = e.hint(format!(
            "the Grübler count gives {grubler}; the constraints are redundant here, so the rank of the constraint Jacobian decides"
        ));
    }
    e
}

/// The factorized dimensionless square system of [`Kinematics::square_lu`].
#[derive(Debug, Clone)]
pub(crate) struct SquareLu<S> {
    lu: DenseLu<S>,
    /// Row weights W.
    w: Vec<f64>,
    /// Column units C.
    c: Vec<f64>,
}

impl<S: Scalar> SquareLu<S> {
    /// x with J x = b: x = C M⁻¹ (W b).
    pub(crate) fn solve(&self, b: &[S]) -> Vec<S> {
        scaled(b, &self.w, |v| self.lu.solve(v), &self.c)
    }

    /// y with Jᵀ y = b: y = W M⁻ᵀ (C b). One solve gives g · (J⁻¹ e_i) = (J⁻ᵀ g)_i for every i.
    pub(crate) fn solve_transposed(&self, b: &[S]) -> Vec<S> {
        scaled(b, &self.c, |v| self.lu.solve_transposed(v), &self.w)
    }
}

/// `after` ∘ solve(`before` ∘ b): a solve of the dimensionless system between its scalings.
fn scaled<S: Scalar>(
    b: &[S],
    before: &[f64],
    solve: impl FnOnce(&[S]) -> Vec<S>,
    after: &[f64],
) -> Vec<S> {
    let scaled_b: Vec<S> = b.iter().zip(before).map(|(v, w)| *v * *w).collect();
    solve(&scaled_b)
        .into_iter()
        .zip(after)
        .map(|(v, c)| v * *c)
        .collect()
}

/// Places the bodies joint by joint, in passes over the joints in the file's order until a
/// pass places nothing: each joint places a body it fixes relative to one already placed.
/// A joint is tried again only where one of its bodies was placed since its last try (its
/// placement depends on its own bodies alone), so the result is the passes' and the work is
/// proportional to the joints, in any order: the passes themselves would be one per link of a
/// chain whose joints are listed against its order (10⁸ tries at 10⁴ links, shuffled).
fn place_in_passes(model: &Model, joints: &[Joint], s: &mut Placement) {
    let layout = s.layout;
    // each joint's bodies, and the joints at each body in the file's order
    let bodies: Vec<smallvec::SmallVec<[usize; 2]>> = model
        .joints
        .iter()
        .take(joints.len())
        .map(|jd| {
            let mut b: smallvec::SmallVec<[usize; 2]> = jd
                .kind
                .points()
                .iter()
                .filter_map(|&pt| layout.body_of(pt).map(|b| b.index()))
                .collect();
            b.sort_unstable();
            b.dedup();
            b
        })
        .collect();
    let mut at_body: Vec<Vec<usize>> = vec![Vec::new(); model.bodies.len()];
    for (i, bs) in bodies.iter().enumerate() {
        for &b in bs {
            at_body[b].push(i);
        }
    }
    // this pass's joints still to try, and the next pass's
    let mut now: std::collections::BTreeSet<usize> = (0..joints.len()).collect();
    let mut next = std::collections::BTreeSet::new();
    while !now.is_empty() {
        while let Some(i) = now.pop_first() {
            let before: smallvec::SmallVec<[bool; 2]> =
                bodies[i].iter().map(|&b| s.placed[b]).collect();
            if !joints[i].place(s) {
                continue;
            }
            // the bodies it placed (its own): their joints after it are tried in this pass,
            // the others (itself among them) in the next, as the passes would
            for (&b, &was) in bodies[i].iter().zip(&before) {
                if s.placed[b] && !was {
                    for &j in &at_body[b] {
                        if j > i {
                            now.insert(j);
                        } else {
                            next.insert(j);
                        }
                    }
                }
            }
        }
        std::mem::swap(&mut now, &mut next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Problem;

    /// The passes over the joints as they were written before [`place_in_passes`]: every
    /// joint tried in every pass, until a pass places nothing.
    fn placed_by_every_joint_in_every_pass(k: &Kinematics) -> Vec<f64> {
        let mut p = vec![0.0; k.dim()];
        let mut placed = vec![false; k.model.bodies.len()];
        let angles: Vec<Option<f64>> = k.inst.guesses.iter().map(|g| g[2]).collect();
        let none = |_: PointId, _: usize| None;
        let mut s = Placement {
            layout: &k.inst.layout,
            p: &mut p,
            placed: &mut placed,
            angles: &angles,
            coordinate: &none,
        };
        loop {
            let mut progress = false;
            for joint in &k.inst.joints {
                progress |= joint.place(&mut s);
            }
            if !progress {
                break;
            }
        }
        p
    }

    #[test]
    fn the_bodies_are_placed_as_the_passes_placed_them_in_any_order_of_the_joints() {
        // a closed chain of pinned bars (each body guessed by its angle, no coordinates of
        // points): its joints in order, reversed, and interleaved
        let n = 12;
        let mut bodies = Vec::new();
        let mut joints = vec![
            serde_json::json!({"name": "A", "type": "pivot", "point": "L0.start", "at": [0, 0]}),
        ];
        for i in 0..n {
            let a = if 2 * i < n { -0.7 } else { 0.7 };
            bodies.push(serde_json::json!({"name": format!("L{i}"), "type": "bar", "length": 0.125, "guess": {"angle": a}}));
            if i > 0 {
                joints.push(serde_json::json!({"name": format!("P{i}"), "type": "pin", "points": [format!("L{}.end", i - 1), format!("L{i}.start")]}));
            }
        }
        joints.push(serde_json::json!({"name": "B", "type": "pivot", "point": format!("L{}.end", n - 1), "at": [1, 0]}));
        let mut reversed = joints.clone();
        reversed.reverse();
        let (evens, odds): (Vec<_>, Vec<_>) = joints
            .iter()
            .cloned()
            .enumerate()
            .partition(|(i, _)| i % 2 == 0);
        let interleaved: Vec<_> = odds
            .into_iter()
            .rev()
            .chain(evens)
            .map(|(_, j)| j)
            .collect();
        for order in [joints, reversed, interleaved] {
            let text = serde_json::json!({"bodies": bodies, "joints": order, "coordinates": []})
                .to_string();
            let problem = Problem::from_json(&text).unwrap();
            let model = problem.model();
            let inst = model
                .instantiate(&problem.parameter_values().unwrap())
                .unwrap();
            let k = Kinematics::new(model, &inst);
            let want = placed_by_every_joint_in_every_pass(&k);
            let got = k.initial_guess();
            assert_eq!(got, want);
            // and every body was placed by a joint (none left at the origin)
            assert!(
                got.chunks(3).skip(1).all(|c| c[0] != 0.0 || c[1] != 0.0),
                "{got:?}"
            );
        }
    }
}
