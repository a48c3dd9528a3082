//! The number type the kinematics is generic over: `f64`, or a dual number (num-dual) when a
//! derivative is wanted exactly, and a small dense LU that works for both.

use num_dual::DualNum;

/// A real number or a dual number over `f64`.
pub trait Scalar: DualNum<f64> + Copy {}

impl<T: DualNum<f64> + Copy> Scalar for T {}

/// Whether `a` and `b` hold the same numbers bit for bit (a point a kept result was taken at
/// against the one asked for: equal values that differ in their bits, 0 and −0, count as
/// different, and a NaN as itself).
pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The LU with full pivoting of a square, finite `m` that is provably far from rank
/// deficiency: its smallest singular value above `rank_tol` times its largest, the test an SVD
/// would make, at a fraction of its cost. Two bounds, the cheaper first:
///
/// - the pivots (n ≤ 64): with complete pivoting |l_ij| ≤ 1 and |u_ij| ≤ |u_ii|, so ‖L⁻¹‖ and
///   ‖(D⁻¹U)⁻¹‖ are at most 2ⁿ⁻¹ and σ_min/σ_max ≥ (min |u_ii| / max |u_ii|) / (n·4ⁿ⁻¹),
///   which clears the tolerance for the small, well-scaled systems of the lecture problems;
/// - the inverse: σ_max ≤ ‖m‖_F and σ_min = 1/‖m⁻¹‖₂ ≥ 1/‖m⁻¹‖_F, so σ_min/σ_max ≥
///   1/(‖m‖_F ‖m⁻¹‖_F), at most a factor n below the true ratio (the inverse from the LU is
///   accurate to n·ε·cond, far below what the test needs where it passes).
///
/// Each bound must clear `rank_tol` by a factor 10 (round-off). `None` otherwise (not
/// square, empty, not finite, or neither bound clear): the SVD decides.
pub(crate) fn clear_lu(m: &nalgebra::DMatrix<f64>, rank_tol: f64) -> Option<FullLu> {
    let n = m.nrows();
    if n == 0 || m.ncols() != n || !m.as_slice().iter().all(|v| v.is_finite()) {
        return None;
    }
    let lu = FullLu::new(m);
    if n <= 64 {
        let (lo, hi) = (0..n).fold((f64::INFINITY, 0.0f64), |(lo, hi), i| {
            let d = lu.pivot(i).abs();
            (lo.min(d), hi.max(d))
        });
        let growth = n as f64 * 4f64.powi(n as i32 - 1);
        if lo > 10.0 * rank_tol * growth * hi {
            return Some(lu);
        }
    }
    // ‖m‖ only here, where the pivots alone did not decide
    clears_inverse_bound(m.norm(), lu.inverse()?.norm(), rank_tol).then_some(lu)
}

/// The LU with full (complete) pivoting of a square matrix, P A Q = L U, computed as nalgebra's
/// `FullPivLU` computes it (the same pivots, the same operations in the same order, so the same
/// numbers to the bit) on a plain column-major array: the lecture problems' systems are a few
/// rows, where nalgebra's generic views cost several times the arithmetic.
#[derive(Debug, Clone)]
pub(crate) struct FullLu {
    n: usize,
    /// L below the diagonal (unit diagonal implied), U on and above it; column-major.
    lu: Vec<f64>,
    /// The row swaps (k, r), in the order made.
    rows: Vec<(usize, usize)>,
    /// The column swaps (k, c), in the order made.
    cols: Vec<(usize, usize)>,
}

