//! A sparse L D Lᵀ factorization of our own for symmetric saddle-point matrices
//!
//! ```text
//!   [ A   Bᵀ ]
//!   [ B   0  ]
//! ```
//!
//! without pivoting, in a fixed elimination order that eliminates every row of B after
//! positions it touches ([`group_order`], [`GroupOrder::blocks`]): the first block is grouped (a body's pose), the
//! groups are ordered by faer's approximate minimum degree on their graph (two groups are
//! adjacent when a row of B, or an entry of A, joins them), and each row of B follows the last
//! group it touches (or, where that would crowd a hub's block, the first). Multifrontal over
//! blocks (a group and the rows of B after it): each block's columns of L are one small dense
//! panel and each block passes its dense Schur complement to its parent in the block
//! elimination tree; the symbolic analysis (order, tree, panels, where
//! each input entry lands) is done once per pattern and reused.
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

/// The most numbers the dense blocks may hold, per entry of the matrix, beyond
/// [`FILL_FLOOR`]: a chain needs about one, a truss a few.
const FILL_BUDGET: usize = 256;
/// The dense blocks' numbers always allowed (8 MiB).
const FILL_FLOOR: usize = 1 << 20;
/// The most multiply-adds the dense eliminations may take (Σ ns·m² over the blocks), per entry
/// of the matrix, beyond [`FLOP_FLOOR`]: a chain needs about 5, a truss about a hundred.
const FLOP_BUDGET: usize = 4096;
/// The multiply-adds always allowed (about a tenth of a second).
const FLOP_FLOOR: usize = 1 << 27;

/// Where a row of B is eliminated: after the last group it touches (its pivot the whole
/// −b M⁻¹ bᵀ; the default), or after the first (a hub joined to many bodies then keeps one
/// small block, where after the last every row joined to it would crowd into the hub's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowsAfter {
    Last,
    First,
}

/// The groups of the first block in minimum-degree order (faer's AMD) on the graph of `edges`
/// (first-block pairs joined by A) and of the rows of B (`node` of each item of `touches.of(i)`:
/// the first-block nodes row i touches), the first-block nodes grouped by `group` (`ngroups`
/// groups). Linear in the entries: the graph is built by counting sorts, with no list per
/// group.
pub(crate) fn group_order<T: Copy>(
    group: &[usize],
    ngroups: usize,
    edges: impl Iterator<Item = (usize, usize)>,
    (touches, node): (&Grouped<T>, impl Fn(T) -> usize),
) -> Option<GroupOrder> {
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
        groups.extend(touches.of(i).iter().map(|&t| group[node(t)]));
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
    Some(GroupOrder { perm, perm_inv })
}

/// The groups in elimination order ([`group_order`]): `perm[k]` is the k-th group,
/// `perm_inv[g]` where group g comes.
pub(crate) struct GroupOrder {
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
}

impl GroupOrder {
    /// The elimination order of an n = `group.len()` + (rows of B) matrix and where its blocks
    /// start: each group's nodes, then the rows of B placed after it, each row of B after the
    /// last (or the first, `after`) group it touches (`node` of its items in `touches`, as for
    /// [`group_order`]).
    pub(crate) fn blocks<T: Copy>(
        &self,
        group: &[usize],
        (touches, node): (&Grouped<T>, impl Fn(T) -> usize),
        after: RowsAfter,
    ) -> Option<(Vec<usize>, Vec<usize>)> {
        let (nfirst, nrows, ngroups) = (group.len(), touches.len(), self.perm.len());
        let perm_inv = &self.perm_inv;
        let members = Grouped::new(
            ngroups,
            group.iter().enumerate().map(|(node, &g)| (g, node)),
        );
        // each row of B after the last (or first) group it touches, in the order; `ngroups`:
        // none
        let rows_after = Grouped::new(
            ngroups + 1,
            (0..nrows).map(|i| {
                let places = touches.of(i).iter().map(|&t| perm_inv[group[node(t)]]);
                let place = match after {
                    RowsAfter::Last => places.max(),
                    RowsAfter::First => places.min(),
                };
                (place.unwrap_or(ngroups), nfirst + i)
            }),
        );
        let mut order = Vec::with_capacity(nfirst + nrows);
        let mut starts = Vec::with_capacity(ngroups + 2);
        let mut block = |order: &mut Vec<usize>, nodes: [&[usize]; 2]| {
            let before = order.len();
            for n in nodes {
                order.extend_from_slice(n);
            }
            if order.len() > before {
                starts.push(before);
            }
        };
        for &g in &self.perm {
            block(&mut order, [members.of(g), rows_after.of(perm_inv[g])]);
        }
        block(&mut order, [rows_after.of(ngroups), &[]]);
        starts.push(order.len());
        (order.len() == nfirst + nrows).then_some((order, starts))
    }
}

/// [`group_order`], then [`GroupOrder::blocks`].
#[cfg(test)]
pub(crate) fn block_order<T: Copy>(
    group: &[usize],
    ngroups: usize,
    edges: impl Iterator<Item = (usize, usize)>,
    (touches, node): (&Grouped<T>, impl Fn(T) -> usize + Copy),
    after: RowsAfter,
) -> Option<(Vec<usize>, Vec<usize>)> {
    group_order(group, ngroups, edges, (touches, node))?.blocks(group, (touches, node), after)
}

/// L D Lᵀ of a symmetric matrix in a fixed order, multifrontal over supernodes: the order is cut
/// into blocks (a body's pose and the rows of B eliminated after it, [`GroupOrder::blocks`]), each
/// block's columns of L are one dense panel over the rows they reach (the block's own, then
/// each later row that an entry or a child's update reaches), and each block hands its dense
/// Schur complement over those rows to its parent in the block elimination tree. The symbolic
/// part (the tree, each panel's rows, where each input entry lands, how each update matrix adds
/// into its parent's) is done once per pattern and reused; the numbers then cost a few small
/// dense eliminations per block.
#[derive(Debug, Clone)]
pub(crate) struct Ldlt {
    n: usize,
    /// Position in the order of each original index.
    pinv: Vec<usize>,
    /// The number of entries given one by one, and of the cliques' items.
    singles: usize,
    items: usize,
    /// Where the entries given one by one land in the panels: (index among them, place in
    /// `lx`) for each that is added (the rest are upper-triangle mirrors), in their order.
    lands: Vec<Land>,
    /// Where the cliques' pairs land: (place in `lx`, item a, item b) for each pair (a, b)
    /// that is added, a and b counted over all the cliques' items, clique by clique and row
    /// by row within one (the order [`Ldlt::factor_cliques`] adds them in).
    pair_lands: Vec<PairLand>,
    /// The cliques' item values of the last factorization (storage kept between them).
    item_values: Vec<f64>,
    /// Block s has the order positions `start[s]..start[s + 1]`.
    start: Vec<usize>,
    /// Block s's panel rows (order positions, increasing; its own first):
    /// `rows[row_ptr[s]..row_ptr[s + 1]]`. In 32 bits (the analysis has checked that every
    /// position fits), half the memory that every factorization and solve reads.
    row_ptr: Vec<usize>,
    rows: Vec<u32>,
    /// For each panel row past a block's own: its index in the parent's panel (same layout as
    /// `rows`; `u32::MAX` at a block's own rows, never read).
    rel: Vec<u32>,
    /// The blocks whose parent is block s, in order.
    children: Grouped<usize>,
    /// Where block s's panel (m × ns, column by column) starts in `lx`, and its update matrix
    /// ((m − ns)², column by column) in `upd`.
    l_ptr: Vec<usize>,
    u_ptr: Vec<usize>,
    // the numbers
    lx: Vec<f64>,
    upd: Vec<f64>,
    d: Vec<f64>,
}

