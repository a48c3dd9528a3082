//! The equilibrium problem at one parameter instance: the unknowns z (coordinates and load
//! magnitudes), the generalized forces Q(z) and their exact Jacobian ∂Q/∂z.
//!
//! [`Equilibrium`] holds no state that changes: every evaluation says where its position
//! analysis starts. The problems argmin's Executor runs are their own types, each owning what
//! it carries from one iterate to the next: [`Reduced`] (Newton on Q(z) = 0, with its warm
//! start) and [`Homotopy`] (a continuation stage wrapping it). Positions, multipliers and
//! magnitudes at once are the sparse engine's ([`crate::engine`]).

mod homotopy;
mod reduced;

pub(crate) use homotopy::Homotopy;
pub(crate) use reduced::Reduced;

use crate::elements::joint::Component;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::ids::JointId;
use crate::kinematics::{assemble_checked, Assembly, Kinematics};
use crate::model::{Instance, Model, UnknownTarget};
use crate::scalar::same_bits;
use crate::tolerances::{SCALE_FLOOR, STEP_LIMIT_ANGLE, STEP_LIMIT_LENGTH};
use crate::virtual_work::{self, Term};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// ∂Q/∂(q, u) with the p and u it was computed at.
type KeptDerivatives = (Vec<f64>, Vec<f64>, DMatrix<f64>);

/// Everything evaluated at one configuration.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    /// Maximal coordinates.
    pub(crate) p: Vec<f64>,
    /// All coordinate values.
    pub(crate) q: Vec<f64>,
    /// Unknown magnitudes.
    pub(crate) u: Vec<f64>,
    /// ∂p/∂q_j.
    pub(crate) dpdq: Vec<Vec<f64>>,
    /// Term × coordinate contributions.
    pub(crate) table: Vec<Vec<f64>>,
    /// Q_j.
    pub(crate) forces: Vec<f64>,
    /// Scale of each Q_j.
    pub(crate) scales: Vec<f64>,
    /// The size of the loads here: Σ |f| over the forces they apply, plus Σ |M|/L over their
    /// couples (unknown magnitudes at their values).
    pub(crate) load_size: f64,
    /// The factorized square system [Φ_p(used); s_p] at p that gave ∂p/∂q, when this
    /// evaluation made it: [`Equilibrium::released_reactions`] solves with its transpose.
    pub(crate) square: Option<crate::kinematics::SquareLu<f64>>,
}

impl Evaluation {
    /// The configuration (p, q, u) alone, with no derivatives or virtual-work table: what the
    /// sparse engine hands the cross-check, which reads nothing else.
    pub(crate) fn configuration(p: Vec<f64>, q: Vec<f64>, u: Vec<f64>) -> Evaluation {
        Evaluation {
            p,
            q,
            u,
            dpdq: Vec::new(),
            table: Vec::new(),
            forces: Vec::new(),
            scales: Vec::new(),
            load_size: 0.0,
            square: None,
        }
    }

    /// The values of the model's unknowns (coordinates and load magnitudes) here, in
    /// `Model::unknowns` order.
    pub(crate) fn unknown_values(&self, model: &Model) -> Vec<f64> {
        model
            .unknowns
            .iter()
            .map(|(_, t)| match *t {
                UnknownTarget::Coordinate(c) => self.q[c.index()],
                UnknownTarget::Load(l) => self.u[model.load(l).unknown.unwrap_or(0)],
            })
            .collect()
    }
}

/// The equilibrium problem at one parameter instance.
pub(crate) struct Equilibrium<'a> {
    pub(crate) k: Kinematics<'a>,
    /// The virtual-work terms.
    pub(crate) terms: Vec<Term>,
    /// Independent constraint rows.
    pub(crate) used: Vec<usize>,
    /// The assembly at the starting point.
    pub(crate) assembly: Assembly,
    /// Coordinate values (guesses for the unknown ones).
    pub(crate) q0: Vec<f64>,
    /// The unknown coordinates, in `Model::unknowns` order, as (position in z, coordinate).
    pub(crate) z_coords: Vec<(usize, usize)>,
    /// The unknown magnitudes, as (position in z, magnitude index).
    pub(crate) z_mags: Vec<(usize, usize)>,
    /// The last ∂Q/∂(q, u) computed, with the p and u it was computed at: the condition number
    /// and the stability ask for it at the same answer (p and u fix the rest of an evaluation).
    last_derivatives: std::cell::RefCell<Option<KeptDerivatives>>,
}

