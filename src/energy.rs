//! The potential energy along one coordinate: V(q) with the other coordinates held at their
//! equilibrium values and unknown magnitudes at theirs — the picture of why a mechanism has
//! the equilibria it has (minima stable, maxima unstable). The minima and maxima are where the
//! exact slope dV/dq (through ∂p/∂q, in dual numbers) changes sign.

use crate::error::{quoted_list, Error, ErrorKind};
use crate::kinematics::Kinematics;
use crate::model::Model;
use crate::virtual_work::{term_potential, terms};
use num_dual::Dual64;
use serde::{Deserialize, Serialize};

/// V at one value of the coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyRow {
    /// The coordinate's value.
    pub value: f64,
    /// V there; `None` where the mechanism does not assemble.
    pub energy: Option<f64>,
}

/// A minimum or maximum of V.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extremum {
    /// `minimum` (a stable equilibrium) or `maximum` (an unstable one).
    pub kind: String,
    /// The coordinate's value there.
    pub value: f64,
    /// V there.
    pub energy: f64,
}

/// V(q) over a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyCurve {
    /// The coordinate.
    pub coordinate: String,
    /// Whether it is an angle (radians).
    pub angle: bool,
    /// What the others are held at, by name (coordinates and unknown magnitudes).
    pub held: indexmap::IndexMap<String, f64>,
    /// One row per sample.
    pub rows: Vec<EnergyRow>,
    /// The minima and maxima inside the range, in order.
    pub extrema: Vec<Extremum>,
}

/// Most samples.
pub const MAX_SAMPLES: usize = 100_000;

/// The longest an energy curve may take: each sample is an assembly of the mechanism, and a
/// large one that does not assemble over most of the range costs a quarter of a second a sample
/// (a 200-bar scissor lift), so the samples alone do not bound the time.
pub const TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(20);

/// V(q) for coordinate `name` over `range` (default: a little more than a full turn about the
/// equilibrium, ±1.1π, for an angle, ± two length scales for a length) at `samples` + 1 points.
///
/// # Errors
/// [`ErrorKind::Invalid`] for a name that is not a coordinate, an empty range, 0 samples, a
/// load without potential energy (a pressure that turns with its bar); [`ErrorKind::Limit`]
/// past [`TIME_LIMIT`]; the solve's errors.
pub(crate) fn energy(
    model: &Model,
    params: &[f64],
    name: &str,
    range: Option<(f64, f64)>,
    samples: usize,
) -> Result<EnergyCurve, Error> {
    energy_within(model, params, (name, range, samples), TIME_LIMIT)
}