/// The position in `order` of each of `0..n`, when `order` is a permutation of them and
/// `starts` cuts it into nonempty blocks from 0 to n.
fn inverse_order(n: usize, order: &[usize], starts: &[usize]) -> Option<Vec<usize>> {
    if order.len() != n
        || starts.first() != Some(&0)
        || starts.last() != Some(&n)
        || starts.windows(2).any(|w| w[0] >= w[1])
    {
        return None;
    }
    let mut pinv = vec![NONE; n];
    for (new, &old) in order.iter().enumerate() {
        *pinv.get_mut(old)? = new;
    }
    (!pinv.contains(&NONE)).then_some(pinv)
}

/// Each clique's order positions (`pinv` of `node` of its items), increasing, with each one's
/// index in the clique; `None` for an index out of range.
fn sorted_cliques<T: Copy>(
    cliques: &Grouped<T>,
    node: impl Fn(T) -> usize,
    pinv: &[usize],
) -> Option<Vec<(usize, usize)>> {
    let mut sorted: Vec<(usize, usize)> = Vec::with_capacity(cliques.items());
    for i in 0..cliques.len() {
        let at = sorted.len();
        for (k, &t) in cliques.of(i).iter().enumerate() {
            sorted.push((*pinv.get(node(t))?, k));
        }
        sorted[at..].sort_unstable();
    }
    Some(sorted)
}

/// Where an entry given one by one lands: (its index among them, its place in the panels).
type Land = (u32, u32);
/// Where a clique's pair lands: (its place in the panels, item a, item b).
type PairLand = (u32, u32, u32);

/// The entries that land (`slot`: each entry's place, `u32::MAX` for an upper-triangle mirror)
/// as (index, place) for the `singles` given one by one, and the cliques' pairs as (place, item
/// a, item b), clique by clique and each clique's k² row by row: the order the factorization
/// adds them in. Every index and place fits in 32 bits (the analysis has checked).
fn landings<T: Copy>(
    slot: &[u32],
    singles: usize,
    (first_pair, cliques): (&[usize], &Grouped<T>),
) -> (Vec<Land>, Vec<PairLand>) {
    // sized at once (the mirrors that do not land make these bounds, not counts): the pairs
    // are millions in a large mechanism, and growing by doubling would copy them all again
    let mut lands = Vec::with_capacity(singles);
    lands.extend(
        (0..singles)
            .filter(|&i| slot[i] != u32::MAX)
            .map(|i| (i as u32, slot[i])),
    );
    let mut pair_lands = Vec::with_capacity(slot.len() - singles);
    for (i, &first) in first_pair.iter().enumerate() {
        let (k, at) = (cliques.of(i).len(), cliques.start(i));
        for a in 0..k {
            for b in 0..k {
                let to = slot[first + a * k + b];
                if to != u32::MAX {
                    pair_lands.push((to, (at + a) as u32, (at + b) as u32));
                }
            }
        }
    }
    (lands, pair_lands)
}

/// Where each clique's k² pairs start among the entries (after the `positions` given one by
/// one), and the number of entries in all.
fn pair_starts<T: Copy>(positions: usize, cliques: &Grouped<T>) -> (Vec<usize>, usize) {
    let mut first = Vec::with_capacity(cliques.len());
    let mut next = positions;
    for i in 0..cliques.len() {
        first.push(next);
        next += cliques.of(i).len().pow(2);
    }
    (first, next)
}

/// The symbolic factorization by blocks: each block's panel rows (its own positions, then the
/// later rows its columns of L reach, increasing), where its panel and update matrix sit, and
/// its parent (the block of the first row it reaches).
struct Panels {
    row_ptr: Vec<usize>,
    rows: Vec<usize>,
    l_ptr: Vec<usize>,
    u_ptr: Vec<usize>,
    flops: usize,
    parent: Vec<usize>,
}

impl Panels {
    /// For blocks at `starts` (order positions `block_of` each), where `entries(b, add)` calls
    /// `add` with the row of every entry in block b's columns: the rows each block reaches are
    /// those and its children's update rows past itself.
    fn symbolic(
        starts: &[usize],
        block_of: &[usize],
        entries: impl Fn(usize, &mut dyn FnMut(usize)),
    ) -> Panels {
        let (n, nb) = (block_of.len(), starts.len() - 1);
        let mut mark = vec![NONE; n];
        let mut parent = vec![NONE; nb];
        let (mut child_head, mut next_child) = (vec![NONE; nb], vec![NONE; nb]);
        let (mut row_ptr, mut rows) = (vec![0], Vec::new());
        let (mut l_ptr, mut u_ptr) = (vec![0], vec![0]);
        let mut flops = 0usize;
        let mut reach: Vec<usize> = Vec::new();
        for b in 0..nb {
            let (s0, s1) = (starts[b], starts[b + 1]);
            reach.clear();
            let mut add = |r: usize| {
                if r >= s1 && mark[r] != b {
                    mark[r] = b;
                    reach.push(r);
                }
            };
            entries(b, &mut add);
            let mut c = child_head[b];
            while c != NONE {
                let own = starts[c + 1] - starts[c];
                for &r in &rows[row_ptr[c] + own..row_ptr[c + 1]] {
                    add(r);
                }
                c = next_child[c];
            }
            reach.sort_unstable();
            if let Some(&r) = reach.first() {
                let p = block_of[r];
                parent[b] = p;
                next_child[b] = child_head[p];
                child_head[p] = b;
            }
            rows.extend(s0..s1);
            rows.extend_from_slice(&reach);
            row_ptr.push(rows.len());
            let (m, ns) = (rows.len() - row_ptr[b], s1 - s0);
            flops = flops.saturating_add(ns.saturating_mul(m).saturating_mul(m));
            l_ptr.push(l_ptr[b] + m * ns);
            u_ptr.push(u_ptr[b] + (m - ns) * (m - ns));
        }
        Panels {
            row_ptr,
            rows,
            l_ptr,
            u_ptr,
            flops,
            parent,
        }
    }
}

