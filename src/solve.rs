//! Finding the equilibrium: Q(q, u) = 0.
//!
//! - Only load magnitudes unknown: Q is affine in them, Q = Q0 + A u; one linear solve, with a
//!   conditioning test relative to the problem's scale (a toggle position makes A singular).
//! - Coordinates unknown (with or without magnitudes): Newton's method through argmin
//!   ([`crate::newton::DampedNewton`]) with the exact Jacobian ∂Q/∂z. The Jacobian includes how
//!   the virtual displacements change with the configuration (∂²r/∂q²): the position analysis
//!   is differentiated through one Newton step in dual numbers, then ∂p/∂q is solved in dual
//!   numbers too.

use crate::equilibrium::{Equilibrium, Evaluation};
use crate::error::{quoted_list, Error, ErrorKind};
use crate::fmt::fmt_num;
use crate::model::{Model, UnknownTarget};
use crate::newton::{DampedNewton, ScaledResidual};
use crate::solution::{
    Displacement, Dof, GeneralizedForce, Method, Pose, Solution, SolverReport, Stability,
    StabilityKind,
};
use crate::virtual_work;
use argmin::core::{CostFunction, Executor, Jacobian, Operator, State, TerminationReason};
use indexmap::IndexMap;
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;

/// Answers more sensitive than this to the loads are reported with a warning.
pub(crate) const NEAR_SINGULAR: f64 = 1e6;
/// Sensitivity beyond which no finite answer is reported.
pub(crate) const SINGULAR: f64 = 1e10;

/// Solves the problem at the parameter values `params`.
///
/// # Errors
/// Any input, counting, assembly, singularity or convergence failure, typed by [`ErrorKind`].
pub(crate) fn solve(model: &Model, params: &[f64]) -> Result<Solution, Error> {
    let inst = model.instantiate(params)?;
    let eq = Equilibrium::new(model, &inst)?;
    let (ev, report, warnings) = equilibrium(&eq)?;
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
    let mut warnings = Vec::new();
    let (ev, report) = if eq.z_coords.is_empty() {
        solve_linear(eq, &mut warnings)?
    } else {
        let (ev, report) = solve_newton(eq)?;
        if report.condition_number > NEAR_SINGULAR {
            warnings.push(format!(
                "the Jacobian of the generalized forces is nearly singular here (condition number {:.3e}): a nearly neutral equilibrium or a position near a singular one; the answer is sensitive to the loads",
                report.condition_number
            ));
        }
        (ev, report)
    };
    Ok((ev, report, warnings))
}

fn solve_linear(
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
    let ev1 = eq.evaluate(&z_ones)?;
    let mut q0 = vec![0.0; n];
    let mut a = DMatrix::zeros(n, nu);
    for (t, term) in eq.terms.iter().enumerate() {
        match model.loads[term.load].unknown {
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
        let ev = eq.evaluate(&eq.z0())?;
        let rel = eq.relative(&ev);
        let ok = rel <= model.tolerance.max(1e-9);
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
        };
        return Ok((ev, report));
    }
    // scaled system: rows by w_j, columns by L (a unit force moving through L)
    let mut s = DMatrix::zeros(n, nu);
    for j in 0..n {
        for i in 0..nu {
            s[(j, i)] = a[(j, i)] * eq.weight(j) / l;
        }
    }
    let Some(svd) = crate::scalar::svd(s.clone(), true, true) else {
        return Err(Error::new(
            ErrorKind::Singular,
            "unknowns",
            "the virtual work of the unknowns is not finite at this configuration (a zero-length link, spring or tether?)",
        ));
    };
    let sv = &svd.singular_values;
    let smin = sv.iter().fold(f64::INFINITY, |x, &y| x.min(y));
    let smax = sv.iter().fold(0.0f64, |x, &y| x.max(y));
    let sensitivity = if smin > 0.0 {
        1.0 / smin
    } else {
        f64::INFINITY
    };
    if sensitivity >= SINGULAR || sensitivity.is_nan() {
        return Err(singular_linear(eq, &ev1, &svd));
    }
    let condition = (smax / smin).max(sensitivity);
    if condition > NEAR_SINGULAR {
        warnings.push(format!(
            "near a singular position: condition number {condition:.3e} (the unknowns are that many times as sensitive to the loads as at an ordinary position); the answer holds for the exact geometry, but small changes alter it greatly"
        ));
    }
    let rhs = DVector::from_iterator(n, q0.iter().map(|v| -v));
    let lu = a.clone().lu();
    let u = lu
        .solve(&rhs)
        .ok_or_else(|| singular_linear(eq, &ev1, &svd))?;
    let mut z = eq.z0();
    for &(zi, m) in &eq.z_mags {
        z[zi] = u[m];
    }
    let ev = eq.evaluate(&z)?;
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
    };
    Ok((ev, report))
}

