//! The lecture's other half: Lagrange's equations of motion from the same kinematics as the
//! virtual work.
//!
//! At a state (q, q̇, t) the mechanism is assembled (p), its virtual displacements ∂p/∂q found
//! as for statics, and
//!
//! ```text
//!   M(q) q̈ + h(q, q̇) = Q(q, q̇, t)
//!   M = Σ_b m_b J_Gᵀ J_G + I_b J_φᵀ J_φ            (J_G = ∂r_G/∂q, J_φ = ∂φ_b/∂q)
//!   h = Σ_b m_b J_Gᵀ a_G⁰ + I_b J_φᵀ α⁰            (the accelerations with q̈ = 0)
//!   Q = Σ f · ∂r/∂q_j  over every load, the dashpots' −c·(rates) included
//! ```
//!
//! The accelerations with q̈ = 0 come from differentiating J(p) ṗ = [0; q̇] along the motion:
//! p̈⁰ = −J⁻¹ (J̇ ṗ), J̇ exact by dual numbers at p + ε ṗ. [`newton_euler`] finds q̈ again by
//! an independent route: each body's ΣF = m a_G and ΣM = I α with the joints' reactions as
//! unknowns.

pub mod forced;
pub mod modes;
pub(crate) mod newton_euler;
pub mod simulate;

use crate::error::{Error, ErrorKind};
use crate::kinematics::{assemble_checked, Kinematics};
use crate::model::Model;
use crate::virtual_work;
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// Most bodies a problem in motion may have: its kinematics and matrices are dense.
pub const MAX_BODIES: usize = 200;

/// The equations of motion at one state, M q̈ + h = Q.
#[derive(Debug, Clone)]
pub(crate) struct Motion {
    /// The mechanism's maximal coordinates there, ṗ, and p̈ with q̈ = 0.
    pub(crate) p: Vec<f64>,
    pub(crate) pdot: Vec<f64>,
    pub(crate) pddot0: Vec<f64>,
    /// ∂p/∂q_j.
    pub(crate) dpdq: Vec<Vec<f64>>,
    /// The mass matrix.
    pub(crate) mass: DMatrix<f64>,
    /// The velocity terms h(q, q̇).
    pub(crate) h: DVector<f64>,
    /// The loads' generalized forces at rest (springs, gravity, forces at time t).
    pub(crate) q_static: DVector<f64>,
    /// The dashpots' generalized forces at q̇.
    pub(crate) q_rate: DVector<f64>,
    /// The part of `q_static` from loads that store no energy (forces, couples, distributed
    /// loads, tethers): the work done on the mechanism from outside.
    pub(crate) q_external: DVector<f64>,
}

impl Motion {
    /// q̈ = M⁻¹ (Q − h), or `None` when M is singular.
    pub(crate) fn accelerations(&self) -> Option<DVector<f64>> {
        let rhs = &self.q_static + &self.q_rate - &self.h;
        self.mass.clone().lu().solve(&rhs)
    }
}

/// The equations of motion at one state, as the library reports them: M q̈ + h = Q, and q̈
/// both ways (Lagrange's equations, and Newton–Euler body by body).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EquationsOfMotion {
    /// The coordinates' names: the order of every vector and matrix.
    pub coordinates: Vec<String>,
    /// M(q), row by row.
    pub mass_matrix: Vec<Vec<f64>>,
    /// h(q, q̇): the velocity terms (centripetal and Coriolis).
    pub velocity_terms: Vec<f64>,
    /// Q(q, q̇, t): every load's generalized force, the dashpots' included.
    pub generalized_forces: Vec<f64>,
    /// The dashpots' part of Q.
    pub dashpot_forces: Vec<f64>,
    /// q̈ = M⁻¹ (Q − h).
    pub accelerations: Vec<f64>,
    /// q̈ from each body's ΣF = m a_G, ΣM = I α with the joints' reactions as unknowns.
    pub newton_euler_accelerations: Vec<f64>,
    /// T = ½ q̇ᵀ M q̇ here.
    pub kinetic_energy: f64,
    /// V here: springs, torsion springs, elastic links, gravity.
    pub potential_energy: f64,
}

