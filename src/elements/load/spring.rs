//! A linear spring between two points (body points or ground points): tension k·(length −
//! rest_length), pulling its ends together when stretched.

use super::{speed, LoadDefKind, LoadKind, Site};
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::{sub, unit_and_length, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;
use crate::tolerances::SPRING_SCALE_FLOOR;

/// A spring, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Spring {
    a: PointId,
    b: PointId,
    k: Expr,
    rest: Expr,
}

/// A spring's numbers.
#[derive(Debug, Clone)]
pub(crate) struct SpringNum {
    a: PointId,
    b: PointId,
    k: f64,
    rest: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Spring>> {
    let format::Load::Spring {
        name,
        points,
        stiffness,
        rest_length,
    } = l
    else {
        return None;
    };
    let a = r.point_ref(&points[0], &format!("{path}.points[0]"));
    let b = r.point_ref(&points[1], &format!("{path}.points[1]"));
    let k = r.expr(stiffness, format_args!("{path}.stiffness"));
    let rest = match rest_length {
        Some(v) => r.expr(v, format_args!("{path}.rest_length")),
        None => Expr::Num(0.0),
    };
    let def = a.zip(b).map(|(a, b)| Spring { a, b, k, rest });
    Some((name.clone(), def))
}

impl LoadDefKind for Spring {
    type Num = SpringNum;
    const KIND: &'static str = "spring";

    fn instantiate(&self, v: &Values, path: &str, _unknown: bool) -> Result<SpringNum, Error> {
        let k = v.num(&self.k, format_args!("{path}.stiffness"))?;
        let rest = v.num(&self.rest, format_args!("{path}.rest_length"))?;
        if rest < 0.0 {
            return Err(Error::new(
                ErrorKind::Invalid,
                format!("{path}.rest_length"),
                "the rest length must not be negative",
            ));
        }
        Ok(SpringNum {
            a: self.a,
            b: self.b,
            k,
            rest,
        })
    }
}

impl SpringNum {
    /// A spring of stiffness `k` and rest length `rest` between `a` and `b` (an elastic link's
    /// numbers).
    pub(super) fn new(a: PointId, b: PointId, k: f64, rest: f64) -> SpringNum {
        SpringNum { a, b, k, rest }
    }

    /// Its ends.
    pub(super) fn ends(&self) -> (PointId, PointId) {
        (self.a, self.b)
    }

    /// Its tension k (|d| − L0) at p.
    pub(super) fn tension(&self, g: &Layout, p: &[f64]) -> f64 {
        self.state(g, p).0
    }

    /// Its stiffness k.
    pub(super) fn stiffness(&self) -> f64 {
        self.k
    }

    /// The tension k (|d| − L0), the unit vector from the first end to the second, and |d|.
    fn state<S: Scalar>(&self, g: &Layout, p: &[S]) -> (S, [S; 2], S) {
        let (e, len) = unit_and_length(sub(g.pos(self.b, p), g.pos(self.a, p)));
        ((len - self.rest) * self.k, e, len)
    }

    /// The force on the first end, k (|d| − L0) d/|d| = k d − k L0 d/|d| (d from the first end to
    /// the second). Written so that a spring of rest length 0 is k d, smooth through |d| = 0 (a
    /// spring that shrinks to a point at the equilibrium), where d/|d| has no derivative.
    fn force<S: Scalar>(&self, g: &Layout, p: &[S]) -> [S; 2] {
        let d = sub(g.pos(self.b, p), g.pos(self.a, p));
        let mut f = [d[0] * self.k, d[1] * self.k];
        if self.rest != 0.0 {
            let (e, _) = unit_and_length(d);
            f[0] -= e[0] * (self.k * self.rest);
            f[1] -= e[1] * (self.k * self.rest);
        }
        f
    }
}

impl LoadKind for SpringNum {
    fn applied<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], _s: S) -> Actions<S> {
        let f = self.force(g, p);
        smallvec::smallvec![
            Action::Force(self.a, f),
            Action::Force(self.b, [-f[0], -f[1]]),
        ]
    }
    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], _s: S) -> S {
        if self.rest == 0.0 {
            // ½ k |d|², smooth where the spring shrinks to a point
            let d = sub(g.pos(self.b, p), g.pos(self.a, p));
            return (d[0] * d[0] + d[1] * d[1]) * (0.5 * self.k);
        }
        let (_, _, len) = self.state(g, p);
        (len - self.rest) * (len - self.rest) * (0.5 * self.k)
    }

    fn scale(&self, _part: usize, g: &Layout, p: &[f64], _s: f64, pdot: &[f64]) -> f64 {
        let (tension, _, len) = self.state(g, p);
        // a spring at its rest length still sets a scale: k·L
        (tension.abs() + self.k.abs() * len.max(self.rest) * SPRING_SCALE_FLOOR)
            * (speed(g, self.a, p, pdot) + speed(g, self.b, p, pdot))
    }

    fn sites(&self, _part: usize, g: &Layout) -> Vec<Site> {
        [self.a, self.b]
            .into_iter()
            .filter(|pt| g.body_of(*pt).is_some())
            .map(Site::Point)
            .collect()
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], _s: f64) -> Vec<Mark> {
        let (tension, _, _) = self.state(g, p);
        vec![Mark::Spring {
            a: g.pos(self.a, p),
            b: g.pos(self.b, p),
            tension,
        }]
    }

}
