//! The problem file format: serde types only, as written in JSON.
//!
//! Nothing here is validated beyond its shape; [`crate::model::Model`] resolves names, parses
//! expressions and checks values, reporting each trouble with its JSON path.
//! `virtwork schema` prints the JSON Schema of [`ProblemFile`].

use indexmap::IndexMap;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A number, or an expression over the file's parameters (`"l/2"`, `"30 deg"`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Value {
    /// A plain number.
    Number(f64),
    /// An expression: numbers, parameter names, `+ - * / ^`, parentheses, functions
    /// (sin cos tan cot sec csc asin acos atan atan2 sqrt exp ln abs), `pi` and a `deg` suffix.
    Expr(String),
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Number(v)
    }
}

impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Expr(v.to_string())
    }
}

impl<'de> Deserialize<'de> for Value {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        crate::tagged::ByType::<Value> {
            expecting: "a number or an expression string such as \"l/2\" or \"30 deg\"",
            number: Some(Value::Number),
            text: Value::Expr,
            seq: None,
        }
        .read(d)
    }
}

/// A 2-vector `[x, y]` of numbers or expressions.
pub type Vec2 = [Value; 2];

/// Reads an enum of a name (a string) or a pair `[x, y]` by the JSON type given:
/// `name_or_pair!(Type: NameVariant or PairVariant, "what a message says it expected")`.
macro_rules! name_or_pair {
    ($ty:ident: $name:ident or $pair:ident, $expecting:literal) => {
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                crate::tagged::ByType {
                    expecting: $expecting,
                    number: None,
                    text: $ty::$name,
                    seq: Some($ty::$pair),
                }
                .read(d)
            }
        }
    };
}

/// A whole problem file.
#[derive(Debug, Clone, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// The URL of this schema (editors use it); ignored by the solver.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// A short title, shown at the top of the report.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// What the problem is, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Named parameters: a number, an expression over earlier parameters, or an object with a
    /// `value` and a `range` [lo, hi] used to draw random instances.
    #[serde(default, deserialize_with = "crate::json::unique_keys")]
    pub parameters: IndexMap<String, Parameter>,
    /// The rigid bodies (ground is implicit and is named `ground`).
    pub bodies: Vec<Body>,
    /// The joints between bodies and ground.
    #[serde(default)]
    pub joints: Vec<Joint>,
    /// The applied loads.
    #[serde(default)]
    pub loads: Vec<Load>,
    /// The generalized coordinates, one per degree of freedom.
    pub coordinates: Vec<Coordinate>,
    /// Names of the load magnitudes and coordinates to find.
    #[serde(default)]
    pub unknowns: Vec<String>,
    /// Solver settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<Settings>,
    /// The exercise: which quantities `virtwork check` grades, their points and tolerances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exercise: Option<Exercise>,
}

/// How a numeric answer is compared with the right value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Tolerance {
    /// |answer − right| ≤ r·|right| (default 0.001, i.e. 0.1 %).
    Relative(f64),
    /// |answer − right| ≤ a.
    Absolute(f64),
    /// The answer rounded to n significant figures equals the right value so rounded.
    Sigfigs(u32),
}

/// An exercise: what is asked, for how many points, how answers are compared.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Exercise {
    /// The quantities asked (default: every unknown, 1 point each).
    #[serde(default)]
    pub quantities: Vec<Quantity>,
    /// Random parameter draws a formula is graded at, beside the file's point and the ranges'
    /// corners (default 135, at least 20): a formula wrong on a fraction p of the ranges passes
    /// with probability (1 − p)^draws.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draws: Option<usize>,
    /// Seed of the draws (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Relative tolerance for formula answers at the draws (default 1e-6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formula_tolerance: Option<f64>,
    /// Default tolerance for numeric answers (default relative 0.001).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<Tolerance>,
    /// What Gradescope shows, and when.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gradescope: Option<GradescopeOptions>,
}

