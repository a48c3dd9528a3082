//! The steady-state response to harmonic forcing: the loads that depend on t, with the
//! forcing frequency a parameter Ω, are Q(t) = Re(F̂ e^{iΩt}) at the equilibrium; the motion
//! x = Re(X̂ e^{iΩt}) solves (K − Ω² M + iΩ C) X̂ = F̂. F̂ is read off one period of Q(t)
//! sampled at the equilibrium (its Fourier coefficient at Ω: exact for a harmonic force,
//! the first harmonic of any other), so any expression of a harmonic load serves:
//! `F0*sin(omega*t)`, `F0*cos(omega*t + phi)`.

use super::modes::linearize;
use crate::error::{Error, ErrorKind};
use crate::model::Model;
use indexmap::IndexMap;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Most frequencies one response may have.
pub const MAX_STEPS: usize = 10_000;

/// Samples per period of the forcing.
const SAMPLES: usize = 64;

/// The frequency response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// The forcing frequency's parameter.
    pub parameter: String,
    /// The coordinates, in order.
    pub coordinates: Vec<String>,
    /// One row per frequency.
    pub rows: Vec<ResponseRow>,
}

/// The response at one forcing frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseRow {
    /// The forcing frequency Ω (rad/s).
    pub omega: f64,
    /// Each coordinate's amplitude |X̂|.
    pub amplitude: IndexMap<String, f64>,
    /// Each coordinate's phase relative to the forcing (degrees; negative: it lags).
    pub phase_deg: IndexMap<String, f64>,
}

