//! The validated model: every name resolved, every expression parsed, every value checked.
//!
//! The only way in is [`Model::new`], which returns every error found, each with its JSON path.
//! [`Model::instantiate`] evaluates the expressions at a set of parameter values and gives the
//! numbers the kinematics works with ([`Instance`]).

use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::Expr;
use crate::format::{self, LocalPoint, ProblemFile, Value};
use crate::resolve::{check_name, Resolver};
use crate::tolerances::{DEFAULT_CROSS_CHECK_TOLERANCE, DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE};

/// Most bodies a problem may have (the dense minimal-coordinate solver is O(bodies³)).
pub(crate) const MAX_BODIES: usize = 200_000;
/// Most joints, loads or coordinates a problem may have (each).
pub(crate) const MAX_ITEMS: usize = 400_000;
/// Most parameters.
pub(crate) const MAX_PARAMETERS: usize = 1000;

pub(crate) use crate::body::{BodyDef, BodyKind, PointDef};
pub(crate) use crate::elements::joint::{Joint, Kind as JointKind};
pub(crate) use crate::elements::load::{JointSites, Kind as LoadKind, Load};
pub(crate) use crate::ids::{BodyId, CoordId, JointId, LoadId, PointId};

impl Instance {
    /// A load's numbers.
    pub(crate) fn load(&self, l: LoadId) -> &Load {
        &self.loads[l.index()]
    }

    /// A joint's numbers.
    pub(crate) fn joint(&self, j: JointId) -> &Joint {
        &self.joints[j.index()]
    }
}

/// A joint: its name (given or made, as `pin2`), its kind, and its JSON path.
#[derive(Debug, Clone)]
pub(crate) struct JointDef {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    pub(crate) path: String,
}

/// A load: its name (given or made), its kind, its place among the unknown magnitudes when its
/// magnitude is one, and its JSON path.
#[derive(Debug, Clone)]
pub(crate) struct LoadDef {
    pub(crate) name: String,
    pub(crate) kind: LoadKind,
    pub(crate) unknown: Option<usize>,
    pub(crate) path: String,
}

/// A coordinate's kind.
#[derive(Debug, Clone)]
pub(crate) enum CoordKind {
    /// A body's angle minus a reference angle.
    Angle {
        /// The body.
        body: BodyId,
        /// The reference angle from +x.
        reference: Expr,
    },
    /// A point's x.
    X(PointId),
    /// A point's y.
    Y(PointId),
    /// φ_b − φ_a.
    Relative(BodyId, BodyId),
    /// The distance between two points.
    Distance(PointId, PointId),
}

/// A generalized coordinate: its value when known, its guess when it is an unknown, and its
/// JSON path.
#[derive(Debug, Clone)]
pub(crate) struct CoordDef {
    pub(crate) name: String,
    pub(crate) kind: CoordKind,
    pub(crate) value: Option<Expr>,
    pub(crate) guess: Option<Expr>,
    /// Its initial rate (dynamics).
    pub(crate) velocity: Option<Expr>,
    pub(crate) unknown: bool,
    pub(crate) path: String,
}

impl CoordDef {
    /// True for angles (radians), false for lengths.
    pub(crate) fn is_angle(&self) -> bool {
        matches!(self.kind, CoordKind::Angle { .. } | CoordKind::Relative(..))
    }
}

/// A parameter.
#[derive(Debug, Clone)]
pub(crate) struct ParamDef {
    pub(crate) name: String,
    /// Value, over earlier parameters.
    pub(crate) value: Expr,
    /// Range [lo, hi], over earlier parameters.
    pub(crate) range: Option<[Expr; 2]>,
    /// Written in degrees (`"30 deg"`): the checker shows its values in degrees.
    pub(crate) in_degrees: bool,
}

/// What an unknown is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnknownTarget {
    /// A coordinate.
    Coordinate(CoordId),
    /// A load's magnitude.
    Load(LoadId),
}

/// The validated problem.
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub(crate) title: Option<String>,
    /// Parameters, in file order.
    pub(crate) params: Vec<ParamDef>,
    pub(crate) bodies: Vec<BodyDef>,
    /// Every point referred to: bodies' points and ground points.
    pub(crate) points: Vec<PointDef>,
    pub(crate) joints: Vec<JointDef>,
    pub(crate) loads: Vec<LoadDef>,
    pub(crate) coords: Vec<CoordDef>,
    /// Unknowns in file order.
    pub(crate) unknowns: Vec<(String, UnknownTarget)>,
    /// Reactions and member forces to find by virtual work, each by releasing its constraint:
    /// (the name as listed — a link's name, or `joint.component` —, the joint's name, the
    /// component's name when given, the path in the file). Not counted among the unknowns that
    /// match the degrees of freedom.
    pub(crate) released: Vec<(String, String, Option<String>, String)>,
    /// Bars to find the axial force of by virtual work (listed by the bar's name): (the name,
    /// the bar, the path in the file). Each is released at one of its pins, opened along it.
    pub(crate) released_bars: Vec<(String, BodyId, String)>,
    /// Loads whose magnitude is unknown, in the order of their magnitude index.
    pub(crate) magnitude_loads: Vec<LoadId>,
    /// Size of the maximal coordinates p.
    pub(crate) dim: usize,
    /// Relative tolerance on Q.
    pub(crate) tolerance: f64,
    /// Iteration cap.
    pub(crate) max_iterations: u64,
    /// Relative tolerance of the cross-check.
    pub(crate) cross_check_tolerance: f64,
    /// Joints whose released-constraint reaction the report shows (`settings.reactions`).
    pub(crate) reactions: Vec<String>,
    /// The time statics is solved at (`settings.time`, default 0).
    pub(crate) time: f64,
    /// Whether some expression uses the time `t`.
    pub(crate) uses_time: bool,
    /// Whether `t` is the time in expressions (slot after the parameters): unless a parameter
    /// is named t.
    pub(crate) time_slot: bool,
    /// Which engine solves it (`settings.engine`).
    pub(crate) engine: crate::format::Engine,
    /// Coordinates whose virtual-work table the sparse engine shows (`settings.displacements`).
    pub(crate) displacements: Vec<String>,
    /// The sparse engine's analyses, kept from one solve to the next (a copy starts empty).
    pub(crate) kept: crate::sparse::Kept,
}

