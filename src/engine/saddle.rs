//! The equilibrium equations in maximal coordinates, sparse:
//!
//! ```text
//!   g(p, u) + Φ_p(p)ᵀ λ = 0      every body's generalized applied force balanced
//!   Φ(p) = 0                     the joints hold
//!   s_k(p) − q_k = 0             the known coordinates
//! ```
//!
//! in the unknowns x = (p, λ, u): poses, one multiplier per constraint row (the reactions by
//! virtual work), the unknown magnitudes. The unknown coordinates are read off p afterwards.
//! The Jacobian is exact and assembled as triplets element by element: each constraint row gives
//! its gradient (Φ_p and Φ_pᵀ) and λ times its second derivative (the geometric stiffness),
//! each load term the derivative of its generalized force in the poses it acts on (the load
//! stiffness) and in its unknown magnitude, each known coordinate its gradient. Where the
//! second derivative is diagonal and in closed form it is written directly: a line, an axis or
//! a position row, and a load fixed in space (a force, gravity, a couple), change only as their
//! points turn (∂²r/∂φ² = −R(φ)ρ). The others (a distance, a curve, a spring, a follower) come
//! from dual numbers seeded one column at a time on the few columns the element touches. Either
//! way the cost is linear in the size of the mechanism.
//!
//! Everything is dimensionless: unknowns are scaled (positions by L, multipliers and
//! magnitudes by the force scale F, or F·L for moments) and equations weighted (forces by 1/F,
//! moments by 1/(F·L), lengths by 1/L), so the solve, its pivots and its stopping test read
//! the same in any units.

use crate::kinematics::Kinematics;
use crate::pose::SparseGrad;
use crate::scalar::same_bits;
use crate::solver::ScaledResidual;
use crate::sparse::{SaddleSolve, Storage, Triplets};
use crate::tolerances::{ELASTIC_BALANCE_FLOOR, STEP_LIMIT_ANGLE, STEP_LIMIT_LENGTH};
use crate::virtual_work::{self, Term};
use argmin::core::{CostFunction, Jacobian, Operator};
use nalgebra::DVector;
use num_dual::Dual64;
use std::cell::RefCell;

/// The sparse saddle-point system of one equilibrium problem.
pub(crate) struct Saddle<'k, 'a> {
    k: &'k Kinematics<'a>,
    terms: &'k [Term],
    /// Known coordinates: (coordinate index, value).
    known: Vec<(usize, f64)>,
    np: usize,
    nc: usize,
    nu: usize,
    /// Equation weights (residual r̃ = w ∘ r).
    row_w: Vec<f64>,
    /// Unknown scales (x = s ∘ x̃).
    col_s: Vec<f64>,
    /// Which p columns are angles.
    angle: Vec<bool>,
    /// The least force the balance is judged against, over the force scale: 1, or for stiff
    /// elastic members a fraction of their k·L ([`ELASTIC_BALANCE_FLOOR`]).
    force_floor: f64,
    /// The storage of the last Jacobian a Newton step was done with, for the next one.
    spare: RefCell<Storage>,
    /// The derivatives the last residual evaluation took, for a Jacobian at the same point.
    memo: RefCell<Memo>,
}

/// What a residual evaluation finds that the Jacobian at the same point needs again, with the
/// point (p, u) it was taken at: each closed-form row's gradient and second derivative, each
/// load term's second derivative where the load is fixed in space (the numbers the Jacobian's
/// own evaluation gives, in its order). A Newton step asks for the Jacobian where the residual
/// was last evaluated (the accepted trial point), so those rows and loads are evaluated once.
#[derive(Debug, Default)]
struct Memo {
    p: Vec<f64>,
    u: Vec<f64>,
    /// Whether the derivatives below are complete (a residual with every load evaluated).
    valid: bool,
    rows: Derivatives,
    terms: Derivatives,
}

