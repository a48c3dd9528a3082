//! The primitive scalar equations in p that joints and coordinates are made of, each with its
//! analytic gradient. Generic over [`Scalar`]: the gradient in dual numbers is the exact second
//! derivative (the geometric stiffness) as well.
//!
//! A joint locks some directions (rapier's locked axes); each locked direction is one `Row`
//! and one reaction [`Component`](crate::elements::joint::Component).

use crate::expr::Expr;
use crate::ids::{BodyId, PointId};
use crate::pose::{sub, Accumulate, Layout, SparseGrad};
use crate::scalar::Scalar;
use std::sync::Arc;

/// One scalar equation in p.
#[derive(Debug, Clone)]
pub(crate) enum Row {
    /// `r_a[axis] − r_b[axis]` (r_b constant when `b` is a ground point).
    Axis { a: PointId, b: PointId, axis: usize },
    /// n · (r − t): a point on the line through t with unit normal n.
    Normal {
        pt: PointId,
        n: [f64; 2],
        t: [f64; 2],
    },
    /// φ_b − φ_a − offset (φ_a = 0 for ground).
    Angle {
        a: Option<BodyId>,
        b: BodyId,
        offset: f64,
    },
    /// |r_b − r_a| − len.
    Distance { a: PointId, b: PointId, len: f64 },
    /// y − f(x) of a point on the curve y = f(x).
    Curve { pt: PointId, f: Arc<Expr> },
    /// The point's x (axis 0) or y (axis 1): a coordinate.
    Position { pt: PointId, axis: usize },
}

/// f(x) of a curve whose expression has the parameters in slots `0..n` and x in slot `n`.
/// An undefined value is NaN, which the callers' finiteness checks catch.
pub(crate) fn curve_value<S: Scalar>(f: &Expr, params: &[f64], x: S) -> S {
    let mut vars: Vec<S> = params.iter().map(|&v| S::from(v)).collect();
    vars.push(x);
    f.eval(&vars).unwrap_or_else(|_| S::from(f64::NAN))
}

/// f'(x) of a curve, exactly (a dual number through the expression).
pub(crate) fn curve_slope(f: &Expr, params: &[f64], x: f64) -> f64 {
    curve_value(f, params, num_dual::Dual64::new(x, 1.0)).eps
}

impl Row {
    /// Whether the row measures a length (true) or an angle (false).
    pub(crate) fn is_length(&self) -> bool {
        !matches!(self, Row::Angle { .. })
    }

    /// Whether its gradient changes with the bodies' positions, not only with their angles
    /// (a distance and a curve do; lines, axes and angles are linear in the positions).
    pub(crate) fn curved_in_positions(&self) -> bool {
        matches!(self, Row::Distance { .. } | Row::Curve { .. })
    }

    /// The row's value at p.
    pub(crate) fn value<S: Scalar>(&self, g: &Layout, p: &[S]) -> S {
        match self {
            Row::Axis { a, b, axis } => g.pos(*a, p)[*axis] - g.pos(*b, p)[*axis],
            Row::Normal { pt, n, t } => {
                let r = g.pos(*pt, p);
                (r[0] - t[0]) * n[0] + (r[1] - t[1]) * n[1]
            }
            Row::Angle { a, b, offset } => {
                let pa = a.map_or(S::from(0.0), |a| g.angle(a, p));
                g.angle(*b, p) - pa - *offset
            }
            Row::Distance { a, b, len } => {
                let d = sub(g.pos(*b, p), g.pos(*a, p));
                (d[0] * d[0] + d[1] * d[1]).sqrt() - *len
            }
            Row::Curve { pt, f } => {
                let r = g.pos(*pt, p);
                r[1] - curve_value(f, g.params(), r[0])
            }
            Row::Position { pt, axis } => g.pos(*pt, p)[*axis],
        }
    }

    /// The row's gradient at p into `out` (dense, length `dim`; overwritten).
    pub(crate) fn grad_dense_into<S: Scalar>(&self, g: &Layout, p: &[S], out: &mut [S]) {
        out.fill(S::from(0.0));
        self.grad_into(g, p, out);
    }

    /// The row's gradient at p as sparse entries (at most two bodies' columns).
    pub(crate) fn grad_sparse<S: Scalar>(&self, g: &Layout, p: &[S]) -> SparseGrad<S> {
        let mut out = SparseGrad(Vec::with_capacity(6));
        self.grad_into(g, p, &mut out);
        out
    }

    /// The row's gradient at p as sparse entries, into `out` (emptied first): no allocation
    /// once `out` has room.
    pub(crate) fn grad_sparse_into<S: Scalar>(&self, g: &Layout, p: &[S], out: &mut SparseGrad<S>) {
        out.0.clear();
        self.grad_into(g, p, out);
    }