/// The model evaluated at one set of parameter values.
#[derive(Debug, Clone)]
pub(crate) struct Instance {
    /// Parameter values.
    pub(crate) params: Vec<f64>,
    /// The time t the loads were evaluated at.
    pub(crate) time: f64,
    /// Each joint's numbers.
    pub(crate) joints: Vec<Joint>,
    /// Each load's numbers (unknown magnitudes are 1 here: the unit load).
    pub(crate) loads: Vec<Load>,
    /// Each body's mass and mass point.
    pub(crate) masses: Vec<Option<(f64, PointId)>>,
    /// Each body's moment of inertia about its mass centre (`None`: a block with a mass whose
    /// inertia the file does not give; dynamics asks for it where the block can rotate).
    pub(crate) inertias: Vec<Option<f64>>,
    /// Each coordinate's value, or its guess when it is an unknown.
    pub(crate) coords: Vec<f64>,
    /// Each angle coordinate's reference angle (0 for others).
    pub(crate) references: Vec<f64>,
    /// Each body's guess (x, y, angle).
    pub(crate) guesses: Vec<[Option<f64>; 3]>,
    /// Characteristic length: the largest length or coordinate in the problem.
    pub(crate) length_scale: f64,
    /// Where bodies and points sit in p.
    pub(crate) layout: crate::pose::Layout,
}

impl Model {
    /// Validates a problem file into a model.
    ///
    /// # Errors
    /// Every trouble found, bundled into one [`Error`] (see [`Error::more`]): unknown or
    /// duplicate names, expressions that do not parse, non-finite numbers, unknowns that name
    /// nothing, a coordinate without a value, limits exceeded.
    pub(crate) fn new(file: &ProblemFile) -> Result<Model, Error> {
        if file.bodies.len() > MAX_BODIES {
            return Err(Error::new(
                ErrorKind::Limit,
                "bodies",
                format!(
                    "{} bodies; at most {MAX_BODIES} are allowed",
                    file.bodies.len()
                ),
            ));
        }
        for (what, n) in [
            ("joints", file.joints.len()),
            ("loads", file.loads.len()),
            ("coordinates", file.coordinates.len()),
        ] {
            if n > MAX_ITEMS {
                return Err(Error::new(
                    ErrorKind::Limit,
                    what,
                    format!("{n} {what}; at most {MAX_ITEMS} are allowed"),
                ));
            }
        }
        if file.parameters.len() > MAX_PARAMETERS {
            return Err(Error::new(
                ErrorKind::Limit,
                "parameters",
                format!("at most {MAX_PARAMETERS} parameters are allowed"),
            ));
        }
        let mut b = Resolver {
            errors: Vec::new(),
            // `t`, the time, after the parameters (unless a parameter is named t): loads may
            // depend on it; statics reads it at settings.time
            param_names: file
                .parameters
                .keys()
                .cloned()
                .chain((!file.parameters.contains_key("t")).then(|| "t".to_string()))
                .collect(),
            file,
            // room for all at once: a generated file may have 10⁵ bodies
            points: Vec::with_capacity(3 * file.bodies.len()),
            bodies: Vec::with_capacity(file.bodies.len()),
            body_points: Vec::with_capacity(file.bodies.len()),
            body_lookup: std::collections::HashMap::with_capacity(file.bodies.len()),
            uses_time: std::cell::Cell::new(false),
            time_allowed: false,
        };
        let params = build_params(&mut b);
        build_bodies(&mut b);
        let joints = build_joints(&mut b);
        b.time_allowed = true;
        let mut loads = build_loads(&mut b, &joints);
        b.time_allowed = false;
        let mut coords = build_coords(&mut b);
        let (unknowns, magnitude_loads, released, released_bars) =
            build_unknowns(&mut b, &mut loads, &mut coords, &joints);
        // A load whose magnitude is missing must be an unknown.
        for (i, l) in loads.iter().enumerate() {
            if l.unknown.is_none() && l.kind.magnitude_missing() {
                let path = l.path.clone();
                let name = l.name.clone();
                b.err(
                    ErrorKind::Invalid,
                    &path,
                    format!("load \"{name}\" has no magnitude and is not an unknown"),
                )
                .hints
                .push(format!(
                    "give its magnitude, or list \"{name}\" in \"unknowns\" (loads[{i}])"
                ));
            }
        }
        for c in &coords {
            if !c.unknown && c.value.is_none() {
                let (path, name) = (c.path.clone(), c.name.clone());
                b.err(
                    ErrorKind::Invalid,
                    &path,
                    format!("coordinate \"{name}\" has no value and is not an unknown"),
                )
                .hints
                .push(format!(
                    "give it a \"value\", or list \"{name}\" in \"unknowns\" with a \"guess\""
                ));
            }
        }
        let settings = file.settings.clone().unwrap_or_default();
        check_elastic_structure(&mut b, &loads, settings.engine);
        check_names_in_settings(&mut b, &settings, &joints, &coords);
        let (tolerance, cross_check_tolerance, max_iterations) = solver_settings(&mut b, &settings);
        if let Some(e) = Error::bundle(std::mem::take(&mut b.errors)) {
            return Err(e);
        }
        let dim = b.bodies.iter().map(BodyDef::dim).sum();
        Ok(Model {
            title: file.title.clone(),
            params,
            bodies: b.bodies,
            points: b.points,
            joints,
            loads,
            coords,
            unknowns,
            released,
            released_bars,
            magnitude_loads,
            dim,
            tolerance,
            max_iterations,
            cross_check_tolerance,
            reactions: settings.reactions.clone(),
            engine: settings.engine.unwrap_or_default(),
            time: settings.time.unwrap_or(0.0),
            uses_time: b.uses_time.get(),
            time_slot: !file.parameters.contains_key("t"),
            displacements: settings.displacements.clone(),
            kept: crate::sparse::Kept::default(),
        })
    }