/// [`energy`] with the time limit `limit`.
fn energy_within(
    model: &Model,
    params: &[f64],
    (name, range, samples): (&str, Option<(f64, f64)>, usize),
    limit: std::time::Duration,
) -> Result<EnergyCurve, Error> {
    if model.coords.is_empty() {
        return Err(Error::new(
            ErrorKind::Invalid,
            "coordinate",
            "this problem has no coordinates (a structure): there is no motion to draw V along",
        )
        .hint("energy draws V along a coordinate of a mechanism; sweep a parameter to see how a structure's forces change"));
    }
    let c = model.coord_index(name).ok_or_else(|| {
        Error::new(
            ErrorKind::Invalid,
            "coordinate",
            format!("unknown coordinate \"{name}\""),
        )
        .hint(format!(
            "coordinates are {}",
            quoted_list(model.coords.iter().map(|c| c.name.as_str()))
        ))
    })?;
    let sol = crate::solve::solve(model, params)?;
    let inst = model.instantiate(params)?;
    let k = Kinematics::new(model, &inst);
    if let Some(l) = inst.loads.iter().position(|l| !l.conservative()) {
        return Err(Error::new(
            ErrorKind::Invalid,
            model.loads[l].path.as_str(),
            format!(
                "\"{}\" has no potential energy (a pressure that turns with its bar)",
                model.loads[l].name
            ),
        ));
    }
    let q0: Vec<f64> = model
        .coords
        .iter()
        .map(|c| sol.coordinates.get(&c.name).copied().unwrap_or(0.0))
        .collect();
    let u: Vec<f64> = model
        .magnitude_loads
        .iter()
        .map(|l| {
            sol.unknowns
                .get(&model.load(*l).name)
                .copied()
                .unwrap_or(0.0)
        })
        .collect();
    let angle = model.coords[c].is_angle();
    let (from, to) = range.unwrap_or_else(|| default_range(q0[c], angle, inst.length_scale));
    crate::sweep::check_range((from, to), samples, "range", MAX_SAMPLES)?;
    let p = model.positions(&sol.poses);
    let ts = terms(&k);
    // past the time limit every sample and slope is left out, and the curve refused below
    let deadline = std::time::Instant::now() + limit;
    let (late, done) = (std::cell::Cell::new(false), std::cell::Cell::new(0usize));
    let in_time = || {
        let on = std::time::Instant::now() < deadline;
        late.set(late.get() || !on);
        on
    };
    let at = |v: f64, p: &mut Vec<f64>| -> Option<f64> {
        if !in_time() {
            return None;
        }
        done.set(done.get() + 1);
        let mut q = q0.clone();
        q[c] = v;
        let (found, ok) = k.assemble(&q, p, 60);
        if !ok {
            return None;
        }
        *p = found;
        Some(ts.iter().map(|t| term_potential(&k, t, p, &u)).sum())
    };
    // dV/dq exactly: V along ∂p/∂q (the square position system's solve) in dual numbers
    let slope = |v: f64, p: &[f64]| -> Option<f64> {
        if !in_time() {
            return None;
        }
        let mut q = q0.clone();
        q[c] = v;
        let (found, ok) = k.assemble(&q, p, 60);
        if !ok {
            return None;
        }
        let used = k.independent_rows(&found);
        let dp = k.dp_dq(&found, &used)?;
        let pd: Vec<Dual64> = found
            .iter()
            .zip(&dp[c])
            .map(|(x, d)| Dual64::new(*x, *d))
            .collect();
        let ud: Vec<Dual64> = u.iter().map(|x| Dual64::from(*x)).collect();
        let dv: Dual64 = ts
            .iter()
            .map(|t| term_potential(&k, t, &pd, &ud))
            .fold(Dual64::from(0.0), |a, b| a + b);
        Some(dv.eps)
    };
    let curve = Curve {
        value: &at,
        slope: &slope,
    };
    // from the equilibrium outwards, each side continued from its neighbour
    let values: Vec<f64> = (0..=samples)
        .map(|i| from + (to - from) * i as f64 / samples as f64)
        .collect();
    let start = values
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - q0[c]).abs().total_cmp(&(b.1 - q0[c]).abs()))
        .map_or(0, |(i, _)| i);
    let (energy, extrema) = walk(&values, start, &p, &curve);
    if late.get() {
        return Err(crate::sweep::past_time_limit(
            (
                "energy curve",
                "samples (each one an assembly of the mechanism)",
            ),
            limit,
            (done.get(), values.len()),
            "ask for fewer samples (--steps) or a shorter --range",
        ));
    }
    let rows: Vec<EnergyRow> = values
        .iter()
        .zip(&energy)
        .map(|(v, e)| EnergyRow {
            value: *v,
            energy: *e,
        })
        .collect();
    Ok(EnergyCurve {
        coordinate: name.to_string(),
        angle,
        held: held(model, c, &q0, &u),
        rows,
        extrema,
    })
}

/// The range about the equilibrium value `q`: a little more than a full turn for an angle, so
/// that an extremum opposite the equilibrium is inside the range, not on its ends; ± two
/// length scales for a length.
fn default_range(q: f64, angle: bool, length_scale: f64) -> (f64, f64) {
    let w = if angle {
        1.1 * std::f64::consts::PI
    } else {
        2.0 * length_scale
    };
    (q - w, q + w)
}

