//! Stability at scale without eigenvalues: Sylvester's law of inertia.
//!
//! With the loads held at their equilibrium values, the equilibrium is stable iff the reduced
//! stiffness Zᵀ H Z (H = −∂(g + Φ_pᵀλ)/∂p, symmetrized; Z spans the motions the joints allow)
//! is positive definite, iff the saddle-point matrix
//!
//! ```text
//!   K = [ H   Bᵀ ]      B = Φ_p
//!       [ B   0  ]
//! ```
//!
//! has exactly m negative eigenvalues (m = rows of B, of full rank): inertia(K) =
//! inertia(Zᵀ H Z) + (m, m, 0). K is congruent to K_ρ = [[H + ρ BᵀB, Bᵀ], [B, 0]] for every ρ
//! (K_ρ = Tᵀ K T with T = [[I, 0], [ρB/2, I]]), so the count does not depend on ρ; ρ only keeps
//! the pivots of the position block away from zero. K_ρ is factorized as L D Lᵀ (our own
//! up-looking sparse factorization) in an order that is faer's approximate minimum degree on
//! the position block, each multiplier placed right after the last position it touches, and
//! the signs of D are counted.

use super::lu::Triplets;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMat;

/// The number of positive, negative and (numerically) zero eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Inertia {
    pub(crate) positive: usize,
    pub(crate) negative: usize,
    pub(crate) zero: usize,
}

/// The inertia of [[H, Bᵀ], [B, 0]]: `h` is n × n (only its symmetric part counts), `b` is
/// m × n. A pivot below `zero_tol` times the largest entry is counted as zero. `None` when the
/// factorization breaks down (an exactly zero pivot).
pub(crate) fn saddle_inertia(h: &Triplets, b: &Triplets, zero_tol: f64) -> Option<Inertia> {
    // H_ρ = sym(H) + ρ BᵀB; ρ of the size of H's diagonal (both are dimensionless here). A
    // pivot can vanish by coincidence where H is indefinite: another ρ changes the pivots but
    // not the count
    let hmax = h
        .entries()
        .filter(|(r, c, _)| r == c)
        .fold(0.0f64, |a, (_, _, v)| a.max(v.abs()));
    let rho = hmax.max(1.0);
    [1.0, 10.0, 0.1, 100.0]
        .iter()
        .find_map(|f| augmented_inertia(h, b, rho * f, zero_tol))
}

/// The inertia through K_ρ for one ρ, or `None` when the factorization breaks down.
fn augmented_inertia(h: &Triplets, b: &Triplets, rho: f64, zero_tol: f64) -> Option<Inertia> {
    let (n, m) = (h.nrows(), b.nrows());
    let mut rows_of_b: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for (r, c, v) in b.entries() {
        rows_of_b[r].push((c, v));
    }
    let mut k = Triplets::new(
        n + m,
        n + m,
        h.entries().count() * 2 + b.entries().count() * 8,
    );
    for (r, c, v) in h.entries() {
        k.push(r, c, 0.5 * v);
        k.push(c, r, 0.5 * v);
    }
    for (i, row) in rows_of_b.iter().enumerate() {
        for &(c1, v1) in row {
            for &(c2, v2) in row {
                k.push(c1, c2, rho * v1 * v2);
            }
            k.push(c1, n + i, v1);
            k.push(n + i, c1, v1);
        }
    }
    let order = constrained_order(n, &k, &rows_of_b)?;
    ldl_inertia(&k, &order, zero_tol)
}

/// The elimination order: AMD on the position block, each multiplier after the last of its
/// positions.
fn constrained_order(
    n: usize,
    k: &Triplets,
    rows_of_b: &[Vec<(usize, f64)>],
) -> Option<Vec<usize>> {
    let mut pattern: Vec<(usize, usize)> = k
        .entries()
        .filter(|&(r, c, _)| r < n && c < n)
        .map(|(r, c, _)| (r, c))
        .collect();
    pattern.sort_unstable_by_key(|&(r, c)| (c, r));
    pattern.dedup();
    let mut col_ptr = vec![0usize; n + 1];
    for &(_, c) in &pattern {
        col_ptr[c + 1] += 1;
    }
    for c in 0..n {
        col_ptr[c + 1] += col_ptr[c];
    }
    let row_idx: Vec<usize> = pattern.iter().map(|&(r, _)| r).collect();
    let nnz = row_idx.len();
    let sym = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let mut buf = MemBuffer::try_new(amd::order_scratch::<usize>(n, nnz)).ok()?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        sym.as_ref(),
        amd::Control::default(),
        MemStack::new(&mut buf),
    )
    .ok()?;
    // each multiplier right after the last of its positions
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut free = Vec::new();
    for (i, row) in rows_of_b.iter().enumerate() {
        match row.iter().map(|&(c, _)| perm_inv[c]).max() {
            Some(last) => after[last].push(n + i),
            None => free.push(n + i),
        }
    }
    let mut order = Vec::with_capacity(n + rows_of_b.len());
    for &c in &perm {
        order.push(c);
        order.extend(after[perm_inv[c]].iter().copied());
    }
    order.extend(free);
    Some(order)
}