    /// The parameter values given in the file, with `overrides` (name → value) applied.
    ///
    /// # Errors
    /// An unknown name in `overrides`, or a parameter expression undefined at these values.
    pub(crate) fn parameter_values(&self, overrides: &[(String, f64)]) -> Result<Vec<f64>, Error> {
        for (name, _) in overrides {
            if !self.params.iter().any(|p| &p.name == name) {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    "",
                    format!("unknown parameter \"{name}\""),
                )
                .hint(format!(
                    "the parameters are {}",
                    quoted_list(self.params.iter().map(|p| p.name.as_str()))
                )));
            }
        }
        let mut values: Vec<f64> = Vec::with_capacity(self.params.len());
        for (i, p) in self.params.iter().enumerate() {
            let v = match overrides.iter().rev().find(|(n, _)| n == &p.name) {
                Some((_, v)) => *v,
                None => p.value.eval(&values).map_err(|e| {
                    Error::new(
                        ErrorKind::Expression,
                        format!("parameters.{}", p.name),
                        format!("parameter \"{}\" is undefined: {e}", p.name),
                    )
                })?,
            };
            if !v.is_finite() {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    format!("parameters.{}", p.name),
                    "the value is not a finite number",
                ));
            }
            values.push(v);
            debug_assert_eq!(values.len(), i + 1);
        }
        Ok(values)
    }

    /// Evaluates every expression at the parameter values `params`.
    ///
    /// # Errors
    /// An expression undefined at these values (division by zero…), a length that is not
    /// positive, a zero direction, a negative mass.
    pub(crate) fn instantiate(&self, params: &[f64]) -> Result<Instance, Error> {
        self.instantiate_at(params, self.time)
    }

    /// [`Model::instantiate`] at the time `time` (what the loads that depend on `t` read).
    ///
    /// # Errors
    /// As [`Model::instantiate`].
    pub(crate) fn instantiate_at(&self, params: &[f64], time: f64) -> Result<Instance, Error> {
        // the expressions' variables: the parameters, then the time when it has a slot
        let vars: Vec<f64> = if self.time_slot {
            params.iter().copied().chain([time]).collect()
        } else {
            params.to_vec()
        };
        let ev = |e: &Expr, path: &dyn std::fmt::Display| -> Result<f64, Error> {
            e.eval(&vars).map_err(|err| {
                Error::new(
                    ErrorKind::Expression,
                    path.to_string(),
                    format!("the expression is undefined here: {err}"),
                )
            })
        };
        let ev2 = |e: &[Expr; 2], path: &str| -> Result<[f64; 2], Error> {
            Ok([
                ev(&e[0], &format_args!("{path}[0]"))?,
                ev(&e[1], &format_args!("{path}[1]"))?,
            ])
        };
        let mut scale: f64 = 0.0;
        for b in &self.bodies {
            if let Some(l) = &b.length {
                let v = ev(l, &format_args!("{}.length", b.path))?;
                if v <= 0.0 {
                    return Err(Error::new(
                        ErrorKind::Invalid,
                        format!("{}.length", b.path),
                        format!("the length of \"{}\" is {v}; it must be positive", b.name),
                    ));
                }
                scale = scale.max(v);
            }
        }
        let mut points = Vec::with_capacity(self.points.len());
        for pt in &self.points {
            let at = ev2(&pt.at, &pt.path)?;
            scale = scale.max(at[0].abs()).max(at[1].abs());
            points.push(at);
        }
        let mut masses = Vec::with_capacity(self.bodies.len());
        let mut inertias = Vec::with_capacity(self.bodies.len());
        let mut guesses = Vec::with_capacity(self.bodies.len());
        for (bi, b) in self.bodies.iter().enumerate() {
            masses.push(match &b.mass {
                Some((m, pt)) => {
                    let v = ev(m, &format_args!("{}.mass", b.path))?;
                    if v < 0.0 {
                        return Err(Error::new(
                            ErrorKind::Invalid,
                            format!("{}.mass", b.path),
                            format!("the mass of \"{}\" is {v}; it must not be negative", b.name),
                        ));
                    }
                    Some((v, *pt))
                }
                None => None,
            });
            inertias.push(inertia_of(b, masses[bi].map(|m| m.0), &ev)?);
            let mut g = [None; 3];
            for (k, field) in ["x", "y", "angle"].iter().enumerate() {
                if let Some(e) = &b.guess[k] {
                    g[k] = Some(ev(e, &format_args!("{}.guess.{field}", b.path))?);
                }
            }
            guesses.push(g);
        }
        let values = crate::resolve::Values {
            params: &vars,
            masses: &masses,
        };
        let mut joints = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let joint = j.kind.instantiate(&values, &j.path, &j.name)?;
            scale = scale.max(joint.length_scale());
            joints.push(joint);
        }
        let mut loads = Vec::with_capacity(self.loads.len());
        for l in &self.loads {
            loads.push(l.kind.instantiate(&values, &l.path, l.unknown.is_some())?);
        }
        let mut coords = Vec::with_capacity(self.coords.len());
        let mut references = Vec::with_capacity(self.coords.len());
        for c in &self.coords {
            let v = if c.unknown {
                match (&c.guess, &c.value) {
                    (Some(g), _) => ev(g, &format_args!("{}.guess", c.path))?,
                    (None, Some(v)) => ev(v, &format_args!("{}.value", c.path))?,
                    (None, None) => 0.0,
                }
            } else {
                match &c.value {
                    Some(v) => ev(v, &format_args!("{}.value", c.path))?,
                    None => 0.0,
                }
            };
            if !c.is_angle() {
                scale = scale.max(v.abs());
            }
            coords.push(v);
            references.push(match &c.kind {
                CoordKind::Angle { reference, .. } => {
                    ev(reference, &format_args!("{}.reference", c.path))?
                }
                _ => 0.0,
            });
        }
        for g in &guesses {
            for v in g.iter().take(2).flatten() {
                scale = scale.max(v.abs());
            }
        }
        let length_scale = if scale > 0.0 && scale.is_finite() {
            scale
        } else {
            1.0
        };
        let layout = crate::pose::Layout::new(
            self.bodies
                .iter()
                .map(|b| (b.offset, b.kind != BodyKind::Particle))
                .collect(),
            self.points
                .iter()
                .zip(&points)
                .map(|(d, at)| (d.body, *at))
                .collect(),
            vars,
        );
        Ok(Instance {
            time,
            params: params.to_vec(),
            layout,
            joints,
            loads,
            masses,
            inertias,
            coords,
            references,
            guesses,
            length_scale,
        })
    }

    /// A body.
    /// Parameter name → value.
    pub(crate) fn parameter_map(&self, values: &[f64]) -> indexmap::IndexMap<String, f64> {
        self.params
            .iter()
            .zip(values)
            .map(|(p, v)| (p.name.clone(), *v))
            .collect()
    }

    /// Every body's pose (x, y, angle; a particle's angle 0) at p, by name.
    pub(crate) fn poses(&self, p: &[f64]) -> indexmap::IndexMap<String, crate::solution::Pose> {
        self.bodies
            .iter()
            .map(|b| {
                let o = b.offset;
                let angle = if b.dim() == 3 { p[o + 2] } else { 0.0 };
                let pose = crate::solution::Pose {
                    x: p[o],
                    y: p[o + 1],
                    angle,
                };
                (b.name.clone(), pose)
            })
            .collect()
    }

    /// The maximal coordinates p of a set of poses (the inverse of [`Model::poses`]); a body
    /// missing from `poses` stays at 0.
    pub(crate) fn positions(
        &self,
        poses: &indexmap::IndexMap<String, crate::solution::Pose>,
    ) -> Vec<f64> {
        let mut p = vec![0.0; self.dim];
        for b in &self.bodies {
            if let Some(pose) = poses.get(&b.name) {
                p[b.offset] = pose.x;
                p[b.offset + 1] = pose.y;
                if b.dim() == 3 {
                    p[b.offset + 2] = pose.angle;
                }
            }
        }
        p
    }

    pub(crate) fn body(&self, b: BodyId) -> &BodyDef {
        &self.bodies[b.index()]
    }

    /// A point.
    pub(crate) fn point(&self, pt: PointId) -> &PointDef {
        &self.points[pt.index()]
    }

    /// A joint.
    pub(crate) fn joint(&self, j: JointId) -> &JointDef {
        &self.joints[j.index()]
    }

    /// A load.
    pub(crate) fn load(&self, l: LoadId) -> &LoadDef {
        &self.loads[l.index()]
    }

    /// Whether its generalized forces depend on the rates or the time: a dashpot, or a load
    /// that reads `t` (the checker's steps then take q̇ and t).
    pub(crate) fn is_dynamic(&self) -> bool {
        self.uses_time
            || self
                .loads
                .iter()
                .any(|l| matches!(l.kind.kind_name(), "dashpot" | "torsion_dashpot"))
    }

    /// Whether it has elastic members (links with a stiffness): a structure that deforms,
    /// solved in maximal coordinates.
    pub(crate) fn is_elastic(&self) -> bool {
        self.loads.iter().any(|l| l.kind.is_elastic_link())
    }

    /// The same structure with every elastic member rigid (a rigid link in its place): its
    /// collapse modes are the motions that stretch no elastic member to first order.
    pub(crate) fn with_rigid_members(&self) -> Model {
        let mut m = self.clone();
        let loads = std::mem::take(&mut m.loads);
        for l in loads {
            match l.kind.as_rigid_link() {
                Some(kind) => m.joints.push(JointDef {
                    name: l.name,
                    kind,
                    path: l.path,
                }),
                None => m.loads.push(l),
            }
        }
        m
    }

    /// The names of the reactions and member forces found by releasing their constraint, in
    /// the order they are reported (joints' components and links, then bars).
    pub(crate) fn released_names(&self) -> impl Iterator<Item = &str> {
        self.released
            .iter()
            .map(|r| r.0.as_str())
            .chain(self.released_bars.iter().map(|r| r.0.as_str()))
    }

    /// The index of the coordinate named `name`.
    pub(crate) fn coord_index(&self, name: &str) -> Option<usize> {
        self.coords.iter().position(|c| c.name == name)
    }

    /// The index of the load named `name`.
    pub(crate) fn load_index(&self, name: &str) -> Option<usize> {
        self.loads.iter().position(|l| l.name == name)
    }

    /// The index of the parameter named `name`.
    pub(crate) fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}

