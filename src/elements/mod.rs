//! The elements a mechanism is made of: one file per joint kind ([`joint`]) and per load kind
//! ([`load`]). Each owns everything about its kind: how it is resolved from the file, its
//! numbers at one parameter instance, and its physics. The stages below them (kinematics,
//! virtual work, Newton–Euler, the report) ask the elements; none of them matches on a kind.

pub(crate) mod joint;
pub(crate) mod load;
pub(crate) mod row;
pub(crate) mod sketch;

use crate::ids::{BodyId, PointId};

/// What one load (or one part of it), or one unit reaction, applies: at most two actions in
/// every kind there is, kept inline (a list on the heap for each would be an allocation per
/// load per evaluation).
pub(crate) type Actions<S = f64> = smallvec::SmallVec<[Action<S>; 2]>;

/// What a load, or a unit reaction, applies to the bodies: a force at a point, or a couple.
/// Generic over the scalar, so that the derivatives of what loads apply are exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Action<S = f64> {
    /// A force [Fx, Fy] at a point (nothing when the point is a ground point).
    Force(PointId, [S; 2]),
    /// A couple (counter-clockwise positive) on a body.
    Couple(BodyId, S),
}