/// What the curve holds: the other coordinates at `q0`, the unknown magnitudes at `u`, by name.
fn held(model: &Model, c: usize, q0: &[f64], u: &[f64]) -> indexmap::IndexMap<String, f64> {
    let mut held: indexmap::IndexMap<String, f64> = model
        .coords
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != c)
        .map(|(i, cd)| (cd.name.clone(), q0[i]))
        .collect();
    for (l, v) in model.magnitude_loads.iter().zip(u) {
        held.insert(model.load(*l).name.clone(), *v);
    }
    held
}

/// V at every value, from sample `start` (whose positions are `p`) outwards, each side
/// continued from its neighbour; each minimum or maximum refined as soon as its neighbours
/// are known, from the positions of its middle sample (near: each assembly takes a step or
/// two). The extrema in order of the coordinate.
fn walk(
    values: &[f64],
    start: usize,
    p: &[f64],
    curve: &Curve,
) -> (Vec<Option<f64>>, Vec<Extremum>) {
    let mut energy = vec![None; values.len()];
    let mut extrema = Vec::new();
    let mut at = p.to_vec();
    let mut prev = p.to_vec();
    for i in start..values.len() {
        energy[i] = (curve.value)(values[i], &mut at);
        // the middle i − 1, but not `start` (its other neighbour comes with the second walk)
        if i >= start + 2 {
            extrema.extend(extremum(values, &energy, i - 1, &prev, curve));
        }
        prev.clone_from(&at);
    }
    at = p.to_vec();
    prev = p.to_vec();
    for i in (0..start).rev() {
        energy[i] = (curve.value)(values[i], &mut at);
        extrema.extend(extremum(values, &energy, i + 1, &prev, curve));
        prev.clone_from(&at);
    }
    extrema.sort_by(|a, b| a.value.total_cmp(&b.value));
    (energy, extrema)
}