impl Response {
    /// The table as CSV: omega, then each coordinate's amplitude and phase.
    pub fn csv(&self) -> String {
        let mut head = vec!["omega".to_string()];
        for c in &self.coordinates {
            head.push(format!("{c}_amplitude"));
            head.push(format!("{c}_phase_deg"));
        }
        let mut out = head.join(",") + "\n";
        for r in &self.rows {
            let mut line = vec![format!("{}", r.omega)];
            for c in &self.coordinates {
                line.push(format!("{}", r.amplitude[c]));
                line.push(format!("{}", r.phase_deg[c]));
            }
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }

    /// The readable table.
    pub fn text(&self) -> String {
        use crate::fmt::fmt_num;
        let mut out = format!(
            "Steady-state response to the harmonic loads over {} (amplitude, phase relative to the forcing)\n",
            self.parameter
        );
        let mut head = vec![format!("{:>14}", self.parameter)];
        for c in &self.coordinates {
            head.push(format!("{:>16}", format!("|{c}|")));
            head.push(format!("{:>12}", format!("{c} phase°")));
        }
        out.push_str(&head.join(" "));
        out.push('\n');
        for r in &self.rows {
            let mut line = vec![format!("{:>14}", fmt_num(r.omega))];
            for c in &self.coordinates {
                line.push(format!("{:>16}", fmt_num(r.amplitude[c])));
                line.push(format!("{:>12}", fmt_num(r.phase_deg[c])));
            }
            out.push_str(&line.join(" "));
            out.push('\n');
        }
        out
    }
}

/// The response over `param` from `from` to `to` in `steps` equal steps.
///
/// # Errors
/// An unknown parameter, a bad range, no load that depends on t, a singular dynamic stiffness
/// (undamped resonance exactly on a step), and what [`linearize`] refuses.
pub(crate) fn response(
    model: &Model,
    params: &[f64],
    (param, from, to): (&str, f64, f64),
    steps: usize,
) -> Result<Response, Error> {
    let Some(pi) = model.param_index(param) else {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--forced",
            format!("\"{param}\" is not a parameter"),
        )
        .hint(format!(
            "the parameters are {}",
            crate::error::quoted_list(model.params.iter().map(|p| p.name.as_str()))
        )));
    };
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from) {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--forced",
            "the frequencies must run from a positive FROM to a larger TO",
        ));
    }
    if steps == 0 || steps > MAX_STEPS {
        return Err(Error::new(
            ErrorKind::Limit,
            "--steps",
            format!("between 1 and {MAX_STEPS} steps"),
        ));
    }
    if !model.uses_time {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--forced",
            "no load depends on t: nothing forces the motion",
        )
        .hint("write the harmonic load with t, e.g. \"vector\": [\"F0*sin(omega*t)\", 0]"));
    }
    let lin = linearize(model, params)?;
    if !(lin
        .mass
        .iter()
        .chain(&lin.stiffness)
        .chain(&lin.damping)
        .all(|v| v.is_finite()))
    {
        return Err(Error::new(
            ErrorKind::Singular,
            "coordinates",
            "the mass, damping or stiffness matrix is not finite at the equilibrium",
        ));
    }
    let n = lin.q0.len();
    let zero = vec![0.0; n];
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let mut rows = Vec::with_capacity(steps + 1);
    for s in 0..=steps {
        let omega = from + (to - from) * s as f64 / steps as f64;
        let mut d = lin.dynamics.clone();
        d.params[pi] = omega;
        // F̂ = (2/N) Σ Q(t_k) e^{−iΩ t_k} over one period
        let period = 2.0 * std::f64::consts::PI / omega;
        let (mut fr, mut fi) = (DVector::zeros(n), DVector::zeros(n));
        for k in 0..SAMPLES {
            let t = model.time + period * k as f64 / SAMPLES as f64;
            let m = d.motion((&lin.q0, &zero, t), &lin.p)?;
            let phase = omega * (t - model.time);
            fr += &m.q_static * (2.0 * phase.cos() / SAMPLES as f64);
            fi -= &m.q_static * (2.0 * phase.sin() / SAMPLES as f64);
        }
        // [[A, −B], [B, A]] [x_r; x_i] = [f_r; f_i], A = K − Ω² M, B = Ω C
        let a = &lin.stiffness - &lin.mass * (omega * omega);
        let b = &lin.damping * omega;
        let mut big = DMatrix::zeros(2 * n, 2 * n);
        big.view_mut((0, 0), (n, n)).copy_from(&a);
        big.view_mut((0, n), (n, n)).copy_from(&(-&b));
        big.view_mut((n, 0), (n, n)).copy_from(&b);
        big.view_mut((n, n), (n, n)).copy_from(&a);
        let mut rhs = DVector::zeros(2 * n);
        rhs.rows_mut(0, n).copy_from(&fr);
        rhs.rows_mut(n, n).copy_from(&fi);
        let x = big.lu().solve(&rhs).ok_or_else(|| {
            Error::new(
                ErrorKind::Singular,
                "--forced",
                format!(
                    "the response is unbounded at {param} = {}: an undamped resonance",
                    crate::fmt::fmt_num(omega)
                ),
            )
            .hint("add damping, or step past the natural frequency")
        })?;
        // the phase of the forcing: its largest component's
        let j = (0..n)
            .max_by(|&a, &b| fr[a].hypot(fi[a]).total_cmp(&fr[b].hypot(fi[b])))
            .unwrap_or(0);
        let reference = fi[j].atan2(fr[j]);
        let mut amplitude = IndexMap::new();
        let mut phase_deg = IndexMap::new();
        for (c, name) in names.iter().enumerate() {
            let (xr, xi) = (x[c], x[n + c]);
            amplitude.insert(name.clone(), xr.hypot(xi));
            let mut ph = (xi.atan2(xr) - reference).to_degrees();
            while ph > 180.0 {
                ph -= 360.0;
            }
            while ph <= -180.0 {
                ph += 360.0;
            }
            phase_deg.insert(name.clone(), ph);
        }
        rows.push(ResponseRow {
            omega,
            amplitude,
            phase_deg,
        });
    }
    Ok(Response {
        parameter: param.to_string(),
        coordinates: names,
        rows,
    })
}