/// Counts the signs of D in L D Lᵀ of the symmetric matrix `k` taken in `order`
/// (an up-looking factorization over the elimination tree).
fn ldl_inertia(k: &Triplets, order: &[usize], zero_tol: f64) -> Option<Inertia> {
    let n = k.nrows();
    let mut pinv = vec![0usize; n];
    for (new, &old) in order.iter().enumerate() {
        pinv[old] = new;
    }
    // the upper triangle of P K Pᵀ, column by column (duplicates add up in the scatter below)
    let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (r, c, v) in k.entries() {
        let (r, c) = (pinv[r], pinv[c]);
        if r <= c {
            cols[c].push((r, v));
        }
    }
    // elimination tree and column counts
    let none = usize::MAX;
    let mut parent = vec![none; n];
    let mut flag = vec![none; n];
    let mut lnz = vec![0usize; n];
    for j in 0..n {
        flag[j] = j;
        for &(i0, _) in &cols[j] {
            let mut i = i0;
            while i < j && flag[i] != j {
                if parent[i] == none {
                    parent[i] = j;
                }
                lnz[i] += 1;
                flag[i] = j;
                i = parent[i];
            }
        }
    }
    let mut lp = vec![0usize; n + 1];
    for j in 0..n {
        lp[j + 1] = lp[j] + lnz[j];
    }
    let total = lp[n];
    let mut li = vec![0usize; total];
    let mut lx = vec![0.0f64; total];
    let mut d = vec![0.0f64; n];
    let mut y = vec![0.0f64; n];
    let mut pattern = vec![0usize; n];
    let mut filled = vec![0usize; n];
    for f in flag.iter_mut() {
        *f = none;
    }
    // a pivot this small is a zero eigenvalue's: kept at exactly zero, and a later step that
    // would divide by it breaks the factorization down
    let scale = k
        .entries()
        .fold(0.0f64, |a, (_, _, v)| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let tiny = zero_tol * scale;
    let mut zero = 0;
    for kk in 0..n {
        let mut top = n;
        flag[kk] = kk;
        for &(i0, v) in &cols[kk] {
            y[i0] += v;
            let mut len = 0;
            let mut i = i0;
            while i < kk && flag[i] != kk {
                pattern[len] = i;
                len += 1;
                flag[i] = kk;
                i = parent[i];
            }
            while len > 0 {
                top -= 1;
                len -= 1;
                pattern[top] = pattern[len];
            }
        }
        d[kk] = y[kk];
        y[kk] = 0.0;
        for &i in &pattern[top..n] {
            let yi = y[i];
            y[i] = 0.0;
            let start = lp[i];
            for q in start..start + filled[i] {
                y[li[q]] -= lx[q] * yi;
            }
            if d[i] == 0.0 {
                if yi.abs() <= tiny {
                    continue;
                }
                return None;
            }
            let l_ki = yi / d[i];
            d[kk] -= l_ki * yi;
            li[start + filled[i]] = kk;
            lx[start + filled[i]] = l_ki;
            filled[i] += 1;
        }
        if !d[kk].is_finite() {
            return None;
        }
        if d[kk].abs() <= tiny {
            d[kk] = 0.0;
            zero += 1;
        }
    }
    let mut out = Inertia {
        positive: 0,
        negative: 0,
        zero,
    };
    for v in d {
        if v == 0.0 {
            continue;
        } else if v > 0.0 {
            out.positive += 1;
        } else {
            out.negative += 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A particle at (x, y) on a circle x² + y² = 1 at (0, −1) (hanging) or (0, 1) (standing),
    /// gravity −y: H = −λ ∇²Φ = −2λ I with the multiplier λ of g + Φ_pᵀλ = 0.
    fn pendulum(hanging: bool) -> (Triplets, Triplets) {
        let y = if hanging { -1.0 } else { 1.0 };
        // g = (0, −1), Φ_p = (0, 2y): 0 = −1 + 2y λ → λ = 1/(2y)
        let lambda = 1.0 / (2.0 * y);
        let mut h = Triplets::new(2, 2, 2);
        h.push(0, 0, -2.0 * lambda);
        h.push(1, 1, -2.0 * lambda);
        let mut b = Triplets::new(1, 2, 2);
        b.push(0, 0, 0.0);
        b.push(0, 1, 2.0 * y);
        (h, b)
    }

    #[test]
    fn a_hanging_pendulum_is_stable_and_a_standing_one_is_not() {
        let (h, b) = pendulum(true);
        let i = saddle_inertia(&h, &b, 1e-12).unwrap();
        assert_eq!((i.positive, i.negative, i.zero), (2, 1, 0));
        let (h, b) = pendulum(false);
        let i = saddle_inertia(&h, &b, 1e-12).unwrap();
        assert_eq!((i.positive, i.negative, i.zero), (1, 2, 0));
    }

    #[test]
    fn a_free_direction_with_no_stiffness_is_neutral() {
        // a particle on the line y = 0 with no load: H = 0
        let h = Triplets::new(2, 2, 0);
        let mut b = Triplets::new(1, 2, 1);
        b.push(0, 1, 1.0);
        let i = saddle_inertia(&h, &b, 1e-12).unwrap();
        assert_eq!(i.negative, 1);
        assert_eq!(i.zero, 1);
    }
}