fn singular_linear(
    eq: &Equilibrium,
    ev: &Evaluation,
    svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
) -> Error {
    let model = eq.k.model;
    // the unknowns in the null direction
    let mut involved = Vec::new();
    if let Some(vt) = &svd.v_t {
        let (i, _) = crate::kinematics::smallest_singular(&svd.singular_values);
        for (m, v) in vt.row(i).iter().enumerate() {
            if v.abs() > 1e-3 {
                involved.push(model.loads[model.magnitude_loads[m]].name.clone());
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
                    let v = virtual_work::point_velocity(&eq.k, pt, &ev.p, c);
                    v[0].hypot(v[1])
                })
                .fold(0.0, f64::max);
            Some(if still < 1e-9 * eq.k.inst.length_scale {
                format!(
                    "{} does not move at all in any admissible virtual displacement",
                    model.points[pt.0].label
                )
            } else {
                format!(
                    "{} moves only at right angles to {name}",
                    model.points[pt.0].label
                )
            })
        })
        .collect();
    let what = quoted_list(involved.iter().map(String::as_str));
    let lines = crate::kinematics::collinear_joints(&eq.k, &ev.p);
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

/// One run of Newton's method, in minimal or maximal coordinates.
struct Run {
    z: DVector<f64>,
    iters: u64,
    reason: Option<TerminationReason>,
    history: Vec<f64>,
    converged: bool,
}

/// What a run of the damped Newton solver through argmin's Executor ends with.
struct Outcome<O> {
    /// The problem, handed back by the Executor.
    problem: Option<O>,
    /// The best iterate.
    x: DVector<f64>,
    iters: u64,
    reason: Option<TerminationReason>,
    history: Vec<f64>,
}

/// Runs [`DampedNewton`] on `problem` from `x0` through argmin's Executor, with the relative
/// residual history observed, stopping at `tol`, `max_iters` or the deadline.
fn run_damped<O>(
    problem: O,
    x0: DVector<f64>,
    (tol, max_iters, stall_window): (f64, u64, usize),
    model: &Model,
    deadline: std::time::Instant,
) -> Result<Outcome<O>, Error>
where
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>
        + CostFunction<Param = DVector<f64>, Output = f64>
        + ScaledResidual,
{
    let history = std::rc::Rc::new(RefCell::new(Vec::new()));
    let solver = DampedNewton::new()
        .with_stall_accept((model.tolerance * 1e3).min(1e-9))
        .map_err(|e| Error::new(ErrorKind::NoConvergence, "settings", e.to_string()))?
        .with_stall_window(stall_window);
    let left = deadline.saturating_duration_since(std::time::Instant::now());
    let mut res = Executor::new(problem, solver)
        .configure(|s| s.param(x0.clone()).max_iters(max_iters).target_cost(tol))
        .add_observer(
            HistoryObserver(history.clone()),
            argmin::core::observers::ObserverMode::Always,
        )
        .timeout(left.max(std::time::Duration::from_millis(1)))
        .run()
        .map_err(|e| match e.downcast_ref::<Error>() {
            Some(inner) => inner.clone(),
            None => Error::new(
                ErrorKind::NoConvergence,
                "",
                format!("Newton's method failed: {e}"),
            ),
        })?;
    let x = res
        .state
        .get_best_param()
        .or_else(|| res.state.get_param())
        .cloned()
        .unwrap_or(x0);
    let history = history.borrow().clone();
    Ok(Outcome {
        problem: res.problem.take_problem(),
        x,
        iters: res.state.get_iter(),
        reason: res.state.get_termination_reason().cloned(),
        history,
    })
}