impl Memo {
    /// Starts recording at (p, u): nothing is valid until [`Memo::valid`] is set.
    fn start(&mut self, p: &[f64], u: &[f64]) {
        self.valid = false;
        self.p.clear();
        self.p.extend_from_slice(p);
        self.u.clear();
        self.u.extend_from_slice(u);
        self.rows.clear();
        self.terms.clear();
    }

    /// Whether the memo holds the derivatives at (p, u), bit for bit.
    fn holds(&self, p: &[f64], u: &[f64]) -> bool {
        self.valid && same_bits(&self.p, p) && same_bits(&self.u, u)
    }
}

/// Triplets being assembled whose entries are weighted as they are added: v at (r, c) becomes
/// v·(rows[r]·cols[c]), the number a scaling of the finished matrix would make.
struct Weighted<'w> {
    t: Triplets,
    rows: &'w [f64],
    cols: &'w [f64],
}

impl Weighted<'_> {
    fn push(&mut self, r: usize, c: usize, v: f64) {
        self.t.push(r, c, v * (self.rows[r] * self.cols[c]));
    }
}

/// A sparse derivative's entry: (column, value).
type Entry = (usize, f64);

/// Per element (a constraint row, a load term), in order: its gradient and second-derivative
/// entries, appended where the residual evaluates them, or none where they are not in closed
/// form.
#[derive(Debug, Default)]
struct Derivatives {
    /// Where each element's entries end in `grad` and `hess` (those of an element not in
    /// closed form end where the previous one's do).
    ends: Vec<(u32, u32)>,
    /// Whether each element's entries are recorded (in closed form).
    closed: Vec<bool>,
    /// The rows' gradients (a load's is not kept: the Jacobian needs its second derivative only).
    grad: SparseGrad<f64>,
    hess: SparseGrad<f64>,
}

impl Derivatives {
    fn clear(&mut self) {
        self.ends.clear();
        self.closed.clear();
        self.grad.0.clear();
        self.hess.0.clear();
    }

    /// Where the next element's entries start in `grad` and `hess`.
    fn next(&self) -> (usize, usize) {
        (self.grad.0.len(), self.hess.0.len())
    }

    /// Closes the next element, whose entries (none where `closed` is false) have been appended.
    fn close(&mut self, closed: bool) {
        self.closed.push(closed);
        // a few entries per row or load: the file's limits keep their number below 2³²
        self.ends
            .push((self.grad.0.len() as u32, self.hess.0.len() as u32));
    }

    /// Element i's gradient and second derivative, where recorded.
    fn get(&self, i: usize) -> Option<(&[Entry], &[Entry])> {
        if !*self.closed.get(i)? {
            return None;
        }
        let (g0, h0) = if i == 0 { (0, 0) } else { self.ends[i - 1] };
        let (g1, h1) = self.ends[i];
        Some((
            &self.grad.0[g0 as usize..g1 as usize],
            &self.hess.0[h0 as usize..h1 as usize],
        ))
    }

    /// Whether every element is recorded.
    fn all(&self) -> bool {
        self.closed.iter().all(|&c| c)
    }
}