/// The solver's settings (tolerance, cross-check tolerance, iteration cap), each checked.
fn solver_settings(b: &mut Resolver, settings: &format::Settings) -> (f64, f64, u64) {
    let tolerance = settings.tolerance.unwrap_or(DEFAULT_TOLERANCE);
    if !(tolerance > 0.0 && tolerance < 1e-2) {
        b.err(
            ErrorKind::Invalid,
            "settings.tolerance",
            "the tolerance must be in (0, 0.01)",
        );
    }
    let cross_check_tolerance = settings
        .cross_check_tolerance
        .unwrap_or(DEFAULT_CROSS_CHECK_TOLERANCE);
    if !(cross_check_tolerance > 0.0 && cross_check_tolerance < 1.0) {
        b.err(
            ErrorKind::Invalid,
            "settings.cross_check_tolerance",
            "the cross-check tolerance must be in (0, 1)",
        );
    }
    let max_iterations = settings.max_iterations.unwrap_or(DEFAULT_MAX_ITERATIONS);
    if max_iterations == 0 || max_iterations > 100_000 {
        b.err(
            ErrorKind::Invalid,
            "settings.max_iterations",
            "max_iterations must be in 1..=100000",
        );
    }
    (tolerance, cross_check_tolerance, max_iterations)
}

