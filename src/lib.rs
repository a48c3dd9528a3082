//! # virtwork
//!
//! Statics of planar rigid-body mechanisms by the principle of virtual work, with every answer
//! cross-checked by an independent Newton–Euler free-body solution.
//!
//! A problem (bodies, joints, loads, generalized coordinates, unknowns) comes from a JSON file
//! or is built in Rust; [`Problem::solve`] forms δW = Σ Q_j δq_j, finds the equilibrium (a
//! linear solve for unknown load magnitudes, Newton's method through argmin for unknown
//! configurations) and returns a [`Solution`] that serde serializes.
//!
//! ```
//! let json = r#"{
//!   "parameters": { "F": 100, "l": 2, "a": 0.5 },
//!   "bodies": [ { "name": "bar", "type": "bar", "length": "l", "points": { "A": ["a", 0] } } ],
//!   "joints": [ { "name": "O", "type": "pivot", "point": "bar.start", "at": [0, 0] } ],
//!   "loads": [
//!     { "name": "F", "type": "force", "point": "bar.end", "vector": [0, "-F"] },
//!     { "name": "R", "type": "force", "point": "bar.A", "direction": [0, 1] }
//!   ],
//!   "coordinates": [ { "name": "theta", "type": "angle", "body": "bar", "value": 0 } ],
//!   "unknowns": ["R"]
//! }"#;
//! let problem = virtwork::Problem::from_json(json).unwrap();
//! let solution = problem.solve().unwrap();
//! assert!((solution.unknowns["R"] - 400.0).abs() < 1e-9);      // R = F·l/a
//! assert!(solution.cross_check.agrees);                        // Newton–Euler agrees
//! assert!((solution.cross_check.reactions["O"].fy + 300.0).abs() < 1e-9);
//! ```

#![warn(missing_docs)]

mod body;
pub mod check;
pub mod draw;
pub mod dynamics;
mod elements;
pub mod energy;
mod engine;
mod equilibrium;
pub mod error;
pub mod expr;
mod fmt;
pub mod format;
mod ids;
mod json;
mod kinematics;
mod model;
mod newton_euler;
mod notes;
#[cfg(feature = "plot")]
pub mod plot;
mod pose;
pub mod report;
mod resolve;
mod sample;
pub mod scalar;
pub mod sheet;
pub mod solution;
mod solve;
mod solver;
mod sparse;
pub mod sweep;
mod tagged;
mod tolerances;
mod virtual_work;

pub use error::{Error, ErrorKind};
pub use format::ProblemFile;
use model::Model;
pub use solution::Solution;

/// Largest problem file accepted, in bytes.
pub const MAX_FILE_SIZE: usize = 64 * 1024 * 1024;

/// A validated problem with its parameter values.
#[derive(Debug, Clone)]
pub struct Problem {
    file: ProblemFile,
    model: Model,
    overrides: Vec<(String, f64)>,
}

impl Problem {
    /// Parses and validates a problem from JSON text.
    ///
    /// # Errors
    /// [`ErrorKind::Json`] for text that is not JSON (with line and column),
    /// [`ErrorKind::Format`] for a missing, unknown or mistyped field (with its JSON path), and
    /// the model's validation errors ([`Model::new`]).
    ///
    /// ```
    /// let err = virtwork::Problem::from_json(r#"{"bodies": [], "coordinates": [], "oops": 1}"#)
    ///     .unwrap_err();
    /// assert_eq!(err.kind, virtwork::ErrorKind::Format);
    /// assert!(err.message.contains("oops"));
    /// ```
    pub fn from_json(text: &str) -> Result<Problem, Error> {
        // a byte-order mark (as Windows editors write) is not part of the JSON
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.len() > MAX_FILE_SIZE {
            return Err(Error::new(
                ErrorKind::Limit,
                "",
                format!(
                    "the file is {} bytes; at most {MAX_FILE_SIZE} are accepted",
                    text.len()
                ),
            ));
        }
        let file = parse_file(text)?;
        Problem::new(file)
    }

    /// Validates a problem built in Rust.
    ///
    /// # Errors
    /// The model's validation errors ([`Model::new`]).
    pub fn new(file: ProblemFile) -> Result<Problem, Error> {
        let model = Model::new(&file)?;
        // evaluate once so that bad parameter expressions are reported now
        let problem = Problem {
            file,
            model,
            overrides: Vec::new(),
        };
        problem.model.parameter_values(&[])?;
        Ok(problem)
    }