impl<'k, 'a> Saddle<'k, 'a> {
    /// Sets up the system at the coordinate values `q` (the known ones are held) with the force
    /// scale `force`.
    pub(crate) fn new(k: &'k Kinematics<'a>, terms: &'k [Term], q: &[f64], force: f64) -> Self {
        let model = k.model;
        let l = k.inst.length_scale;
        let f = if force > 0.0 && force.is_finite() {
            force
        } else {
            1.0
        };
        let np = model.dim;
        let mut angle = vec![false; np];
        for b in &model.bodies {
            if b.dim() == 3 {
                angle[b.offset + 2] = true;
            }
        }
        let known: Vec<(usize, f64)> = (0..model.coords.len())
            .filter(|&c| !model.coords[c].unknown)
            .map(|c| (c, q[c]))
            .collect();
        let nc = k.constraints.len();
        let nu = model.magnitude_loads.len();
        let mut row_w = Vec::with_capacity(np + nc + known.len());
        let mut col_s = Vec::with_capacity(np + nc + nu);
        for &a in &angle {
            row_w.push(if a { 1.0 / (f * l) } else { 1.0 / f });
            col_s.push(if a { 1.0 } else { l });
        }
        for cr in &k.constraints {
            row_w.push(k.weight(&cr.row));
            col_s.push(if cr.row.is_length() { f } else { f * l });
        }
        for &(c, _) in &known {
            row_w.push(k.weight(&k.coords[c]));
        }
        for &load in &model.magnitude_loads {
            let moment = model.load(load).kind.magnitude_is_moment();
            col_s.push(if moment { f * l } else { f });
        }
        let stiffest = k
            .inst
            .loads
            .iter()
            .filter_map(crate::elements::load::Load::elastic_stiffness)
            .fold(0.0f64, f64::max);
        let force_floor = (ELASTIC_BALANCE_FLOOR * stiffest * l / f).max(1.0);
        Saddle {
            force_floor,
            spare: RefCell::default(),
            memo: RefCell::default(),
            k,
            terms,
            known,
            np,
            nc,
            nu,
            row_w,
            col_s,
            angle,
        }
    }

    /// Number of unknowns (and of equations, when the problem is well posed).
    pub(crate) fn len(&self) -> usize {
        self.np + self.nc + self.nu
    }

    /// Number of pose unknowns (the first ones, before the multipliers).
    pub(crate) fn positions(&self) -> usize {
        self.np
    }

    /// Number of equations.
    pub(crate) fn equations(&self) -> usize {
        self.np + self.nc + self.known.len()
    }

    /// The scaled unknowns x̃ for (p, λ, u).
    pub(crate) fn scaled(&self, p: &[f64], lambda: &[f64], u: &[f64]) -> DVector<f64> {
        let x = p.iter().chain(lambda).chain(u);
        DVector::from_iterator(self.len(), x.zip(&self.col_s).map(|(v, s)| v / s))
    }

    /// (p, λ, u) from the scaled unknowns (all [`Saddle::len`] of them).
    pub(crate) fn split(&self, xs: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        // each part unscaled on its own: no copy of the whole vector first
        let part = |from: usize, to: usize| -> Vec<f64> {
            let s = &self.col_s[from..to];
            xs[from..to].iter().zip(s).map(|(v, s)| v * s).collect()
        };
        let (np, nc) = (self.np, self.nc);
        (part(0, np), part(np, np + nc), part(np + nc, xs.len()))
    }

    /// The unweighted residual, the elastic members' forces in it or not.
    fn residual_of(&self, p: &[f64], lambda: &[f64], u: &[f64], elastic: bool) -> Vec<f64> {
        let k = self.k;
        let g = k.layout();
        let mut out = vec![0.0; self.equations()];
        let mut grad = SparseGrad(Vec::with_capacity(8));
        let mut trig = Vec::new();
        g.trig_into(p, &mut trig);
        // the closed-form derivatives are appended to the memo as they are evaluated; with
        // every load in, the Jacobian at this point takes them from there
        let mut memo = self.memo.borrow_mut();
        memo.start(p, u);
        let Memo { rows, terms, .. } = &mut *memo;
        for t in self.terms {
            if !elastic && k.model.load(t.load).kind.is_elastic_link() {
                terms.close(false);
                continue;
            }
            // the Jacobian needs a load's second derivative only: its force goes to `grad`
            grad.0.clear();
            let h = Some(&mut terms.hess);
            let closed = virtual_work::fixed_term_force(k, t, (p, u), &trig, &mut grad, h);
            if !closed {
                virtual_work::term_force_sparse_into(k, t, p, u, &mut grad);
            }
            for &(c, v) in &grad.0 {
                out[c] += v;
            }
            terms.close(closed);
        }
        for (r, cr) in k.constraints.iter().enumerate() {
            let (g0, _) = rows.next();
            let (rg, rh) = (&mut rows.grad, Some(&mut rows.hess));
            let got = cr.row.linear_eval(g, p, &trig, rg, rh);
            let closed = got.is_some();
            let (value, entries) = match got {
                Some(v) => (v, &rows.grad.0[g0..]),
                None => {
                    cr.row.grad_sparse_into(g, p, &mut grad);
                    (cr.row.value(g, p), &grad.0[..])
                }
            };
            out[self.np + r] = value;
            for &(c, v) in entries {
                out[c] += lambda[r] * v;
            }
            rows.close(closed);
        }
        memo.valid = elastic;
        for (i, &(c, q)) in self.known.iter().enumerate() {
            out[self.np + self.nc + i] = k.coords[c].value(g, p) - q;
        }
        out
    }

