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
///
/// The values and the positions are kept apart. A matrix built in the storage of an earlier
/// one ([`Triplets::reusing`]: the engine's Newton steps, whose matrices have the same pattern
/// every time) compares each position with the one the earlier matrix had there instead of
/// writing it, and keeps that matrix's pattern identity ([`PatternId`]) while they agree: an
/// analysis made for the pattern then knows it again without another pass over the entries,
/// and the factorizations read the values where they are, without a copy.
#[derive(Debug, Default)]
pub(crate) struct Triplets {
    nrows: usize,
    ncols: usize,
    /// The entries' values, in the order added.
    vals: Vec<f64>,
    /// Their positions ([`key`]); past `vals.len()`, the rest of the earlier matrix's, while
    /// the entries follow them (not `diverged`).
    pos: Vec<u64>,
    /// The pattern `pos` belongs to: a fresh number whenever positions are written, the
    /// earlier matrix's while they are only compared.
    lineage: u64,
    /// Whether an entry has left the earlier matrix's positions (or gone past them): positions
    /// are then written.
    diverged: bool,
}

/// What makes two [`Triplets`] have the same positions in the same order: the same lineage
/// (positions of one lineage never change once written), as many entries, the same shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PatternId {
    lineage: u64,
    len: usize,
    nrows: usize,
    ncols: usize,
}

/// A position as one number: the row in the high 32 bits, the column in the low. The file's
/// limits (200 000 bodies, 400 000 joints, loads or coordinates) keep every matrix far below
/// 2³² rows and columns.
fn key(r: usize, c: usize) -> u64 {
    debug_assert!(u32::try_from(r.max(c)).is_ok());
    ((r as u64) << 32) | (c as u64 & u64::from(u32::MAX))
}

/// The (row, column) of a [`key`].
fn unkey(k: u64) -> (usize, usize) {
    ((k >> 32) as usize, (k & u64::from(u32::MAX)) as usize)
}

/// A lineage number no matrix has had.
fn fresh_lineage() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Clone for Triplets {
    fn clone(&self) -> Self {
        Triplets {
            nrows: self.nrows,
            ncols: self.ncols,
            vals: self.vals.clone(),
            pos: self.pos.clone(),
            // positions written from here on would differ from the original's under one
            // number: a copy that may still write them has a lineage of its own
            lineage: if self.diverged {
                fresh_lineage()
            } else {
                self.lineage
            },
            diverged: self.diverged,
        }
    }
}

impl Triplets {
    /// An empty `nrows` × `ncols` matrix with room for `cap` entries.
    pub(crate) fn new(nrows: usize, ncols: usize, cap: usize) -> Self {
        Triplets::reusing(nrows, ncols, cap, Storage::default())
    }

    /// An empty `nrows` × `ncols` matrix in the storage of an earlier one (its values dropped,
    /// its positions kept to compare the new entries with), with room for `cap` entries.
    pub(crate) fn reusing(nrows: usize, ncols: usize, cap: usize, storage: Storage) -> Self {
        debug_assert!(u32::try_from(nrows.max(ncols)).is_ok());
        let Storage {
            mut vals,
            mut pos,
            lineage,
        } = storage;
        vals.clear();
        let cap = cap.max(pos.len());
        vals.reserve(cap);
        // room for positions written, where the entries leave the earlier ones
        pos.reserve(cap - pos.len());
        Triplets {
            nrows,
            ncols,
            vals,
            pos,
            lineage,
            diverged: false,
        }
    }

    /// The storage of the entries, for [`Triplets::reusing`].
    pub(crate) fn into_storage(mut self) -> Storage {
        self.pos.truncate(self.vals.len());
        Storage {
            vals: self.vals,
            pos: self.pos,
            lineage: self.lineage,
        }
    }

