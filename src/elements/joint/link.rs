//! A link: a rigid massless rod of fixed length between two points (a two-force member, a
//! truss member, a cable held taut). Locks the distance; its reaction is the axial force,
//! tension positive.

use super::{Points, opposite, Component, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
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
    // an elastic link is a load (crate::elements::load), resolved with the loads
    let format::Joint::Link {
        name,
        points,
        length,
        stiffness: None,
    } = j
    else {
        return None;
    };
    let ends = member_ends(r, points, path);
    let length = r.expr(length, format_args!("{path}.length"));
    Some((name.clone(), ends.map(|(a, b)| Link { a, b, length })))
}

/// A member's two end points (`path.points`), or `None` with the error recorded: two ground
/// points, or a point joined to itself.
pub(crate) fn member_ends(
    r: &mut Resolver,
    points: &[format::PointRef; 2],
    path: &str,
) -> Option<(PointId, PointId)> {
    let a = r.point_ref(&points[0], &format!("{path}.points[0]"));
    let b = r.point_ref(&points[1], &format!("{path}.points[1]"));
    let (a, b) = a.zip(b)?;
    let (da, db) = (r.point_def(a), r.point_def(b));
    if da.body.is_none() && db.body.is_none() {
        r.err(
            ErrorKind::Invalid,
            format_args!("{path}.points"),
            "a link between two ground points constrains nothing",
        );
        return None;
    }
    if a == b || (da.body.is_some() && da.body == db.body && da.at == db.at) {
        r.err(
            ErrorKind::Invalid,
            format_args!("{path}.points"),
            "a link joins a point to itself: a member needs two different points",
        );
        return None;
    }
    Some((a, b))
}

/// A rigid link of the given length between `a` and `b`.
pub(crate) fn rigid_link(a: PointId, b: PointId, length: Expr) -> super::Kind {
    super::Kind::Link(Link { a, b, length })
}

/// A member between `a` and `b` as drawn: a bar, a pin at a body's end, a support at ground.
pub(crate) fn member_marks(g: &Layout, p: &[f64], a: PointId, b: PointId) -> Vec<Mark> {
    let mut out = vec![Mark::Link(g.pos(a, p), g.pos(b, p))];
    for pt in [a, b] {
        let at = g.pos(pt, p);
        out.push(if g.body_of(pt).is_none() {
            Mark::Support(at)
        } else {
            Mark::Pin(at)
        });
    }
    out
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
                format_args!("{path}.length"),
                format_args!("link \"{name}\""),
            )?,
        })
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.a, self.b]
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
        member_marks(g, p, self.a, self.b)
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

    fn unit_reactions(&self, g: &Layout, p: &[f64]) -> UnitReactions {
        let (e, _) = self.axis(g, p);
        smallvec::smallvec![(Component::Axial, opposite(self.a, self.b, e))]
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