    /// The Jacobian at (p, λ, u), each entry weighted as it is added (its row's weight times its
    /// column's scale: the dimensionless Jacobian in the scaled unknowns, without a second pass
    /// over the entries). Its triplets come in the same order at every call (the
    /// factorizations keep their analysis of the pattern), every position's diagonal included.
    fn jacobian_weighted(&self, p: &[f64], lambda: &[f64], u: &[f64]) -> Triplets {
        let k = self.k;
        let g = k.layout();
        let (np, nc) = (self.np, self.nc);
        let n = self.len();
        let cap = 48 * (nc + self.terms.len()) + np + 8;
        let mut t = Weighted {
            t: Triplets::reusing(self.equations(), n, cap, self.spare.take()),
            rows: &self.row_w,
            cols: &self.col_s,
        };
        for c in 0..np {
            t.push(c, c, 0.0);
        }
        let mut pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
        let mut ud: Vec<Dual64> = u.iter().map(|&v| Dual64::from(v)).collect();
        let mut cols: Vec<usize> = Vec::with_capacity(8);
        let mut grad = SparseGrad(Vec::with_capacity(8));
        let mut dgrad = SparseGrad(Vec::with_capacity(8));
        let mut hess = SparseGrad(Vec::with_capacity(4));
        // the rows and loads in closed form as the last residual found them, when it was
        // evaluated here; the others (and all of them elsewhere) are evaluated
        let memo = self.memo.borrow();
        let memo = memo.holds(p, u).then_some(&*memo);
        let mut trig = Vec::new();
        if !memo.is_some_and(|m| m.rows.all() && m.terms.all()) {
            g.trig_into(p, &mut trig);
        }
        // the columns an element's gradient depends on: its angles, and its positions where it
        // is curved in them (the second derivative in a position is zero otherwise)
        let angle = &self.angle;
        let distinct = |cols: &mut Vec<usize>, entries: &[(usize, f64)], positions: bool| {
            cols.clear();
            cols.extend(
                entries
                    .iter()
                    .map(|e| e.0)
                    .filter(|&c| positions || angle[c]),
            );
            cols.sort_unstable();
            cols.dedup();
        };
        for (r, cr) in k.constraints.iter().enumerate() {
            // the gradient, and the diagonal second derivative where in closed form
            let (row_grad, row_hess) = match memo.and_then(|m| m.rows.get(r)) {
                Some((rg, rh)) => (rg, Some(rh)),
                None => {
                    grad.0.clear();
                    hess.0.clear();
                    let closed = cr
                        .row
                        .linear_eval(g, p, &trig, &mut grad, Some(&mut hess))
                        .is_some();
                    if !closed {
                        cr.row.grad_sparse_into(g, p, &mut grad);
                    }
                    (&grad.0[..], closed.then_some(&hess.0[..]))
                }
            };
            for &(c, v) in row_grad {
                t.push(np + r, c, v);
                t.push(c, np + r, v);
            }
            if let Some(h) = row_hess {
                for &(c, v) in h {
                    t.push(c, c, lambda[r] * v);
                }
                continue;
            }
            distinct(&mut cols, &grad.0, cr.row.curved_in_positions());
            for &c in &cols {
                pd[c].eps = 1.0;
                cr.row.grad_sparse_into(g, &pd, &mut dgrad);
                for &(c2, dv) in &dgrad.0 {
                    t.push(c2, c, lambda[r] * dv.eps);
                }
                pd[c].eps = 0.0;
            }
        }
        for (i, term) in self.terms.iter().enumerate() {
            let fixed = match memo.and_then(|m| m.terms.get(i)) {
                Some((_, h)) => Some(h),
                None => {
                    grad.0.clear();
                    hess.0.clear();
                    let h = Some(&mut hess);
                    virtual_work::fixed_term_force(k, term, (p, u), &trig, &mut grad, h)
                        .then_some(&hess.0[..])
                }
            };
            if let Some(h) = fixed {
                for &(c, v) in h {
                    t.push(c, c, v);
                }
            } else {
                virtual_work::term_force_sparse_into(k, term, p, u, &mut grad);
                let moves = k.inst.load(term.load).moves_with_positions();
                distinct(&mut cols, &grad.0, moves);
                for &c in &cols {
                    pd[c].eps = 1.0;
                    virtual_work::term_force_sparse_into(k, term, &pd, &ud, &mut dgrad);
                    for &(c2, dv) in &dgrad.0 {
                        t.push(c2, c, dv.eps);
                    }
                    pd[c].eps = 0.0;
                }
            }
            if let Some(m) = k.model.load(term.load).unknown {
                ud[m].eps = 1.0;
                virtual_work::term_force_sparse_into(k, term, &pd, &ud, &mut dgrad);
                for &(c2, dv) in &dgrad.0 {
                    t.push(c2, np + nc + m, dv.eps);
                }
                ud[m].eps = 0.0;
            }
        }
        for (i, &(c, _)) in self.known.iter().enumerate() {
            k.coords[c].grad_sparse_into(g, p, &mut grad);
            for &(col, v) in &grad.0 {
                t.push(np + nc + i, col, v);
            }
        }
        t.t
    }

