//! Finding the equilibrium: Q(q, u) = 0.
//!
//! - Only load magnitudes unknown: Q is affine in them, Q = Q0 + A u; one linear solve, with a
//!   conditioning test relative to the problem's scale (a toggle position makes A singular).
//! - Coordinates unknown (with or without magnitudes): Newton's method through argmin
//!   ([`crate::solver::DampedNewton`]) with the exact Jacobian ∂Q/∂z. The Jacobian includes how
//!   the virtual displacements change with the configuration (∂²r/∂q²): the position analysis
//!   is differentiated through one Newton step in dual numbers, then ∂p/∂q is solved in dual
//!   numbers too.

mod linear;
mod newton;
mod search;
mod stability;

pub(crate) use search::all_equilibria;

use crate::equilibrium::{Equilibrium, Evaluation};
use crate::error::Error;
use crate::fmt::fmt_num;
use crate::model::{Model, UnknownTarget};
use crate::solution::{
    Displacement, Dof, GeneralizedForce, Pose, Solution, SolverReport, StabilityKind,
};
use crate::virtual_work;
use indexmap::IndexMap;

use crate::tolerances::{AMPLIFICATION, NEAR_COLLINEAR};
pub(crate) use crate::tolerances::{NEAR_SINGULAR, SINGULAR};

/// Values that are probably not what the file meant: a parameter outside its declared range,
/// and a known angle coordinate beyond a full turn (radians are the unit; `30` is 30 rad).
fn input_warnings(model: &Model, params: &[f64], q: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    // a parameter that gives an angle coordinate its value (`"value": "theta"`) is an angle
    let is_angle_param = |i: usize| {
        model
            .coords
            .iter()
            .any(|c| c.is_angle() && matches!(c.value, Some(crate::expr::Expr::Var(s)) if s == i))
    };
    for (i, p) in model.params.iter().enumerate() {
        let Some([lo, hi]) = &p.range else {
            continue;
        };
        let (Ok(lo), Ok(hi)) = (lo.eval(&params[..i]), hi.eval(&params[..i])) else {
            continue;
        };
        let (lo, hi) = (lo.min(hi), lo.max(hi));
        let v = params[i];
        let slack = 1e-12 * lo.abs().max(hi.abs());
        if v < lo - slack || v > hi + slack {
            let mut w = format!(
                "parameter \"{}\" = {} lies outside its declared range [{}, {}]",
                p.name,
                fmt_num(v),
                fmt_num(lo),
                fmt_num(hi)
            );
            let in_degrees = v.to_radians();
            if is_angle_param(i) && in_degrees >= lo - slack && in_degrees <= hi + slack {
                w.push_str(&format!(
                    "; angles are in radians: for {} degrees write \"{} deg\"",
                    fmt_num(v),
                    fmt_num(v)
                ));
            }
            out.push(w);
        }
    }
    for (c, v) in model.coords.iter().zip(q) {
        if c.is_angle() && !c.unknown && v.abs() > 2.0 * std::f64::consts::PI {
            out.push(format!(
                "the angle \"{}\" is {} rad ({}°), more than a full turn; angles are in radians: for {} degrees write \"{} deg\"",
                c.name,
                fmt_num(*v),
                fmt_num(v.to_degrees()),
                fmt_num(*v),
                fmt_num(*v)
            ));
        }
    }
    out
}

/// "; O, B and C are nearly collinear" where joints line up near a toggle, else nothing.
fn near_collinear(eq: &Equilibrium, p: &[f64]) -> String {
    let lines = crate::kinematics::collinear_joints(&eq.k, p, NEAR_COLLINEAR);
    if lines.is_empty() {
        String::new()
    } else {
        format!(
            "; {} {} nearly collinear (a toggle position)",
            lines.join("; "),
            if lines.len() == 1 { "are" } else { "are each" }
        )
    }
}

