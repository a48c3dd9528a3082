//! Saddle-point systems J = [[K, Bᵀ], [B, 0]] (K symmetric) by our L D Lᵀ: the engine's Newton
//! steps when the loads are conservative and no unknown magnitude or known coordinate breaks
//! the symmetry, and the inertia that stability is read from.
//!
//! J is factorized through J_ρ = [[K + ρ BᵀB, Bᵀ], [B, 0]] = Tᵀ J T with T = [[I, 0],
//! [ρB/2, I]]: the same inertia for every ρ (Sylvester). Near a stable equilibrium ρ < 0 makes
//! K + ρBᵀB negative definite (for least squares, K = I and ρ > 0 positive definite), so the
//! elimination in [`block_order`] (positions first, each row of B after them) needs no
//! pivoting. J x = b is x = T J_ρ⁻¹ Tᵀ b, refined once against J; where
//! the refined solution does not hold (a pivot lost to round-off at an unstable equilibrium),
//! faer's LU solves instead.
//!
//! A Newton matrix bordered by unknown magnitudes and known coordinates,
//!
//! ```text
//!   [ J  E ]    J the symmetric saddle block, E the magnitudes' columns (∂g/∂u),
//!   [ F  0 ]    F the known coordinates' rows (s_p), as many as E has columns,
//! ```
//!
//! is solved through J's L D Lᵀ and the small Schur complement F J⁻¹ E (one solve with J per
//! column of E): x = J⁻¹(b₁ − E u), F J⁻¹ E u = F J⁻¹ b₁ − b₂. Checked against the whole matrix
//! like the plain solve, and left to the LU where that does not hold.

use super::ldlt::{group_order, Inertia, Ldlt, RowsAfter};
use super::lu::{PatternKey, SparseLu, Triplets};
use super::order::Grouped;
use crate::solver::LinearSolve;
use nalgebra::{DMatrix, DVector};

/// The Newton steps' linear solve of the sparse engine.
#[derive(Debug, Clone)]
pub(crate) struct SaddleSolve {
    /// The size of the position block.
    np: usize,
    /// The group (body) of each position.
    group: Vec<usize>,
    ngroups: usize,
    /// The sign of the ρBᵀB term.
    sign: f64,
    /// Whether every matrix solved is symmetric by construction (least squares), so that the
    /// analysis need not test it.
    symmetric: bool,
    /// The relative residual at which a solve keeps its first solution without refinement.
    accept: f64,
    /// The number of trailing rows and columns that border the saddle block (0: none).
    border: usize,
    /// What is known about the last pattern seen.
    plan: Option<Plan>,
    lu: SparseLu,
    /// What the last [`LinearSolve::solve`] left to solve with again, while no other
    /// factorization has overwritten it: what [`LinearSolve::resolve`] solves with.
    kept: Option<Kept>,
}

/// A factorization kept for [`LinearSolve::resolve`].
#[derive(Debug, Clone)]
enum Kept {
    /// The L D Lᵀ of J_ρ: its ρ.
    Plain(f64),
    /// A bordered matrix's: its saddle block's (in the plan's L D Lᵀ), with what the border
    /// adds.
    Bordered(Box<KeptBorder>),
}

/// A bordered matrix's solve [[J, E], [F, 0]]: the saddle block's values and ρ (its L D Lᵀ in
/// the plan), J⁻¹E column by column, and the LU of the Schur complement F J⁻¹E.
#[derive(Debug, Clone)]
struct KeptBorder {
    lead: Vec<f64>,
    rho: f64,
    inv_e: Vec<Vec<f64>>,
    schur: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

/// A saddle-point pattern, analyzed once: J's triplet positions, where B's entries are among
/// them, and (when J is symmetric) the L D Lᵀ analysis of J_ρ, whose entries are J's followed
/// by ρ·b_i·b_j for every pair of entries (i, j) of each row of B.
#[derive(Debug, Clone)]
struct Plan {
    /// J's entries' positions, in order.
    key: PatternKey,
    /// Per row of B: (column, index among J's entries) of its entries.
    brows: Grouped<(usize, usize)>,
    /// Indices among J's entries of the position block's diagonal.
    diag: Vec<usize>,
    /// The L D Lᵀ analysis of J_ρ; `None` when J is not symmetric (or not of the saddle form).
    ldlt: Option<Ldlt>,
    /// Where the matrix is bordered: which of its entries make the saddle block (whose indices
    /// `brows` and `diag` count), and the border's.
    border: Option<Border>,
}

/// A bordered matrix's parts: the saddle block's entries, and the border's columns and rows.
#[derive(Debug, Clone)]
struct Border {
    /// The index among the matrix's entries of each of the saddle block's, in order.
    lead: Vec<usize>,
    /// The saddle block's entries' positions, in order (those of `lead`).
    lead_key: PatternKey,
    /// Per border column: (row, index among the matrix's entries) of its entries.
    cols: Grouped<(usize, usize)>,
    /// Per border row: (column, index among the matrix's entries) of its entries.
    rows: Grouped<(usize, usize)>,
}

impl Plan {
    /// A plan for the LU alone: `jac`'s pattern is not of the (symmetric, bordered) saddle form.
    fn lu_only(jac: &Triplets) -> Plan {
        Plan {
            brows: Grouped::new(0, std::iter::empty()),
            diag: Vec::new(),
            ldlt: None,
            border: None,
            key: jac.pattern(),
        }
    }