    /// The weighted (dimensionless) Jacobian in the scaled unknowns.
    pub(crate) fn scaled_jacobian(&self, xs: &[f64]) -> Triplets {
        let (p, lambda, u) = self.split(xs);
        self.jacobian_weighted(&p, &lambda, &u)
    }

    /// The weighted residual at the scaled unknowns.
    pub(crate) fn scaled_residual(&self, xs: &[f64]) -> Vec<f64> {
        self.scaled_residual_of(xs, true)
    }

    /// The weighted residual at the scaled unknowns without the elastic members' forces (the
    /// loads on a stress-free shape).
    pub(crate) fn scaled_residual_without_elastic(&self, xs: &[f64]) -> Vec<f64> {
        self.scaled_residual_of(xs, false)
    }

    fn scaled_residual_of(&self, xs: &[f64], elastic: bool) -> Vec<f64> {
        let (p, lambda, u) = self.split(xs);
        let mut r = self.residual_of(&p, &lambda, &u, elastic);
        for (v, w) in r.iter_mut().zip(&self.row_w) {
            *v *= w;
        }
        r
    }

    /// The starting point at the poses p: the multipliers and magnitudes that balance the loads
    /// best there (sparse least squares), or zeros when that fails. Without unknown magnitudes
    /// or known coordinates the least squares go through `linear`, the Newton steps' solve, on
    /// the Jacobian's own pattern (its position block replaced by I), so they share its
    /// analysis.
    pub(crate) fn start(&self, p: &[f64], linear: &mut SaddleSolve) -> DVector<f64> {
        let zeros_l = vec![0.0; self.nc];
        let zeros_u = vec![0.0; self.nu];
        let x0 = self.scaled(p, &zeros_l, &zeros_u);
        let r = self.scaled_residual(x0.as_slice());
        let np = self.np;
        let mut x = x0;
        if self.nu == 0 && self.known.is_empty() && self.nc == np {
            // a rigid structure: Bᵀλ = −g is square, one sparse LU (Newton then has nothing
            // left to do where the joints already hold); B from the rows' gradients alone,
            // scaled as the Jacobian is
            let g = self.k.layout();
            let mut grad = SparseGrad(Vec::with_capacity(8));
            let mut a = Triplets::new(np, np, 6 * self.nc);
            for (row, cr) in self.k.constraints.iter().enumerate() {
                cr.row.grad_sparse_into(g, p, &mut grad);
                for &(c, v) in &grad.0 {
                    a.push(c, row, v * self.row_w[c] * self.col_s[np + row]);
                }
            }
            let rhs: Vec<f64> = r[..np].iter().map(|v| -v).collect();
            let sol = self
                .k
                .model
                .kept
                .rigid_start
                .lend(Default::default(), |lu| {
                    lu.factor(&a).and_then(|f| f.solve(&rhs))
                });
            if let Some(sol) = sol {
                x.as_mut_slice()[np..].copy_from_slice(&sol);
                return x;
            }
        }
        let mut j = self.scaled_jacobian(x.as_slice());
        if self.nu == 0 && self.known.is_empty() {
            // [[I, Bᵀ], [B, 0]] [y; λ] = [−g; 0]: λ minimizes |g + Bᵀλ|; the Jacobian becomes
            // that matrix in place, and its storage serves the Newton steps' first Jacobian
            j.map_values(|row, col, v| match (row < np, col < np) {
                (true, true) => f64::from(u8::from(row == col)),
                _ => v,
            });
            let mut rhs: Vec<f64> = r[..np].iter().map(|v| -v).collect();
            rhs.resize(j.nrows(), 0.0);
            if let Some(sol) = linear.least_squares(&j, &rhs) {
                x.as_mut_slice()[np..].copy_from_slice(&sol[np..]);
            }
            self.spare.replace(j.into_storage());
            return x;
        }
        let mut a = Triplets::new(np, self.nc + self.nu, 8 * self.nc);
        for (row, col, v) in j.entries() {
            if row < np && col >= np {
                a.push(row, col - np, v);
            }
        }
        self.spare.replace(j.into_storage());
        let rhs: Vec<f64> = r[..np].iter().map(|v| -v).collect();
        let (group, ngroups) = self.groups();
        if let Some(sol) =
            crate::sparse::least_squares(&a, &rhs, group, ngroups, Some(&self.k.model.kept.start))
        {
            for (i, v) in sol.into_iter().enumerate() {
                x[np + i] = v;
            }
        }
        x
    }

