//! A pin: two bodies' points pinned together (a revolute joint, a hinge between members).
//! Locks the relative x and y; its reaction is the force on the first body (the second gets
//! the opposite).

use super::{Points, opposite, Component, Hinge, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
use crate::error::{Error, ErrorKind};
use crate::format;
use crate::ids::PointId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};

/// A pin between body points `a` and `b`.
#[derive(Debug, Clone)]
pub(crate) struct Pin {
    a: PointId,
    b: PointId,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Pin>> {
    let format::Joint::Pin { name, points } = j else {
        return None;
    };
    let a = r.body_point(&points[0], format_args!("{path}.points[0]"));
    let b = r.body_point(&points[1], format_args!("{path}.points[1]"));
    let def = match (a, b) {
        (Some(a), Some(b)) if r.point_def(a).body == r.point_def(b).body => {
            r.err(
                ErrorKind::Invalid,
                format_args!("{path}.points"),
                "a pin must join two different bodies",
            );
            None
        }
        (Some(a), Some(b)) => Some(Pin { a, b }),
        _ => None,
    };
    Some((name.clone(), def))
}

impl JointDefKind for Pin {
    type Num = Pin;
    const KIND: &'static str = "pin";

    fn instantiate(&self, _v: &Values, _path: &str, _name: &str) -> Result<Pin, Error> {
        Ok(self.clone())
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.a, self.b]
    }

    fn hinge(&self) -> Option<Hinge> {
        Some(Hinge::Bodies(self.a, self.b))
    }
}

impl JointKind for Pin {
    fn sketch(&self, g: &Layout, p: &[f64], _view: &Extent) -> Vec<Mark> {
        let grounded = [self.a, self.b].into_iter().any(|pt| g.body_of(pt).is_none());
        let at = g.pos(self.a, p);
        vec![if grounded { Mark::Support(at) } else { Mark::Pin(at) }]
    }

    fn rows(&self, _g: &Layout) -> Vec<(Row, Component)> {
        let (a, b) = (self.a, self.b);
        vec![
            (Row::Axis { a, b, axis: 0 }, Component::X),
            (Row::Axis { a, b, axis: 1 }, Component::Y),
        ]
    }

    fn place(&self, s: &mut Placement) -> bool {
        let (from, to) = match (s.is_placed(self.a), s.is_placed(self.b)) {
            (true, false) => (self.a, self.b),
            (false, true) => (self.b, self.a),
            _ => return false,
        };
        let Some(body) = s.unplaced(to) else {
            return false;
        };
        let at = s.pos(from);
        s.put(body, s.angle(body), to, at);
        true
    }

    fn unit_reactions(&self, _g: &Layout, _p: &[f64]) -> UnitReactions {
        smallvec::smallvec![
            (Component::X, opposite(self.a, self.b, [1.0, 0.0])),
            (Component::Y, opposite(self.a, self.b, [0.0, 1.0])),
        ]
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        _g: &Layout,
        _p: &[f64],
    ) -> ReactionParts {
        ReactionParts::force(value, self.a, Some(self.b))
    }
}