/// When Gradescope shows a part of the results (its own four values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Visibility {
    /// Never to the student.
    Hidden,
    /// After the assignment's due date.
    AfterDueDate,
    /// After the grades are published.
    AfterPublished,
    /// At once.
    Visible,
}

/// What Gradescope shows of the results.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GradescopeOptions {
    /// The results as a whole (Gradescope's `visibility`; default visible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visibility: Option<Visibility>,
    /// The autograder's own output (`stdout_visibility`; default hidden).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stdout_visibility: Option<Visibility>,
    /// The counterexamples of wrong formulas, as tests of their own (default visible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterexamples: Option<Visibility>,
}

/// One quantity asked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    /// An unknown (`R`), or a step: `dy_B/dtheta`, `Q_theta`, `V`, `equilibrium`; in
    /// dynamics `T`, `eom_theta` (an equation of motion), and `Q_theta` and `V` in motion.
    pub name: String,
    /// Points (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<f64>,
    /// Tolerance for a numeric answer (default: the exercise's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<Tolerance>,
    /// The answer's field name in PrairieLearn's `submitted_answers` (HTML-safe, such as `dyB`
    /// for `dy_B/dtheta`); default: the name with every character other than a letter, a
    /// digit or `_` left out (`dy_Bdtheta`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<String>,
}

/// A parameter: a value alone, or with a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum Parameter {
    /// A number or an expression over earlier parameters.
    Value(Value),
    /// A value with a range and a description.
    Full(ParameterSpec),
}

/// A parameter with its range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// The value.
    pub value: Value,
    /// [lo, hi]: the interval random instances are drawn from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<Vec2>,
    /// What the parameter is, with its unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

impl Parameter {
    /// The value, whatever the form.
    pub fn value(&self) -> &Value {
        match self {
            Parameter::Value(v) => v,
            Parameter::Full(s) => &s.value,
        }
    }
}

/// A point given in a body's own frame: `[x, y]`, or the name of one of its points.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum LocalPoint {
    /// Local coordinates.
    Coords(Vec2),
    /// A named point of the same body (`"end"`, `"center"`, or one of `points`).
    Name(String),
}

name_or_pair!(LocalPoint: Name or Coords, "a point of the body: its name, or [x, y] in its frame");

/// A starting guess for a body's pose; it picks the assembly branch where a loop closes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PoseGuess {
    /// x of the body's origin (a bar's start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Value>,
    /// y of the body's origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<Value>,
    /// Angle of the body's local x axis from +x, counter-clockwise, in radians (`"30 deg"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<Value>,
}

crate::tagged::tagged_enum! {
expecting = "a body";
/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Body {
    /// A straight bar. Its local x axis runs from `start` (the origin) to `end` = [length, 0];
    /// `center` is the midpoint. Its mass, if any, sits at `mass_center` (default `center`).
    Bar {
        /// Unique name.
        name: String,
        /// Length (positive).
        length: Value,
        /// More named points, in the bar's frame.
        #[serde(default, deserialize_with = "crate::json::unique_keys")]
        points: IndexMap<String, Vec2>,
        /// Mass (acted on by a `gravity` load).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<Value>,
        /// Where the mass sits: local [x, y] or a point name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass_center: Option<LocalPoint>,
        /// The moment of inertia about the mass centre, for dynamics (default m·length²/12: a
        /// uniform bar; 0 for a point mass at the end of a massless rod).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        inertia: Option<Value>,
        /// Starting guess for the pose.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<PoseGuess>,
    },
    /// A block: a cart, a slider, any rigid body given by its points. Its origin is the point
    /// named `origin`.
    Block {
        /// Unique name.
        name: String,
        /// Named points, in the block's frame.
        #[serde(default, deserialize_with = "crate::json::unique_keys")]
        points: IndexMap<String, Vec2>,
        /// Mass (acted on by a `gravity` load).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<Value>,
        /// Where the mass sits (default `origin`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass_center: Option<LocalPoint>,
        /// The moment of inertia about the mass centre, for dynamics (required for a block
        /// with a mass that can rotate).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        inertia: Option<Value>,
        /// Starting guess for the pose.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<PoseGuess>,
    },
    /// A point mass: two degrees of freedom, no rotation, one point (`origin`).
    Particle {
        /// Unique name.
        name: String,
        /// Mass (acted on by a `gravity` load).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<Value>,
        /// Starting guess for the position.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<PoseGuess>,
    },
}
}

