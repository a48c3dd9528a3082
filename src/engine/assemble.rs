//! Assembly in maximal coordinates: where the guess does not meet the joints and the known
//! coordinates (a coordinate's value far from the bodies' guesses), the poses near it that do,
//! before Newton on the equilibrium starts. Gauss–Newton with minimum-norm steps on the
//! dimensionless unknowns: [[I, Cᵀ], [C, 0]] [δ; μ] = [0; −c], C = [Φ_p; s_p] the rows of the
//! Newton matrix that hold the joints and the known coordinates, c = [Φ(p); s(p) − q] their
//! residual; one sparse L D Lᵀ per step, the step limited as Newton's. The dense path's
//! position analysis does the same before its Newton on Q(q); without it the engine's Newton
//! starts where the equations of motion and of closure are both far from met, and on a long
//! chain with one link's angle given it finds no equilibrium (or an unstable one far away).

use super::saddle::Saddle;
use crate::solver::{step_fraction, ScaledResidual};
use crate::sparse::{SaddleSolve, Triplets};
use crate::tolerances::{MAXIMAL_ASSEMBLY_ITERATIONS, MAXIMAL_ASSEMBLY_TOL, NEWTON_STALL_WINDOW};
use nalgebra::DVector;

/// The poses that meet the joints and the known coordinates, near `p0`; `None` where `p0`
/// meets them already (to [`MAXIMAL_ASSEMBLY_TOL`]: it is kept as it is) or where the iteration does
/// not get there (Newton then starts from `p0`, as without this).
pub(crate) fn assembled(sys: &Saddle, p0: &[f64]) -> Option<Vec<f64>> {
    let np = sys.positions();
    let nc = sys.equations() - np;
    let (nl, nu) = (
        sys.constraint_rows(),
        sys.len() - np - sys.constraint_rows(),
    );
    let mut x = sys.scaled(p0, &vec![0.0; nl], &vec![0.0; nu]);
    let (mut worst, mut r) = closure_residual(sys, x.as_slice())?;
    if worst <= MAXIMAL_ASSEMBLY_TOL {
        return None;
    }
    let limits = sys.step_limits().rows(0, np).into_owned();
    let (group, ngroups) = sys.groups();
    let mut linear = SaddleSolve::new(np, group, ngroups);
    let mut seen = vec![worst];
    for _ in 0..MAXIMAL_ASSEMBLY_ITERATIONS {
        let j = sys.scaled_jacobian(x.as_slice());
        let m = minimum_norm_matrix(&j, np, nc);
        let mut rhs = vec![0.0; np + nc];
        for (b, v) in rhs[np..].iter_mut().zip(&r[np..]) {
            *b = -v;
        }
        let sol = linear.least_squares(&m, &rhs)?;
        let delta = DVector::from_column_slice(&sol[..np]);
        if !delta.iter().all(|v| v.is_finite()) {
            return None;
        }
        let t = step_fraction(&delta, &limits);
        for (xi, d) in x.iter_mut().zip(delta.iter()) {
            *xi += t * d;
        }
        (worst, r) = closure_residual(sys, x.as_slice())?;
        if worst <= MAXIMAL_ASSEMBLY_TOL {
            let (p, _, _) = sys.split(x.as_slice());
            return Some(p);
        }
        seen.push(worst);
        // stalled: the residual has not halved in the window (the joints cannot be met here)
        if seen.len() > NEWTON_STALL_WINDOW
            && worst > 0.5 * seen[seen.len() - 1 - NEWTON_STALL_WINDOW]
        {
            return None;
        }
    }
    None
}

/// The largest residual of the joints' and the known coordinates' rows at the scaled unknowns
/// `xs` (dimensionless: lengths by L), and the whole residual; `None` where it is not finite.
fn closure_residual(sys: &Saddle, xs: &[f64]) -> Option<(f64, Vec<f64>)> {
    let r = sys.scaled_residual(xs);
    let worst = r[sys.positions()..]
        .iter()
        .fold(0.0f64, |w, v| w.max(v.abs()));
    worst.is_finite().then_some((worst, r))
}

/// [[I, Cᵀ], [C, 0]] from the Newton matrix `j`: C its rows past the `np` positions (the
/// joints' and the known coordinates' `nc` rows), in the positions' columns.
fn minimum_norm_matrix(j: &Triplets, np: usize, nc: usize) -> Triplets {
    let mut m = Triplets::new(np + nc, np + nc, np + 2 * j.len() / 3);
    for i in 0..np {
        m.push(i, i, 1.0);
    }
    for (r, c, v) in j.entries() {
        if r >= np && c < np {
            m.push(r, c, v);
            m.push(c, r, v);
        }
    }
    m
}
