//! Seeded random parameter draws inside the declared ranges (for tests and the checker).

use crate::model::Model;

/// SplitMix64: a small, fast, well-mixed generator; the same seed gives the same draws on
/// every machine.
#[derive(Debug, Clone)]
pub(crate) struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub(crate) fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi].
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// Draws one parameter set: each parameter with a `range` uniformly inside it (ranges may use
/// earlier parameters, evaluated at the values drawn for them), the others at their value.
/// A parameter without a range whose value is an expression of others is re-evaluated.
///
/// # Errors
/// When a value or range expression is undefined at the draws.
pub(crate) fn draw(model: &Model, rng: &mut Rng) -> Result<Vec<f64>, crate::Error> {
    let mut values: Vec<f64> = Vec::with_capacity(model.params.len());
    for p in &model.params {
        let v = match &p.range {
            Some([lo, hi]) => {
                let lo = lo
                    .eval(&values)
                    .map_err(|e| range_error(&p.name, &e.to_string()))?;
                let hi = hi
                    .eval(&values)
                    .map_err(|e| range_error(&p.name, &e.to_string()))?;
                rng.uniform(lo.min(hi), lo.max(hi))
            }
            None => p
                .value
                .eval(&values)
                .map_err(|e| range_error(&p.name, &e.to_string()))?,
        };
        values.push(v);
    }
    Ok(values)
}

fn range_error(name: &str, why: &str) -> crate::Error {
    crate::Error::new(
        crate::ErrorKind::Expression,
        format!("parameters.{name}"),
        format!("cannot draw \"{name}\": {why}"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_stays_in_range_and_is_reproducible() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..1000 {
            let x = a.uniform(-2.0, 3.0);
            assert!((-2.0..=3.0).contains(&x));
            assert_eq!(x, b.uniform(-2.0, 3.0));
        }
    }
}