    fn matches(&self, jac: &Triplets) -> bool {
        jac.has_pattern(&self.key)
    }
}

impl SaddleSolve {
    /// For `np` positions grouped by `group` into `ngroups` groups, K near an equilibrium
    /// (J_ρ = [[K − ρBᵀB, Bᵀ], [B, 0]]: negative definite first block where it is stable).
    pub(crate) fn new(np: usize, group: Vec<usize>, ngroups: usize) -> Self {
        SaddleSolve {
            np,
            group,
            ngroups,
            sign: -1.0,
            symmetric: false,
            accept: ALREADY_REFINED,
            border: 0,
            plan: None,
            lu: SparseLu::default(),
            kept: None,
        }
    }

    /// The same solve for Newton steps: the first solution is kept when its relative residual
    /// is at most `residual` ([`crate::tolerances::NEWTON_STEP_RESIDUAL`]), where the default
    /// refines unless it is at round-off already. A solve whose answer is reported (the
    /// small-displacement answer, a least-squares fit) keeps the default.
    pub(crate) fn inexact(self, residual: f64) -> Self {
        SaddleSolve {
            accept: residual.max(ALREADY_REFINED),
            ..self
        }
    }

    /// The same solve for matrices whose last `n` rows (known coordinates) and columns (unknown
    /// magnitudes) border the saddle block: solved through the block's L D Lᵀ where it is
    /// symmetric ([`SaddleSolve`]'s module text).
    pub(crate) fn bordered(self, n: usize) -> Self {
        SaddleSolve { border: n, ..self }
    }

    /// For a positive definite K (least squares, K = I): J_ρ = [[K + ρBᵀB, Bᵀ], [B, 0]]; every
    /// matrix given is symmetric (the caller builds it so).
    pub(crate) fn positive(np: usize, group: Vec<usize>, ngroups: usize) -> Self {
        SaddleSolve {
            sign: 1.0,
            symmetric: true,
            ..SaddleSolve::new(np, group, ngroups)
        }
    }

    /// Whether this solve was made for the same positions, groups and kind of matrix as
    /// `other`, so that it can stand in for it (its analysis kept: [`super::kept`]).
    pub(crate) fn same_kind(&self, other: &SaddleSolve) -> bool {
        self.np == other.np
            && self.ngroups == other.ngroups
            && self.sign.to_bits() == other.sign.to_bits()
            && self.symmetric == other.symmetric
            && self.accept.to_bits() == other.accept.to_bits()
            && self.border == other.border
            && self.group == other.group
    }

    /// The sparse LU this solve keeps (its pattern kept between calls), for a square system
    /// solved beside it (least squares where A is square).
    pub(crate) fn square_lu(&mut self) -> &mut SparseLu {
        &mut self.lu
    }

    /// Whether a pattern has been analyzed (for tests of what is kept).
    #[cfg(test)]
    pub(crate) fn analyzed(&self) -> bool {
        self.plan.is_some()
    }

    /// Frees the numbers of the last factorization, keeping the
    /// analysis (what a problem keeps between solves: [`super::kept`]).
    pub(crate) fn shed(&mut self) {
        if let Some(ldlt) = self.plan.as_mut().and_then(|p| p.ldlt.as_mut()) {
            ldlt.shed();
        }
    }

