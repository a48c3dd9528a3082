//! Newton–Raphson for a square system r(x) = 0, written as an argmin [`Solver`] so that argmin's
//! Executor, observers and termination drive it.
//!
//! Each step solves J δ = −r with the exact Jacobian, limits δ component-wise (a good guess
//! stays on its branch), then backtracks along δ until ‖r‖ decreases (Armijo). For a square
//! system this is the Gauss–Newton step with a line search; unlike minimizing a potential it
//! also finds unstable equilibria.
//!
//! The cost in the [`IterState`] is the residual relative to the problem's own scale
//! (the problem's [`CostFunction`]); the Executor stops when it reaches the target cost.

use super::{DenseLu, LinearSolve, ScaledResidual};
use crate::tolerances::{ARMIJO, ROUND_OFF_RESIDUAL, STALL_ACCEPT};
use argmin::core::{
    CostFunction, Error, IterState, Jacobian, Operator, Problem, Solver, State, TerminationReason,
    TerminationStatus, KV,
};
use nalgebra::DVector;

/// The state the Executor carries, for a Jacobian of type `J`.
pub(crate) type NewtonStateOf<J> = IterState<DVector<f64>, (), J, (), DVector<f64>, f64>;

/// Settings of the damped Newton method (the iterate lives in the state), and the linear solve
/// of each step: a dense LU ([`DenseLu`]) or a sparse one
/// (`SparseLu` in `crate::sparse`).
#[derive(Debug, Clone)]
pub(crate) struct DampedNewton<L = DenseLu> {
    linear: L,
    armijo: f64,
    max_backtracks: usize,
    /// Accept a stalled iterate whose relative residual is below this.
    stall_accept: f64,
    /// Give up when the residual has not halved over this many iterations (0: never).
    stall_window: usize,
    /// The residuals seen, for the stall test (the iteration's memory, like L-BFGS's).
    seen: Vec<f64>,
    /// The relative residual after every iteration.
    history: Vec<f64>,
    /// What the run knows of its answer's accuracy.
    accuracy: Accuracy,
}

/// The accuracy of an iterate that reached the target cost, by the step that a further Newton
/// iteration would take: δ with J δ = −r there, J the last step's Jacobian (its factorization
/// kept, so one back-substitution; to first order the iterate's error). A small residual is
/// not a small error on an ill-conditioned system (on a chain of 3000 links a relative residual
/// of 8·10⁻¹¹ leaves errors of 10⁻⁸ in the positions); where the step is larger than the target,
/// one more iteration is taken.
#[derive(Debug, Clone, Default)]
struct Accuracy {
    /// The last estimate: the largest |δ_i| / max(1, |x_i|) (the unknowns are dimensionless).
    estimate: Option<f64>,
    /// The estimate asks for one more iteration before the run may stop at its target.
    one_more: bool,
    /// The estimate that asked for it: at most one per run (past it, round-off).
    asked: Option<f64>,
    /// No extra step, whatever the estimate (a continuation stage's target).
    off: bool,
}

impl DampedNewton {
    /// Default settings: Armijo constant 1e-4, 40 halvings, a dense LU.
    pub(crate) fn new() -> Self {
        DampedNewton::with_linear(DenseLu)
    }
}

impl<L: LinearSolve> DampedNewton<L> {
    /// Default settings with the linear solve `linear`.
    pub(crate) fn with_linear(linear: L) -> Self {
        DampedNewton {
            linear,
            armijo: ARMIJO,
            max_backtracks: 40,
            stall_accept: STALL_ACCEPT,
            stall_window: 0,
            seen: Vec::new(),
            history: Vec::new(),
            accuracy: Accuracy::default(),
        }
    }

    /// Sets the relative residual below which an iterate that the line search cannot improve
    /// is accepted as converged to round-off.
    ///
    /// # Errors
    /// When `tol` is not in (0, 1).
    pub(crate) fn with_stall_accept(mut self, tol: f64) -> Result<Self, Error> {
        if !(tol > 0.0 && tol < 1.0) {
            return Err(argmin::core::ArgminError::InvalidParameter {
                text: "DampedNewton: stall_accept must be in (0, 1)".to_string(),
            }
            .into());
        }
        self.stall_accept = tol;
        Ok(self)
    }

