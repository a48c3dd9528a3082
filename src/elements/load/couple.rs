//! A couple: a pure moment on a body, counter-clockwise positive (a motor's torque, a moment
//! load). Its moment may be an unknown.

use super::{LoadDefKind, LoadKind, Refusal, Site};
use crate::body::BodyKind;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::BodyId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// A couple, resolved; the moment is `None` when it is an unknown.
#[derive(Debug, Clone)]
pub(crate) struct Couple {
    body: BodyId,
    moment: Option<Expr>,
}

/// A couple's numbers (an unknown moment is 1 here).
#[derive(Debug, Clone)]
pub(crate) struct CoupleNum {
    body: BodyId,
    moment: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Couple>> {
    let format::Load::Couple { name, body, moment } = l else {
        return None;
    };
    let b = r.body(body, format_args!("{path}.body"));
    if let Some(b) = b {
        if r.body_def(b).kind == BodyKind::Particle {
            r.err(
                ErrorKind::Invalid,
                format_args!("{path}.body"),
                "a couple cannot act on a particle (it has no rotation)",
            );
        }
    }
    let moment = moment
        .as_ref()
        .map(|m| r.expr(m, format_args!("{path}.moment")));
    Some((name.clone(), b.map(|body| Couple { body, moment })))
}

impl LoadDefKind for Couple {
    type Num = CoupleNum;
    const KIND: &'static str = "couple";
    const MAGNITUDE_IS_MOMENT: bool = true;

    fn instantiate(&self, v: &Values, path: &str, unknown: bool) -> Result<CoupleNum, Error> {
        let moment = match &self.moment {
            Some(e) if !unknown => v.num(e, format_args!("{path}.moment"))?,
            _ => 1.0,
        };
        Ok(CoupleNum {
            body: self.body,
            moment,
        })
    }

    fn unknown_magnitude(&self) -> Result<(), Refusal> {
        Ok(())
    }

    fn magnitude_missing(&self) -> bool {
        self.moment.is_none()
    }
}

impl LoadKind for CoupleNum {
    const MOVES_WITH_POSITIONS: bool = false;
    const FIXED_IN_SPACE: bool = true;

    fn applied<S: Scalar>(&self, _part: usize, _g: &Layout, _p: &[S], s: S) -> Actions<S> {
        smallvec::smallvec![Action::Couple(self.body, s * self.moment)]
    }
    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> S {
        -g.angle(self.body, p) * self.moment * s
    }

    fn scale(&self, _part: usize, g: &Layout, _p: &[f64], s: f64, pdot: &[f64]) -> f64 {
        s * self.moment.abs() * g.angle_col(self.body).map_or(0.0, |c| pdot[c].abs())
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Turn {
            body: self.body,
            against: None,
            relative: false,
        }]
    }

}
