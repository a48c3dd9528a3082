//! What the report says about the input and the answer beside the numbers: values that are
//! probably not what the file meant, tethers that would have to push. Shared by both engines.

use crate::fmt::fmt_num;
use crate::model::{Model, UnknownTarget};
use indexmap::IndexMap;

/// Values that are probably not what the file meant: a parameter outside its declared range,
/// and a known angle coordinate beyond a full turn (radians are the unit; `30` is 30 rad).
pub(crate) fn input_warnings(model: &Model, params: &[f64], q: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    // a parameter that gives an angle coordinate its value (`"value": "theta"`) is an angle
    let is_angle_param = |i: usize| {
        model
            .coords
            .iter()
            .any(|c| c.is_angle() && matches!(c.value, Some(crate::expr::Expr::Var(s)) if s == i))
    };
    for (i, p) in model.params.iter().enumerate() {
        let Some([lo, hi]) = &p.range else {
            continue;
        };
        let (Ok(lo), Ok(hi)) = (lo.eval(&params[..i]), hi.eval(&params[..i])) else {
            continue;
        };
        let (lo, hi) = (lo.min(hi), lo.max(hi));
        let v = params[i];
        let slack = 1e-12 * lo.abs().max(hi.abs());
        if v < lo - slack || v > hi + slack {
            let mut w = format!(
                "parameter \"{}\" = {} lies outside its declared range [{}, {}]",
                p.name,
                fmt_num(v),
                fmt_num(lo),
                fmt_num(hi)
            );
            let in_degrees = v.to_radians();
            if is_angle_param(i) && in_degrees >= lo - slack && in_degrees <= hi + slack {
                w.push_str(&format!(
                    "; angles are in radians: for {} degrees write \"{} deg\"",
                    fmt_num(v),
                    fmt_num(v)
                ));
            }
            out.push(w);
        }
    }
    for (c, v) in model.coords.iter().zip(q) {
        if c.is_angle() && !c.unknown && v.abs() > 2.0 * std::f64::consts::PI {
            out.push(format!(
                "the angle \"{}\" is {} rad ({}°), more than a full turn; angles are in radians: for {} degrees write \"{} deg\"",
                c.name,
                fmt_num(*v),
                fmt_num(v.to_degrees()),
                fmt_num(*v),
                fmt_num(*v)
            ));
        }
    }
    out
}

/// The tethers whose tension came out negative (each with a warning): no equilibrium as posed.
pub(crate) fn slack_tethers(
    model: &Model,
    unknowns: &IndexMap<String, f64>,
    warnings: &mut Vec<String>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (name, t) in &model.unknowns {
        if let UnknownTarget::Load(l) = *t {
            if model.load(l).kind.pulls_only() {
                let v = unknowns[name];
                if v < 0.0 {
                    out.push(name.clone());
                    warnings.push(format!(
                        "the tether \"{name}\" would have to push (tension {}): a tether goes slack, so the equilibrium as posed does not exist",
                        fmt_num(v)
                    ));
                }
            }
        }
    }
    out
}

/// Each distributed load's resultant and where it acts on its bar, at the equilibrium p.
pub(crate) fn distributed_loads(
    k: &crate::kinematics::Kinematics,
    p: &[f64],
) -> indexmap::IndexMap<String, crate::solution::Resultant> {
    let g = k.layout();
    let mut out = indexmap::IndexMap::new();
    for (i, load) in k.inst.loads.iter().enumerate() {
        if let Some((force, at, body)) = load.resultant(g, p) {
            let def = &k.model.loads[i];
            let body = body.map_or(String::new(), |b| k.model.bodies[b.index()].name.clone());
            out.insert(
                def.name.clone(),
                crate::solution::Resultant { body, force, at },
            );
        }
    }
    out
}
