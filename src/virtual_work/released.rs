//! Reactions and member forces by virtual work, the textbook way: release the constraint that
//! carries the force (a link becomes two equal and opposite forces along it, a support's
//! component a force on its point), move the released mechanism by one unit of the freed
//! motion, and write δW = 0: the force times that unit plus every load's work vanishes.

use crate::elements::row::Row;
use crate::elements::Action;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::ids::BodyId;
use crate::kinematics::Kinematics;
use crate::solution::{CrossCheck, Member, Released, UnknownCheck};
use crate::virtual_work::{self, Term};
use indexmap::IndexMap;

/// How the released mechanism moves: `row(c)` is constraint c's place among the rows the
/// system keeps (`None`: a redundant row), `motion(i)` solves the square system
/// [Φ_p; s_p] ṗ = e_i for the i-th of them (`None`: singular).
pub(crate) struct Release<'a> {
    pub(crate) row: &'a dyn Fn(usize) -> Option<usize>,
    pub(crate) motion: &'a dyn Fn(usize) -> Option<Vec<f64>>,
}

/// Each released unknown of the model at the equilibrium (p, u), checked against the free-body
/// value in `cc` (which gains an entry per unknown); each value is also listed in `unknowns`.
///
/// # Errors
/// [`ErrorKind::Invalid`] for a component the joint does not have (or a joint of several
/// components named without one), [`ErrorKind::IllPosed`] for a redundant constraint (its
/// force is statically indeterminate), [`ErrorKind::Singular`] where the released mechanism
/// cannot be moved (a singular configuration).
pub(crate) fn released(
    k: &Kinematics,
    terms: &[Term],
    (p, u): (&[f64], &[f64]),
    release: &Release,
    (cc, unknowns): (&mut CrossCheck, &mut IndexMap<String, f64>),
    members: &IndexMap<String, Member>,
) -> Result<IndexMap<String, Released>, Error> {
    let model = k.model;
    let mut out = IndexMap::new();
    for (name, joint, component, path) in &model.released {
        // the constraint rows of that joint, and the one asked
        let rows: Vec<usize> = (0..k.constraints.len())
            .filter(|&c| model.joints[k.constraints[c].joint.index()].name == *joint)
            .collect();
        let names: Vec<&str> = rows
            .iter()
            .map(|&c| k.constraints[c].component.name())
            .collect();
        let c = match component {
            Some(comp) => rows
                .iter()
                .copied()
                .find(|&c| k.constraints[c].component.name() == comp.as_str()),
            None if rows.len() == 1 => rows.first().copied(),
            None => None,
        };
        let Some(c) = c else {
            let all: Vec<String> = names.iter().map(|c| format!("{joint}.{c}")).collect();
            return Err(Error::new(
                ErrorKind::Invalid,
                path.as_str(),
                match component {
                    Some(comp) => format!("joint \"{joint}\" has no component \"{comp}\""),
                    None => format!("joint \"{joint}\" carries several components: name one"),
                },
            )
            .hint(format!(
                "its components are {}",
                quoted_list(all.iter().map(String::as_str))
            )));
        };
        let Some(i) = (release.row)(c) else {
            return Err(Error::new(
                ErrorKind::IllPosed,
                path.as_str(),
                format!(
                    "{joint}.{} is a redundant constraint here: the structure is statically indeterminate, and releasing it alone leaves it rigid, so virtual work cannot find it",
                    k.constraints[c].component.name()
                ),
            )
            .hint("ask for a member or component that statics determines, or give the members a stiffness"));
        };
        // one unit of the freed motion: the row's change scaled to the motion the force does
        // work in (value = c·μ for the row's multiplier μ)
        let cr = &k.constraints[c];
        let jk = k.inst.joint(cr.joint);
        let unit = jk.released(cr.component, 1.0, k.layout(), p);
        let v: Vec<f64> = (release.motion)(i)
            .ok_or_else(singular)?
            .iter()
            .map(|d| d * unit)
            .collect();
        let component_name = cr.component.name();
        let ne = cc
            .reactions
            .get(joint)
            .filter(|r| r.determined)
            .and_then(|r| r.components.get(component_name).copied());
        let works = works_along(k, terms, (p, u), &v);
        let r = record(
            k,
            terms,
            p,
            (name, &v, works),
            (joint, component_name, ne),
            cc,
        );
        unknowns.insert(name.clone(), r.value);
        out.insert(name.clone(), r);
    }
    for (name, body, path) in &model.released_bars {
        let r = released_bar(
            k,
            terms,
            (p, u),
            release,
            (name, *body, path),
            (cc, members),
        )?;
        unknowns.insert(name.clone(), r.value);
        out.insert(name.clone(), r);
    }
    Ok(out)
}