    /// Stops (with a `SolverExit` reason) when the residual has not halved over `window`
    /// iterations, so that a fallback can take over early; 0 never stops.
    pub(crate) fn with_stall_window(mut self, window: usize) -> Self {
        self.stall_window = window;
        self
    }

    /// Whether an iterate at the target whose error estimate is above it gets one more step
    /// (the default): not where the target is a stage on the way to the answer.
    pub(crate) fn with_accuracy_step(mut self, on: bool) -> Self {
        self.accuracy.off = !on;
        self
    }

    /// The linear solve, with what it kept (a factorization's analysis).
    pub(crate) fn into_linear(self) -> L {
        self.linear
    }

    /// The relative residual after every iteration of the last run.
    pub(crate) fn history(&self) -> &[f64] {
        &self.history
    }

    /// The estimated error of the last iterate that reached the target cost (see
    /// [`Accuracy`]), where the linear solve could make one.
    pub(crate) fn error_estimate(&self) -> Option<f64> {
        self.accuracy.estimate
    }

    /// The error estimate that asked for one more iteration at the target, where one did.
    pub(crate) fn extra_step_for(&self) -> Option<f64> {
        self.accuracy.asked
    }
}

impl Default for DampedNewton {
    fn default() -> Self {
        Self::new()
    }
}

fn half_sq(r: &DVector<f64>) -> f64 {
    0.5 * r.norm_squared()
}