impl Ldlt {
    /// The symbolic analysis of the symmetric matrix `a` (both triangles given) in `order`, every
    /// index a block of its own.
    #[cfg(test)]
    pub(crate) fn analyze(a: &Triplets, order: &[usize]) -> Option<Ldlt> {
        let positions: Vec<(usize, usize)> = a.entries().map(|(r, c, _)| (r, c)).collect();
        let starts: Vec<usize> = (0..=a.nrows()).collect();
        let none = Grouped::<usize>::new(0, std::iter::empty());
        Ldlt::analyze_positions(a.nrows(), &positions, (&none, |i| i), order, &starts)
    }

    /// The symbolic analysis of an `n` × `n` symmetric matrix whose entries (both triangles,
    /// repeats adding up) come at `positions` and then, for each clique i of `cliques` (the
    /// indices `node(t)` of its items t), at every pair of its indices (row-major: k² entries
    /// for k items, as ρBᵀB has them for a row of B), in `order`, cut into blocks at `starts`
    /// (block s is `order[starts[s]..starts[s + 1]]`; 0 first, n last). A clique's pairs are
    /// analyzed as one list of its indices, not one by one.
    pub(crate) fn analyze_positions<T: Copy>(
        n: usize,
        positions: &[(usize, usize)],
        (cliques, node): (&Grouped<T>, impl Fn(T) -> usize),
        order: &[usize],
        starts: &[usize],
    ) -> Option<Ldlt> {
        let pinv = inverse_order(n, order, starts)?;
        if positions.iter().any(|&(r, c)| r >= n || c >= n) {
            return None;
        }
        let nb = starts.len() - 1;
        let mut blocks = vec![0usize; n];
        for b in 0..nb {
            blocks[starts[b]..starts[b + 1]].fill(b);
        }
        let block_of = &blocks;
        // each clique's order positions, increasing, with each one's index in the clique
        let sorted = sorted_cliques(cliques, node, &pinv)?;
        let clique = |i: usize| &sorted[cliques.start(i)..cliques.start(i + 1)];
        // the lower-triangle entries (row later in the order), by their column's block; each
        // clique's members by their block (a member's column reaches the clique's later ones)
        let lower = |i: usize| {
            let (r, c) = positions[i];
            (pinv[r], pinv[c])
        };
        let by_block = Grouped::new(
            nb,
            (0..positions.len()).filter_map(|i| {
                let (r, c) = lower(i);
                (r >= c).then_some((block_of[c], i))
            }),
        );
        let members = Grouped::new(
            nb,
            (0..cliques.len()).flat_map(|i| {
                clique(i)
                    .iter()
                    .enumerate()
                    .map(move |(a, &(pos, _))| (block_of[pos], (i, a)))
            }),
        );
        let sym = Panels::symbolic(starts, block_of, |b, add| {
            for &i in by_block.of(b) {
                add(lower(i).0);
            }
            for &(i, a) in members.of(b) {
                for &(pos, _) in &clique(i)[a + 1..] {
                    add(pos);
                }
            }
        });
        // where each clique's k² pairs start among the entries, and how many there are
        let (first_pair, entries) = pair_starts(positions.len(), cliques);
        let numbers = sym.l_ptr[nb] + sym.u_ptr[nb];
        // places, entries and items are counted in 32 bits (a matrix that needs more would
        // need tens of gigabytes: the LU is left to refuse it)
        let fits = |v: usize| u32::try_from(v).is_ok_and(|v| v < u32::MAX);
        if !within_budget(numbers, sym.flops, entries)
            || !fits(numbers)
            || !fits(entries)
            || !fits(cliques.items())
            || !fits(n)
        {
            return None;
        }
        let children = Grouped::new(
            nb,
            (0..nb)
                .filter(|&b| sym.parent[b] != NONE)
                .map(|b| (sym.parent[b], b)),
        );
        // where each lower-triangle entry lands in its column's panel (m × ns, by columns), and
        // each child's update rows in this panel (`local`: a position's index in the panel at
        // hand; by construction every position asked for is in it, which is checked)
        let (row_ptr, rows, l_ptr) = (&sym.row_ptr, &sym.rows, &sym.l_ptr);
        let mut local = vec![NONE; n];
        // (u32::MAX: an upper-triangle mirror, which does not land)
        let mut slot = vec![u32::MAX; entries];
        let mut rel = vec![u32::MAX; rows.len()];
        for b in 0..nb {
            let panel = &rows[row_ptr[b]..row_ptr[b + 1]];
            for (k, &pos) in panel.iter().enumerate() {
                local[pos] = k;
            }
            let at = |pos: usize| {
                panel
                    .get(local[pos])
                    .filter(|&&p| p == pos)
                    .map(|_| local[pos])
            };
            let (m, s0) = (panel.len(), starts[b]);
            for &i in by_block.of(b) {
                let (r, c) = lower(i);
                slot[i] = (l_ptr[b] + (c - s0) * m + at(r)?) as u32;
            }
            for &(i, a) in members.of(b) {
                // the pairs (row, column) with the column this member's and the row one at or
                // after it in the order; pairs at one position twice both land (they add up)
                let items = clique(i);
                let k = items.len();
                let (cpos, ci) = items[a];
                let column = l_ptr[b] + (cpos - s0) * m;
                for &(rpos, ri) in &items[a..] {
                    let to = (column + at(rpos)?) as u32;
                    slot[first_pair[i] + ri * k + ci] = to;
                    if rpos == cpos && ri != ci {
                        slot[first_pair[i] + ci * k + ri] = to;
                    }
                }
            }
            for &c in children.of(b) {
                let own = starts[c + 1] - starts[c];
                for k in row_ptr[c] + own..row_ptr[c + 1] {
                    // a panel index: below the panel's size, which fits (checked above)
                    rel[k] = at(rows[k])? as u32;
                }
            }
        }
        let (lands, pair_lands) = landings(&slot, positions.len(), (&first_pair, cliques));
        Some(Ldlt {
            n,
            pinv,
            singles: positions.len(),
            items: cliques.items(),
            lands,
            pair_lands,
            item_values: Vec::new(),
            start: starts.to_vec(),
            rel,
            children,
            // the numbers come with the first factorization (`scatter`)
            lx: Vec::new(),
            upd: Vec::new(),
            row_ptr: sym.row_ptr,
            // positions below n, which fits (checked above)
            rows: sym.rows.iter().map(|&r| r as u32).collect(),
            l_ptr: sym.l_ptr,
            u_ptr: sym.u_ptr,
            d: Vec::new(),
        })
    }

