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

use super::ldlt::{block_order, Inertia, Ldlt};
use super::lu::{SparseLu, Triplets};
use crate::solver::LinearSolve;
use nalgebra::DVector;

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
    /// Whether the pattern the factorization was analyzed for was found symmetric (the loads'
    /// kinds, not their values, decide it: checked once per pattern).
    symmetric: Option<bool>,
    /// J_ρ's storage, reused from step to step.
    buffer: Triplets,
    ldlt: Option<Ldlt>,
    lu: SparseLu,
}

/// J_ρ with the rows of B and ρ (signed).
struct Augmented {
    j: Triplets,
    b: Vec<Vec<(usize, f64)>>,
    rho: f64,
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
            symmetric: None,
            buffer: Triplets::new(0, 0, 0),
            ldlt: None,
            lu: SparseLu::default(),
        }
    }

    /// For a positive definite K (least squares, K = I): J_ρ = [[K + ρBᵀB, Bᵀ], [B, 0]].
    pub(crate) fn positive(np: usize, group: Vec<usize>, ngroups: usize) -> Self {
        SaddleSolve {
            sign: 1.0,
            ..SaddleSolve::new(np, group, ngroups)
        }
    }

    /// J_ρ, when `jac` has the saddle form (square, zero lower-right block) and is symmetric.
    fn augmented(&mut self, jac: &Triplets, rho_factor: f64) -> Option<Augmented> {
        let (n, np) = (jac.nrows(), self.np);
        if jac.ncols() != n || n < np {
            return None;
        }
        let m = n - np;
        let mut b: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
        let mut diag: f64 = 0.0;
        for (r, c, v) in jac.entries() {
            if r >= np {
                if c >= np {
                    return None;
                }
                b[r - np].push((c, v));
            } else if r == c {
                diag = diag.max(v.abs());
            }
        }
        let known = self.ldlt.as_ref().is_some_and(|f| f.matches_prefix(jac));
        let symmetric = match self.symmetric {
            Some(s) if known => s,
            _ => {
                let s = is_symmetric(jac);
                self.symmetric = Some(s);
                s
            }
        };
        if !symmetric {
            return None;
        }
        let rho = diag.max(1.0) * rho_factor * self.sign;
        let extra: usize = b.iter().map(|row| row.len() * row.len()).sum();
        let mut j = std::mem::replace(&mut self.buffer, Triplets::new(0, 0, 0));
        j.reset(n, n, jac.entries().count() + extra);
        for (r, c, v) in jac.entries() {
            j.push(r, c, v);
        }
        for row in &b {
            for &(c1, v1) in row {
                for &(c2, v2) in row {
                    j.push(c1, c2, rho * v1 * v2);
                }
            }
        }
        Some(Augmented { j, b, rho })
    }

    /// Factorizes J_ρ (analyzing its pattern when it is new) and returns J's inertia.
    fn factor(&mut self, aug: &Augmented, zero_tol: f64) -> Option<Inertia> {
        if !self.ldlt.as_ref().is_some_and(|f| f.matches(&aug.j)) {
            let touches: Vec<Vec<usize>> = aug
                .b
                .iter()
                .map(|row| row.iter().map(|&(c, _)| c).collect())
                .collect();
            let edges = aug
                .j
                .entries()
                .filter(|&(r, c, _)| r < self.np && c < self.np)
                .map(|(r, c, _)| (r, c));
            let order = block_order(&self.group, self.ngroups, edges, &touches)?;
            self.ldlt = Some(Ldlt::analyze(&aug.j, &order)?);
        }
        self.ldlt.as_mut()?.factor(&aug.j, zero_tol)
    }

    /// The inertia of the saddle-point matrix `jac` (its loads held), or `None` when it is not
    /// of the saddle form or the factorization breaks down.
    pub(crate) fn inertia(&mut self, jac: &Triplets, zero_tol: f64) -> Option<Inertia> {
        // a pivot can vanish by coincidence where K is indefinite: another ρ changes the
        // pivots, not the count
        [1.0, 10.0, 0.1, 100.0].iter().find_map(|&f| {
            let aug = self.augmented(jac, f)?;
            let i = self.factor(&aug, zero_tol);
            self.buffer = aug.j;
            i
        })
    }

    /// The solution of the symmetric saddle-point system `m` x = b whose first block is
    /// positive definite (least squares: I), on the pattern this solve has analyzed.
    pub(crate) fn least_squares(&mut self, m: &Triplets, b: &[f64]) -> Option<Vec<f64>> {
        let sign = std::mem::replace(&mut self.sign, 1.0);
        let x = self.solve(m, &DVector::from_column_slice(b));
        self.sign = sign;
        x.map(|x| x.as_slice().to_vec())
    }

    /// x = T J_ρ⁻¹ Tᵀ b.
    fn ldlt_solve(&self, aug: &Augmented, b: &[f64]) -> Option<Vec<f64>> {
        let np = self.np;
        let half = 0.5 * aug.rho;
        let mut tb = b.to_vec();
        for (i, row) in aug.b.iter().enumerate() {
            let bl = b[np + i];
            for &(c, v) in row {
                tb[c] += half * v * bl;
            }
        }
        let mut y = self.ldlt.as_ref()?.solve(&tb)?;
        for (i, row) in aug.b.iter().enumerate() {
            let by: f64 = row.iter().map(|&(c, v)| v * y[c]).sum();
            y[np + i] += half * by;
        }
        Some(y)
    }
}

impl SaddleSolve {
    /// J x = b through J_ρ, refined once; `None` where the factorization breaks down or the
    /// refined solution does not hold to 1e-8.
    fn refined(&mut self, aug: &Augmented, jac: &Triplets, b: &[f64]) -> Option<Vec<f64>> {
        self.factor(aug, 0.0)?;
        let mut x = self.ldlt_solve(aug, b)?;
        let (r, _) = residual(jac, &x, b);
        let d = self.ldlt_solve(aug, &r)?;
        for (x, d) in x.iter_mut().zip(&d) {
            *x += d;
        }
        (residual(jac, &x, b).1 <= 1e-8).then_some(x)
    }
}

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
    let bn = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rn = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (r, rn / bn.max(f64::MIN_POSITIVE))
}

impl LinearSolve for SaddleSolve {
    type Matrix = Triplets;
    fn solve(&mut self, jac: &Triplets, b: &DVector<f64>) -> Option<DVector<f64>> {
        let b = b.as_slice();
        if let Some(aug) = self.augmented(jac, 1.0) {
            let x = self.refined(&aug, jac, b);
            self.buffer = aug.j;
            if let Some(x) = x {
                return Some(DVector::from_vec(x));
            }
        }
        let f = self.lu.factor(jac)?;
        f.solve(b).map(DVector::from_vec)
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