    /// Adds `v` at (r, c). Zeros are kept: the pattern stays the same from step to step.
    pub(crate) fn push(&mut self, r: usize, c: usize, v: f64) {
        debug_assert!(r < self.nrows && c < self.ncols);
        let k = key(r, c);
        let i = self.vals.len();
        if self.diverged {
            self.pos.push(k);
        } else if self.pos.get(i) != Some(&k) {
            // the earlier matrix's positions end here: from here on they are written, under a
            // number of their own
            self.diverged = true;
            self.lineage = fresh_lineage();
            self.pos.truncate(i);
            self.pos.push(k);
        }
        self.vals.push(v);
    }

    /// Number of rows.
    pub(crate) fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub(crate) fn ncols(&self) -> usize {
        self.ncols
    }

    /// The number of entries.
    pub(crate) fn len(&self) -> usize {
        self.vals.len()
    }

    /// The entries' positions, in order, as [`key`]s.
    fn keys(&self) -> &[u64] {
        &self.pos[..self.vals.len()]
    }

    /// The entries.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.keys().iter().zip(&self.vals).map(|(&k, &v)| {
            let (r, c) = unkey(k);
            (r, c, v)
        })
    }

    /// The entries' values, in order.
    pub(crate) fn values(&self) -> &[f64] {
        &self.vals
    }

    /// Replaces each entry's value v at (r, c) by `f(r, c, v)`, in place (the pattern and the
    /// order stay, so a factorization's analysis of them still holds).
    pub(crate) fn map_values(&mut self, f: impl Fn(usize, usize, f64) -> f64) {
        let n = self.vals.len();
        for (v, &k) in self.vals.iter_mut().zip(&self.pos[..n]) {
            let (r, c) = unkey(k);
            *v = f(r, c, *v);
        }
    }

    /// Whether every entry is finite.
    pub(crate) fn is_finite(&self) -> bool {
        self.vals.iter().all(|v| v.is_finite())
    }

    /// What identifies the entries' positions ([`PatternId`]).
    pub(crate) fn id(&self) -> PatternId {
        PatternId {
            lineage: self.lineage,
            len: self.vals.len(),
            nrows: self.nrows,
            ncols: self.ncols,
        }
    }

    /// The positions of the entries, in order: what an analysis of this matrix is made for.
    pub(crate) fn pattern(&self) -> PatternKey {
        PatternKey {
            keys: self.keys().to_vec(),
            id: std::cell::Cell::new(self.id()),
        }
    }

    /// Whether the entries' positions are `key`'s, in order: at once where this matrix's
    /// pattern is the one `key` last matched, else by comparing them (once per matrix lineage).
    pub(crate) fn has_pattern(&self, key: &PatternKey) -> bool {
        let id = self.id();
        // lineage 0: no entry was ever added (compared, at no cost)
        if key.id.get() == id && id.lineage != 0 {
            return true;
        }
        let same = self.keys() == key.keys.as_slice();
        if same {
            key.id.set(id);
        }
        same
    }

    /// A x.
    pub(crate) fn mul(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.nrows];
        for (&k, &v) in self.keys().iter().zip(&self.vals) {
            let (r, c) = unkey(k);
            y[r] += v * x[c];
        }
        y
    }
}

/// The positions of a [`Triplets`]' entries, in order ([`Triplets::pattern`]), and the identity
/// of the last matrix found to have them (so that the next one of its lineage is known again at
/// once).
#[derive(Debug, Clone)]
pub(crate) struct PatternKey {
    keys: Vec<u64>,
    id: std::cell::Cell<PatternId>,
}

/// The storage of a [`Triplets`]' entries, kept to build the next one in: the values' buffer,
/// and the positions to compare the next matrix's with.
#[derive(Debug, Default)]
pub(crate) struct Storage {
    vals: Vec<f64>,
    pos: Vec<u64>,
    lineage: u64,
}

/// A fixed sparsity pattern: the compressed-column structure of a sequence of triplet
/// positions, where each triplet lands in it, and faer's symbolic LU of it. The engine emits
/// its triplets in the same order at every Newton step, so the pattern is built (and the
/// triplets sorted) once and each step only adds values into place.
#[derive(Debug, Clone)]
struct Pattern {
    key: PatternKey,
    symbolic: SymbolicSparseColMat<usize>,
    slot: Vec<usize>,
    lu: SymbolicLu<usize>,
}

