//! Sparse linear algebra, the engine's and the free-body check's: matrices as triplets, a
//! sparse LU (faer's) as the Newton steps' [`LinearSolve`](crate::solver::LinearSolve), least
//! squares through the augmented system, and the inertia of a saddle-point matrix (our own
//! LDLᵀ) for stability at scale.

mod inertia;
mod lu;

pub(crate) use inertia::saddle_inertia;
pub(crate) use lu::{least_squares, SparseLu, Triplets};
