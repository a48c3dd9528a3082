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

/// The largest magnitude among `values` (0 for none; NaNs are passed over, as `f64::max` passes
/// them): the same number as folding `f64::max` over them in order, since the largest of a set
/// does not depend on the order, found in four lanes that the compiler keeps in vector
/// registers (one fold is a chain of dependent comparisons, each waiting for the last).
pub(crate) fn largest_abs(values: &[f64]) -> f64 {
    // `if a > m` passes over a NaN (the comparison is false) as `f64::max` does, and is one
    // instruction (maxpd) where `f64::max` is three
    let keep = |m: f64, a: f64| if a > m { a } else { m };
    let mut lanes = [0.0f64; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (m, v) in lanes.iter_mut().zip(chunk) {
            *m = keep(*m, v.abs());
        }
    }
    let most = rest.iter().fold(0.0f64, |m, v| keep(m, v.abs()));
    lanes.iter().fold(most, |m, &l| keep(m, l))
}

#[cfg(test)]
mod tests {
    /// The four lanes give the ordered fold's number, to the bit, for every length up to 40
    /// and with NaNs, infinities and signed zeros among the values.
    #[test]
    fn the_largest_magnitude_is_the_ordered_folds() {
        let specials = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 0.0, -3.5];
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        for len in 0..=40usize {
            for trial in 0..20 {
                let values: Vec<f64> = (0..len)
                    .map(|i| {
                        seed ^= seed << 13;
                        seed ^= seed >> 7;
                        seed ^= seed << 17;
                        if (i + trial) % 7 == 0 && trial > 10 {
                            specials[(seed % 6) as usize]
                        } else {
                            (seed >> 11) as f64 / (1u64 << 40) as f64 - 2048.0
                        }
                    })
                    .collect();
                let folded = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert_eq!(super::largest_abs(&values).to_bits(), folded.to_bits());
            }
        }
        assert_eq!(
            super::largest_abs(&[f64::NAN, f64::NAN]).to_bits(),
            0.0f64.to_bits()
        );
    }
}