impl Pattern {
    fn new(a: &Triplets) -> Option<Pattern> {
        let n = a.len();
        // the entries by column, each column by row (counting sorts: linear in the entries)
        let (rows, cols): (Vec<usize>, Vec<usize>) = a.entries().map(|(r, c, _)| (r, c)).unzip();
        let (_, order) = super::order::counting_order_pairs((a.ncols, &cols), (a.nrows, &rows));
        let mut col_ptr = vec![0usize; a.ncols + 1];
        let mut row_idx = Vec::with_capacity(n);
        let mut slot = vec![0usize; n];
        let mut last = None;
        for &i in &order {
            let (r, c) = (rows[i], cols[i]);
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
            key: a.pattern(),
            symbolic,
            slot,
            lu,
        })
    }

    /// Whether `a` has this pattern's triplet positions, in order.
    fn matches(&self, a: &Triplets) -> bool {
        a.has_pattern(&self.key)
    }

    /// The compressed values of `a` (repeated positions added).
    fn values(&self, a: &Triplets) -> Vec<f64> {
        let mut v = vec![0.0; self.symbolic.row_idx().len()];
        for (&x, &s) in a.values().iter().zip(&self.slot) {
            v[s] += x;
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
    let mut k = Triplets::new(m + n, m + n, m + 2 * a.len());
    for i in 0..m {
        k.push(i, i, 1.0);
    }
    for (r, c, v) in a.entries() {
        k.push(r, m + c, v);
        k.push(m + c, r, v);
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

    /// A 3 × 3 matrix with entries at `at`, all of value `v`, built in `storage`.
    fn built(storage: Storage, at: &[(usize, usize)], v: f64) -> Triplets {
        let mut t = Triplets::reusing(3, 3, at.len(), storage);
        for &(r, c) in at {
            t.push(r, c, v);
        }
        t
    }

    #[test]
    fn a_matrix_built_on_an_earlier_ones_positions_is_known_as_its_pattern() {
        let at = [(0, 0), (1, 2), (2, 1), (1, 2)];
        let first = built(Storage::default(), &at, 1.0);
        let key = first.pattern();
        let id = first.id();
        // the same positions in the same storage: the same pattern, known at once, the new values
        let again = built(first.into_storage(), &at, 2.0);
        assert_eq!(again.id(), id);
        assert!(again.has_pattern(&key));
        assert_eq!(again.values(), &[2.0; 4]);
        let got: Vec<_> = again.entries().collect();
        assert_eq!(got[1], (1, 2, 2.0));
        // one position changed, one missing, one more: another pattern each time
        let mut moved = at;
        moved[2] = (2, 0);
        let storage = again.into_storage();
        let other = built(storage, &moved, 1.0);
        assert_ne!(other.id(), id);
        assert!(!other.has_pattern(&key));
        let shorter = built(other.into_storage(), &at[..3], 1.0);
        assert!(!shorter.has_pattern(&key));
        let longer = built(
            shorter.into_storage(),
            &[at.as_slice(), &[(0, 1)]].concat(),
            1.0,
        );
        assert!(!longer.has_pattern(&key));
        // the same positions built apart: compared once, then known by their identity
        let apart = built(Storage::default(), &at, 3.0);
        assert_ne!(apart.id(), id);
        assert!(apart.has_pattern(&key));
        assert_eq!(key.id.get(), apart.id());
        // back in the storage after a shorter matrix, the positions follow the new ones
        let back = built(longer.into_storage(), &at, 1.0);
        assert!(back.has_pattern(&key));
    }

    #[test]
    fn copies_of_a_matrix_being_built_do_not_share_a_pattern_they_may_write_apart() {
        let mut a = built(Storage::default(), &[(0, 0)], 1.0);
        let mut b = a.clone();
        a.push(1, 1, 1.0);
        b.push(2, 2, 1.0);
        assert_ne!(a.id(), b.id());
        assert!(!b.has_pattern(&a.pattern()));
        // a copy of a finished matrix is the same pattern
        let c = a.clone();
        assert!(c.has_pattern(&a.pattern()));
    }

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
