//! A weld: two bodies' points held together at a fixed relative angle (a rigid connection, a
//! fixed or moment connection, a bracket's corner; a "fixed joint" in rapier, a "weld joint"
//! in Box2D). Locks the relative x, y and rotation; its reaction is a force and a moment on the
//! first body (the second gets the opposite).
//!
//! `{ "type": "weld", "points": ["A.end", "B.start"], "angle": "-90 deg" }`: the angle is the
//! second body's angle minus the first's (default 0).

use super::{Points, opposite, Component, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::body::BodyKind;
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
use crate::elements::Action;
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::{BodyId, PointId};
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};

/// A weld, resolved: the two points, their bodies, and the relative angle φ_b − φ_a.
#[derive(Debug, Clone)]
pub(crate) struct Weld {
    a: PointId,
    b: PointId,
    bodies: [BodyId; 2],
    angle: Expr,
}

/// A weld's numbers.
#[derive(Debug, Clone)]
pub(crate) struct WeldNum {
    a: PointId,
    b: PointId,
    bodies: [BodyId; 2],
    angle: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Weld>> {
    let format::Joint::Weld {
        name,
        points,
        angle,
    } = j
    else {
        return None;
    };
    let a = r.body_point(&points[0], format_args!("{path}.points[0]"));
    let b = r.body_point(&points[1], format_args!("{path}.points[1]"));
    let angle = match angle {
        Some(v) => r.expr(v, format_args!("{path}.angle")),
        None => Expr::Num(0.0),
    };
    let (Some(a), Some(b)) = (a, b) else {
        return Some((name.clone(), None));
    };
    let (Some(ba), Some(bb)) = (r.point_def(a).body, r.point_def(b).body) else {
        return Some((name.clone(), None));
    };
    if ba == bb {
        r.err(
            ErrorKind::Invalid,
            format_args!("{path}.points"),
            "a weld must join two different bodies",
        );
        return Some((name.clone(), None));
    }
    for (i, body) in [ba, bb].into_iter().enumerate() {
        if r.body_def(body).kind == BodyKind::Particle {
            r.err(
                ErrorKind::Invalid,
                format_args!("{path}.points[{i}]"),
                "a particle has no angle to weld; pin it instead",
            );
            return Some((name.clone(), None));
        }
    }
    let def = Weld {
        a,
        b,
        bodies: [ba, bb],
        angle,
    };
    Some((name.clone(), Some(def)))
}

impl JointDefKind for Weld {
    type Num = WeldNum;
    const KIND: &'static str = "weld";

    fn instantiate(&self, v: &Values, path: &str, _name: &str) -> Result<WeldNum, Error> {
        Ok(WeldNum {
            a: self.a,
            b: self.b,
            bodies: self.bodies,
            angle: v.num(&self.angle, format_args!("{path}.angle"))?,
        })
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.a, self.b]
    }
}

impl JointKind for WeldNum {
    fn sketch(&self, g: &Layout, p: &[f64], _view: &Extent) -> Vec<Mark> {
        let at = g.pos(self.a, p);
        if g.body_of(self.b).is_none() || g.body_of(self.a).is_none() {
            vec![Mark::Support(at), Mark::Weld(at)]
        } else {
            vec![Mark::Weld(at)]
        }
    }

    fn rows(&self, _g: &Layout) -> Vec<(Row, Component)> {
        let (a, b) = (self.a, self.b);
        let [ba, bb] = self.bodies;
        vec![
            (Row::Axis { a, b, axis: 0 }, Component::X),
            (Row::Axis { a, b, axis: 1 }, Component::Y),
            // φ_a − φ_b + angle: its multiplier is the moment on the first body, as the force
            // components are the force on it
            (
                Row::Angle {
                    a: Some(bb),
                    b: ba,
                    offset: -self.angle,
                },
                Component::Moment,
            ),
        ]
    }

    fn place(&self, s: &mut Placement) -> bool {
        let [ba, bb] = self.bodies;
        let (from, to, body, angle) = match (s.placed[ba.index()], s.placed[bb.index()]) {
            (true, false) => (self.a, self.b, bb, s.layout.angle(ba, s.p) + self.angle),
            (false, true) => (self.b, self.a, ba, s.layout.angle(bb, s.p) - self.angle),
            _ => return false,
        };
        let at = s.pos(from);
        s.put(body, angle, to, at);
        true
    }

    fn unit_reactions(&self, _g: &Layout, _p: &[f64]) -> UnitReactions {
        let [ba, bb] = self.bodies;
        smallvec::smallvec![
            (Component::X, opposite(self.a, self.b, [1.0, 0.0])),
            (Component::Y, opposite(self.a, self.b, [0.0, 1.0])),
            (
                Component::Moment,
                smallvec::smallvec![Action::Couple(ba, 1.0), Action::Couple(bb, -1.0)],
            ),
        ]
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        _g: &Layout,
        _p: &[f64],
    ) -> ReactionParts {
        ReactionParts {
            moment: Some(value(Component::Moment).unwrap_or(0.0)),
            ..ReactionParts::force(value, self.a, Some(self.b))
        }
    }
}
