//! The free-body system: for every body Σ F = 0 (and Σ M = 0 about its origin), with one column
//! per joint reaction component (from each joint's unit reactions) and per unknown magnitude,
//! and the known loads on the right-hand side; solved by scaled least squares with a rank test.
//! The columns are sparse (a joint touches at most two bodies): a small system is solved by a
//! dense SVD, which names the components in the null space; a large one by sparse QR.

use crate::elements::joint::Component;
use crate::elements::Action;
use crate::equilibrium::Evaluation;
use crate::error::{Error, ErrorKind};
use crate::ids::{JointId, PointId};
use crate::kinematics::Kinematics;
use crate::model::{BodyKind, Model};
use crate::pose::{cross, sub};
use crate::solution::BodyResidual;
use crate::tolerances::{ELASTIC_CHECK_FLOOR, ROUND_OFF_CHECK_FLOOR};
use crate::tolerances::{FREE_BODY_RANK_TOL, NULL_COMPONENT, NULL_PROJECTOR};

/// Above this many entries (equations × reaction components) the free-body system is solved
/// sparse.
const DENSE_FREE_BODY: usize = 150 * 100;
use crate::virtual_work;
use indexmap::IndexMap;
use nalgebra::{DMatrix, DVector};

/// What a column of the free-body system is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Col {
    /// A joint's reaction component.
    Reaction(JointId, Component),
    /// An unknown magnitude.
    Magnitude(usize),
}

/// The assembled system.
pub(super) struct System<'a> {
    model: &'a Model,
    k: &'a Kinematics<'a>,
    p: &'a [f64],
    /// Every body's (sin φ, cos φ) at p ([`crate::pose::Layout::trig_into`]), for the points.
    trig: Vec<(f64, f64)>,
    /// Row of Σ Fx for each body; Σ Fy is the next, Σ M the one after (not for a particle).
    rows: Vec<usize>,
    neq: usize,
    pub(super) cols: Vec<Col>,
    /// Every column's entries (row, value), column after column: column c is
    /// `entries[col_start[c]..col_start[c + 1]]`.
    entries: Vec<(usize, f64)>,
    col_start: Vec<usize>,
    /// Whether each row is a moment equation.
    moment_row: Vec<bool>,
    rhs: Vec<f64>,
    /// Force scale of the problem (the largest load on a body; 1 without loads).
    pub(super) force_scale: f64,
    /// The length scale.
    pub(super) l: f64,
}

/// The least-squares solution: every column's value, and which are not determined.
pub(super) struct Solved {
    pub(super) x: Vec<f64>,
    pub(super) undetermined: Vec<bool>,
}