impl Body {
    /// The body's name.
    pub fn name(&self) -> &str {
        match self {
            Body::Bar { name, .. } | Body::Block { name, .. } | Body::Particle { name, .. } => name,
        }
    }
}

/// A point of a mechanism: `"body.point"` (`"body"` alone is its origin, a bar's start), or a
/// fixed ground point `[x, y]`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum PointRef {
    /// `"body.point"` or `"body"`.
    Named(String),
    /// A ground point.
    Ground(Vec2),
}

name_or_pair!(PointRef: Named or Ground, "a point: \"body.point\", or a ground point [x, y]");

crate::tagged::tagged_enum! {
expecting = "a joint";
/// A joint: a constraint between bodies or to ground. Each locked direction is one reaction
/// component, reported under the joint's name.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Joint {
    /// A body point pinned to a fixed ground point (a revolute joint to ground, a hinge).
    Pivot {
        /// Name (reactions are reported by it).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body point.
        point: String,
        /// The ground point [x, y].
        at: Vec2,
    },
    /// Two bodies' points pinned together (a revolute joint, a hinge).
    Pin {
        /// Its name: reactions are reported by it (default: the kind and its place, `pin2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The two body points.
        points: [String; 2],
    },
    /// A body point that slides along a fixed line (a prismatic joint, a track); with
    /// `rotation: false` the body also keeps its angle (a cart on rails).
    Slider {
        /// Its name: reactions are reported by it (default: the kind and its place, `pin2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body point.
        point: String,
        /// A ground point on the line (default [0, 0]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        through: Option<Vec2>,
        /// The line's direction (default [1, 0]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<Vec2>,
        /// Whether the body may rotate (default true). False locks its angle at `angle`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rotation: Option<bool>,
        /// The locked angle of the body when `rotation` is false (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle: Option<Value>,
    },
    /// A rigid massless link of fixed length between two points (a two-force member, a rod).
    Link {
        /// Its name: reactions are reported by it (default: the kind and its place, `pin2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The two points (body points or ground [x, y]).
        points: [PointRef; 2],
        /// The length (positive): for an elastic member, its unstretched length.
        length: Value,
        /// Its axial stiffness EA/L (force per unit stretch, positive). With it the link is an
        /// elastic member of a structure: it stretches under load, tension k·(|AB| − length),
        /// and solves a statically indeterminate structure. Without it the link is rigid.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stiffness: Option<Value>,
    },
    /// A body point on the curve y = f(x), frictionless (a bead on a wire, a cam follower).
    Curve {
        /// Its name: reactions are reported by it (default: the kind and its place, `pin2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body point.
        point: String,
        /// f(x): an expression in `x` and the parameters, e.g. `"c*x^2"`.
        y: String,
    },
    /// Two bodies' points held together at a fixed relative angle (a rigid connection, a
    /// bracket's corner). Its reaction is a force and a moment.
    Weld {
        /// Its name: reactions are reported by it (default: the kind and its place, `pin2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The two body points.
        points: [String; 2],
        /// The second body's angle minus the first's (default 0), e.g. `"-90 deg"`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle: Option<Value>,
    },
}
}

