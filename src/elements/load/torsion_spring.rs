//! A torsional spring at a pivot or a pin: moment −k_t·(angle − rest_angle) on the second body
//! and the opposite on the first, where the angle is the second body's angle minus the
//! first's at a pin, the body's angle at a pivot.

use super::{LoadDefKind, LoadKind, Site};
use crate::body::BodyKind;
use crate::elements::joint::Hinge;
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{quoted_list, Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::BodyId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;
use crate::tolerances::SPRING_SCALE_FLOOR;

/// A torsion spring, resolved: the first body (`None`: ground) and the second.
#[derive(Debug, Clone)]
pub(crate) struct TorsionSpring {
    a: Option<BodyId>,
    b: BodyId,
    k: Expr,
    rest: Expr,
}

/// A torsion spring's numbers.
#[derive(Debug, Clone)]
pub(crate) struct TorsionSpringNum {
    a: Option<BodyId>,
    b: BodyId,
    k: f64,
    rest: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    joints: &super::JointSites,
) -> Option<super::FromFile<TorsionSpring>> {
    let format::Load::TorsionSpring {
        name,
        joint,
        stiffness,
        rest_angle,
    } = l
    else {
        return None;
    };
    let k = r.expr(stiffness, format_args!("{path}.stiffness"));
    let rest = match rest_angle {
        Some(v) => r.expr(v, format_args!("{path}.rest_angle")),
        None => Expr::Num(0.0),
    };
    let Some((a, b)) = hinge_bodies(r, joints, joint, &format!("{path}.joint"), "a torsion spring")
    else {
        return Some((name.clone(), None));
    };
    Some((name.clone(), Some(TorsionSpring { a, b, k, rest })))
}

/// The two bodies at the pivot or pin `joint` (`at` its path): the first (`None`: ground) and
/// the second, both able to rotate; `None` with the error recorded. `what` names the load.
pub(super) fn hinge_bodies(
    r: &mut Resolver,
    joints: &super::JointSites,
    joint: &str,
    at: &str,
    what: &str,
) -> Option<(Option<BodyId>, BodyId)> {
    let Some(ji) = joints.names.iter().position(|n| *n == joint) else {
        let names = quoted_list(joints.names.iter().copied());
        r.err(ErrorKind::Invalid, at, format!("unknown joint \"{joint}\""))
            .hints
            .push(format!("joints are {names}"));
        return None;
    };
    let (a, b) = match joints.hinges[ji] {
        Some(Hinge::Ground(pt)) => (None, r.point_def(pt).body),
        Some(Hinge::Bodies(pa, pb)) => (r.point_def(pa).body, r.point_def(pb).body),
        None => {
            r.err(
                ErrorKind::Invalid,
                at,
                format!("joint \"{joint}\" is not a pivot or a pin"),
            )
            .hints
            .push(format!("{what} sits at a pivot or a pin"));
            return None;
        }
    };
    let b = b?;
    let particle = |body: BodyId| r.body_def(body).kind == BodyKind::Particle;
    if a.is_some_and(particle) || (a.is_some() && particle(b)) {
        r.err(
            ErrorKind::Invalid,
            at,
            format!("{what} needs bodies that rotate, not particles"),
        );
    }
    Some((a, b))
}

impl LoadDefKind for TorsionSpring {
    type Num = TorsionSpringNum;
    const KIND: &'static str = "torsion_spring";

    fn instantiate(
        &self,
        v: &Values,
        path: &str,
        _unknown: bool,
    ) -> Result<TorsionSpringNum, Error> {
        Ok(TorsionSpringNum {
            a: self.a,
            b: self.b,
            k: v.num(&self.k, format_args!("{path}.stiffness"))?,
            rest: v.num(&self.rest, format_args!("{path}.rest_angle"))?,
        })
    }
}

impl TorsionSpringNum {
    /// φ_b − φ_a.
    fn relative<S: Scalar>(&self, g: &Layout, p: &[S]) -> S {
        g.angle(self.b, p) - self.a.map_or(S::from(0.0), |a| g.angle(a, p))
    }

    /// Its stiffness k (moment per radian).
    pub(super) fn stiffness(&self) -> f64 {
        self.k
    }
}

impl LoadKind for TorsionSpringNum {
    const MOVES_WITH_POSITIONS: bool = false;

    fn applied<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], _s: S) -> Actions<S> {
        let m = -(self.relative(g, p) - self.rest) * self.k;
        let mut out = smallvec::smallvec![Action::Couple(self.b, m)];
        if let Some(a) = self.a {
            out.push(Action::Couple(a, -m));
        }
        out
    }
    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], _s: S) -> S {
        let rel = self.relative(g, p) - self.rest;
        rel * rel * (0.5 * self.k)
    }

    fn scale(&self, _part: usize, g: &Layout, p: &[f64], _s: f64, pdot: &[f64]) -> f64 {
        let rel = self.relative(g, p) - self.rest;
        let w = g.angle_col(self.b).map_or(0.0, |c| pdot[c])
            - self.a.and_then(|a| g.angle_col(a)).map_or(0.0, |c| pdot[c]);
        (self.k * rel).abs().max(self.k.abs() * SPRING_SCALE_FLOOR) * w.abs()
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Turn {
            body: self.b,
            against: self.a,
            relative: true,
        }]
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], _s: f64) -> Vec<Mark> {
        let moment = -(self.relative(g, p) - self.rest) * self.k;
        vec![Mark::Coil {
            at: g.origin(self.b, p),
            moment,
        }]
    }

}
