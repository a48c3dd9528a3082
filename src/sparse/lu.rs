//! Sparse linear algebra for the maximal-coordinate engine: matrices assembled as triplets
//! (each joint's and load's entries where they fall), a sparse LU (faer's, with its symbolic
//! analysis kept between Newton steps of the same pattern) as the [`LinearSolve`] of the Newton
//! steps, and sparse least squares (through the augmented system, by the same LU) for starting
//! multipliers and the free-body equations.
//!
//! faer, not nalgebra-sparse: a Newton step on the saddle-point matrix needs an LU (the matrix
//! is indefinite and, with follower loads, not symmetric), which nalgebra-sparse lacks.

use crate::solver::LinearSolve;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use nalgebra::DVector;

/// A sparse matrix as (row, column, value) entries; repeated positions add up.
#[derive(Debug, Clone, Default)]
pub(crate) struct Triplets {
    nrows: usize,
    ncols: usize,
    entries: Vec<Entry>,
}

/// One entry of a [`Triplets`]. Its indices are 32-bit: the file's limits (200 000 bodies,
/// 400 000 joints, loads or coordinates) keep every matrix far below 2³² rows, and 16 bytes an
/// entry instead of 24 is a third less memory to stream at every Newton step.
#[derive(Debug, Clone, Copy)]
struct Entry {
    row: u32,
    col: u32,
    val: f64,
}

impl Entry {
    fn row(&self) -> usize {
        self.row as usize
    }

    fn col(&self) -> usize {
        self.col as usize
    }
}

impl Triplets {
    /// An empty `nrows` × `ncols` matrix with room for `cap` entries.
    pub(crate) fn new(nrows: usize, ncols: usize, cap: usize) -> Self {
        Triplets::reusing(nrows, ncols, cap, Storage::default())
    }

    /// An empty `nrows` × `ncols` matrix in the storage of an earlier one (its entries
    /// dropped), with room for `cap` entries.
    pub(crate) fn reusing(nrows: usize, ncols: usize, cap: usize, storage: Storage) -> Self {
        debug_assert!(u32::try_from(nrows.max(ncols)).is_ok());
        let mut entries = storage.0;
        entries.clear();
        entries.reserve(cap);
        Triplets {
            nrows,
            ncols,
            entries,
        }
    }

    /// The storage of the entries, for [`Triplets::reusing`].
    pub(crate) fn into_storage(self) -> Storage {
        Storage(self.entries)
    }

    /// Adds `v` at (r, c). Zeros are kept: the pattern stays the same from step to step.
    pub(crate) fn push(&mut self, r: usize, c: usize, v: f64) {
        debug_assert!(r < self.nrows && c < self.ncols);
        // r < nrows and c < ncols, both below 2³² (the file's limits)
        self.entries.push(Entry {
            row: r as u32,
            col: c as u32,
            val: v,
        });
    }

    /// Number of rows.
    pub(crate) fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub(crate) fn ncols(&self) -> usize {
        self.ncols
    }

    /// The entries.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.entries.iter().map(|t| (t.row(), t.col(), t.val))
    }

    /// Scales row r by `rows[r]` and column c by `cols[c]`.
    pub(crate) fn scale(&mut self, rows: &[f64], cols: &[f64]) {
        for t in &mut self.entries {
            t.val *= rows[t.row()] * cols[t.col()];
        }
    }

    /// Replaces each entry's value v at (r, c) by `f(r, c, v)`, in place (the pattern and the
    /// order stay, so a factorization's analysis of them still holds).
    pub(crate) fn map_values(&mut self, f: impl Fn(usize, usize, f64) -> f64) {
        for t in &mut self.entries {
            t.val = f(t.row(), t.col(), t.val);
        }
    }

    /// Whether every entry is finite.
    pub(crate) fn is_finite(&self) -> bool {
        self.entries.iter().all(|t| t.val.is_finite())
    }

    /// A x.
    pub(crate) fn mul(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.nrows];
        for t in &self.entries {
            y[t.row()] += t.val * x[t.col()];
        }
        y
    }
}

/// The storage of a [`Triplets`]' entries, kept to build the next one in.
#[derive(Debug, Default)]
pub(crate) struct Storage(Vec<Entry>);

/// A fixed sparsity pattern: the compressed-column structure of a sequence of triplet
/// positions, where each triplet lands in it, and faer's symbolic LU of it. The engine emits
/// its triplets in the same order at every Newton step, so the pattern is built (and the
/// triplets sorted) once and each step only adds values into place.
#[derive(Debug, Clone)]
struct Pattern {
    positions: Vec<(usize, usize)>,
    symbolic: SymbolicSparseColMat<usize>,
    slot: Vec<usize>,
    lu: SymbolicLu<usize>,
}