    /// The leading block [[K, Bᵀ], [B, 0]] of the dimensionless Jacobian at the scaled
    /// unknowns (positions and multipliers; loads held at their values), K = ∂(g + Φ_pᵀλ)/∂p:
    /// the matrix whose inertia says whether the equilibrium is stable. Scaling is a
    /// congruence here (w_i = s_i/(F·L) on the position block, positive weights on the rows
    /// of B), so the inertia is the unscaled matrix's.
    pub(crate) fn saddle_block(&self, xs: &[f64]) -> Triplets {
        let j = self.scaled_jacobian(xs);
        let m = self.np + self.nc;
        if j.nrows() == m && j.ncols() == m {
            // no border: the Jacobian is the block
            return j;
        }
        let mut out = Triplets::new(m, m, j.len());
        for (r, c, v) in j.entries() {
            if r < m && c < m {
                out.push(r, c, v);
            }
        }
        out
    }

    /// The group (body) of each position column, and the number of bodies.
    pub(crate) fn groups(&self) -> (Vec<usize>, usize) {
        let model = self.k.model;
        let mut group = vec![0; self.np];
        for (b, body) in model.bodies.iter().enumerate() {
            for g in group.iter_mut().skip(body.offset).take(body.dim()) {
                *g = b;
            }
        }
        (group, model.bodies.len())
    }