/// A body's moment of inertia about its mass centre: the file's, else a uniform bar's
/// m·length²/12, nothing for a particle or a body without mass; `None` for a block with a mass
/// and no inertia given (dynamics asks for it where the block turns).
fn inertia_of(
    b: &BodyDef,
    mass: Option<f64>,
    ev: &dyn Fn(&Expr, &dyn std::fmt::Display) -> Result<f64, Error>,
) -> Result<Option<f64>, Error> {
    if let Some(e) = &b.inertia {
        let v = ev(e, &format_args!("{}.inertia", b.path))?;
        if v < 0.0 {
            return Err(Error::new(
                ErrorKind::Invalid,
                format!("{}.inertia", b.path),
                format!(
                    "the inertia of \"{}\" is {v}; it must not be negative",
                    b.name
                ),
            ));
        }
        return Ok(Some(v));
    }
    Ok(match (b.kind, mass) {
        (BodyKind::Particle, _) | (_, None) => Some(0.0),
        (BodyKind::Bar, Some(m)) => {
            let l = match &b.length {
                Some(l) => ev(l, &format_args!("{}.length", b.path))?,
                None => 0.0,
            };
            Some(m * l * l / 12.0)
        }
        (BodyKind::Block, Some(m)) => (m == 0.0).then_some(0.0),
    })
}

/// The joints and coordinates that `settings` names must exist.
fn check_names_in_settings(
    b: &mut Resolver,
    settings: &format::Settings,
    joints: &[JointDef],
    coords: &[CoordDef],
) {
    for (i, r) in settings.reactions.iter().enumerate() {
        if !joints.iter().any(|j| &j.name == r) {
            let hint = format!(
                "joints are {}",
                quoted_list(joints.iter().map(|j| j.name.as_str()))
            );
            b.err(
                ErrorKind::Invalid,
                format_args!("settings.reactions[{i}]"),
                format!("unknown joint \"{r}\""),
            )
            .hints
            .push(hint);
        }
    }
    for (i, d) in settings.displacements.iter().enumerate() {
        if !coords.iter().any(|c| &c.name == d) {
            b.err(
                ErrorKind::Invalid,
                format_args!("settings.displacements[{i}]"),
                format!("unknown coordinate \"{d}\""),
            )
            .hints
            .push("list coordinates by the names in \"coordinates\"".to_string());
        }
    }
}

fn build_params(b: &mut Resolver) -> Vec<ParamDef> {
    let mut out = Vec::new();
    let file = b.file;
    for (i, (name, p)) in file.parameters.iter().enumerate() {
        let path = format!("parameters.{name}");
        check_name(b, name, &path, "parameter");
        if matches!(name.as_str(), "pi" | "deg") || is_function(name) {
            b.err(
                ErrorKind::Invalid,
                &path,
                format!("\"{name}\" is reserved by the expression language; choose another name"),
            );
        }
        let value = b.expr_with(p.value(), &path, i, None);
        let range = match p {
            format::Parameter::Full(s) => s.range.as_ref().map(|r| {
                [
                    b.expr_with(&r[0], format_args!("{path}.range[0]"), i, None),
                    b.expr_with(&r[1], format_args!("{path}.range[1]"), i, None),
                ]
            }),
            _ => None,
        };
        // written in degrees: its value, or its range, uses `deg`
        let has_deg = |v: &format::Value| match v {
            format::Value::Expr(t) => t
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .any(|w| w == "deg"),
            format::Value::Number(_) => false,
        };
        let in_degrees = has_deg(p.value())
            || matches!(p, format::Parameter::Full(s) if s.range.as_ref().is_some_and(|r| r.iter().any(has_deg)));
        out.push(ParamDef {
            name: name.clone(),
            value,
            range,
            in_degrees,
        });
    }
    out
}