/// Where the slope changes sign between `lo` and `hi`, by bisection to the last bit; or the
/// bracket left when the slope has no value at some point of it.
fn slope_zero(curve: &Curve, p: &[f64], lo: f64, hi: f64) -> Result<f64, (f64, f64)> {
    let (mut lo, mut hi) = (lo, hi);
    let mut at_lo = (curve.slope)(lo, p).ok_or((lo, hi))?;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        let s = (curve.slope)(mid, p).ok_or((lo, hi))?;
        if s == 0.0 {
            return Ok(mid);
        }
        if (s > 0.0) == (at_lo > 0.0) {
            (lo, at_lo) = (mid, s);
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The minimum of `sign`·V between `lo` and `hi` by golden-section search (V is flat to
/// second order there: its place is known to about √ε).
fn golden(curve: &Curve, p: &[f64], lo: f64, hi: f64, sign: f64) -> f64 {
    let f = |x: f64| (curve.value)(x, &mut p.to_vec()).map_or(f64::INFINITY, |e| sign * e);
    let (mut lo, mut hi) = (lo.min(hi), lo.max(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if (hi - lo).abs() < 1e-10 * (1.0 + lo.abs()) {
            break;
        }
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    0.5 * (lo + hi)
}

/// V and its exact slope dV/dq at a value of the coordinate, assembled from given positions.
struct Curve<'a> {
    value: &'a dyn Fn(f64, &mut Vec<f64>) -> Option<f64>,
    slope: &'a dyn Fn(f64, &[f64]) -> Option<f64>,
}

/// Whether sample `j` is a minimum or maximum of the sampled V (between its neighbours, with
/// all three known and not flat to rounding); if so, refined to where the exact slope dV/dq
/// changes sign, by bisection over the bracket of the neighbours (or by golden section on V
/// where the slope has no value), each evaluation assembled from `p` (the positions at
/// sample j).
fn extremum(
    values: &[f64],
    energy: &[Option<f64>],
    j: usize,
    p: &[f64],
    curve: &Curve,
) -> Option<Extremum> {
    if j == 0 || j + 1 >= values.len() {
        return None;
    }
    let (a, b, c) = (energy[j - 1]?, energy[j]?, energy[j + 1]?);
    let scale = a.abs().max(b.abs()).max(c.abs()).max(1e-300);
    let minimum = b < a && b <= c;
    let maximum = b > a && b >= c;
    // a flat run (V constant to rounding) has no extremum worth naming
    if !(minimum || maximum) || (a - b).abs().max((c - b).abs()) < 1e-12 * scale {
        return None;
    }
    let (lo, hi) = (values[j - 1], values[j + 1]);
    let x = match slope_zero(curve, p, lo, hi) {
        Ok(x) => x,
        // where the slope has no value (∂p/∂q singular: the extremum is at a singular
        // position of the mechanism), V itself, by golden-section search on what is left
        Err((lo, hi)) => golden(curve, p, lo, hi, if minimum { 1.0 } else { -1.0 }),
    };
    Some(Extremum {
        kind: if minimum { "minimum" } else { "maximum" }.to_string(),
        value: x,
        energy: (curve.value)(x, &mut p.to_vec()).unwrap_or(b),
    })
}

impl EnergyCurve {
    /// The rows as CSV: the coordinate and V (empty where the mechanism does not assemble).
    pub fn csv(&self) -> String {
        let mut out = format!("{},V\n", crate::sweep::csv_field(&self.coordinate));
        for r in &self.rows {
            match r.energy {
                Some(e) => out.push_str(&format!("{:e},{e:e}\n", r.value)),
                None => out.push_str(&format!("{:e},\n", r.value)),
            }
        }
        out
    }

    /// A readable summary: what is held, the minima and maxima.
    pub fn text(&self) -> String {
        use crate::fmt::fmt_num;
        let show = |v: f64| {
            if self.angle {
                format!("{} rad ({}°)", fmt_num(v), fmt_num(v.to_degrees()))
            } else {
                fmt_num(v)
            }
        };
        let mut out = format!("Potential energy V({})\n", self.coordinate);
        if !self.held.is_empty() {
            let h: Vec<String> = self
                .held
                .iter()
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect();
            out.push_str(&format!("  held at the equilibrium: {}\n", h.join(", ")));
        }
        if let (Some(a), Some(b)) = (self.rows.first(), self.rows.last()) {
            out.push_str(&format!(
                "  over {} … {}, {} samples\n",
                show(a.value),
                show(b.value),
                self.rows.len()
            ));
        }
        let gaps = self.rows.iter().filter(|r| r.energy.is_none()).count();
        if gaps > 0 {
            out.push_str(&format!(
                "  the mechanism does not assemble at {gaps} of them\n"
            ));
        }
        if self.extrema.is_empty() {
            out.push_str("  no minimum or maximum inside the range\n");
        }
        for e in &self.extrema {
            let what = if e.kind == "minimum" {
                "stable"
            } else {
                "unstable"
            };
            out.push_str(&format!(
                "  {} at {} = {}: V = {} ({what} equilibrium)\n",
                e.kind,
                self.coordinate,
                show(e.value),
                fmt_num(e.energy)
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_energy_curve_past_its_time_limit_is_refused_saying_how_far_it_got() {
        let text = include_str!("../problems/rod_pivot.json");
        let problem = crate::Problem::from_json(text).expect("a bundled problem");
        let model = problem.model();
        let name = model.coords[0].name.clone();
        let params = model.parameter_values(&[]).expect("its parameters");
        // within the limit: every sample
        let curve = energy_within(model, &params, (&name, None, 12), TIME_LIMIT).expect("a curve");
        assert_eq!(curve.rows.len(), 13);
        // no time at all: refused, the samples done and the way out named
        let e = energy_within(model, &params, (&name, None, 12), std::time::Duration::ZERO)
            .expect_err("past the limit");
        assert_eq!(e.kind, ErrorKind::Limit);
        assert_eq!(e.path, "steps");
        let text = e.to_string();
        assert!(text.contains("after 0 of its 13 samples"), "{text}");
        assert!(text.contains("--steps"), "{text}");
    }
}
