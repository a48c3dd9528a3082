//! The result of solving a problem, as the library returns it and `--json` prints it.
//!
//! Angles are in radians and every other quantity in the problem file's own units.

mod components;

pub use components::Components;
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// The solved problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The problem's title.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Parameter values used.
    pub parameters: IndexMap<String, f64>,
    /// The unknowns found, by name.
    pub unknowns: IndexMap<String, f64>,
    /// Every generalized coordinate at equilibrium, by name.
    pub coordinates: IndexMap<String, f64>,
    /// Q_j at equilibrium, with each load's term.
    pub generalized_forces: IndexMap<String, GeneralizedForce>,
    /// The virtual displacements of the loads' points (∂r/∂q_j), the table a student writes.
    pub virtual_displacements: Vec<Displacement>,
    /// Degrees of freedom (from the rank of the constraint Jacobian), and the Grübler count.
    pub degrees_of_freedom: Dof,
    /// How the equilibrium was found.
    pub solver: SolverReport,
    /// Stability of the equilibrium from the reduced stiffness K = −∂Q/∂q.
    pub stability: Stability,
    /// Each body's pose at equilibrium.
    pub poses: IndexMap<String, Pose>,
    /// Things the user should know (near-singular positions…).
    pub warnings: Vec<String>,
    /// Tethers whose tension came out negative: they would have to push, so the equilibrium
    /// as posed does not exist (a tether goes slack). The CLI exits 1 when this is not empty.
    pub slack_tethers: Vec<String>,
    /// The Newton–Euler cross-check.
    pub cross_check: CrossCheck,
    /// How many coordinates' virtual-work tables the solution leaves out (the sparse engine
    /// gives them only for the coordinates asked when there are more than 12: `--displacements`
    /// or `settings.displacements`); absent when none is left out.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub displacements_left_out: usize,
    /// Each distributed load's resultant and where it acts (present when there is one).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub distributed_loads: IndexMap<String, Resultant>,
    /// Each reaction component or member force listed in `unknowns`, found by virtual work
    /// by releasing its constraint (present when there is one).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub released: IndexMap<String, Released>,
    /// Every member — each link, each massless bar loaded only at its two ends — with its
    /// axial force from the free-body solution, tension positive (present when there is one).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub members: IndexMap<String, Member>,
    /// The loads whose terms depend on the time t (their terms are at `time`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub time_dependent: Vec<String>,
    /// The time the loads were read at (`settings.time`, default 0).
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub time: f64,
    /// A structure with elastic members: how its bodies move from the undeformed shape, exact
    /// and by the small-displacement answer (present only then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deformation: Option<Deformation>,
}

/// How a structure with elastic members deforms under its loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Deformation {
    /// Each body's displacement from the undeformed shape to the equilibrium (geometrically
    /// exact: equilibrium on the deformed shape).
    pub displacements: IndexMap<String, BodyDisplacement>,
    /// The same by the small-displacement (linear) answer: the equilibrium equations written
    /// on the undeformed shape, solved once (the first Newton step from it).
    pub small_displacements: IndexMap<String, BodyDisplacement>,
    /// The largest displacement of a body's origin, exact, over the length scale: where this
    /// is not small the two answers differ.
    pub largest_relative: f64,
}

/// A body's displacement: its origin's, and its rotation (absent for a particle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyDisplacement {
    /// Along x.
    pub dx: f64,
    /// Along y.
    pub dy: f64,
    /// Its rotation (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<f64>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}

/// One generalized force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneralizedForce {
    /// Q_j (vanishes at equilibrium). A moment for angle coordinates, a force for lengths.
    pub value: f64,
    /// The scale of its terms (Σ |load|·|∂r/∂q_j|): the tolerance is relative to it.
    pub scale: f64,
    /// Each load's term in Q_j at the solution.
    pub terms: IndexMap<String, f64>,
    /// In motion, each dashpot's term in Q_j per unit of each rate (`xdot`): Q_j gains
    /// Σ coefficient·rate (present when there is a dashpot; at rest it is 0).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub rate_terms: IndexMap<String, IndexMap<String, f64>>,
    /// For each unknown magnitude, its coefficient: Q_j = (known terms) + Σ coefficient·u.
    pub coefficients: IndexMap<String, f64>,
}

/// The virtual displacement of a point (or a body's rotation) per unit δq_j.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Displacement {
    /// The load this belongs to.
    pub load: String,
    /// The point, as `body.point`, or the body for a couple.
    pub point: String,
    /// ∂x/∂q_j by coordinate.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub dx: IndexMap<String, f64>,
    /// ∂y/∂q_j by coordinate.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub dy: IndexMap<String, f64>,
    /// ∂φ/∂q_j by coordinate (couples, torsion springs).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub dphi: IndexMap<String, f64>,
}

