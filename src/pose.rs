//! Planar rigid-body geometry: rotations, their derivative, the moment r × F, and where every
//! point of the mechanism sits for a vector of maximal coordinates p.
//!
//! Every body has a pose (x, y, φ) in p (a particle only (x, y)); a point fixed at local ρ sits
//! at r = (x, y) + R(φ) ρ. This module is the seam where a 3-D version would differ. Everything
//! is generic over [`Scalar`], so dual numbers carry exact derivatives through it.

use crate::ids::{BodyId, PointId};
use crate::scalar::Scalar;

/// R(φ) v.
pub(crate) fn rotate<S: Scalar>(angle: S, v: [f64; 2]) -> [S; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// d(R(φ) v)/dφ = k × R(φ) v.
pub(crate) fn rotate_derivative<S: Scalar>(angle: S, v: [f64; 2]) -> [S; 2] {
    let (s, c) = angle.sin_cos();
    [-(s * v[0] + c * v[1]), c * v[0] - s * v[1]]
}

/// The z component of r × F: the moment of F at r about the origin.
pub(crate) fn cross(r: [f64; 2], f: [f64; 2]) -> f64 {
    r[0] * f[1] - r[1] * f[0]
}

/// b − a.
pub(crate) fn sub<S: Scalar>(b: [S; 2], a: [S; 2]) -> [S; 2] {
    [b[0] - a[0], b[1] - a[1]]
}

/// The unit vector along d and |d|; the zero vector where d vanishes.
pub(crate) fn unit_and_length<S: Scalar>(d: [S; 2]) -> ([S; 2], S) {
    let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if n.re() == 0.0 {
        return ([S::from(0.0), S::from(0.0)], n);
    }
    ([d[0] / n, d[1] / n], n)
}

/// Where a generalized force (or a gradient) is added up: a dense vector over p, or a
/// [`SparseGrad`] of (column, value) entries, whose size does not grow with the mechanism.
pub(crate) trait Accumulate<S> {
    /// Adds `v` to entry `col`.
    fn add(&mut self, col: usize, v: S);
}

impl<S: Scalar> Accumulate<S> for [S] {
    fn add(&mut self, col: usize, v: S) {
        self[col] += v;
    }
}

/// Sparse entries (column, value); a column may repeat (the entries add up).
#[derive(Debug, Clone, Default)]
pub(crate) struct SparseGrad<S>(pub(crate) Vec<(usize, S)>);

impl<S: Scalar> Accumulate<S> for SparseGrad<S> {
    fn add(&mut self, col: usize, v: S) {
        self.0.push((col, v));
    }
}

/// A point at one p, for the f64 paths ([`Layout::at`]): its position, where its body's pose
/// starts in p (`None`: ground), and for a body that rotates its angle's column and R(φ)ρ (the
/// point's offset from the body's origin: ∂r/∂φ = k × R(φ)ρ, ∂²r/∂φ² = −R(φ)ρ).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PointAt {
    pub(crate) pos: [f64; 2],
    pub(crate) offset: Option<usize>,
    pub(crate) turn: Option<(usize, [f64; 2])>,
}

impl PointAt {
    /// Adds the generalized force of a force `f` at the point (f · ∂r/∂p) into `g`, and when
    /// `hess` is given its derivative in the angle (f · ∂²r/∂φ², on the diagonal) into it.
    pub(crate) fn add_force(
        &self,
        g: &mut SparseGrad<f64>,
        hess: Option<&mut SparseGrad<f64>>,
        f: [f64; 2],
    ) {
        let Some(o) = self.offset else {
            return;
        };
        g.0.push((o, f[0]));
        g.0.push((o + 1, f[1]));
        self.add_turn(g, hess, f);
    }

    /// [`PointAt::add_force`] for a force `f` along axis `axis` (0: x, 1: y), without the
    /// other axis's structural zero.
    pub(crate) fn add_axis_force(
        &self,
        g: &mut SparseGrad<f64>,
        hess: Option<&mut SparseGrad<f64>>,
        axis: usize,
        f: f64,
    ) {
        let Some(o) = self.offset else {
            return;
        };
        g.0.push((o + axis, f));
        let mut v = [0.0; 2];
        v[axis] = f;
        self.add_turn(g, hess, v);
    }

    /// The angle's part of [`PointAt::add_force`].
    fn add_turn(&self, g: &mut SparseGrad<f64>, hess: Option<&mut SparseGrad<f64>>, f: [f64; 2]) {
        if let Some((c, r)) = self.turn {
            g.0.push((c, f[1] * r[0] - f[0] * r[1]));
            if let Some(h) = hess {
                h.0.push((c, -(f[0] * r[0] + f[1] * r[1])));
            }
        }
    }
}

