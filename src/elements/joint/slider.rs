//! A slider: a body point that slides along a fixed line (a prismatic joint, a track, a roller
//! support). Locks the normal to the line; with `rotation: false` the body also keeps its angle
//! (a cart on rails), which locks a moment too.

use super::{Points, Component, JointDefKind, JointKind, Placement, ReactionParts, UnitReactions};
use crate::body::BodyKind;
use crate::elements::sketch::{Extent, Mark};
use crate::elements::row::Row;
use crate::elements::Action;
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format::{self, Value};
use crate::ids::PointId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};

/// A slider, resolved: the point, a ground point on the line, its direction, the locked angle.
#[derive(Debug, Clone)]
pub(crate) struct Slider {
    point: PointId,
    through: [Expr; 2],
    direction: [Expr; 2],
    lock: Option<Expr>,
}

/// A slider's numbers: through-point, unit direction, locked angle.
#[derive(Debug, Clone)]
pub(crate) struct SliderNum {
    point: PointId,
    through: [f64; 2],
    direction: [f64; 2],
    lock: Option<f64>,
}

pub(super) fn from_file(
    r: &mut Resolver,
    j: &format::Joint,
    path: &str,
) -> Option<super::FromFile<Slider>> {
    let format::Joint::Slider {
        name,
        point,
        through,
        direction,
        rotation,
        angle,
    } = j
    else {
        return None;
    };
    let p = r.body_point(point, format_args!("{path}.point"));
    let zero = [Value::Number(0.0), Value::Number(0.0)];
    let xdir = [Value::Number(1.0), Value::Number(0.0)];
    let through = r.vec2(
        through.as_ref().unwrap_or(&zero),
        format_args!("{path}.through"),
    );
    let direction = r.vec2(
        direction.as_ref().unwrap_or(&xdir),
        format_args!("{path}.direction"),
    );
    let lock = if rotation == &Some(false) {
        Some(match angle {
            Some(a) => r.expr(a, format_args!("{path}.angle")),
            None => Expr::Num(0.0),
        })
    } else {
        if angle.is_some() {
            r.err(
                ErrorKind::Invalid,
                format_args!("{path}.angle"),
                "\"angle\" locks the body's angle and needs \"rotation\": false",
            );
        }
        None
    };
    if let (Some(pt), Some(_)) = (p, &lock) {
        if let Some(body) = r.point_def(pt).body {
            if r.body_def(body).kind == BodyKind::Particle {
                r.err(
                    ErrorKind::Invalid,
                    format_args!("{path}.rotation"),
                    "a particle has no angle to lock",
                );
            }
        }
    }
    let def = p.map(|point| Slider {
        point,
        through,
        direction,
        lock,
    });
    Some((name.clone(), def))
}

impl JointDefKind for Slider {
    type Num = SliderNum;
    const KIND: &'static str = "slider";
    const NAMES_ITS_POINTS: bool = false;

    fn instantiate(&self, v: &Values, path: &str, _name: &str) -> Result<SliderNum, Error> {
        let lock = match &self.lock {
            Some(e) => Some(v.num(e, format_args!("{path}.angle"))?),
            None => None,
        };
        Ok(SliderNum {
            point: self.point,
            through: v.vec2(&self.through, format_args!("{path}.through"))?,
            direction: v.direction(&self.direction, format_args!("{path}.direction"))?,
            lock,
        })
    }

    fn points(&self) -> Points {
        smallvec::smallvec![self.point]
    }
}

impl SliderNum {
    /// The line's unit normal (the direction turned by +90°).
    fn normal(&self) -> [f64; 2] {
        [-self.direction[1], self.direction[0]]
    }
}

impl JointKind for SliderNum {
    fn sketch(&self, g: &Layout, p: &[f64], _view: &Extent) -> Vec<Mark> {
        let n = self.direction[0].hypot(self.direction[1]);
        vec![Mark::Slider {
            at: g.pos(self.point, p),
            through: self.through,
            direction: [self.direction[0] / n, self.direction[1] / n],
            locked: self.lock.is_some(),
        }]
    }

    fn rows(&self, g: &Layout) -> Vec<(Row, Component)> {
        let mut rows = vec![(
            Row::Normal {
                pt: self.point,
                n: self.normal(),
                t: self.through,
            },
            Component::Normal,
        )];
        if let (Some(offset), Some(b)) = (self.lock, g.body_of(self.point)) {
            rows.push((Row::Angle { a: None, b, offset }, Component::Moment));
        }
        rows
    }

    fn place(&self, s: &mut Placement) -> bool {
        let Some(b) = s.unplaced(self.point) else {
            return false;
        };
        // along the line by the x (or y) coordinate if one is given
        let (t, d) = (self.through, self.direction);
        let along = if d[0].abs() >= d[1].abs() {
            (s.coordinate)(self.point, 0).map(|x| (x - t[0]) / d[0])
        } else {
            (s.coordinate)(self.point, 1).map(|y| (y - t[1]) / d[1])
        }
        .unwrap_or(0.0);
        let at = [t[0] + along * d[0], t[1] + along * d[1]];
        let angle = self.lock.or(s.angles[b.index()]).unwrap_or(0.0);
        s.put(b, angle, self.point, at);
        true
    }

    fn unit_reactions(&self, g: &Layout, _p: &[f64]) -> UnitReactions {
        let mut cols = smallvec::smallvec![(
            Component::Normal,
            smallvec::smallvec![Action::Force(self.point, self.normal())],
        )];
        if self.lock.is_some() {
            let couple = g
                .body_of(self.point)
                .map(|b| Action::Couple(b, 1.0))
                .into_iter()
                .collect();
            cols.push((Component::Moment, couple));
        }
        cols
    }

    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        _g: &Layout,
        _p: &[f64],
    ) -> ReactionParts {
        let nv = value(Component::Normal).unwrap_or(0.0);
        let n = self.normal();
        ReactionParts {
            fx: n[0] * nv,
            fy: n[1] * nv,
            moment: value(Component::Moment),
            normal: Some(nv),
            axial: None,
            site: self.point,
            other: None,
        }
    }
}
