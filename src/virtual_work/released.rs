//! Reactions and member forces by virtual work, the textbook way: release the constraint that
//! carries the force (a link becomes two equal and opposite forces along it, a support's
//! component a force on its point), move the released mechanism by one unit of the freed
//! motion, and write δW = 0: the force times that unit plus every load's work vanishes.

use crate::error::{quoted_list, Error, ErrorKind};
use crate::kinematics::Kinematics;
use crate::solution::{CrossCheck, Released, UnknownCheck};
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
) -> Result<IndexMap<String, Released>, Error> {
    let model = k.model;
    let mut out = IndexMap::new();
    let singular = || {
        Error::new(
            ErrorKind::Singular,
            "unknowns",
            "the released mechanism cannot be moved here (a singular configuration): its virtual work is undefined",
        )
    };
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
        let table = virtual_work::term_table(k, terms, p, u, std::slice::from_ref(&v));
        let mut works = IndexMap::new();
        let mut work = 0.0;
        for (t, row) in terms.iter().zip(&table) {
            let w = row.first().copied().unwrap_or(0.0);
            work += w;
            *works.entry(t.label.clone()).or_insert(0.0) += w;
        }
        let value = -work;
        let displacements =
            virtual_work::displacements(k, terms, p, &[(name.as_str(), v.as_slice())]);
        let component_name = cr.component.name().to_string();
        let ne = cc
            .reactions
            .get(joint)
            .filter(|r| r.determined)
            .and_then(|r| r.components.get(&component_name).copied());
        let disc = ne.map_or(0.0, |x| {
            (x - value).abs() / x.abs().max(value.abs()).max(cc.force_scale)
        });
        cc.max_relative_discrepancy = cc.max_relative_discrepancy.max(disc);
        cc.agrees = cc.max_relative_discrepancy <= cc.tolerance;
        cc.unknowns.insert(
            name.clone(),
            UnknownCheck {
                virtual_work: value,
                newton_euler: ne,
                relative_discrepancy: disc,
            },
        );
        unknowns.insert(name.clone(), value);
        out.insert(
            name.clone(),
            Released {
                joint: joint.clone(),
                component: component_name,
                value,
                virtual_displacements: displacements,
                terms: works,
                newton_euler: ne,
            },
        );
    }
    Ok(out)
}
