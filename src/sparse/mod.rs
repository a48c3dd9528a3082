//! Sparse linear algebra, the engine's and the free-body check's: matrices as triplets, a
//! sparse LU (faer's) with its pattern kept between Newton steps, least squares through the
//! augmented system, and our own L D Lᵀ for symmetric saddle-point matrices — the engine's
//! Newton steps and the inertia that stability at scale is read from.

mod kept;
mod ldlt;
mod lu;
mod order;
mod saddle;

pub(crate) use kept::{Kept, Slot};
pub(crate) use lu::{analyze_least_squares, least_squares, SparseLu, Storage, Triplets};
pub(crate) use order::Grouped;
pub(crate) use saddle::SaddleSolve;
