//! The Newton–Euler cross-check: an independent path to the same answer.
//!
//! For each body, Σ F = 0 and Σ M = 0 (about the body's origin; a particle has no moment
//! equation), with every joint's reaction components and the unknown load magnitudes as
//! unknowns. The equations are assembled from the joints' geometry (each joint's
//! [unit reactions](crate::elements::joint::JointKind::unit_reactions)) and the forces the
//! loads apply at their points (moments as r × F), never from the constraint Jacobian the
//! virtual-work path uses, so a mistake there shows up here. Solved by least squares (SVD) with
//! a rank test; components in the null space are statically indeterminate and are named, not
//! given a value as if it were the answer.
//!
//! The steps, one file each: [`free_body`] assembles and solves the system, [`reactions`]
//! reads each joint's reaction off it (beside the one virtual work found by releasing the
//! constraint), [`members`] gives the members' axial forces (links, two-force bars).

mod free_body;
mod members;
mod reactions;

use crate::elements::joint::Component;
use crate::elements::Action;
use crate::equilibrium::Evaluation;
use crate::error::Error;
use crate::ids::JointId;
use crate::kinematics::Kinematics;
use crate::model::Model;
use crate::solution::{Applied, CrossCheck, UnknownCheck};
use crate::virtual_work;
use free_body::{Col, System};
use indexmap::IndexMap;

/// Readies the sparse analysis of the free-body equations for [`cross_check`] while the
/// equilibrium is still being found (on another thread): the system at the poses of `ev` has
/// the pattern it will have at the answer (every joint's and load's entries are kept, zeros
/// too), and its analysis is left in the problem ([`crate::sparse::Kept`]'s `free_body`), where
/// the cross-check's solve finds it; nothing is factorized. A pattern that differs at the
/// answer is analyzed there again, as without this. `terms` as for [`cross_check`].
pub(crate) fn analyze_ahead(
    model: &Model,
    (k, terms): (&Kinematics, &[virtual_work::Term]),
    ev: &Evaluation,
) {
    System::assemble(model, k, ev, terms).analyze_ahead();
}

/// Runs the cross-check at an equilibrium. `terms` lists the loads' parts
/// ([`virtual_work::terms`]: which load acts on which body, nothing evaluated);
/// `by_virtual_work` holds the reactions virtual work found by releasing each independent
/// constraint (joint, component, value); `condition` is the condition number of the system
/// virtual work solved: the tolerance is widened to 1000·ε·condition where that is larger.
///
/// # Errors
/// [`crate::ErrorKind::Singular`] when the free-body equations are not finite (a zero-length
/// link or spring).
pub(crate) fn cross_check(
    model: &Model,
    (k, terms): (&Kinematics, &[virtual_work::Term]),
    ev: &Evaluation,
    unknowns: &IndexMap<String, f64>,
    by_virtual_work: &[(JointId, Component, f64)],
    condition: f64,
) -> Result<(CrossCheck, IndexMap<String, crate::solution::Member>), Error> {
    let sys = System::assemble(model, k, ev, terms);
    let solved = sys.solve()?;
    let (bodies, mut max_disc) = sys.body_residuals(&solved.x);
    let (ucheck, disc) = unknown_checks(model, &sys, &solved, ev, unknowns);
    max_disc = max_disc.max(disc);
    let found = reactions::reactions(model, k, &sys, &solved, &ev.p, by_virtual_work);
    max_disc = max_disc.max(found.max_discrepancy);
    let members = members::members(
        model,
        k,
        &sys,
        terms,
        &found.reactions,
        (&ev.p, &ev.u),
        sys.force_scale,
    );
    let two_force_members = members
        .iter()
        .filter(|(_, m)| m.kind == "bar")
        .filter_map(|(n, m)| Some((n.clone(), m.force?)))
        .collect();
    let applied = applied_loads(model, k, terms, ev, &sys);
    // near a singular position round-off is amplified by the condition number: the check can
    // only ask for the accuracy the conditioning allows
    let tolerance = model.cross_check_tolerance.max(if condition.is_finite() {
        1e3 * f64::EPSILON * condition
    } else {
        0.0
    });
    let check = CrossCheck {
        agrees: max_disc <= tolerance,
        tolerance,
        max_relative_discrepancy: max_disc,
        unknowns: ucheck,
        reactions: found.reactions,
        bodies,
        indeterminate: found.indeterminate,
        two_force_members,
        force_scale: sys.force_scale,
        applied,
    };
    Ok((check, members))
}