    /// Analyzes `jac`'s pattern as the first solve of it would, without factorizing: the
    /// analysis made ahead ([`super::analyze_least_squares`]).
    pub(crate) fn analyze_only(&mut self, jac: &Triplets) {
        // the plan stays in self; a pattern it cannot use leaves the LU to the solve
        let _ = self.plan(jac);
    }

    /// The plan of `jac`'s pattern: the last one when it matches, else a new analysis.
    fn plan(&mut self, jac: &Triplets) -> Option<&Plan> {
        if !self.plan.as_ref().is_some_and(|p| p.matches(jac)) {
            self.plan = Some(self.analyze(jac));
        }
        self.plan.as_ref()
    }

    /// Analyzes `jac`'s pattern.
    fn analyze(&self, jac: &Triplets) -> Plan {
        let (n, np) = (jac.nrows(), self.np);
        let positions: Vec<(usize, usize)> = jac.entries().map(|(r, c, _)| (r, c)).collect();
        let saddle =
            jac.ncols() == n && n >= np && positions.iter().all(|&(r, c)| r < np || c < np);
        if !saddle {
            return Plan::lu_only(jac);
        }
        if self.border > 0 {
            return self.analyze_bordered(jac, positions);
        }
        let brows = Grouped::new(
            n - np,
            positions
                .iter()
                .enumerate()
                .filter(|(_, &(r, _))| r >= np)
                .map(|(i, &(r, c))| (r - np, (c, i))),
        );
        let diag = positions
            .iter()
            .enumerate()
            .filter(|(_, &(r, c))| r < np && r == c)
            .map(|(i, _)| i)
            .collect();
        let mut plan = Plan {
            brows,
            diag,
            ldlt: None,
            border: None,
            key: jac.pattern(),
        };
        if !self.symmetric && !is_symmetric(jac) {
            return plan;
        }
        // the group graph from K's own entries (the ρBᵀB pairs join what each row of B joins);
        // where eliminating each row of B after the last group it touches would fill in past
        // the budget (a hub joined to many bodies), after the first
        let edges = positions
            .iter()
            .copied()
            .filter(|&(r, c)| r < np && c < np && r != c);
        let cliques = (&plan.brows, |(c, _): (usize, usize)| c);
        plan.ldlt = group_order(&self.group, self.ngroups, edges, cliques).and_then(|groups| {
            [RowsAfter::Last, RowsAfter::First]
                .into_iter()
                .find_map(|after| {
                    let (order, starts) = groups.blocks(&self.group, cliques, after)?;
                    // J's entries, then each row of B's clique (the ρBᵀB pairs)
                    Ldlt::analyze_positions(n, &positions, cliques, &order, &starts)
                })
        });
        plan
    }

    /// Analyzes a bordered `jac` (its `positions`): the saddle block as a matrix of its own,
    /// and where the border's entries are. Without the bordered form (an entry joining the
    /// border to itself or to the multipliers), a plan for the LU alone.
    fn analyze_bordered(&self, jac: &Triplets, positions: Vec<(usize, usize)>) -> Plan {
        let n = jac.nrows();
        let lead_n = n.saturating_sub(self.border);
        let np = self.np;
        let bordered = lead_n >= np
            && positions.iter().all(|&(r, c)| {
                (r < lead_n && c < lead_n) || (r < np && c >= lead_n) || (r >= lead_n && c < np)
            });
        if !bordered {
            return Plan::lu_only(jac);
        }
        let lead: Vec<usize> = (0..positions.len())
            .filter(|&i| positions[i].0 < lead_n && positions[i].1 < lead_n)
            .collect();
        let mut block = Triplets::new(lead_n, lead_n, lead.len());
        for (r, c, v) in jac.entries() {
            if r < lead_n && c < lead_n {
                block.push(r, c, v);
            }
        }
        // the border's lines (columns or rows): (line, (the other index, entry index))
        let lines = |key: fn(&(usize, usize)) -> (usize, usize)| {
            Grouped::new(
                self.border,
                positions.iter().enumerate().filter_map(|(i, p)| {
                    let (line, other) = key(p);
                    (line >= lead_n).then(|| (line - lead_n, (other, i)))
                }),
            )
        };
        let cols = lines(|&(r, c)| (c, r));
        let rows = lines(|&(r, c)| (r, c));
        let inner = SaddleSolve {
            border: 0,
            plan: None,
            lu: SparseLu::default(),
            kept: None,
            group: self.group.clone(),
            ..*self
        };
        let lead_plan = inner.analyze(&block);
        if lead_plan.ldlt.is_none() {
            return Plan::lu_only(jac);
        }
        Plan {
            key: jac.pattern(),
            border: Some(Border {
                lead,
                lead_key: lead_plan.key,
                cols,
                rows,
            }),
            ..lead_plan
        }
    }