    /// Overrides a parameter's value (angles in radians).
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/tethered_cart.json").unwrap();
    /// let mut p = virtwork::Problem::from_json(&text).unwrap();
    /// p.set_parameter("theta", 45f64.to_radians()).unwrap();
    /// let r = p.solve().unwrap().unknowns["R"];
    /// assert!((r - 50.0).abs() < 1e-9); // R = F / (2 tan 45°)
    /// assert!(p.set_parameter("zeta", 1.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a name that is not a parameter or a value that is not finite.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), Error> {
        if !value.is_finite() {
            return Err(Error::new(
                ErrorKind::Invalid,
                "",
                format!("{name} = {value} is not a finite number"),
            ));
        }
        let mut o = self.overrides.clone();
        o.push((name.to_string(), value));
        self.model.parameter_values(&o)?;
        self.overrides = o;
        Ok(())
    }

    /// Sets the starting guess of an unknown coordinate (radians for an angle), replacing the
    /// file's `guess`: Newton then looks for the equilibrium nearest it, so another guess is the
    /// way to another root.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/rod_pivot.json").unwrap();
    /// let mut p = virtwork::Problem::from_json(&text).unwrap();
    /// p.set_guess("theta", 200f64.to_radians()).unwrap();
    /// // the rod pointing up, pushed over by P: tan θ = 2P/W on the other branch, unstable
    /// let s = p.solve().unwrap();
    /// assert!((s.unknowns["theta"] - 225f64.to_radians()).abs() < 1e-9);
    /// assert_eq!(s.stability.kind, "unstable");
    /// assert!(p.set_guess("zeta", 1.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a name that is not an unknown coordinate or a value that is not
    /// finite (the error's `path` is empty: the caller knows where the name came from).
    pub fn set_guess(&mut self, name: &str, value: f64) -> Result<(), Error> {
        if !value.is_finite() {
            return Err(Error::new(
                ErrorKind::Invalid,
                "",
                format!("{name} = {value} is not a finite number"),
            ));
        }
        let unknown: Vec<String> = self
            .model
            .coords
            .iter()
            .filter(|c| c.unknown)
            .map(|c| c.name.clone())
            .collect();
        let Some(c) = self
            .model
            .coords
            .iter_mut()
            .find(|c| c.unknown && c.name == name)
        else {
            return Err(Error::new(
                ErrorKind::Invalid,
                "",
                format!("\"{name}\" is not an unknown coordinate"),
            )
            .hint(format!(
                "a guess is for a coordinate listed in \"unknowns\": {}",
                error::quoted_list(unknown.iter().map(String::as_str))
            )));
        };
        c.guess = Some(expr::Expr::Num(value));
        Ok(())
    }

    /// Every equilibrium this problem has, for one or two unknown coordinates: Newton from a
    /// grid of guesses over a full turn of each angle (72 guesses for one coordinate, 24 × 24 for
    /// two; a length coordinate is swept over its guess ± 2 length scales), the distinct
    /// converged solutions sorted by the coordinates, each with its stability.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/rod_pivot.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let all = p.all_equilibria().unwrap();
    /// let kinds: Vec<String> = all.iter().map(|s| s.stability.kind.to_string()).collect();
    /// assert_eq!(kinds, ["stable", "unstable"]); // hanging at 45° and standing at 225°
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] without unknown coordinates or with more than two; the errors of
    /// [`Problem::solve`] when no guess converges.
    pub fn all_equilibria(&self) -> Result<Vec<Solution>, Error> {
        solve::all_equilibria(&self.model, &self.parameter_values()?)
    }

    /// The parameter values in use, in file order.
    ///
    /// # Errors
    /// A parameter expression undefined at the overrides.
    pub fn parameter_values(&self) -> Result<Vec<f64>, Error> {
        self.model.parameter_values(&self.overrides)
    }

    /// The validated model.
    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    /// The parameters' names, in file order (the order of [`Problem::parameter_values`]).
    pub fn parameter_names(&self) -> Vec<&str> {
        self.model.params.iter().map(|p| p.name.as_str()).collect()
    }

    /// The position of a parameter in [`Problem::parameter_values`].
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.model.param_index(name)
    }

    /// `n` random parameter sets, each parameter drawn uniformly from its `range` (ranges may
    /// use earlier parameters; a parameter without a range keeps its value), reproducible from
    /// `seed`. The checker grades formulas at such draws.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/hanging_bar.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let draws = p.parameter_draws(7, 3).unwrap();
    /// let (l, a) = (p.parameter_index("l").unwrap(), p.parameter_index("a").unwrap());
    /// assert_eq!(draws.len(), 3);
    /// assert!(draws.iter().all(|d| d[a] >= 0.1 && d[a] <= d[l])); // a in [0.1, l]
    /// assert_eq!(draws, p.parameter_draws(7, 3).unwrap());
    /// ```
    ///
    /// # Errors
    /// A range that is empty or undefined at the values drawn before it.
    pub fn parameter_draws(&self, seed: u64, n: usize) -> Result<Vec<Vec<f64>>, Error> {
        let mut rng = sample::Rng::new(seed);
        (0..n)
            .map(|_| sample::draw(&self.model, &mut rng))
            .collect()
    }

    /// The problem file it came from.
    pub fn file(&self) -> &ProblemFile {
        &self.file
    }

    /// Asks for the virtual-work table (∂r/∂q, each load's term, Q) of these coordinates, as
    /// `settings.displacements` does: the sparse engine gives it only for the coordinates asked
    /// when there are more than 12. The dense path always gives every coordinate's.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a name that is not a coordinate.
    pub fn show_displacements(&mut self, names: &[String]) -> Result<(), Error> {
        for n in names {
            if self.model.coord_index(n).is_none() {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    "",
                    format!("unknown coordinate \"{n}\""),
                )
                .hint(format!(
                    "coordinates are {}",
                    error::quoted_list(self.model.coords.iter().map(|c| c.name.as_str()))
                )));
            }
            if !self.model.displacements.contains(n) {
                self.model.displacements.push(n.clone());
            }
        }
        Ok(())
    }

    /// What the text report shows: the angle coordinates (in degrees too), and the joints whose
    /// released-constraint reaction it shows: `extra`, then those of `settings.reactions`.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a name in `extra` that is not a joint (the error's `path` is
    /// empty: the caller knows where the name came from).
    pub fn report_options(&self, extra: &[String]) -> Result<report::ReportOptions, Error> {
        let joints = &self.model.joints;
        let mut reactions: Vec<String> = Vec::new();
        for r in extra.iter().chain(&self.model.reactions) {
            if !joints.iter().any(|j| &j.name == r) {
                return Err(
                    Error::new(ErrorKind::Invalid, "", format!("unknown joint \"{r}\"")).hint(
                        format!(
                            "joints are {}",
                            error::quoted_list(joints.iter().map(|j| j.name.as_str()))
                        ),
                    ),
                );
            }
            if !reactions.contains(r) {
                reactions.push(r.clone());
            }
        }
        Ok(report::ReportOptions {
            angles: self
                .model
                .coords
                .iter()
                .filter(|c| c.is_angle())
                .map(|c| c.name.clone())
                .collect(),
            reactions,
        })
    }

    /// Finds the equilibrium and cross-checks it.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/rod_pivot.json").unwrap();
    /// let s = virtwork::Problem::from_json(&text).unwrap().solve().unwrap();
    /// // tan θ = 2P/W = 1 at W = 10, P = 5
    /// assert!((s.unknowns["theta"] - std::f64::consts::FRAC_PI_4).abs() < 1e-10);
    /// assert_eq!(s.solver.method, "newton");
    /// assert_eq!(s.stability.kind, "stable");
    /// assert!(s.cross_check.agrees);
    /// ```
    ///
    /// # Errors
    /// See [`ErrorKind`]: counting errors, assembly failures, singular positions, no
    /// convergence. A failed cross-check is not an error: see `solution.cross_check.agrees`.
    pub fn solve(&self) -> Result<Solution, Error> {
        let params = self.parameter_values()?;
        solve::solve(&self.model, &params)
    }

    /// Draws a solution of this problem as SVG: the mechanism at its equilibrium, to scale,
    /// with what `options` asks (reactions, free-body diagrams, a virtual displacement field).
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/hanging_bar.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let s = p.solve().unwrap();
    /// let d = p.draw(&s, &virtwork::draw::DrawOptions::default()).unwrap();
    /// assert!(d.svg.contains("class=\"body bar\""));
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a body or coordinate the options name that the problem does
    /// not have, or a solution of another problem.
    pub fn draw(
        &self,
        solution: &Solution,
        options: &draw::DrawOptions,
    ) -> Result<draw::Drawing, Error> {
        draw::draw(&self.model, solution, options)
    }

    /// The equilibrium path over parameter `name` from `from` to `to` in `steps` equal steps:
    /// each step solved from the previous one's solution (continuation), singular positions,
    /// folds and changes of stability located between steps (see [`sweep`]).
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/tethered_cart.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let (a, b) = (20f64.to_radians(), 70f64.to_radians());
    /// let path = p.sweep("theta", a, b, 5).unwrap();
    /// for row in &path.rows {
    ///     let r = 100.0 / (2.0 * row.value.tan()); // R = F / (2 tan θ)
    ///     assert!((row.unknowns["R"] - r).abs() < 1e-9 * r);
    /// }
    /// assert!(path.events.is_empty());
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a parameter the problem does not have, `from == to`, 0
    /// steps or more than [`sweep::MAX_STEPS`].
    pub fn sweep(
        &self,
        name: &str,
        from: f64,
        to: f64,
        steps: usize,
    ) -> Result<sweep::Sweep, Error> {
        sweep::sweep(
            &self.model,
            &self.parameter_values()?,
            name,
            (from, to),
            steps,
        )
    }

    /// The potential energy V along coordinate `name` over `range` (default: ±1.1π, a little
    /// more than a full turn, about the equilibrium for an angle, ± two length scales for a length) at `steps` + 1
    /// points, the other coordinates and the unknown magnitudes held at their equilibrium
    /// values; its minima (stable equilibria) and maxima (unstable ones) located.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/rod_pivot.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let v = p.energy("theta", None, 360).unwrap();
    /// let kinds: Vec<&str> = v.extrema.iter().map(|e| e.kind.as_str()).collect();
    /// assert!(kinds.contains(&"minimum") && kinds.contains(&"maximum"));
    /// let min = v.extrema.iter().find(|e| e.kind == "minimum").unwrap();
    /// assert!((min.value - std::f64::consts::FRAC_PI_4).abs() < 1e-6); // tan θ = 2P/W = 1
    /// ```
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`] for a name that is not a coordinate, an empty range, 0 steps or
    /// a load without potential energy; the errors of [`Problem::solve`].
    pub fn energy(
        &self,
        name: &str,
        range: Option<(f64, f64)>,
        steps: usize,
    ) -> Result<energy::EnergyCurve, Error> {
        energy::energy(&self.model, &self.parameter_values()?, name, range, steps)
    }

    /// The modes of vibration about the equilibrium (solved first): natural frequencies,
    /// damping ratios, mode shapes, and M, C, K.
    ///
    /// ```
    /// let text = std::fs::read_to_string("problems/cart_pendulum_dynamics.json").unwrap();
    /// let p = virtwork::Problem::from_json(&text).unwrap();
    /// let modes = p.modes().unwrap();
    /// assert_eq!(modes.modes.len(), 2);
    /// assert!(modes.stable && modes.modes[0].omega < modes.modes[1].omega);
    /// ```
    ///
    /// # Errors
    /// The statics solve's errors; an unknown load magnitude; a block that can rotate with a
    /// mass and no `inertia`; a mass matrix that is not positive definite.
    pub fn modes(&self) -> Result<dynamics::modes::Modes, Error> {
        dynamics::modes::modes(&self.model, &self.parameter_values()?)
    }

    /// The steady-state response to the loads that depend on t, over their frequency
    /// parameter `param` from `from` to `to` in `steps` steps: each coordinate's amplitude
    /// and phase, from (K − Ω² M + iΩ C) X̂ = F̂ at the equilibrium.
    ///
    /// # Errors
    /// As [`Problem::modes`]; an unknown parameter, a bad range, no load that depends on t,
    /// an undamped resonance exactly on a step.
    pub fn forced_response(
        &self,
        param: &str,
        from: f64,
        to: f64,
        steps: usize,
    ) -> Result<dynamics::forced::Response, Error> {
        dynamics::forced::response(
            &self.model,
            &self.parameter_values()?,
            (param, from, to),
            steps,
        )
    }

    /// Integrates the equations of motion from the file's coordinates (`value`, else `guess`)
    /// and velocities (`velocity`) at `settings.time` to `to`, a row every `dt` (default: 200
    /// rows), with relative tolerance `tolerance` (1e-8 is a good default).
    ///
    /// # Errors
    /// As [`Problem::modes`] for the set-up; a bad `to` or `dt`; a state where the mechanism
    /// does not assemble; the integrator's failure or the time limit.
    pub fn simulate(
        &self,
        to: f64,
        dt: Option<f64>,
        tolerance: f64,
    ) -> Result<dynamics::simulate::Simulation, Error> {
        dynamics::simulate::simulate(&self.model, &self.parameter_values()?, to, dt, tolerance)
    }

    /// The equations of motion at the coordinates `q`, their rates `qdot` and the time `t`
    /// (every coordinate, in file order).
    ///
    /// # Errors
    /// As [`Problem::modes`] for the set-up; a state where the mechanism does not assemble.
    pub fn equations_of_motion(
        &self,
        q: &[f64],
        qdot: &[f64],
        t: f64,
    ) -> Result<dynamics::EquationsOfMotion, Error> {
        dynamics::equations_of_motion(&self.model, &self.parameter_values()?, (q, qdot, t))
    }

    /// Solves at explicit parameter values (in file order).
    ///
    /// # Errors
    /// As [`Problem::solve`].
    pub fn solve_at(&self, params: &[f64]) -> Result<Solution, Error> {
        if params.len() != self.model.params.len() || params.iter().any(|v| !v.is_finite()) {
            return Err(Error::new(
                ErrorKind::Invalid,
                "parameters",
                format!(
                    "expected {} finite parameter values",
                    self.model.params.len()
                ),
            ));
        }
        solve::solve(&self.model, params)
    }
}