impl<'a> Equilibrium<'a> {
    /// Sets up the problem and assembles the mechanism at the starting coordinates.
    ///
    /// # Errors
    /// Counting errors, an assembly that does not close, a singular parametrization.
    pub(crate) fn new(model: &'a Model, inst: &'a Instance) -> Result<Self, Error> {
        let k = Kinematics::new(model, inst);
        let p0 = k.initial_guess();
        Self::assembled_from(k, &inst.coords, &p0)
    }

    /// Sets up the problem starting from a known configuration instead of the file's guesses:
    /// the unknown coordinates start at their values in `q` (the known ones are the instance's)
    /// and the position analysis at `p` — continuation from a nearby solution.
    ///
    /// # Errors
    /// As [`Equilibrium::new`].
    pub(crate) fn new_near(
        model: &'a Model,
        inst: &'a Instance,
        q: &[f64],
        p: &[f64],
    ) -> Result<Self, Error> {
        let k = Kinematics::new(model, inst);
        let q0: Vec<f64> = inst
            .coords
            .iter()
            .zip(&model.coords)
            .zip(q)
            .map(|((given, c), near)| if c.unknown { *near } else { *given })
            .collect();
        Self::assembled_from(k, &q0, p)
    }

    fn assembled_from(k: Kinematics<'a>, q0: &[f64], p0: &[f64]) -> Result<Self, Error> {
        let model = k.model;
        if model.is_elastic() {
            // its degrees of freedom are the members' stretches, which no coordinate names
            return Err(Error::new(
                ErrorKind::IllPosed,
                "joints",
                "a structure with elastic members is solved in maximal coordinates only (the nodes' displacements); this minimal-coordinate route does not apply to it",
            )
            .hint("solve it (virtwork solve): every member force, the deformation and the small-displacement answer are reported"));
        }
        let assembly = assemble_checked(&k, q0, p0)?;
        let terms = virtual_work::terms(&k);
        let mut z_coords = Vec::new();
        let mut z_mags = Vec::new();
        for (z, (_, t)) in model.unknowns.iter().enumerate() {
            match *t {
                UnknownTarget::Coordinate(c) => z_coords.push((z, c.index())),
                UnknownTarget::Load(l) => {
                    z_mags.push((z, model.load(l).unknown.unwrap_or(0)));
                }
            }
        }
        let n = assembly.dof;
        let nz = model.unknowns.len();
        // no unknowns at all: evaluate whether the given configuration is in equilibrium
        if nz != n && nz != 0 {
            let names = quoted_list(model.unknowns.iter().map(|(n, _)| n.as_str()));
            let plural = crate::error::plural;
            let mut e = Error::new(
                ErrorKind::IllPosed,
                "unknowns",
                format!(
                    "{} but {} ({names})",
                    plural(n, "degree of freedom"),
                    plural(nz, "unknown")
                ),
            );
            e = if nz > n {
                e.hint(format!("virtual work gives one equation per degree of freedom: remove {} unknown{}, or release a joint to add a degree of freedom", nz - n, if nz - n == 1 { "" } else { "s" }))
            } else if nz == 0 {
                e.hint("list what to find in \"unknowns\": a load magnitude (a reaction, a tension) or a coordinate")
            } else {
                e.hint(format!(
                    "add {} unknown{}: a load magnitude or a coordinate",
                    n - nz,
                    if n - nz == 1 { "" } else { "s" }
                ))
            };
            return Err(e);
        }
        Ok(Equilibrium {
            used: assembly.used.clone(),
            q0: assembly.q.clone(),
            k,
            terms,
            assembly,

            z_coords,
            z_mags,
            last_derivatives: std::cell::RefCell::new(None),
        })
    }

