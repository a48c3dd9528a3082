//! The parameter points formulas are graded at, and the ones shown in feedback.
//!
//! - **Graded** (never shown): the file's own parameters, the corners of the parameters'
//!   ranges, and `draws` random draws from the exercise's seed mixed with the course secret.
//!   A formula wrong on a fraction p of the ranges passes the random draws with probability
//!   (1 − p)^draws; the default 135 draws catch p = 5 % with 99.9 %.
//! - **Shown**: [`SHOWN_DRAWS`] draws of their own, from a different stream; a counterexample
//!   and every value in a feedback sentence come from these, so no feedback gives away a point
//!   that grades.
//!
//! Both sets are solved when an answer first needs them (a numeric answer needs neither), by
//! continuation from the file's solution where the file's guesses do not reach the equilibrium.

use super::*;

/// Random draws shown in feedback.
pub const SHOWN_DRAWS: usize = 20;
/// Most corners of the ranges graded (all of them up to six ranged parameters).
pub const MAX_CORNERS: usize = 64;

/// A set of solved draws, with the slot values of each as columns for fast evaluation.
#[derive(Debug, Clone)]
pub(super) struct DrawSet {
    pub(super) truths: Vec<Truth>,
    /// How many of `truths` (after the file's point, when it is included) are corners.
    pub(super) corners: usize,
    /// How many are random draws.
    pub(super) random: usize,
    /// Why draws were skipped, one entry per draw.
    pub(super) skipped: Vec<String>,
    /// `[slot][draw]`: the parameters, then the coordinates and magnitudes at the equilibrium.
    pub(super) eq_cols: Vec<Vec<f64>>,
    /// `[unknown][draw]`: each unknown's right value, and the floor it is compared with near
    /// zero (see [`crate::tolerances::CHECK_ZERO_FLOOR`]).
    pub(super) unknown_cols: Vec<(Vec<f64>, Vec<f64>)>,
}

impl DrawSet {
    pub(super) fn new(
        model: &Model,
        truths: Vec<Truth>,
        corners: usize,
        random: usize,
        skipped: Vec<String>,
    ) -> DrawSet {
        let slots = model.params.len() + model.coords.len() + model.magnitude_loads.len();
        let mut eq_cols = vec![Vec::with_capacity(truths.len()); slots];
        for t in &truths {
            let s = &t.samples[0];
            for (col, v) in eq_cols
                .iter_mut()
                .zip(t.params.iter().chain(&s.q).chain(&s.u))
            {
                col.push(*v);
            }
        }
        let unknown_cols = (0..model.unknowns.len())
            .map(|i| {
                truths
                    .iter()
                    .map(|t| {
                        (
                            t.unknowns[i],
                            crate::tolerances::CHECK_ZERO_FLOOR * t.unknown_scales[i],
                        )
                    })
                    .unzip()
            })
            .collect();
        DrawSet {
            truths,
            corners,
            random,
            skipped,
            eq_cols,
            unknown_cols,
        }
    }

    /// The columns as slices, for [`Expr::eval_many`].
    pub(super) fn cols(&self) -> Vec<&[f64]> {
        self.eq_cols.iter().map(Vec::as_slice).collect()
    }
}

/// 64 bits of a course secret (FNV-1a, then SplitMix): mixed into the seed of the graded draws
/// so that a student with the problem file cannot compute them.
pub(super) fn secret_key(secret: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in secret {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    Rng::new(h).next_u64()
}

impl Checker {
    /// The graded set: the file's point, the corners, the random draws.
    pub(super) fn graded(&self) -> Result<&DrawSet, Error> {
        self.graded
            .get_or_init(|| self.solve_graded())
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The shown set (possibly empty when no draw solves).
    pub(super) fn shown(&self) -> &DrawSet {
        self.shown.get_or_init(|| {
            let mut rng = Rng::new(self.seed ^ 0x5eed_5eed_0000_0001);
            let (truths, skipped) = self.random_draws(&mut rng, SHOWN_DRAWS);
            let n = truths.len();
            DrawSet::new(&self.model, truths, 0, n, skipped)
        })
    }

    fn random_draws(&self, rng: &mut Rng, n: usize) -> (Vec<Truth>, Vec<String>) {
        let mut truths = Vec::with_capacity(n);
        let mut skipped = Vec::new();
        let mut attempts = 0;
        while truths.len() < n && attempts < 4 * n {
            attempts += 1;
            let Ok(p) = draw_params(&self.model, &self.base.params, &self.angle_params, rng) else {
                skipped.push("a parameter range could not be evaluated".to_string());
                continue;
            };
            match truth_from(&self.model, &p, &self.base, &self.angle_params) {
                Ok(t) => truths.push(t),
                Err(e) => skipped.push(skip_reason(&e)),
            }
        }
        (truths, skipped)
    }

    fn solve_graded(&self) -> Result<DrawSet, Error> {
        let model = &self.model;
        let mut truths = vec![self.base.clone()];
        let mut skipped = Vec::new();
        // the corners of the ranges: all of them up to 2^6, else MAX_CORNERS chosen at random
        let ranged = model.params.iter().filter(|p| p.range.is_some()).count();
        let mut rng = Rng::new(self.seed ^ self.key);
        let corners: Vec<u64> = if ranged == 0 {
            Vec::new()
        } else if ranged <= 6 {
            (0..1u64 << ranged).collect()
        } else {
            (0..MAX_CORNERS).map(|_| rng.next_u64()).collect()
        };
        let mut n_corners = 0;
        for c in corners {
            let Ok(p) = corner_params(model, &self.base.params, c) else {
                skipped.push("a parameter range could not be evaluated".to_string());
                continue;
            };
            match truth_from(model, &p, &self.base, &self.angle_params) {
                Ok(t) => {
                    truths.push(t);
                    n_corners += 1;
                }
                Err(e) => skipped.push(format!("a corner of the ranges: {}", skip_reason(&e))),
            }
        }
        let (random, more) = self.random_draws(&mut rng, self.n_draws);
        skipped.extend(more);
        let n_random = random.len();
        if n_random < self.n_draws.min(MIN_DRAWS) {
            return Err(Error::new(
                ErrorKind::NoConvergence,
                "parameters",
                format!(
                    "only {n_random} of the random parameter draws could be solved; formula answers cannot be checked"
                ),
            )
            .hint("narrow the parameters' ranges to where the mechanism assembles away from singular positions"));
        }
        truths.extend(random);
        Ok(DrawSet::new(model, truths, n_corners, n_random, skipped))
    }

    /// The truth with every angle parameter's number in degrees taken as radians (a
    /// calculator in the wrong mode), at the file's parameters.
    pub(super) fn degrees_as_radians(&self) -> Option<&Truth> {
        self.degrees_as_radians
            .get_or_init(|| {
                if !self.angle_params.iter().any(|&a| a) {
                    return None;
                }
                let p: Vec<f64> = self
                    .base
                    .params
                    .iter()
                    .zip(&self.angle_params)
                    .map(|(v, &a)| if a { v.to_degrees() } else { *v })
                    .collect();
                truth(&self.model, &p, false, None).ok()
            })
            .as_ref()
    }

    /// ∂ln|u|/∂ln p of the right answers at up to three shown draws: `[draw][unknown][param]`.
    pub(super) fn exponents(&self) -> &[Vec<Vec<f64>>] {
        self.exponents.get_or_init(|| {
            self.shown()
                .truths
                .iter()
                .take(3)
                .map(|t| truth_exponents(&self.model, t))
                .collect()
        })
    }
}
