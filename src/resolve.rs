//! Resolving a problem file: names to handles, expressions to trees, every trouble recorded
//! with its JSON path (the model's constructor reports them all at once); and the evaluation of
//! the resolved expressions at one set of parameter values.

use crate::body::{BodyDef, BodyKind, PointDef};
use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::Expr;
use crate::format::{self, PointRef, ProblemFile, Value};
use crate::ids::{BodyId, PointId};
use std::fmt;

pub(crate) struct Resolver<'a> {
    pub(crate) errors: Vec<Error>,
    pub(crate) param_names: Vec<String>,
    pub(crate) file: &'a ProblemFile,
    pub(crate) points: Vec<PointDef>,
    pub(crate) bodies: Vec<BodyDef>,
    /// per body: named local points
    pub(crate) body_points: Vec<Vec<(String, PointId)>>,
    /// body name → index (the first body of that name), so that lookups stay O(1) in large
    /// mechanisms
    pub(crate) body_lookup: std::collections::HashMap<String, usize>,
    /// Whether an expression has used the time `t`.
    pub(crate) uses_time: std::cell::Cell<bool>,
    /// Whether the expressions being resolved may use `t` (the loads'; geometry may not).
    pub(crate) time_allowed: bool,
}

/// Whether `word` occurs in `text` as a whole identifier.
fn has_word(text: &str, word: &str) -> bool {
    text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .any(|w| w == word)
}

pub(crate) fn item_name(name: &Option<String>, kind: &str, i: usize) -> String {
    name.clone().unwrap_or_else(|| format!("{kind}{}", i + 1))
}

impl Resolver<'_> {
    pub(crate) fn err(
        &mut self,
        kind: ErrorKind,
        path: impl fmt::Display,
        msg: impl Into<String>,
    ) -> &mut Error {
        self.errors.push(Error::new(kind, path.to_string(), msg));
        let n = self.errors.len() - 1;
        &mut self.errors[n]
    }

    /// Parses an expression over the parameters.
    /// `path` (where it is written) is formatted only for an error message.
    pub(crate) fn expr(&mut self, v: &Value, path: impl fmt::Display) -> Expr {
        self.expr_with(v, path, self.param_names.len(), None)
    }

    /// Parses an expression over the first `visible` parameters (and `x` in slot `x_slot`).
    pub(crate) fn expr_with(
        &mut self,
        v: &Value,
        path: impl fmt::Display,
        visible: usize,
        x_slot: Option<usize>,
    ) -> Expr {
        let path = &path;
        match v {
            Value::Number(n) => {
                if !n.is_finite() {
                    self.err(ErrorKind::Invalid, path, "the value is not a finite number");
                }
                Expr::Num(*n)
            }
            Value::Expr(s) => {
                let time_here = self.param_names.len() > self.file.parameters.len()
                    && visible == self.param_names.len();
                if time_here && !self.time_allowed && has_word(s, "t") {
                    self.err(
                        ErrorKind::Invalid,
                        path,
                        format!(
                            "expression \"{}\" uses t, the time, which only a load may use: lengths, points, joints and coordinates do not change in time",
                            crate::fmt::excerpt(s, 0)
                        ),
                    );
                    return Expr::Num(f64::NAN);
                }
                let names = &self.param_names[..visible];
                let time_slot = (self.param_names.len() > self.file.parameters.len())
                    .then_some(self.file.parameters.len());
                let uses_time = &self.uses_time;
                let resolve = |n: &str| {
                    if x_slot.is_some() && n == "x" {
                        return x_slot;
                    }
                    let slot = names.iter().position(|m| m == n);
                    if slot.is_some() && slot == time_slot {
                        uses_time.set(true);
                    }
                    slot
                };
                match Expr::parse(s, &resolve) {
                    Ok(e) => e,
                    Err(e) => {
                        let msg =
                            format!("expression \"{}\" {e}", crate::fmt::excerpt(s, e.position));
                        let hint = if e.unknown_name.is_some() {
                            let time = self.file.parameters.len() < self.param_names.len();
                            let params =
                                &self.param_names[..visible.min(self.file.parameters.len())];
                            Some(if visible < self.param_names.len() {
                                format!(
                                    "a parameter may use only the parameters before it: {}",
                                    quoted_list(params.iter().map(String::as_str))
                                )
                            } else {
                                format!(
                                    "the parameters are {}{}",
                                    quoted_list(params.iter().map(String::as_str)),
                                    if time { "; t is the time" } else { "" }
                                )
                            })
                        } else {
                            None
                        };
                        let er = self.err(ErrorKind::Expression, path, msg);
                        if let Some(h) = hint {
                            er.hints.push(h);
                        }
                        Expr::Num(f64::NAN)
                    }
                }
            }
        }
    }

    pub(crate) fn vec2(&mut self, v: &format::Vec2, path: impl fmt::Display) -> [Expr; 2] {
        [
            self.expr(&v[0], format_args!("{path}[0]")),
            self.expr(&v[1], format_args!("{path}[1]")),
        ]
    }

    /// A point resolved so far.
    pub(crate) fn point_def(&self, pt: PointId) -> &PointDef {
        &self.points[pt.index()]
    }

    /// A body resolved so far.
    pub(crate) fn body_def(&self, b: BodyId) -> &BodyDef {
        &self.bodies[b.index()]
    }

    pub(crate) fn body_index(&self, name: &str) -> Option<usize> {
        self.body_lookup.get(name).copied()
    }

    pub(crate) fn body_names_hint(&self) -> String {
        format!(
            "bodies are {}",
            quoted_list(self.bodies.iter().map(|b| b.name.as_str()))
        )
    }

    /// Resolves a body by name.
    pub(crate) fn body(&mut self, name: &str, path: impl fmt::Display) -> Option<BodyId> {
        match self.body_index(name) {
            Some(i) => Some(BodyId::new(i)),
            None => {
                let hint = self.body_names_hint();
                let e = self.err(ErrorKind::Invalid, path, format!("unknown body \"{name}\""));
                e.hints.push(hint);
                None
            }
        }
    }

    /// Resolves `"body.point"` or `"body"`.
    pub(crate) fn body_point(&mut self, s: &str, path: impl fmt::Display) -> Option<PointId> {
        let path = &path;
        let (bname, pname) = match s.split_once('.') {
            Some((b, p)) => (b, Some(p)),
            None => (s, None),
        };
        if bname == "ground" {
            self.err(
                ErrorKind::Invalid,
                path,
                "a ground point is written as coordinates [x, y], not by name",
            );
            return None;
        }
        let b = self.body(bname, path)?;
        let list = &self.body_points[b.index()];
        let pname = pname.unwrap_or(if self.bodies[b.index()].kind == BodyKind::Bar {
            "start"
        } else {
            "origin"
        });
        if let Some((_, id)) = list.iter().find(|(n, _)| n == pname) {
            return Some(*id);
        }
        let names: Vec<&str> = list.iter().map(|(n, _)| n.as_str()).collect();
        let hint = format!("the points of \"{bname}\" are {}", quoted_list(names));
        let e = self.err(
            ErrorKind::Invalid,
            path,
            format!("body \"{bname}\" has no point \"{pname}\""),
        );
        e.hints.push(hint);
        None
    }

    pub(crate) fn ground_point(&mut self, v: &format::Vec2, path: &str) -> PointId {
        let at = self.vec2(v, path);
        let label = format!("({}, {})", show_value(&v[0]), show_value(&v[1]));
        self.points.push(PointDef {
            body: None,
            at,
            label,
            path: path.to_string(),
        });
        PointId::new(self.points.len() - 1)
    }

    pub(crate) fn point_ref(&mut self, r: &PointRef, path: &str) -> Option<PointId> {
        match r {
            PointRef::Named(s) => self.body_point(s, path),
            PointRef::Ground(v) => Some(self.ground_point(v, path)),
        }
    }

    /// Adds a named point to a body; `path` is where its coordinates are written.
    pub(crate) fn add_local(
        &mut self,
        body: usize,
        name: &str,
        at: [Expr; 2],
        path: String,
    ) -> PointId {
        let label = crate::fmt::joined(&self.bodies[body].name, '.', name);
        self.points.push(PointDef {
            body: Some(BodyId::new(body)),
            at,
            label,
            path,
        });
        let id = PointId::new(self.points.len() - 1);
        self.body_points[body].push((name.to_string(), id));
        id
    }
}