impl<'a> System<'a> {
    /// Assembles the system at the evaluated equilibrium `ev`.
    pub(super) fn assemble(
        model: &'a Model,
        k: &'a Kinematics<'a>,
        ev: &'a Evaluation,
        terms: &[virtual_work::Term],
    ) -> System<'a> {
        let mut rows = Vec::with_capacity(model.bodies.len());
        let mut moment_row = Vec::with_capacity(model.dim);
        let mut neq = 0;
        for b in &model.bodies {
            rows.push(neq);
            neq += b.dim();
            moment_row.extend([false, false]);
            if b.kind != BodyKind::Particle {
                moment_row.push(true);
            }
        }
        let mut trig = Vec::with_capacity(model.bodies.len());
        k.layout().trig_into(&ev.p, &mut trig);
        // about two reaction components per joint (a pin's; a weld has three, a slider one)
        // and one column per unknown magnitude, a reaction reaching at most two bodies' three
        // equations: sized once, not grown by doubling (from the joints, never from the
        // constraint rows, which this check is independent of)
        let ncols = 2 * model.joints.len() + model.magnitude_loads.len();
        let mut col_start = Vec::with_capacity(ncols + 1);
        col_start.push(0);
        let mut sys = System {
            model,
            k,
            p: &ev.p,
            trig,
            rows,
            neq,
            cols: Vec::with_capacity(ncols),
            entries: Vec::with_capacity(6 * ncols),
            col_start,
            moment_row,
            rhs: vec![0.0; neq],
            force_scale: 0.0,
            l: k.inst.length_scale,
        };
        for (j, joint) in k.inst.joints.iter().enumerate() {
            for (component, actions) in joint.unit_reactions(k.layout(), &ev.p) {
                sys.push_column(Col::Reaction(JointId::new(j), component), &actions);
            }
        }
        for i in 0..model.magnitude_loads.len() {
            let mut actions = Vec::new();
            for t in terms
                .iter()
                .filter(|t| model.load(t.load).unknown == Some(i))
            {
                actions.extend(virtual_work::applied(k, t, &ev.p, 1.0));
            }
            sys.push_column(Col::Magnitude(i), &actions);
        }
        // known loads on the right (unknown magnitudes enter as columns); every load at its
        // value sets the force scale
        let mut force_scale: f64 = 0.0;
        let mut v = Vec::with_capacity(6);
        let mut per_body: Vec<(usize, [f64; 3])> = Vec::with_capacity(2);
        for t in terms {
            let s = model.load(t.load).unknown.map_or(1.0, |i| ev.u[i]);
            v.clear();
            sys.column_into(&virtual_work::applied(k, t, &ev.p, s), &mut v);
            if model.load(t.load).unknown.is_none() {
                for &(r, x) in &v {
                    sys.rhs[r] -= x;
                }
            }
            // the load's force and moment on each body it acts on
            per_body.clear();
            for &(r, x) in &v {
                let b = sys.body_of_row(r);
                let i = match per_body.iter().position(|e| e.0 == b) {
                    Some(i) => i,
                    None => {
                        per_body.push((b, [0.0; 3]));
                        per_body.len() - 1
                    }
                };
                per_body[i].1[r - sys.rows[b]] += x;
            }
            for &(_, f) in &per_body {
                force_scale = force_scale.max(f[0].hypot(f[1])).max(f[2].abs() / sys.l);
            }
            // an elastic member's force is known only to its round-off, about ε·k·|AB|; a
            // spring's to about ε·k·L (at its rest length, that round-off is all it is)
            let load = k.inst.load(t.load);
            if let Some((_, stiffness, len)) = load.elastic_member(k.layout(), &ev.p) {
                force_scale = force_scale.max(ELASTIC_CHECK_FLOOR * stiffness * len);
            }
            if let Some(s) = load.round_off_scale(sys.l) {
                force_scale = force_scale.max(ROUND_OFF_CHECK_FLOOR * s);
            }
        }
        sys.force_scale = if force_scale == 0.0 { 1.0 } else { force_scale };
        sys
    }

    /// The body whose equations row `r` is in.
    fn body_of_row(&self, r: usize) -> usize {
        self.rows.partition_point(|&start| start <= r) - 1
    }

    /// Appends the column `col`: what `actions` contribute to the bodies' equations.
    fn push_column(&mut self, col: Col, actions: &[Action]) {
        let mut entries = std::mem::take(&mut self.entries);
        self.column_into(actions, &mut entries);
        self.entries = entries;
        self.col_start.push(self.entries.len());
        self.cols.push(col);
    }

    /// The columns' entries (row, value), column by column.
    fn columns(&self) -> impl Iterator<Item = &[(usize, f64)]> + '_ {
        self.col_start.windows(2).map(|w| &self.entries[w[0]..w[1]])
    }

    /// Where point `pt` is at the system's poses: [`Kinematics::pos`]'s numbers (the same
    /// rotation of the same sine and cosine), each body's sine and cosine taken once.
    pub(super) fn point(&self, pt: PointId) -> [f64; 2] {
        self.k.layout().at(pt, self.p, &self.trig).pos
    }

    /// What the actions contribute to each body's Σ F and Σ M (about its origin), appended to
    /// `v` as entries (row, value).
    fn column_into(&self, actions: &[Action], v: &mut Vec<(usize, f64)>) {
        let g = self.k.layout();
        for action in actions {
            match *action {
                Action::Force(pt, f) => {
                    let Some(b) = g.body_of(pt) else {
                        continue; // a force on ground
                    };
                    let row = self.rows[b.index()];
                    v.push((row, f[0]));
                    v.push((row + 1, f[1]));
                    if g.angle_col(b).is_some() {
                        let arm = sub(self.point(pt), g.origin(b, self.p));
                        v.push((row + 2, cross(arm, f)));
                    }
                }
                Action::Couple(b, m) => {
                    if g.angle_col(b).is_some() {
                        v.push((self.rows[b.index()] + 2, m));
                    }
                }
            }
        }
    }

    /// Least squares with moment rows and moment columns scaled by L (dimensionless), and the
    /// columns in the null space marked as not determined.
    ///
    /// # Errors
    /// [`ErrorKind::Singular`] when the equations are not finite.
    pub(super) fn solve(&self) -> Result<Solved, Error> {
        let (neq, nc) = (self.neq, self.cols.len());
        let (row_w, col_w) = self.weights();
        if nc == 0 || neq == 0 {
            // nothing to solve for (bodies held by elastic members only), or no equations
            return Ok(Solved {
                x: vec![0.0; nc],
                undetermined: vec![neq == 0; nc],
            });
        }
        let b = DVector::from_iterator(neq, self.rhs.iter().enumerate().map(|(r, v)| v * row_w[r]));
        if self.sparse() {
            return self.solve_sparse(&row_w, &col_w, b.as_slice());
        }
        let mut m = DMatrix::zeros(neq, nc);
        for (c, v) in self.columns().enumerate() {
            for &(r, x) in v {
                m[(r, c)] += x * row_w[r] * col_w[c];
            }
        }
        if let Some(x_scaled) = crate::scalar::clear_least_squares(&m, &b, FREE_BODY_RANK_TOL) {
            let x: Vec<f64> = x_scaled.iter().zip(&col_w).map(|(v, w)| v * w).collect();
            return Ok(Solved {
                x,
                undetermined: vec![false; nc],
            });
        }
        let Some(svd) = crate::scalar::svd(m, true, true) else {
            return Err(Error::new(
                ErrorKind::Singular,
                "",
                "the free-body equations are not finite at this configuration (a zero-length link or spring?)",
            ));
        };
        let smax = svd.singular_values.iter().fold(0.0f64, |a, &b| a.max(b));
        let tol = FREE_BODY_RANK_TOL * smax.max(f64::MIN_POSITIVE);
        let x_scaled = svd.solve(&b, tol).unwrap_or_else(|_| DVector::zeros(nc));
        let x: Vec<f64> = x_scaled.iter().zip(&col_w).map(|(v, w)| v * w).collect();
        let undetermined = null_columns(&svd, tol, neq, nc);
        Ok(Solved { x, undetermined })
    }

    /// Whether [`System::solve`] solves this system sparse (by its size).
    fn sparse(&self) -> bool {
        self.neq.saturating_mul(self.cols.len()) > DENSE_FREE_BODY
    }

    /// The rows' and columns' weights: moment rows divided by L, moment columns times L.
    fn weights(&self) -> (Vec<f64>, Vec<f64>) {
        let l = self.l;
        let row_w = (0..self.neq)
            .map(|r| if self.moment_row[r] { 1.0 / l } else { 1.0 })
            .collect();
        let col_w = self
            .cols
            .iter()
            .map(|c| match c {
                Col::Reaction(_, Component::Moment) => l,
                _ => 1.0,
            })
            .collect();
        (row_w, col_w)
    }

    /// The weighted system as a sparse matrix.
    fn sparse_matrix(&self, row_w: &[f64], col_w: &[f64]) -> crate::sparse::Triplets {
        let mut m = crate::sparse::Triplets::new(self.neq, self.cols.len(), self.entries.len());
        for (c, v) in self.columns().enumerate() {
            for &(r, x) in v {
                m.push(r, c, x * row_w[r] * col_w[c]);
            }
        }
        m
    }

    /// Each equation's body, the groups of the sparse least squares.
    fn row_groups(&self) -> Vec<usize> {
        (0..self.neq).map(|r| self.body_of_row(r)).collect()
    }

    /// Makes the analysis that [`System::solve`] would of a system solved sparse, and leaves it
    /// in the problem for the solve at the answer ([`super::analyze_ahead`]); nothing for a
    /// system solved dense.
    pub(super) fn analyze_ahead(&self) {
        if self.cols.is_empty() || self.neq == 0 || !self.sparse() {
            return;
        }
        let (row_w, col_w) = self.weights();
        let m = self.sparse_matrix(&row_w, &col_w);
        crate::sparse::analyze_least_squares(
            &m,
            self.row_groups(),
            self.rows.len(),
            &self.model.kept.free_body,
        );
    }

    /// A large system by sparse QR (least squares, full column rank). Where that fails (more
    /// reaction components than equations, or a rank-deficient system) every column is marked
    /// as not determined: at this size the free-body check cannot name the redundant ones.
    fn solve_sparse(&self, row_w: &[f64], col_w: &[f64], b: &[f64]) -> Result<Solved, Error> {
        let nc = self.cols.len();
        let m = self.sparse_matrix(row_w, col_w);
        if !m.is_finite() {
            return Err(Error::new(
                ErrorKind::Singular,
                "",
                "the free-body equations are not finite at this configuration (a zero-length link or spring?)",
            ));
        }
        match crate::sparse::least_squares(
            &m,
            b,
            self.row_groups(),
            self.rows.len(),
            Some(&self.model.kept.free_body),
        ) {
            Some(xs) => Ok(Solved {
                x: xs.iter().zip(col_w).map(|(v, w)| v * w).collect(),
                undetermined: vec![false; nc],
            }),
            None => Ok(Solved {
                x: vec![0.0; nc],
                undetermined: vec![true; nc],
            }),
        }
    }

    /// Each body's residual Σ F, Σ M at the solution, and the largest relative one.
    pub(super) fn body_residuals(&self, x: &[f64]) -> (IndexMap<String, BodyResidual>, f64) {
        let mut total: Vec<f64> = self.rhs.iter().map(|v| -v).collect();
        for (c, v) in self.columns().enumerate() {
            for &(r, a) in v {
                total[r] += a * x[c];
            }
        }
        let mut out = IndexMap::new();
        let mut max_disc: f64 = 0.0;
        for (bi, body) in self.model.bodies.iter().enumerate() {
            let r = self.rows[bi];
            let moment = if body.kind == BodyKind::Particle {
                0.0
            } else {
                total[r + 2]
            };
            let relative =
                total[r].hypot(total[r + 1]).max(moment.abs() / self.l) / self.force_scale;
            max_disc = max_disc.max(relative);
            out.insert(
                body.name.clone(),
                BodyResidual {
                    fx: total[r],
                    fy: total[r + 1],
                    moment,
                    relative,
                },
            );
        }
        (out, max_disc)
    }
}

/// The columns with a component in the null space: right singular vectors with tiny singular
/// values, and the directions beyond the rank when there are more columns than rows.
fn null_columns(
    svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    tol: f64,
    neq: usize,
    nc: usize,
) -> Vec<bool> {
    let mut undetermined = vec![false; nc];
    let Some(vt) = &svd.v_t else {
        return undetermined;
    };
    for (i, s) in svd.singular_values.iter().enumerate() {
        if *s <= tol {
            for c in 0..nc {
                if vt[(i, c)].abs() > NULL_COMPONENT {
                    undetermined[c] = true;
                }
            }
        }
    }
    if nc > neq.min(nc) || vt.nrows() < nc {
        // columns beyond the rank: find them through the projector I − VᵀV
        let mut proj = DMatrix::<f64>::identity(nc, nc);
        for (i, s) in svd.singular_values.iter().enumerate() {
            if *s > tol {
                let v = vt.row(i).transpose();
                proj -= &v * v.transpose();
            }
        }
        for c in 0..nc {
            if proj[(c, c)] > NULL_PROJECTOR {
                undetermined[c] = true;
            }
        }
    }
    undetermined
}