    /// Number of unknowns.
    pub(crate) fn nz(&self) -> usize {
        self.z_coords.len() + self.z_mags.len()
    }

    /// Number of magnitude unknowns.
    pub(crate) fn nu(&self) -> usize {
        self.k.model.magnitude_loads.len()
    }

    /// All coordinate values q (the unknown ones from z) and the magnitudes u at z.
    pub(crate) fn split(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut q = self.q0.clone();
        let mut u = vec![0.0; self.nu()];
        for &(zi, c) in &self.z_coords {
            q[c] = z[zi];
        }
        for &(zi, m) in &self.z_mags {
            u[m] = z[zi];
        }
        (q, u)
    }

    /// The starting point z0.
    pub(crate) fn z0(&self) -> Vec<f64> {
        let mut z = vec![0.0; self.nz()];
        for &(zi, c) in &self.z_coords {
            z[zi] = self.q0[c];
        }
        z
    }

    /// Weight that makes Q_j a moment: L for length coordinates, 1 for angles.
    pub(crate) fn weight(&self, j: usize) -> f64 {
        if self.k.model.coords[j].is_angle() {
            1.0
        } else {
            self.k.inst.length_scale
        }
    }

    /// The largest step Newton may take in each unknown: half a radian for an angle, half the
    /// length scale for a length, no limit for a magnitude (so that a guess stays on its
    /// branch).
    pub(crate) fn step_limits(&self) -> DVector<f64> {
        let mut lim = DVector::from_element(self.nz(), f64::INFINITY);
        for &(zi, c) in &self.z_coords {
            lim[zi] = if self.k.model.coords[c].is_angle() {
                STEP_LIMIT_ANGLE
            } else {
                STEP_LIMIT_LENGTH * self.k.inst.length_scale
            };
        }
        lim
    }

    /// Evaluates everything at z, the position analysis starting from `near` (a p where the
    /// mechanism is assembled on the intended branch).
    ///
    /// # Errors
    /// When the mechanism cannot be assembled at these coordinates or they stop parametrizing it.
    pub(crate) fn evaluate(&self, z: &[f64], near: &[f64]) -> Result<Evaluation, Error> {
        let (q, u) = self.split(z);
        self.evaluate_at(&q, &u, near)
    }

    /// Evaluates everything at the coordinate values `q` and magnitudes `u`, the position
    /// analysis starting from `near` (for checks away from equilibrium, and behind
    /// [`Equilibrium::evaluate`]).
    ///
    /// # Errors
    /// As [`Equilibrium::evaluate`].
    pub(crate) fn evaluate_at(
        &self,
        q: &[f64],
        u: &[f64],
        near: &[f64],
    ) -> Result<Evaluation, Error> {
        let (q, u) = (q.to_vec(), u.to_vec());
        let p = self.assembled_at(&q, near)?;
        let (dpdq, square) = self.k.dp_dq_with_lu(&p, &self.used).ok_or_else(|| {
            Error::new(
                ErrorKind::Singular,
                "coordinates",
                "the coordinates stop parametrizing the mechanism here (a singular position)",
            )
        })?;
        Ok(self.loads_at(p, q, u, dpdq, Some(square)))
    }

    /// The configuration p at the coordinate values `q`, the position analysis starting from
    /// `near`.
    ///
    /// # Errors
    /// [`ErrorKind::Assembly`] when the mechanism cannot be assembled there.
    pub(crate) fn assembled_at(&self, q: &[f64], near: &[f64]) -> Result<Vec<f64>, Error> {
        // from a warm start Newton closes the loops in a few iterations; a trial point that
        // needs more than 30 is a step too far, and the line search shortens it
        self.k.assemble_at(q, near, 30)
    }