/// Degree-of-freedom count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dof {
    /// 3·bodies (2 per particle) − rank Φ_p.
    pub count: usize,
    /// 3·bodies − number of constraint equations.
    pub grubler: i64,
    /// Constraint rows that are redundant (joint name and component).
    pub redundant: Vec<String>,
}

/// How the equilibrium was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverReport {
    /// How: `linear` (unknown magnitudes only), `newton`, or `evaluation` (nothing unknown).
    pub method: Method,
    /// Newton iterations (0 for linear).
    pub iterations: u64,
    /// max |Q_j| (angles: moment units; lengths: times the length scale).
    pub residual: f64,
    /// The residual relative to the scale of the terms.
    pub relative_residual: f64,
    /// The tolerance it was held to.
    pub tolerance: f64,
    /// Why it stopped.
    pub stopping_reason: String,
    /// Residual after each iteration (relative).
    pub history: Vec<f64>,
    /// Condition number of the system solved last (scaled).
    pub condition_number: f64,
    /// The estimated error of the answer, where the solver makes one (Newton in maximal
    /// coordinates, the sparse engine, where it took a step through its L D Lᵀ: not where the
    /// start was the answer, nor through the sparse LU that follower loads need, nor on the
    /// dense path, which reports `condition_number`): the largest change that one more Newton step would
    /// make to an unknown (positions in units of the length scale, angles in radians,
    /// multipliers and magnitudes in units of the force scale), relative to the unknown's
    /// size where that is above 1. Newton takes that step itself where the estimate is above
    /// the tolerance and the residual is not yet at round-off. Added in this release.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<f64>,
}

/// Stability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stability {
    /// `stable`, `unstable`, `neutral` (a zero eigenvalue to the tolerance), or `unknown`.
    pub kind: StabilityKind,
    /// Eigenvalues of the (scaled, symmetrized) reduced stiffness.
    pub eigenvalues: Vec<f64>,
}

/// How the equilibrium was found (serialized in snake case: `"newton"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Only load magnitudes were unknown: one linear solve.
    Linear,
    /// Newton's method on the generalized forces (with its fallbacks).
    Newton,
    /// Nothing was unknown: the generalized forces were evaluated.
    Evaluation,
}

/// The kind of an equilibrium, from the reduced stiffness (serialized in snake case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StabilityKind {
    /// Every eigenvalue of the reduced stiffness is positive.
    Stable,
    /// Some eigenvalue is negative.
    Unstable,
    /// None is negative and some vanishes to the tolerance.
    Neutral,
    /// The stiffness could not be evaluated here.
    Unknown,
    /// No degree of freedom (a structure): no motion to be stable or unstable against.
    Rigid,
}

macro_rules! as_text {
    ($t:ty { $($v:ident => $s:literal),* $(,)? }) => {
        impl $t {
            /// The name, as the JSON writes it.
            pub fn as_str(self) -> &'static str {
                match self {
                    $(<$t>::$v => $s,)*
                }
            }
        }

        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl PartialEq<&str> for $t {
            fn eq(&self, other: &&str) -> bool {
                self.as_str() == *other
            }
        }
    };
}

as_text!(Method { Linear => "linear", Newton => "newton", Evaluation => "evaluation" });
as_text!(StabilityKind {
    Rigid => "rigid",
    Stable => "stable",
    Unstable => "unstable",
    Neutral => "neutral",
    Unknown => "unknown",
});

/// A body's pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x of the origin.
    pub x: f64,
    /// y of the origin.
    pub y: f64,
    /// Angle of the local x axis from +x (0 for particles).
    pub angle: f64,
}

/// The whole cross-check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossCheck {
    /// Whether every unknown agrees and every body balances, to `tolerance`.
    pub agrees: bool,
    /// The relative tolerance: the file's (default 1e-8), or 1000·ε·condition number near a
    /// singular position, whichever is larger.
    pub tolerance: f64,
    /// Largest relative discrepancy over unknowns, body residuals and reactions.
    pub max_relative_discrepancy: f64,
    /// Each unknown load magnitude by both methods.
    pub unknowns: IndexMap<String, UnknownCheck>,
    /// The reaction at every joint, by name.
    pub reactions: IndexMap<String, Reaction>,
    /// The free-body residual of every body.
    pub bodies: IndexMap<String, BodyResidual>,
    /// Reaction components not determined by statics (redundant constraints), as
    /// `joint.component`; the values shown for them are one choice among many (minimum norm).
    pub indeterminate: Vec<String>,
    /// Two-force members: massless bodies loaded only at two joints; they carry axial force only.
    pub two_force_members: IndexMap<String, f64>,
    /// Force scale of the problem (largest load).
    pub force_scale: f64,
    /// Every applied load at equilibrium (unknown magnitudes at their values), body by body:
    /// with `reactions`, enough to recompute each body's Σ F and Σ M independently.
    pub applied: Vec<Applied>,
}