fn is_function(name: &str) -> bool {
    matches!(
        name,
        "sin"
            | "cos"
            | "tan"
            | "cot"
            | "sec"
            | "csc"
            | "asin"
            | "acos"
            | "atan"
            | "atan2"
            | "sqrt"
            | "exp"
            | "ln"
            | "abs"
    )
}

fn build_bodies(b: &mut Resolver) {
    let file = b.file;
    if file.bodies.is_empty() {
        b.err(ErrorKind::Invalid, "bodies", "the problem has no bodies");
    }
    let mut offset = 0;
    for (i, body) in file.bodies.iter().enumerate() {
        let path = crate::fmt::indexed("bodies", i);
        let name = body.name().to_string();
        check_name(b, &name, format_args!("{path}.name"), "body");
        if name == "ground" {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                "\"ground\" is reserved for the fixed frame",
            );
        }
        if b.body_lookup.contains_key(&name) {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                format!("a second body named \"{name}\""),
            )
            .hints
            .push("body names must be unique".to_string());
        }
        let (kind, length, points, mass, mass_center, guess) = match body {
            format::Body::Bar {
                length,
                points,
                mass,
                mass_center,
                guess,
                ..
            } => (
                BodyKind::Bar,
                Some(length),
                Some(points),
                mass,
                mass_center.clone(),
                guess,
            ),
            format::Body::Block {
                points,
                mass,
                mass_center,
                guess,
                ..
            } => (
                BodyKind::Block,
                None,
                Some(points),
                mass,
                mass_center.clone(),
                guess,
            ),
            format::Body::Particle { mass, guess, .. } => {
                (BodyKind::Particle, None, None, mass, None, guess)
            }
        };
        let inertia = match body {
            format::Body::Bar { inertia, .. } | format::Body::Block { inertia, .. } => inertia
                .as_ref()
                .map(|v| b.expr(v, format_args!("{path}.inertia"))),
            format::Body::Particle { .. } => None,
        };
        let length = length.map(|l| b.expr(l, format_args!("{path}.length")));
        let g = guess.clone().unwrap_or_default();
        let guess = [
            g.x.as_ref()
                .map(|v| b.expr(v, format_args!("{path}.guess.x"))),
            g.y.as_ref()
                .map(|v| b.expr(v, format_args!("{path}.guess.y"))),
            g.angle
                .as_ref()
                .map(|v| b.expr(v, format_args!("{path}.guess.angle"))),
        ];
        if kind == BodyKind::Particle && guess[2].is_some() {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.guess.angle"),
                "a particle has no angle",
            );
        }
        let id = b.bodies.len();
        b.body_lookup.entry(name.clone()).or_insert(id);
        b.bodies.push(BodyDef {
            name: name.clone(),
            kind,
            offset,
            length: length.clone(),
            mass: None,
            inertia,
            guess,
            path: path.clone(),
        });
        offset += b.bodies[id].dim();
        b.body_points.push(Vec::new());
        match kind {
            BodyKind::Bar => {
                let l = length.unwrap_or(Expr::Num(f64::NAN));
                let lpath = crate::fmt::joined(&path, '.', "length");
                b.add_local(id, "start", [Expr::Num(0.0), Expr::Num(0.0)], lpath.clone());
                b.add_local(id, "end", [l.clone(), Expr::Num(0.0)], lpath.clone());
                b.add_local(
                    id,
                    "center",
                    [
                        Expr::Div(Box::new(l), Box::new(Expr::Num(2.0))),
                        Expr::Num(0.0),
                    ],
                    lpath,
                );
            }
            _ => {
                b.add_local(id, "origin", [Expr::Num(0.0), Expr::Num(0.0)], path.clone());
            }
        }
        for (pname, at) in points.into_iter().flatten() {
            let ppath = format!("{path}.points.{pname}");
            check_name(b, pname, &ppath, "point");
            if b.body_points[id].iter().any(|(n, _)| n == pname) {
                b.err(
                    ErrorKind::Invalid,
                    &ppath,
                    format!("\"{name}\" already has a point named \"{pname}\""),
                );
                continue;
            }
            let at = b.vec2(at, &ppath);
            b.add_local(id, pname, at, ppath);
        }
        resolve_mass(b, id, mass.as_ref(), mass_center);
    }
}

fn build_joints(b: &mut Resolver) -> Vec<JointDef> {
    let file = b.file;
    let mut out: Vec<JointDef> = Vec::with_capacity(file.joints.len());
    let mut names = std::collections::HashSet::with_capacity(file.joints.len());
    for (i, j) in file.joints.iter().enumerate() {
        if matches!(
            j,
            format::Joint::Link {
                stiffness: Some(_),
                ..
            }
        ) {
            continue; // an elastic link is a load: build_loads resolves it
        }
        let path = crate::fmt::indexed("joints", i);
        let (name, kind) = JointKind::from_file(b, j, i);
        check_name(b, &name, format_args!("{path}.name"), "joint");
        if !names.insert(name.clone()) {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                format!("a second joint named \"{name}\""),
            );
        }
        // A joint that failed to resolve has an error recorded; the build stops before use.
        if let Some(kind) = kind {
            out.push(JointDef { name, kind, path });
        }
    }
    out
}

