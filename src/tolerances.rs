//! Every threshold the solver uses, named and documented in one place (as statrs' `prec.rs`).
//! Each is relative to the problem's own scale unless it says otherwise: lengths to the length
//! scale L (the largest length or coordinate in the problem), forces to the largest load,
//! singular values to the largest one.

/// The default relative tolerance on the generalized forces: converged when
/// max_j w_j |Q_j| ≤ tol · (the scale of the terms that make up Q). `settings.tolerance`.
pub(crate) const DEFAULT_TOLERANCE: f64 = 1e-12;

/// The default relative tolerance of the Newton–Euler cross-check. `settings.cross_check_tolerance`.
pub(crate) const DEFAULT_CROSS_CHECK_TOLERANCE: f64 = 1e-8;

/// The default cap on Newton iterations. `settings.max_iterations`.
pub(crate) const DEFAULT_MAX_ITERATIONS: u64 = 100;

/// Newton from the guess gets this many iterations before the fallbacks (maximal
/// coordinates, continuation) get their turn: with an exact Jacobian it converges in a few or
/// not at all.
pub(crate) const NEWTON_DIRECT_ITERATIONS: u64 = 25;

/// The direct Newton run stops early when its residual has not halved over this many
/// iterations.
pub(crate) const NEWTON_STALL_WINDOW: usize = 6;

/// Intermediate continuation stages need only come this near their equilibrium (relative
/// residual); the last stage is held to the problem's tolerance.
pub(crate) const CONTINUATION_STAGE_TOL: f64 = 1e-6;