/// The equations of motion of `model` at (q, q̇, t).
///
/// # Errors
/// As [`Dynamics::new`] and [`Dynamics::motion`]; a singular mass matrix.
pub(crate) fn equations_of_motion(
    model: &Model,
    params: &[f64],
    (q, qdot, t): (&[f64], &[f64], f64),
) -> Result<EquationsOfMotion, Error> {
    let n = model.coords.len();
    if q.len() != n || qdot.len() != n {
        return Err(Error::new(
            ErrorKind::Invalid,
            "coordinates",
            format!("expected {n} coordinates and {n} rates"),
        ));
    }
    let d = Dynamics::new(model, params)?;
    let m = d.motion((q, qdot, t), &d.p0)?;
    let qdd = m.accelerations().ok_or_else(|| {
        Error::new(
            ErrorKind::Singular,
            "bodies",
            "the mass matrix is singular: some coordinate moves no mass",
        )
    })?;
    let ne = newton_euler::accelerations(&d, &m, t)?;
    let qd = DVector::from_column_slice(qdot);
    Ok(EquationsOfMotion {
        coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
        mass_matrix: (0..n)
            .map(|i| m.mass.row(i).iter().copied().collect())
            .collect(),
        velocity_terms: m.h.iter().copied().collect(),
        generalized_forces: (&m.q_static + &m.q_rate).iter().copied().collect(),
        dashpot_forces: m.q_rate.iter().copied().collect(),
        accelerations: qdd.iter().copied().collect(),
        newton_euler_accelerations: ne.iter().copied().collect(),
        kinetic_energy: 0.5 * qd.dot(&(&m.mass * &qd)),
        potential_energy: d.stored_energy(&m.p, t)?,
    })
}

/// The dynamics of a model at its parameters: what every state's evaluation shares.
#[derive(Debug, Clone)]
pub(crate) struct Dynamics<'m> {
    pub(crate) model: &'m Model,
    pub(crate) params: Vec<f64>,
    /// The unknown magnitudes, at their equilibrium values.
    pub(crate) u: Vec<f64>,
    /// Independent constraint rows.
    pub(crate) used: Vec<usize>,
    /// The file's configuration, assembled.
    pub(crate) p0: Vec<f64>,
    pub(crate) q0: Vec<f64>,
}

