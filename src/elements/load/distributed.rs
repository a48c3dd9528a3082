//! A load distributed along a bar: intensity w1 at `from`, w2 at `to` (per unit length, linear
//! between), along a fixed direction or normal to the bar. On a rigid bar it is exactly the
//! two forces at the ends of the loaded stretch that have its resultant and its moment:
//! F_from = L (2 w1 + w2)/6 and F_to = L (w1 + 2 w2)/6 along the direction, L = to − from
//! (∫ w = L (w1 + w2)/2, ∫ w (s − from) = L² (w1 + 2 w2)/6). So its virtual work, its
//! free-body resultant and its moment are exact, not sampled; a pressure normal to the bar
//! turns with it, and its stiffness comes out of the dual numbers like any follower force.

use super::{speed, LoadDefKind, LoadKind, Site};
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::body::BodyKind;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// Which way it pushes.
#[derive(Debug, Clone)]
enum Way {
    Fixed([Expr; 2]),
    Normal,
}

/// A distributed load, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Distributed {
    /// The bar's points at `from` and at `to`.
    a: PointId,
    b: PointId,
    from: Expr,
    to: Expr,
    length: Expr,
    intensity: [Expr; 2],
    way: Way,
}

/// Its numbers: the two equivalent forces' sizes and their direction.
#[derive(Debug, Clone)]
pub(crate) struct DistributedNum {
    a: PointId,
    b: PointId,
    fa: f64,
    fb: f64,
    /// `None`: normal to the bar.
    dir: Option<[f64; 2]>,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Distributed>> {
    let format::Load::Distributed {
        name,
        body,
        from,
        to,
        intensity,
        direction,
    } = l
    else {
        return None;
    };
    let def = (|| {
        let b = r.body(body, format_args!("{path}.body"))?;
        let bar = &r.bodies[b.index()];
        if bar.kind != BodyKind::Bar {
            r.err(
                ErrorKind::Invalid,
                format_args!("{path}.body"),
                format!("\"{body}\" is not a bar: a distributed load lies along a bar"),
            );
            return None;
        }
        let length = bar.length.clone()?;
        let from = match from {
            Some(v) => r.expr(v, format_args!("{path}.from")),
            None => Expr::Num(0.0),
        };
        let to = match to {
            Some(v) => r.expr(v, format_args!("{path}.to")),
            None => length.clone(),
        };
        let intensity = r.vec2(intensity, format_args!("{path}.intensity"));
        let way = match direction {
            format::LoadDirection::Fixed(d) => Way::Fixed(r.vec2(d, format_args!("{path}.direction"))),
            format::LoadDirection::Word(w) if w == "normal" => Way::Normal,
            format::LoadDirection::Word(w) => {
                r.err(
                    ErrorKind::Invalid,
                    format_args!("{path}.direction"),
                    format!("\"{w}\" is not a direction: write [dx, dy] or \"normal\""),
                );
                return None;
            }
        };
        let place: usize = path
            .trim_start_matches("loads[")
            .trim_end_matches(']')
            .parse()
            .unwrap_or(0);
        let label = crate::resolve::item_name(name, "distributed", place);
        let a = r.add_local(
            b.index(),
            &format!("{label}_from"),
            [from.clone(), Expr::Num(0.0)],
            format!("{path}.from"),
        );
        let bp = r.add_local(
            b.index(),
            &format!("{label}_to"),
            [to.clone(), Expr::Num(0.0)],
            format!("{path}.to"),
        );
        Some(Distributed {
            a,
            b: bp,
            from,
            to,
            length,
            intensity,
            way,
        })
    })();
    Some((name.clone(), def))
}

impl LoadDefKind for Distributed {
    type Num = DistributedNum;
    const KIND: &'static str = "distributed";