fn build_loads(b: &mut Resolver, joints: &[JointDef]) -> Vec<LoadDef> {
    let file = b.file;
    let mut out: Vec<LoadDef> = Vec::with_capacity(file.loads.len());
    let sites = JointSites {
        names: joints.iter().map(|j| j.name.as_str()).collect(),
        hinges: joints.iter().map(|j| j.kind.hinge()).collect(),
    };
    let mut seen = Vec::new();
    let mut names = std::collections::HashSet::with_capacity(file.loads.len());
    for (i, l) in file.loads.iter().enumerate() {
        let path = crate::fmt::indexed("loads", i);
        let (name, kind) = LoadKind::from_file(b, l, i, &sites, &mut seen);
        check_name(b, &name, format_args!("{path}.name"), "load");
        if !names.insert(name.clone()) {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                format!("a second load named \"{name}\""),
            );
        }
        if let Some(kind) = kind {
            out.push(LoadDef {
                name,
                kind,
                unknown: None,
                path,
            });
        }
    }
    // the elastic links of the joints: loads that act along members
    for (i, j) in file.joints.iter().enumerate() {
        let Some((name, kind)) = crate::elements::load::elastic_link_from_joint(b, j, i) else {
            continue;
        };
        let path = crate::fmt::indexed("joints", i);
        check_name(b, &name, format_args!("{path}.name"), "joint");
        if !names.insert(name.clone()) {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                format!("an elastic link is named \"{name}\" like a load"),
            );
        }
        if let Some(kind) = LoadKind::from_elastic_link(kind) {
            out.push(LoadDef {
                name,
                kind,
                unknown: None,
                path,
            });
        }
    }
    out
}

/// An elastic member makes a structure that deforms: it is solved with no coordinates and no
/// unknowns, in maximal coordinates.
fn check_elastic_structure(b: &mut Resolver, loads: &[LoadDef], engine: Option<format::Engine>) {
    let Some(first) = loads.iter().find(|l| l.kind.is_elastic_link()) else {
        return;
    };
    let path = format!("{}.stiffness", first.path);
    let file = b.file;
    if !file.coordinates.is_empty() || !file.unknowns.is_empty() {
        b.err(
            ErrorKind::Invalid,
            &path,
            "an elastic member makes this a structure that deforms under its loads: it takes no coordinates and no unknowns (every reaction and member force is reported)",
        )
        .hints
        .push("write \"coordinates\": [] and \"unknowns\": []; for an elastic element in a mechanism use a spring with a rest_length".to_string());
    }
    if engine == Some(format::Engine::Reduced) {
        b.err(
            ErrorKind::Invalid,
            "settings.engine",
            "a structure with elastic members is solved in maximal coordinates (the nodes' displacements): the reduced engine cannot",
        )
        .hints
        .push("leave settings.engine out, or write \"maximal\"".to_string());
    }
}

fn build_coords(b: &mut Resolver) -> Vec<CoordDef> {
    let file = b.file;
    let mut out: Vec<CoordDef> = Vec::with_capacity(file.coordinates.len());
    let mut names = std::collections::HashSet::with_capacity(file.coordinates.len());
    for (i, c) in file.coordinates.iter().enumerate() {
        let path = crate::fmt::indexed("coordinates", i);
        let kind = match c {
            format::Coordinate::Angle {
                body, reference, ..
            } => {
                let bd = b.body(body, format_args!("{path}.body"));
                if let Some(bd) = bd {
                    if b.body_def(bd).kind == BodyKind::Particle {
                        b.err(
                            ErrorKind::Invalid,
                            format_args!("{path}.body"),
                            "a particle has no angle; use an \"x\" or \"y\" coordinate",
                        );
                    }
                }
                let r = match reference {
                    None => Expr::Num(0.0),
                    Some(Value::Expr(s))
                        if matches!(
                            s.as_str(),
                            "+x" | "x" | "-x" | "up" | "down" | "+y" | "-y"
                        ) =>
                    {
                        Expr::Num(match s.as_str() {
                            "-x" => std::f64::consts::PI,
                            "up" | "+y" => std::f64::consts::FRAC_PI_2,
                            "down" | "-y" => -std::f64::consts::FRAC_PI_2,
                            _ => 0.0,
                        })
                    }
                    Some(v) => b.expr(v, format_args!("{path}.reference")),
                };
                bd.map(|body| CoordKind::Angle { body, reference: r })
            }
            format::Coordinate::X { point, .. } => b
                .body_point(point, format_args!("{path}.point"))
                .map(CoordKind::X),
            format::Coordinate::Y { point, .. } => b
                .body_point(point, format_args!("{path}.point"))
                .map(CoordKind::Y),
            format::Coordinate::RelativeAngle { bodies, .. } => {
                let a = b.body(&bodies[0], format_args!("{path}.bodies[0]"));
                let c = b.body(&bodies[1], format_args!("{path}.bodies[1]"));
                a.zip(c).map(|(a, c)| CoordKind::Relative(a, c))
            }
            format::Coordinate::Distance { points, .. } => {
                let a = b.point_ref(&points[0], &format!("{path}.points[0]"));
                let c = b.point_ref(&points[1], &format!("{path}.points[1]"));
                a.zip(c).map(|(a, c)| CoordKind::Distance(a, c))
            }
        };
        let name = c.name().to_string();
        check_name(b, &name, format_args!("{path}.name"), "coordinate");
        if !names.insert(name.clone()) {
            b.err(
                ErrorKind::Invalid,
                format_args!("{path}.name"),
                format!("a second coordinate named \"{name}\""),
            );
        }
        let (value, guess) = c.value_guess();
        let value = value
            .as_ref()
            .map(|v| b.expr(v, format_args!("{path}.value")));
        let guess = guess
            .as_ref()
            .map(|v| b.expr(v, format_args!("{path}.guess")));
        let velocity = c
            .velocity()
            .as_ref()
            .map(|v| b.expr(v, format_args!("{path}.velocity")));
        if let Some(kind) = kind {
            out.push(CoordDef {
                name,
                kind,
                value,
                guess,
                velocity,
                unknown: false,
                path,
            });
        }
    }
    out
}

