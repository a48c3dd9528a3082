//! A point on a curve: a body point held on the fixed curve y = f(x), frictionless (a bead on
//! a wire, a cam follower, a ball in a bowl). Locks the normal to the curve; its reaction is
//! the normal force.

use super::{Points, Component, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::{curve_slope, curve_value, Row};
use crate::elements::Action;
use crate::error::Error;
use crate::expr::Expr;
use crate::format::{self, Value};
use crate::ids::PointId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use std::sync::Arc;

/// A curve joint: the point and f, an expression with the parameters in slots `0..n` and `x`
/// in slot `n`.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    point: PointId,
    f: Arc<Expr>,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Curve>> {
    let format::Joint::Curve { name, point, y } = j else {
        return None;
    };
    let p = r.body_point(point, format_args!("{path}.point"));
    let n = r.param_names.len();
    let f = r.expr_with(&Value::Expr(y.clone()), format_args!("{path}.y"), n, Some(n));
    let def = p.map(|point| Curve {
        point,
        f: Arc::new(f),
    });
    Some((name.clone(), def))
}

impl JointDefKind for Curve {
    type Num = Curve;
    const KIND: &'static str = "curve";

    fn instantiate(&self, _v: &Values, _path: &str, _name: &str) -> Result<Curve, Error> {
        Ok(self.clone())
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.point]
    }
}

impl Curve {
    /// f'(x) where the point is now.
    fn slope(&self, g: &Layout, p: &[f64]) -> f64 {
        let x = g.pos(self.point, p)[0];
        curve_slope(&self.f, g.params(), x)
    }

    /// The unit normal (−f', 1)/√(1 + f'²) where the point is now.
    fn normal(&self, g: &Layout, p: &[f64]) -> [f64; 2] {
        let fp = self.slope(g, p);
        let n = (1.0 + fp * fp).sqrt();
        [-fp / n, 1.0 / n]
    }
}

impl JointKind for Curve {
    fn sketch(&self, g: &Layout, p: &[f64], view: &Extent) -> Vec<Mark> {
        const SAMPLES: usize = 120;
        let [x0, x1] = view.x;
        let samples = (0..=SAMPLES)
            .map(|i| {
                let x = x0 + (x1 - x0) * i as f64 / SAMPLES as f64;
                [x, curve_value(&self.f, g.params(), x)]
            })
            .filter(|s| s[1].is_finite())
            .collect();
        vec![Mark::Curve {
            at: g.pos(self.point, p),
            samples,
        }]
    }

    fn rows(&self, _g: &Layout) -> Vec<(Row, Component)> {
        vec![(
            Row::Curve {
                pt: self.point,
                f: self.f.clone(),
            },
            Component::Normal,
        )]
    }

    fn place(&self, s: &mut Placement) -> bool {
        let Some(b) = s.unplaced(self.point) else {
            return false;
        };
        let x = (s.coordinate)(self.point, 0).unwrap_or(0.0);
        let y = curve_value(&self.f, s.layout.params(), x);
        let y = if y.is_finite() { y } else { 0.0 };
        s.put(b, s.angle(b), self.point, [x, y]);
        true
    }

    fn unit_reactions(&self, g: &Layout, p: &[f64]) -> UnitReactions {
        smallvec::smallvec![(
            Component::Normal,
            smallvec::smallvec![Action::Force(self.point, self.normal(g, p))],
        )]
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        g: &Layout,
        p: &[f64],
    ) -> ReactionParts {
        let nv = value(Component::Normal).unwrap_or(0.0);
        let n = self.normal(g, p);
        ReactionParts {
            fx: n[0] * nv,
            fy: n[1] * nv,
            moment: None,
            normal: Some(nv),
            axial: None,
            site: self.point,
            other: None,
        }
    }

    fn released(&self, _c: Component, mu: f64, g: &Layout, p: &[f64]) -> f64 {
        // the row y − f(x) has gradient (−f', 1): |∇| = √(1 + f'²) per unit normal force
        let fp = self.slope(g, p);
        mu * (1.0 + fp * fp).sqrt()
    }
}
