//! A linear dashpot between two points (body points or ground points): force −c·ḋ along the
//! line, d the distance between them — it resists their closing and their parting alike. At
//! rest it exerts nothing, so statics leaves it out; dynamics reads [`LoadKind::rate_applied`].

use super::{LoadDefKind, LoadKind, Site};
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::{sub, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// A dashpot, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Dashpot {
    a: PointId,
    b: PointId,
    c: Expr,
}

/// A dashpot's numbers.
#[derive(Debug, Clone)]
pub(crate) struct DashpotNum {
    a: PointId,
    b: PointId,
    c: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Dashpot>> {
    let format::Load::Dashpot {
        name,
        points,
        coefficient,
    } = l
    else {
        return None;
    };
    let a = r.point_ref(&points[0], &format!("{path}.points[0]"));
    let b = r.point_ref(&points[1], &format!("{path}.points[1]"));
    let c = r.expr(coefficient, format_args!("{path}.coefficient"));
    Some((name.clone(), a.zip(b).map(|(a, b)| Dashpot { a, b, c })))
}

impl LoadDefKind for Dashpot {
    type Num = DashpotNum;
    const KIND: &'static str = "dashpot";

    fn instantiate(&self, v: &Values, path: &str, _unknown: bool) -> Result<DashpotNum, Error> {
        let c = v.num(&self.c, format_args!("{path}.coefficient"))?;
        if c < 0.0 {
            return Err(Error::new(
                ErrorKind::Invalid,
                format!("{path}.coefficient"),
                format!("the coefficient is {c}; a dashpot's must not be negative"),
            ));
        }
        Ok(DashpotNum {
            a: self.a,
            b: self.b,
            c,
        })
    }
}

impl LoadKind for DashpotNum {
    fn applied<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], _s: S) -> Actions<S> {
        Actions::new() // nothing at rest
    }

    fn potential<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], _s: S) -> S {
        S::from(0.0)
    }

    fn rate_applied(&self, _part: usize, g: &Layout, p: &[f64], pdot: &[f64]) -> Vec<Action> {
        let d = sub(g.pos(self.b, p), g.pos(self.a, p));
        let len = d[0].hypot(d[1]);
        if len <= 0.0 {
            return Vec::new();
        }
        let e = [d[0] / len, d[1] / len];
        let (va, vb) = (g.velocity(self.a, p, pdot), g.velocity(self.b, p, pdot));
        let rate = e[0] * (vb[0] - va[0]) + e[1] * (vb[1] - va[1]);
        // on b: −c ḋ e; on a the opposite
        let f = [-self.c * rate * e[0], -self.c * rate * e[1]];
        vec![
            Action::Force(self.b, f),
            Action::Force(self.a, [-f[0], -f[1]]),
        ]
    }

    fn scale(&self, _part: usize, _g: &Layout, _p: &[f64], _s: f64, _pdot: &[f64]) -> f64 {
        0.0 // no term at rest
    }

    fn sites(&self, _part: usize, g: &Layout) -> Vec<Site> {
        [self.a, self.b]
            .into_iter()
            .filter(|pt| g.body_of(*pt).is_some())
            .map(Site::Point)
            .collect()
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], _s: f64) -> Vec<Mark> {
        vec![Mark::Link(g.pos(self.a, p), g.pos(self.b, p))]
    }
}