impl FullLu {
    /// Factorizes the square `m` (an exact zero pivot stops the elimination: what remains is
    /// zero, and the matrix is singular).
    fn new(m: &nalgebra::DMatrix<f64>) -> Self {
        let n = m.nrows();
        let mut a = m.as_slice().to_vec();
        let (mut rows, mut cols) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            // the largest entry of the trailing block, columns outer, rows inner, the first of
            // equals kept
            let (mut best, mut at) = (a[i * n + i].abs(), (i, i));
            for c in i..n {
                for (r, v) in a[c * n + i..(c + 1) * n].iter().enumerate() {
                    if v.abs() > best {
                        best = v.abs();
                        at = (i + r, c);
                    }
                }
            }
            let (pr, pc) = at;
            let diag = a[pc * n + pr];
            if diag == 0.0 {
                break;
            }
            if pc != i {
                let (left, right) = a.split_at_mut(pc * n);
                left[i * n..(i + 1) * n].swap_with_slice(&mut right[..n]);
                cols.push((i, pc));
            }
            if pr != i {
                for col in a.chunks_exact_mut(n) {
                    col.swap(i, pr);
                }
                rows.push((i, pr));
            }
            let inv = 1.0 / diag;
            let (done, rest) = a.split_at_mut((i + 1) * n);
            let coeffs = &mut done[i * n + i + 1..];
            for v in coeffs.iter_mut() {
                *v *= inv;
            }
            for col in rest.chunks_exact_mut(n) {
                let minus = -col[i];
                for (y, &x) in col[i + 1..].iter_mut().zip(coeffs.iter()) {
                    *y += minus * x;
                }
            }
        }
        FullLu {
            n,
            lu: a,
            rows,
            cols,
        }
    }

    /// U's i-th diagonal entry.
    fn pivot(&self, i: usize) -> f64 {
        self.lu[i * self.n + i]
    }

    /// x with A x = b; `None` when A is singular (its last pivot zero), as nalgebra's.
    pub(crate) fn solve(&self, b: &nalgebra::DVector<f64>) -> Option<nalgebra::DVector<f64>> {
        let mut x = b.as_slice().to_vec();
        self.solve_in_place(&mut x)?;
        Some(nalgebra::DVector::from_vec(x))
    }

    /// A⁻¹, column by column; `None` when A is singular.
    fn inverse(&self) -> Option<nalgebra::DMatrix<f64>> {
        let n = self.n;
        let mut inv = vec![0.0; n * n];
        for (c, col) in inv.chunks_exact_mut(n).enumerate() {
            col[c] = 1.0;
            self.solve_in_place(col)?;
        }
        Some(nalgebra::DMatrix::from_vec(n, n, inv))
    }

    /// x in place of b (the swaps, L, U, the swaps back).
    fn solve_in_place(&self, x: &mut [f64]) -> Option<()> {
        let n = self.n;
        if n == 0 || x.len() != n || self.pivot(n - 1) == 0.0 {
            return None;
        }
        for &(i, r) in &self.rows {
            x.swap(i, r);
        }
        for (i, col) in self.lu.chunks_exact(n).enumerate().take(n - 1) {
            let minus = -x[i];
            for (y, &l) in x[i + 1..].iter_mut().zip(&col[i + 1..]) {
                *y += minus * l;
            }
        }
        for (i, col) in self.lu.chunks_exact(n).enumerate().rev() {
            let d = col[i];
            if d == 0.0 {
                return None;
            }
            let v = x[i] / d;
            x[i] = v;
            for (y, &u) in x[..i].iter_mut().zip(&col[..i]) {
                *y += -v * u;
            }
        }
        for &(i, c) in self.cols.iter().rev() {
            x.swap(i, c);
        }
        Some(())
    }
}

/// Whether σ_min/σ_max ≥ 1/(‖m‖_F ‖m⁻¹‖_F), from the two Frobenius norms, clears `rank_tol`
/// by a factor 10 (the bound of [`clear_lu`]).
fn clears_inverse_bound(norm: f64, inverse_norm: f64, rank_tol: f64) -> bool {
    inverse_norm.is_finite() && 10.0 * rank_tol * norm * inverse_norm < 1.0
}

