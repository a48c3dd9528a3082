//! Every equilibrium of a problem with one or two unknown coordinates: Newton from a grid of
//! guesses, the distinct solutions sorted, each with its stability.

use super::{solve_with, Search};
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::model::Model;
use crate::solution::Solution;

/// See [`crate::Problem::all_equilibria`].
///
/// # Errors
/// As [`crate::Problem::all_equilibria`].
pub(crate) fn all_equilibria(model: &Model, params: &[f64]) -> Result<Vec<Solution>, Error> {
    let coords: Vec<usize> = (0..model.coords.len())
        .filter(|&c| model.coords[c].unknown)
        .collect();
    if coords.is_empty() || coords.len() > 2 {
        return Err(Error::new(
            ErrorKind::Invalid,
            "unknowns",
            format!(
                "a search for every equilibrium needs one or two unknown coordinates; this problem has {}",
                coords.len()
            ),
        ));
    }
    let inst = model.instantiate(params)?;
    let per: usize = if coords.len() == 1 { 72 } else { 24 };
    let ranges: Vec<(f64, f64)> = coords
        .iter()
        .map(|&c| {
            if model.coords[c].is_angle() {
                (-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                let g = inst.coords[c];
                let l = inst.length_scale;
                (g - 2.0 * l, g + 2.0 * l)
            }
        })
        .collect();
    let mut found: Vec<Solution> = Vec::new();
    let mut first_error = None;
    let total = per.pow(coords.len() as u32);
    // each guess gets Newton alone (the grid is the fallback), all of them together the
    // time limit of one solve
    let search = Search {
        fallbacks: false,
        ..Search::default()
    };
    // one copy of the model whose guesses change from one grid point to the next
    let mut guessed = model.clone();
    for k in 0..total {
        if std::time::Instant::now() >= search.deadline {
            break;
        }
        let mut idx = k;
        for (&c, &(lo, hi)) in coords.iter().zip(&ranges) {
            let i = idx % per;
            idx /= per;
            let v = lo + (hi - lo) * (i as f64 + 0.5) / per as f64;
            guessed.coords[c].guess = Some(Expr::Num(v));
        }
        match solve_with(&guessed, params, &search) {
            Ok(s) => {
                let same = |a: &Solution| {
                    coords.iter().all(|&c| {
                        let name = &model.coords[c].name;
                        let (x, y) = (a.unknowns[name], s.unknowns[name]);
                        if model.coords[c].is_angle() {
                            let d = (x - y).rem_euclid(std::f64::consts::TAU);
                            d.min(std::f64::consts::TAU - d) < 1e-6
                        } else {
                            (x - y).abs() < 1e-6 * inst.length_scale
                        }
                    })
                };
                if !found.iter().any(same) {
                    found.push(s);
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    if found.is_empty() {
        return Err(first_error.unwrap_or_else(|| {
            Error::new(ErrorKind::NoConvergence, "unknowns", "no equilibrium found")
        }));
    }
    let key = |s: &Solution| -> Vec<f64> {
        coords
            .iter()
            .map(|&c| {
                let v = s.unknowns[&model.coords[c].name];
                if model.coords[c].is_angle() {
                    v.rem_euclid(std::f64::consts::TAU)
                } else {
                    v
                }
            })
            .collect()
    };
    found.sort_by(|a, b| {
        key(a)
            .iter()
            .zip(key(b).iter())
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(found)
}