impl Pattern {
    fn new(a: &Triplets) -> Option<Pattern> {
        let n = a.entries.len();
        // the entries by column, each column by row (counting sorts: linear in the entries)
        let cols: Vec<usize> = a.entries.iter().map(Entry::col).collect();
        let rows: Vec<usize> = a.entries.iter().map(Entry::row).collect();
        let (_, order) = super::order::counting_order_pairs((a.ncols, &cols), (a.nrows, &rows));
        let mut col_ptr = vec![0usize; a.ncols + 1];
        let mut row_idx = Vec::with_capacity(n);
        let mut slot = vec![0usize; n];
        let mut last = None;
        for &i in &order {
            let (r, c) = (a.entries[i].row(), a.entries[i].col());
            if last != Some((r, c)) {
                row_idx.push(r);
                col_ptr[c + 1] += 1;
                last = Some((r, c));
            }
            slot[i] = row_idx.len() - 1;
        }
        for c in 0..a.ncols {
            col_ptr[c + 1] += col_ptr[c];
        }
        let symbolic = SymbolicSparseColMat::new_checked(a.nrows, a.ncols, col_ptr, None, row_idx);
        let lu = SymbolicLu::try_new(symbolic.as_ref()).ok()?;
        Some(Pattern {
            positions: a.entries.iter().map(|t| (t.row(), t.col())).collect(),
            symbolic,
            slot,
            lu,
        })
    }

    /// Whether `a` has this pattern's triplet positions, in order.
    fn matches(&self, a: &Triplets) -> bool {
        a.entries.len() == self.positions.len()
            && a.entries
                .iter()
                .zip(&self.positions)
                .all(|(t, &(r, c))| t.row() == r && t.col() == c)
    }

    /// The compressed values of `a` (repeated positions added).
    fn values(&self, a: &Triplets) -> Vec<f64> {
        let mut v = vec![0.0; self.symbolic.row_idx().len()];
        for (t, &s) in a.entries.iter().zip(&self.slot) {
            v[s] += t.val;
        }
        v
    }
}

/// Solves a square sparse system by faer's LU with partial pivoting, keeping the pattern and
/// its symbolic analysis (ordering, elimination structure) while the triplets' positions stay
/// the same.
#[derive(Debug, Clone, Default)]
pub(crate) struct SparseLu {
    pattern: Option<Pattern>,
}

impl SparseLu {
    /// The numeric factorization of `a` (square), reusing the symbolic one when the pattern is
    /// the same. `None` when the factorization fails.
    pub(crate) fn factor(&mut self, a: &Triplets) -> Option<Factored<'_>> {
        if a.nrows != a.ncols || !a.is_finite() {
            return None;
        }
        if !self.pattern.as_ref().is_some_and(|p| p.matches(a)) {
            self.pattern = Some(Pattern::new(a)?);
        }
        let pattern = self.pattern.as_ref()?;
        let values = pattern.values(a);
        let lu = Lu::try_new_with_symbolic(
            pattern.lu.clone(),
            SparseColMatRef::new(pattern.symbolic.as_ref(), &values),
        )
        .ok()?;
        Some(Factored {
            lu,
            pattern,
            values,
            n: a.nrows,
        })
    }
}

/// A factorized square matrix.
pub(crate) struct Factored<'p> {
    lu: Lu<usize, f64>,
    pattern: &'p Pattern,
    values: Vec<f64>,
    n: usize,
}

impl Factored<'_> {
    /// A x, from the compressed values.
    fn mul(&self, x: &[f64]) -> Vec<f64> {
        let s = &self.pattern.symbolic;
        let (col_ptr, row_idx) = (s.col_ptr(), s.row_idx());
        let mut y = vec![0.0; self.n];
        for c in 0..self.n {
            for k in col_ptr[c]..col_ptr[c + 1] {
                y[row_idx[k]] += self.values[k] * x[c];
            }
        }
        y
    }

    /// x with A x = b, refined once against the residual; `None` when it is not finite or does
    /// not solve the system to 1e-8 of |b| (a numerically singular A).
    pub(crate) fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let mut x = b.to_vec();
        self.lu
            .solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut x, self.n, 1));
        // one step of iterative refinement
        let ax = self.mul(&x);
        let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
        self.lu
            .solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut r, self.n, 1));
        for (x, d) in x.iter_mut().zip(&r) {
            *x += d;
        }
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        let ax = self.mul(&x);
        let bn = super::largest_abs(b);
        let rn = b
            .iter()
            .zip(&ax)
            .fold(0.0f64, |m, (b, a)| m.max((b - a).abs()));
        (rn <= 1e-8 * bn.max(f64::MIN_POSITIVE)).then_some(x)
    }
}

impl LinearSolve for SparseLu {
    type Matrix = Triplets;
    fn solve(&mut self, jac: &Triplets, b: &DVector<f64>) -> Option<DVector<f64>> {
        let f = self.factor(jac)?;
        f.solve(b.as_slice()).map(DVector::from_vec)
    }
}