    /// The number of entry values [`Ldlt::factor_values`] takes.
    #[cfg(test)]
    pub(crate) fn entries(&self) -> usize {
        self.singles
    }

    /// Whether `a` has as many entries as this analysis was made for.
    #[cfg(test)]
    pub(crate) fn matches(&self, a: &Triplets) -> bool {
        a.nrows() == self.n && a.len() == self.singles
    }

    /// Factorizes the matrix with the triplets `a` (the pattern analyzed).
    #[cfg(test)]
    pub(crate) fn factor(&mut self, a: &Triplets, zero_tol: f64) -> Option<Inertia> {
        let vals: Vec<f64> = a.entries().map(|(_, _, v)| v).collect();
        self.factor_values(&vals, zero_tol)
    }

    /// Factorizes the matrix whose entry values come in `values`, in the order of the analyzed
    /// entries (an analysis without cliques), and returns its inertia, as
    /// [`Ldlt::factor_cliques`].
    #[cfg(test)]
    pub(crate) fn factor_values(&mut self, values: &[f64], zero_tol: f64) -> Option<Inertia> {
        if values.len() != self.singles || self.items != 0 {
            return None;
        }
        let scale = self.scatter(values);
        self.eliminate(scale, zero_tol)
    }

    /// Factorizes the matrix whose entries given one by one have the values `values` (in the
    /// analyzed order) and whose cliques' pairs (a, b) have ρ·v_a·v_b, v the clique's item
    /// values (`value(t)`: ρBᵀB from the rows of B), and returns its inertia; a pivot below
    /// `zero_tol` times the largest entry counts as zero and is kept at exactly zero. `None`
    /// when the factorization breaks down (a later step would divide by such a pivot) or the
    /// values do not fit the analysis. The pairs are added where they land, never listed.
    pub(crate) fn factor_cliques<T: Copy>(
        &mut self,
        values: &[f64],
        (cliques, value): (&Grouped<T>, impl Fn(T) -> f64),
        rho: f64,
        zero_tol: f64,
    ) -> Option<Inertia> {
        if values.len() != self.singles || cliques.items() != self.items {
            return None;
        }
        let mut scale = self.scatter(values);
        let mut v = std::mem::take(&mut self.item_values);
        v.clear();
        v.extend(cliques.all().iter().map(|&t| value(t)));
        // the largest pair is ρ times the largest item squared
        let most = super::largest_abs(&v);
        scale = scale.max(rho.abs() * most * most);
        for &(s, a, b) in &self.pair_lands {
            self.lx[s as usize] += rho * v[a as usize] * v[b as usize];
        }
        self.item_values = v;
        self.eliminate(scale, zero_tol)
    }

    /// Frees the numbers (the factorization's panels, update matrices and pivots), keeping the
    /// analysis: what a problem keeps between solves ([`super::kept`]). The next factorization
    /// allocates them again, as the first one does.
    pub(crate) fn shed(&mut self) {
        self.item_values = Vec::new();
        self.lx = Vec::new();
        self.upd = Vec::new();
        self.d = Vec::new();
    }

    /// Whether the numbers are there: a factorization has allocated them (the three together)
    /// and they have not been shed since.
    fn has_numbers(&self) -> bool {
        !self.d.is_empty() || self.n == 0
    }

    /// The panels cleared (the numbers allocated where there are none yet) and the first
    /// `values.len()` entries' values added where they land; the largest one's size.
    fn scatter(&mut self, values: &[f64]) -> f64 {
        if self.has_numbers() {
            // each block's update matrix is cleared where it is used
            self.lx.fill(0.0);
        } else {
            // l_ptr and u_ptr end with the totals (they start at 0: never empty)
            self.lx = vec![0.0; self.l_ptr.last().copied().unwrap_or(0)];
            self.upd = vec![0.0; self.u_ptr.last().copied().unwrap_or(0)];
            self.d = vec![0.0; self.n];
        }
        for &(k, s) in &self.lands {
            self.lx[s as usize] += values[k as usize];
        }
        super::largest_abs(values)
    }

    /// The dense eliminations, block by block, of the entries scattered into the panels; the
    /// largest entry's size is `scale`.
    fn eliminate(&mut self, scale: f64, zero_tol: f64) -> Option<Inertia> {
        if !scale.is_finite() {
            return None;
        }
        let tiny = zero_tol * scale.max(f64::MIN_POSITIVE);
        let mut zero = 0;
        for b in 0..self.start.len() - 1 {
            let (s0, ns) = (self.start[b], self.start[b + 1] - self.start[b]);
            let m = self.row_ptr[b + 1] - self.row_ptr[b];
            let t = m - ns;
            let (l0, u0) = (self.l_ptr[b], self.u_ptr[b]);
            // the front, in place: the panel (m × ns, by columns) in `lx` and the update matrix
            // (t × t, by columns, rows and columns the panel's rows past ns) in `upd`; upper
            // triangles are never read. The children's update matrices are added in first.
            let panel = &mut self.lx[l0..l0 + m * ns];
            // the children come before their parent, and so do their update matrices
            let (done, current) = self.upd.split_at_mut(u0);
            let u = &mut current[..t * t];
            u.fill(0.0);
            for &c in self.children.of(b) {
                let nsc = self.start[c + 1] - self.start[c];
                let rel = &self.rel[self.row_ptr[c] + nsc..self.row_ptr[c + 1]];
                let tc = rel.len();
                let uc = &done[self.u_ptr[c]..self.u_ptr[c] + tc * tc];
                for (j, &pj) in rel.iter().enumerate() {
                    // rel increases: the rows at and after j land at or below row pj, in the
                    // panel's column pj or the update matrix's column pj − ns (rows from ns)
                    let pj = pj as usize;
                    let (dst, first) = if pj < ns {
                        (&mut panel[pj * m..(pj + 1) * m], 0)
                    } else {
                        (&mut u[(pj - ns) * t..(pj - ns + 1) * t], ns)
                    };
                    for (&pi, &v) in rel[j..].iter().zip(&uc[j * tc + j..(j + 1) * tc]) {
                        dst[pi as usize - first] += v;
                    }
                }
            }
            // the dense elimination of the block's own columns
            let d = &mut self.d[s0..s0 + ns];
            // small fronts by code compiled for their sizes
            let done = sized_front!(
                (ns, m),
                const (NS, M) => front_sized::<NS, M>(panel, u, d, tiny),
                shape => front(panel, u, d, shape, tiny),
            );
            zero += done?;
        }
        let positive = self.d.iter().filter(|&&v| v > 0.0).count();
        let negative = self.d.iter().filter(|&&v| v < 0.0).count();
        Some(Inertia {
            positive,
            negative,
            zero,
        })
    }

