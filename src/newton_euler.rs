//! The Newton–Euler cross-check: an independent path to the same answer.
//!
//! For each body, Σ F = 0 and Σ M = 0 (about the body's origin; a particle has no moment
//! equation), with every joint's reaction components and the unknown load magnitudes as
//! unknowns. The equations are assembled from the joints' geometry and the points where loads
//! act (moments as r × F), not from the constraint Jacobian the virtual-work path uses, so a
//! mistake there shows up here. Solved by least squares (SVD) with a rank test; components in
//! the null space are statically indeterminate and are named, not given a value as if it were
//! the answer.
//!
//! Reactions are also found by virtual work itself (the textbook method): release one
//! constraint component, give it a virtual displacement, and require the virtual work of the
//! loads plus the reaction to vanish.

use crate::equilibrium::Evaluation;
use crate::error::Error;
use crate::kinematics::Kinematics;
use crate::model::{BodyId, BodyKind, JointNum, LoadNum, Model, PointId};
use crate::solution::{Applied, BodyResidual, CrossCheck, Reaction, UnknownCheck};
use crate::virtual_work;
use indexmap::IndexMap;
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// Relative size of a singular value below which a free-body unknown is not determined.
pub const RANK_TOL: f64 = 1e-10;

/// A column of the free-body system: what it is.
#[derive(Debug, Clone)]
enum Col {
    /// A joint's reaction component (joint, component name).
    Reaction(usize, &'static str),
    /// An unknown magnitude.
    Magnitude(usize),
}

struct Fb<'a> {
    k: &'a Kinematics<'a>,
    p: &'a [f64],
    /// row of ΣFx for each body; Fy = +1, M = +2 (if not a particle)
    rows: Vec<usize>,
}

impl Fb<'_> {
    fn origin(&self, b: BodyId) -> [f64; 2] {
        let o = self.k.model.bodies[b.0].offset;
        [self.p[o], self.p[o + 1]]
    }

    /// Adds force f at point pt (on its body) into column vector v.
    fn force(&self, v: &mut [f64], pt: PointId, f: [f64; 2]) {
        let Some(b) = self.k.model.points[pt.0].body else {
            return;
        };
        let r = self.k.pos(pt, self.p);
        self.force_at(v, b, r, f);
    }

    fn force_at(&self, v: &mut [f64], b: BodyId, r: [f64; 2], f: [f64; 2]) {
        let row = self.rows[b.0];
        v[row] += f[0];
        v[row + 1] += f[1];
        if self.k.model.bodies[b.0].kind != BodyKind::Particle {
            let o = self.origin(b);
            v[row + 2] += (r[0] - o[0]) * f[1] - (r[1] - o[1]) * f[0];
        }
    }

    fn couple(&self, v: &mut [f64], b: BodyId, m: f64) {
        if self.k.model.bodies[b.0].kind != BodyKind::Particle {
            v[self.rows[b.0] + 2] += m;
        }
    }

    /// The loads' force vector of one term (with magnitude factor s).
    fn load(&self, v: &mut [f64], term: &virtual_work::Term, s: f64) {
        for item in self.load_items(term, s) {
            match item {
                Item::Force(pt, f) => self.force(v, pt, f),
                Item::Couple(b, m) => self.couple(v, b, m),
            }
        }
    }

    /// The forces at points and couples on bodies that one term applies, from the geometry.
    fn load_items(&self, term: &virtual_work::Term, s: f64) -> Vec<Item> {
        let k = self.k;
        let mut out = Vec::new();
        match k.inst.loads[term.load] {
            LoadNum::Force(pt, f) => out.push(Item::Force(pt, [s * f[0], s * f[1]])),
            LoadNum::Couple(b, m) => out.push(Item::Couple(b, s * m)),
            LoadNum::Gravity(g) => {
                if let Some((m, pt)) = term.body.and_then(|b| k.inst.masses[b.0]) {
                    out.push(Item::Force(pt, [0.0, -m * g]));
                }
            }
            LoadNum::Spring(a, b, stiff, rest) => {
                let (ra, rb) = (k.pos(a, self.p), k.pos(b, self.p));
                let d = [rb[0] - ra[0], rb[1] - ra[1]];
                let len = d[0].hypot(d[1]);
                if len > 0.0 {
                    let t = stiff * (len - rest);
                    let e = [d[0] / len, d[1] / len];
                    out.push(Item::Force(a, [t * e[0], t * e[1]]));
                    out.push(Item::Force(b, [-t * e[0], -t * e[1]]));
                }
            }
            LoadNum::Torsion(a, b, stiff, rest) => {
                let rel = k.angle(b, self.p) - a.map_or(0.0, |a| k.angle(a, self.p));
                let m = -stiff * (rel - rest);
                out.push(Item::Couple(b, m));
                if let Some(a) = a {
                    out.push(Item::Couple(a, -m));
                }
            }
            LoadNum::Tether(pt, anchor, t) => {
                let r = k.pos(pt, self.p);
                let d = [anchor[0] - r[0], anchor[1] - r[1]];
                let len = d[0].hypot(d[1]);
                if len > 0.0 {
                    out.push(Item::Force(pt, [s * t * d[0] / len, s * t * d[1] / len]));
                }
            }
        }
        out
    }
}

