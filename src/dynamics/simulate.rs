//! Integrating the equations of motion in time: y = (q, q̇, W_d, W_in) with q̈ = M⁻¹(Q − h),
//! the work the dashpots dissipate Ẇ_d = −q̇ᵀ Q_dashpots and the work the forces and couples do
//! Ẇ_in = q̇ᵀ Q_forces, by Dormand–Prince 5(4) with adaptive steps (the ode_solvers crate).
//! Energy is the check: T + V + W_d − W_in stays at its initial value to the integrator's
//! tolerance (V: springs, torsion springs, elastic links and gravity).

use super::Dynamics;
use crate::error::{Error, ErrorKind};
use crate::model::Model;
use nalgebra::DVector;
use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::{Dopri5, System};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::time::{Duration, Instant};

/// Most output rows one simulation may write.
pub const MAX_ROWS: usize = 100_000;

/// Longest one simulation may run.
pub const TIME_LIMIT: Duration = Duration::from_secs(20);

/// A time history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    /// The columns: `t`, each coordinate, each coordinate's rate (`xdot`), then `T`, `V`,
    /// `dissipated`, `work_in` and `energy_error` (T + V + dissipated − work_in, less its
    /// initial value).
    pub columns: Vec<String>,
    /// One row per output time.
    pub rows: Vec<Vec<f64>>,
    /// The largest |energy_error| over the largest of |T|, |V| and the works: what the
    /// integration's accuracy is judged by.
    pub relative_energy_error: f64,
    /// The integrator's function evaluations.
    pub evaluations: u32,
    /// Its accepted steps.
    pub steps: u32,
}

impl Simulation {
    /// The readable table: the columns aligned, and the energy check.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let header: Vec<String> = self.columns.iter().map(|c| format!("{c:>14}")).collect();
        let _ = writeln!(o, "{}", header.join(" "));
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .map(|v| format!("{:>14}", crate::fmt::fmt_num(*v)))
                .collect();
            let _ = writeln!(o, "{}", cells.join(" "));
        }
        let _ = writeln!(
            o,
            "energy balance T + V + dissipated − work_in: largest error {:.3e} of the energies ({} steps, {} evaluations)",
            self.relative_energy_error, self.steps, self.evaluations
        );
        o
    }

    /// The table as CSV (a header line, then a line per row).
    pub fn csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}

/// The right-hand side, with what a failed evaluation said and a warm start.
struct Rhs<'d, 'm> {
    d: &'d Dynamics<'m>,
    near: RefCell<Vec<f64>>,
    error: &'d RefCell<Option<Error>>,
    deadline: Instant,
}

impl System<f64, DVector<f64>> for Rhs<'_, '_> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let n = (y.len() - 2) / 2;
        let (q, qdot) = (y.rows(0, n), y.rows(n, n));
        let near = self.near.borrow().clone();
        let res = self
            .d
            .motion((q.as_slice(), qdot.as_slice(), t), &near)
            .and_then(|m| {
                let qdd = m.accelerations().ok_or_else(|| {
                    Error::new(
                        ErrorKind::Singular,
                        "bodies",
                        "the mass matrix is singular here: some coordinate moves no mass",
                    )
                })?;
                Ok((m, qdd))
            });
        match res {
            Ok((m, qdd)) => {
                for i in 0..n {
                    dy[i] = qdot[i];
                    dy[n + i] = qdd[i];
                }
                dy[2 * n] = -qdot.dot(&m.q_rate);
                dy[2 * n + 1] = qdot.dot(&m.q_external);
                *self.near.borrow_mut() = m.p;
            }
            Err(e) => {
                dy.fill(f64::NAN);
                self.error.borrow_mut().get_or_insert(e);
            }
        }
    }

    fn solout(&mut self, _t: f64, _y: &DVector<f64>, _dy: &DVector<f64>) -> bool {
        self.error.borrow().is_some() || Instant::now() >= self.deadline
    }
}