/// Newton's method on Q(z) = 0 in minimal coordinates.
fn newton_run(
    eq: &Equilibrium,
    z0: DVector<f64>,
    tol: f64,
    max_iters: u64,
    stall_window: usize,
    deadline: std::time::Instant,
) -> Result<Run, Error> {
    let model = eq.k.model;
    let out = run_damped(eq, z0, (tol, max_iters, stall_window), model, deadline)?;
    let rel = eq.relative(&eq.evaluate(out.x.as_slice())?);
    let converged = matches!(
        out.reason,
        Some(TerminationReason::TargetCostReached) | Some(TerminationReason::SolverConverged)
    ) && rel <= (tol * 1e3).max(model.tolerance * 1e3);
    Ok(Run {
        z: out.x,
        iters: out.iters,
        reason: out.reason,
        history: out.history,
        converged,
    })
}

/// Newton's method in maximal coordinates (p, λ, u), handed back to minimal coordinates: the
/// fallback when Newton on Q(q) fails ([`crate::maximal`]).
fn maximal_run(
    eq: &Equilibrium,
    z0: &DVector<f64>,
    deadline: std::time::Instant,
) -> Result<Run, Error> {
    use crate::maximal::MaximalSystem;
    let model = eq.k.model;
    let ev0 = eq.evaluate(z0.as_slice())?;
    let known: Vec<usize> = (0..model.coords.len())
        .filter(|&c| !model.coords[c].unknown)
        .collect();
    let ones = vec![1.0; eq.nu()];
    let force_scale = eq
        .terms
        .iter()
        .map(|t| {
            virtual_work::term_force(&eq.k, t, &ev0.p, &ones)
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
        })
        .fold(0.0f64, f64::max);
    let sys = MaximalSystem::new(eq, &ev0.q, &known, force_scale);
    let x0 = sys.start(&ev0.p);
    let out = run_damped(
        sys,
        x0,
        (model.tolerance, model.max_iterations, 0),
        model,
        deadline,
    )?;
    let Some(sys) = out.problem else {
        return Err(Error::new(
            ErrorKind::NoConvergence,
            "",
            "the maximal-coordinate system was lost",
        ));
    };
    let (p, u) = sys.split(&out.x);
    // back to minimal coordinates: read the unknown coordinates off p, then re-evaluate Q
    let mut z = z0.clone();
    for &(zi, c) in &eq.z_coords {
        z[zi] = eq.k.row_value(&eq.k.coords[c], &p);
    }
    for &(zi, m) in &eq.z_mags {
        z[zi] = u[m];
    }
    *eq.p_cache.borrow_mut() = p;
    let ev = eq.evaluate(z.as_slice())?;
    let converged = eq.relative(&ev) <= (model.tolerance * 1e3).max(model.tolerance);
    Ok(Run {
        z,
        iters: out.iters,
        reason: out.reason,
        history: out.history,
        converged,
    })
}

/// Longest a Newton solve (with continuation) may run.
pub(crate) const TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(20);