/// What a load applies to a body.
enum Item {
    Force(PointId, [f64; 2]),
    Couple(BodyId, f64),
}

/// The unit normal of a curve y = f(x) at a point: (−f', 1)/√(1 + f'²).
fn curve_normal(model: &Model, joint: usize, params: &[f64], x: f64) -> [f64; 2] {
    let fp = model.curve_f(joint, params, Dual64::new(x, 1.0)).eps;
    let n = (1.0 + fp * fp).sqrt();
    [-fp / n, 1.0 / n]
}

/// Runs the cross-check at an equilibrium. `condition` is the condition number of the system
/// virtual work solved: the tolerance is widened to 1000·ε·condition where that is larger.
///
/// # Errors
/// None at present; the `Result` leaves room for failures of the free-body solve.
pub fn cross_check(
    model: &Model,
    k: &Kinematics,
    ev: &Evaluation,
    unknowns: &IndexMap<String, f64>,
    by_virtual_work: &[(usize, &'static str, f64)],
    condition: f64,
) -> Result<CrossCheck, Error> {
    let p = &ev.p;
    let inst = k.inst;
    let mut rows = Vec::with_capacity(model.bodies.len());
    let mut neq = 0;
    for b in &model.bodies {
        rows.push(neq);
        neq += b.dim();
    }
    let fb = Fb { k, p, rows };
    let l = inst.length_scale;
    // columns
    let mut cols: Vec<Col> = Vec::new();
    let mut colvecs: Vec<Vec<f64>> = Vec::new();
    for (j, jn) in inst.joints.iter().enumerate() {
        let mut push = |c: Col, v: Vec<f64>| {
            cols.push(c);
            colvecs.push(v);
        };
        match *jn {
            JointNum::Pivot(pt, _) => {
                for (comp, f) in [("x", [1.0, 0.0]), ("y", [0.0, 1.0])] {
                    let mut v = vec![0.0; neq];
                    fb.force(&mut v, pt, f);
                    push(Col::Reaction(j, comp), v);
                }
            }
            JointNum::Pin(a, b) => {
                for (comp, f) in [("x", [1.0, 0.0]), ("y", [0.0, 1.0])] {
                    let mut v = vec![0.0; neq];
                    fb.force(&mut v, a, f);
                    fb.force(&mut v, b, [-f[0], -f[1]]);
                    push(Col::Reaction(j, comp), v);
                }
            }
            JointNum::Slider(pt, _, d, lock) => {
                let mut v = vec![0.0; neq];
                fb.force(&mut v, pt, [-d[1], d[0]]);
                push(Col::Reaction(j, "normal"), v);
                if lock.is_some() {
                    let mut v = vec![0.0; neq];
                    if let Some(b) = model.points[pt.0].body {
                        fb.couple(&mut v, b, 1.0);
                    }
                    push(Col::Reaction(j, "moment"), v);
                }
            }
            JointNum::Link(a, b, _) => {
                let (ra, rb) = (k.pos(a, p), k.pos(b, p));
                let d = [rb[0] - ra[0], rb[1] - ra[1]];
                let len = d[0].hypot(d[1]).max(f64::MIN_POSITIVE);
                let e = [d[0] / len, d[1] / len];
                let mut v = vec![0.0; neq];
                fb.force(&mut v, a, e);
                fb.force(&mut v, b, [-e[0], -e[1]]);
                push(Col::Reaction(j, "axial"), v);
            }
            JointNum::Curve(pt) => {
                let r = k.pos(pt, p);
                let n = curve_normal(model, j, &inst.params, r[0]);
                let mut v = vec![0.0; neq];
                fb.force(&mut v, pt, n);
                push(Col::Reaction(j, "normal"), v);
            }
        }
    }
    let terms = virtual_work::terms(k);
    let nu = model.magnitude_loads.len();
    for i in 0..nu {
        let mut v = vec![0.0; neq];
        for t in terms
            .iter()
            .filter(|t| model.loads[t.load].unknown == Some(i))
        {
            fb.load(&mut v, t, 1.0);
        }
        cols.push(Col::Magnitude(i));
        colvecs.push(v);
    }
    // known loads (unknown magnitudes enter as columns)
    let mut rhs = vec![0.0; neq];
    let mut force_scale: f64 = 0.0;
    for t in &terms {
        let mut v = vec![0.0; neq];
        match model.loads[t.load].unknown {
            Some(i) => {
                fb.load(&mut v, t, ev.u[i]);
            }
            None => {
                fb.load(&mut v, t, 1.0);
                for (r, x) in v.iter().enumerate() {
                    rhs[r] -= x;
                }
            }
        }
        for (b, body) in model.bodies.iter().enumerate() {
            let r = fb.rows[b];
            force_scale = force_scale.max(v[r].hypot(v[r + 1]));
            if body.kind != BodyKind::Particle {
                force_scale = force_scale.max(v[r + 2].abs() / l);
            }
        }
    }
    if force_scale == 0.0 {
        force_scale = 1.0;
    }
    // scaled least squares: moment rows / L, moment columns / L
    let nc = cols.len();
    let mut m = DMatrix::zeros(neq, nc);
    let row_w: Vec<f64> = (0..neq)
        .map(|r| {
            let is_moment = model
                .bodies
                .iter()
                .enumerate()
                .any(|(b, body)| body.kind != BodyKind::Particle && fb.rows[b] + 2 == r);
            if is_moment {
                1.0 / l
            } else {
                1.0
            }
        })
        .collect();
    let col_w: Vec<f64> = cols
        .iter()
        .map(|c| match c {
            Col::Reaction(_, "moment") => l,
            _ => 1.0,
        })
        .collect();
    for (c, v) in colvecs.iter().enumerate() {
        for r in 0..neq {
            m[(r, c)] = v[r] * row_w[r] * col_w[c];
        }
    }
    let b = DVector::from_iterator(neq, rhs.iter().enumerate().map(|(r, v)| v * row_w[r]));
    let Some(svd) = crate::scalar::svd(m.clone(), true, true) else {
        return Err(Error::new(
            crate::ErrorKind::Singular,
            "",
            "the free-body equations are not finite at this configuration (a zero-length link or spring?)",
        ));
    };
    let smax = svd.singular_values.iter().fold(0.0f64, |a, &b| a.max(b));
    let tol = RANK_TOL * smax.max(f64::MIN_POSITIVE);
    let x_scaled = svd.solve(&b, tol).unwrap_or_else(|_| DVector::zeros(nc));
    let x: Vec<f64> = x_scaled.iter().zip(&col_w).map(|(v, w)| v * w).collect();
    // null space: right singular vectors with tiny singular values (and the missing ones when
    // there are more columns than rows)
    let mut undetermined = vec![false; nc];
    if let Some(vt) = &svd.v_t {
        for (i, s) in svd.singular_values.iter().enumerate() {
            if *s <= tol {
                for c in 0..nc {
                    if vt[(i, c)].abs() > 1e-8 {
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
                if proj[(c, c)] > 1e-12 {
                    undetermined[c] = true;
                }
            }
        }
    }
    // residual per body
    let mut total = rhs.iter().map(|v| -v).collect::<Vec<f64>>();
    for (c, v) in colvecs.iter().enumerate() {
        for r in 0..neq {
            total[r] += v[r] * x[c];
        }
    }
    let mut bodies = IndexMap::new();
    let mut max_disc: f64 = 0.0;
    for (bi, body) in model.bodies.iter().enumerate() {
        let r = fb.rows[bi];
        let mom = if body.kind == BodyKind::Particle {
            0.0
        } else {
            total[r + 2]
        };
        let rel = total[r].hypot(total[r + 1]).max(mom.abs() / l) / force_scale;
        max_disc = max_disc.max(rel);
        bodies.insert(
            body.name.clone(),
            BodyResidual {
                fx: total[r],
                fy: total[r + 1],
                moment: mom,
                relative: rel,
            },
        );
    }
    // unknowns
    let mut ucheck = IndexMap::new();
    for (c, col) in cols.iter().enumerate() {
        if let Col::Magnitude(i) = col {
            let li = model.magnitude_loads[*i];
            let name = &model.loads[li].name;
            let vw = unknowns.get(name).copied().unwrap_or(ev.u[*i]);
            let ne = (!undetermined[c]).then_some(x[c]);
            let disc = match ne {
                Some(v) => (v - vw).abs() / v.abs().max(vw.abs()).max(force_scale),
                None => 0.0,
            };
            max_disc = max_disc.max(disc);
            ucheck.insert(
                name.clone(),
                UnknownCheck {
                    virtual_work: vw,
                    newton_euler: ne,
                    relative_discrepancy: disc,
                },
            );
        }
    }
    // reactions by virtual work: μ_c = −g · J⁻¹ e_c for each independent constraint row
    let vw = by_virtual_work;
    let mut reactions = IndexMap::new();
    let mut indeterminate = Vec::new();
    for (j, jd) in model.joints.iter().enumerate() {
        let comps: Vec<(usize, &'static str)> = cols
            .iter()
            .enumerate()
            .filter_map(|(c, col)| match col {
                Col::Reaction(jj, comp) if *jj == j => Some((c, *comp)),
                _ => None,
            })
            .collect();
        let determined = comps.iter().all(|(c, _)| !undetermined[*c]);
        for (c, comp) in &comps {
            if undetermined[*c] {
                indeterminate.push(format!("{}.{comp}", jd.name));
            }
        }
        let val = |name: &str| comps.iter().find(|(_, n)| *n == name).map(|(c, _)| x[*c]);
        let (pt, first_body) = joint_point(model, &inst.joints[j]);
        let at = k.pos(pt, p);
        let other = match inst.joints[j] {
            JointNum::Pin(_, b) => Some(b),
            JointNum::Link(a, b, _) if model.points[a.0].body.is_some() => Some(b),
            _ => None,
        };
        let (second, second_point) =
            match other.and_then(|o| model.points[o.0].body.map(|b| (o, b))) {
                Some((o, b)) => (Some(model.bodies[b.0].name.clone()), Some(k.pos(o, p))),
                None => (None, None),
            };
        let (fx, fy, moment, normal, axial, kind) = match inst.joints[j] {
            JointNum::Pivot(..) => (
                val("x").unwrap_or(0.0),
                val("y").unwrap_or(0.0),
                None,
                None,
                None,
                "pivot",
            ),
            JointNum::Pin(..) => (
                val("x").unwrap_or(0.0),
                val("y").unwrap_or(0.0),
                None,
                None,
                None,
                "pin",
            ),
            JointNum::Slider(_, _, d, _) => {
                let nv = val("normal").unwrap_or(0.0);
                (
                    -d[1] * nv,
                    d[0] * nv,
                    val("moment"),
                    Some(nv),
                    None,
                    "slider",
                )
            }
            JointNum::Link(a, b, _) => {
                let t = val("axial").unwrap_or(0.0);
                let (ra, rb) = (k.pos(a, p), k.pos(b, p));
                let d = [rb[0] - ra[0], rb[1] - ra[1]];
                let len = d[0].hypot(d[1]).max(f64::MIN_POSITIVE);
                // on the first point's body (if it is ground, on the second's: opposite sign)
                let s = if model.points[a.0].body.is_some() {
                    1.0
                } else {
                    -1.0
                };
                (
                    s * t * d[0] / len,
                    s * t * d[1] / len,
                    None,
                    None,
                    Some(t),
                    "link",
                )
            }
            JointNum::Curve(ptc) => {
                let nv = val("normal").unwrap_or(0.0);
                let r = k.pos(ptc, p);
                let n = curve_normal(model, j, &inst.params, r[0]);
                (n[0] * nv, n[1] * nv, None, Some(nv), None, "curve")
            }
        };
        // round-off below 1e-13 of the problem's scale is shown as zero
        let clean = |v: f64, scale: f64| if v.abs() < 1e-13 * scale { 0.0 } else { v };
        let (fx, fy) = (clean(fx, force_scale), clean(fy, force_scale));
        let moment = moment.map(|m| clean(m, force_scale * l));
        let normal = normal.map(|v| clean(v, force_scale));
        let axial = axial.map(|v| clean(v, force_scale));
        let mut by_vw = IndexMap::new();
        let mut disc: f64 = 0.0;
        for (comp, v) in vw
            .iter()
            .filter(|(jj, _, _)| *jj == j)
            .map(|(_, c, v)| (c, v))
        {
            let sc = if *comp == "moment" {
                force_scale * l
            } else {
                force_scale
            };
            by_vw.insert(comp.to_string(), clean(*v, sc));
            if determined {
                if let Some(ne) = val(comp) {
                    let scale = if *comp == "moment" {
                        force_scale * l
                    } else {
                        force_scale
                    };
                    disc = disc.max((ne - v).abs() / ne.abs().max(v.abs()).max(scale));
                }
            }
        }
        if determined {
            max_disc = max_disc.max(disc);
        }
        reactions.insert(
            jd.name.clone(),
            Reaction {
                kind: kind.to_string(),
                on: first_body.map_or("ground".to_string(), |b| model.bodies[b.0].name.clone()),
                fx,
                fy,
                magnitude: fx.hypot(fy),
                moment,
                normal,
                axial,
                point: at,
                second,
                second_point,
                determined,
                by_virtual_work: by_vw,
                relative_discrepancy: disc,
            },
        );
    }
    let two_force_members = two_force(model, k, &terms, &reactions, p);
    let mut applied = Vec::new();
    for t in &terms {
        let s = model.loads[t.load].unknown.map_or(1.0, |i| ev.u[i]);
        for item in fb.load_items(t, s) {
            let (body, point, force, moment) = match item {
                Item::Force(pt, f) => match model.points[pt.0].body {
                    Some(b) => (b, Some(k.pos(pt, p)), f, 0.0),
                    None => continue,
                },
                Item::Couple(b, m) => (b, None, [0.0, 0.0], m),
            };
            applied.push(Applied {
                load: t.label.clone(),
                body: model.bodies[body.0].name.clone(),
                point,
                force,
                moment,
            });
        }
    }
    // near a singular position round-off is amplified by the condition number: the check can
    // only ask for the accuracy the conditioning allows
    let tolerance = model.cross_check_tolerance.max(if condition.is_finite() {
        1e3 * f64::EPSILON * condition
    } else {
        0.0
    });
    Ok(CrossCheck {
        agrees: max_disc <= tolerance,
        tolerance,
        max_relative_discrepancy: max_disc,
        unknowns: ucheck,
        reactions,
        bodies,
        indeterminate,
        two_force_members,
        force_scale,
        applied,
    })
}

/// The body point of a joint and the body the reported reaction acts on.
fn joint_point(model: &Model, j: &JointNum) -> (PointId, Option<BodyId>) {
    let pt = match *j {
        JointNum::Pivot(pt, _)
        | JointNum::Slider(pt, ..)
        | JointNum::Curve(pt)
        | JointNum::Pin(pt, _) => pt,
        JointNum::Link(a, b, _) => {
            if model.points[a.0].body.is_some() {
                a
            } else {
                b
            }
        }
    };
    (pt, model.points[pt.0].body)
}

/// Bodies without mass or loads of their own, held by exactly two joints at two distinct points,
/// with no couple from a joint: they carry a force along the line between the two points.
/// Returns body name → axial force (tension positive).
fn two_force(
    model: &Model,
    k: &Kinematics,
    terms: &[virtual_work::Term],
    reactions: &IndexMap<String, Reaction>,
    p: &[f64],
) -> IndexMap<String, f64> {
    let mut out = IndexMap::new();
    for (bi, body) in model.bodies.iter().enumerate() {
        let b = BodyId(bi);
        if body.kind == BodyKind::Particle || k.inst.masses[bi].is_some_and(|(m, _)| m != 0.0) {
            continue;
        }
        let loaded = terms.iter().any(|t| match k.inst.loads[t.load] {
            LoadNum::Force(pt, _) | LoadNum::Tether(pt, _, _) => model.points[pt.0].body == Some(b),
            LoadNum::Couple(bb, _) => bb == b,
            LoadNum::Torsion(a, bb, _, _) => bb == b || a == Some(b),
            LoadNum::Spring(a, c, _, _) => {
                model.points[a.0].body == Some(b) || model.points[c.0].body == Some(b)
            }
            LoadNum::Gravity(_) => false,
        });
        if loaded {
            continue;
        }
        let mut ends = Vec::new();
        let mut ok = true;
        for (j, jn) in k.inst.joints.iter().enumerate() {
            let pts: Vec<PointId> = match *jn {
                JointNum::Pivot(pt, _) => vec![pt],
                JointNum::Pin(a, c) => vec![a, c],
                JointNum::Slider(pt, _, _, lock) => {
                    if lock.is_some() && model.points[pt.0].body == Some(b) {
                        ok = false;
                    }
                    vec![pt]
                }
                JointNum::Link(a, c, _) => vec![a, c],
                JointNum::Curve(pt) => vec![pt],
            };
            for pt in pts {
                if model.points[pt.0].body == Some(b) {
                    ends.push((j, pt));
                }
            }
        }
        if !ok || ends.len() != 2 {
            continue;
        }
        let (ra, rb) = (k.pos(ends[0].1, p), k.pos(ends[1].1, p));
        let d = [rb[0] - ra[0], rb[1] - ra[1]];
        let len = d[0].hypot(d[1]);
        if len == 0.0 {
            continue;
        }
        // force on the body at its first end, from that joint's reaction
        let (j0, pt0) = ends[0];
        let jd = &model.joints[j0];
        let Some(r) = reactions.get(&jd.name) else {
            continue;
        };
        let sign = match k.inst.joints[j0] {
            JointNum::Pin(a, _) if a == pt0 => 1.0,
            JointNum::Pin(..) => -1.0,
            _ => 1.0,
        };
        let f = [sign * r.fx, sign * r.fy];
        // in tension the joint pulls the body's end outward, away from the other end
        let axial = -(f[0] * d[0] + f[1] * d[1]) / len;
        out.insert(body.name.clone(), axial);
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::virtual_work::FLIP_TERM;
    use crate::Problem;

    fn solve_with_flip(text: &str, load: &str) -> crate::Solution {
        let p = Problem::from_json(text).unwrap();
        let i = p.model().load_index(load).unwrap();
        FLIP_TERM.with(|f| f.set(Some(i)));
        let s = p.solve();
        FLIP_TERM.with(|f| f.set(None));
        s.unwrap()
    }

    #[test]
    fn a_flipped_virtual_work_term_is_caught_by_the_cross_check() {
        let cart = include_str!("../problems/tethered_cart.json");
        let honest = Problem::from_json(cart).unwrap().solve().unwrap();
        assert!(honest.cross_check.agrees);
        // flip the sign of F's term: virtual work now says R = −F/(2 tan θ)
        let broken = solve_with_flip(cart, "F");
        assert!((broken.unknowns["R"] + 86.60254037844388).abs() < 1e-9);
        assert!(!broken.cross_check.agrees, "the check must fail");
        assert!(broken.cross_check.max_relative_discrepancy > 0.5);
        // for an unknown configuration the broken term moves the equilibrium: the free bodies
        // no longer balance
        let rod = include_str!("../problems/rod_pivot.json");
        let broken = solve_with_flip(rod, "W");
        assert!(!broken.cross_check.agrees);
        assert!(broken.cross_check.bodies["rod"].relative > 1e-3);
    }
}