    /// `ev` with the magnitudes `u` instead of its own: the position analysis and ∂p/∂q are
    /// kept (they do not depend on the magnitudes), the loads' terms are evaluated again. The
    /// same as evaluating afresh at ev's coordinates from ev's p.
    pub(crate) fn with_magnitudes(&self, ev: &Evaluation, u: &[f64]) -> Evaluation {
        let square = ev.square.clone();
        self.loads_at(
            ev.p.clone(),
            ev.q.clone(),
            u.to_vec(),
            ev.dpdq.clone(),
            square,
        )
    }

    /// What the loads do at the configuration p (coordinates q, ∂p/∂q `dpdq`) with the
    /// magnitudes u.
    fn loads_at(
        &self,
        p: Vec<f64>,
        q: Vec<f64>,
        u: Vec<f64>,
        dpdq: Vec<Vec<f64>>,
        square: Option<crate::kinematics::SquareLu<f64>>,
    ) -> Evaluation {
        let table = virtual_work::term_table(&self.k, &self.terms, &p, &u, &dpdq);
        let n = self.k.coords.len();
        let forces = virtual_work::generalized_forces(&table, n);
        let scales = virtual_work::term_scales(&self.k, &self.terms, &p, &u, &dpdq);
        let load_size = self.load_size(&p, &u);
        Evaluation {
            p,
            q,
            u,
            dpdq,
            table,
            forces,
            scales,
            load_size,
            square,
        }
    }

    /// ∂Q/∂(q_a, u_b) at an evaluated configuration, in dual numbers: returns the n×(nq + nu)
    /// matrix whose columns are ∂Q/∂q_j for every coordinate j, then ∂Q/∂u_i.
    pub(crate) fn derivatives(&self, ev: &Evaluation) -> Result<DMatrix<f64>, Error> {
        match self.kept(ev) {
            Some(d) => Ok(d),
            None => self.derivatives_at(ev, true),
        }
    }

    /// ∂Q/∂q alone (the n×n block of [`Equilibrium::derivatives`], the same numbers): what the
    /// stability needs, without the columns of the magnitudes where nothing has computed them.
    pub(crate) fn coordinate_derivatives(&self, ev: &Evaluation) -> Result<DMatrix<f64>, Error> {
        let n = self.k.coords.len();
        match self.kept(ev) {
            Some(d) if d.ncols() == n => Ok(d),
            Some(d) => Ok(d.columns(0, n).into_owned()),
            None => self.derivatives_at(ev, false),
        }
    }

    /// The ∂Q/∂(q, u) kept by [`Equilibrium::derivatives_kept`], where it was taken at `ev`'s p
    /// and u (bit for bit).
    fn kept(&self, ev: &Evaluation) -> Option<DMatrix<f64>> {
        let kept = self.last_derivatives.borrow();
        let (p, u, d) = kept.as_ref()?;
        (same_bits(p, &ev.p) && same_bits(u, &ev.u)).then(|| d.clone())
    }

    /// [`Equilibrium::derivatives`], kept for the next call at the same p and u (the answer's:
    /// the condition number asks first, the stability next).
    fn derivatives_kept(&self, ev: &Evaluation) -> Result<DMatrix<f64>, Error> {
        let d = self.derivatives(ev)?;
        *self.last_derivatives.borrow_mut() = Some((ev.p.clone(), ev.u.clone(), d.clone()));
        Ok(d)
    }

