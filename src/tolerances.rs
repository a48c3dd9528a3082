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

/// A Newton step's linear solve keeps its first solution when its relative residual is this
/// small: the step is an inexact Newton step with forcing term 1e-10, which keeps the
/// convergence quadratic down to the tolerances used (the next step corrects what it leaves),
/// so a refinement step would only cost another pair of triangular solves.
pub(crate) const NEWTON_STEP_RESIDUAL: f64 = 1e-10;

/// Intermediate continuation stages need only come this near their equilibrium (relative
/// residual); the last stage is held to the problem's tolerance.
pub(crate) const CONTINUATION_STAGE_TOL: f64 = 1e-6;

/// Answers more sensitive than this to the loads (the condition number of the system solved)
/// are reported with a warning: near a singular (toggle, dead-centre) position.
pub(crate) const NEAR_SINGULAR: f64 = 1e4;

/// Unknown load magnitudes more than this many times the applied loads (Σ |f| + Σ |M|/L) are
/// reported with a warning: a reaction that large means a position near a toggle.
pub(crate) const AMPLIFICATION: f64 = 1e3;

/// The checker leaves out a draw whose system is this ill-conditioned (too near a singular
/// position for a formula to be compared there).
pub(crate) const CHECK_SKIP_CONDITION: f64 = 1e6;

/// In a warning near a toggle, three joints are named as nearly collinear when the sine of the
/// angle between the two arms is below this (about 0.6°).
pub(crate) const NEAR_COLLINEAR: f64 = 1e-2;

/// A sensitivity beyond which no finite answer is reported: the position is singular.
pub(crate) const SINGULAR: f64 = 1e10;

/// Rank decisions on the dimensionless constraint Jacobian: a row is independent of the rows
/// before it when the part orthogonal to them is above this fraction of its norm; a singular
/// value counts as zero below this fraction of the largest.
pub(crate) const RANK_TOL: f64 = 1e-9;

/// The same for the free-body equations (scaled: moments divided by L), whose columns are
/// reaction components and unknown magnitudes.
pub(crate) const FREE_BODY_RANK_TOL: f64 = 1e-10;

/// A free-body column takes part in a null vector when its entry there exceeds this (the
/// vectors are unit): that component is statically indeterminate.
pub(crate) const NULL_COMPONENT: f64 = 1e-8;

/// A column beyond the rank is undetermined when its diagonal of I − VᵀV exceeds this.
pub(crate) const NULL_PROJECTOR: f64 = 1e-12;

/// Position analysis converges when every residual (lengths divided by L, angles in radians)
/// is below this; an iteration that stalls within 100 times it is accepted.
pub(crate) const ASSEMBLY_TOL: f64 = 1e-13;

/// A position analysis stops when its residual has not halved in this many Gauss–Newton
/// steps: it has stalled where the joints are not met. (A closed chain of 30 links from a V
/// that does not close took 40 steps of a 90 × 90 LU each to find that, most of its solve.)
pub(crate) const ASSEMBLY_STALL_WINDOW: usize = 8;

/// A dense LU refuses a pivot below this fraction of the largest entry (the square Jacobian
/// [Φ_p; s_p] and ∂Q/∂z are then singular).
pub(crate) const PIVOT_TOL: f64 = 1e-13;

/// Least-squares solves by SVD drop singular values below this fraction of the largest.
pub(crate) const LEAST_SQUARES_CUTOFF: f64 = 1e-12;

/// Reaction values below this fraction of the problem's force scale are shown as zero
/// (round-off of a component that vanishes).
pub(crate) const SHOWN_AS_ZERO: f64 = 1e-13;

/// A spring at its rest length, or a torsion spring at its rest angle, still sets a scale for
/// the tolerance: this fraction of k·L (k for a torsion spring).
pub(crate) const SPRING_SCALE_FLOOR: f64 = 1e-3;

/// An eigenvalue of the reduced stiffness is zero (a neutral equilibrium) within this fraction
/// of the scale of the terms.
pub(crate) const NEUTRAL_STIFFNESS: f64 = 1e-9;

/// With nothing unknown, the given configuration is in equilibrium when the relative residual
/// is below the problem's tolerance or this, whichever is larger.
pub(crate) const EVALUATION_TOL: f64 = 1e-9;

/// In messages: a body moves in a null motion when its motion exceeds this fraction of the
/// largest (lengths measured in L); a point is the centre of rotation within this fraction of L.
pub(crate) const MOTION_NEGLIGIBLE: f64 = 1e-6;

/// Three joints are collinear (a toggle) when the cross product of the two arms is below this
/// fraction of their lengths' product.
pub(crate) const COLLINEAR: f64 = 1e-9;

/// A joint stays open when its gap exceeds this fraction of the worst gap.
pub(crate) const OPEN_FRACTION: f64 = 1e-3;

/// How far the coordinates are moved (radians, or this fraction of L) to tell dependent
/// coordinates (still singular there) from a singular configuration (regular there).
pub(crate) const NUDGE: f64 = 1e-3;

/// A load takes part in the null direction of a singular linear system when its entry there
/// exceeds this (the vector is unit).
pub(crate) const NULL_LOAD: f64 = 1e-3;

/// A point does not move at all when its virtual displacement is below this fraction of L.
pub(crate) const STILL_POINT: f64 = 1e-9;

