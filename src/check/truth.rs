//! The right answers at one parameter draw, solved once and reused for every submission.

use super::*;
use crate::tolerances::{CHECK_SKIP_CONDITION, EXPONENT_STEP};

/// A configuration sample for checking Q, V and the equilibrium equation.
#[derive(Debug, Clone)]
pub(super) struct Sample {
    /// Only the magnitudes differ from the equilibrium (the configuration is the equilibrium's).
    pub(super) u_only: bool,
    pub(super) q: Vec<f64>,
    pub(super) u: Vec<f64>,
    pub(super) forces: Vec<f64>,
    pub(super) scales: Vec<f64>,
}

/// Everything the right answers are at one parameter draw: solved once, reused for every
/// submission.
#[derive(Debug, Clone)]
pub(super) struct Truth {
    pub(super) params: Vec<f64>,
    /// Unknown values, in `Model::unknowns` order.
    pub(super) unknowns: Vec<f64>,
    /// ∂r/∂q_j of every model point: `[point][coord]`.
    pub(super) velocity: Vec<Vec<[f64; 2]>>,
    pub(super) samples: Vec<Sample>,
    /// Derivation-based wrong answers: (sentence, unknown values).
    pub(super) variants: Vec<(String, Vec<f64>)>,
}

/// Parameters that are angles: written with `deg`, or giving an angle coordinate's value.
pub(super) fn angle_parameters(model: &Model) -> Vec<bool> {
    let mut out = vec![false; model.params.len()];
    for c in &model.coords {
        if c.is_angle() {
            if let Some(Expr::Var(i)) = &c.value {
                if *i < out.len() {
                    out[*i] = true;
                }
            }
        }
    }
    out
}

/// One parameter draw: inside the declared ranges; where none is declared, a default that
/// respects physics: positive values stay positive (×0.5…1.5), angles move ±10°, zero stays.
pub(super) fn draw_params(
    model: &Model,
    given: &[f64],
    angles: &[bool],
    rng: &mut Rng,
) -> Result<Vec<f64>, Error> {
    let mut values: Vec<f64> = Vec::with_capacity(model.params.len());
    for (i, p) in model.params.iter().enumerate() {
        let v = match &p.range {
            Some([lo, hi]) => {
                let lo = lo
                    .eval(&values)
                    .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?;
                let hi = hi
                    .eval(&values)
                    .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?;
                rng.uniform(lo.min(hi), lo.max(hi))
            }
            None if angles[i] => given[i] + rng.uniform(-10f64.to_radians(), 10f64.to_radians()),
            None if p.value.is_constant() => given[i] * rng.uniform(0.5, 1.5),
            None => p
                .value
                .eval(&values)
                .map_err(|e| Error::new(ErrorKind::Expression, "", e.to_string()))?,
        };
        values.push(v);
    }
    Ok(values)
}

pub(super) fn skip_reason(e: &Error) -> String {
    match e.kind {
        ErrorKind::Singular => "at or near a singular position".to_string(),
        ErrorKind::Assembly => "the mechanism does not assemble there".to_string(),
        ErrorKind::NoConvergence => "Newton's method did not converge there".to_string(),
        _ => format!("not solvable there ({})", e.message),
    }
}

/// Solves one draw and records everything the checks need.
pub(super) fn truth(model: &Model, params: &[f64], is_base: bool) -> Result<Truth, Error> {
    let inst = model.instantiate(params)?;
    let eq = Equilibrium::new(model, &inst)?;
    let (ev, report, _) = equilibrium(&eq)?;
    if !is_base && report.condition_number > CHECK_SKIP_CONDITION {
        return Err(Error::new(
            ErrorKind::Singular,
            "",
            "near a singular position",
        ));
    }
    let unknowns = ev.unknown_values(model);
    let velocity: Vec<Vec<[f64; 2]>> = (0..model.points.len())
        .map(|i| {
            ev.dpdq
                .iter()
                .map(|col| eq.k.layout().velocity(PointId::new(i), &ev.p, col))
                .collect()
        })
        .collect();
    // samples: the equilibrium, and configurations and magnitudes around it
    let mut rng = Rng::new(
        params
            .iter()
            .fold(17u64, |h, v| h.rotate_left(7) ^ v.to_bits()),
    );
    let mut samples = Vec::new();
    let l = inst.length_scale;
    let n_samples = if ev.u.is_empty() { 3 } else { 5 };
    for k in 0..n_samples {
        let u_only = k >= 3;
        let q: Vec<f64> =
            ev.q.iter()
                .zip(&model.coords)
                .map(|(v, c)| {
                    if k == 0 || u_only {
                        *v
                    } else if c.is_angle() {
                        v + rng.uniform(-0.15, 0.15)
                    } else {
                        v + rng.uniform(-0.05, 0.05) * l
                    }
                })
                .collect();
        let u: Vec<f64> =
            ev.u.iter()
                .map(|v| {
                    if k == 0 {
                        *v
                    } else {
                        v * rng.uniform(0.5, 1.5) + rng.uniform(-1.0, 1.0)
                    }
                })
                .collect();
        match eq.evaluate_at(&q, &u, &ev.p) {
            Ok(e) => samples.push(Sample {
                u_only,
                q,
                u,
                forces: e.forces,
                scales: e.scales,
            }),
            // the first sample is the equilibrium itself: the steps are judged against it
            Err(e) if k == 0 => return Err(e),
            Err(_) => {}
        }
    }
    let variants = if !model.magnitude_loads.is_empty()
        && model.unknowns.len() == model.magnitude_loads.len()
    {
        wrong_variants(model, &eq, &ev)
    } else if !model.unknowns.is_empty() {
        wrong_variants_nonlinear(model, &eq, &ev)
    } else {
        Vec::new()
    };
    Ok(Truth {
        params: params.to_vec(),
        unknowns,
        velocity,
        samples,
        variants,
    })
}

/// ∂ln|u_i|/∂ln p_k of the right answers at one draw, by central differences of re-solves.
pub(super) fn truth_exponents(model: &Model, params: &[f64], unknowns: &[f64]) -> Vec<Vec<f64>> {
    let h = EXPONENT_STEP;
    let mut out = vec![vec![f64::NAN; params.len()]; unknowns.len()];
    for k in 0..params.len() {
        if params[k] == 0.0 {
            continue;
        }
        let at = |f: f64| -> Option<Vec<f64>> {
            let mut p = params.to_vec();
            p[k] *= f;
            // only the answers are needed here, not the samples and variants of a draw
            let inst = model.instantiate(&p).ok()?;
            let eq = Equilibrium::new(model, &inst).ok()?;
            let (ev, _, _) = equilibrium(&eq).ok()?;
            Some(ev.unknown_values(model))
        };
        let (Some(up), Some(down)) = (at(1.0 + h), at(1.0 - h)) else {
            continue;
        };
        for i in 0..unknowns.len() {
            if up[i] != 0.0 && down[i] != 0.0 && up[i].signum() == down[i].signum() {
                out[i][k] =
                    (up[i].abs().ln() - down[i].abs().ln()) / ((1.0 + h).ln() - (1.0 - h).ln());
            }
        }
    }
    out
}