crate::tagged::tagged_enum! {
expecting = "a load";
/// An applied load.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Load {
    /// A force at a point: `vector` [Fx, Fy], or `magnitude` along `direction` (which need not
    /// be a unit vector). A force whose magnitude is unknown needs a `direction`.
    Force {
        /// Name (used in `unknowns` and the report).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body point it acts at.
        point: String,
        /// The force vector.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        vector: Option<Vec2>,
        /// The direction of the force.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<Vec2>,
        /// The magnitude along `direction`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        magnitude: Option<Value>,
    },
    /// A couple (a pure moment, counter-clockwise positive) on a body.
    Couple {
        /// Its name, as `unknowns` and the report use it (default: the kind and its place, `spring3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body.
        body: String,
        /// The moment.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moment: Option<Value>,
    },
    /// Uniform gravity g in −y, acting on every body's mass.
    Gravity {
        /// Its name, as `unknowns` and the report use it (default: the kind and its place, `spring3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The acceleration of gravity (e.g. 9.81).
        g: Value,
    },
    /// A linear spring between two points: tension k·(length − rest_length).
    Spring {
        /// Its name, as `unknowns` and the report use it (default: the kind and its place, `spring3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The two points (body points or ground [x, y]).
        points: [PointRef; 2],
        /// The stiffness k.
        stiffness: Value,
        /// The unstretched length (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rest_length: Option<Value>,
    },
    /// A torsional spring at a pivot or pin: moment −k_t·(angle − rest_angle), where the angle
    /// is the second body's angle minus the first's at a pin, the body's angle at a pivot.
    TorsionSpring {
        /// Its name, as `unknowns` and the report use it (default: the kind and its place, `spring3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The pivot or pin joint's name.
        joint: String,
        /// The stiffness k_t (moment per radian).
        stiffness: Value,
        /// The relative angle at which it exerts nothing (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rest_angle: Option<Value>,
    },
    /// A linear dashpot (a damper) between two points: force −c·(the rate of change of the
    /// distance between them) along the line, resisting the motion. It exerts nothing at rest
    /// (statics); dynamics (`virtwork modes`, `virtwork simulate`) reads it.
    Dashpot {
        /// Its name, as the report uses it (default: the kind and its place, `dashpot3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The two points (body points or ground [x, y]).
        points: [PointRef; 2],
        /// The coefficient c (force per unit speed).
        coefficient: Value,
    },
    /// A torsional dashpot at a pivot or pin: moment −c_t·(the rate of the angle) on the second
    /// body and the opposite on the first (the angle as a torsion spring's). Nothing at rest.
    TorsionDashpot {
        /// Its name, as the report uses it (default: the kind and its place).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The pivot or pin joint's name.
        joint: String,
        /// The coefficient c_t (moment per unit angular speed).
        coefficient: Value,
    },
    /// A load distributed along a bar: `intensity` per unit length at `from` and at `to`
    /// (positions along the bar's local x from its start; default the whole bar), varying
    /// linearly between (equal for a uniform load), along a fixed `direction` [dx, dy] or
    /// `"normal"` (perpendicular to the bar, turning with it: a pressure; positive along the
    /// bar's local +y). Its virtual work and its free-body resultant are exact.
    Distributed {
        /// Its name, as the report uses it (default: the kind and its place, `distributed3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The bar.
        body: String,
        /// Where it starts, along the bar from its start (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from: Option<Value>,
        /// Where it ends (default the bar's length).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to: Option<Value>,
        /// The intensity (force per unit length) at `from` and at `to`.
        intensity: Vec2,
        /// `[dx, dy]` (any length, fixed in space), or `"normal"`.
        direction: LoadDirection,
    },
    /// A tether (a cable): a force of magnitude `tension` on a point, toward a fixed anchor.
    Tether {
        /// Its name, as `unknowns` and the report use it (default: the kind and its place, `spring3`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The body point it pulls.
        point: String,
        /// The ground anchor [x, y].
        anchor: Vec2,
        /// The tension (positive pulls toward the anchor).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tension: Option<Value>,
    },
}
}

/// A distributed load's direction: fixed in space, or normal to its bar.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum LoadDirection {
    /// `[dx, dy]`, fixed in space (any length: it is normalized).
    Fixed(Vec2),
    /// `"normal"`: perpendicular to the bar (its local +y), turning with it.
    Word(String),
}

