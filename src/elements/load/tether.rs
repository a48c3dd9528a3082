//! A tether (a cable, a rope to a fixed anchor): a force of magnitude `tension` on a body
//! point, toward a ground anchor. It can only pull: a negative tension at equilibrium means
//! the equilibrium as posed does not exist. Its tension may be an unknown.

use super::{speed, LoadDefKind, LoadKind, Refusal, Site};
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::Error;
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::{sub, unit_and_length, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// A tether, resolved; the tension is `None` when it is an unknown.
#[derive(Debug, Clone)]
pub(crate) struct Tether {
    point: PointId,
    anchor: PointId,
    tension: Option<Expr>,
}

/// A tether's numbers (an unknown tension is 1 here).
#[derive(Debug, Clone)]
pub(crate) struct TetherNum {
    point: PointId,
    anchor: PointId,
    tension: f64,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Tether>> {
    let format::Load::Tether {
        name,
        point,
        anchor,
        tension,
    } = l
    else {
        return None;
    };
    let p = r.body_point(point, format_args!("{path}.point"));
    let anchor = r.ground_point(anchor, &format!("{path}.anchor"));
    let tension = tension
        .as_ref()
        .map(|t| r.expr(t, format_args!("{path}.tension")));
    let def = p.map(|point| Tether {
        point,
        anchor,
        tension,
    });
    Some((name.clone(), def))
}

impl LoadDefKind for Tether {
    type Num = TetherNum;
    const KIND: &'static str = "tether";
    const PULLS_ONLY: bool = true;

    fn instantiate(&self, v: &Values, path: &str, unknown: bool) -> Result<TetherNum, Error> {
        let tension = match &self.tension {
            Some(e) if !unknown => v.num(e, format_args!("{path}.tension"))?,
            _ => 1.0,
        };
        Ok(TetherNum {
            point: self.point,
            anchor: self.anchor,
            tension,
        })
    }

    fn unknown_magnitude(&self) -> Result<(), Refusal> {
        Ok(())
    }

    fn magnitude_missing(&self) -> bool {
        self.tension.is_none()
    }

    fn point(&self) -> Option<PointId> {
        Some(self.point)
    }
}

impl LoadKind for TetherNum {
    fn applied<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> Actions<S> {
        let (e, len) = unit_and_length(sub(g.pos(self.anchor, p), g.pos(self.point, p)));
        if len.re() == 0.0 {
            return Actions::new(); // at its anchor a tether has no direction
        }
        let t = s * self.tension;
        smallvec::smallvec![Action::Force(self.point, [t * e[0], t * e[1]])]
    }
    fn potential<S: Scalar>(&self, _part: usize, g: &Layout, p: &[S], s: S) -> S {
        // T·|anchor − r|: pulling toward the anchor lowers it
        let (_, d) = unit_and_length(sub(g.pos(self.anchor, p), g.pos(self.point, p)));
        d * self.tension * s
    }

    fn scale(&self, _part: usize, g: &Layout, p: &[f64], s: f64, pdot: &[f64]) -> f64 {
        s * self.tension.abs() * speed(g, self.point, p, pdot)
    }

    fn sites(&self, _part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Point(self.point)]
    }

    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], s: f64) -> Vec<Mark> {
        vec![Mark::Tether {
            point: g.pos(self.point, p),
            anchor: g.pos(self.anchor, p),
            tension: s * self.tension,
        }]
    }

}
