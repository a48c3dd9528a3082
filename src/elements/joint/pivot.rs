//! A pivot: a body point pinned to a fixed ground point (a revolute joint to ground, a hinge,
//! a fixed pin support). Locks x and y; its reaction is a force.

use super::{Points, Component, Hinge, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
use crate::elements::Action;
use crate::error::Error;
use crate::format;
use crate::ids::PointId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};

/// A pivot: `point` (on a body) held at the ground point `at`.
#[derive(Debug, Clone)]
pub(crate) struct Pivot {
    point: PointId,
    at: PointId,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Pivot>> {
    let format::Joint::Pivot { name, point, at } = j else {
        return None;
    };
    let p = r.body_point(point, format_args!("{path}.point"));
    let at = r.ground_point(at, &format!("{path}.at"));
    Some((name.clone(), p.map(|point| Pivot { point, at })))
}

impl JointDefKind for Pivot {
    type Num = Pivot;
    const KIND: &'static str = "pivot";

    fn instantiate(&self, _v: &Values, _path: &str, _name: &str) -> Result<Pivot, Error> {
        Ok(self.clone())
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.point]
    }

    fn hinge(&self) -> Option<Hinge> {
        Some(Hinge::Ground(self.point))
    }
}

impl JointKind for Pivot {
    fn sketch(&self, g: &Layout, p: &[f64], _view: &Extent) -> Vec<Mark> {
        vec![Mark::Support(g.pos(self.at, p))]
    }

    fn rows(&self, _g: &Layout) -> Vec<(Row, Component)> {
        let (a, b) = (self.point, self.at);
        vec![
            (Row::Axis { a, b, axis: 0 }, Component::X),
            (Row::Axis { a, b, axis: 1 }, Component::Y),
        ]
    }

    fn place(&self, s: &mut Placement) -> bool {
        let Some(b) = s.unplaced(self.point) else {
            return false;
        };
        let at = s.pos(self.at);
        s.put(b, s.angle(b), self.point, at);
        true
    }

    fn unit_reactions(&self, _g: &Layout, _p: &[f64]) -> UnitReactions {
        smallvec::smallvec![
            (Component::X, smallvec::smallvec![Action::Force(self.point, [1.0, 0.0])]),
            (Component::Y, smallvec::smallvec![Action::Force(self.point, [0.0, 1.0])]),
        ]
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        _g: &Layout,
        _p: &[f64],
    ) -> ReactionParts {
        ReactionParts::force(value, self.point, None)
    }
}