/// Where bodies sit in p and where points sit in bodies: enough to place every point.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Per body: the offset of its pose in p, and whether it rotates (not a particle).
    bodies: Vec<(usize, bool)>,
    /// Per point: its body (`None`: ground) and its local coordinates (global for ground).
    points: Vec<(Option<BodyId>, [f64; 2])>,
    /// The parameter values (curves are expressions over them).
    params: Vec<f64>,
}

impl Layout {
    /// `bodies`: offset and whether it rotates, per body; `points`: body and local coordinates.
    pub(crate) fn new(
        bodies: Vec<(usize, bool)>,
        points: Vec<(Option<BodyId>, [f64; 2])>,
        params: Vec<f64>,
    ) -> Layout {
        Layout {
            bodies,
            points,
            params,
        }
    }

    /// The parameter values.
    pub(crate) fn params(&self) -> &[f64] {
        &self.params
    }

    /// The body a point is fixed in (`None`: ground).
    pub(crate) fn body_of(&self, pt: PointId) -> Option<BodyId> {
        self.points[pt.index()].0
    }

    /// A point's local coordinates (global for a ground point).
    pub(crate) fn local(&self, pt: PointId) -> [f64; 2] {
        self.points[pt.index()].1
    }

    /// Where a body's pose starts in p.
    pub(crate) fn offset(&self, b: BodyId) -> usize {
        self.bodies[b.index()].0
    }

    /// The column of a body's angle in p, if it rotates.
    pub(crate) fn angle_col(&self, b: BodyId) -> Option<usize> {
        let (o, rotates) = self.bodies[b.index()];
        rotates.then_some(o + 2)
    }

    /// Whether column `col` of p is an angle.
    pub(crate) fn is_angle_col(&self, col: usize) -> bool {
        self.bodies.iter().any(|&(o, r)| r && o + 2 == col)
    }

    /// A body's angle (0 for a particle).
    pub(crate) fn angle<S: Scalar>(&self, b: BodyId, p: &[S]) -> S {
        self.angle_col(b).map_or(S::from(0.0), |c| p[c])
    }

    /// A body's origin (a bar's start).
    pub(crate) fn origin<S: Scalar>(&self, b: BodyId, p: &[S]) -> [S; 2] {
        let o = self.bodies[b.index()].0;
        [p[o], p[o + 1]]
    }

    /// The global position of a point.
    pub(crate) fn pos<S: Scalar>(&self, pt: PointId, p: &[S]) -> [S; 2] {
        let (body, rho) = self.points[pt.index()];
        match body {
            None => [S::from(rho[0]), S::from(rho[1])],
            Some(b) => {
                let (o, rotates) = self.bodies[b.index()];
                if !rotates {
                    return [p[o], p[o + 1]];
                }
                let r = rotate(p[o + 2], rho);
                [p[o] + r[0], p[o + 1] + r[1]]
            }
        }
    }

    /// ∂r/∂p of a point as sparse entries (column, [∂x/∂p_col, ∂y/∂p_col]); empty for ground.
    pub(crate) fn pos_grad<S: Scalar>(&self, pt: PointId, p: &[S]) -> Vec<(usize, [S; 2])> {
        let (body, rho) = self.points[pt.index()];
        let Some(b) = body else {
            return Vec::new();
        };
        let (o, rotates) = self.bodies[b.index()];
        let (one, zero) = (S::from(1.0), S::from(0.0));
        let mut g = vec![(o, [one, zero]), (o + 1, [zero, one])];
        if rotates {
            g.push((o + 2, rotate_derivative(p[o + 2], rho)));
        }
        g
    }

    /// The sine and cosine of every body's angle at p ((0, 1) for a particle), into `out`:
    /// computed once per evaluation, so that the f64 paths of a large mechanism's residual and
    /// Jacobian ([`Layout::at`]) need no sine per point.
    pub(crate) fn trig_into(&self, p: &[f64], out: &mut Vec<(f64, f64)>) {
        out.clear();
        out.extend(self.bodies.iter().map(|&(o, rotates)| {
            if rotates {
                p[o + 2].sin_cos()
            } else {
                (0.0, 1.0)
            }
        }));
    }

    /// Where a point is at p and how it moves, from the bodies' sines and cosines `trig`
    /// ([`Layout::trig_into`] at the same p).
    pub(crate) fn at(&self, pt: PointId, p: &[f64], trig: &[(f64, f64)]) -> PointAt {
        let (body, rho) = self.points[pt.index()];
        let Some(b) = body else {
            return PointAt {
                pos: rho,
                offset: None,
                turn: None,
            };
        };
        let (o, rotates) = self.bodies[b.index()];
        if !rotates {
            return PointAt {
                pos: [p[o], p[o + 1]],
                offset: Some(o),
                turn: None,
            };
        }
        let (s, c) = trig[b.index()];
        let r = [c * rho[0] - s * rho[1], s * rho[0] + c * rho[1]];
        PointAt {
            pos: [p[o] + r[0], p[o + 1] + r[1]],
            offset: Some(o),
            turn: Some((o + 2, r)),
        }
    }