    /// Factorizes J_ρ for the pattern last planned (its saddle block's, where it is bordered),
    /// whose entries' values are `j` (in order), with ρ = `rho_factor` × its diagonal's size
    /// (signed) and returns ρ and J's inertia; `None` without a symmetric saddle pattern or
    /// when it breaks down. The caller has planned the matrix ([`SaddleSolve::plan`]: one
    /// comparison of its pattern per matrix, not per factorization).
    fn factor_planned(
        &mut self,
        j: &[f64],
        rho_factor: f64,
        zero_tol: f64,
    ) -> Option<(f64, Inertia)> {
        let sign = self.sign;
        // the factorization is overwritten (or left broken): nothing may solve with it again
        self.kept = None;
        let plan = self.plan.as_mut()?;
        let ldlt = plan.ldlt.as_mut()?;
        let diag = plan.diag.iter().fold(0.0f64, |a, &i| a.max(j[i].abs()));
        let rho = diag.max(1.0) * rho_factor * sign;
        // J's entries, and ρ·b_i·b_j for every pair of entries of each row of B
        let cliques = (&plan.brows, |(_, k): (usize, usize)| j[k]);
        let inertia = ldlt.factor_cliques(j, cliques, rho, zero_tol)?;
        Some((rho, inertia))
    }

    /// The inertia of the saddle-point matrix `jac` (its loads held), or `None` when it is not
    /// of the symmetric saddle form or the factorization breaks down.
    pub(crate) fn inertia(&mut self, jac: &Triplets, zero_tol: f64) -> Option<Inertia> {
        // a pivot can vanish by coincidence where K is indefinite: another ρ changes the
        // pivots, not the count
        self.plan(jac)?;
        let j = jac.values();
        [1.0, 10.0, 0.1, 100.0]
            .iter()
            .find_map(|&f| self.factor_planned(j, f, zero_tol).map(|(_, i)| i))
    }

    /// The inertia of `block` where this solve's last analysis has it: the Newton matrix
    /// itself, or the saddle block of a bordered one (the same entries in the same order).
    /// `Some` of what [`SaddleSolve::inertia`] gives; `None` where the analysis is of another
    /// pattern (nothing is changed).
    pub(crate) fn inertia_of_block(
        &mut self,
        block: &Triplets,
        zero_tol: f64,
    ) -> Option<Option<Inertia>> {
        let plan = self.plan.as_ref()?;
        plan.ldlt.as_ref()?;
        let same = match &plan.border {
            Some(border) => block.has_pattern(&border.lead_key),
            None => plan.matches(block),
        };
        if !same {
            return None;
        }
        let j = block.values();
        Some(
            [1.0, 10.0, 0.1, 100.0]
                .iter()
                .find_map(|&f| self.factor_planned(j, f, zero_tol).map(|(_, i)| i)),
        )
    }

    /// The solution of the symmetric saddle-point system `m` x = b whose first block is
    /// positive definite (least squares: I), on the pattern this solve has analyzed.
    pub(crate) fn least_squares(&mut self, m: &Triplets, b: &[f64]) -> Option<Vec<f64>> {
        let sign = std::mem::replace(&mut self.sign, 1.0);
        let x = self.solve(m, &DVector::from_column_slice(b));
        self.sign = sign;
        x.map(|x| x.as_slice().to_vec())
    }

    /// x = T J_ρ⁻¹ Tᵀ b with the factorization of J_ρ (ρ as factorized), J's entry values
    /// `values`.
    fn ldlt_solve(&self, values: &[f64], rho: f64, b: &[f64]) -> Option<Vec<f64>> {
        let plan = self.plan.as_ref()?;
        let np = self.np;
        let half = 0.5 * rho;
        let mut tb = b.to_vec();
        for i in 0..plan.brows.len() {
            let bl = b[np + i];
            for &(c, k) in plan.brows.of(i) {
                tb[c] += half * values[k] * bl;
            }
        }
        let mut y = plan.ldlt.as_ref()?.solve(&tb)?;
        for i in 0..plan.brows.len() {
            y[np + i] += half * row_dot(plan.brows.of(i), values, &y);
        }
        Some(y)
    }