impl<'m> Dynamics<'m> {
    /// Sets up the dynamics at `params`: the mechanism assembled at the file's coordinates.
    ///
    /// # Errors
    /// A structure (nothing moves), a block whose inertia is needed and missing, counting and
    /// assembly errors; an unknown magnitude that statics cannot find (it is held at its
    /// equilibrium value).
    pub(crate) fn new(model: &'m Model, params: &[f64]) -> Result<Self, Error> {
        if model.bodies.len() > MAX_BODIES {
            return Err(Error::new(
                ErrorKind::Limit,
                "bodies",
                format!(
                    "{} bodies: dynamics is dense (the mass matrix, M⁻¹), at most {MAX_BODIES} bodies",
                    model.bodies.len()
                ),
            ));
        }
        if model.coords.is_empty() || model.is_elastic() {
            return Err(Error::new(
                ErrorKind::IllPosed,
                "coordinates",
                "this problem has no coordinates (a structure): nothing moves",
            ));
        }
        // an unknown magnitude holds its equilibrium value (the one statics finds)
        let u: Vec<f64> = if model.magnitude_loads.is_empty() {
            Vec::new()
        } else {
            let s = crate::solve::solve(model, params)?;
            model
                .magnitude_loads
                .iter()
                .map(|&l| s.unknowns.get(&model.load(l).name).copied().unwrap_or(0.0))
                .collect()
        };
        let inst = model.instantiate(params)?;
        let k = Kinematics::new(model, &inst);
        let assembly = assemble_checked(&k, &inst.coords, &k.initial_guess())?;
        // a block's inertia is needed where some coordinate turns it
        let dpdq = k.dp_dq(&assembly.p, &assembly.used).unwrap_or_default();
        for (b, body) in model.bodies.iter().enumerate() {
            let turns = k
                .layout()
                .angle_col(crate::ids::BodyId::new(b))
                .is_some_and(|c| dpdq.iter().any(|col| col[c] != 0.0));
            if inst.inertias[b].is_none() && turns {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    format!("{}.inertia", body.path),
                    format!(
                        "block \"{}\" has a mass but no inertia: dynamics needs its moment of inertia about its mass centre",
                        body.name
                    ),
                )
                .hint("give \"inertia\" (0 for a point mass)"));
            }
        }
        Ok(Dynamics {
            model,
            u,
            params: params.to_vec(),
            used: assembly.used,
            p0: assembly.p,
            q0: assembly.q,
        })
    }

    /// The equations of motion at (q, q̇, t), the position analysis starting from `near`.
    ///
    /// # Errors
    /// The mechanism does not assemble at q, or the coordinates stop parametrizing it.
    pub(crate) fn motion(
        &self,
        (q, qdot, t): (&[f64], &[f64], f64),
        near: &[f64],
    ) -> Result<Motion, Error> {
        let model = self.model;
        let inst = model.instantiate_at(&self.params, t)?;
        let k = Kinematics::new(model, &inst);
        let g = k.layout();
        let p = k.assemble_at(q, near, 50)?;
        let singular = || {
            Error::new(
                ErrorKind::Singular,
                "coordinates",
                "the coordinates stop parametrizing the mechanism here (a singular position)",
            )
        };
        let dpdq = k.dp_dq(&p, &self.used).ok_or_else(singular)?;
        let n = q.len();
        let dim = p.len();
        let mut pdot = vec![0.0; dim];
        for (col, &v) in dpdq.iter().zip(qdot) {
            for (a, b) in pdot.iter_mut().zip(col) {
                *a += b * v;
            }
        }
        // p̈ with q̈ = 0: J p̈ = −J̇ ṗ, J̇ along ṗ by dual numbers
        let ps: Vec<Dual64> = p
            .iter()
            .zip(&pdot)
            .map(|(&v, &d)| Dual64::new(v, d))
            .collect();
        let jd = k.square_jacobian(&ps, &self.used);
        let mut rhs = vec![0.0; dim];
        for (r, value) in rhs.iter_mut().enumerate() {
            *value = -(0..dim).map(|c| jd[r * dim + c].eps * pdot[c]).sum::<f64>();
        }
        let lu = k.square_lu(&p, &self.used).ok_or_else(singular)?;
        let pddot0 = lu.solve(&rhs);
        // generalized forces: the loads at rest, the dashpots at ṗ
        let terms = virtual_work::terms(&k);
        let table = virtual_work::term_table(&k, &terms, &p, &self.u, &dpdq);
        let q_static = DVector::from_vec(virtual_work::generalized_forces(&table, n));
        let mut q_external = DVector::zeros(n);
        for (t, row) in terms.iter().zip(&table) {
            if !stores_energy(model.load(t.load).kind.kind_name()) {
                for (j, v) in row.iter().enumerate() {
                    q_external[j] += v;
                }
            }
        }
        let mut q_rate = DVector::zeros(n);
        for t in &terms {
            let actions = inst.load(t.load).rate_applied(t.part, g, &p, &pdot);
            for (j, col) in dpdq.iter().enumerate() {
                q_rate[j] += virtual_work::work(g, &actions, &p, col);
            }
        }
        // M and h, body by body
        let mut mass = DMatrix::zeros(n, n);
        let mut h = DVector::zeros(n);
        for (b, _) in model.bodies.iter().enumerate() {
            let Some((m, at)) = inst.masses[b] else {
                continue;
            };
            let inertia = inst.inertias[b].unwrap_or(0.0);
            let jg: Vec<[f64; 2]> = dpdq.iter().map(|c| g.velocity(at, &p, c)).collect();
            let a0 = g.acceleration(at, &p, &pdot, &pddot0);
            let body = crate::ids::BodyId::new(b);
            let angle = g.angle_col(body);
            let jphi: Vec<f64> = dpdq.iter().map(|c| angle.map_or(0.0, |a| c[a])).collect();
            let alpha0 = angle.map_or(0.0, |a| pddot0[a]);
            for i in 0..n {
                for j in 0..n {
                    mass[(i, j)] += m * (jg[i][0] * jg[j][0] + jg[i][1] * jg[j][1])
                        + inertia * jphi[i] * jphi[j];
                }
                h[i] += m * (jg[i][0] * a0[0] + jg[i][1] * a0[1]) + inertia * jphi[i] * alpha0;
            }
        }
        Ok(Motion {
            p,
            pdot,
            pddot0,
            dpdq,
            mass,
            h,
            q_static,
            q_rate,
            q_external,
        })
    }

    /// The potential energy at p: springs, torsion springs, elastic links and gravity (what
    /// stores energy); forces and couples are external work, not counted here.
    pub(crate) fn stored_energy(&self, p: &[f64], t: f64) -> Result<f64, Error> {
        let inst = self.model.instantiate_at(&self.params, t)?;
        let k = Kinematics::new(self.model, &inst);
        let mut v = 0.0;
        for term in virtual_work::terms(&k) {
            if stores_energy(self.model.load(term.load).kind.kind_name()) {
                v += inst
                    .load(term.load)
                    .potential(term.part, k.layout(), p, 1.0);
            }
        }
        Ok(v)
    }
}

/// Whether a load of this kind stores energy (its work is −ΔV) rather than doing work on the
/// mechanism from outside.
fn stores_energy(kind: &str) -> bool {
    matches!(
        kind,
        "gravity" | "spring" | "torsion_spring" | "elastic link"
    )
}