/// A load applied to a body: a force at a point, or a couple.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Applied {
    /// The load's name (gravity: `gravity on BODY`).
    pub load: String,
    /// The body it acts on.
    pub body: String,
    /// Where the force acts (absent for a couple).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 2]>,
    /// The force (zero for a couple).
    pub force: [f64; 2],
    /// The couple (zero for a force).
    pub moment: f64,
}

/// One unknown by both methods.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnknownCheck {
    /// Virtual work's value.
    pub virtual_work: f64,
    /// Newton–Euler's value (`None` when the free-body equations do not determine it).
    pub newton_euler: Option<f64>,
    /// |difference| / max(|values|, force scale).
    pub relative_discrepancy: f64,
}

/// A reaction component or a member force by virtual work: its constraint released, the
/// released mechanism moved by a unit of the freed motion (the motion the force does work in,
/// per unit of it), δW = value · 1 + Σ loads' work = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Released {
    /// The joint.
    pub joint: String,
    /// The component released (`x`, `y`, `normal`, `moment`, `axial`).
    pub component: String,
    /// The value (a member's force tension positive).
    pub value: f64,
    /// Each load's virtual displacement per unit of the freed motion (under the unknown's name).
    pub virtual_displacements: Vec<Displacement>,
    /// Each load's virtual work per unit of the freed motion.
    pub terms: IndexMap<String, f64>,
    /// The free-body (Newton–Euler) value, where statics determines it.
    pub newton_euler: Option<f64>,
}

/// A distributed load's resultant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resultant {
    /// The bar it lies on.
    pub body: String,
    /// Its resultant force [Fx, Fy].
    pub force: [f64; 2],
    /// The point of the bar where the resultant acts.
    pub at: [f64; 2],
}

/// A member's axial force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// The axial force, tension positive; null where statics does not determine it (a
    /// statically indeterminate structure's redundant part).
    pub force: Option<f64>,
    /// Tension, compression, zero (below 1e-9 of the loads' size), or indeterminate.
    pub state: MemberState,
    /// `link`, `bar` or `elastic link`.
    pub kind: String,
    /// An elastic link's stretch |AB| − L at the equilibrium (its force over its stiffness).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stretch: Option<f64>,
    /// In a structure with elastic members, the force of the small-displacement (linear)
    /// answer: equilibrium on the undeformed shape, the first Newton step from it. `force` is
    /// the geometrically exact one, on the deformed shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub small_displacement: Option<f64>,
}

/// Whether a member pulls or pushes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MemberState {
    /// Pulled.
    Tension,
    /// Pushed.
    Compression,
    /// Carries nothing.
    Zero,
    /// Statics alone does not determine it.
    Indeterminate,
}

/// A joint's reaction: the force (and moment) the joint exerts on its first body, in components.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reaction {
    /// Joint kind.
    pub kind: String,
    /// The body the reaction acts on (the second body gets the opposite).
    pub on: String,
    /// x component.
    pub fx: f64,
    /// y component.
    pub fy: f64,
    /// |F|.
    pub magnitude: f64,
    /// Moment (a slider that locks rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<f64>,
    /// Normal force (sliders, curves), along the line's normal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<f64>,
    /// Axial force of a link, tension positive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial: Option<f64>,
    /// Where it acts on the first body.
    pub point: [f64; 2],
    /// The second body, which gets the opposite force (pins, links between bodies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second: Option<String>,
    /// Where the opposite force acts on the second body (a link's other end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_point: Option<[f64; 2]>,
    /// Whether statics determines it.
    pub determined: bool,
    /// Every component the joint locks, by name (`x`, `y`, `normal`, `moment`, `axial`), as
    /// Newton–Euler found it.
    pub components: Components,
    /// The same components by virtual work (released constraint), by component name.
    pub by_virtual_work: Components,
    /// Largest relative difference between the two.
    pub relative_discrepancy: f64,
}

/// A body's free-body residual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyResidual {
    /// Σ Fx.
    pub fx: f64,
    /// Σ Fy.
    pub fy: f64,
    /// Σ M about the body's origin (0 for a particle).
    pub moment: f64,
    /// max(|ΣF|, |ΣM|/L) / force scale.
    pub relative: f64,
}