/// The least-squares solution of A x ≈ b for a tall A of full column rank, or `None` when A
/// is rank-deficient (or not finite). Solved through the augmented system
///
/// ```text
///   [ I   A ] [ r ]   [ b ]
///   [ Aᵀ  0 ] [ x ] = [ 0 ]
/// ```
///
/// by our L D Lᵀ with A's rows grouped by `group` (`ngroups` groups: a body's equations),
/// faer's LU where that fails. Its fill stays that of A's pattern (faer's simplicial QR fills
/// in far more on long chains). With `kept`, the solve (and its analysis of the pattern) is
/// taken from that slot and kept there for the next call.
pub(crate) fn least_squares(
    a: &Triplets,
    b: &[f64],
    group: Vec<usize>,
    ngroups: usize,
    kept: Option<&super::Slot<super::SaddleSolve>>,
) -> Option<Vec<f64>> {
    let (m, n) = (a.nrows, a.ncols);
    if n == 0 {
        return Some(Vec::new());
    }
    if m < n || !a.is_finite() || group.len() != m {
        return None;
    }
    let fresh = super::SaddleSolve::positive(m, group, ngroups);
    match kept {
        Some(slot) => slot.lend(fresh, |solve| least_squares_with(solve, a, b)),
        None => least_squares_with(&mut { fresh }, a, b),
    }
}

/// [`least_squares`] by `solve` (a positive saddle-point solve for A's rows).
fn least_squares_with(solve: &mut super::SaddleSolve, a: &Triplets, b: &[f64]) -> Option<Vec<f64>> {
    let (m, n) = (a.nrows, a.ncols);
    if m == n {
        // square (a structure's free bodies): one LU, which refuses a singular A
        if let Some(x) = solve.square_lu().factor(a).and_then(|f| f.solve(b)) {
            return Some(x);
        }
    }
    let k = augmented(a);
    let mut rhs = b.to_vec();
    rhs.resize(m + n, 0.0);
    let sol = solve.solve(&k, &DVector::from_vec(rhs))?;
    Some(sol.as_slice()[m..].to_vec())
}

/// [[I, A], [Aᵀ, 0]]: the augmented system whose solution [r; x] has x minimize |A x − b|.
fn augmented(a: &Triplets) -> Triplets {
    let (m, n) = (a.nrows, a.ncols);
    let mut k = Triplets::new(m + n, m + n, m + 2 * a.entries.len());
    for i in 0..m {
        k.push(i, i, 1.0);
    }
    for t in &a.entries {
        k.push(t.row(), m + t.col(), t.val);
        k.push(m + t.col(), t.row(), t.val);
    }
    k
}

/// The analysis [`least_squares`] with `kept` makes of a tall A's augmented system, made ahead
/// (A's pattern is what counts) and left in `kept`; nothing is factorized. A square A is solved
/// by an LU of its own, which is not analyzed ahead.
pub(crate) fn analyze_least_squares(
    a: &Triplets,
    group: Vec<usize>,
    ngroups: usize,
    kept: &super::Slot<super::SaddleSolve>,
) {
    let (m, n) = (a.nrows, a.ncols);
    if n == 0 || m <= n || group.len() != m {
        return;
    }
    let fresh = super::SaddleSolve::positive(m, group, ngroups);
    kept.lend(fresh, |solve| solve.analyze_only(&augmented(a)));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_saddle_point_system_and_refuses_a_singular_one() {
        // [[2, 1], [1, 0]] x = [3, 1] → x = [1, 1]
        let mut a = Triplets::new(2, 2, 4);
        a.push(0, 0, 2.0);
        a.push(0, 1, 1.0);
        a.push(1, 0, 1.0);
        a.push(1, 1, 0.0);
        let x = SparseLu::default()
            .solve(&a, &DVector::from_vec(vec![3.0, 1.0]))
            .unwrap();
        assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 1.0).abs() < 1e-15);
        let mut s = Triplets::new(2, 2, 4);
        s.push(0, 0, 1.0);
        s.push(0, 1, 2.0);
        s.push(1, 0, 2.0);
        s.push(1, 1, 4.0);
        assert!(SparseLu::default()
            .solve(&s, &DVector::from_vec(vec![1.0, 0.0]))
            .is_none());
    }

    #[test]
    fn least_squares_fits_a_line() {
        // y = 1 + 2 t through (0, 1), (1, 3), (2, 5)
        let mut a = Triplets::new(3, 2, 6);
        for (r, t) in [0.0, 1.0, 2.0].iter().enumerate() {
            a.push(r, 0, 1.0);
            a.push(r, 1, *t);
        }
        let x = least_squares(&a, &[1.0, 3.0, 5.0], vec![0, 1, 2], 3, None).unwrap();
        assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 2.0).abs() < 1e-14);
    }
}
