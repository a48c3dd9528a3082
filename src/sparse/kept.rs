//! Sparse analyses kept from one solve of a model to the next: a sweep's steps, the checker's
//! draws, repeated solves of one [`crate::Problem`]. Each solve of a large mechanism analyzes
//! several patterns (the engine's Newton matrix, the free-body check's least squares, the
//! start's, [Φ_p; s_p] for the virtual displacements), and an analysis costs about what three
//! factorizations do. The patterns depend on the model, seldom on the parameter values, so a
//! later solve can start from the last one's analyses.
//!
//! Nothing here changes an answer: a kept solve is used only where it was made for the same
//! positions and groups ([`SaddleSolve::same_kind`]), and it analyzes again whenever the matrix
//! it is given does not match the pattern it knows. A slot in use by another thread (solves
//! in parallel) is passed by, never waited for.

use super::{SaddleSolve, SparseLu};
use std::sync::Mutex;

/// A solve that can stand in for a fresh one when it was made for the same kind of matrix
/// (its analysis then serves, or is redone where the pattern differs).
pub(crate) trait Reusable {
    fn same_kind(&self, fresh: &Self) -> bool;
    /// Frees what the next solve makes again anyway (the last factorization's numbers), so
    /// that a problem holds its analyses, not a solve's working memory, between solves.
    fn shed(&mut self);
}

impl Reusable for SaddleSolve {
    fn same_kind(&self, fresh: &Self) -> bool {
        SaddleSolve::same_kind(self, fresh)
    }
    fn shed(&mut self) {
        SaddleSolve::shed(self);
    }
}

impl Reusable for SparseLu {
    fn same_kind(&self, _: &Self) -> bool {
        // one kind only: it checks each matrix against the pattern it knows
        true
    }
    fn shed(&mut self) {
        // it keeps its pattern and symbolic factorization only
    }
}

/// One kept solve, or none.
pub(crate) struct Slot<T>(Mutex<Option<T>>);

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Slot(Mutex::new(None))
    }
}

impl<T: Reusable> Slot<T> {
    /// `fresh`, or the solve kept here when it is of the same kind (then `fresh` is dropped).
    pub(crate) fn take_or(&self, fresh: T) -> T {
        // a slot that another solve holds, or that a panicking thread poisoned, is passed by
        let kept = self.0.try_lock().ok().and_then(|mut s| s.take());
        match kept {
            Some(k) if k.same_kind(&fresh) => k,
            _ => fresh,
        }
    }

    /// Keeps `solve` (its numbers shed) for the next solve of the model.
    pub(crate) fn keep(&self, mut solve: T) {
        solve.shed();
        if let Ok(mut s) = self.0.try_lock() {
            *s = Some(solve);
        }
    }

    /// Whether nothing is kept (no solve has left its analysis here yet, or another thread is
    /// using it).
    pub(crate) fn is_empty(&self) -> bool {
        self.0.try_lock().map_or(true, |s| s.is_none())
    }

    /// `work` done with the solve kept here (or `fresh`, as [`Slot::take_or`]), which is kept
    /// again afterwards, whatever `work` returns.
    pub(crate) fn lend<R>(&self, fresh: T, work: impl FnOnce(&mut T) -> R) -> R {
        let mut solve = self.take_or(fresh);
        let out = work(&mut solve);
        self.keep(solve);
        out
    }
}

/// The analyses a model keeps, one slot per use.
#[derive(Default)]
pub(crate) struct Kept {
    /// The engine's Newton steps (and the stability's inertia, when its matrix has the same
    /// pattern).
    pub(crate) newton: Slot<SaddleSolve>,
    /// The stability's inertia where the Newton steps' analysis is of another pattern than
    /// its matrix or that matrix bordered (unknown magnitudes and known coordinates not as
    /// many).
    pub(crate) inertia: Slot<SaddleSolve>,
    /// A structure with elastic members: the Newton steps to its undeformed shape (only the
    /// members loading it: another pattern than the loaded structure's).
    pub(crate) undeformed: Slot<SaddleSolve>,
    /// Its small-displacement step (one solve, refined).
    pub(crate) small_displacement: Slot<SaddleSolve>,
    /// The start's least squares for the multipliers and unknown magnitudes.
    pub(crate) start: Slot<SaddleSolve>,
    /// A rigid structure's start: its multipliers from one square solve.
    pub(crate) rigid_start: Slot<SparseLu>,
    /// The Newton–Euler cross-check's least squares.
    pub(crate) free_body: Slot<SaddleSolve>,
    /// [Φ_p; s_p] at the answer: the virtual-displacement table and the released reactions.
    pub(crate) motions: Slot<SparseLu>,
}

impl Clone for Kept {
    /// A copy of a model starts with nothing kept (it may be changed before it is solved).
    fn clone(&self) -> Self {
        Kept::default()
    }
}

impl std::fmt::Debug for Kept {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Kept { .. }")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::{least_squares, Triplets};

    /// y = 1 + 2 t through (0, 1), (1, 3), (2, 5), rows grouped one by one.
    fn line() -> (Triplets, Vec<f64>) {
        let mut a = Triplets::new(3, 2, 6);
        for (r, t) in [0.0, 1.0, 2.0].iter().enumerate() {
            a.push(r, 0, 1.0);
            a.push(r, 1, *t);
        }
        (a, vec![1.0, 3.0, 5.0])
    }

    #[test]
    fn a_kept_analysis_serves_the_next_solve_of_the_same_kind_only() {
        let (a, b) = line();
        let slot = Slot::default();
        let first = least_squares(&a, &b, vec![0, 1, 2], 3, Some(&slot)).unwrap();
        // the slot now holds the solve with its analysis of the augmented pattern
        let kept = slot.take_or(SaddleSolve::positive(3, vec![0, 1, 2], 3));
        assert!(kept.analyzed());
        slot.keep(kept);
        let second = least_squares(&a, &b, vec![0, 1, 2], 3, Some(&slot)).unwrap();
        assert_eq!(first, second);
        assert!((first[0] - 1.0).abs() < 1e-14 && (first[1] - 2.0).abs() < 1e-14);
        // another grouping, another sign or another size is not the same kind: a fresh solve
        for other in [
            SaddleSolve::positive(3, vec![0, 0, 1], 2),
            SaddleSolve::new(3, vec![0, 1, 2], 3),
            SaddleSolve::positive(4, vec![0, 1, 2, 3], 4),
        ] {
            least_squares(&a, &b, vec![0, 1, 2], 3, Some(&slot)).unwrap();
            assert!(!slot.take_or(other).analyzed());
        }
        // a copy of a model keeps nothing
        let kept = Kept::default();
        least_squares(&a, &b, vec![0, 1, 2], 3, Some(&kept.free_body)).unwrap();
        let copy = kept.clone();
        let original = kept
            .free_body
            .take_or(SaddleSolve::positive(3, vec![0, 1, 2], 3));
        assert!(original.analyzed());
        assert!(!copy
            .free_body
            .take_or(SaddleSolve::positive(3, vec![0, 1, 2], 3))
            .analyzed());
    }
}
