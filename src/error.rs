//! Errors: one type for every stage, each with where in the file the trouble is and what to do.

use std::fmt;

/// What kind of failure (the CLI chooses its exit code by it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// The text is not JSON (line and column given).
    Json,
    /// JSON, but not a problem file: a missing, unknown or mistyped field.
    Format,
    /// A name that is not defined, a duplicate, a value out of bounds (zero length, NaN…).
    Invalid,
    /// An expression that does not parse or is undefined at the parameters.
    Expression,
    /// The file exceeds a limit (size, bodies, joints).
    Limit,
    /// The counts do not fit: degrees of freedom, coordinates and unknowns.
    IllPosed,
    /// The mechanism cannot be assembled at the given coordinates.
    Assembly,
    /// The configuration is singular (toggle, dead centre) or the coordinates do not
    /// parametrize the mechanism here.
    Singular,
    /// Newton's method did not converge.
    NoConvergence,
    /// The equilibrium as posed does not exist (e.g. a tether would have to push).
    NoEquilibrium,
    /// The Newton–Euler cross-check disagrees with virtual work.
    CrossCheck,
}

/// An error with its place in the file (a JSON path such as `joints[2].points[1]`), a message,
/// and hints that say what to do. `more` holds further errors found in the same pass.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Error {
    /// What kind of failure.
    pub kind: ErrorKind,
    /// Where: a JSON path, or `line L, column C`; empty when the trouble is the whole problem.
    pub path: String,
    /// What is wrong, lowercase, no trailing period.
    pub message: String,
    /// What to do about it.
    pub hints: Vec<String>,
    /// Further errors found in the same pass.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub more: Vec<Error>,
}

impl Error {
    /// A new error.
    pub fn new(kind: ErrorKind, path: impl Into<String>, message: impl Into<String>) -> Self {
        Error {
            kind,
            path: path.into(),
            message: message.into(),
            hints: Vec::new(),
            more: Vec::new(),
        }
    }

    /// Adds a hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    /// Bundles several errors (the first leads). `None` when `errors` is empty.
    pub fn bundle(mut errors: Vec<Error>) -> Option<Error> {
        if errors.is_empty() {
            return None;
        }
        let mut first = errors.remove(0);
        first.more.extend(errors);
        Some(first)
    }

    fn write_one(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "error: {}", self.message)?;
        } else {
            write!(f, "error: {}: {}", self.path, self.message)?;
        }
        for h in &self.hints {
            write!(f, "\nhint: {h}")?;
        }
        Ok(())
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_one(f)?;
        for e in &self.more {
            writeln!(f)?;
            e.write_one(f)?;
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

/// Lists names for a hint: `"OB", "BC", "cart"`.
pub fn quoted_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    // a message about a large mechanism names a dozen, not ten thousand
    const SHOWN: usize = 12;
    let mut names = names.into_iter();
    let v: Vec<String> = names
        .by_ref()
        .take(SHOWN)
        .map(|n| format!("\"{n}\""))
        .collect();
    let rest = names.count();
    if v.is_empty() {
        "(none)".to_string()
    } else if rest > 0 {
        format!("{}, … and {rest} more", v.join(", "))
    } else {
        v.join(", ")
    }
}

/// `1 coordinate`, `2 coordinates`, `2 degrees of freedom`.
pub fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        return format!("{n} {what}");
    }
    match what.split_once(' ') {
        Some((head, tail)) => format!("{n} {head}s {tail}"),
        None => format!("{n} {what}s"),
    }
}