/// A warning when the unknown magnitudes are more than [`AMPLIFICATION`] times the applied
/// loads (each measured as Σ |f| + Σ |M|/L of what it applies): a reaction far larger than the
/// loads means a position near a toggle, where small changes alter it greatly.
fn amplification_warning(eq: &Equilibrium, ev: &Evaluation) -> Option<String> {
    let model = eq.k.model;
    let size = |t: &virtual_work::Term, s: f64| eq.load_size_of(t, &ev.p, s);
    let known: f64 = eq
        .terms
        .iter()
        .filter(|t| model.load(t.load).unknown.is_none())
        .map(|t| size(t, 1.0))
        .sum();
    if known <= 0.0 {
        return None;
    }
    let (name, worst) = eq
        .terms
        .iter()
        .filter_map(|t| model.load(t.load).unknown.map(|i| (t, ev.u[i])))
        .map(|(t, u)| (t.label.clone(), size(t, u) / known))
        .fold(
            (String::new(), 0.0f64),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    (worst > AMPLIFICATION).then(|| {
        format!(
            "{name} is {} times the applied loads: the mechanism is near a singular (toggle) position, where the answer holds for the exact geometry but small changes alter it greatly{}",
            fmt_num(worst),
            near_collinear(eq, &ev.p)
        )
    })
}

/// Solves the problem at the parameter values `params`.
///
/// # Errors
/// Any input, counting, assembly, singularity or convergence failure, typed by [`ErrorKind`].
pub(crate) fn solve(model: &Model, params: &[f64]) -> Result<Solution, Error> {
    solve_with(model, params, &Search::default())
}

/// How hard Newton tries for unknown configurations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    /// Whether the maximal-coordinate run and continuation follow a failed Newton run.
    pub(crate) fallbacks: bool,
    /// When to stop, whatever the progress.
    pub(crate) deadline: std::time::Instant,
}

impl Default for Search {
    fn default() -> Self {
        Search {
            fallbacks: true,
            deadline: std::time::Instant::now() + newton::TIME_LIMIT,
        }
    }
}

/// [`solve`] with the effort given by `search`.
///
/// # Errors
/// As [`solve`].
pub(crate) fn solve_with(
    model: &Model,
    params: &[f64],
    search: &Search,
) -> Result<Solution, Error> {
    let inst = model.instantiate(params)?;
    let eq = Equilibrium::new(model, &inst)?;
    let (ev, report, warnings) = equilibrium_with(&eq, search)?;
    finish(model, &eq, ev, report, warnings)
}

/// Finds the equilibrium of a set-up problem: the evaluation there, how it was found, and the
/// warnings (near-singular positions). No cross-check, no report: the fast path the checker uses.
///
/// # Errors
/// As [`solve`].
pub(crate) fn equilibrium(
    eq: &Equilibrium,
) -> Result<(Evaluation, SolverReport, Vec<String>), Error> {
    equilibrium_with(eq, &Search::default())
}

/// [`equilibrium`] with the effort given by `search`.
///
/// # Errors
/// As [`solve`].
pub(crate) fn equilibrium_with(
    eq: &Equilibrium,
    search: &Search,
) -> Result<(Evaluation, SolverReport, Vec<String>), Error> {
    let mut warnings = Vec::new();
    let (ev, report) = if eq.z_coords.is_empty() {
        linear::solve_linear(eq, &mut warnings)?
    } else {
        let (ev, report) = newton::solve_newton(eq, search)?;
        if report.condition_number > NEAR_SINGULAR {
            warnings.push(format!(
                "the Jacobian of the generalized forces is nearly singular here (condition number {:.3e}): a nearly neutral equilibrium or a position near a singular one; the answer is sensitive to the loads",
                report.condition_number
            ));
        }
        (ev, report)
    };
    // the conditioning warning, where given, already says how sensitive the answer is
    if report.condition_number <= NEAR_SINGULAR {
        if let Some(w) = amplification_warning(eq, &ev) {
            warnings.push(w);
        }
    }
    if eq.loads_do_no_work(&ev) {
        warnings.push("no load does work in any virtual displacement here: every loaded point is at a dead point of its motion, so the generalized forces vanish whatever the loads (their scale vanishes too, and convergence is judged against the size of the loads instead)".to_string());
    }
    Ok((ev, report, warnings))
}

