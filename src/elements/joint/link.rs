//! A link: a rigid massless rod of fixed length between two points (a two-force member, a
//! truss member, a cable held taut). Locks the distance; its reaction is the axial force,
//! tension positive.

use super::{opposite, Component, JointDefKind, JointKind, Placement, ReactionParts};
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
use crate::elements::Action;
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::{sub, Layout};
use crate::resolve::{Resolver, Values};

/// A link, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    a: PointId,
    b: PointId,
    length: Expr,
}

/// A link's numbers.
#[derive(Debug, Clone)]
pub(crate) struct LinkNum {
    a: PointId,
    b: PointId,
    length: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Link>> {
    let format::Joint::Link {
        name,
        points,
        length,
    } = j
    else {
        return None;
    };
    let a = r.point_ref(&points[0], &format!("{path}.points[0]"));
    let b = r.point_ref(&points[1], &format!("{path}.points[1]"));
    let length = r.expr(length, &format!("{path}.length"));
    let def = match (a, b) {
        (Some(a), Some(b)) if r.point_def(a).body.is_none() && r.point_def(b).body.is_none() => {
            r.err(
                ErrorKind::Invalid,
                &format!("{path}.points"),
                "a link between two ground points constrains nothing",
            );
            None
        }
        (Some(a), Some(b)) if a == b || (r.point_def(a).body.is_some() && r.point_def(a).body == r.point_def(b).body && r.point_def(a).at == r.point_def(b).at) => {
            r.err(
                ErrorKind::Invalid,
                &format!("{path}.points"),
                "a link joins a point to itself: a member needs two different points",
            );
            None
        }
        (Some(a), Some(b)) => Some(Link { a, b, length }),
        _ => None,
    };
    Some((name.clone(), def))
}

impl JointDefKind for Link {
    type Num = LinkNum;
    const KIND: &'static str = "link";

    fn instantiate(&self, v: &Values, path: &str, name: &str) -> Result<LinkNum, Error> {
        Ok(LinkNum {
            a: self.a,
            b: self.b,
            length: v.length(
                &self.length,
                &format!("{path}.length"),
                &format!("link \"{name}\""),
            )?,
        })
    }

    fn points(&self) -> Vec<PointId> {
        vec![self.a, self.b]
    }
}

impl LinkNum {
    /// The unit vector from a to b and the distance (at least the smallest positive number).
    fn axis(&self, g: &Layout, p: &[f64]) -> ([f64; 2], f64) {
        let d = sub(g.pos(self.b, p), g.pos(self.a, p));
        let len = d[0].hypot(d[1]).max(f64::MIN_POSITIVE);
        ([d[0] / len, d[1] / len], len)
    }
}

impl JointKind for LinkNum {
    fn sketch(&self, g: &Layout, p: &[f64], _view: &Extent) -> Vec<Mark> {
        let mut out = vec![Mark::Link(g.pos(self.a, p), g.pos(self.b, p))];
        for pt in [self.a, self.b] {
            let at = g.pos(pt, p);
            out.push(if g.body_of(pt).is_none() {
                Mark::Support(at)
            } else {
                Mark::Pin(at)
            });
        }
        out
    }

    fn rows(&self, _g: &Layout) -> Vec<(Row, Component)> {
        vec![(
            Row::Distance {
                a: self.a,
                b: self.b,
                len: self.length,
            },
            Component::Axial,
        )]
    }

    fn place(&self, _s: &mut Placement) -> bool {
        false // a link leaves its far body free to swing: position analysis closes it
    }

    fn unit_reactions(&self, g: &Layout, p: &[f64]) -> Vec<(Component, Vec<Action>)> {
        let (e, _) = self.axis(g, p);
        vec![(Component::Axial, opposite(self.a, self.b, e))]
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        g: &Layout,
        p: &[f64],
    ) -> ReactionParts {
        let t = value(Component::Axial).unwrap_or(0.0);
        let (e, _) = self.axis(g, p);
        // on the first point's body; when that is ground, on the second's (opposite sign)
        let (sign, site, other) = if g.body_of(self.a).is_some() {
            (
                1.0,
                self.a,
                Some(self.b).filter(|b| g.body_of(*b).is_some()),
            )
        } else {
            (-1.0, self.b, None)
        };
        ReactionParts {
            fx: sign * t * e[0],
            fy: sign * t * e[1],
            moment: None,
            normal: None,
            axial: Some(t),
            site,
            other,
        }
    }

    fn released(&self, _c: Component, mu: f64, _g: &Layout, _p: &[f64]) -> f64 {
        -mu // the row measures stretch: its multiplier pushes, tension pulls
    }

    fn length_scale(&self) -> f64 {
        self.length
    }
}
