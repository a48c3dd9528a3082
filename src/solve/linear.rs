//! Only load magnitudes unknown: Q is affine in them, Q = Q0 + A u, so one linear solve, with
//! a conditioning test relative to the problem's scale (a toggle position makes A singular).

use super::{NEAR_SINGULAR, SINGULAR};
use crate::equilibrium::{Equilibrium, Evaluation};
use crate::error::{quoted_list, Error, ErrorKind};
use crate::fmt::fmt_num;
use crate::solution::{Method, SolverReport};
use crate::tolerances::{COLLINEAR, EVALUATION_TOL, NULL_LOAD, STILL_POINT};
use nalgebra::{DMatrix, DVector};

pub(super) fn solve_linear(
    eq: &Equilibrium,
    warnings: &mut Vec<String>,
) -> Result<(Evaluation, SolverReport), Error> {
    let model = eq.k.model;
    let n = eq.k.coords.len();
    let nu = eq.nu();
    // Q0: the known terms; A: each unknown's unit term
    let z_ones: Vec<f64> = {
        let mut z = eq.z0();
        for &(zi, _) in &eq.z_mags {
            z[zi] = 1.0;
        }
        z
    };
    let ev1 = eq.evaluate(&z_ones, &eq.assembly.p)?;
    let mut q0 = vec![0.0; n];
    let mut a = DMatrix::zeros(n, nu);
    for (t, term) in eq.terms.iter().enumerate() {
        match model.load(term.load).unknown {
            Some(i) => {
                for j in 0..n {
                    a[(j, i)] += ev1.table[t][j];
                }
            }
            None => {
                for (q, v) in q0.iter_mut().zip(&ev1.table[t]) {
                    *q += v;
                }
            }
        }
    }
    let l = eq.k.inst.length_scale;
    if nu == 0 {
        // nothing unknown: report Q and whether it vanishes
        let ev = eq.evaluate(&eq.z0(), &eq.assembly.p)?;
        let rel = eq.relative(&ev);
        let ok = rel <= model.tolerance.max(EVALUATION_TOL);
        if !ok {
            return Err(Error::new(
                ErrorKind::NoEquilibrium,
                "",
                format!(
                    "the mechanism is not in equilibrium at the given coordinates: {}",
                    ev.forces
                        .iter()
                        .zip(&model.coords)
                        .map(|(q, c)| format!("Q_{} = {}", c.name, fmt_num(*q)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .hint("list the load magnitudes or coordinates to find in \"unknowns\""));
        }
        let report = SolverReport {
            method: Method::Evaluation,
            iterations: 0,
            residual: eq.residual_norm(&ev),
            relative_residual: rel,
            tolerance: model.tolerance,
            stopping_reason:
                "nothing unknown: the generalized forces vanish at the given coordinates"
                    .to_string(),
            history: vec![],
            condition_number: 1.0,
            error_estimate: None,
        };
        return Ok((ev, report));
    }
    // scaled system, dimensionless: rows by w_j (moments), each unknown's column by the work of
    // its unit magnitude over a typical displacement (a unit force moving through L; a unit
    // couple turning through a radian)
    let mut s = DMatrix::zeros(n, nu);
    for i in 0..nu {
        let unit = if model
            .load(model.magnitude_loads[i])
            .kind
            .magnitude_is_moment()
        {
            1.0
        } else {
            l
        };
        for j in 0..n {
            s[(j, i)] = a[(j, i)] * eq.weight(j) / unit;
        }
    }
    let Some((smin, smax)) = singular_extremes(&s) else {
        return Err(Error::new(
            ErrorKind::Singular,
            "unknowns",
            "the virtual work of the unknowns is not finite at this configuration (a zero-length link, spring or tether?)",
        ));
    };
    let sensitivity = if smin > 0.0 {
        1.0 / smin
    } else {
        f64::INFINITY
    };
    if sensitivity >= SINGULAR || sensitivity.is_nan() {
        return Err(singular_linear(eq, &ev1, &s));
    }
    let condition = (smax / smin).max(sensitivity);
    if condition > NEAR_SINGULAR {
        warnings.push(format!(
            "near a singular position: condition number {condition:.3e} (the unknowns are that many times as sensitive to the loads as at an ordinary position); the answer holds for the exact geometry, but small changes alter it greatly{}",
            super::near_collinear(eq, &ev1.p)
        ));
    }
    let rhs = DVector::from_iterator(n, q0.iter().map(|v| -v));
    let lu = a.clone().lu();
    let u = lu
        .solve(&rhs)
        .ok_or_else(|| singular_linear(eq, &ev1, &s))?;
    // only magnitudes are unknown: the configuration is ev1's, and so is ∂p/∂q
    debug_assert!(eq.z_coords.is_empty());
    let ev = eq.with_magnitudes(&ev1, u.as_slice());
    let rel = eq.relative(&ev);
    let report = SolverReport {
        method: Method::Linear,
        iterations: 0,
        residual: eq.residual_norm(&ev),
        relative_residual: rel,
        tolerance: model.tolerance,
        stopping_reason: "solved the linear system Q(u) = 0 for the unknown magnitudes".to_string(),
        history: vec![rel],
        condition_number: condition,
        error_estimate: None,
    };
    Ok((ev, report))
}

/// The smallest and largest singular values of the scaled system `s`: |s| itself for one
/// unknown (the lecture problems: no SVD), by the SVD for more; `None` when it is not finite.
fn singular_extremes(s: &DMatrix<f64>) -> Option<(f64, f64)> {
    if s.nrows() == 1 && s.ncols() == 1 {
        let v = s[(0, 0)].abs();
        return v.is_finite().then_some((v, v));
    }
    let svd = crate::scalar::svd(s.clone(), false, false)?;
    let sv = &svd.singular_values;
    let smin = sv.iter().fold(f64::INFINITY, |x, &y| x.min(y));
    let smax = sv.iter().fold(0.0f64, |x, &y| x.max(y));
    Some((smin, smax))
}

/// The error of a singular system `s` (scaled): the unknowns in its null direction named.
fn singular_linear(eq: &Equilibrium, ev: &Evaluation, s: &DMatrix<f64>) -> Error {
    let model = eq.k.model;
    // the unknowns in the null direction
    let mut involved = Vec::new();
    let svd = crate::scalar::svd(s.clone(), false, true);
    if let Some((svd, vt)) = svd.as_ref().and_then(|d| Some((d, d.v_t.as_ref()?))) {
        let (i, _) = crate::kinematics::smallest_singular(&svd.singular_values);
        for (m, v) in vt.row(i).iter().enumerate() {
            if v.abs() > NULL_LOAD {
                involved.push(model.load(model.magnitude_loads[m]).name.clone());
            }
        }
    }
    let points: Vec<String> = involved
        .iter()
        .filter_map(|name| {
            let li = model.load_index(name)?;
            let pt = model.loads[li].kind.point()?;
            let still: f64 = ev
                .dpdq
                .iter()
                .map(|c| {
                    let v = eq.k.layout().velocity(pt, &ev.p, c);
                    v[0].hypot(v[1])
                })
                .fold(0.0, f64::max);
            Some(if still < STILL_POINT * eq.k.inst.length_scale {
                format!(
                    "{} does not move at all in any admissible virtual displacement",
                    model.point(pt).label
                )
            } else {
                format!(
                    "{} moves only at right angles to {name}",
                    model.point(pt).label
                )
            })
        })
        .collect();
    let what = quoted_list(involved.iter().map(String::as_str));
    let lines = crate::kinematics::collinear_joints(&eq.k, &ev.p, COLLINEAR);
    let mut e = Error::new(
        ErrorKind::Singular,
        "unknowns",
        format!(
            "no finite {what} holds the mechanism here: the unknown does no virtual work in any admissible displacement, so the equilibrium equations do not determine it (a toggle or dead-centre position)"
        ),
    );
    if !lines.is_empty() {
        e.message = format!(
            "the linkage is at its toggle position: {} {} collinear; {}",
            lines.join("; "),
            if lines.len() == 1 { "are" } else { "are each" },
            e.message
        );
    }
    for p in points {
        e = e.hint(p);
    }
    e.hint("move the mechanism away from this position (change the coordinates), or choose another unknown")
}