/// Armijo's constant of the damped Newton line search.
pub(crate) const ARMIJO: f64 = 1e-4;

/// An iterate the line search cannot improve is accepted as converged to round-off when its
/// relative residual is below this (the default), and never above it.
pub(crate) const STALL_ACCEPT: f64 = 1e-10;

/// A relative residual at which a further Newton step only moves round-off (100 ε): below it
/// Newton stops at its target whatever its error estimate says (the estimate itself is then
/// round-off amplified by the conditioning, which no iteration lowers).
pub(crate) const ROUND_OFF_RESIDUAL: f64 = 100.0 * f64::EPSILON;

/// The cap on the stall acceptance: 1000 times the tolerance, but at most this.
pub(crate) const STALL_ACCEPT_CAP: f64 = 1e-9;

/// The checker: a value below this fraction of its quantity's own scale at the draw (the
/// loads' size for a magnitude, the length scale for a length, 1 rad for an angle, the size of
/// the terms of Q_j for Q_j) compares as zero, so that round-off of a vanishing value (Q at the
/// equilibrium) is not a wrong answer. With the formula tolerance 1e-6 two values then agree
/// when they differ by less than 1e-12 of the scale.
pub(crate) const CHECK_ZERO_FLOOR: f64 = 1e-6;

/// The checker: a student's equation determines the equilibrium as Q_j = 0 does when its
/// gradient in the coordinates and magnitudes is parallel to Q_j's to within this (1 − |cos|).
pub(crate) const EQUATION_PARALLEL: f64 = 1e-6;

/// The checker: a student's equation holds at the equilibrium when its value there is below
/// this fraction of its largest value at the samples.
pub(crate) const EQUATION_HOLDS: f64 = 1e-6;

/// The checker: two answers (a wrong variant and the right one) are the same when they agree
/// to this relative difference.
pub(crate) const SAME_ANSWER: f64 = 1e-6;

/// The checker: the relative step of the central differences for ∂ln u/∂ln p.
pub(crate) const EXPONENT_STEP: f64 = 1e-5;

/// The checker: the Newton iteration for a wrong variant stops when its residual is below this
/// fraction of the scale of the terms.
pub(crate) const VARIANT_CONVERGED: f64 = 1e-11;

/// Assembly in maximal coordinates (the sparse engine's, where Newton from a guess that does
/// not meet the joints has stalled): the largest residual of the joints' and the known
/// coordinates' rows (dimensionless, lengths by L) at which the guess counts as assembled.
pub(crate) const MAXIMAL_ASSEMBLY_TOL: f64 = 1e-10;

/// Assembly in maximal coordinates: at most this many minimum-norm steps.
pub(crate) const MAXIMAL_ASSEMBLY_ITERATIONS: usize = 50;

/// The largest Newton step in an angle, in radians (position analysis and equilibrium), so
/// that a guess stays on its assembly branch.
pub(crate) const STEP_LIMIT_ANGLE: f64 = 0.5;

/// The largest Newton step in a length, as a fraction of L.
pub(crate) const STEP_LIMIT_LENGTH: f64 = 0.5;

/// The scale of the generalized forces that tolerances are relative to is never below this
/// fraction of (the size of the loads) × L: where every loaded point is at a dead point of its
/// motion the terms of Q vanish with Q itself.
pub(crate) const SCALE_FLOOR: f64 = 1e-3;

/// Problems with more bodies than this are solved by the sparse maximal-coordinate engine
/// (unless `settings.engine` says otherwise): the dense path is O(bodies³) (a closed chain of
/// 30 links takes it 0.1 s, the engine 6 ms).
pub(crate) const DENSE_BODIES: usize = 40;

/// Up to this many bodies a problem the engine refuses as singular or ill-posed (redundant
/// joints, which the dense path names), or cannot converge on, is handed to the dense path.
pub(crate) const DENSE_FALLBACK_BODIES: usize = 200;

/// The sparse engine shows the virtual-work table of at most this many coordinates by default;
/// beyond, only those asked for (`settings.displacements`, `--displacements`).
pub(crate) const SHOWN_COORDINATES: usize = 12;

/// A structure whose elastic members are far stiffer than its loads are large (k·L ≫ F) has
/// member forces that are differences of nearly equal positions: their round-off is about
/// ε·k·L, which can exceed the tolerance times the loads. The engine judges its force balance
/// against at least this fraction of the stiffest elastic member's k·L (its tolerance 1e-12
/// then stays some 45 ε above that round-off).
pub(crate) const ELASTIC_BALANCE_FLOOR: f64 = 1e-2;

/// The same floor for the Newton–Euler cross-check (tolerance 1e-8 by default): its force
/// scale is at least this fraction of each elastic member's k·|AB|.
pub(crate) const ELASTIC_CHECK_FLOOR: f64 = 1e-6;

/// The cross-check's force scale is at least this fraction of each spring's round-off scale
/// ([`crate::elements::load::Load::round_off_scale`]: k·L, k_θ·π/L): a spring at its rest
/// length at the equilibrium has a force of round-off, ε·k·L, and with every other load gone
/// the discrepancies, round-off too, were measured against it (a relative 0.9 for an answer
/// right to the last digit). With the default tolerance 1e-8 this floor allows a discrepancy
/// of 1e-14·k·L, some 50 times that round-off, and no more.
pub(crate) const ROUND_OFF_CHECK_FLOOR: f64 = 1e-6;
