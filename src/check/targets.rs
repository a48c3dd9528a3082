//! What a quantity's name asks for: an unknown, a virtual-displacement coefficient, a
//! generalized force, the potential, the equilibrium equation.

use super::*;

/// What a name asks for.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Target {
    Unknown(usize),
    Velocity {
        pt: PointId,
        axis: usize,
        coord: usize,
        label: String,
    },
    Q(usize),
    V,
    Equation(usize),
    /// The kinetic energy T (dynamics).
    T,
    /// An equation of motion, of a coordinate (dynamics).
    Eom(usize),
    /// A member's axial force (tension positive) or a reaction listed in `unknowns`, by its
    /// name in the solution.
    Member(String),
}

impl Target {
    pub(super) fn is_step_formula(&self) -> bool {
        matches!(
            self,
            Target::Q(_) | Target::V | Target::Equation(_) | Target::T | Target::Eom(_)
        )
    }
}

/// What a quantity name asks for.
pub(super) fn resolve_target(model: &Model, name: &str) -> Result<Target, String> {
    if let Some(i) = model.unknowns.iter().position(|(n, _)| n == name) {
        return Ok(Target::Unknown(i));
    }
    let coord = |s: &str| model.coord_index(s);
    if let Some(c) = name.strip_prefix("Q_").and_then(coord) {
        return Ok(Target::Q(c));
    }
    if name == "V" {
        return Ok(Target::V);
    }
    if name == "T" {
        return Ok(Target::T);
    }
    if name == "eom" && model.coords.len() == 1 {
        return Ok(Target::Eom(0));
    }
    if let Some(c) = name.strip_prefix("eom_").and_then(coord) {
        return Ok(Target::Eom(c));
    }
    if name == "equilibrium" && model.coords.len() == 1 {
        return Ok(Target::Equation(0));
    }
    if let Some(c) = name.strip_prefix("equilibrium_").and_then(coord) {
        return Ok(Target::Equation(c));
    }
    for (prefix, axis) in [("dx_", 0), ("dy_", 1)] {
        if let Some(rest) = name.strip_prefix(prefix) {
            if let Some((p, q)) = rest.rsplit_once("/d") {
                let c = coord(q).ok_or_else(|| {
                    format!(
                        "\"{q}\" in {name} is not a coordinate; the coordinates are {}",
                        quoted_list(model.coords.iter().map(|c| c.name.as_str()))
                    )
                })?;
                let pt = resolve_point(model, p)?;
                return Ok(Target::Velocity {
                    pt,
                    axis,
                    coord: c,
                    label: p.to_string(),
                });
            }
        }
    }
    // a member's force: a link's name (rigid or elastic; or F_ and its name), a bar's name, or a reaction or
    // member force the file lists in unknowns
    let bare = name.strip_prefix("F_").unwrap_or(name);
    let is_link = |n: &str| {
        model
            .joints
            .iter()
            .any(|j| j.name == n && matches!(j.kind, crate::elements::joint::Kind::Link(_)))
            || model
                .loads
                .iter()
                .any(|l| l.name == n && l.kind.is_elastic_link())
    };
    if model.released_names().any(|n| n == name) {
        return Ok(Target::Member(name.to_string()));
    }
    if is_link(bare) || (name.starts_with("F_") && model.bodies.iter().any(|b| b.name == bare)) {
        return Ok(Target::Member(bare.to_string()));
    }
    let mut names: Vec<String> = model.unknowns.iter().map(|(n, _)| n.clone()).collect();
    for c in &model.coords {
        names.push(format!("Q_{}", c.name));
    }
    names.push("V".to_string());
    names.push("T".to_string());
    names.extend(model.coords.iter().map(|c| format!("eom_{}", c.name)));
    if model.coords.len() == 1 {
        names.push("equilibrium".to_string());
    } else {
        names.extend(
            model
                .coords
                .iter()
                .map(|c| format!("equilibrium_{}", c.name)),
        );
    }
    let q = model
        .coords
        .first()
        .map_or("q".to_string(), |c| c.name.clone());
    names.push(format!("dx_P/d{q}"));
    names.push(format!("dy_P/d{q}"));
    Err(format!(
        "\"{name}\" is not a quantity of this problem; it has {}",
        quoted_list(names.iter().map(String::as_str))
    ))
}

pub(super) fn resolve_point(model: &Model, p: &str) -> Result<PointId, String> {
    if let Some(l) = model.load_index(p) {
        if let Some(point) = model.loads[l].kind.point() {
            return Ok(point);
        }
    }
    if let Some(j) = model.joints.iter().find(|j| j.name == p) {
        if let Some(pt) = j.kind.points().first() {
            return Ok(*pt);
        }
    }
    // a body's name alone means its origin, as in problem files (a bar's start)
    if let Some(b) = model.bodies.iter().find(|b| b.name == p) {
        let origin = if b.kind == crate::body::BodyKind::Bar {
            "start"
        } else {
            "origin"
        };
        let label = format!("{p}.{origin}");
        if let Some(i) = model.points.iter().position(|pd| pd.label == label) {
            return Ok(PointId::new(i));
        }
    }
    let full: Vec<usize> = model
        .points
        .iter()
        .enumerate()
        .filter(|(_, pd)| {
            pd.body.is_some() && (pd.label == p || pd.label.split_once('.').map(|x| x.1) == Some(p))
        })
        .map(|(i, _)| i)
        .collect();
    let exact: Vec<usize> = full
        .iter()
        .copied()
        .filter(|&i| model.points[i].label == p)
        .collect();
    if let [i] = exact.as_slice() {
        return Ok(PointId::new(*i));
    }
    if let [i] = full.as_slice() {
        return Ok(PointId::new(*i));
    }
    if full.len() > 1 {
        return Err(format!(
            "point \"{p}\" is ambiguous: {}",
            quoted_list(full.iter().map(|&i| model.points[i].label.as_str()))
        ));
    }
    Err(format!(
        "\"{p}\" is not a point, load or joint of this problem; write a load's or joint's name, or body.point"
    ))
}

/// A short name for a point: a joint's name if a joint sits at it, else `body.point`.
pub(super) fn point_name(model: &Model, pt: PointId) -> String {
    model
        .joints
        .iter()
        .find(|j| j.kind.names_its_points() && j.kind.points().contains(&pt))
        .map_or_else(|| model.point(pt).label.clone(), |j| j.name.clone())
}