    /// Adds the generalized force of a force `f` at point `pt` (f · ∂r/∂p) into `g`.
    pub(crate) fn add_force<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        g: &mut A,
        pt: PointId,
        f: [S; 2],
        p: &[S],
    ) {
        let (body, rho) = self.points[pt.index()];
        let Some(b) = body else {
            return;
        };
        let (o, rotates) = self.bodies[b.index()];
        g.add(o, f[0]);
        g.add(o + 1, f[1]);
        if rotates {
            let d = rotate_derivative(p[o + 2], rho);
            g.add(o + 2, f[0] * d[0] + f[1] * d[1]);
        }
    }

    /// Adds the generalized force of a force `f` along axis `axis` (0: x, 1: y) at point `pt`
    /// into `g`: [`Layout::add_force`] without the other axis's structural zero.
    pub(crate) fn add_axis_force<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        g: &mut A,
        pt: PointId,
        axis: usize,
        f: S,
        p: &[S],
    ) {
        let (body, rho) = self.points[pt.index()];
        let Some(b) = body else {
            return;
        };
        let (o, rotates) = self.bodies[b.index()];
        g.add(o + axis, f);
        if rotates {
            let d = rotate_derivative(p[o + 2], rho);
            g.add(o + 2, f * d[axis]);
        }
    }

    /// Adds the generalized force of a couple `m` on body `b` into `g`.
    pub(crate) fn add_couple<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        g: &mut A,
        b: BodyId,
        m: S,
    ) {
        if let Some(c) = self.angle_col(b) {
            g.add(c, m);
        }
    }

    /// The acceleration of a point moving at ṗ with p̈: (∂r/∂p) p̈ − φ̇² (r − origin) for a
    /// point of a body that rotates (its centripetal part).
    pub(crate) fn acceleration(
        &self,
        pt: PointId,
        p: &[f64],
        pdot: &[f64],
        pddot: &[f64],
    ) -> [f64; 2] {
        let mut a = self.velocity(pt, p, pddot);
        if let Some(b) = self.body_of(pt) {
            if let Some(c) = self.angle_col(b) {
                let (r, o) = (self.pos(pt, p), self.origin(b, p));
                let w2 = pdot[c] * pdot[c];
                a[0] -= w2 * (r[0] - o[0]);
                a[1] -= w2 * (r[1] - o[1]);
            }
        }
        a
    }

    /// The velocity of a point along a motion ṗ: (∂r/∂p) ṗ.
    pub(crate) fn velocity(&self, pt: PointId, p: &[f64], pdot: &[f64]) -> [f64; 2] {
        let (body, rho) = self.points[pt.index()];
        let Some(b) = body else {
            return [0.0, 0.0];
        };
        let (o, rotates) = self.bodies[b.index()];
        let mut v = [pdot[o], pdot[o + 1]];
        if rotates {
            // the column of the angle in ∂r/∂p, as in `pos_grad`
            let d = rotate_derivative(p[o + 2], rho);
            v[0] += d[0] * pdot[o + 2];
            v[1] += d[1] * pdot[o + 2];
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bar at (0.3, −0.2) turned by 0.7 and a particle: the velocity of a point along ṗ is
    /// the central difference of its position along ṗ.
    #[test]
    fn velocity_is_the_derivative_of_position_along_the_motion() {
        let g = Layout::new(
            vec![(0, true), (3, false)],
            vec![
                (Some(BodyId::new(0)), [1.2, -0.4]),
                (Some(BodyId::new(1)), [0.0, 0.0]),
                (None, [2.0, 1.0]),
            ],
            Vec::new(),
        );
        let p = [0.3, -0.2, 0.7, 1.5, 0.5];
        let pdot = [0.4, -1.1, 2.3, -0.6, 0.9];
        let h = 1e-6;
        for k in 0..3 {
            let pt = PointId::new(k);
            let at = |s: f64| -> [f64; 2] {
                let q: Vec<f64> = p.iter().zip(&pdot).map(|(a, b)| a + s * b).collect();
                g.pos(pt, &q)
            };
            let (a, b) = (at(h), at(-h));
            let v = g.velocity(pt, &p, &pdot);
            for i in 0..2 {
                let fd = (a[i] - b[i]) / (2.0 * h);
                assert!((v[i] - fd).abs() < 1e-8, "point {k}: {v:?} against {fd}");
            }
        }
    }
}