/// The least-squares solution of m x = b for a finite m with at least as many rows as
/// columns that is provably of full column rank, far from deficiency (σ_min/σ_max above
/// `rank_tol`, as [`clear_lu`] tests it): a square m by [`clear_lu`], a tall one by QR, whose
/// R has m's singular values (the inverse bound on R). `None` for the SVD to decide.
pub(crate) fn clear_least_squares(
    m: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DVector<f64>,
    rank_tol: f64,
) -> Option<nalgebra::DVector<f64>> {
    let (rows, cols) = m.shape();
    let x = if rows == cols {
        clear_lu(m, rank_tol)?.solve(b)?
    } else {
        if cols == 0 || rows < cols || !m.iter().all(|v| v.is_finite()) {
            return None;
        }
        let qr = m.clone().qr();
        let r = qr.r();
        let identity = nalgebra::DMatrix::<f64>::identity(cols, cols);
        let inverse_norm = r.solve_upper_triangular(&identity)?.norm();
        if !clears_inverse_bound(r.norm(), inverse_norm, rank_tol) {
            return None;
        }
        let mut qtb = b.clone();
        qr.q_tr_mul(&mut qtb);
        r.solve_upper_triangular(&qtb.rows(0, cols).into_owned())?
    };
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The SVD of a matrix, or `None` when it is empty or an entry is not finite (nalgebra's SVD
/// panics while sorting NaN singular values, and its iterations need not end on them).
pub(crate) fn svd(
    m: nalgebra::DMatrix<f64>,
    u: bool,
    v: bool,
) -> Option<nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    // nalgebra's SVD panics on an empty matrix too
    if !m.is_empty() && m.iter().all(|x| x.is_finite()) {
        Some(m.svd(u, v))
    } else {
        None
    }
}

/// A dense square system in row-major order, solved by LU with partial pivoting on the real
/// parts. Generic so that the same factorization differentiates through dual numbers.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu<S> {
    n: usize,
    lu: Vec<S>,
    perm: Vec<usize>,
}

impl<S: Scalar> DenseLu<S> {
    /// Factorizes the `n`×`n` matrix `a` (row-major). `None` when a pivot is exactly zero or its
    /// size relative to the largest entry of its column falls below `rel_tol`.
    pub(crate) fn new(n: usize, mut a: Vec<S>, rel_tol: f64) -> Option<Self> {
        if a.len() != n * n {
            return None;
        }
        let mut perm: Vec<usize> = (0..n).collect();
        let scale = a.iter().map(|v| v.re().abs()).fold(0.0, f64::max);
        if scale == 0.0 && n > 0 {
            return None;
        }
        for k in 0..n {
            let (mut best, mut best_val) = (k, a[k * n + k].re().abs());
            for i in k + 1..n {
                let v = a[i * n + k].re().abs();
                if v > best_val {
                    best = i;
                    best_val = v;
                }
            }
            if best_val <= rel_tol * scale || !best_val.is_finite() {
                return None;
            }
            // row k and the rows below it, as slices (no bounds checks in the inner loop; each
            // entry gets the same operations in the same order)
            let (top, below) = a.split_at_mut((k + 1) * n);
            let row_k = &mut top[k * n..];
            if best != k {
                row_k.swap_with_slice(&mut below[(best - k - 1) * n..(best - k) * n]);
                perm.swap(k, best);
            }
            let pivot = row_k[k];
            let right = &row_k[k + 1..];
            for row_i in below.chunks_exact_mut(n) {
                let f = row_i[k] / pivot;
                row_i[k] = f;
                for (x, &t) in row_i[k + 1..].iter_mut().zip(right) {
                    *x -= f * t;
                }
            }
        }
        Some(DenseLu { n, lu: a, perm })
    }

    /// Solves `A x = b`.
    pub(crate) fn solve(&self, b: &[S]) -> Vec<S> {
        let n = self.n;
        let mut x: Vec<S> = self.perm.iter().map(|&p| b[p]).collect();
        if n == 0 {
            return x; // (chunks of no length are not a thing)
        }
        // row by row, each x[i] taking its terms in the order of j (slices: no bounds checks)
        for (i, row) in self.lu.chunks_exact(n).enumerate() {
            let (done, rest) = x.split_at_mut(i);
            let mut v = rest[0];
            for (&l, &xj) in row[..i].iter().zip(done.iter()) {
                v -= l * xj;
            }
            rest[0] = v;
        }
        for (i, row) in self.lu.chunks_exact(n).enumerate().rev() {
            let (head, after) = x.split_at_mut(i + 1);
            let mut v = head[i];
            for (&u, &xj) in row[i + 1..].iter().zip(after.iter()) {
                v -= u * xj;
            }
            head[i] = v / row[i];
        }
        x
    }

