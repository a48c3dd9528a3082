//! Pseudo-transient continuation (Kelley and Keyes' Ψtc) for where Newton from the guess and
//! the continuation in t both stall: a large load far from the guess, which carries the
//! Newton homotopy's path through turning points (a chain pulled sideways by a force many
//! times its weight, which snaps through).
//!
//! Each step is a backward-Euler step of the motion in which the unbalanced forces move the
//! bodies against a viscous drag, the joints held: (K − σ I) δp + Bᵀ δλ = −r_p, B δp = −Φ.
//! The drag σ makes the first block definite (σ large: a short step down the potential, σ
//! small: Newton's step), and it falls as the residual does (switched evolution relaxation:
//! σ ← σ ‖r_new‖ / ‖r_old‖, and by a constant factor), so the last steps are Newton's and
//! converge as fast. It goes to an
//! equilibrium the drag can settle in, a stable one where the loads are conservative. The
//! engine's Newton then finishes at the problem's tolerance. The steps keep the engine's step
//! limit, and the saddle-point matrix keeps its symmetric form (the same L D Lᵀ).

use super::saddle::Saddle;
use super::{budget, run, Offset, Run};
use crate::error::Error;
use crate::model::Model;
use crate::solver::{LinearSolve, ScaledResidual};
use crate::sparse::SaddleSolve;
use crate::tolerances::CONTINUATION_STAGE_TOL;
use argmin::core::Jacobian;
use nalgebra::DVector;
use std::time::Instant;

/// At most this many relaxation steps (and no more than `settings.max_iterations`).
const MAX_STEPS: u64 = 400;
/// The first drag, in the engine's dimensionless units (forces by the load scale, lengths by
/// the length scale: the stiffness of a load of the scale over a length of the scale).
const FIRST_DRAG: f64 = 1.0;
/// A step may raise the residual this many times before the drag is raised instead.
const GROWTH: f64 = 10.0;
/// Each step taken lowers the drag by this factor besides the residual's ratio. Measured on
/// the closed chain pulled sideways (100, 300, 1000 links) and started folded (300): 0.4–0.8
/// reach every one in 8–32 steps; at 0.3 the steps turn into Newton's too soon and stall; the
/// residual's ratio alone (1) takes 251 steps at 100 links and does not get there at 300.
const SHRINK: f64 = 0.6;

/// The drag after a step that failed (a singular matrix, or a residual grown past
/// [`GROWTH`]): four times larger, and never below a millionth of the first (the drag may
/// have fallen to nothing on the way to Newton's steps).
fn raised(drag: f64) -> f64 {
    (4.0 * drag).max(1e-6 * FIRST_DRAG)
}

/// From `x0`, relaxation steps until the residual is [`CONTINUATION_STAGE_TOL`], then Newton at
/// the problem's tolerance: the run that converged, or `None`.
///
/// # Errors
/// As the Newton runs.
pub(super) fn relax(
    sys: &Saddle,
    x0: DVector<f64>,
    mut linear: SaddleSolve,
    model: &Model,
    deadline: Instant,
) -> Result<Option<Run>, Error> {
    let np = sys.positions();
    let limits = sys.step_limits();
    let residual = |x: &DVector<f64>| {
        let r = DVector::from_vec(sys.scaled_residual(x.as_slice()));
        let cost = sys.cost_of(x.as_slice(), r.as_slice());
        (r, cost)
    };
    let mut x = x0;
    let (mut r, mut cost) = residual(&x);
    let mut drag = FIRST_DRAG;
    let max_steps = model.max_iterations.min(MAX_STEPS);
    let mut steps = 0u64;
    while cost > CONTINUATION_STAGE_TOL {
        if steps >= max_steps || Instant::now() >= deadline || !cost.is_finite() {
            return Ok(None);
        }
        steps += 1;
        let Ok(mut jac) = sys.jacobian(&x) else {
            return Ok(None);
        };
        for i in 0..np {
            jac.push(i, i, -drag);
        }
        let delta = linear
            .solve(&jac, &-&r)
            .filter(|d| d.iter().all(|v| v.is_finite()));
        let Some(delta) = delta else {
            drag = raised(drag);
            continue;
        };
        let t = crate::solver::step_fraction(&delta, &limits);
        let trial = &x + &delta * t;
        let (rt, ct) = residual(&trial);
        if !(ct.is_finite() && ct <= GROWTH * cost) {
            drag = raised(drag);
            continue;
        }
        drag *= SHRINK * rt.norm() / r.norm().max(f64::MIN_POSITIVE);
        (x, r, cost) = (trial, rt, ct);
    }
    let zero = DVector::zeros(r.len());
    let stage = Offset {
        sys,
        r0: &zero,
        keep: 0.0,
    };
    let (_, done) = run(
        stage,
        x,
        linear,
        budget(model, model.tolerance),
        model,
        deadline,
    )?;
    if !done.converged {
        return Ok(None);
    }
    let reason = format!(
        "{}, after {steps} relaxation steps (pseudo-transient continuation: the bodies moved by their unbalanced forces against a drag that fades, after Newton from the guess and continuation stalled)",
        done.reason
    );
    Ok(Some(Run {
        reason,
        iterations: steps + done.iterations,
        ..done
    }))
}
