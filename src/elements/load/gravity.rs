//! Uniform gravity g in −y on every body's mass (at its `mass_center`). One row of the
//! virtual-work table per body with a mass: `gravity on OB`.

use super::{speed, LoadDefKind, LoadKind, Site};
use crate::elements::{Action, Actions};
use crate::error::Error;
use crate::expr::Expr;
use crate::format;
use crate::ids::{BodyId, PointId};
use crate::pose::{Accumulate, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// Gravity, resolved.
#[derive(Debug, Clone)]
pub(crate) struct Gravity {
    g: Expr,
}

/// Gravity's numbers: g, and each body with a mass (its mass and the point where it sits).
#[derive(Debug, Clone)]
pub(crate) struct GravityNum {
    g: f64,
    masses: Vec<(BodyId, f64, PointId)>,
}

pub(super) fn from_file(
    r: &mut Resolver,
    l: &format::Load,
    path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<Gravity>> {
    let format::Load::Gravity { name, g } = l else {
        return None;
    };
    let g = r.expr(g, format_args!("{path}.g"));
    Some((name.clone(), Some(Gravity { g })))
}

impl LoadDefKind for Gravity {
    type Num = GravityNum;
    const KIND: &'static str = "gravity";
    const UNIQUE: bool = true;

    fn instantiate(&self, v: &Values, path: &str, _unknown: bool) -> Result<GravityNum, Error> {
        Ok(GravityNum {
            g: v.num(&self.g, format_args!("{path}.g"))?,
            masses: v
                .masses
                .iter()
                .enumerate()
                .filter_map(|(b, m)| m.map(|(m, pt)| (BodyId::new(b), m, pt)))
                .collect(),
        })
    }
}

impl LoadKind for GravityNum {
    const MOVES_WITH_POSITIONS: bool = false;
    const FIXED_IN_SPACE: bool = true;

    fn parts(&self) -> Vec<Option<BodyId>> {
        self.masses.iter().map(|(b, _, _)| Some(*b)).collect()
    }

    fn applied<S: Scalar>(&self, part: usize, _g: &Layout, _p: &[S], _s: S) -> Actions<S> {
        let (_, m, pt) = self.masses[part];
        smallvec::smallvec![Action::Force(pt, [S::from(0.0), S::from(-m * self.g)])]
    }
    fn add_generalized<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        part: usize,
        g: &Layout,
        p: &[S],
        _s: S,
        out: &mut A,
    ) {
        let (_, m, pt) = self.masses[part];
        g.add_axis_force(out, pt, 1, S::from(-m * self.g), p);
    }
    fn potential<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], _s: S) -> S {
        let (_, m, pt) = self.masses[part];
        g.pos(pt, p)[1] * (m * self.g)
    }

    fn scale(&self, part: usize, g: &Layout, p: &[f64], _s: f64, pdot: &[f64]) -> f64 {
        let (_, m, pt) = self.masses[part];
        (m * self.g).abs() * speed(g, pt, p, pdot)
    }

    fn sites(&self, part: usize, _g: &Layout) -> Vec<Site> {
        vec![Site::Point(self.masses[part].2)]
    }

}
