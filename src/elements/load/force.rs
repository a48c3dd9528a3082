//! A force at a body point: a `vector` [Fx, Fy], or a `magnitude` along a `direction` (which
//! need not be a unit vector). Its magnitude may be an unknown when it has a direction (a
//! reaction released by hand, a holding force).

use super::{speed, LoadDefKind, LoadKind, Refusal, Site};
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::{Accumulate, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// How the force is given.
#[derive(Debug, Clone)]
enum Spec {
    Vector([Expr; 2]),
    /// Normalized at instantiation; the magnitude is `None` when it is an unknown.
    Directed {
        direction: [Expr; 2],
        magnitude: Option<Expr>,
    },
}

/// A force, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Force {
    point: PointId,
    spec: Spec,
}

/// A force's numbers: the vector (for an unknown magnitude, the unit direction).
#[derive(Debug, Clone)]
pub(crate) struct ForceNum {
    point: PointId,
    f: [f64; 2],
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Force>> {
    let format::Load::Force {
        name,
        point,
        vector,
        direction,
        magnitude,
    } = l
    else {
        return None;
    };
    let p = r.body_point(point, format_args!("{path}.point"));
    let spec = match (vector, direction, magnitude) {
        (Some(v), None, None) => Some(Spec::Vector(r.vec2(v, format_args!("{path}.vector")))),
        (None, Some(d), m) => Some(Spec::Directed {
            direction: r.vec2(d, format_args!("{path}.direction")),
            magnitude: m.as_ref().map(|m| r.expr(m, format_args!("{path}.magnitude"))),
        }),
        (None, None, _) => {
            r.err(
                ErrorKind::Invalid,
                path,
                "a force needs a \"vector\" or a \"direction\"",
            )
            .hints
            .push(
                "write \"vector\": [Fx, Fy], or \"direction\": [dx, dy] with \"magnitude\""
                    .to_string(),
            );
            None
        }
        (Some(_), _, _) => {
            r.err(
                ErrorKind::Invalid,
                path,
                "give either \"vector\", or \"direction\" and \"magnitude\", not both",
            );
            None
        }
    };
    let def = p.zip(spec).map(|(point, spec)| Force { point, spec });
    Some((name.clone(), def))
}

impl LoadDefKind for Force {
    type Num = ForceNum;
    const KIND: &'static str = "force";

    fn instantiate(&self, v: &Values, path: &str, unknown: bool) -> Result<ForceNum, Error> {
        let f = match &self.spec {
            Spec::Vector(e) => v.vec2(e, format_args!("{path}.vector"))?,
            Spec::Directed {
                direction,
                magnitude,
            } => {
                let d = v.direction(direction, format_args!("{path}.direction"))?;
                let m = match magnitude {
                    Some(e) if !unknown => v.num(e, format_args!("{path}.magnitude"))?,
                    _ => 1.0,
                };
                [d[0] * m, d[1] * m]
            }
        };
        Ok(ForceNum {
            point: self.point,
            f,
        })
    }

    fn unknown_magnitude(&self) -> Result<(), Refusal> {
        match self.spec {
            Spec::Directed { .. } => Ok(()),
            Spec::Vector(_) => Err((
                "a force given as a vector cannot have an unknown magnitude",
                Some("give the force a \"direction\" instead of a \"vector\""),
            )),
        }
    }

    fn magnitude_missing(&self) -> bool {
        matches!(
            self.spec,
            Spec::Directed {
                magnitude: None,
                ..
            }
        )
    }

    fn point(&self) -> Option<PointId> {
        Some(self.point)
    }
}

impl LoadKind for ForceNum {
    const MOVES_WITH_POSITIONS: bool = false;
    const FIXED_IN_SPACE: bool = true;

    fn applied<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], s: S) -> Actions<S> {
        smallvec::smallvec![Action::Force(self.point, [s * self.f[0], s * self.f[1]])]
    }
    fn add_generalized<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        _part: usize,
        g: &Layout,
        p: &[S],
        s: S,
        out: &mut A,
    ) {
        g.add_force(out, self.point, [s * self.f[0], s * self.f[1]], p);
    }
    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> S {
        // a constant force: V = −F · r
        let r = g.pos(self.point, p);
        -(r[0] * self.f[0] + r[1] * self.f[1]) * s
    }

    fn scale(&self, _part: usize, g: &Layout, p: &[f64], s: f64, pdot: &[f64]) -> f64 {
        s * self.f[0].hypot(self.f[1]) * speed(g, self.point, p, pdot)
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Point(self.point)]
    }

}