fn parse_file(text: &str) -> Result<ProblemFile, Error> {
    // a file that reads is read once, without tracking the path: serde refuses a key given
    // twice in a struct or a tagged element, and the maps are read by `json::unique_keys`;
    // only one that fails is walked for a repeated key (serde_json would keep the last one
    // without a word, and the walk says where), then read again with the path kept
    let mut fast = serde_json::Deserializer::from_str(text);
    if let Ok(file) = <ProblemFile as serde::Deserialize>::deserialize(&mut fast) {
        if fast.end().is_ok() {
            return Ok(file);
        }
    }
    if let Some(path) = json::duplicate_key(text) {
        let key = path.rsplit(['.', ']']).next().unwrap_or(&path).to_string();
        return Err(Error::new(
            ErrorKind::Format,
            path.as_str(),
            format!("\"{key}\" is given twice in the same object"),
        )
        .hint("keep one of them: JSON parsers would silently use the last"));
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let file: ProblemFile = match serde_path_to_error::deserialize(&mut de) {
        Ok(f) => f,
        Err(e) => {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let at = format!("line {}, column {}", inner.line(), inner.column());
            return Err(match inner.classify() {
                serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
                    let msg = strip_position(&inner.to_string());
                    let hint = if msg.contains("number out of range") {
                        "numbers must be finite and within the range of f64 (about 1.8e308)"
                    } else {
                        "check for a missing comma, quote or bracket just before this place"
                    };
                    Error::new(ErrorKind::Json, at, format!("malformed JSON: {msg}")).hint(hint)
                }
                serde_json::error::Category::Io => {
                    Error::new(ErrorKind::Json, at, inner.to_string())
                }
                serde_json::error::Category::Data => {
                    let msg = strip_position(&inner.to_string());
                    // a field read from a buffer (before a tagged element's type, or a value of an
                    // untagged enum) is placed at the element or the value: find the field inside
                    let narrowed = if path == "." {
                        path.clone()
                    } else if let Some(field) = msg
                        .strip_prefix("duplicate field `")
                        .and_then(|m| m.strip_suffix('`'))
                    {
                        // serde's own check of a fixed set of fields: the key is in the message
                        format!("{path}.{field}")
                    } else {
                        json::narrow_path(text, &path, &msg)
                    };
                    let place = if path == "." {
                        at.clone()
                    } else if narrowed != path {
                        // serde's line and column are the end of the buffered element there
                        narrowed
                    } else {
                        format!("{path} ({at})")
                    };
                    let mut err = Error::new(ErrorKind::Format, place, msg.clone());
                    if msg.contains("untagged enum Parameter") {
                        err = err.hint("a parameter is a number, an expression string such as \"2*l\", or an object such as {\"value\": 1, \"range\": [0.5, 2]}");
                    } else if msg.contains("did not match any variant") {
                        err = err.hint("a value is a number or an expression string such as \"l/2\" or \"30 deg\"; a point is \"body.point\" or [x, y]");
                    }
                    if msg == format!("missing field `{}`", tagged::TAG) {
                        err = err.hint("every body, joint, load and coordinate says its kind in \"type\", e.g. \"type\": \"bar\"; `virtwork schema` prints the kinds and their fields");
                    } else if msg.contains("missing field") {
                        err = err.hint("a problem file has at least \"bodies\" and \"coordinates\"; `virtwork schema` prints every field");
                    }
                    if msg.contains("unknown field")
                        || msg.contains("unknown variant")
                        || msg.contains(tagged::AN_ELEMENT)
                    {
                        err = err.hint("`virtwork schema` prints every field the format has");
                    }
                    err
                }
            });
        }
    };
    // trailing characters are reported by serde_json through end()
    de.end().map_err(|e| {
        Error::new(
            ErrorKind::Json,
            format!("line {}, column {}", e.line(), e.column()),
            format!("malformed JSON: {}", strip_position(&e.to_string())),
        )
    })?;
    Ok(file)
}

/// serde_json appends " at line L column C"; we report the place separately.
fn strip_position(s: &str) -> String {
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s.to_string(),
    }
}
