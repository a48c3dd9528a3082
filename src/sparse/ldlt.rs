//! A sparse L D Lᵀ factorization of our own for symmetric saddle-point matrices
//!
//! ```text
//!   [ A   Bᵀ ]
//!   [ B   0  ]
//! ```
//!
//! without pivoting, in a fixed elimination order that eliminates every row of B after the
//! positions it touches ([`block_order`]): the first block is grouped (a body's pose), the
//! groups are ordered by faer's approximate minimum degree on their graph (two groups are
//! adjacent when a row of B, or an entry of A, joins them), and each row of B follows the last
//! group it touches. Up-looking over the elimination tree; the symbolic analysis (order, tree,
//! where each input entry lands) is done once per pattern and reused.
//!
//! The counts of positive, negative and zero pivots are the matrix's inertia (Sylvester's law):
//! what the engine reads stability from.

#[cfg(test)]
use super::lu::Triplets;
use super::order::{counting_order_pairs, Grouped};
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

const NONE: usize = usize::MAX;

/// The elimination order of an n = `nfirst` + (rows of B) matrix: the first-block nodes grouped
/// by `group` (`ngroups` groups), groups in minimum-degree order on the graph of `edges`
/// (first-block pairs joined by A) and of the rows of B (`touches.of(i)`: the first-block nodes
/// row i touches), each row of B after the last group it touches. Linear in the entries: the
/// graph is built by counting sorts, with no list per group.
pub(crate) fn block_order(
    group: &[usize],
    ngroups: usize,
    edges: impl Iterator<Item = (usize, usize)>,
    touches: &Grouped<usize>,
) -> Option<Vec<usize>> {
    let nfirst = group.len();
    let nrows = touches.len();
    // the group graph, symmetric with its diagonal, as (column, row) pairs with repeats
    let (mut cols, mut rows) = (Vec::new(), Vec::new());
    let mut join = |a: usize, b: usize| {
        if a != b {
            cols.extend([a, b]);
            rows.extend([b, a]);
        }
    };
    for (a, b) in edges {
        join(group[a], group[b]);
    }
    // each row of B makes the groups it touches a clique (its ρBᵀB block, and its own
    // elimination, join them all)
    let mut groups: Vec<usize> = Vec::new();
    for i in 0..nrows {
        groups.clear();
        groups.extend(touches.of(i).iter().map(|&c| group[c]));
        groups.sort_unstable();
        groups.dedup();
        for (k, &a) in groups.iter().enumerate() {
            for &b in &groups[k + 1..] {
                join(a, b);
            }
        }
    }
    cols.extend(0..ngroups);
    rows.extend(0..ngroups);
    let (start, order) = counting_order_pairs((ngroups, &cols), (ngroups, &rows));
    let mut col_ptr = Vec::with_capacity(ngroups + 1);
    let mut row_idx = Vec::with_capacity(order.len());
    col_ptr.push(0);
    for g in 0..ngroups {
        let mut last = NONE;
        for &e in &order[start[g]..start[g + 1]] {
            if rows[e] != last {
                last = rows[e];
                row_idx.push(last);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let nnz = row_idx.len();
    let sym = SymbolicSparseColMat::new_checked(ngroups, ngroups, col_ptr, None, row_idx);
    let mut perm = vec![0usize; ngroups];
    let mut perm_inv = vec![0usize; ngroups];
    let mut buf = MemBuffer::try_new(amd::order_scratch::<usize>(ngroups, nnz)).ok()?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        sym.as_ref(),
        amd::Control::default(),
        MemStack::new(&mut buf),
    )
    .ok()?;
    let members = Grouped::new(
        ngroups,
        group.iter().enumerate().map(|(node, &g)| (g, node)),
    );
    // each row of B after the last group it touches (in the order); `ngroups`: none
    let after = Grouped::new(
        ngroups + 1,
        (0..nrows).map(|i| {
            let last = touches.of(i).iter().map(|&c| perm_inv[group[c]]).max();
            (last.unwrap_or(ngroups), nfirst + i)
        }),
    );
    let mut order = Vec::with_capacity(nfirst + nrows);
    for &g in &perm {
        order.extend_from_slice(members.of(g));
        order.extend_from_slice(after.of(perm_inv[g]));
    }
    order.extend_from_slice(after.of(ngroups));
    (order.len() == nfirst + nrows).then_some(order)
}

/// L D Lᵀ of a symmetric matrix in a fixed order: the symbolic part, then the numbers.
#[derive(Debug, Clone)]
pub(crate) struct Ldlt {
    n: usize,
    /// Position in the order of each original index.
    pinv: Vec<usize>,
    /// The input triplets' positions this analysis was made for.
    positions: Vec<(usize, usize)>,
    /// Where each input triplet lands in the permuted upper triangle (`NONE`: the lower one).
    slot: Vec<usize>,
    /// The permuted upper triangle, column by column.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    lp: Vec<usize>,
    /// The pattern of each row of L (row k: `rpat[rp[k]..rp[k + 1]]`), in an order in which
    /// the up-looking elimination may use it (each column before those it updates).
    rp: Vec<usize>,
    rpat: Vec<usize>,
    /// The rows of L's entries, column by column (known from the pattern alone).
    li: Vec<usize>,
    // the numbers
    lx: Vec<f64>,
    d: Vec<f64>,
}

impl Ldlt {
    /// The symbolic analysis of the symmetric matrix `a` (both triangles given) in `order`.
    #[cfg(test)]
    pub(crate) fn analyze(a: &Triplets, order: &[usize]) -> Option<Ldlt> {
        let positions: Vec<(usize, usize)> = a.entries().map(|(r, c, _)| (r, c)).collect();
        Ldlt::analyze_positions(a.nrows(), positions, order)
    }

    /// The symbolic analysis of an `n` × `n` symmetric matrix whose entries (both triangles,
    /// repeats adding up) come at `positions`, in `order`.
    pub(crate) fn analyze_positions(
        n: usize,
        positions: Vec<(usize, usize)>,
        order: &[usize],
    ) -> Option<Ldlt> {
        if order.len() != n {
            return None;
        }
        let mut pinv = vec![NONE; n];
        for (new, &old) in order.iter().enumerate() {
            *pinv.get_mut(old)? = new;
        }
        if pinv.contains(&NONE) || positions.iter().any(|&(r, c)| r >= n || c >= n) {
            return None;
        }
        // the permuted upper triangle by columns, each sorted by row (counting sorts: linear
        // in the entries)
        let m = positions.len();
        let (mut upper, mut rows, mut cols) = (
            Vec::with_capacity(m),
            Vec::with_capacity(m),
            Vec::with_capacity(m),
        );
        for (i, &(r, c)) in positions.iter().enumerate() {
            let (r, c) = (pinv[r], pinv[c]);
            if r <= c {
                upper.push(i);
                rows.push(r);
                cols.push(c);
            }
        }
        let (count, order) = counting_order_pairs((n, &cols), (n, &rows));
        let bucket: Vec<(usize, usize)> = order.iter().map(|&e| (rows[e], upper[e])).collect();
        let mut slot = vec![NONE; positions.len()];
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(bucket.len());
        for c in 0..n {
            let col = &bucket[count[c]..count[c + 1]];
            let mut last = NONE;
            for &(r, i) in col.iter() {
                if r != last {
                    row_idx.push(r);
                    last = r;
                }
                slot[i] = row_idx.len() - 1;
            }
            col_ptr[c + 1] = row_idx.len();
        }
        // one pass over the elimination tree: its parents, and each row's pattern of L (the
        // reach of its entries, in an order the up-looking elimination may use), so that the
        // numeric factorization only does arithmetic
        let mut parent = vec![NONE; n];
        let mut flag = vec![NONE; n];
        let mut lnz = vec![0usize; n];
        let mut stack = vec![0usize; n];
        let mut rp = Vec::with_capacity(n + 1);
        let mut rpat = Vec::new();
        rp.push(0);
        for k in 0..n {
            flag[k] = k;
            let mut top = n;
            for &i0 in &row_idx[col_ptr[k]..col_ptr[k + 1]] {
                let mut len = 0;
                let mut i = i0;
                while i < k && flag[i] != k {
                    if parent[i] == NONE {
                        parent[i] = k;
                    }
                    lnz[i] += 1;
                    stack[len] = i;
                    len += 1;
                    flag[i] = k;
                    i = parent[i];
                }
                while len > 0 {
                    top -= 1;
                    len -= 1;
                    stack[top] = stack[len];
                }
            }
            rpat.extend_from_slice(&stack[top..n]);
            rp.push(rpat.len());
        }
        let mut lp = vec![0usize; n + 1];
        for k in 0..n {
            lp[k + 1] = lp[k] + lnz[k];
        }
        let total = lp[n];
        // the rows of each column's entries, in the order the rows are eliminated
        let mut li = vec![0usize; total];
        let mut filled = vec![0usize; n];
        for k in 0..n {
            for &i in &rpat[rp[k]..rp[k + 1]] {
                li[lp[i] + filled[i]] = k;
                filled[i] += 1;
            }
        }
        Some(Ldlt {
            n,
            pinv,
            positions,
            slot,
            col_ptr,
            row_idx,
            lp,
            rp,
            rpat,
            li,
            lx: vec![0.0; total],
            d: vec![0.0; n],
        })
    }

    /// Whether `a` has the triplet positions this analysis was made for.
    #[cfg(test)]
    pub(crate) fn matches(&self, a: &Triplets) -> bool {
        a.nrows() == self.n
            && a.entries().count() == self.positions.len()
            && a.entries()
                .zip(&self.positions)
                .all(|((r, c, _), &(pr, pc))| r == pr && c == pc)
    }

    /// Factorizes the matrix with the triplets `a` (the pattern analyzed).
    #[cfg(test)]
    pub(crate) fn factor(&mut self, a: &Triplets, zero_tol: f64) -> Option<Inertia> {
        let vals: Vec<f64> = a.entries().map(|(_, _, v)| v).collect();
        self.factor_values(&vals, zero_tol)
    }

    /// Factorizes the matrix whose entry values come in `values`, in the order of the analyzed
    /// positions, and returns its inertia; a pivot below `zero_tol` times the largest entry
    /// counts as zero and is kept at exactly zero. `None` when the factorization breaks down (a
    /// later step would divide by such a pivot) or the values do not fit the analysis.
    pub(crate) fn factor_values(&mut self, values: &[f64], zero_tol: f64) -> Option<Inertia> {
        let n = self.n;
        if values.len() != self.positions.len() {
            return None;
        }
        let mut vals = vec![0.0; self.row_idx.len()];
        let mut scale: f64 = 0.0;
        for (v, &s) in values.iter().zip(&self.slot) {
            scale = scale.max(v.abs());
            if s != NONE {
                vals[s] += v;
            }
        }
        if !scale.is_finite() {
            return None;
        }
        let tiny = zero_tol * scale.max(f64::MIN_POSITIVE);
        let mut y = vec![0.0f64; n];
        let mut filled = vec![0usize; n];
        let mut zero = 0;
        for k in 0..n {
            let (lo, hi) = (self.col_ptr[k], self.col_ptr[k + 1]);
            for (&i, &v) in self.row_idx[lo..hi].iter().zip(&vals[lo..hi]) {
                y[i] += v;
            }
            let mut dk = y[k];
            y[k] = 0.0;
            for &i in &self.rpat[self.rp[k]..self.rp[k + 1]] {
                let yi = y[i];
                y[i] = 0.0;
                let start = self.lp[i];
                let end = start + filled[i];
                for (&r, &l) in self.li[start..end].iter().zip(&self.lx[start..end]) {
                    y[r] -= l * yi;
                }
                let l_ki = if self.d[i] == 0.0 {
                    // a zero pivot: what it would divide must vanish too
                    if yi.abs() > tiny {
                        return None;
                    }
                    0.0
                } else {
                    yi / self.d[i]
                };
                dk -= l_ki * yi;
                self.lx[end] = l_ki;
                filled[i] += 1;
            }
            if !dk.is_finite() {
                return None;
            }
            if dk.abs() <= tiny {
                dk = 0.0;
                zero += 1;
            }
            self.d[k] = dk;
        }
        let positive = self.d.iter().filter(|&&v| v > 0.0).count();
        let negative = self.d.iter().filter(|&&v| v < 0.0).count();
        Some(Inertia {
            positive,
            negative,
            zero,
        })
    }

    /// x with A x = b (after [`Ldlt::factor`] without zero pivots).
    pub(crate) fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let mut x = vec![0.0; n];
        for (old, &new) in self.pinv.iter().enumerate() {
            x[new] = b[old];
        }
        // L y = b
        for j in 0..n {
            let xj = x[j];
            let (lo, hi) = (self.lp[j], self.lp[j + 1]);
            for (&r, &l) in self.li[lo..hi].iter().zip(&self.lx[lo..hi]) {
                x[r] -= l * xj;
            }
        }
        for (v, d) in x.iter_mut().zip(&self.d) {
            if *d == 0.0 {
                return None;
            }
            *v /= d;
        }
        // Lᵀ x = y
        for j in (0..n).rev() {
            let (lo, hi) = (self.lp[j], self.lp[j + 1]);
            let s = self.li[lo..hi]
                .iter()
                .zip(&self.lx[lo..hi])
                .fold(x[j], |s, (&r, &l)| s - l * x[r]);
            x[j] = s;
        }
        let mut out = vec![0.0; n];
        for (old, &new) in self.pinv.iter().enumerate() {
            out[old] = x[new];
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_saddle_point_system_and_counts_its_inertia() {
        // A = diag(2, 3), B = [1, 1]: K = [[2, 0, 1], [0, 3, 1], [1, 1, 0]]
        let mut k = Triplets::new(3, 3, 8);
        for (r, c, v) in [
            (0, 0, 2.0),
            (1, 1, 3.0),
            (0, 2, 1.0),
            (2, 0, 1.0),
            (1, 2, 1.0),
            (2, 1, 1.0),
        ] {
            k.push(r, c, v);
        }
        let touches = Grouped::new(1, [(0, 0), (0, 1)].into_iter());
        let order = block_order(&[0, 1], 2, std::iter::empty(), &touches).unwrap();
        assert_eq!(order.last(), Some(&2));
        let mut f = Ldlt::analyze(&k, &order).unwrap();
        assert!(f.matches(&k));
        let i = f.factor(&k, 1e-14).unwrap();
        assert_eq!((i.positive, i.negative, i.zero), (2, 1, 0));
        // K x = [3, 4, 2] → x = [1, 1, −0] ... check by multiplying back
        let b = [3.0, 4.0, 2.0];
        let x = f.solve(&b).unwrap();
        let kx = k.mul(&x);
        for (a, b) in kx.iter().zip(&b) {
            assert!((a - b).abs() < 1e-14, "{kx:?}");
        }
    }
}
