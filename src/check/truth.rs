//! The right answers at one parameter draw, solved once and reused for every submission.

use super::*;
use crate::tolerances::{CHECK_SKIP_CONDITION, EXPONENT_STEP};

/// A configuration sample for checking Q, V and the equilibrium equation.
#[derive(Debug, Clone)]
pub(super) struct Sample {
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
    /// The time statics is solved at.
    pub(super) time: f64,
    /// The size each unknown is judged against when it is near zero: 1 rad for an angle, the
    /// length scale for a length, the loads' size (in the magnitude's own unit) for a magnitude.
    pub(super) unknown_scales: Vec<f64>,
    /// The length scale.
    pub(super) length: f64,
    /// The equilibrium: maximal coordinates and every coordinate's value.
    pub(super) p: Vec<f64>,
    pub(super) q: Vec<f64>,
    /// ∂r/∂q_j of every model point: `[point][coord]`.
    pub(super) velocity: Vec<Vec<[f64; 2]>>,
    /// ∂Q_j/∂(q, u) at the equilibrium: `[j][coordinates, then magnitudes]`.
    pub(super) dq: Vec<Vec<f64>>,
    /// The equilibrium first, then configurations and magnitudes around it.
    pub(super) samples: Vec<Sample>,
    /// The loads' size here (Σ |f| + Σ |M|/L): what a member's force is judged against.
    pub(super) force_scale: f64,
    /// Every member's force and every released unknown's value here, from the full solution
    /// (found when a member is first asked for).
    pub(super) members: std::sync::OnceLock<IndexMap<String, f64>>,
    /// Derivation-based wrong answers: (sentence, unknown values), found when a wrong answer
    /// first needs them.
    pub(super) variants: std::sync::OnceLock<Vec<(String, Vec<f64>)>>,
    /// Random states in motion and the right values there (the dynamics steps), found when
    /// first asked for.
    pub(super) dynamic: std::sync::OnceLock<Result<Vec<DynSample>, String>>,
}

impl Truth {
    /// Each member's axial force (tension positive) and each released unknown here.
    pub(super) fn member_values(&self, model: &Model) -> &IndexMap<String, f64> {
        self.members
            .get_or_init(|| match crate::solve::solve(model, &self.params) {
                Ok(s) => {
                    let mut m: IndexMap<String, f64> = s
                        .members
                        .iter()
                        .filter_map(|(n, x)| Some((n.clone(), x.force?)))
                        .collect();
                    for (n, r) in &s.released {
                        m.insert(n.clone(), r.value);
                    }
                    m
                }
                Err(_) => IndexMap::new(),
            })
    }

    /// The derivation-based wrong answers here (the virtual-work table re-solved with one
    /// term changed), found the first time they are asked for, within [`VARIANT_TIME`].
    pub(super) fn variants(&self, model: &Model) -> &[(String, Vec<f64>)] {
        self.variants.get_or_init(|| {
            let Ok(inst) = model.instantiate(&self.params) else {
                return Vec::new();
            };
            let Ok(eq) = Equilibrium::new_near(model, &inst, &self.q, &self.p) else {
                return Vec::new();
            };
            let Ok(ev) = eq.evaluate_at(&self.q, &self.samples[0].u, &self.p) else {
                return Vec::new();
            };
            let deadline = std::time::Instant::now() + VARIANT_TIME;
            if !model.magnitude_loads.is_empty()
                && model.unknowns.len() == model.magnitude_loads.len()
            {
                wrong_variants(model, &eq, &ev)
            } else if !model.unknowns.is_empty() {
                wrong_variants_nonlinear(model, &eq, &ev, deadline)
            } else {
                Vec::new()
            }
        })
    }

    /// Slot values for a formula in the parameters only (coordinates and magnitudes undefined).
    pub(super) fn param_vars(&self, model: &Model) -> Vec<f64> {
        let mut v = self.params.clone();
        v.extend(std::iter::repeat_n(
            f64::NAN,
            model.coords.len() + model.magnitude_loads.len(),
        ));
        extend_motion(&mut v, model);
        v
    }

    /// Slot values at a sample: parameters, its coordinates, its magnitudes.
    pub(super) fn sample_vars(&self, s: &Sample) -> Vec<f64> {
        let mut v = self.params.clone();
        v.extend(&s.q);
        v.extend(&s.u);
        v.extend(std::iter::repeat_n(f64::NAN, 2 * s.q.len()));
        v.push(self.time);
        v
    }
}