fn show_value(v: &Value) -> String {
    match v {
        Value::Number(n) => format!("{n}"),
        Value::Expr(s) => s.clone(),
    }
}

pub(crate) fn check_name(b: &mut Resolver, name: &str, path: impl fmt::Display, what: &str) {
    let ok = !name.is_empty()
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.starts_with(|c: char| c.is_ascii_digit());
    if !ok {
        b.err(
            ErrorKind::Invalid,
            path,
            format!(
                "{what} name \"{name}\" must be letters, digits and '_', not starting with a digit"
            ),
        );
    }
}

pub(crate) fn unit(v: [f64; 2], path: impl fmt::Display) -> Result<[f64; 2], Error> {
    let n = v[0].hypot(v[1]);
    if n == 0.0 || !n.is_finite() {
        return Err(Error::new(
            ErrorKind::Invalid,
            path.to_string(),
            "the direction is the zero vector; give a nonzero [x, y]",
        ));
    }
    Ok([v[0] / n, v[1] / n])
}

/// The resolved expressions evaluated at one set of parameter values, with errors that name
/// the place in the file.
pub(crate) struct Values<'a> {
    pub(crate) params: &'a [f64],
    /// Each body's mass and the point where it sits.
    pub(crate) masses: &'a [Option<(f64, PointId)>],
}

impl Values<'_> {
    /// The value of `e`; `path` names the field in messages (written out only for one).
    pub(crate) fn num(&self, e: &Expr, path: impl fmt::Display) -> Result<f64, Error> {
        e.eval(self.params).map_err(|err| {
            Error::new(
                ErrorKind::Expression,
                path.to_string(),
                format!("the expression is undefined here: {err}"),
            )
        })
    }

    /// The value of a pair `[x, y]`.
    pub(crate) fn vec2(&self, e: &[Expr; 2], path: impl fmt::Display) -> Result<[f64; 2], Error> {
        Ok([
            self.num(&e[0], format_args!("{path}[0]"))?,
            self.num(&e[1], format_args!("{path}[1]"))?,
        ])
    }

    /// A direction, normalized; the zero vector is an error.
    pub(crate) fn direction(
        &self,
        e: &[Expr; 2],
        path: impl fmt::Display,
    ) -> Result<[f64; 2], Error> {
        unit(self.vec2(e, &path)?, path)
    }

    /// A length that must be positive; `what` names it (`link "AB"`).
    pub(crate) fn length(
        &self,
        e: &Expr,
        path: impl fmt::Display,
        what: impl fmt::Display,
    ) -> Result<f64, Error> {
        let v = self.num(e, &path)?;
        if v <= 0.0 {
            return Err(Error::new(
                ErrorKind::Invalid,
                path.to_string(),
                format!("the length of {what} is {v}; it must be positive"),
            ));
        }
        Ok(v)
    }
}