name_or_pair!(LoadDirection: Word or Fixed, "a direction: [dx, dy], or \"normal\"");

crate::tagged::tagged_enum! {
expecting = "a coordinate";
/// A named generalized coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Coordinate {
    /// A body's angle, counter-clockwise from `reference`.
    Angle {
        /// Its name, as `unknowns`, answers and the report use it.
        name: String,
        /// The body.
        body: String,
        /// Measured from: "+x" (default), "-x", "up", "down", or the reference direction's own
        /// angle from +x (an expression, e.g. "-90 deg").
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference: Option<Value>,
        /// Its value (required unless it is an unknown).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<Value>,
        /// Starting guess when it is an unknown (default: `value`, else 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Value>,
        /// Its initial rate, for `virtwork simulate` (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Value>,
    },
    /// A point's x coordinate.
    X {
        /// Its name, as `unknowns`, answers and the report use it.
        name: String,
        /// The point.
        point: String,
        /// Its value.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<Value>,
        /// Starting guess.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Value>,
        /// Its initial rate, for `virtwork simulate` (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Value>,
    },
    /// A point's y coordinate.
    Y {
        /// Its name, as `unknowns`, answers and the report use it.
        name: String,
        /// The point.
        point: String,
        /// Its value.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<Value>,
        /// Starting guess.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Value>,
        /// Its initial rate, for `virtwork simulate` (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Value>,
    },
    /// The angle of the second body relative to the first (at a pin).
    RelativeAngle {
        /// Its name, as `unknowns`, answers and the report use it.
        name: String,
        /// [first, second].
        bodies: [String; 2],
        /// Its value.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<Value>,
        /// Starting guess.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Value>,
        /// Its initial rate, for `virtwork simulate` (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Value>,
    },
    /// The distance between two points.
    Distance {
        /// Its name, as `unknowns`, answers and the report use it.
        name: String,
        /// The two points.
        points: [PointRef; 2],
        /// Its value.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<Value>,
        /// Starting guess.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Value>,
        /// Its initial rate, for `virtwork simulate` (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Value>,
    },
}
}

impl Coordinate {
    /// The coordinate's name.
    pub fn name(&self) -> &str {
        match self {
            Coordinate::Angle { name, .. }
            | Coordinate::X { name, .. }
            | Coordinate::Y { name, .. }
            | Coordinate::RelativeAngle { name, .. }
            | Coordinate::Distance { name, .. } => name,
        }
    }

    /// Its initial rate (`velocity`).
    pub fn velocity(&self) -> &Option<Value> {
        match self {
            Coordinate::Angle { velocity, .. }
            | Coordinate::X { velocity, .. }
            | Coordinate::Y { velocity, .. }
            | Coordinate::RelativeAngle { velocity, .. }
            | Coordinate::Distance { velocity, .. } => velocity,
        }
    }

    /// Value and guess.
    pub fn value_guess(&self) -> (&Option<Value>, &Option<Value>) {
        match self {
            Coordinate::Angle { value, guess, .. }
            | Coordinate::X { value, guess, .. }
            | Coordinate::Y { value, guess, .. }
            | Coordinate::RelativeAngle { value, guess, .. }
            | Coordinate::Distance { value, guess, .. } => (value, guess),
        }
    }
}

/// Solver settings; every field has a sensible default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Relative tolerance on the generalized forces (default 1e-12 of their scale).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Cap on Newton iterations (default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<u64>,
    /// Relative tolerance of the Newton–Euler cross-check (default 1e-8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_check_tolerance: Option<f64>,
    /// Joints whose reaction the report shows found by virtual work (a released constraint)
    /// beside the Newton–Euler value, as `--reaction` does.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reactions: Vec<String>,
    /// Which engine solves the problem: `auto` (the default: the dense minimal-coordinate path
    /// up to 40 bodies, the sparse maximal-coordinate engine above, the dense path taking over
    /// up to 200 bodies what the engine refuses), `reduced` or `maximal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<Engine>,
    /// The time t at which a statics problem is solved: loads may depend on `t` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// Coordinates whose virtual-work table is shown when the sparse engine solves the problem
    /// (default: all of them when there are at most 12, else none), as `--displacements` does.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub displacements: Vec<String>,
}

