//! Stability of an equilibrium from the reduced stiffness K = −∂Q/∂q: stable when every
//! eigenvalue is positive, unstable when one is negative.

use crate::equilibrium::{Equilibrium, Evaluation};
use crate::solution::{Stability, StabilityKind};
use crate::tolerances::NEUTRAL_STIFFNESS;
use nalgebra::DMatrix;

pub(super) fn stability(eq: &Equilibrium, ev: &Evaluation, scale: f64) -> Stability {
    let n = eq.k.coords.len();
    if n == 0 {
        // a structure: nothing moves, so there is no stiffness to be definite or not
        return Stability {
            kind: StabilityKind::Rigid,
            eigenvalues: vec![],
        };
    }
    let Ok(d) = eq.coordinate_derivatives(ev) else {
        return Stability {
            kind: StabilityKind::Unknown,
            eigenvalues: vec![],
        };
    };
    let mut kmat = DMatrix::zeros(n, n);
    for r in 0..n {
        for c in 0..n {
            kmat[(r, c)] = -d[(r, c)] * eq.weight(r) * eq.weight(c);
        }
    }
    let sym = (&kmat + kmat.transpose()) * 0.5;
    if !sym.iter().all(|v| v.is_finite()) {
        return Stability {
            kind: StabilityKind::Unknown,
            eigenvalues: vec![],
        };
    }
    let eig = sym.symmetric_eigen().eigenvalues;
    let mut e: Vec<f64> = eig.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    let tol = NEUTRAL_STIFFNESS * scale.max(f64::MIN_POSITIVE);
    let kind = if e.iter().any(|&v| v < -tol) {
        StabilityKind::Unstable
    } else if e.iter().all(|&v| v > tol) {
        StabilityKind::Stable
    } else {
        StabilityKind::Neutral
    };
    Stability {
        kind,
        eigenvalues: e,
    }
}