    /// J x = b through J_ρ, refined once unless the residual is at round-off already; `None`
    /// where the factorization breaks down or the refined solution does not hold to 1e-8.
    fn refined(&mut self, jac: &Triplets, b: &[f64]) -> Option<Vec<f64>> {
        self.plan(jac)?;
        let j = jac.values();
        if self.plan.as_ref().is_some_and(|p| p.border.is_some()) {
            return self.bordered_solve(jac, j, b);
        }
        let (rho, _) = self.factor_planned(j, 1.0, 0.0)?;
        let x = refined_once(jac, b, self.accept, |rhs| self.ldlt_solve(j, rho, rhs))?;
        self.kept = Some(Kept::Plain(rho));
        Some(x)
    }

    /// [`SaddleSolve::refined`] for a bordered matrix: the saddle block factorized, the
    /// border's Schur complement formed and solved densely, then checked (and refined once)
    /// against the whole matrix.
    fn bordered_solve(&mut self, jac: &Triplets, j: &[f64], b: &[f64]) -> Option<Vec<f64>> {
        let lead: Vec<f64> = {
            let border = self.plan.as_ref()?.border.as_ref()?;
            border.lead.iter().map(|&k| j[k]).collect()
        };
        // planned by the caller ([`SaddleSolve::refined`])
        let (rho, _) = self.factor_planned(&lead, 1.0, 0.0)?;
        let nb = self.border;
        let n = b.len();
        let m = n.checked_sub(nb)?;
        // J⁻¹E, column by column, and the Schur complement F J⁻¹ E
        let border = self.plan.as_ref()?.border.as_ref()?;
        let mut inv_e = Vec::with_capacity(nb);
        for c in 0..nb {
            let mut e = vec![0.0; m];
            for &(r, k) in border.cols.of(c) {
                e[r] += j[k];
            }
            inv_e.push(self.ldlt_solve(&lead, rho, &e)?);
        }
        let schur = DMatrix::from_fn(nb, nb, |i, c| row_dot(border.rows.of(i), j, &inv_e[c])).lu();
        let kept = KeptBorder {
            lead,
            rho,
            inv_e,
            schur,
        };
        let x = refined_once(jac, b, self.accept, |rhs| self.bordered_once(&kept, j, rhs))?;
        self.kept = Some(Kept::Bordered(Box::new(kept)));
        Some(x)
    }

    /// x with [[J, E], [F, 0]] x = `rhs` by the saddle block's factorization and the border's
    /// Schur complement in `kept`, the bordered matrix's values `j`.
    fn bordered_once(&self, kept: &KeptBorder, j: &[f64], rhs: &[f64]) -> Option<Vec<f64>> {
        let border = self.plan.as_ref()?.border.as_ref()?;
        let nb = kept.inv_e.len();
        let m = rhs.len().checked_sub(nb)?;
        let mut x = self.ldlt_solve(&kept.lead, kept.rho, &rhs[..m])?;
        let f = DVector::from_fn(nb, |i, _| row_dot(border.rows.of(i), j, &x) - rhs[m + i]);
        let u = kept.schur.solve(&f)?;
        for (c, w) in kept.inv_e.iter().enumerate() {
            for (xi, wi) in x.iter_mut().zip(w) {
                *xi -= u[c] * wi;
            }
        }
        x.extend(u.iter());
        Some(x)
    }
}

/// x with `jac` x = b by `solve`, refined once against the residual unless its relative
/// residual is `accept` or less already (at round-off a refinement could not improve on it; a
/// Newton step's next step corrects what this one leaves); `None` where a solve fails or the
/// refined x does not hold to 1e-8.
fn refined_once(
    jac: &Triplets,
    b: &[f64],
    accept: f64,
    solve: impl Fn(&[f64]) -> Option<Vec<f64>>,
) -> Option<Vec<f64>> {
    let mut x = solve(b)?;
    let (r, rel) = residual(jac, &x, b);
    if rel <= accept {
        return Some(x);
    }
    let d = solve(&r)?;
    for (x, d) in x.iter_mut().zip(&d) {
        *x += d;
    }
    (residual(jac, &x, b).1 <= 1e-8).then_some(x)
}

/// Σ v_k x_c over a row's entries (c, k): (column, index among the matrix's values).
fn row_dot(row: &[(usize, usize)], v: &[f64], x: &[f64]) -> f64 {
    row.iter().map(|&(c, k)| v[k] * x[c]).sum()
}

/// A relative residual (max norm) at which the solve is left as it is: 64 ε, where a
/// refinement step only moves round-off.
const ALREADY_REFINED: f64 = 64.0 * f64::EPSILON;

/// Whether J equals its transpose to round-off (a conservative load's stiffness is symmetric;
/// a follower's need not be).
fn is_symmetric(jac: &Triplets) -> bool {
    // Jv against Jᵀv for a fixed vector with distinct entries
    let n = jac.nrows();
    let v: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i * 7919) % 1000) as f64 / 1000.0)
        .collect();
    let mut jv = vec![0.0; n];
    let mut jtv = vec![0.0; n];
    let mut scale: f64 = 0.0;
    for (r, c, x) in jac.entries() {
        jv[r] += x * v[c];
        jtv[c] += x * v[r];
        scale = scale.max(x.abs());
    }
    let diff = jv
        .iter()
        .zip(&jtv)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    diff <= 1e-10 * scale.max(f64::MIN_POSITIVE) * n.max(1) as f64
}

