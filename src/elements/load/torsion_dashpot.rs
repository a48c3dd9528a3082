//! A torsional dashpot at a pivot or a pin: moment −c_t·(the rate of the relative angle) on
//! the second body and the opposite on the first (the angle as a torsion spring's). At rest it
//! exerts nothing; dynamics reads [`LoadKind::rate_applied`].

use super::torsion_spring::hinge_bodies;
use super::{LoadDefKind, LoadKind, Site};
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::BodyId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// A torsion dashpot, resolved: the first body (`None`: ground) and the second.
#[derive(Debug, Clone)]
pub(crate) struct TorsionDashpot {
    a: Option<BodyId>,
    b: BodyId,
    c: Expr,
}

/// A torsion dashpot's numbers.
#[derive(Debug, Clone)]
pub(crate) struct TorsionDashpotNum {
    a: Option<BodyId>,
    b: BodyId,
    c: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    joints: &super::JointSites,
) -> Option<super::FromFile<TorsionDashpot>> {
    let format::Load::TorsionDashpot {
        name,
        joint,
        coefficient,
    } = l
    else {
        return None;
    };
    let c = r.expr(coefficient, format_args!("{path}.coefficient"));
    let def = hinge_bodies(r, joints, joint, &format!("{path}.joint"), "a torsion dashpot")
        .map(|(a, b)| TorsionDashpot { a, b, c });
    Some((name.clone(), def))
}

impl LoadDefKind for TorsionDashpot {
    type Num = TorsionDashpotNum;
    const KIND: &'static str = "torsion_dashpot";

    fn instantiate(
        &self,
        v: &Values,
        path: &str,
        _unknown: bool,
    ) -> Result<TorsionDashpotNum, Error> {
        let c = v.num(&self.c, format_args!("{path}.coefficient"))?;
        if c < 0.0 {
            return Err(Error::new(
                ErrorKind::Invalid,
                format!("{path}.coefficient"),
                format!("the coefficient is {c}; a dashpot's must not be negative"),
            ));
        }
        Ok(TorsionDashpotNum {
            a: self.a,
            b: self.b,
            c,
        })
    }
}

impl LoadKind for TorsionDashpotNum {
    const MOVES_WITH_POSITIONS: bool = false;

    fn applied<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], _s: S) -> Actions<S> {
        Actions::new() // nothing at rest
    }

    fn potential<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], _s: S) -> S {
        S::from(0.0)
    }

    fn rate_applied(&self, _part: usize, g: &Layout, _p: &[f64], pdot: &[f64]) -> Vec<Action> {
        let rate = |b: BodyId| g.angle_col(b).map_or(0.0, |c| pdot[c]);
        let w = rate(self.b) - self.a.map_or(0.0, rate);
        let m = -self.c * w;
        let mut out = vec![Action::Couple(self.b, m)];
        if let Some(a) = self.a {
            out.push(Action::Couple(a, -m));
        }
        out
    }

    fn scale(&self, _part: usize, _g: &Layout, _p: &[f64], _s: f64, _pdot: &[f64]) -> f64 {
        0.0 // no term at rest
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Turn {
            body: self.b,
            against: self.a,
            relative: true,
        }]
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], _s: f64) -> Vec<Mark> {
        vec![Mark::Coil {
            at: g.origin(self.b, p),
            moment: 0.0,
        }]
    }
}
