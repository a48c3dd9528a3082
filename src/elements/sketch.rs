//! What a joint or a load looks like in a drawing: marks in model coordinates (y up), which
//! [`crate::draw`] lays out, sizes and renders. Each kind's file says which marks it is
//! (`JointKind::sketch`, `LoadKind::sketch`); nothing here knows SVG.

use crate::ids::BodyId;

/// One mark of a joint or a load.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Mark {
    /// A fixed pin support: the hinge at the point, a triangle and hatched ground below it.
    Support([f64; 2]),
    /// A pin between two bodies: a small open circle.
    Pin([f64; 2]),
    /// A slider: its track through `through` along `direction` (drawn across the picture) and
    /// the slider block at `at`; `locked` when it also locks rotation.
    Slider {
        at: [f64; 2],
        through: [f64; 2],
        direction: [f64; 2],
        locked: bool,
    },
    /// A weld: a filled square where two bodies are fixed together.
    Weld([f64; 2]),
    /// A rigid link (a member) between two points.
    Link([f64; 2], [f64; 2]),
    /// A fixed curve, sampled over the visible range, and the point held on it.
    Curve {
        at: [f64; 2],
        samples: Vec<[f64; 2]>,
    },
    /// A spring from `a` to `b` drawn as a zigzag, with its tension (positive when stretched).
    Spring {
        a: [f64; 2],
        b: [f64; 2],
        tension: f64,
    },
    /// A tether from the point to its anchor: a thin line, the anchor fixed, and its pull on the
    /// point as an arrow.
    Tether {
        point: [f64; 2],
        anchor: [f64; 2],
        tension: f64,
    },
    /// A torsion spring: a coil at a hinge, with the moment it applies to its second body.
    Coil { at: [f64; 2], moment: f64 },
    /// A force [Fx, Fy] acting at a point: an arrow whose tip is at the point.
    Force { at: [f64; 2], force: [f64; 2] },
    /// A couple on a body (counter-clockwise positive), drawn about the body's middle.
    Couple { body: BodyId, moment: f64 },
    /// A load spread from `a` to `b`, `fa` and `fb` per unit length at the two ends, along the
    /// unit direction `direction` (a pressure's normal is resolved already).
    Spread {
        a: [f64; 2],
        b: [f64; 2],
        fa: f64,
        fb: f64,
        direction: [f64; 2],
    },
}

/// The part of the picture a mark may span (a slider's track, a curve): [min, max] of x and
/// of y, in model coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Extent {
    pub(crate) x: [f64; 2],
    pub(crate) y: [f64; 2],
}

impl Extent {
    /// The extent of a set of points, grown by `margin` on every side.
    pub(crate) fn around(points: &[[f64; 2]], margin: f64) -> Extent {
        let mut e = Extent {
            x: [f64::INFINITY, f64::NEG_INFINITY],
            y: [f64::INFINITY, f64::NEG_INFINITY],
        };
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            e.x = [e.x[0].min(p[0]), e.x[1].max(p[0])];
            e.y = [e.y[0].min(p[1]), e.y[1].max(p[1])];
        }
        if !e.x[0].is_finite() {
            e = Extent {
                x: [0.0, 0.0],
                y: [0.0, 0.0],
            };
        }
        Extent {
            x: [e.x[0] - margin, e.x[1] + margin],
            y: [e.y[0] - margin, e.y[1] + margin],
        }
    }

    /// The part of the line through `through` along the unit `direction` inside the extent:
    /// its two ends, or `None` when the line misses it.
    pub(crate) fn clip_line(
        &self,
        through: [f64; 2],
        direction: [f64; 2],
    ) -> Option<[[f64; 2]; 2]> {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for axis in 0..2 {
            let [a, b] = if axis == 0 { self.x } else { self.y };
            let (o, d) = (through[axis], direction[axis]);
            if d.abs() < 1e-12 {
                if o < a || o > b {
                    return None;
                }
                continue;
            }
            let (t1, t2) = ((a - o) / d, (b - o) / d);
            lo = lo.max(t1.min(t2));
            hi = hi.min(t1.max(t2));
        }
        (lo <= hi && lo.is_finite() && hi.is_finite()).then(|| {
            let at = |t: f64| [through[0] + t * direction[0], through[1] + t * direction[1]];
            [at(lo), at(hi)]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_clipped_to_the_extent() {
        let e = Extent::around(&[[0.0, 0.0], [2.0, 1.0]], 0.0);
        let [a, b] = e.clip_line([1.0, 0.5], [1.0, 0.0]).unwrap();
        assert_eq!((a, b), ([0.0, 0.5], [2.0, 0.5]));
        assert!(e.clip_line([0.0, 3.0], [1.0, 0.0]).is_none());
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let [a, b] = e.clip_line([0.0, 0.0], [s, s]).unwrap();
        assert!((a[0]).abs() < 1e-12 && (b[0] - 1.0).abs() < 1e-12 && (b[1] - 1.0).abs() < 1e-12);
    }
}
