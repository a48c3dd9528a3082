//! Vibration about the equilibrium: M ẍ + C ẋ + K x = 0 for the small motion x = q − q₀, with
//! M the mass matrix there, K = −∂Q/∂q (springs, gravity and the geometric stiffness, exact)
//! and C = −∂Q/∂q̇ (the dashpots). The natural frequencies and mode shapes solve K v = ω² M v
//! (through the Cholesky factor of M: a symmetric eigenproblem); the damped motion's
//! eigenvalues are those of the first-order form [[0, I], [−M⁻¹K, −M⁻¹C]], each pair
//! λ = −ζω ± iω√(1 − ζ²) giving a damping ratio ζ.

use super::Dynamics;
use crate::error::{Error, ErrorKind};
use crate::model::Model;
use indexmap::IndexMap;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// The modes of vibration about an equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modes {
    /// The coordinates linearized about (the equilibrium).
    pub equilibrium: IndexMap<String, f64>,
    /// Whether every mode oscillates or decays (no negative stiffness).
    pub stable: bool,
    /// A sentence on the equilibrium's stability.
    pub statement: String,
    /// The modes, lowest first.
    pub modes: Vec<Mode>,
    /// M, rows and columns in the coordinates' order.
    pub mass_matrix: Vec<Vec<f64>>,
    /// C = −∂Q/∂q̇ (the dashpots).
    pub damping_matrix: Vec<Vec<f64>>,
    /// K = −∂Q/∂q (geometric stiffness included).
    pub stiffness_matrix: Vec<Vec<f64>>,
    /// The coordinates' names, the order of the matrices.
    pub coordinates: Vec<String>,
}

/// One mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// The undamped natural frequency ω (rad/s); for an unstable mode, 0.
    pub omega: f64,
    /// ω / 2π.
    pub frequency_hz: f64,
    /// ζ of the damped motion's eigenvalue pair nearest this mode (0 without dashpots; ≥ 1
    /// for an overdamped mode).
    pub damping_ratio: f64,
    /// The damped frequency ω √(1 − ζ²) (0 when overdamped).
    pub damped_omega: f64,
    /// For an unstable mode, its divergence rate √(−ω²) (the motion grows as e^{rate·t}).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_rate: Option<f64>,
    /// The mode shape, by coordinate, its largest component 1.
    pub shape: IndexMap<String, f64>,
}