    /// The cost of the weighted residual `r` at the scaled unknowns `xs`: the force balance
    /// relative to the largest force in the system (a load or a reaction), the joints and
    /// coordinates relative to the length scale.
    pub(crate) fn cost_of(&self, xs: &[f64], r: &[f64]) -> f64 {
        let forces = xs[self.np..]
            .iter()
            .fold(self.force_floor, |a, v| a.max(v.abs()));
        let balance = r[..self.np].iter().fold(0.0f64, |a, v| a.max(v.abs())) / forces;
        let rest = r[self.np..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let c = balance.max(rest);
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    }

    /// The number of constraint rows.
    pub(crate) fn constraint_rows(&self) -> usize {
        self.nc
    }

    /// How many rows and columns border the saddle block in the Newton steps' matrix: one per
    /// unknown magnitude (its column) and known coordinate (its row), when they are as many.
    pub(crate) fn border(&self) -> usize {
        if self.nu == self.known.len() {
            self.nu
        } else {
            0
        }
    }
}

impl Operator for Saddle<'_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, x: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        Ok(DVector::from_vec(self.scaled_residual(x.as_slice())))
    }
}

impl Jacobian for Saddle<'_, '_> {
    type Param = DVector<f64>;
    type Jacobian = Triplets;
    fn jacobian(&self, x: &Self::Param) -> Result<Triplets, argmin::core::Error> {
        Ok(self.scaled_jacobian(x.as_slice()))
    }
}

impl CostFunction for Saddle<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    /// The force balance relative to the largest force in the system (a load or a reaction),
    /// the joints and coordinates relative to the length scale.
    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        let r = self.scaled_residual(x.as_slice());
        Ok(self.cost_of(x.as_slice(), &r))
    }
}

impl ScaledResidual for Saddle<'_, '_> {
    fn cost_from_residual(&self, x: &DVector<f64>, r: &DVector<f64>) -> Option<f64> {
        Some(self.cost_of(x.as_slice(), r.as_slice()))
    }

    fn step_limits(&self) -> DVector<f64> {
        let mut lim = DVector::from_element(self.len(), f64::INFINITY);
        for (i, &a) in self.angle.iter().enumerate() {
            lim[i] = if a {
                STEP_LIMIT_ANGLE
            } else {
                STEP_LIMIT_LENGTH
            };
        }
        lim
    }

    fn recycle(&self, jac: &mut dyn std::any::Any) {
        if let Some(t) = jac.downcast_mut::<Triplets>() {
            self.spare.replace(std::mem::take(t).into_storage());
        }
    }

    fn singular(&self) -> &'static str {
        "the equilibrium equations in maximal coordinates are singular here (a singular position, redundant joints, or a neutral equilibrium)"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Problem;