    /// x with A x = b (after [`Ldlt::factor_values`] without zero pivots).
    pub(crate) fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        if !self.has_numbers() || b.len() != n {
            return None;
        }
        let mut x = vec![0.0; n];
        for (old, &new) in self.pinv.iter().enumerate() {
            x[new] = b[old];
        }
        let nb = self.start.len() - 1;
        let panel = |blk: usize| {
            let (s0, ns) = (self.start[blk], self.start[blk + 1] - self.start[blk]);
            let rows = &self.rows[self.row_ptr[blk]..self.row_ptr[blk + 1]];
            let l = &self.lx[self.l_ptr[blk]..self.l_ptr[blk] + rows.len() * ns];
            (s0, ns, rows, l)
        };
        // the values at a block's rows past its own (gathered once per block)
        let widest = (0..nb).map(|b| self.row_ptr[b + 1] - self.row_ptr[b]).max();
        let mut past = vec![0.0; widest.unwrap_or(0)];
        // L y = b
        for blk in 0..nb {
            let (s0, ns, rows, l) = panel(blk);
            let shape = (ns, rows.len());
            sized_front!(
                shape,
                const (NS, M) => forward_sized::<NS, M>(&mut x, s0, (rows, l))?,
                shape => forward(&mut x, s0, (rows, l), shape)?,
            );
        }
        for (v, d) in x.iter_mut().zip(&self.d) {
            if *d == 0.0 {
                return None;
            }
            *v /= d;
        }
        // Lᵀ x = y
        for blk in (0..nb).rev() {
            let (s0, ns, rows, l) = panel(blk);
            let shape = (ns, rows.len());
            sized_front!(
                shape,
                const (NS, M) => backward_sized::<NS, M>(&mut x, s0, (rows, l))?,
                shape => backward(&mut x, s0, (rows, l, &mut past), shape)?,
            );
        }
        let mut out = vec![0.0; n];
        for (old, &new) in self.pinv.iter().enumerate() {
            out[old] = x[new];
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}

/// `$sized` with the sizes `$shape` (a block's own positions and its panel's rows) as the
/// constants `$ns` and `$m` (const generic arguments: loops of known length, unrolled) for the
/// small shapes listed, and `$call` with `$s` the sizes at run time for any other. The list is
/// a body's pose (2 or 3 positions) with up to four rows of B, reaching up to seven rows past:
/// a chain of pinned bars makes (5, 10).
macro_rules! sized_front {
    ($shape:expr, const ($ns:ident, $m:ident) => $sized:expr, $s:ident => $call:expr $(,)?) => {
        sized_front!(
            @shapes $shape,
            ($ns, $m) => $sized,
            $s => $call,
            [
                (2, 2), (2, 3), (2, 4), (2, 5), (2, 6), (2, 7), (2, 8), (2, 9),
                (3, 3), (3, 4), (3, 5), (3, 6), (3, 7), (3, 8), (3, 9), (3, 10),
                (4, 4), (4, 5), (4, 6), (4, 7), (4, 8), (4, 9), (4, 10), (4, 11),
                (5, 5), (5, 6), (5, 7), (5, 8), (5, 9), (5, 10), (5, 11), (5, 12),
                (6, 6), (6, 7), (6, 8), (6, 9), (6, 10), (6, 11), (6, 12), (6, 13),
                (7, 7), (7, 8), (7, 9), (7, 10), (7, 11), (7, 12), (7, 13), (7, 14),
            ]
        )
    };
    (
        @shapes $shape:expr,
        ($cns:ident, $cm:ident) => $sized:expr,
        $s:ident => $call:expr,
        [$(($ns:literal, $m:literal)),* $(,)?]
    ) => {
        match $shape {
            $(($ns, $m) => {
                const $cns: usize = $ns;
                const $cm: usize = $m;
                $sized
            })*
            $s => $call,
        }
    };
}
use sized_front;

/// The dense elimination of a front's `ns` own columns: the panel (`m` × `ns`, by columns)
/// becomes L's columns (unit diagonal) and `d` the pivots, and the update matrix `u` ((m −
/// ns)², by columns) takes the Schur complement; the number of zero pivots (at most `tiny`,
/// kept at exactly zero), or `None` where one would divide what does not vanish.
#[inline(always)]
fn front(
    panel: &mut [f64],
    u: &mut [f64],
    d: &mut [f64],
    (ns, m): (usize, usize),
    tiny: f64,
) -> Option<usize> {
    let t = m - ns;
    let panel = panel.get_mut(..m * ns)?;
    let u = u.get_mut(..t * t)?;
    let d = d.get_mut(..ns)?;
    let mut zero = 0;
    for j in 0..ns {
        let (left, right) = panel.split_at_mut((j + 1) * m);
        let col = &mut left[j * m..];
        let dj = match pivot(col, j, tiny)? {
            Some(dj) => {
                let below = &mut col[j + 1..];
                let inv = 1.0 / dj;
                for v in below.iter_mut() {
                    *v *= inv;
                }
                // the rank-one update of every column to its right (below row j): the panel's
                // own columns, then the update matrix's (its rows only)
                let (own, rest) = below.split_at(ns - j - 1);
                rank_one_update((right, m, j + 1), own, below, dj);
                rank_one_update((u, t, 0), rest, rest, dj);
                dj
            }
            None => {
                zero += 1;
                0.0
            }
        };
        col[j] = 1.0;
        d[j] = dj;
    }
    Some(zero)
}

/// Column `j`'s pivot (the column from row 0, in a front's panel): `Some(Some(d))` for one to
/// divide by, `Some(None)` for a zero one (at most `tiny`: the rows below it, which must vanish
/// too, are set to exactly zero), `None` where it is not finite or what it would divide does
/// not vanish.
#[inline(always)]
fn pivot(col: &mut [f64], j: usize, tiny: f64) -> Option<Option<f64>> {
    let dj = col[j];
    if !dj.is_finite() {
        return None;
    }
    if dj.abs() <= tiny {
        let below = &mut col[j + 1..];
        if below.iter().any(|v| v.abs() > tiny) {
            return None;
        }
        below.fill(0.0);
        return Some(None);
    }
    Some(Some(dj))
}

/// [`front`] for a shape known when compiling (`NS` own columns, `M` rows), with loops of
/// constant length that the compiler unrolls and vectorizes: the same operations in the same
/// order on every entry that is read later (the panel's columns on and below their diagonals,
/// the update matrix's on and below its own), so the same numbers to the bit. Entries above the
/// diagonals are never read ([`Ldlt::solve`] and the parents' extend-adds read the lower
/// triangles); the panel's loops run over whole columns and write them too, which is cheaper
/// than bounds that move.
#[inline(always)]
fn front_sized<const NS: usize, const M: usize>(
    panel: &mut [f64],
    u: &mut [f64],
    d: &mut [f64],
    tiny: f64,
) -> Option<usize> {
    let t = M - NS;
    let panel = panel.get_mut(..M * NS)?;
    let u = u.get_mut(..t * t)?;
    let d = d.get_mut(..NS)?;
    let mut zero = 0;
    for j in 0..NS {
        let (left, right) = panel.split_at_mut((j + 1) * M);
        let col = &mut left[j * M..];
        let dj = match pivot(col, j, tiny)? {
            None => {
                zero += 1;
                0.0
            }
            Some(dj) => {
                // the whole column scaled (rows above j are not read; row j becomes 1 below)
                let inv = 1.0 / dj;
                for v in col.iter_mut() {
                    *v *= inv;
                }
                // a copy: the compiler cannot tell that the columns updated do not overlap it
                let l: [f64; M] = (&*col).try_into().ok()?;
                // the own columns to the right (whole columns), then the update matrix's
                sized_update((right, M, j + 1), &l, &l, dj);
                sized_update((u, t, NS), &l, &l[NS..], dj);
                dj
            }
        };
        col[j] = 1.0;
        d[j] = dj;
    }
    Some(zero)
}

/// [`front_sized`]'s rank-one update: column k of `columns` (columns of `stride` numbers, as
/// many as there are) less d·l_{from+k}·x, whole, a column skipped where its l is zero (as
/// [`rank_one_update`] skips it).
#[inline(always)]
fn sized_update((columns, stride, from): (&mut [f64], usize, usize), l: &[f64], x: &[f64], d: f64) {
    if stride == 0 {
        // the last block has no update matrix
        return;
    }
    for (k, column) in columns.chunks_exact_mut(stride).enumerate() {
        let lk = l[from + k];
        if lk == 0.0 {
            continue;
        }
        let g = d * lk;
        for (v, &xi) in column.iter_mut().zip(x) {
            *v -= g * xi;
        }
    }
}

/// L y = b over one block (its first position `s0`, its panel rows and columns of L): its own
/// positions by the unit triangle, then each later row by what it takes from them (in the
/// order of the block's columns). `None` where the sizes do not fit (never, by the analysis).
#[inline(always)]
fn forward(
    x: &mut [f64],
    s0: usize,
    (rows, l): (&[u32], &[f64]),
    (ns, m): (usize, usize),
) -> Option<()> {
    let (rows, l) = (rows.get(..m)?, l.get(..m * ns)?);
    // the rows past a block's own come after it in the order
    let (head, tail) = x.split_at_mut(s0 + ns);
    let own = head.get_mut(s0..)?;
    for j in 0..ns {
        let xj = own[j];
        for i in j + 1..ns {
            own[i] -= l[j * m + i] * xj;
        }
    }
    for i in ns..m {
        let v = tail.get_mut((rows[i] as usize).checked_sub(s0 + ns)?)?;
        for (j, &xj) in own.iter().enumerate() {
            *v -= l[j * m + i] * xj;
        }
    }
    Some(())
}

/// [`forward`] for a shape known when compiling, the block's own values in a local copy (the
/// compiler cannot tell them from L's numbers): the same operations in the same order.
#[inline(always)]
fn forward_sized<const NS: usize, const M: usize>(
    x: &mut [f64],
    s0: usize,
    (rows, l): (&[u32], &[f64]),
) -> Option<()> {
    let (rows, l) = (rows.get(..M)?, l.get(..M * NS)?);
    let (head, tail) = x.split_at_mut(s0 + NS);
    let own: &mut [f64; NS] = head.get_mut(s0..)?.try_into().ok()?;
    let mut o = *own;
    for j in 0..NS {
        let xj = o[j];
        for i in j + 1..NS {
            o[i] -= l[j * M + i] * xj;
        }
    }
    *own = o;
    for i in NS..M {
        let v = tail.get_mut((rows[i] as usize).checked_sub(s0 + NS)?)?;
        let mut s = *v;
        for j in 0..NS {
            s -= l[j * M + i] * o[j];
        }
        *v = s;
    }
    Some(())
}

/// [`backward`] for a shape known when compiling, the later rows' values and the block's own in
/// local arrays: the same operations in the same order.
#[inline(always)]
fn backward_sized<const NS: usize, const M: usize>(
    x: &mut [f64],
    s0: usize,
    (rows, l): (&[u32], &[f64]),
) -> Option<()> {
    let (rows, l) = (rows.get(..M)?, l.get(..M * NS)?);
    let (head, tail) = x.split_at_mut(s0 + NS);
    let mut past = [0.0f64; M];
    for i in NS..M {
        past[i] = *tail.get((rows[i] as usize).checked_sub(s0 + NS)?)?;
    }
    let own: &mut [f64; NS] = head.get_mut(s0..)?.try_into().ok()?;
    let mut o = *own;
    for j in (0..NS).rev() {
        let col = &l[j * M..(j + 1) * M];
        let mut s = o[j];
        for i in j + 1..NS {
            s -= col[i] * o[i];
        }
        for i in NS..M {
            s -= col[i] * past[i];
        }
        o[j] = s;
    }
    *own = o;
    Some(())
}

/// Lᵀ x = y over one block: the later rows' values gathered into `past`, then its own
/// positions from the last, each taking its column's rows in order.
#[inline(always)]
fn backward(
    x: &mut [f64],
    s0: usize,
    (rows, l, past): (&[u32], &[f64], &mut [f64]),
    (ns, m): (usize, usize),
) -> Option<()> {
    let (rows, l, past) = (rows.get(..m)?, l.get(..m * ns)?, past.get_mut(..m)?);
    let (head, tail) = x.split_at_mut(s0 + ns);
    for i in ns..m {
        past[i] = *tail.get((rows[i] as usize).checked_sub(s0 + ns)?)?;
    }
    let own = head.get_mut(s0..)?;
    for j in (0..ns).rev() {
        let col = &l[j * m..(j + 1) * m];
        let mut s = own[j];
        for i in j + 1..ns {
            s -= col[i] * own[i];
        }
        for i in ns..m {
            s -= col[i] * past[i];
        }
        own[j] = s;
    }
    Some(())
}

/// Subtracts d·l_k·x from column k of `columns` (columns of `stride` numbers one after the
/// other; x from row `from` down) for every l_k of `l`; a structural zero l_k of the front
/// leaves its column as it is.
#[inline(always)]
fn rank_one_update(
    (columns, stride, from): (&mut [f64], usize, usize),
    l: &[f64],
    x: &[f64],
    d: f64,
) {
    if l.is_empty() {
        // nothing to update (the last block has no update matrix: stride 0)
        return;
    }
    for (column, &lk) in columns.chunks_exact_mut(stride).zip(l) {
        if lk == 0.0 {
            continue;
        }
        let g = d * lk;
        for (v, &xi) in column[from..].iter_mut().zip(x) {
            *v -= g * xi;
        }
    }
}

/// Whether dense blocks holding `numbers` numbers and taking `flops` multiply-adds are
/// proportionate to a matrix of `entries` entries. Blocks that fill in far beyond the matrix (a
/// hub joined to thousands of bodies: every row of B after it couples with every other) are
/// refused, so that memory and time stay proportional to the mechanism; the caller's LU, which
/// pivots, solves those.
fn within_budget(numbers: usize, flops: usize, entries: usize) -> bool {
    numbers
        <= FILL_BUDGET
            .saturating_mul(entries)
            .saturating_add(FILL_FLOOR)
        && flops
            <= FLOP_BUDGET
                .saturating_mul(entries)
                .saturating_add(FLOP_FLOOR)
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
        let (order, _) = block_order(
            &[0, 1],
            2,
            std::iter::empty(),
            (&touches, |c| c),
            RowsAfter::Last,
        )
        .unwrap();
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

    /// A chain of 12 three-coordinate groups, each coupled to the next, with two rows of B per
    /// joint between neighbours and an indefinite first block: the multifrontal solve against
    /// nalgebra's dense LU, and the inertia against the eigenvalues.
    #[test]
    fn a_chain_saddle_system_solves_and_counts_like_the_dense_matrix() {
        let (groups, per) = (12usize, 3usize);
        let nfirst = groups * per;
        let nrows = 2 * (groups - 1);
        let n = nfirst + nrows;
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut k = Triplets::new(n, n, 16 * n);
        let mut put = |k: &mut Triplets, r: usize, c: usize, v: f64| {
            k.push(r, c, v);
            dense[(r, c)] += v;
            if r != c {
                k.push(c, r, v);
                dense[(c, r)] += v;
            }
        };
        for g in 0..groups {
            for a in 0..per {
                let i = g * per + a;
                put(&mut k, i, i, 2.0 * next() + if a == 1 { -0.5 } else { 0.5 });
                for b in 0..a {
                    put(&mut k, i, g * per + b, 0.3 * next());
                }
                if g + 1 < groups {
                    put(&mut k, i, (g + 1) * per + a, 0.2 * next());
                }
            }
        }
        let mut touches = Vec::new();
        for j in 0..groups - 1 {
            for row in 0..2 {
                let r = nfirst + 2 * j + row;
                for c in [
                    j * per + row,
                    j * per + 2,
                    (j + 1) * per + row,
                    (j + 1) * per + 2,
                ] {
                    put(&mut k, r, c, next());
                    touches.push((r - nfirst, c));
                }
            }
        }
        let group: Vec<usize> = (0..nfirst).map(|i| i / per).collect();
        let touches = Grouped::new(nrows, touches.into_iter());
        let edges = k
            .entries()
            .map(|(r, c, _)| (r, c))
            .filter(|&(r, c)| r < nfirst && c < nfirst);
        let (order, starts) =
            block_order(&group, groups, edges, (&touches, |c| c), RowsAfter::Last).unwrap();
        assert_eq!(starts.len(), groups + 1, "one block per group: {starts:?}");
        let positions: Vec<(usize, usize)> = k.entries().map(|(r, c, _)| (r, c)).collect();
        let none = Grouped::<usize>::new(0, std::iter::empty());
        let mut f =
            Ldlt::analyze_positions(n, &positions, (&none, |i| i), &order, &starts).unwrap();
        let inertia = f.factor(&k, 1e-14).unwrap();
        let eig = dense.clone().symmetric_eigen().eigenvalues;
        let positive = eig.iter().filter(|&&v| v > 0.0).count();
        let negative = eig.iter().filter(|&&v| v < 0.0).count();
        assert_eq!(
            (inertia.positive, inertia.negative, inertia.zero),
            (positive, negative, 0)
        );
        let b: Vec<f64> = (0..n).map(|_| next()).collect();
        let x = f.solve(&b).unwrap();
        let want = dense.lu().solve(&nalgebra::DVector::from_vec(b)).unwrap();
        for (i, (a, w)) in x.iter().zip(want.iter()).enumerate() {
            assert!(
                (a - w).abs() <= 1e-10 * (1.0 + w.abs()),
                "x[{i}] = {a}, dense LU {w}"
            );
        }
    }

    /// The pairs of each row of B given as cliques land where the same pairs given one by one
    /// do, a clique whose member repeats a position adding both of its pairs there; factorized
    /// from the rows' values (ρ·b_a·b_b added where they land), the pivots and solutions are
    /// those of the pairs listed one by one.
    #[test]
    fn cliques_are_analyzed_and_factorized_like_their_pairs_one_by_one() {
        let (groups, per) = (9usize, 3usize);
        let nfirst = groups * per;
        let nrows = 2 * (groups - 1);
        let n = nfirst + nrows;
        let rho = 0.7;
        let mut positions: Vec<(usize, usize)> = Vec::new();
        let mut values: Vec<f64> = Vec::new();
        let mut put = |r: usize, c: usize, v: f64| {
            positions.push((r, c));
            values.push(v);
            if r != c {
                positions.push((c, r));
                values.push(v);
            }
        };
        for i in 0..nfirst {
            put(i, i, 1.0 + (i % 4) as f64);
        }
        let mut touches = Vec::new();
        for j in 0..groups - 1 {
            for row in 0..2 {
                let r = nfirst + 2 * j + row;
                // the last column twice: a row whose gradient names one position twice
                let cols = [
                    j * per + row,
                    j * per + 2,
                    (j + 1) * per + row,
                    (j + 1) * per + 2,
                ];
                for (k, c) in cols.into_iter().chain([(j + 1) * per + 2]).enumerate() {
                    let v = 0.5 + 0.1 * k as f64 - 0.05 * j as f64;
                    put(r, c, v);
                    touches.push((r - nfirst, (c, v)));
                }
            }
        }
        let touches = Grouped::new(nrows, touches.into_iter());
        // the pairs, row by row, k² each: ρ b_a b_b
        let mut one_by_one = positions.clone();
        let mut all_values = values.clone();
        for i in 0..nrows {
            let row = touches.of(i);
            for &(c1, v1) in row {
                for &(c2, v2) in row {
                    one_by_one.push((c1, c2));
                    all_values.push(rho * v1 * v2);
                }
            }
        }
        let group: Vec<usize> = (0..nfirst).map(|i| i / per).collect();
        let edges = std::iter::empty();
        let (order, starts) = block_order(
            &group,
            groups,
            edges,
            (&touches, |(c, _)| c),
            RowsAfter::Last,
        )
        .unwrap();
        let none = Grouped::<usize>::new(0, std::iter::empty());
        let mut a =
            Ldlt::analyze_positions(n, &one_by_one, (&none, |i| i), &order, &starts).unwrap();
        let cliques = (&touches, |(c, _): (usize, f64)| c);
        let mut b = Ldlt::analyze_positions(n, &positions, cliques, &order, &starts).unwrap();
        assert_eq!(b.entries(), positions.len());
        assert_eq!(b.pair_lands.len(), a.lands.len() - b.lands.len());
        let ia = a.factor_values(&all_values, 1e-14).unwrap();
        assert!(
            b.factor_values(&values, 1e-14).is_none(),
            "the pairs' values are missing"
        );
        assert_eq!(
            ia.negative, nrows,
            "J_ρ of a positive first block: one negative per row"
        );
        let rhs: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let want = a.solve(&rhs).unwrap();
        let ic = b
            .factor_cliques(&values, (&touches, |(_, v): (usize, f64)| v), rho, 1e-14)
            .unwrap();
        assert_eq!(ic, ia);
        for (x, w) in b.solve(&rhs).unwrap().iter().zip(&want) {
            assert!((x - w).abs() <= 1e-13 * w.abs().max(1.0), "{x} against {w}");
        }
    }

    /// A hub body joined to 3000 others, the hub eliminated last: every row of B would sit in
    /// the hub's dense block (6003² numbers and 6003³ multiply-adds, far beyond the matrix's
    /// 10⁵ entries), so the analysis refuses it rather than fill memory and time; 200 spokes
    /// (403² numbers, 403³ multiply-adds) are still factorized.
    #[test]
    fn a_hub_that_would_fill_in_quadratically_is_refused() {
        assert!(hub_analysis(3000).is_none());
        assert!(hub_analysis(200).is_some());
    }

    /// The analysis of a hub joined to `spokes` bodies by two rows of B each.
    fn hub_analysis(spokes: usize) -> Option<Ldlt> {
        let nfirst = 3 * (spokes + 1);
        let n = nfirst + 2 * spokes;
        let mut positions: Vec<(usize, usize)> = (0..nfirst).map(|i| (i, i)).collect();
        for s in 0..spokes {
            for row in 0..2 {
                let r = nfirst + 2 * s + row;
                // the spoke's pose and the hub's (the last group)
                for c in [3 * s + row, 3 * s + 2, 3 * spokes + row, 3 * spokes + 2] {
                    positions.extend([(r, c), (c, r)]);
                }
            }
        }
        // spokes first, the hub last, every pin row after the hub (in the hub's block)
        let order: Vec<usize> = (0..n).collect();
        let mut starts: Vec<usize> = (0..=spokes).map(|s| 3 * s).collect();
        starts.push(n);
        let none = Grouped::<usize>::new(0, std::iter::empty());
        Ldlt::analyze_positions(n, &positions, (&none, |i| i), &order, &starts)
    }
    /// The fronts compiled for their sizes give what the general one gives, to the bit, on
    /// every entry read later (lower triangles, pivots, the zero-pivot count): symmetric fronts
    /// of pseudo-random numbers, some columns with structural zeros, some pivots zero (with
    /// their column), of every listed shape and one past the list.
    #[test]
    fn fronts_compiled_for_their_sizes_match_the_general_one_to_the_bit() {
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let tiny = 1e-12;
        let mut shapes = 0;
        for trial in 0..40 {
            for ns in 2..=8usize {
                for m in ns..ns + 9 {
                    // a symmetric matrix m × m, by columns: the panel is its first ns columns,
                    // the update matrix starts from the trailing block's numbers
                    let mut a = vec![0.0; m * m];
                    for c in 0..m {
                        for r in c..m {
                            let v = if (r + c + trial) % 5 == 0 {
                                0.0
                            } else {
                                next()
                            };
                            a[c * m + r] = v;
                            a[r * m + c] = v;
                        }
                    }
                    if trial % 4 == 1 {
                        // a zero pivot with nothing below it
                        let z = trial % ns;
                        for r in 0..m {
                            a[z * m + r] = 0.0;
                            a[r * m + z] = 0.0;
                        }
                    }
                    let t = m - ns;
                    let panel: Vec<f64> = a[..m * ns].to_vec();
                    let u: Vec<f64> = (0..t * t)
                        .map(|k| a[(ns + k / t) * m + ns + k % t])
                        .collect();
                    let (mut p1, mut u1, mut d1) = (panel.clone(), u.clone(), vec![0.0; ns]);
                    let (mut p2, mut u2, mut d2) = (panel, u, vec![0.0; ns]);
                    let general = front(&mut p1, &mut u1, &mut d1, (ns, m), tiny);
                    let sized = sized_front!(
                        (ns, m),
                        const (NS, M) => front_sized::<NS, M>(&mut p2, &mut u2, &mut d2, tiny),
                        shape => front(&mut p2, &mut u2, &mut d2, shape, tiny),
                    );
                    assert_eq!(general, sized, "{ns} {m}");
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&d1), bits(&d2), "{ns} {m}");
                    for c in 0..ns {
                        assert_eq!(
                            bits(&p1[c * m + c..(c + 1) * m]),
                            bits(&p2[c * m + c..(c + 1) * m])
                        );
                    }
                    for c in 0..t {
                        assert_eq!(
                            bits(&u1[c * t + c..(c + 1) * t]),
                            bits(&u2[c * t + c..(c + 1) * t])
                        );
                    }
                    shapes += 1;
                }
            }
        }
        assert_eq!(shapes, 40 * 7 * 9);
    }
}