    /// [`Equilibrium::derivatives`], computed; without the magnitudes' columns unless `with_u`.
    fn derivatives_at(&self, ev: &Evaluation, with_u: bool) -> Result<DMatrix<f64>, Error> {
        let n = self.k.coords.len();
        let nu = if with_u { self.nu() } else { 0 };
        let mut out = DMatrix::zeros(n, n + nu);
        // Q_j = G·(∂p/∂q_j) with G = Σ f·∂r/∂p. Along a direction with ṗ (= ∂p/∂q_c, or 0 for a
        // magnitude), dQ_j = Ġ·∂p/∂q_j + G·d(∂p/∂q_j), and d(∂p/∂q_j) = −J⁻¹ J̇ ∂p/∂q_j, so
        // G·d(∂p/∂q_j) = −(J⁻ᵀG)·J̇ ∂p/∂q_j. One adjoint solve μ = J⁻ᵀG serves every direction,
        // and J̇, Ġ come from dual numbers at p + ε ṗ: O(dim²) per direction, no solves.
        // on the dimensionless system M = W J C: J⁻ᵀ G = W M⁻ᵀ (C G), by an LU of Mᵀ itself.
        // (Solving with the LU of M that ∂p/∂q made saves a factorization, but its round-off
        // differs: near a singular Jacobian that sent Newton's homotopy elsewhere, and on 6 of
        // 561 random closed mechanisms from far guesses to another equilibrium or none.)
        let dim = self.k.dim();
        let mut g = vec![0.0; dim];
        virtual_work::add_total_force(&self.k, &self.terms, &ev.p, &ev.u, &mut g);
        let mu: Vec<f64> = self
            .k
            .transposed_square_lu(&ev.p, &self.used)
            .ok_or_else(singular_here)?
            .solve(&g);
        let zero = vec![0.0; dim];
        // one set of buffers for every direction
        let (mut ps, mut u, mut gd, mut gdot, mut jd) = (
            Vec::with_capacity(dim),
            Vec::with_capacity(ev.u.len()),
            Vec::with_capacity(dim),
            Vec::with_capacity(dim),
            Vec::new(),
        );
        for col in 0..n + nu {
            let pdot = if col < n { &ev.dpdq[col] } else { &zero };
            ps.clear();
            ps.extend(ev.p.iter().zip(pdot).map(|(&v, &d)| Dual64::new(v, d)));
            u.clear();
            u.extend(
                ev.u.iter()
                    .enumerate()
                    .map(|(i, &v)| Dual64::new(v, if n + i == col { 1.0 } else { 0.0 })),
            );
            // Ġ
            gd.clear();
            gd.resize(dim, Dual64::from(0.0));
            virtual_work::add_total_force(&self.k, &self.terms, &ps, &u, &mut gd);
            gdot.clear();
            gdot.extend(gd.iter().map(|v| v.eps));
            // − μᵀ J̇ (only where p moves)
            if col < n {
                self.k.square_jacobian_into(&ps, &self.used, &mut jd);
                for (r, m) in mu.iter().enumerate() {
                    if *m != 0.0 {
                        for (k, gd) in gdot.iter_mut().enumerate() {
                            *gd -= m * jd[r * dim + k].eps;
                        }
                    }
                }
            }
            for (j, c) in ev.dpdq.iter().enumerate() {
                out[(j, col)] = gdot.iter().zip(c).map(|(a, b)| a * b).sum();
            }
        }
        Ok(out)
    }