impl Modes {
    /// The readable report: the equilibrium, M, C, K and each mode.
    pub fn text(&self) -> String {
        use crate::fmt::fmt_num;
        use std::fmt::Write as _;
        let mut o = String::new();
        let eq: Vec<String> = self
            .equilibrium
            .iter()
            .map(|(n, v)| format!("{n} = {}", fmt_num(*v)))
            .collect();
        let _ = writeln!(o, "Modes about the equilibrium {}", eq.join(", "));
        let _ = writeln!(o, "  {}", self.statement);
        for (name, m) in [
            ("M (mass)", &self.mass_matrix),
            ("C (damping, −∂Q/∂q̇)", &self.damping_matrix),
            ("K (stiffness, −∂Q/∂q)", &self.stiffness_matrix),
        ] {
            let _ = writeln!(
                o,
                "\n{name}, rows and columns {}",
                self.coordinates.join(", ")
            );
            for row in m {
                let cells: Vec<String> =
                    row.iter().map(|v| format!("{:>14}", fmt_num(*v))).collect();
                let _ = writeln!(o, "  {}", cells.join(" "));
            }
        }
        let _ = writeln!(o);
        for (i, m) in self.modes.iter().enumerate() {
            let shape: Vec<String> = m
                .shape
                .iter()
                .map(|(n, v)| format!("{n} {}", fmt_num(*v)))
                .collect();
            match m.divergence_rate {
                Some(r) => {
                    let _ = writeln!(
                        o,
                        "mode {}: unstable, divergence rate {} 1/s; shape {}",
                        i + 1,
                        fmt_num(r),
                        shape.join(", ")
                    );
                }
                None => {
                    let _ = writeln!(
                        o,
                        "mode {}: ω = {} rad/s ({} Hz), damping ratio {}, damped ω = {} rad/s; shape {}",
                        i + 1,
                        fmt_num(m.omega),
                        fmt_num(m.frequency_hz),
                        fmt_num(m.damping_ratio),
                        fmt_num(m.damped_omega),
                        shape.join(", ")
                    );
                }
            }
        }
        o
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// The modes about the equilibrium of `model` at `params` (solved first).
///
/// # Errors
/// The statics solve's errors; a mass matrix that is not positive definite (a coordinate
/// that moves no mass).
pub(crate) fn modes(model: &Model, params: &[f64]) -> Result<Modes, Error> {
    let Linear {
        q0,
        mass,
        damping,
        stiffness,
        ..
    } = linearize(model, params)?;
    let n = q0.len();
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    if !(mass
        .iter()
        .chain(&stiffness)
        .chain(&damping)
        .all(|v| v.is_finite()))
    {
        return Err(Error::new(
            ErrorKind::Singular,
            "coordinates",
            "the mass, damping or stiffness matrix is not finite at the equilibrium",
        ));
    }
    let chol = mass.clone().cholesky().ok_or_else(|| {
        let still = (0..n)
            .filter(|&i| mass[(i, i)] <= 1e-14 * mass.amax().max(f64::MIN_POSITIVE))
            .map(|i| names[i].as_str())
            .collect::<Vec<_>>();
        Error::new(
            ErrorKind::Singular,
            "bodies",
            if still.is_empty() {
                "the mass matrix is not positive definite: some motion of the coordinates moves no mass".to_string()
            } else {
                format!(
                    "the mass matrix is singular: {} moves no mass",
                    crate::error::quoted_list(still)
                )
            },
        )
        .hint("give the bodies that move a mass (and an inertia where they turn)")
    })?;
    // L⁻¹ K L⁻ᵀ
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| Error::new(ErrorKind::Singular, "bodies", "the mass matrix is singular"))?;
    let a = &linv * &stiffness * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let lambdas = state_space_eigenvalues(&mass, &damping, &stiffness);
    let pairs = damped_pairs(&lambdas);
    let scale = stiffness.amax().max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(n);
    let mut used = vec![false; pairs.len()];
    let mut stable = true;
    for &i in &order {
        let w2 = eig.eigenvalues[i];
        let y = eig.eigenvectors.column(i).into_owned();
        let v = linv.transpose() * y;
        let big = v
            .iter()
            .copied()
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        let shape: IndexMap<String, f64> = names
            .iter()
            .zip(v.iter())
            .map(|(nm, x)| (nm.clone(), if big != 0.0 { x / big } else { *x }))
            .collect();
        let unstable = w2 < -1e-12 * scale;
        stable &= !unstable;
        let omega = if unstable { 0.0 } else { w2.max(0.0).sqrt() };
        // the damped pair whose natural frequency is nearest this mode's
        let best = pairs
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .min_by(|a, b| (a.1 .0 - omega).abs().total_cmp(&(b.1 .0 - omega).abs()))
            .map(|(k, x)| (k, *x));
        let (zeta, damped) = match best {
            Some((k, (_, z, wd))) if !unstable => {
                used[k] = true;
                (z, wd)
            }
            _ => (0.0, omega),
        };
        out.push(Mode {
            omega,
            frequency_hz: omega / (2.0 * std::f64::consts::PI),
            damping_ratio: zeta,
            damped_omega: damped,
            divergence_rate: unstable.then(|| (-w2).sqrt()),
            shape,
        });
    }
    let statement = statement(stable, &out);
    Ok(Modes {
        equilibrium: names.iter().cloned().zip(q0.iter().copied()).collect(),
        stable,
        statement,
        modes: out,
        mass_matrix: rows(&mass),
        damping_matrix: rows(&damping),
        stiffness_matrix: rows(&stiffness),
        coordinates: names,
    })
}

/// The eigenvalues of the state-space matrix [[0, I], [−M⁻¹K, −M⁻¹C]]: the damped motion's.
fn state_space_eigenvalues(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Vec<Complex<f64>> {
    let n = mass.nrows();
    let minv = mass
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(n, n));
    let mut state = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        state[(i, n + i)] = 1.0;
    }
    let mk = -&minv * stiffness;
    let mc = -&minv * damping;
    for i in 0..n {
        for j in 0..n {
            state[(n + i, j)] = mk[(i, j)];
            state[(n + i, n + j)] = mc[(i, j)];
        }
    }
    state.complex_eigenvalues().iter().copied().collect()
}