/// The motion slots of a statics state: no rates or accelerations (undefined), the time.
fn extend_motion(v: &mut Vec<f64>, model: &Model) {
    v.extend(std::iter::repeat_n(f64::NAN, 2 * model.coords.len()));
    v.push(model.time);
}

/// Parameters that are angles: written with `deg`, or giving an angle coordinate's value.
pub(super) fn angle_parameters(model: &Model) -> Vec<bool> {
    let mut out: Vec<bool> = model.params.iter().map(|p| p.in_degrees).collect();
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
    fill_params(model, |i, lo_hi| match lo_hi {
        Some((lo, hi)) => rng.uniform(lo, hi),
        None if angles[i] => given[i] + rng.uniform(-10f64.to_radians(), 10f64.to_radians()),
        None => given[i] * rng.uniform(0.5, 1.5),
    })
}

/// One corner of the parameters' ranges: bit k of `corner` picks the upper end of the k-th
/// ranged parameter. Parameters without a range keep their value.
pub(super) fn corner_params(model: &Model, given: &[f64], corner: u64) -> Result<Vec<f64>, Error> {
    let mut k = 0;
    fill_params(model, |i, lo_hi| match lo_hi {
        Some((lo, hi)) => {
            let up = corner >> (k % 64) & 1 == 1;
            k += 1;
            if up {
                hi
            } else {
                lo
            }
        }
        None => given[i],
    })
}

/// The parameters on the way from `from` to `to` (t from 0 to 1): the free ones interpolated,
/// the computed ones computed.
pub(super) fn between(model: &Model, from: &[f64], to: &[f64], t: f64) -> Result<Vec<f64>, Error> {
    fill_params(model, |i, _| from[i] + t * (to[i] - from[i]))
}

/// Fills the parameters in order: `free(i, range)` gives each free parameter's value (the
/// range evaluated at the values so far), a computed one is evaluated.
fn fill_params(
    model: &Model,
    mut free: impl FnMut(usize, Option<(f64, f64)>) -> f64,
) -> Result<Vec<f64>, Error> {
    let undefined = |name: &str, e: crate::expr::EvalError| {
        Error::new(
            ErrorKind::Expression,
            format!("parameters.{name}"),
            e.to_string(),
        )
    };
    let mut values: Vec<f64> = Vec::with_capacity(model.params.len());
    for (i, p) in model.params.iter().enumerate() {
        let v = match &p.range {
            Some([lo, hi]) => {
                let lo = lo.eval(&values).map_err(|e| undefined(&p.name, e))?;
                let hi = hi.eval(&values).map_err(|e| undefined(&p.name, e))?;
                free(i, Some((lo.min(hi), lo.max(hi))))
            }
            None if p.value.is_constant() => free(i, None),
            None => p.value.eval(&values).map_err(|e| undefined(&p.name, e))?,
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

/// Solves one draw by continuation from a solved one (`from`, the file's own solution), so that
/// every draw is on the branch the file's guesses select at the file's parameters (solved from
/// the guesses at a far draw, Newton may land on another equilibrium, or another assembly, and a
/// right answer would be marked wrong there). The parameters move from `from`'s to the draw's in
/// k steps, k such that no step moves a parameter by more than a quarter of its size (a fifth
/// of a radian for an angle), each solve starting from the last; then in 4k steps; last, from
/// the file's guesses.
pub(super) fn truth_from(
    model: &Model,
    params: &[f64],
    from: &Truth,
    angles: &[bool],
) -> Result<Truth, Error> {
    let far = params
        .iter()
        .zip(&from.params)
        .zip(angles)
        .map(|((to, at), &angle)| {
            if angle {
                (to - at).abs() / 0.2
            } else {
                let size = to.abs().max(at.abs());
                if size > 0.0 {
                    (to - at).abs() / (0.25 * size)
                } else {
                    0.0
                }
            }
        })
        .fold(0.0f64, f64::max);
    let k = (far.ceil() as usize).clamp(1, 8);
    let mut last = None;
    'steps: for steps in [k, 4 * k] {
        let mut at = (from.q.clone(), from.p.clone());
        for s in 1..=steps {
            let t = s as f64 / steps as f64;
            if s == steps {
                match truth(model, params, false, Some((&at.0, &at.1))) {
                    Ok(found) => return Ok(found),
                    Err(e) => {
                        last = Some(e);
                        continue 'steps;
                    }
                }
            }
            let Ok(p) = between(model, &from.params, params, t) else {
                continue 'steps;
            };
            match solve_only(model, &p, Some((&at.0, &at.1))) {
                Some(next) => at = next,
                None => continue 'steps,
            }
        }
    }
    truth(model, params, false, None).map_err(|e| last.unwrap_or(e))
}

/// Newton from a start near the equilibrium, without the solver's fallbacks (maximal
/// coordinates, homotopy from the guess) and for at most [`DRAW_TIME`]: a draw is reached from
/// a nearby solution by our own continuation, or skipped.
pub(super) fn quick_equilibrium(
    eq: &Equilibrium,
) -> Result<
    (
        crate::equilibrium::Evaluation,
        crate::solution::SolverReport,
        Vec<String>,
    ),
    Error,
> {
    crate::solve::equilibrium_with(
        eq,
        &crate::solve::Search {
            fallbacks: false,
            deadline: std::time::Instant::now() + DRAW_TIME,
        },
    )
}

/// Longest the library of wrong answers may take at one draw (a large mechanism's Newton
/// solves are left out past it).
pub(super) const VARIANT_TIME: std::time::Duration = std::time::Duration::from_millis(20);

/// Longest one draw's Newton run may take.
pub(super) const DRAW_TIME: std::time::Duration = std::time::Duration::from_secs(2);

/// The equilibrium problem at an instance, started from a known configuration (coordinates,
/// positions) or from the file's guesses.
fn set_up<'a>(
    model: &'a Model,
    inst: &'a crate::model::Instance,
    near: Option<(&[f64], &[f64])>,
) -> Result<Equilibrium<'a>, Error> {
    match near {
        Some((q, p)) => Equilibrium::new_near(model, inst, q, p),
        None => Equilibrium::new(model, inst),
    }
}