/// Each unknown magnitude by both methods, and the largest relative discrepancy.
fn unknown_checks(
    model: &Model,
    sys: &System,
    solved: &free_body::Solved,
    ev: &Evaluation,
    unknowns: &IndexMap<String, f64>,
) -> (IndexMap<String, UnknownCheck>, f64) {
    let mut out = IndexMap::new();
    let mut max_disc: f64 = 0.0;
    for (c, col) in sys.cols.iter().enumerate() {
        let Col::Magnitude(i) = col else {
            continue;
        };
        let name = &model.load(model.magnitude_loads[*i]).name;
        let vw = unknowns.get(name).copied().unwrap_or(ev.u[*i]);
        let ne = (!solved.undetermined[c]).then_some(solved.x[c]);
        let disc = match ne {
            Some(v) => (v - vw).abs() / v.abs().max(vw.abs()).max(sys.force_scale),
            None => 0.0,
        };
        max_disc = max_disc.max(disc);
        out.insert(
            name.clone(),
            UnknownCheck {
                virtual_work: vw,
                newton_euler: ne,
                relative_discrepancy: disc,
            },
        );
    }
    (out, max_disc)
}

/// Every applied load at equilibrium, body by body (unknown magnitudes at their values).
fn applied_loads(
    model: &Model,
    k: &Kinematics,
    terms: &[virtual_work::Term],
    ev: &Evaluation,
    sys: &System,
) -> Vec<Applied> {
    let mut out = Vec::new();
    for t in terms {
        let s = model.load(t.load).unknown.map_or(1.0, |i| ev.u[i]);
        for action in virtual_work::applied(k, t, &ev.p, s) {
            let (body, point, force, moment) = match action {
                Action::Force(pt, f) => match k.layout().body_of(pt) {
                    Some(b) => (b, Some(sys.point(pt)), f, 0.0),
                    None => continue,
                },
                Action::Couple(b, m) => (b, None, [0.0, 0.0], m),
            };
            out.push(Applied {
                load: t.label.clone(),
                body: model.body(body).name.clone(),
                point,
                force,
                moment,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::virtual_work::FLIP_TERM;
    use crate::Problem;

    fn solve_with_flip(text: &str, load: &str) -> crate::Solution {
        let p = Problem::from_json(text).unwrap();
        let i = p.model().load_index(load).unwrap();
        FLIP_TERM.with(|f| f.set(Some(i)));
        let s = p.solve();
        FLIP_TERM.with(|f| f.set(None));
        s.unwrap()
    }

    #[test]
    fn a_flipped_virtual_work_term_is_caught_by_the_cross_check() {
        let cart = include_str!("../../problems/tethered_cart.json");
        let honest = Problem::from_json(cart).unwrap().solve().unwrap();
        assert!(honest.cross_check.agrees);
        // flip the sign of F's term: virtual work now says R = −F/(2 tan θ)
        let broken = solve_with_flip(cart, "F");
        assert!((broken.unknowns["R"] + 86.60254037844388).abs() < 1e-9);
        assert!(!broken.cross_check.agrees, "the check must fail");
        assert!(broken.cross_check.max_relative_discrepancy > 0.5);
        // for an unknown configuration the broken term moves the equilibrium: the free bodies
        // no longer balance
        let rod = include_str!("../../problems/rod_pivot.json");
        let broken = solve_with_flip(rod, "W");
        assert!(!broken.cross_check.agrees);
        assert!(broken.cross_check.bodies["rod"].relative > 1e-3);
    }
}