fn singular() -> Error {
    Error::new(
        ErrorKind::Singular,
        "unknowns",
        "the released mechanism cannot be moved here (a singular configuration): its virtual work is undefined",
    )
}

/// Each load's work along the motion `v` (a load of several parts summed under its label).
fn works_along(
    k: &Kinematics,
    terms: &[Term],
    (p, u): (&[f64], &[f64]),
    v: &[f64],
) -> IndexMap<String, f64> {
    let table = virtual_work::term_table(k, terms, p, u, std::slice::from_ref(&v.to_vec()));
    let mut works = IndexMap::new();
    for (t, row) in terms.iter().zip(&table) {
        let w = row.first().copied().unwrap_or(0.0);
        *works.entry(t.label.clone()).or_insert(0.0) += w;
    }
    works
}

/// The released unknown from the loads' works along its unit motion `v` (a shortening, or a
/// unit along the reaction: value = −Σ work), checked against the free-body value `ne`.
fn record(
    k: &Kinematics,
    terms: &[Term],
    p: &[f64],
    (name, v, works): (&str, &[f64], IndexMap<String, f64>),
    (joint, component, ne): (&str, &str, Option<f64>),
    cc: &mut CrossCheck,
) -> Released {
    let value = -works.values().sum::<f64>();
    let displacements = virtual_work::displacements(k, terms, p, &[(name, v)]);
    let disc = ne.map_or(0.0, |x| {
        (x - value).abs() / x.abs().max(value.abs()).max(cc.force_scale)
    });
    cc.max_relative_discrepancy = cc.max_relative_discrepancy.max(disc);
    cc.agrees = cc.max_relative_discrepancy <= cc.tolerance;
    cc.unknowns.insert(
        name.to_string(),
        UnknownCheck {
            virtual_work: value,
            newton_euler: ne,
            relative_discrepancy: disc,
        },
    );
    Released {
        joint: joint.to_string(),
        component: component.to_string(),
        value,
        virtual_displacements: displacements,
        terms: works,
        newton_euler: ne,
    }
}

/// One end of a bar: the joint's two rows (x, y) and whether the bar's point is the rows'
/// first point.
struct End {
    joint: crate::ids::JointId,
    rows: [Option<usize>; 2],
    bar_point: Option<crate::ids::PointId>,
    bar_first: bool,
}