    /// Solves `Aᵀ y = b`: with P A = L U, Aᵀ = Uᵀ Lᵀ P, so Uᵀ w = b, Lᵀ v = w, y = Pᵀ v.
    pub(crate) fn solve_transposed(&self, b: &[S]) -> Vec<S> {
        let n = self.n;
        let mut v: Vec<S> = b.to_vec();
        // Uᵀ w = b: forward, U's diagonal
        for i in 0..n {
            for j in 0..i {
                let t = self.lu[j * n + i] * v[j];
                v[i] -= t;
            }
            v[i] /= self.lu[i * n + i];
        }
        // Lᵀ v = w: backward, unit diagonal
        for i in (0..n).rev() {
            for j in i + 1..n {
                let t = self.lu[j * n + i] * v[j];
                v[i] -= t;
            }
        }
        let mut y = vec![S::from(0.0); n];
        for (i, &p) in self.perm.iter().enumerate() {
            y[p] = v[i];
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn the_transposed_solve_solves_the_transposed_system() {
        // a pivoting 3×3 (row swaps needed): Aᵀ y = b checked by multiplying back
        let a = vec![0.0, 2.0, 1.0, 3.0, 1.0, -1.0, 1.0, -2.0, 4.0];
        let lu = DenseLu::new(3, a.clone(), 1e-12).expect("regular");
        let b = [1.0, -2.0, 0.5];
        let y = lu.solve_transposed(&b);
        for j in 0..3 {
            let aty: f64 = (0..3).map(|i| a[i * 3 + j] * y[i]).sum();
            assert!((aty - b[j]).abs() < 1e-14, "column {j}: {aty} vs {}", b[j]);
        }
    }

    #[test]
    fn the_full_pivot_lu_is_nalgebras_to_the_bit() {
        use nalgebra::{DMatrix, DVector};
        // small integers (ties between pivot candidates), zeros, rank-deficient and singular
        // matrices, and general reals: the factors, the solutions and the inverses must be
        // nalgebra's bit for bit (the cross-check's answers are solved with them)
        // a generator of its own: `crate::sample::Rng` sits above this module (it reads models)
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut singular = 0;
        for case in 0..600 {
            let n = 1 + case % 9;
            let m = DMatrix::from_fn(n, n, |_, _| match case % 3 {
                0 => (next() % 5) as f64 - 2.0,
                1 if next() % 3 == 0 => 0.0,
                _ => (next() % 20001) as f64 / 1000.0 - 10.0,
            });
            let b = DVector::from_fn(n, |i, _| i as f64 - 1.5);
            let ours = FullLu::new(&m);
            let theirs = m.clone().full_piv_lu();
            let (l, u) = (theirs.l(), theirs.u());
            let packed = DMatrix::from_fn(n, n, |r, c| if r > c { l[(r, c)] } else { u[(r, c)] });
            assert_eq!(bits(&ours.lu), bits(packed.as_slice()), "case {case}: {m}");
            let x = ours.solve(&b);
            assert_eq!(x.is_none(), !theirs.is_invertible(), "case {case}");
            singular += usize::from(x.is_none());
            if let Some(x) = x {
                let y = theirs.solve(&b).expect("invertible");
                assert_eq!(bits(x.as_slice()), bits(y.as_slice()), "case {case}");
                let inv = ours.inverse().expect("invertible");
                let theirs_inv = theirs.try_inverse().expect("invertible");
                assert_eq!(
                    bits(inv.as_slice()),
                    bits(theirs_inv.as_slice()),
                    "case {case}"
                );
            }
        }
        // the singular branch was exercised too
        assert!(singular > 10, "{singular}");
    }

    #[test]
    fn clear_lu_passes_only_what_the_svd_would_call_full_rank() {
        use nalgebra::DMatrix;
        // well conditioned: passes, and solves
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 2.0]);
        let lu = clear_lu(&a, 1e-9).expect("full rank");
        let b = nalgebra::DVector::from_vec(vec![1.0, 2.0, 3.0]);
        let x = lu.solve(&b).expect("solves");
        assert!((&a * x - b).amax() < 1e-14);
        // singular, or nearly: the SVD decides
        let s = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0 + 1e-13]);
        assert!(clear_lu(&s, 1e-9).is_none());
        // unit pivots but σ_min ≈ 2⁻²⁹ (1 on the diagonal, −1 above it): the pivots alone
        // would pass it, the bound does not
        let n = 30;
        let k = DMatrix::from_fn(n, n, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Less => -1.0,
            std::cmp::Ordering::Greater => 0.0,
        });
        let sv = svd(k.clone(), false, false)
            .expect("finite")
            .singular_values;
        let ratio = sv.min() / sv.max();
        assert!(ratio < 1e-9, "{ratio}");
        assert!(clear_lu(&k, 1e-9).is_none());
        assert!(clear_lu(&DMatrix::from_element(2, 2, f64::NAN), 1e-9).is_none());
    }

    #[test]
    fn the_inverse_bound_passes_large_regular_systems_and_refuses_singular_ones() {
        use nalgebra::{DMatrix, DVector};
        // 80 × 80 (past the pivot bound's reach): the 1-D Laplacian + 2I, σ in [2, 6]
        let n = 80;
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 4.0,
            1 => -1.0,
            _ => 0.0,
        });
        let b = DVector::from_fn(n, |i, _| (i as f64).sin());
        let x = clear_lu(&a, 1e-9)
            .expect("regular")
            .solve(&b)
            .expect("solves");
        assert!((&a * x - &b).amax() < 1e-13);
        // the same with its last row replaced by the sum of the others: singular
        let mut s = a.clone();
        let sum: Vec<f64> = (0..n)
            .map(|j| (0..n - 1).map(|i| a[(i, j)]).sum())
            .collect();
        for (j, v) in sum.iter().enumerate() {
            s[(n - 1, j)] = *v;
        }
        assert!(clear_lu(&s, 1e-9).is_none());
        // tall: the least-squares solution, as the normal equations give it
        let t = DMatrix::from_fn(n + 20, n, |i, j| {
            a[(i % n, j)] + if i >= n { 0.5 } else { 0.0 }
        });
        let bt = DVector::from_fn(n + 20, |i, _| (i as f64).cos());
        let x = clear_least_squares(&t, &bt, 1e-9).expect("full column rank");
        let normal = (t.transpose() * &t)
            .lu()
            .solve(&(t.transpose() * &bt))
            .expect("regular");
        assert!((&x - normal).amax() < 1e-12);
        // a tall matrix with two equal columns: refused, for the SVD to name them
        let mut d = t.clone();
        let c0 = d.column(0).into_owned();
        d.set_column(1, &c0);
        assert!(clear_least_squares(&d, &bt, 1e-9).is_none());
        assert!(clear_least_squares(&s, &b, 1e-9).is_none());
    }

    #[test]
    fn solves_and_differentiates() {
        // A(t) = [[2, t], [1, 3]], b = [1, 2]; x(t) = A⁻¹ b; check dx/dt against the formula.
        let t = Dual64::new(0.5, 1.0);
        let a = vec![Dual64::from(2.0), t, Dual64::from(1.0), Dual64::from(3.0)];
        let lu = DenseLu::new(2, a, 1e-14).unwrap();
        let x = lu.solve(&[Dual64::from(1.0), Dual64::from(2.0)]);
        // det = 6 - t; x0 = (3 - 2t)/(6 - t)
        let x0 = |t: f64| (3.0 - 2.0 * t) / (6.0 - t);
        assert!((x[0].re - x0(0.5)).abs() < 1e-15);
        let d = (-2.0 * 5.5 + 2.0) / (5.5 * 5.5);
        assert!((x[0].eps - d).abs() < 1e-14);
    }

    #[test]
    fn singular_is_none() {
        assert!(DenseLu::new(2, vec![1.0, 2.0, 2.0, 4.0], 1e-12).is_none());
    }
}