/// Which engine solves a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// Dense minimal coordinates up to 40 bodies, the sparse engine above (the dense path
    /// taking over, up to 200 bodies, what the engine refuses).
    #[default]
    Auto,
    /// Newton on the generalized forces Q(q) in minimal coordinates (dense).
    Reduced,
    /// Newton in maximal coordinates (poses, multipliers, magnitudes), sparse.
    Maximal,
}

/// The JSON Schema of problem files, pretty-printed.
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(ProblemFile);
    serde_json::to_string_pretty(&schema).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

#[cfg(test)]
/// The reading of tagged elements (`crate::tagged`), on the format's own enums.
mod tagged_tests {
    use super::{Body, IndexMap, Joint, LoadDirection, LocalPoint, Parameter, PointRef, Value};

    fn body(text: &str) -> Result<Body, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// The path and message of serde_path_to_error, as the slow path of a file's reading has them.
    fn placed(text: &str) -> (String, String) {
        let mut de = serde_json::Deserializer::from_str(text);
        let e = serde_path_to_error::deserialize::<_, Vec<Body>>(&mut de).unwrap_err();
        (e.path().to_string(), e.into_inner().to_string())
    }

    #[test]
    fn the_tag_may_come_anywhere_among_the_fields() {
        let want = Body::Bar {
            name: "b".into(),
            length: Value::Number(2.0),
            points: Default::default(),
            mass: Some(Value::Expr("m".into())),
            mass_center: None,
            inertia: None,
            guess: None,
        };
        for text in [
            r#"{"type": "bar", "name": "b", "length": 2, "mass": "m"}"#,
            r#"{"name": "b", "type": "bar", "length": 2, "mass": "m"}"#,
            r#"{"name": "b", "length": 2, "mass": "m", "type": "bar"}"#,
            r#"{"name": "b", "length": 2, "mass": "m", "typ\u0065": "bar"}"#,
        ] {
            assert_eq!(body(text).as_ref(), Ok(&want), "{text}");
        }
        // an optional field met before the tag is still optional (read from the buffer)
        let j: Joint =
            serde_json::from_str(r#"{"name": "O", "type": "pin", "points": ["a", "b"]}"#).unwrap();
        assert_eq!(
            j,
            Joint::Pin {
                name: Some("O".into()),
                points: ["a".into(), "b".into()]
            }
        );
    }

    #[test]
    fn serde_s_messages_are_kept() {
        let e = body(r#"{"name": "b", "length": 2}"#).unwrap_err();
        assert!(e.starts_with("missing field `type`"), "{e}");
        let e = body(r#"{"name": "b", "type": "beam"}"#).unwrap_err();
        assert!(
            e.starts_with("unknown variant `beam`, expected one of `bar`, `block`, `particle`"),
            "{e}"
        );
        // the variant's own fields, without the tag
        let e = body(r#"{"type": "particle", "name": "p", "length": 1}"#).unwrap_err();
        assert!(
            e.starts_with("unknown field `length`, expected one of `name`, `mass`, `guess`"),
            "{e}"
        );
        let e = body(r#"{"name": "b", "length": 1}"#.replace('{', r#"{"type": "bar", "type": "bar", "#).as_str())
            .unwrap_err();
        assert!(e.starts_with("duplicate field `type`"), "{e}");
        let e = body(r#"{"type": "bar", "name": "b", "name": "c", "length": 1}"#).unwrap_err();
        assert!(e.starts_with("duplicate field `name`"), "{e}");
        let e = body("[1, 2]").unwrap_err();
        assert!(
            e.contains("expected a body: an object with its \"type\""),
            "{e}"
        );
        // the tag is a name, not a variant's index as serde's buffer would take it
        let e = body(r#"{"type": 0, "name": "b", "length": 1}"#).unwrap_err();
        assert!(e.starts_with("invalid type: integer `0`"), "{e}");
    }

    #[test]
    fn values_of_several_forms_are_read_by_their_json_type() {
        let v = |t: &str| serde_json::from_str::<Value>(t).map_err(|e| e.to_string());
        assert_eq!(v("2"), Ok(Value::Number(2.0)));
        assert_eq!(v("-3"), Ok(Value::Number(-3.0)));
        assert_eq!(v("1.5e-3"), Ok(Value::Number(1.5e-3)));
        assert_eq!(v(r#""l/2""#), Ok(Value::Expr("l/2".into())));
        for (bad, what) in [
            ("true", "boolean `true`"),
            ("null", "null"),
            ("[1]", "sequence"),
        ] {
            let e = v(bad).unwrap_err();
            assert!(
                e.starts_with(&format!(
                    "invalid type: {what}, expected a number or an expression"
                )),
                "{e}"
            );
        }
        let p = |t: &str| serde_json::from_str::<PointRef>(t).map_err(|e| e.to_string());
        assert_eq!(p(r#""bar.end""#), Ok(PointRef::Named("bar.end".into())));
        assert_eq!(
            p(r#"[1, "l"]"#),
            Ok(PointRef::Ground([
                Value::Number(1.0),
                Value::Expr("l".into())
            ]))
        );
        assert!(p("1").unwrap_err().contains("expected a point"));
        assert!(p("[1]").unwrap_err().contains("invalid length 1"));
        let d = |t: &str| serde_json::from_str::<LoadDirection>(t).unwrap();
        assert_eq!(d(r#""normal""#), LoadDirection::Word("normal".into()));
        assert_eq!(d("[0, 1]"), LoadDirection::Fixed([0.0.into(), 1.0.into()]));
        let l = |t: &str| serde_json::from_str::<LocalPoint>(t).unwrap();
        assert_eq!(l(r#""end""#), LocalPoint::Name("end".into()));
        assert_eq!(l("[0.5, 0]"), LocalPoint::Coords([0.5.into(), 0.0.into()]));
        // inside serde's own buffer (a parameter's two forms): the same readings
        let ps: IndexMap<String, Parameter> =
            serde_json::from_str(r#"{"F": 100, "l": {"value": "2*F", "range": [1, "F"]}}"#)
                .unwrap();
        assert_eq!(ps["F"], Parameter::Value(Value::Number(100.0)));
        assert_eq!(ps["l"].value(), &Value::Expr("2*F".into()));
    }

    #[test]
    fn a_key_given_twice_before_the_tag_is_refused_at_any_depth() {
        // serde_json::Value would keep the last one: the buffer refuses it as serde's structs do
        let e = body(r#"{"name": "b", "guess": {"x": 1, "x": 2}, "type": "bar", "length": 1}"#)
            .unwrap_err();
        assert!(e.starts_with("duplicate field `x`"), "{e}");
        let e = body(
            r#"{"points": {"A": [1, 0], "A": [2, 0]}, "type": "bar", "name": "b", "length": 1}"#,
        )
        .unwrap_err();
        assert!(e.contains("given twice") || e.contains("duplicate"), "{e}");
    }

    #[test]
    fn an_error_after_the_tag_is_placed_at_its_field() {
        let (path, msg) = placed(
            r#"[{"name": "a", "type": "bar", "length": 1}, {"name": "b", "type": "bar", "length": 1, "guess": {"x": [1]}}]"#,
        );
        assert_eq!(path, "[1].guess.x");
        assert!(msg.contains("column"), "{msg}");
        // before the tag the buffer is read without the path: the element is the place
        let (path, _) =
            placed(r#"[{"name": "b", "guess": {"x": [1]}, "type": "bar", "length": 1}]"#);
        assert_eq!(path, "[0]");
    }
}