/// A bar's axial force by virtual work: the bar stays rigid and one of its pins opens along
/// it (the pin's other component holds), so the pin's partner moves a unit toward the bar's
/// other end — the bar shortened by one unit. The loads on the bar's own point at that pin
/// move with the pin's partner (they are loads at the node), so the pin is opened at the end
/// without such a load where there is one.
fn released_bar(
    k: &Kinematics,
    terms: &[Term],
    (p, u): (&[f64], &[f64]),
    release: &Release,
    (name, body, path): (&str, BodyId, &str),
    (cc, members): (&mut CrossCheck, &IndexMap<String, Member>),
) -> Result<Released, Error> {
    let g = k.layout();
    let bar_name = &k.model.bodies[body.index()].name;
    let not_member = |why: &str| {
        Error::new(
            ErrorKind::Invalid,
            path,
            format!("bar \"{name}\" is not a two-force member here: {why}"),
        )
        .hint("a member is a massless bar held at exactly two points, each by a pin or a pivot, and loaded only there; release a joint's component (JOINT.x) instead")
    };
    let Some(member) = members.get(bar_name).filter(|m| m.kind == "bar") else {
        return Err(not_member(
            "it has a mass, a load or a couple between its ends, or more than two joints",
        ));
    };
    // its two ends: the pins' and pivots' rows that hold one of its points
    let mut ends: Vec<End> = Vec::new();
    for (c, cr) in k.constraints.iter().enumerate() {
        let touches = |pt| g.body_of(pt) == Some(body);
        let hold = match cr.row {
            Row::Axis { a, b, axis } => (touches(a) || touches(b)).then_some((a, b, axis)),
            Row::Normal { pt, .. } | Row::Curve { pt, .. } | Row::Position { pt, .. }
                if touches(pt) =>
            {
                return Err(not_member("one of its ends is not a pin or a pivot"));
            }
            Row::Distance { a, b, .. } if touches(a) || touches(b) => {
                return Err(not_member("one of its ends is not a pin or a pivot"));
            }
            Row::Angle { a, b, .. } if a == Some(body) || b == body => {
                return Err(not_member("a joint holds its angle"));
            }
            _ => None,
        };
        let Some((a, b, axis)) = hold else {
            continue; // a row that does not touch the bar
        };
        let i = match ends.iter().position(|e| e.joint == cr.joint) {
            Some(i) => i,
            None => {
                ends.push(End {
                    joint: cr.joint,
                    rows: [None; 2],
                    bar_point: None,
                    bar_first: touches(a),
                });
                ends.len() - 1
            }
        };
        ends[i].rows[axis] = Some(c);
        ends[i].bar_point = Some(if touches(a) { a } else { b });
    }
    let [near, far] = match <[End; 2]>::try_from(ends) {
        Ok(e) => e,
        Err(_) => return Err(not_member("it is not held at exactly two pins or pivots")),
    };
    let (Some(pn), Some(pf)) = (near.bar_point, far.bar_point) else {
        return Err(not_member("one of its ends is not a pin or a pivot"));
    };
    // the loads on the bar's own points at each end
    let l = k.inst.length_scale;
    let at_end = |pt, end| {
        let (q, e) = (k.pos(pt, p), k.pos(end, p));
        g.body_of(pt) == Some(body) && (q[0] - e[0]).hypot(q[1] - e[1]) <= 1e-12 * l
    };
    let loads_at = |end| {
        let mut f = [0.0; 2];
        for t in terms {
            let s = k.model.load(t.load).unknown.map_or(1.0, |i| u[i]);
            for a in virtual_work::applied(k, t, p, s) {
                if let Action::Force(pt, x) = a {
                    if at_end(pt, end) {
                        f[0] += x[0];
                        f[1] += x[1];
                    }
                }
            }
        }
        f
    };
    let (near, far, pn, pf) = if loads_at(pf) != [0.0; 2] && loads_at(pn) == [0.0; 2] {
        (far, near, pf, pn)
    } else {
        (near, far, pn, pf)
    };
    let _ = near;
    let (a, b) = (k.pos(pn, p), k.pos(pf, p));
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let e = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
    let joint_name = &k.model.joints[far.joint.index()].name;
    let [Some(cx), Some(cy)] = far.rows else {
        return Err(not_member("one of its ends is not a pin or a pivot"));
    };
    let (Some(ix), Some(iy)) = ((release.row)(cx), (release.row)(cy)) else {
        return Err(Error::new(
            ErrorKind::IllPosed,
            path,
            format!("{name}'s pin {joint_name} is redundant here: the structure is statically indeterminate, and releasing the bar leaves it rigid, so virtual work cannot find its force"),
        )
        .hint("ask for a member or component that statics determines, or give the members a stiffness"));
    };
    // a unit shortening: the partner moves by −e relative to the bar's point, so the pin's
    // rows (first point minus second) change by +e when the bar's point is first, −e if not
    let sign = if far.bar_first { 1.0 } else { -1.0 };
    let (mx, my) = (
        (release.motion)(ix).ok_or_else(singular)?,
        (release.motion)(iy).ok_or_else(singular)?,
    );
    let v: Vec<f64> = mx
        .iter()
        .zip(&my)
        .map(|(x, y)| sign * (e[0] * x + e[1] * y))
        .collect();
    let mut works = works_along(k, terms, (p, u), &v);
    // the loads on the bar's point at the opened pin ride with the pin's partner: −e more
    let f = loads_at(pf);
    if f != [0.0; 2] {
        let extra = -(f[0] * e[0] + f[1] * e[1]);
        *works
            .entry(format!("loads at {joint_name} (with the node)"))
            .or_insert(0.0) += extra;
    }
    Ok(record(
        k,
        terms,
        p,
        (name, &v, works),
        (bar_name, "axial", member.force),
        cc,
    ))
}