/// The equilibrium's coordinates and positions at `params`, nothing else.
fn solve_only(
    model: &Model,
    params: &[f64],
    near: Option<(&[f64], &[f64])>,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let inst = model.instantiate(params).ok()?;
    let eq = set_up(model, &inst, near).ok()?;
    let (ev, _, _) = quick_equilibrium(&eq).ok()?;
    Some((ev.q, ev.p))
}

/// Solves one draw and records everything the checks need; `near` starts the solve from a
/// known configuration (coordinates, positions) instead of the file's guesses.
pub(super) fn truth(
    model: &Model,
    params: &[f64],
    is_base: bool,
    near: Option<(&[f64], &[f64])>,
) -> Result<Truth, Error> {
    if model.is_elastic() {
        return elastic_truth(model, params);
    }
    let inst = model.instantiate(params)?;
    let eq = set_up(model, &inst, near)?;
    let (ev, report, _) = if is_base {
        equilibrium(&eq)?
    } else {
        quick_equilibrium(&eq)?
    };
    if !is_base && report.condition_number > CHECK_SKIP_CONDITION {
        return Err(Error::new(
            ErrorKind::Singular,
            "",
            "near a singular position",
        ));
    }
    let unknowns = ev.unknown_values(model);
    let l = inst.length_scale;
    let unknown_scales = unknown_scales(model, &eq, &ev);
    let velocity: Vec<Vec<[f64; 2]>> = (0..model.points.len())
        .map(|i| {
            ev.dpdq
                .iter()
                .map(|col| eq.k.layout().velocity(PointId::new(i), &ev.p, col))
                .collect()
        })
        .collect();
    let dq = match eq.derivatives(&ev) {
        Ok(m) => (0..m.nrows())
            .map(|j| m.row(j).iter().copied().collect())
            .collect(),
        Err(_) => Vec::new(),
    };
    // samples: the equilibrium, and configurations and magnitudes around it
    let mut rng = Rng::new(
        params
            .iter()
            .fold(17u64, |h, v| h.rotate_left(7) ^ v.to_bits()),
    );
    let mut samples = Vec::new();
    for k in 0..3 {
        let q: Vec<f64> =
            ev.q.iter()
                .zip(&model.coords)
                .map(|(v, c)| {
                    if k == 0 {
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
    Ok(Truth {
        time: model.time,
        params: params.to_vec(),
        unknowns,
        unknown_scales,
        length: l,
        p: ev.p.clone(),
        q: ev.q.clone(),
        velocity,
        dq,
        samples,
        force_scale: ev.load_size,
        members: std::sync::OnceLock::new(),
        variants: std::sync::OnceLock::new(),
        dynamic: std::sync::OnceLock::new(),
    })
}

/// A structure with elastic members at one draw: no coordinates or unknowns, its members'
/// small-displacement forces from the full solution (maximal coordinates: the minimal-coordinate evaluation
/// behind the other steps does not apply to it).
fn elastic_truth(model: &Model, params: &[f64]) -> Result<Truth, Error> {
    let s = crate::solve::solve(model, params)?;
    let inst = model.instantiate(params)?;
    let k = crate::kinematics::Kinematics::new(model, &inst);
    let p = model.positions(&s.poses);
    let l = inst.length_scale;
    // the applied loads' size (Σ |f| + Σ |M|/L), the members' own forces left out
    let force_scale = virtual_work::terms(&k)
        .iter()
        .filter(|t| !model.load(t.load).kind.is_elastic_link())
        .flat_map(|t| virtual_work::applied(&k, t, &p, 1.0))
        .map(|a| match a {
            Action::Force(_, f) => f[0].hypot(f[1]),
            Action::Couple(_, m) => m.abs() / l,
        })
        .sum();
    // graded against the small-displacement answer, the textbook's (the exact one differs
    // by the order of the displacements over the lengths)
    let members: IndexMap<String, f64> = s
        .members
        .iter()
        .filter_map(|(n, m)| Some((n.clone(), m.small_displacement.or(m.force)?)))
        .collect();
    Ok(Truth {
        time: model.time,
        params: params.to_vec(),
        unknowns: Vec::new(),
        unknown_scales: Vec::new(),
        length: l,
        p,
        q: Vec::new(),
        velocity: vec![Vec::new(); model.points.len()],
        dq: Vec::new(),
        samples: vec![Sample {
            q: Vec::new(),
            u: Vec::new(),
            forces: Vec::new(),
            scales: Vec::new(),
        }],
        force_scale,
        members: std::sync::OnceLock::from(members),
        variants: std::sync::OnceLock::from(Vec::new()),
        dynamic: std::sync::OnceLock::new(),
    })
}

/// The size each unknown is judged against near zero (see [`Truth::unknown_scales`]).
fn unknown_scales(
    model: &Model,
    eq: &Equilibrium,
    ev: &crate::equilibrium::Evaluation,
) -> Vec<f64> {
    let l = eq.k.inst.length_scale;
    model
        .unknowns
        .iter()
        .map(|(_, t)| match *t {
            UnknownTarget::Coordinate(c) => {
                if model.coords[c.index()].is_angle() {
                    1.0
                } else {
                    l
                }
            }
            UnknownTarget::Load(li) => {
                // the size of one unit of this magnitude, in the loads' measure (Σ|f| + Σ|M|/L)
                let unit: f64 = eq
                    .terms
                    .iter()
                    .filter(|t| t.load == li)
                    .map(|t| eq.load_size_of(t, &ev.p, 1.0))
                    .sum();
                if unit > 0.0 && ev.load_size > 0.0 {
                    ev.load_size / unit
                } else {
                    1.0
                }
            }
        })
        .collect()
}

/// ∂ln|u_i|/∂ln p_k of the right answers at one draw, by central differences of re-solves
/// started from the draw's own equilibrium.
pub(super) fn truth_exponents(model: &Model, t: &Truth) -> Vec<Vec<f64>> {
    let h = EXPONENT_STEP;
    let params = &t.params;
    let mut out = vec![vec![f64::NAN; params.len()]; t.unknowns.len()];
    for k in 0..params.len() {
        if params[k] == 0.0 {
            continue;
        }
        let at = |f: f64| -> Option<Vec<f64>> {
            let mut p = params.to_vec();
            p[k] *= f;
            // only the answers are needed here, not the samples and variants of a draw
            let inst = model.instantiate(&p).ok()?;
            let eq = Equilibrium::new_near(model, &inst, &t.q, &t.p).ok()?;
            let (ev, _, _) = quick_equilibrium(&eq).ok()?;
            Some(ev.unknown_values(model))
        };
        let (Some(up), Some(down)) = (at(1.0 + h), at(1.0 - h)) else {
            continue;
        };
        for i in 0..t.unknowns.len() {
            if up[i] != 0.0 && down[i] != 0.0 && up[i].signum() == down[i].signum() {
                out[i][k] =
                    (up[i].abs().ln() - down[i].abs().ln()) / ((1.0 + h).ln() - (1.0 - h).ln());
            }
        }
    }
    out
}