impl<O, L> Solver<O, NewtonStateOf<L::Matrix>> for DampedNewton<L>
where
    L: LinearSolve,
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = L::Matrix>
        + CostFunction<Param = DVector<f64>, Output = f64>
        + ScaledResidual,
{
    fn name(&self) -> &str {
        "damped Newton (exact Jacobian, step limit, Armijo backtracking)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: NewtonStateOf<L::Matrix>,
    ) -> Result<(NewtonStateOf<L::Matrix>, Option<KV>), Error> {
        let mut state = state;
        let x = state
            .take_param()
            .ok_or_else(|| argmin::core::ArgminError::NotInitialized {
                text: "DampedNewton needs a starting point".to_string(),
            })?;
        let r = problem.apply(&x)?;
        let cost = cost_at(problem, &x, &r)?;
        Ok((state.param(x).residuals(r).cost(cost), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: NewtonStateOf<L::Matrix>,
    ) -> Result<(NewtonStateOf<L::Matrix>, Option<KV>), Error> {
        let mut state = state;
        let x = state
            .take_param()
            .ok_or_else(|| argmin::core::ArgminError::PotentialBug {
                text: "DampedNewton: no parameter in the state".to_string(),
            })?;
        let r = match state.take_residuals() {
            Some(r) => r,
            None => problem.apply(&x)?,
        };
        let cost = state.get_cost();
        // x is the iterate taken: the problem may carry something from it to the next
        // (a warm start for the position analysis of the trial points)
        if let Some(o) = problem.problem.as_mut() {
            o.accept(&x)?;
        }
        // the iteration that the error estimate asked for, from an iterate at the target
        let extending = std::mem::take(&mut self.accuracy.one_more);
        let mut jac = problem.jacobian(&x)?;
        let rhs = -&r;
        let solved = self.linear.solve(&jac, &rhs);
        let delta = match solved {
            Some(d) if d.iter().all(|v| v.is_finite()) => d,
            _ => {
                if let Some(o) = problem.problem.as_ref() {
                    o.recycle(&mut jac);
                }
                self.history.push(cost);
                let state = state.param(x).residuals(r).cost(cost);
                let why = problem.problem("singular", |o| Ok(o.singular()))?;
                return Ok((
                    state.terminate_with(TerminationReason::SolverExit(why.to_string())),
                    None,
                ));
            }
        };
        let target = (state.get_target_cost(), extending);
        let found = self.line_search(problem, (&x, &r, &delta), &jac, target);
        if let Some(o) = problem.problem.as_ref() {
            o.recycle(&mut jac);
        }
        if let Some((trial, rt, c, t)) = found? {
            self.history.push(c);
            let kv = argmin::kv!("step" => t;);
            return Ok((state.param(trial).residuals(rt).cost(c), Some(kv)));
        }
        if extending {
            // the step left the target (round-off): the iterate stays, at its target
            self.history.push(cost);
            let state = state.param(x).residuals(r).cost(cost);
            return Ok((
                state.terminate_with(TerminationReason::TargetCostReached),
                None,
            ));
        }
        let stalled_ok = cost <= self.stall_accept;
        self.history.push(cost);
        let state = state.param(x).residuals(r).cost(cost);
        let reason = if stalled_ok {
            TerminationReason::SolverConverged
        } else {
            TerminationReason::SolverExit(
                "the line search found no step that lowers the residual".to_string(),
            )
        };
        Ok((state.terminate_with(reason), None))
    }

    /// argmin's order (the solver's own rules, the iteration budget, the target), except
    /// that an iterate at the target whose error estimate asks for one more iteration gets it
    /// (within the budget: at its end the target counts as reached).
    fn terminate_internal(&mut self, state: &NewtonStateOf<L::Matrix>) -> TerminationStatus {
        let own = <Self as Solver<O, NewtonStateOf<L::Matrix>>>::terminate(self, state);
        if own.terminated() {
            return own;
        }
        let at_target = state.get_best_cost() <= state.get_target_cost();
        if state.get_iter() >= state.get_max_iters() {
            return TerminationStatus::Terminated(if at_target {
                TerminationReason::TargetCostReached
            } else {
                TerminationReason::MaxItersReached
            });
        }
        if at_target && !self.accuracy.one_more {
            return TerminationStatus::Terminated(TerminationReason::TargetCostReached);
        }
        TerminationStatus::NotTerminated
    }

    fn terminate(&mut self, state: &NewtonStateOf<L::Matrix>) -> TerminationStatus {
        if state.get_cost() <= state.get_target_cost() && !self.accuracy.one_more {
            return TerminationStatus::Terminated(TerminationReason::TargetCostReached);
        }
        self.seen.push(state.get_cost());
        let w = self.stall_window;
        if w > 0 && self.seen.len() > w {
            let then = self.seen[self.seen.len() - 1 - w];
            if state.get_cost() > 0.5 * then {
                return TerminationStatus::Terminated(TerminationReason::SolverExit(format!(
                    "the residual did not halve in {w} iterations"
                )));
            }
        }
        TerminationStatus::NotTerminated
    }
}

/// A point the line search took: the iterate, its residual, its cost, the fraction of the step.
type Taken = (DVector<f64>, DVector<f64>, f64, f64);

impl<L: LinearSolve> DampedNewton<L> {
    /// Backtracks along the step `delta` from `x` (residual `r`), within the step limits,
    /// until ‖r‖ decreases (Armijo): the point taken, its residual, its cost and the fraction
    /// of the step; `None` when no fraction lowers the residual. Where the point reaches the
    /// target cost, its accuracy is estimated by `jac`'s factorization ([`Accuracy`]). The
    /// step the estimate asked for (`extending`, from an iterate at the target) is tried once,
    /// whole, and taken where it stays at the target: it corrects an error the residual does
    /// not show, and near round-off the residual need not fall.
    fn line_search<O>(
        &mut self,
        problem: &mut Problem<O>,
        (x, r, delta): (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        jac: &L::Matrix,
        (target, extending): (f64, bool),
    ) -> Result<Option<Taken>, Error>
    where
        O: Operator<Param = DVector<f64>, Output = DVector<f64>>
            + CostFunction<Param = DVector<f64>, Output = f64>
            + ScaledResidual,
    {
        let limits = problem.problem("step_limits", |o| Ok(o.step_limits()))?;
        let mut t = step_fraction(delta, &limits);
        let f0 = half_sq(r);
        let tries = if extending { 1 } else { self.max_backtracks };
        for _ in 0..tries {
            let trial = x + delta * t;
            if let Ok(rt) = problem.apply(&trial) {
                let ft = half_sq(&rt);
                // Armijo on ½‖r‖²: its slope along the Newton direction is −2·f0
                let armijo = ft <= f0 * (1.0 - 2.0 * self.armijo * t);
                if ft.is_finite() && (armijo || extending) {
                    let c = cost_at(problem, &trial, &rt)?;
                    if c <= target {
                        self.estimate(jac, (&trial, &rt, c), target);
                    }
                    if armijo || c <= target {
                        return Ok(Some((trial, rt, c, t)));
                    }
                }
            }
            t *= 0.5;
        }
        Ok(None)
    }

    /// Estimates the error of the iterate `x` (residual `r`, cost `c` at or below `target`)
    /// by the last factorization, and asks for one more iteration where it is larger than the
    /// target, the run has not taken one for it yet, and the residual is not at round-off
    /// already ([`ROUND_OFF_RESIDUAL`]).
    fn estimate(
        &mut self,
        jac: &L::Matrix,
        (x, r, c): (&DVector<f64>, &DVector<f64>, f64),
        target: f64,
    ) {
        let estimate = self.linear.resolve(jac, &-r).and_then(|d| {
            let e = d
                .iter()
                .zip(x.iter())
                .fold(0.0f64, |e, (d, x)| e.max(d.abs() / x.abs().max(1.0)));
            e.is_finite().then_some(e)
        });
        self.accuracy.estimate = estimate;
        self.accuracy.one_more = self.accuracy.asked.is_none()
            && !self.accuracy.off
            && c > ROUND_OFF_RESIDUAL
            && estimate.is_some_and(|e| e > target);
        if self.accuracy.one_more {
            self.accuracy.asked = estimate;
        }
    }
}

/// The cost at `x` whose residual `r` was just evaluated: from `r` when the problem can say it,
/// else by its own evaluation.
fn cost_at<O>(problem: &mut Problem<O>, x: &DVector<f64>, r: &DVector<f64>) -> Result<f64, Error>
where
    O: CostFunction<Param = DVector<f64>, Output = f64> + ScaledResidual,
{
    match problem.problem("cost_from_residual", |o| Ok(o.cost_from_residual(x, r)))? {
        Some(c) => Ok(c),
        None => problem.cost(x),
    }
}

/// The fraction of the step `delta` that keeps each component within its limit (the step
/// limit: an angle change per body, a length per position); 1 where all are within.
pub(crate) fn step_fraction(delta: &DVector<f64>, limits: &DVector<f64>) -> f64 {
    let mut t: f64 = 1.0;
    for (d, lim) in delta.iter().zip(limits.iter()) {
        if d.abs() > *lim {
            t = t.min(lim / d.abs());
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use argmin::core::Executor;
    use nalgebra::DMatrix;

    /// r(x) = [x0² − 2, x0·x1 − 1]: root (√2, 1/√2).
    struct Toy;
    impl Operator for Toy {
        type Param = DVector<f64>;
        type Output = DVector<f64>;
        fn apply(&self, x: &Self::Param) -> Result<Self::Output, Error> {
            Ok(DVector::from_vec(vec![
                x[0] * x[0] - 2.0,
                x[0] * x[1] - 1.0,
            ]))
        }
    }
    impl Jacobian for Toy {
        type Param = DVector<f64>;
        type Jacobian = DMatrix<f64>;
        fn jacobian(&self, x: &Self::Param) -> Result<Self::Jacobian, Error> {
            Ok(DMatrix::from_row_slice(
                2,
                2,
                &[2.0 * x[0], 0.0, x[1], x[0]],
            ))
        }
    }
    impl CostFunction for Toy {
        type Param = DVector<f64>;
        type Output = f64;
        fn cost(&self, x: &Self::Param) -> Result<f64, Error> {
            Ok(self.apply(x)?.amax() / 2.0)
        }
    }
    impl ScaledResidual for Toy {
        fn step_limits(&self) -> DVector<f64> {
            DVector::from_element(2, 10.0)
        }
    }

    #[test]
    fn finds_the_root_quadratically() {
        let res = Executor::new(Toy, DampedNewton::new())
            .configure(|s| {
                s.param(DVector::from_vec(vec![1.0, 1.0]))
                    .max_iters(50)
                    .target_cost(1e-15)
            })
            .run()
            .unwrap();
        let x = res.state().get_best_param().unwrap();
        assert!((x[0] - 2f64.sqrt()).abs() < 1e-14);
        assert!((x[1] - 0.5f64.sqrt()).abs() < 1e-14);
        assert!(res.state().get_iter() <= 7);
    }

    /// A scalar residual r(x) with the Jacobian it claims (deliberately wrong in some tests),
    /// recording the iterates the solver accepts.
    struct Line {
        r: fn(f64) -> f64,
        dr: fn(f64) -> f64,
        accepted: Vec<f64>,
    }

    impl Line {
        fn new(r: fn(f64) -> f64, dr: fn(f64) -> f64) -> Self {
            Line {
                r,
                dr,
                accepted: Vec::new(),
            }
        }
    }

    impl Operator for Line {
        type Param = DVector<f64>;
        type Output = DVector<f64>;
        fn apply(&self, x: &Self::Param) -> Result<Self::Output, Error> {
            Ok(DVector::from_element(1, (self.r)(x[0])))
        }
    }
    impl Jacobian for Line {
        type Param = DVector<f64>;
        type Jacobian = DMatrix<f64>;
        fn jacobian(&self, x: &Self::Param) -> Result<Self::Jacobian, Error> {
            Ok(DMatrix::from_element(1, 1, (self.dr)(x[0])))
        }
    }
    impl CostFunction for Line {
        type Param = DVector<f64>;
        type Output = f64;
        fn cost(&self, x: &Self::Param) -> Result<f64, Error> {
            Ok((self.r)(x[0]).abs())
        }
    }
    impl ScaledResidual for Line {
        fn step_limits(&self) -> DVector<f64> {
            DVector::from_element(1, 10.0)
        }
        fn accept(&mut self, x: &DVector<f64>) -> Result<(), Error> {
            self.accepted.push(x[0]);
            Ok(())
        }
    }

    type Run = argmin::core::OptimizationResult<Line, DampedNewton, NewtonStateOf<DMatrix<f64>>>;

    fn run(line: Line, solver: DampedNewton, x0: f64, iters: u64, target: f64) -> Run {
        Executor::new(line, solver)
            .configure(|s| {
                s.param(DVector::from_element(1, x0))
                    .max_iters(iters)
                    .target_cost(target)
            })
            .run()
            .unwrap()
    }

    fn reason(res: &Run) -> TerminationReason {
        res.state().get_termination_reason().cloned().unwrap()
    }

    #[test]
    fn stops_at_the_target_cost() {
        let res = run(
            Line::new(|x| x * x - 2.0, |x| 2.0 * x),
            DampedNewton::new(),
            1.0,
            50,
            1e-14,
        );
        assert_eq!(reason(&res), TerminationReason::TargetCostReached);
        assert!((res.state().get_best_param().unwrap()[0] - 2f64.sqrt()).abs() < 1e-14);
        // one history entry and one accepted iterate per iteration
        let iters = res.state().get_iter() as usize;
        assert_eq!(res.solver().history().len(), iters);
        assert_eq!(
            res.problem().problem.as_ref().unwrap().accepted.len(),
            iters
        );
        assert_eq!(res.problem().problem.as_ref().unwrap().accepted[0], 1.0);
    }

    #[test]
    fn stops_on_a_singular_jacobian() {
        // r = x² + 1 has no root; at x = 0 its Jacobian vanishes
        let res = run(
            Line::new(|x| x * x + 1.0, |x| 2.0 * x),
            DampedNewton::new(),
            0.0,
            50,
            1e-14,
        );
        match reason(&res) {
            TerminationReason::SolverExit(why) => assert!(why.contains("singular"), "{why}"),
            other => panic!("stopped with {other:?}"),
        }
    }

    #[test]
    fn stops_when_the_line_search_finds_no_lower_residual() {
        // a Jacobian of the wrong sign: every step goes uphill
        let res = run(
            Line::new(|x| x - 1.0, |_| -1.0),
            DampedNewton::new(),
            2.0,
            50,
            1e-14,
        );
        match reason(&res) {
            TerminationReason::SolverExit(why) => assert!(why.contains("line search"), "{why}"),
            other => panic!("stopped with {other:?}"),
        }
        assert_eq!(res.state().get_best_param().unwrap()[0], 2.0);
    }

    #[test]
    fn a_stalled_iterate_within_the_stall_tolerance_is_converged() {
        let solver = DampedNewton::new().with_stall_accept(1e-9).unwrap();
        let res = run(
            Line::new(|x| x - 1.0, |_| -1.0),
            solver,
            1.0 + 1e-10,
            50,
            1e-20,
        );
        assert_eq!(reason(&res), TerminationReason::SolverConverged);
    }

    #[test]
    fn stops_when_the_residual_does_not_halve_within_the_window() {
        // a Jacobian 100 times too large: each step removes 1% of the residual
        let solver = DampedNewton::new().with_stall_window(3);
        let res = run(Line::new(|x| x - 1.0, |_| 100.0), solver, 2.0, 50, 1e-14);
        match reason(&res) {
            TerminationReason::SolverExit(why) => {
                assert!(why.contains("did not halve in 3 iterations"), "{why}")
            }
            other => panic!("stopped with {other:?}"),
        }
        assert_eq!(res.state().get_iter(), 3);
    }

    #[test]
    fn stops_at_the_iteration_cap() {
        let res = run(
            Line::new(|x| x - 1.0, |_| 100.0),
            DampedNewton::new(),
            2.0,
            5,
            1e-14,
        );
        assert_eq!(reason(&res), TerminationReason::MaxItersReached);
        assert_eq!(res.state().get_iter(), 5);
    }

    #[test]
    fn refuses_a_stall_tolerance_outside_0_1_and_a_missing_start() {
        for bad in [0.0, 1.0, -1e-3, f64::NAN] {
            let err = DampedNewton::new().with_stall_accept(bad).unwrap_err();
            assert!(err.to_string().contains("stall_accept must be in (0, 1)"));
        }
        let Err(err) = Executor::new(Line::new(|x| x, |_| 1.0), DampedNewton::new())
            .configure(|s| s.max_iters(5))
            .run()
        else {
            panic!("ran without a starting point");
        };
        assert!(err.to_string().contains("needs a starting point"), "{err}");
    }

    /// A dense LU that keeps its last factorization, so that the solver can estimate an
    /// iterate's error as the sparse engine's solve does.
    #[derive(Default)]
    struct KeptLu(
        Option<(
            DMatrix<f64>,
            nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
        )>,
    );

    impl LinearSolve for KeptLu {
        type Matrix = DMatrix<f64>;
        fn solve(&mut self, jac: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
            let lu = jac.clone().lu();
            let x = lu.solve(b);
            self.0 = Some((jac.clone(), lu));
            x
        }
        fn resolve(&mut self, jac: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
            let (kept, lu) = self.0.as_ref()?;
            (kept == jac).then(|| lu.solve(b)).flatten()
        }
    }

    /// r = ε(e + e²), e = x − 1: a root of slope ε = 10⁻⁵, so that a residual is 10⁵ times
    /// smaller than the error it leaves. From x = 1.5 the errors are 0.5, 0.125, 1.25·10⁻²,
    /// 1.5·10⁻⁴, 2.3·10⁻⁸ (e ↦ e²/(1 + 2e)): the fourth iterate's residual 2.3·10⁻¹³ is
    /// below the target 10⁻¹⁰, its error is not.
    fn flat_root() -> Line {
        Line::new(
            |x| 1e-5 * ((x - 1.0) + (x - 1.0) * (x - 1.0)),
            |x| 1e-5 * (1.0 + 2.0 * (x - 1.0)),
        )
    }

    #[test]
    fn takes_one_more_step_where_the_error_estimate_is_above_the_target() {
        let start = |s: NewtonStateOf<DMatrix<f64>>| {
            s.param(DVector::from_element(1, 1.5))
                .max_iters(20)
                .target_cost(1e-10)
        };
        // without an estimate (a solve that keeps no factorization): the residual alone
        let plain = Executor::new(flat_root(), DampedNewton::new())
            .configure(start)
            .run()
            .unwrap();
        let left = plain.state().get_best_param().unwrap()[0] - 1.0;
        assert_eq!(plain.state().get_iter(), 4);
        assert!((left / 2.323e-8 - 1.0).abs() < 1e-3, "error {left:e}");
        assert_eq!(plain.solver().error_estimate(), None);
        // with one: the estimate at the fourth iterate is its error, and one more step
        // brings it to round-off
        let kept = Executor::new(flat_root(), DampedNewton::with_linear(KeptLu::default()))
            .configure(start)
            .run()
            .unwrap();
        let x = kept.state().get_best_param().unwrap()[0];
        assert_eq!(
            reason_of(kept.state()),
            TerminationReason::TargetCostReached
        );
        assert_eq!(kept.state().get_iter(), 5);
        assert!((x - 1.0).abs() < 1e-14, "error {:e}", x - 1.0);
        // to first order: within the last error (1.5·10⁻⁴) relative
        let asked = kept.solver().extra_step_for().unwrap();
        assert!(
            (asked / left - 1.0).abs() < 1e-3,
            "estimate {asked:e}, error {left:e}"
        );
        assert!(kept.solver().error_estimate().unwrap() < 1e-14);
    }

    #[test]
    fn takes_no_extra_step_at_the_iteration_cap_or_at_round_off() {
        // at the cap: the fourth iterate is at the target, and the run ends there as reached
        let capped = Executor::new(flat_root(), DampedNewton::with_linear(KeptLu::default()))
            .configure(|s| {
                s.param(DVector::from_element(1, 1.5))
                    .max_iters(4)
                    .target_cost(1e-10)
            })
            .run()
            .unwrap();
        assert_eq!(
            reason_of(capped.state()),
            TerminationReason::TargetCostReached
        );
        assert_eq!(capped.state().get_iter(), 4);
        // a residual at round-off (below 100 ε) stops whatever the estimate says: r = 10⁻¹²·(e
        // + e²) from e = 0.5 has residuals 7.5·10⁻¹³, 1.4·10⁻¹³, 1.3·10⁻¹⁴ with the errors
        // 0.5, 0.125, 1.25·10⁻²
        let tiny = Line::new(
            |x| 1e-12 * ((x - 1.0) + (x - 1.0) * (x - 1.0)),
            |x| 1e-12 * (1.0 + 2.0 * (x - 1.0)),
        );
        let res = Executor::new(tiny, DampedNewton::with_linear(KeptLu::default()))
            .configure(|s| {
                s.param(DVector::from_element(1, 1.5))
                    .max_iters(20)
                    .target_cost(1e-13)
            })
            .run()
            .unwrap();
        assert_eq!(res.state().get_iter(), 2);
        assert_eq!(res.solver().extra_step_for(), None);
        assert!(res.solver().error_estimate().unwrap() > 1e-3);
    }

    fn reason_of(state: &NewtonStateOf<DMatrix<f64>>) -> TerminationReason {
        state.get_termination_reason().cloned().unwrap()
    }
}