/// What the modes say of the equilibrium.
fn statement(stable: bool, out: &[Mode]) -> String {
    if stable {
        format!(
            "stable: {} about the equilibrium",
            if out.len() == 1 {
                "the mode oscillates (or decays)".to_string()
            } else {
                format!("all {} modes oscillate (or decay)", out.len())
            }
        )
    } else {
        let rates: Vec<String> = out
            .iter()
            .filter_map(|m| m.divergence_rate)
            .map(crate::fmt::fmt_num)
            .collect();
        format!(
            "unstable: K has a negative eigenvalue, so a small disturbance grows (divergence rate {} 1/s, an imaginary frequency)",
            rates.join(", ")
        )
    }
}

/// The motion linearized about the equilibrium.
pub(crate) struct Linear<'m> {
    /// The equilibrium's coordinates and maximal coordinates.
    pub(crate) q0: Vec<f64>,
    pub(crate) p: Vec<f64>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) damping: DMatrix<f64>,
    pub(crate) stiffness: DMatrix<f64>,
    pub(crate) dynamics: Dynamics<'m>,
}

/// M, C = −∂Q/∂q̇ and K = −∂Q/∂q (exact: the statics Jacobian, geometric stiffness included)
/// at the equilibrium of `model` at `params` (solved first), at `settings.time`.
///
/// # Errors
/// The statics solve's errors, and the dynamics' set-up errors.
pub(crate) fn linearize<'m>(model: &'m Model, params: &[f64]) -> Result<Linear<'m>, Error> {
    let sol = crate::solve::solve(model, params)?;
    let q0: Vec<f64> = model
        .coords
        .iter()
        .map(|c| sol.coordinates.get(&c.name).copied().unwrap_or(0.0))
        .collect();
    let d = Dynamics::new(model, params)?;
    let n = q0.len();
    let p_near = model.positions(&sol.poses);
    let t = model.time;
    let zero = vec![0.0; n];
    let at_rest = d.motion((&q0, &zero, t), &p_near)?;
    let inst = model.instantiate_at(params, t)?;
    let eq = crate::equilibrium::Equilibrium::new_near(model, &inst, &q0, &at_rest.p)?;
    let ev = eq.evaluate_at(&q0, &d.u, &at_rest.p)?;
    let dq = eq.derivatives(&ev)?;
    let stiffness = DMatrix::from_fn(n, n, |i, j| -dq[(i, j)]);
    // C = −∂Q/∂q̇: the dashpots' forces are linear in q̇
    let mut damping = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let m = d.motion((&q0, &e, t), &at_rest.p)?;
        for i in 0..n {
            damping[(i, j)] = -m.q_rate[i];
        }
    }
    Ok(Linear {
        q0,
        p: at_rest.p,
        mass: at_rest.mass,
        damping,
        stiffness,
        dynamics: d,
    })
}

/// The damped eigenvalues grouped by mode: each complex pair (λ, λ̄) is (ω_n = |λ|, ζ =
/// −Re λ/|λ|, ω_d = |Im λ|); the real ones (overdamped or neutral) paired in order, two real
/// roots r1, r2 giving ω_n = √(r1 r2), ζ = −(r1 + r2)/(2 ω_n).
fn damped_pairs(lambdas: &[Complex<f64>]) -> Vec<(f64, f64, f64)> {
    let scale = lambdas.iter().fold(0.0f64, |a, l| a.max(l.norm()));
    let tiny = 1e-10 * scale.max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    let mut reals: Vec<f64> = Vec::new();
    for l in lambdas {
        if l.im > tiny {
            let wn = l.norm();
            out.push((wn, -l.re / wn, l.im));
        } else if l.im.abs() <= tiny {
            reals.push(l.re);
        }
    }
    reals.sort_by(f64::total_cmp);
    for pair in reals.chunks(2) {
        if let [r1, r2] = *pair {
            let wn = (r1 * r2).max(0.0).sqrt();
            let zeta = if wn > 0.0 {
                -(r1 + r2) / (2.0 * wn)
            } else {
                0.0
            };
            out.push((wn, zeta, 0.0));
        }
    }
    out
}
