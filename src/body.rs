//! Bodies and points as the model holds them: names resolved, expressions parsed.

use crate::expr::Expr;
use crate::ids::{BodyId, PointId};

/// What sort of body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BodyKind {
    /// A straight bar from `start` to `end` along its local x axis.
    Bar,
    /// A rigid body given by its points.
    Block,
    /// A point mass: position only, no rotation.
    Particle,
}

/// A body of the model.
#[derive(Debug, Clone)]
pub(crate) struct BodyDef {
    pub(crate) name: String,
    pub(crate) kind: BodyKind,
    /// Where its pose (x, y[, φ]) starts in the maximal coordinates p.
    pub(crate) offset: usize,
    /// A bar's length.
    pub(crate) length: Option<Expr>,
    /// The mass and the point where it sits.
    pub(crate) mass: Option<(Expr, PointId)>,
    /// The moment of inertia about the mass centre, when given.
    pub(crate) inertia: Option<Expr>,
    /// Starting guesses for x, y and the angle.
    pub(crate) guess: [Option<Expr>; 3],
    /// JSON path of the body in the file.
    pub(crate) path: String,
}

impl BodyDef {
    /// The size of its pose: 2 for a particle, 3 for a body that rotates.
    pub(crate) fn dim(&self) -> usize {
        if self.kind == BodyKind::Particle {
            2
        } else {
            3
        }
    }
}

/// A point fixed in a body (local coordinates) or in ground (global coordinates).
#[derive(Debug, Clone)]
pub(crate) struct PointDef {
    /// The body, or `None` for a ground point.
    pub(crate) body: Option<BodyId>,
    pub(crate) at: [Expr; 2],
    /// How messages and the report name it: `OB.end`, `(0, 0)`.
    pub(crate) label: String,
    /// Where its coordinates are written in the file (`loads[1].anchor`, `bodies[0].points.A`).
    pub(crate) path: String,
}