fn finish(
    model: &Model,
    eq: &Equilibrium,
    ev: Evaluation,
    report: SolverReport,
    mut warnings: Vec<String>,
) -> Result<Solution, Error> {
    let k = &eq.k;
    warnings.extend(input_warnings(model, &k.inst.params, &ev.q));
    let coord_names: Vec<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let unknowns: IndexMap<String, f64> = model
        .unknowns
        .iter()
        .map(|(n, _)| n.clone())
        .zip(ev.unknown_values(model))
        .collect();
    let mut slack_tethers = Vec::new();
    for (name, t) in &model.unknowns {
        if let UnknownTarget::Load(l) = *t {
            if model.load(l).kind.pulls_only() {
                let v = unknowns[name];
                if v < 0.0 {
                    slack_tethers.push(name.clone());
                    warnings.push(format!(
                        "the tether \"{name}\" would have to push (tension {}): a tether goes slack, so the equilibrium as posed does not exist",
                        fmt_num(v)
                    ));
                }
            }
        }
    }
    let coordinates: IndexMap<String, f64> = model
        .coords
        .iter()
        .zip(&ev.q)
        .map(|(c, v)| (c.name.clone(), *v))
        .collect();
    // coefficients of the unknown magnitudes: their terms per unit magnitude
    let mut generalized_forces = IndexMap::new();
    for (j, name) in coord_names.iter().enumerate() {
        let mut terms_map = IndexMap::new();
        let mut coefficients = IndexMap::new();
        for (t, term) in eq.terms.iter().enumerate() {
            *terms_map.entry(term.label.clone()).or_insert(0.0) += ev.table[t][j];
            if let Some(i) = model.load(term.load).unknown {
                let u = ev.u[i];
                let c = if u != 0.0 {
                    ev.table[t][j] / u
                } else {
                    // recompute the unit term
                    let mut unit = vec![0.0; eq.nu()];
                    unit[i] = 1.0;
                    let g = virtual_work::term_force(k, term, &ev.p, &unit);
                    g.iter().zip(&ev.dpdq[j]).map(|(a, b)| a * b).sum()
                };
                coefficients.insert(term.label.clone(), c);
            }
        }
        generalized_forces.insert(
            name.to_string(),
            GeneralizedForce {
                value: ev.forces[j],
                scale: ev.scales[j],
                terms: terms_map,
                coefficients,
            },
        );
    }
    let virtual_displacements = displacements(eq, &ev, &coord_names);
    let scale = eq.scale(&ev);
    let stab = stability::stability(eq, &ev, scale);
    if stab.kind == StabilityKind::Unstable && !eq.z_coords.is_empty() {
        warnings.push("this equilibrium is unstable (the reduced stiffness has a negative eigenvalue); another guess may lead to a stable one".to_string());
    }
    let poses = model
        .bodies
        .iter()
        .map(|b| {
            let o = b.offset;
            (
                b.name.clone(),
                Pose {
                    x: ev.p[o],
                    y: ev.p[o + 1],
                    angle: if b.dim() == 3 { ev.p[o + 2] } else { 0.0 },
                },
            )
        })
        .collect();
    let dof = Dof {
        count: eq.assembly.dof,
        grubler: eq.assembly.grubler,
        redundant: eq
            .assembly
            .redundant
            .iter()
            .map(|&r| {
                let c = &k.constraints[r];
                format!("{}.{}", model.joint(c.joint).name, c.component.name())
            })
            .collect(),
    };
    let cross_check = crate::newton_euler::cross_check(
        model,
        k,
        &ev,
        &unknowns,
        &eq.released_reactions(&ev),
        report.condition_number,
    )?;
    Ok(Solution {
        title: model.title.clone(),
        parameters: model
            .params
            .iter()
            .zip(&k.inst.params)
            .map(|(p, v)| (p.name.clone(), *v))
            .collect(),
        unknowns,
        coordinates,
        generalized_forces,
        virtual_displacements,
        degrees_of_freedom: dof,
        solver: report,
        stability: stab,
        poses,
        warnings,
        slack_tethers,
        cross_check,
    })
}

/// The virtual-displacement table: for every term, where each load's virtual work is read
/// (its sites: a point's δx, δy; a body's δφ), per unit δq_j.
fn displacements(eq: &Equilibrium, ev: &Evaluation, coord_names: &[&str]) -> Vec<Displacement> {
    use crate::elements::load::Site;
    let k = &eq.k;
    let model = k.model;
    let g = k.layout();
    let mut out = Vec::new();
    for term in &eq.terms {
        for site in k.inst.load(term.load).sites(term.part, g) {
            let mut d = Displacement {
                load: term.label.clone(),
                point: String::new(),
                dx: IndexMap::new(),
                dy: IndexMap::new(),
                dphi: IndexMap::new(),
            };
            match site {
                Site::Point(pt) => {
                    d.point = model.point(pt).label.clone();
                    for (j, col) in ev.dpdq.iter().enumerate() {
                        let v = g.velocity(pt, &ev.p, col);
                        d.dx.insert(coord_names[j].to_string(), v[0]);
                        d.dy.insert(coord_names[j].to_string(), v[1]);
                    }
                }
                Site::Turn {
                    body,
                    against,
                    relative,
                } => {
                    let name = |b: crate::ids::BodyId| model.body(b).name.clone();
                    d.point = if relative {
                        format!(
                            "{} relative to {}",
                            name(body),
                            against.map_or("ground".to_string(), name)
                        )
                    } else {
                        name(body)
                    };
                    for (j, col) in ev.dpdq.iter().enumerate() {
                        let turn = |b| g.angle_col(b).map_or(0.0, |c| col[c]);
                        let w = turn(body) - against.map_or(0.0, turn);
                        d.dphi.insert(coord_names[j].to_string(), w);
                    }
                }
            }
            out.push(d);
        }
    }
    out
}