/// Integrates from the file's coordinates and velocities to `to`, writing a row every `dt`.
///
/// # Errors
/// Bad `to`/`dt` (exit 2 with the flag), the dynamics' set-up errors, a state where the
/// mechanism does not assemble, the integrator's failure, the time limit.
pub(crate) fn simulate(
    model: &Model,
    params: &[f64],
    to: f64,
    dt: Option<f64>,
    tolerance: f64,
) -> Result<Simulation, Error> {
    let t0 = model.time;
    if !(to.is_finite() && to > t0) {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--to",
            format!("the end time must be after the start ({t0})"),
        ));
    }
    let dt = dt.unwrap_or((to - t0) / 200.0);
    if !(dt.is_finite() && dt > 0.0) || (to - t0) / dt > MAX_ROWS as f64 {
        return Err(Error::new(
            ErrorKind::Limit,
            "--dt",
            format!("the output step must be positive and give at most {MAX_ROWS} rows"),
        ));
    }
    let d = Dynamics::new(model, params)?;
    let n = d.q0.len();
    let inst = model.instantiate(params)?;
    let mut y0 = DVector::zeros(2 * n + 2);
    for (i, c) in model.coords.iter().enumerate() {
        // the initial configuration: each coordinate's value (an unknown's guess without one)
        y0[i] = match &c.value {
            Some(e) => inst_value(e, &inst, &format!("{}.value", c.path))?,
            None => d.q0[i],
        };
        y0[n + i] = match &c.velocity {
            Some(e) => inst_value(e, &inst, &format!("{}.velocity", c.path))?,
            None => 0.0,
        };
    }
    let error = RefCell::new(None);
    let rhs = Rhs {
        d: &d,
        near: RefCell::new(d.p0.clone()),
        error: &error,
        deadline: Instant::now() + TIME_LIMIT,
    };
    let mut stepper = Dopri5::new(rhs, t0, to, dt, y0.clone(), tolerance, tolerance * 1e-3);
    // the continuous model, evaluated at our own output times (t0 + i dt exactly)
    let mut dense = ContinuousOutputModel::default();
    let stats = stepper.integrate_with_continuous_output_model(&mut dense);
    drop(stepper);
    if let Some(e) = error.into_inner() {
        return Err(e);
    }
    let rows = ((to - t0) / dt).round().max(1.0) as usize;
    let mut ts = Vec::with_capacity(rows + 1);
    let mut ys = Vec::with_capacity(rows + 1);
    let (_, reached) = dense.bounds();
    for i in 0..=rows {
        let t = if i == rows { to } else { t0 + i as f64 * dt };
        if t > reached {
            break;
        }
        let y = if i == 0 {
            Some(y0.clone())
        } else {
            dense.evaluate(t)
        };
        if let Some(y) = y {
            ts.push(t);
            ys.push(y);
        }
    }
    let stats = stats.map_err(|e| {
        Error::new(
            ErrorKind::NoConvergence,
            "--to",
            format!("the integration stopped: {e}"),
        )
        .hint("a stiff system (a very stiff spring or dashpot) needs smaller steps: try a smaller --tolerance, or a shorter --to")
    })?;
    if ts.last().is_some_and(|&t| t < to - 1e-9 * (to - t0).abs()) {
        return Err(Error::new(
            ErrorKind::Limit,
            "--to",
            format!(
                "the simulation reached t = {} in the time limit of {} s",
                crate::fmt::fmt_num(ts.last().copied().unwrap_or(t0)),
                TIME_LIMIT.as_secs()
            ),
        )
        .hint("ask for a shorter --to"));
    }
    table(&d, &ts, &ys, (stats.num_eval, stats.accepted_steps))
}

/// The coordinates' rows and the energy columns.
fn table(
    d: &Dynamics,
    ts: &[f64],
    ys: &[DVector<f64>],
    (evaluations, steps): (u32, u32),
) -> Result<Simulation, Error> {
    let model = d.model;
    let n = d.q0.len();
    let mut columns = vec!["t".to_string()];
    columns.extend(model.coords.iter().map(|c| c.name.clone()));
    columns.extend(model.coords.iter().map(|c| format!("{}dot", c.name)));
    columns.extend(["T", "V", "dissipated", "work_in", "energy_error"].map(String::from));
    let mut rows = Vec::with_capacity(ts.len());
    let mut near = d.p0.clone();
    let mut e0 = None;
    let (mut worst, mut size) = (0.0f64, 0.0f64);
    for (&t, y) in ts.iter().zip(ys) {
        let (q, qdot) = (y.rows(0, n), y.rows(n, n));
        let m = d.motion((q.as_slice(), qdot.as_slice(), t), &near)?;
        let kinetic = 0.5 * qdot.dot(&(&m.mass * qdot));
        let v = d.stored_energy(&m.p, t)?;
        let (wd, wi) = (y[2 * n], y[2 * n + 1]);
        let e = kinetic + v + wd - wi;
        let e0 = *e0.get_or_insert(e);
        worst = worst.max((e - e0).abs());
        size = size
            .max(kinetic.abs())
            .max(v.abs())
            .max(wd.abs())
            .max(wi.abs());
        let mut row = vec![t];
        row.extend(q.iter());
        row.extend(qdot.iter());
        row.extend([kinetic, v, wd, wi, e - e0]);
        rows.push(row);
        near = m.p;
    }
    Ok(Simulation {
        columns,
        rows,
        relative_energy_error: worst / size.max(f64::MIN_POSITIVE),
        evaluations,
        steps,
    })
}

fn inst_value(
    e: &crate::expr::Expr,
    inst: &crate::model::Instance,
    path: &str,
) -> Result<f64, Error> {
    let mut vars = inst.params.clone();
    vars.push(inst.time);
    e.eval(&vars).map_err(|err| {
        Error::new(
            ErrorKind::Expression,
            format!("{path}.velocity"),
            format!("the expression is undefined here: {err}"),
        )
    })
}