    /// −∂V/∂q_j for every coordinate: the conservative generalized forces taken through the
    /// potential (differentiated exactly through the position analysis). Every load virtwork
    /// knows is conservative, so this must equal [`Evaluation::forces`].
    #[cfg(test)]
    pub(crate) fn potential_forces(&self, ev: &Evaluation) -> Result<Vec<f64>, Error> {
        let n = self.k.coords.len();
        let u: Vec<Dual64> = ev.u.iter().map(|&v| Dual64::from(v)).collect();
        let mut out = Vec::with_capacity(n);
        for j in 0..n {
            let q: Vec<Dual64> =
                ev.q.iter()
                    .enumerate()
                    .map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 }))
                    .collect();
            let ps = self
                .k
                .lift(&ev.p, &q, &self.used)
                .ok_or_else(singular_here)?;
            let v = self.terms.iter().fold(Dual64::from(0.0), |a, t| {
                a + virtual_work::term_potential(&self.k, t, &ps, &u)
            });
            out.push(-v.eps);
        }
        Ok(out)
    }

    /// The Jacobian of the weighted residual with respect to z.
    pub(crate) fn z_jacobian(&self, ev: &Evaluation) -> Result<DMatrix<f64>, Error> {
        Ok(self.z_jacobian_of(&self.derivatives(ev)?))
    }

    /// [`Equilibrium::z_jacobian`] at the answer: its ∂Q/∂(q, u) is kept for the stability.
    pub(crate) fn answer_z_jacobian(&self, ev: &Evaluation) -> Result<DMatrix<f64>, Error> {
        Ok(self.z_jacobian_of(&self.derivatives_kept(ev)?))
    }

    /// The weighted residual's Jacobian in z from ∂Q/∂(q, u).
    fn z_jacobian_of(&self, d: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.k.coords.len();
        let mut j = DMatrix::zeros(n, self.nz());
        for r in 0..n {
            let w = self.weight(r);
            for &(zi, c) in &self.z_coords {
                j[(r, zi)] = d[(r, c)] * w;
            }
            for &(zi, m) in &self.z_mags {
                j[(r, zi)] = d[(r, n + m)] * w;
            }
        }
        j
    }

    /// The overall scale: max_j w_j·scale_j (a moment), but never below
    /// [`SCALE_FLOOR`] × (the size of the loads) × L: where no loaded point moves (every load at
    /// a dead point of its motion) the terms vanish together with Q, and round-off divided by
    /// round-off is no measure of convergence.
    pub(crate) fn scale(&self, ev: &Evaluation) -> f64 {
        self.term_scale(ev)
            .max(SCALE_FLOOR * ev.load_size * self.k.inst.length_scale)
    }

    /// max_j w_j·scale_j: how much work the loads do per unit δq here.
    pub(crate) fn term_scale(&self, ev: &Evaluation) -> f64 {
        ev.scales
            .iter()
            .enumerate()
            .map(|(j, s)| s * self.weight(j))
            .fold(0.0, f64::max)
    }

    /// Whether no load does work in any virtual displacement here: every load that applies
    /// something moves through less than [`SCALE_FLOOR`] × L per unit δq (it sits at a dead
    /// point of its motion), so Q vanishes whatever the loads are.
    pub(crate) fn loads_do_no_work(&self, ev: &Evaluation) -> bool {
        let (g, l) = (self.k.layout(), self.k.inst.length_scale);
        let mut any = false;
        for t in &self.terms {
            let load = self.k.inst.load(t.load);
            let s = self.k.model.load(t.load).unknown.map_or(1.0, |i| ev.u[i]);
            let size = self.load_size_of(t, &ev.p, s);
            if size == 0.0 {
                continue;
            }
            any = true;
            let work = ev
                .dpdq
                .iter()
                .enumerate()
                .map(|(j, col)| load.scale(t.part, g, &ev.p, s.abs(), col) * self.weight(j))
                .fold(0.0, f64::max);
            if work >= SCALE_FLOOR * size * l {
                return false;
            }
        }
        any
    }

    /// Σ |f| + Σ |M|/L of what one term applies at p with magnitude factor s.
    pub(crate) fn load_size_of(&self, t: &Term, p: &[f64], s: f64) -> f64 {
        let l = self.k.inst.length_scale;
        virtual_work::applied(&self.k, t, p, s)
            .iter()
            .map(|a| match a {
                crate::elements::Action::Force(_, f) => f[0].hypot(f[1]),
                crate::elements::Action::Couple(_, m) => m.abs() / l,
            })
            .sum()
    }

    /// Σ |f| + Σ |M|/L of what the loads apply at p with magnitudes u.
    fn load_size(&self, p: &[f64], u: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|t| {
                let s = self.k.model.load(t.load).unknown.map_or(1.0, |i| u[i]);
                self.load_size_of(t, p, s)
            })
            .sum()
    }

    /// max_j w_j |Q_j|.
    pub(crate) fn residual_norm(&self, ev: &Evaluation) -> f64 {
        self.norm_of(&ev.forces)
    }

    /// max_j w_j |f_j| of generalized forces f.
    pub(crate) fn norm_of(&self, forces: &[f64]) -> f64 {
        forces
            .iter()
            .enumerate()
            .map(|(j, q)| (q * self.weight(j)).abs())
            .fold(0.0, f64::max)
    }

    pub(crate) fn relative(&self, ev: &Evaluation) -> f64 {
        self.relative_of(&ev.forces, ev)
    }

    /// The residual `forces` (Q here, or Q offset by a homotopy) relative to the scale of the
    /// terms at `ev`.
    pub(crate) fn relative_of(&self, forces: &[f64], ev: &Evaluation) -> f64 {
        let r = self.norm_of(forces);
        let s = self.scale(ev);
        if r == 0.0 {
            0.0
        } else if s > 0.0 {
            r / s
        } else {
            f64::INFINITY
        }
    }

    /// Reactions by virtual work: for each independent constraint row c, release it, give it a
    /// unit virtual displacement with every coordinate held (δp = J⁻¹ e_c), and solve
    /// R_c + δW_loads = 0. Returns (joint, component, value in the free-body convention).
    pub(crate) fn released_reactions(&self, ev: &Evaluation) -> Vec<(JointId, Component, f64)> {
        let (k, terms, used) = (&self.k, &self.terms, &self.used);
        let n = k.dim();
        let mut g = vec![0.0; n];
        virtual_work::add_total_force(k, terms, &ev.p, &ev.u, &mut g);
        // the work of the loads in the unit displacement δp = J⁻¹ e_i is g · J⁻¹ e_i =
        // (J⁻ᵀ g)_i: one transposed solve for every row, with the evaluation's LU of J where
        // it has it (the same p)
        let works = match &ev.square {
            Some(lu) => lu.solve_transposed(&g),
            None => match k.square_lu(&ev.p, used) {
                Some(lu) => lu.solve_transposed(&g),
                None => return Vec::new(),
            },
        };
        let mut out = Vec::with_capacity(used.len());
        for (&c, &work) in used.iter().zip(&works) {
            let mu = -work;
            let cr = &k.constraints[c];
            let v = k
                .inst
                .joint(cr.joint)
                .released(cr.component, mu, k.layout(), &ev.p);
            out.push((cr.joint, cr.component, v));
        }
        out
    }
}