    /// Every bundled problem plus a spring and a tether on a pendulum (loads whose force moves
    /// with the positions).
    fn problem_texts() -> Vec<String> {
        let dir = format!("{}/problems", env!("CARGO_MANIFEST_DIR"));
        let mut texts: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
            .collect();
        texts.push(
            r#"{"bodies": [{"name": "rod", "type": "bar", "length": 2, "guess": {"angle": -1.2}},
                           {"name": "bob", "type": "particle", "guess": {"x": 1.5, "y": -1.9}}],
                "joints": [{"name": "O", "type": "pivot", "point": "rod.start", "at": [0, 0]},
                           {"name": "L", "type": "link", "points": ["rod.end", "bob"], "length": 0.7}],
                "loads": [{"name": "s", "type": "spring", "points": ["rod.center", [1, 1]], "stiffness": 30, "rest_length": 0.4},
                          {"name": "T", "type": "tether", "point": "bob", "anchor": [-2, 0.5], "tension": 7},
                          {"name": "P", "type": "force", "point": "bob", "vector": [3, -2]}],
                "coordinates": [{"name": "a", "type": "angle", "body": "rod", "guess": -1.2},
                                {"name": "b", "type": "x", "point": "bob", "value": 1.5}],
                "unknowns": ["a"]}"#
                .to_string(),
        );
        texts
    }

    /// The scaled unknowns at `sys`'s guess moved off the answer, multipliers drawn.
    fn wiggled(sys: &Saddle, p0: &[f64], shift: f64) -> Vec<f64> {
        (0..sys.len())
            .map(|i| {
                let wiggle = 0.05 * ((i as f64) * 1.7 + shift).sin();
                if i < p0.len() {
                    p0[i] / sys.col_s[i] + wiggle
                } else {
                    0.3 + wiggle
                }
            })
            .collect()
    }

    /// Each problem of [`problem_texts`] with its system, at its guess.
    fn each_system(mut f: impl FnMut(&Saddle, &[f64], &str)) -> usize {
        let texts = problem_texts();
        for text in &texts {
            let problem = Problem::from_json(text).unwrap();
            let model = problem.model();
            let inst = model
                .instantiate(&problem.parameter_values().unwrap())
                .unwrap();
            let k = Kinematics::new(model, &inst);
            let terms = virtual_work::terms(&k);
            let p0 = k.initial_guess();
            let sys = Saddle::new(&k, &terms, &inst.coords, 10.0);
            f(&sys, &p0, text);
        }
        texts.len()
    }

    /// The Jacobian taken where the residual was just evaluated (its closed-form rows and
    /// loads from the residual's memo) is the one evaluated afresh, entry for entry and bit for
    /// bit; a residual elsewhere, or one without the elastic members, leaves nothing that a
    /// Jacobian at another point would use.
    #[test]
    fn the_jacobian_after_a_residual_at_its_point_is_the_one_evaluated_afresh() {
        let bits = |t: &Triplets| -> Vec<(usize, usize, u64)> {
            t.entries().map(|(r, c, v)| (r, c, v.to_bits())).collect()
        };
        let mut hits = 0;
        let checked = each_system(|sys, p0, text| {
            let (x, y) = (wiggled(sys, p0, 0.0), wiggled(sys, p0, 0.4));
            let fresh = bits(&sys.scaled_jacobian(&x));
            sys.scaled_residual(&x);
            let (p, _, u) = sys.split(&x);
            hits += usize::from(sys.memo.borrow().holds(&p, &u));
            assert_eq!(bits(&sys.scaled_jacobian(&x)), fresh, "{text}");
            sys.scaled_residual(&y);
            assert_eq!(bits(&sys.scaled_jacobian(&x)), fresh, "{text}");
            sys.scaled_residual_without_elastic(&x);
            assert!(!sys.memo.borrow().holds(&p, &u));
            assert_eq!(bits(&sys.scaled_jacobian(&x)), fresh, "{text}");
        });
        assert!(checked >= 9 && hits == checked, "{hits} of {checked}");
    }

    /// Every problem of [`problem_texts`], each at its guess moved off the answer with
    /// multipliers drawn: the assembled Jacobian against central differences of the residual,
    /// entry by entry.
    #[test]
    fn the_sparse_jacobian_is_the_derivative_of_the_residual() {
        let checked = each_system(|sys, p0, text| {
            let n = sys.len();
            let x = wiggled(sys, p0, 0.0);
            let j = sys.scaled_jacobian(&x);
            let mut dense = vec![vec![0.0; n]; sys.equations()];
            for (r, c, v) in j.entries() {
                dense[r][c] += v;
            }
            for c in 0..n {
                let h = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[c] += h;
                xm[c] -= h;
                let (rp, rm) = (sys.scaled_residual(&xp), sys.scaled_residual(&xm));
                for r in 0..sys.equations() {
                    let fd = (rp[r] - rm[r]) / (2.0 * h);
                    assert!(
                        (fd - dense[r][c]).abs() <= 1e-6 * (1.0 + fd.abs()),
                        "∂r{r}/∂x{c}: assembled {}, central difference {fd}\n{text}",
                        dense[r][c]
                    );
                }
            }
        });
        assert!(checked >= 9, "{checked} problems checked");
    }
}