fn solve_newton(eq: &Equilibrium) -> Result<(Evaluation, SolverReport), Error> {
    let model = eq.k.model;
    let deadline = std::time::Instant::now() + TIME_LIMIT;
    let z0 = DVector::from_vec(eq.z0());
    // Newton with an exact Jacobian converges in a few iterations or not at all: give the
    // direct run 25, and stop it when its residual has not halved in 6, before the fallbacks
    // get their turn
    let direct = newton_run(
        eq,
        z0.clone(),
        model.tolerance,
        model.max_iterations.min(25),
        6,
        deadline,
    );
    let mut continuation = None;
    let mut by_maximal = false;
    let direct = match direct {
        Ok(r) if r.converged => Ok(r),
        first => match maximal_run(eq, &z0, deadline) {
            Ok(r) if r.converged => {
                by_maximal = true;
                Ok(r)
            }
            _ => {
                *eq.p_cache.borrow_mut() = eq.assembly.p.clone();
                first
            }
        },
    };
    let run = match direct {
        Ok(r) if r.converged => r,
        first => {
            // continuation: a Newton homotopy from the guess, Q(z) − (1 − λ) Q(z0) = 0 for λ
            // from 0 to 1, each stage starting from the last, halving the increment when a
            // stage fails
            let q_start = eq.evaluate(z0.as_slice())?.forces;
            let (mut lam, mut step, mut z) = (0.0f64, 0.25f64, z0.clone());
            let mut total = 0u64;
            let mut stages = 0usize;
            let mut last: Option<Run> = None;
            while lam < 1.0 && step >= 1.0 / 1024.0 && std::time::Instant::now() < deadline {
                let target = (lam + step).min(1.0);
                *eq.homotopy.borrow_mut() = Some((target, q_start.clone()));
                // intermediate stages need only be near their equilibrium
                let tol = if target >= 1.0 { model.tolerance } else { 1e-6 };
                let r = newton_run(eq, z.clone(), tol, model.max_iterations, 0, deadline);
                match r {
                    Ok(r) if r.converged => {
                        total += r.iters;
                        stages += 1;
                        lam = target;
                        z = r.z.clone();
                        step *= 1.5;
                        last = Some(r);
                    }
                    _ => step *= 0.5,
                }
            }
            *eq.homotopy.borrow_mut() = None;
            match last {
                Some(mut r) if lam >= 1.0 => {
                    continuation = Some((stages, total));
                    r.iters = total;
                    r
                }
                _ => {
                    let r = first?;
                    let ev = eq.evaluate(r.z.as_slice())?;
                    let rel = eq.relative(&ev);
                    let last_iterate = model
                        .unknowns
                        .iter()
                        .zip(r.z.iter())
                        .map(|((n, _), v)| format!("{n} = {}", fmt_num(*v)))
                        .collect::<Vec<_>>()
                        .join(", ");
                    let why = if std::time::Instant::now() >= deadline {
                        format!("the time limit of {} s was reached", TIME_LIMIT.as_secs())
                    } else {
                        r.reason
                            .map(|r| r.text().to_string())
                            .unwrap_or_else(|| "stopped".to_string())
                    };
                    return Err(Error::new(
                        ErrorKind::NoConvergence,
                        "unknowns",
                        format!(
                            "Newton's method did not converge: {why} after {} iterations; relative residual {rel:.3e} (tolerance {:.1e}); last iterate {last_iterate}; continuation from the guess did not reach it either",
                            r.iters,
                            model.tolerance
                        ),
                    )
                    .hint("start nearer the equilibrium: change the coordinates' \"guess\"")
                    .hint("or raise settings.max_iterations"));
                }
            }
        }
    };
    let ev = eq.evaluate(run.z.as_slice())?;
    let rel = eq.relative(&ev);
    let iters = run.iters;
    let history = run.history.clone();
    // equilibrate columns (unknowns in different units) before taking the condition number,
    // so that it does not depend on the units of the file
    let mut jac = eq.z_jacobian(&ev)?;
    for mut col in jac.column_iter_mut() {
        let m = col.amax();
        if m > 0.0 {
            col /= m;
        }
    }
    let sv = crate::scalar::svd(jac, false, false)
        .map(|svd| svd.singular_values)
        .unwrap_or_else(|| DVector::from_element(1, 0.0)); // not finite: infinitely ill-conditioned
    let smax = sv.iter().fold(0.0f64, |a, &b| a.max(b));
    let smin = sv.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let mut stop = match run.reason {
        Some(TerminationReason::SolverConverged) => {
            "converged to round-off (the line search could not lower the residual further)"
                .to_string()
        }
        _ => format!(
            "relative residual below the tolerance {:.1e}",
            model.tolerance
        ),
    };
    if by_maximal {
        stop = format!(
            "{stop}, by Newton's method in maximal coordinates (positions, reactions and magnitudes at once) after Newton on Q(q) from the guess failed"
        );
    }
    if let Some((stages, _)) = continuation {
        stop = format!(
            "{stop}, by continuation: Newton from the guess failed, so the residual at the guess was scaled away in {stages} stages (a Newton homotopy)"
        );
    }
    let report = SolverReport {
        method: Method::Newton,
        iterations: iters,
        residual: eq.residual_norm(&ev),
        relative_residual: rel,
        tolerance: model.tolerance,
        stopping_reason: stop,
        history,
        condition_number: if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
    };
    Ok((ev, report))
}

