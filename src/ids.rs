//! Handles: small `Copy` newtypes, so that an index into the bodies can never be taken for an
//! index into the points or the joints.

/// A body of the model (ground is not a body).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct BodyId(pub(crate) usize);

/// A point: fixed in a body, or a ground point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct PointId(pub(crate) usize);

/// A joint of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct JointId(pub(crate) usize);