/// What `unknowns` lists: coordinates and load magnitudes (matched against the degrees of
/// freedom), and reactions or member forces to find by releasing their constraint.
type Unknowns = (
    Vec<(String, UnknownTarget)>,
    Vec<LoadId>,
    Vec<(String, String, Option<String>, String)>,
    Vec<(String, BodyId, String)>,
);

fn build_unknowns(
    b: &mut Resolver,
    loads: &mut [LoadDef],
    coords: &mut [CoordDef],
    joints: &[JointDef],
) -> Unknowns {
    let file = b.file;
    let mut out: Vec<(String, UnknownTarget)> = Vec::with_capacity(file.unknowns.len());
    let mut mags = Vec::new();
    let mut released = Vec::new();
    let mut bars = Vec::new();
    let mut listed = std::collections::HashSet::with_capacity(file.unknowns.len());
    let mut coord_at = std::collections::HashMap::with_capacity(coords.len());
    for (i, c) in coords.iter().enumerate() {
        coord_at.entry(c.name.clone()).or_insert(i);
    }
    let mut load_at = std::collections::HashMap::with_capacity(loads.len());
    for (i, l) in loads.iter().enumerate() {
        load_at.entry(l.name.clone()).or_insert(i);
    }
    for (i, u) in file.unknowns.iter().enumerate() {
        let path = format!("unknowns[{i}]");
        if !listed.insert(u.clone()) {
            b.err(
                ErrorKind::Invalid,
                &path,
                format!("\"{u}\" is listed twice"),
            );
            continue;
        }
        let ci = coord_at.get(u).copied();
        let li = load_at.get(u).copied();
        match (ci, li) {
            (Some(_), Some(_)) => {
                b.err(
                    ErrorKind::Invalid,
                    &path,
                    format!("\"{u}\" names both a coordinate and a load"),
                )
                .hints
                .push("rename one of them".to_string());
            }
            (Some(c), None) => {
                coords[c].unknown = true;
                out.push((u.clone(), UnknownTarget::Coordinate(CoordId::new(c))));
            }
            (None, Some(l)) => {
                if let Err((msg, hint)) = loads[l].kind.unknown_magnitude() {
                    let e = b.err(ErrorKind::Invalid, &path, format!("\"{u}\": {msg}"));
                    if let Some(h) = hint {
                        e.hints.push(h.to_string());
                    }
                    continue;
                }
                loads[l].unknown = Some(mags.len());
                mags.push(LoadId::new(l));
                out.push((u.clone(), UnknownTarget::Load(LoadId::new(l))));
            }
            (None, None) => {
                // a joint's reaction component (`A.y`) or a link's force (`BD`): found by
                // releasing that constraint
                let (joint, component) = match u.rsplit_once('.') {
                    Some((j, c)) if joints.iter().any(|jd| jd.name == j) => {
                        (j.to_string(), Some(c.to_string()))
                    }
                    _ => (u.clone(), None),
                };
                if joints.iter().any(|jd| jd.name == joint) {
                    released.push((u.clone(), joint, component, path));
                    continue;
                }
                // a bar's axial force (it must be a member at the equilibrium: checked there)
                if let Some(bi) = b.bodies.iter().position(|bd| bd.name == *u) {
                    if b.bodies[bi].kind == BodyKind::Bar {
                        bars.push((u.clone(), BodyId::new(bi), path));
                        continue;
                    }
                }
                let mut names: Vec<&str> = coords.iter().map(|c| c.name.as_str()).collect();
                names.extend(loads.iter().map(|l| l.name.as_str()));
                let hint = format!(
                    "coordinates and loads are {}; a reaction is JOINT.COMPONENT (A.x, A.y), a link's force its name",
                    quoted_list(names)
                );
                b.err(
                    ErrorKind::Invalid,
                    &path,
                    format!("unknown \"{u}\" is neither a coordinate, a load nor a joint"),
                )
                .hints
                .push(hint);
            }
        }
    }
    (out, mags, released, bars)
}

/// A body's mass and the point where it sits: its `mass_center` (a point name or local
/// coordinates), by default a bar's centre or a block's origin.
fn resolve_mass(
    b: &mut Resolver,
    id: usize,
    mass: Option<&Value>,
    mass_center: Option<LocalPoint>,
) {
    let (name, path, kind) = {
        let body = &b.bodies[id];
        (body.name.clone(), body.path.clone(), body.kind)
    };
    if let Some(m) = mass {
        let me = b.expr(m, format_args!("{path}.mass"));
        let pt = match mass_center {
            None => b.body_point(
                &format!(
                    "{name}.{}",
                    if kind == BodyKind::Bar {
                        "center"
                    } else {
                        "origin"
                    }
                ),
                &path,
            ),
            Some(LocalPoint::Name(n)) => {
                b.body_point(&format!("{name}.{n}"), format_args!("{path}.mass_center"))
            }
            Some(LocalPoint::Coords(c)) => {
                let at = b.vec2(&c, format_args!("{path}.mass_center"));
                Some(b.add_local(id, "mass_center", at, format!("{path}.mass_center")))
            }
        };
        if let Some(pt) = pt {
            b.bodies[id].mass = Some((me, pt));
        }
    } else if mass_center.is_some() {
        b.err(
            ErrorKind::Invalid,
            format_args!("{path}.mass_center"),
            "a mass centre without a mass",
        )
        .hints
        .push("add \"mass\", or remove \"mass_center\"".to_string());
    }
}