/// The relative residual of x in J x = b (max norm).
fn residual(jac: &Triplets, x: &[f64], b: &[f64]) -> (Vec<f64>, f64) {
    let jx = jac.mul(x);
    let r: Vec<f64> = b.iter().zip(&jx).map(|(b, a)| b - a).collect();
    let (bn, rn) = (super::largest_abs(b), super::largest_abs(&r));
    (r, rn / bn.max(f64::MIN_POSITIVE))
}

impl LinearSolve for SaddleSolve {
    type Matrix = Triplets;
    fn solve(&mut self, jac: &Triplets, b: &DVector<f64>) -> Option<DVector<f64>> {
        let b = b.as_slice();
        if let Some(x) = self.refined(jac, b) {
            return Some(DVector::from_vec(x));
        }
        self.kept = None;
        let f = self.lu.factor(jac)?;
        f.solve(b).map(DVector::from_vec)
    }

    fn resolve(&mut self, jac: &Triplets, b: &DVector<f64>) -> Option<DVector<f64>> {
        // the pattern factorized; its values are the caller's promise (the matrix of the last
        // solve, unchanged)
        if !jac.has_pattern(&self.plan.as_ref()?.key) {
            return None;
        }
        // not checked against J nor refined: what the caller makes of it is an estimate (the
        // step's own solve was checked)
        let (j, b) = (jac.values(), b.as_slice());
        match self.kept.as_ref()? {
            Kept::Plain(rho) => self.ldlt_solve(j, *rho, b),
            Kept::Bordered(kept) => self.bordered_once(kept, j, b),
        }
        .map(DVector::from_vec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A particle at (x, y) on the circle x² + y² = 1 at (0, ∓1), gravity −y: J = [[K, Bᵀ],
    /// [B, 0]] with K = λ ∇²Φ = 2λ I and the multiplier λ of g + Φ_pᵀλ = 0.
    fn pendulum(hanging: bool) -> Triplets {
        let y = if hanging { -1.0 } else { 1.0 };
        let lambda = 1.0 / (2.0 * y);
        let mut j = Triplets::new(3, 3, 6);
        j.push(0, 0, 2.0 * lambda);
        j.push(1, 1, 2.0 * lambda);
        j.push(0, 2, 0.0);
        j.push(2, 0, 0.0);
        j.push(1, 2, 2.0 * y);
        j.push(2, 1, 2.0 * y);
        j
    }

    #[test]
    fn a_hanging_pendulum_is_stable_and_a_standing_one_is_not() {
        // stable iff J has exactly (rows of B) positive eigenvalues and none zero
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        let i = s.inertia(&pendulum(true), 1e-12).unwrap();
        assert_eq!((i.positive, i.negative, i.zero), (1, 2, 0));
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        let i = s.inertia(&pendulum(false), 1e-12).unwrap();
        assert_eq!((i.positive, i.negative, i.zero), (2, 1, 0));
    }

    #[test]
    fn solves_a_saddle_point_system_like_the_lu() {
        let j = pendulum(true);
        let b = DVector::from_vec(vec![1.0, 2.0, 3.0]);
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        let x = s.solve(&j, &b).unwrap();
        let y = SparseLu::default().solve(&j, &b).unwrap();
        assert!((x - y).amax() < 1e-14);
    }

    /// A particle at (0.6, −0.8) on the circle x² + y² = 1 held by a horizontal force u (the
    /// border's column) at a known height y (its row), the multiplier λ: the bordered solve
    /// against faer's LU, with the circle's stiffness 2λ and with none (the saddle block
    /// singular, so the LU solves).
    fn bordered_pendulum(lambda: f64) -> Triplets {
        let (x, y) = (0.6, -0.8);
        let mut j = Triplets::new(4, 4, 10);
        for (r, c, v) in [
            (0, 0, 2.0 * lambda),
            (1, 1, 2.0 * lambda),
            (0, 2, 2.0 * x),
            (2, 0, 2.0 * x),
            (1, 2, 2.0 * y),
            (2, 1, 2.0 * y),
            (0, 3, 1.0),
            (3, 1, 1.0),
        ] {
            j.push(r, c, v);
        }
        j
    }

    #[test]
    fn a_bordered_system_solves_through_its_saddle_block_like_the_lu() {
        let b = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        for lambda in [0.5, 0.0] {
            let j = bordered_pendulum(lambda);
            let want = SparseLu::default().solve(&j, &b).unwrap();
            let mut s = SaddleSolve::new(2, vec![0, 0], 1).bordered(1);
            let x = s.solve(&j, &b).unwrap();
            assert!((&x - &want).amax() < 1e-13, "{x} against {want}");
            assert!(s.plan.as_ref().unwrap().border.is_some());
            // through the saddle block's L D Lᵀ where it is regular; without stiffness the
            // block is singular, and whatever solves must hold against the whole matrix
            let through_block = s.refined(&j, b.as_slice());
            assert!(through_block.is_some() || lambda == 0.0);
            if let Some(x) = through_block {
                assert!((DVector::from_vec(x) - &want).amax() < 1e-10);
            }
        }
        // without the border declared, the same matrix is not a symmetric saddle: LU only
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        assert!(s.refined(&bordered_pendulum(0.5), b.as_slice()).is_none());
    }

    #[test]
    fn solves_again_by_the_factorization_kept_plain_and_bordered_until_another_is_made() {
        let b2 = DVector::from_vec(vec![-0.3, 0.7, 1.1]);
        let j = pendulum(true);
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        assert!(s.resolve(&j, &b2).is_none(), "nothing factorized yet");
        s.solve(&j, &DVector::from_vec(vec![1.0, 2.0, 3.0]))
            .unwrap();
        let want = SparseLu::default().solve(&j, &b2).unwrap();
        assert!((s.resolve(&j, &b2).unwrap() - &want).amax() < 1e-14);
        // another factorization (the stability's) overwrites it
        s.inertia(&j, 1e-12).unwrap();
        assert!(s.resolve(&j, &b2).is_none());
        // a bordered matrix: the saddle block's L D Lᵀ and the border's Schur complement
        let j = bordered_pendulum(0.5);
        let b4 = DVector::from_vec(vec![0.2, 1.5, -0.4, 0.9]);
        let mut s = SaddleSolve::new(2, vec![0, 0], 1).bordered(1);
        s.solve(&j, &DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]))
            .unwrap();
        let want = SparseLu::default().solve(&j, &b4).unwrap();
        assert!((s.resolve(&j, &b4).unwrap() - &want).amax() < 1e-13);
        // a matrix of another pattern is not the one factorized
        assert!(s.resolve(&pendulum(true), &b2).is_none());
    }

    #[test]
    fn a_free_direction_with_no_stiffness_is_neutral() {
        // a particle on the line y = 0 with no load: K = 0
        let mut j = Triplets::new(3, 3, 2);
        j.push(1, 2, 1.0);
        j.push(2, 1, 1.0);
        let mut s = SaddleSolve::new(2, vec![0, 0], 1);
        let i = s.inertia(&j, 1e-12).unwrap();
        assert_eq!(i.zero, 1);
        assert_eq!(i.positive, 1);
    }
}