/// Records the relative residual after every iteration.
struct HistoryObserver(std::rc::Rc<RefCell<Vec<f64>>>);

impl<I: State<Float = f64>> argmin::core::observers::Observe<I> for HistoryObserver {
    fn observe_iter(
        &mut self,
        state: &I,
        _kv: &argmin::core::KV,
    ) -> Result<(), argmin::core::Error> {
        self.0.borrow_mut().push(state.get_cost());
        Ok(())
    }
}

fn stability(eq: &Equilibrium, ev: &Evaluation, scale: f64) -> Stability {
    let n = eq.k.coords.len();
    let Ok(d) = eq.derivatives(ev) else {
        return Stability {
            kind: StabilityKind::Unknown,
            eigenvalues: vec![],
        };
    };
    let mut kmat = DMatrix::zeros(n, n);
    for r in 0..n {
        for c in 0..n {
            kmat[(r, c)] = -d[(r, c)] * eq.weight(r) * eq.weight(c);
        }
    }
    let sym = (&kmat + kmat.transpose()) * 0.5;
    if !sym.iter().all(|v| v.is_finite()) {
        return Stability {
            kind: StabilityKind::Unknown,
            eigenvalues: vec![],
        };
    }
    let eig = sym.symmetric_eigen().eigenvalues;
    let mut e: Vec<f64> = eig.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    let tol = 1e-9 * scale.max(f64::MIN_POSITIVE);
    let kind = if e.iter().any(|&v| v < -tol) {
        StabilityKind::Unstable
    } else if e.iter().all(|&v| v > tol) {
        StabilityKind::Stable
    } else {
        StabilityKind::Neutral
    };
    Stability {
        kind,
        eigenvalues: e,
    }
}

fn finish(
    model: &Model,
    eq: &Equilibrium,
    ev: Evaluation,
    report: SolverReport,
    mut warnings: Vec<String>,
) -> Result<Solution, Error> {
    let k = &eq.k;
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
            if model.loads[l].kind.pulls_only() {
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
            if let Some(i) = model.loads[term.load].unknown {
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
    let stab = stability(eq, &ev, scale);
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
                format!("{}.{}", model.joints[c.joint.0].name, c.component.name())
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
        for site in k.inst.loads[term.load].sites(term.part, g) {
            let mut d = Displacement {
                load: term.label.clone(),
                point: String::new(),
                dx: IndexMap::new(),
                dy: IndexMap::new(),
                dphi: IndexMap::new(),
            };
            match site {
                Site::Point(pt) => {
                    d.point = model.points[pt.0].label.clone();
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
                    let name = |b: crate::ids::BodyId| model.bodies[b.0].name.clone();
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