    /// For a row linear in the positions whose points turn with their bodies (a line, an axis,
    /// a position, an angle): its value at p, its gradient appended to `grad` and, when `hess`
    /// is given, its second derivative to `hess` (entries (c, ∂²row/∂p_c²); it is diagonal:
    /// ∂²r/∂φ² = −R(φ)ρ), all from the bodies' sines and cosines `trig`
    /// ([`Layout::trig_into`] at p), with no sine per point. `None` (and the outputs
    /// untouched) for a distance or a curve, whose second derivative couples its columns.
    pub(crate) fn linear_eval(
        &self,
        g: &Layout,
        p: &[f64],
        trig: &[(f64, f64)],
        grad: &mut SparseGrad<f64>,
        mut hess: Option<&mut SparseGrad<f64>>,
    ) -> Option<f64> {
        if self.curved_in_positions() {
            return None;
        }
        let value = match self {
            Row::Axis { a, b, axis } => {
                let (pa, pb) = (g.at(*a, p, trig), g.at(*b, p, trig));
                pa.add_axis_force(grad, hess.as_deref_mut(), *axis, 1.0);
                pb.add_axis_force(grad, hess, *axis, -1.0);
                pa.pos[*axis] - pb.pos[*axis]
            }
            Row::Normal { pt, n, t } => {
                let at = g.at(*pt, p, trig);
                at.add_force(grad, hess, *n);
                (at.pos[0] - t[0]) * n[0] + (at.pos[1] - t[1]) * n[1]
            }
            Row::Position { pt, axis } => {
                let at = g.at(*pt, p, trig);
                at.add_axis_force(grad, hess, *axis, 1.0);
                at.pos[*axis]
            }
            Row::Angle { a, b, offset } => {
                g.add_couple(grad, *b, 1.0);
                if let Some(a) = a {
                    g.add_couple(grad, *a, -1.0);
                }
                let pa = a.map_or(0.0, |a| g.angle(a, p));
                g.angle(*b, p) - pa - *offset
            }
            Row::Distance { .. } | Row::Curve { .. } => return None,
        };
        Some(value)
    }

    /// Adds the row's gradient at p into `out`.
    fn grad_into<S: Scalar, A: Accumulate<S> + ?Sized>(&self, g: &Layout, p: &[S], out: &mut A) {
        let one = S::from(1.0);
        match self {
            Row::Axis { a, b, axis } => {
                g.add_axis_force(out, *a, *axis, one, p);
                g.add_axis_force(out, *b, *axis, -one, p);
            }
            Row::Normal { pt, n, .. } => g.add_force(out, *pt, [S::from(n[0]), S::from(n[1])], p),
            Row::Angle { a, b, .. } => {
                g.add_couple(out, *b, one);
                if let Some(a) = a {
                    g.add_couple(out, *a, -one);
                }
            }
            Row::Distance { a, b, .. } => {
                let d = sub(g.pos(*b, p), g.pos(*a, p));
                let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if n.re() > 0.0 {
                    let e = [d[0] / n, d[1] / n];
                    g.add_force(out, *b, e, p);
                    g.add_force(out, *a, [-e[0], -e[1]], p);
                }
            }
            Row::Curve { pt, f } => {
                let r = g.pos(*pt, p);
                let x = num_dual::Dual::new(r[0], one);
                let fp = curve_value(f, g.params(), x).eps;
                g.add_force(out, *pt, [-fp, one], p);
            }
            Row::Position { pt, axis } => g.add_axis_force(out, *pt, *axis, one, p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    /// Every row linear in the positions, on two turned bars and a particle: the value and
    /// gradient from the bodies' sines and cosines are the generic ones, and the second
    /// derivative is the full one from dual numbers (the gradient differentiated column by
    /// column): that diagonal and zero elsewhere.
    #[test]
    fn the_closed_form_rows_are_the_generic_ones_and_their_second_derivatives() {
        let (a, b) = (BodyId::new(0), BodyId::new(1));
        let g = Layout::new(
            vec![(0, true), (3, true), (6, false)],
            vec![
                (Some(a), [1.3, -0.4]),
                (Some(b), [-0.7, 0.9]),
                (Some(BodyId::new(2)), [0.0, 0.0]),
                (None, [2.0, 1.0]),
            ],
            Vec::new(),
        );
        let p = [0.3, -0.2, 0.7, 1.5, 0.5, -2.1, 0.4, 0.8];
        let mut trig = Vec::new();
        g.trig_into(&p, &mut trig);
        let pt = PointId::new;
        let rows = [
            Row::Axis {
                a: pt(0),
                b: pt(1),
                axis: 0,
            },
            Row::Axis {
                a: pt(1),
                b: pt(3),
                axis: 1,
            },
            Row::Axis {
                a: pt(2),
                b: pt(0),
                axis: 1,
            },
            Row::Normal {
                pt: pt(1),
                n: [0.6, 0.8],
                t: [1.0, 2.0],
            },
            Row::Position { pt: pt(0), axis: 1 },
            Row::Angle {
                a: Some(a),
                b,
                offset: 0.2,
            },
        ];
        for row in &rows {
            let (mut grad, mut diag) = (SparseGrad(Vec::new()), SparseGrad(Vec::new()));
            let v = row.linear_eval(&g, &p, &trig, &mut grad, Some(&mut diag));
            assert!((v.unwrap() - row.value(&g, &p)).abs() < 1e-14, "{row:?}");
            let mut dense = [0.0; 8];
            for (c, x) in grad.0 {
                dense[c] += x;
            }
            let mut generic = [0.0; 8];
            row.grad_dense_into(&g, &p, &mut generic);
            for c in 0..p.len() {
                assert!((dense[c] - generic[c]).abs() < 1e-14, "{row:?}: ∂/∂p{c}");
            }
            let mut want = [[0.0; 8]; 8];
            for (c, x) in diag.0 {
                want[c][c] += x;
            }
            for c in 0..p.len() {
                let mut pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
                pd[c].eps = 1.0;
                let mut grad = vec![Dual64::from(0.0); p.len()];
                row.grad_dense_into(&g, &pd, &mut grad);
                for (r, v) in grad.iter().enumerate() {
                    assert!(
                        (v.eps - want[r][c]).abs() < 1e-14,
                        "{row:?}: ∂²/∂p{r}∂p{c} = {} by dual numbers, {} in closed form",
                        v.eps,
                        want[r][c]
                    );
                }
            }
        }
        let curved = Row::Distance {
            a: pt(0),
            b: pt(1),
            len: 1.0,
        };
        let mut grad = SparseGrad(Vec::new());
        assert!(curved.linear_eval(&g, &p, &trig, &mut grad, None).is_none());
    }
}