fn singular_here() -> Error {
    Error::new(
        ErrorKind::Singular,
        "coordinates",
        "the coordinates stop parametrizing the mechanism here (a singular position)",
    )
}

pub(crate) fn to_argmin(e: Error) -> argmin::core::Error {
    argmin::core::Error::new(e)
}

#[cfg(test)]
mod tests {
    use super::Equilibrium;
    use crate::sample::Rng;
    use crate::Problem;

    /// Every problem file in problems/.
    fn bundled_names() -> Vec<String> {
        let dir = format!("{}/problems", env!("CARGO_MANIFEST_DIR"));
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json"))
            .collect();
        names.sort();
        assert!(names.len() >= 8, "{names:?}");
        names
    }

    fn bundled(name: &str) -> Problem {
        let path = format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"));
        Problem::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    fn parameter_sets(p: &Problem, n: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut out = vec![p.parameter_values().unwrap()];
        out.extend(p.parameter_draws(seed, n).unwrap());
        out
    }

    #[test]
    fn forces_equal_minus_gradient_of_potential() {
        for name in bundled_names() {
            let name = name.as_str();
            let p = bundled(name);
            let model = p.model();
            if model.is_elastic() {
                // no minimal coordinates (its members stretch): tests/structures.rs checks it
                continue;
            }
            let mut rng = Rng::new(42);
            for params in parameter_sets(&p, 10, 7) {
                let inst = model.instantiate(&params).unwrap();
                let eq = Equilibrium::new(model, &inst).unwrap();
                // perturb every coordinate from its starting value; unknown magnitudes random
                let q: Vec<f64> = inst
                    .coords
                    .iter()
                    .zip(&model.coords)
                    .map(|(v, c)| {
                        if c.is_angle() {
                            v + rng.uniform(-0.3, 0.3)
                        } else {
                            v + rng.uniform(-0.2, 0.2) * inst.length_scale
                        }
                    })
                    .collect();
                let u: Vec<f64> = (0..eq.nu()).map(|_| rng.uniform(-50.0, 50.0)).collect();
                let ev = eq.evaluate_at(&q, &u, &eq.assembly.p).unwrap();
                let from_v = eq.potential_forces(&ev).unwrap();
                for (j, (a, b)) in ev.forces.iter().zip(&from_v).enumerate() {
                    let scale = ev.scales[j].max(1e-300);
                    assert!(
                        (a - b).abs() <= 1e-11 * scale,
                        "{name} Q_{j}: f·∂r/∂q = {a:.17e}, −∂V/∂q = {b:.17e} (scale {scale:.3e}) at {params:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn exact_jacobian_of_q_matches_central_differences() {
        // ∂Q/∂q by dual numbers through the position analysis, against central differences, for
        // open chains, a closed loop and a mechanism with springs
        let fourbar = r#"{
          "bodies": [
            { "name": "crank", "type": "bar", "length": 1, "mass": 1 },
            { "name": "coupler", "type": "bar", "length": 2.5, "mass": 2, "guess": { "angle": 0.3 } },
            { "name": "rocker", "type": "bar", "length": 2, "mass": 1.5, "guess": { "angle": 1.9 } }
          ],
          "joints": [
            { "name": "O", "type": "pivot", "point": "crank.start", "at": [0, 0] },
            { "name": "A", "type": "pin", "points": ["crank.end", "coupler.start"] },
            { "name": "B", "type": "pin", "points": ["coupler.end", "rocker.end"] },
            { "name": "D", "type": "pivot", "point": "rocker.start", "at": [3, 0] }
          ],
          "loads": [ { "type": "gravity", "g": 9.81 }, { "name": "F", "type": "force", "point": "coupler.center", "vector": [5, -3] },
                     { "type": "spring", "points": ["rocker.end", [4, 3]], "stiffness": 20, "rest_length": 1 } ],
          "coordinates": [ { "name": "phi", "type": "angle", "body": "crank", "guess": 1.0 } ],
          "unknowns": ["phi"]
        }"#;
        let mut texts = vec![fourbar.to_string()];
        for name in [
            "cart_pendulum.json",
            "two_bar_pendulum.json",
            "bead_on_wire.json",
            "slider_crank.json",
        ] {
            texts.push(
                std::fs::read_to_string(format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR")))
                    .unwrap(),
            );
        }
        for text in texts {
            let p = crate::Problem::from_json(&text).unwrap();
            let model = p.model();
            let inst = model.instantiate(&p.parameter_values().unwrap()).unwrap();
            let eq = Equilibrium::new(model, &inst).unwrap();
            let q0: Vec<f64> = inst.coords.iter().map(|v| v + 0.05).collect();
            let u: Vec<f64> = (0..eq.nu()).map(|i| 10.0 + i as f64).collect();
            let ev = eq.evaluate_at(&q0, &u, &eq.assembly.p).unwrap();
            let d = eq.derivatives(&ev).unwrap();
            let n = ev.q.len();
            for c in 0..n {
                let h = 1e-6
                    * if model.coords[c].is_angle() {
                        1.0
                    } else {
                        inst.length_scale
                    };
                let mut qp = ev.q.clone();
                qp[c] += h;
                let mut qm = ev.q.clone();
                qm[c] -= h;
                let (fp, fm) = (
                    eq.evaluate_at(&qp, &u, &ev.p).unwrap(),
                    eq.evaluate_at(&qm, &u, &ev.p).unwrap(),
                );
                for r in 0..n {
                    let fd = (fp.forces[r] - fm.forces[r]) / (2.0 * h);
                    let scale = ev.scales[r].max(1e-300)
                        / if model.coords[c].is_angle() {
                            1.0
                        } else {
                            inst.length_scale
                        };
                    assert!(
                        (fd - d[(r, c)]).abs() <= 1e-6 * scale,
                        "∂Q_{r}/∂q_{c}: exact {} vs differences {fd}",
                        d[(r, c)]
                    );
                }
            }
        }
    }
}