    fn instantiate(&self, v: &Values, path: &str, _unknown: bool) -> Result<DistributedNum, Error> {
        let length = v.num(&self.length, format_args!("{path}.body"))?;
        let from = v.num(&self.from, format_args!("{path}.from"))?;
        let to = v.num(&self.to, format_args!("{path}.to"))?;
        if !(0.0 <= from && from < to && to <= length * (1.0 + 1e-12)) {
            return Err(Error::new(
                ErrorKind::Invalid,
                path,
                format!(
                    "the load runs from {from} to {to} along a bar of length {length}: it must lie on the bar, from < to"
                ),
            )
            .hint("from and to are distances along the bar from its start, 0 ≤ from < to ≤ length"));
        }
        let [w1, w2] = v.vec2(&self.intensity, format_args!("{path}.intensity"))?;
        let l = to - from;
        let dir = match &self.way {
            Way::Fixed(d) => Some(v.direction(d, format_args!("{path}.direction"))?),
            Way::Normal => None,
        };
        Ok(DistributedNum {
            a: self.a,
            b: self.b,
            fa: l * (2.0 * w1 + w2) / 6.0,
            fb: l * (w1 + 2.0 * w2) / 6.0,
            dir,
        })
    }

    fn point(&self) -> Option<PointId> {
        None
    }
}

impl DistributedNum {
    /// The bar it lies on.
    pub(crate) fn body(&self, g: &Layout) -> Option<crate::ids::BodyId> {
        g.body_of(self.a)
    }

    /// The direction at p: fixed, or the bar's left normal.
    fn direction<S: Scalar>(&self, g: &Layout, p: &[S]) -> [S; 2] {
        match self.dir {
            Some(d) => [S::from(d[0]), S::from(d[1])],
            None => {
                let (pa, pb) = (g.pos(self.a, p), g.pos(self.b, p));
                let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
                let len = (dx * dx + dy * dy).sqrt();
                [-dy / len, dx / len]
            }
        }
    }

    /// Its resultant and the point of the bar where it acts (where the resultant's line of
    /// action crosses the bar), at p.
    pub(crate) fn resultant(&self, g: &Layout, p: &[f64]) -> ([f64; 2], [f64; 2]) {
        let d = self.direction(g, p);
        let total = self.fa + self.fb;
        let (pa, pb) = (g.pos(self.a, p), g.pos(self.b, p));
        let t = if total != 0.0 { self.fb / total } else { 0.5 };
        (
            [total * d[0], total * d[1]],
            [pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])],
        )
    }
}

impl LoadKind for DistributedNum {
    // a pressure's direction turns with its bar: the angle's derivative is enough
    const MOVES_WITH_POSITIONS: bool = false;

    fn applied<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> Actions<S> {
        let d = self.direction(g, p);
        let (fa, fb) = (s * self.fa, s * self.fb);
        smallvec::smallvec![
            Action::Force(self.a, [fa * d[0], fa * d[1]]),
            Action::Force(self.b, [fb * d[0], fb * d[1]]),
        ]
    }
    fn conservative(&self) -> bool {
        self.dir.is_some()
    }

    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> S {
        // fixed direction: V = −Σ F · r (a pressure that turns with its bar has none)
        let d = self.direction(g, p);
        let (ra, rb) = (g.pos(self.a, p), g.pos(self.b, p));
        -((ra[0] * d[0] + ra[1] * d[1]) * self.fa + (rb[0] * d[0] + rb[1] * d[1]) * self.fb) * s
    }

    fn scale(&self, _part: usize, g: &Layout, p: &[f64], s: f64, pdot: &[f64]) -> f64 {
        s * (self.fa.abs() * speed(g, self.a, p, pdot) + self.fb.abs() * speed(g, self.b, p, pdot))
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Point(self.a), Site::Point(self.b)]
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], s: f64) -> Vec<Mark> {
        // the intensities back from the equivalent end forces: fa = l (2 w1 + w2) / 6,
        // fb = l (w1 + 2 w2) / 6
        let (a, b) = (g.pos(self.a, p), g.pos(self.b, p));
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        if l == 0.0 {
            return Vec::new();
        }
        vec![Mark::Spread {
            a,
            b,
            fa: s * 2.0 * (2.0 * self.fa - self.fb) / l,
            fb: s * 2.0 * (2.0 * self.fb - self.fa) / l,
            direction: self.direction(g, p),
        }]
    }
}
