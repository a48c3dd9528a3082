//! Members: every link (rigid or elastic), and every massless bar held by exactly two joints at two distinct
//! points, with no joint locking its rotation and no load but at those two points (a load on a
//! pin of a truss is a load at a member's end). Each carries a force along the line between
//! its ends: tension positive.

use super::free_body::System;
use crate::elements::Action;
use crate::ids::PointId;
use crate::kinematics::Kinematics;
use crate::model::{BodyKind, Model};
use crate::pose::sub;
use crate::solution::{Member, MemberState, Reaction};
use crate::sparse::Grouped;
use crate::virtual_work;
use indexmap::IndexMap;

/// A member's axial force is "zero" below this fraction of the loads' size.
const ZERO_MEMBER: f64 = 1e-9;

/// Name → member: the rigid links (by the joint's name) in the joints' order, the elastic
/// links, then the bars.
pub(super) fn members(
    model: &Model,
    k: &Kinematics,
    sys: &System,
    terms: &[virtual_work::Term],
    reactions: &IndexMap<String, Reaction>,
    (p, u): (&[f64], &[f64]),
    force_scale: f64,
) -> IndexMap<String, Member> {
    let g = k.layout();
    let zero = ZERO_MEMBER * force_scale;
    let member = |force: f64, determined: bool, kind: &str| Member {
        force: determined.then_some(force),
        state: if !determined {
            MemberState::Indeterminate
        } else if force.abs() <= zero {
            MemberState::Zero
        } else if force > 0.0 {
            MemberState::Tension
        } else {
            MemberState::Compression
        },
        kind: kind.to_string(),
        stretch: None,
        small_displacement: None,
    };
    let mut out = IndexMap::with_capacity(reactions.len());
    for (name, r) in reactions {
        if let (Some(axial), "link") = (r.axial, r.kind.as_str()) {
            out.insert(name.clone(), member(axial, r.determined, "link"));
        }
    }
    // the elastic links: their force is their stretch times their stiffness
    for t in terms {
        if let Some((tension, k_axial, _)) = k.inst.load(t.load).elastic_member(g, p) {
            let mut m = member(tension, true, "elastic link");
            m.stretch = Some(tension / k_axial);
            out.insert(model.load(t.load).name.clone(), m);
        }
    }
    // a bar is a massless rigid body: without one (a truss of links between particles, a
    // pendulum) the passes below would find nothing
    let massless = |bi: usize| !k.inst.masses[bi].is_some_and(|(m, _)| m != 0.0);
    let bar_like = |bi: usize| model.bodies[bi].kind != BodyKind::Particle && massless(bi);
    if !(0..model.bodies.len()).any(bar_like) {
        return out;
    }
    // one pass over the loads and one over the joints: where each body is loaded, where it is
    // joined, which bodies a joint holds against rotation
    let nb = model.bodies.len();
    let mut loads: Vec<(usize, (PointId, [f64; 2]))> = Vec::new();
    let mut couple = vec![false; nb];
    for t in terms {
        let s = model.load(t.load).unknown.map_or(1.0, |i| u[i]);
        for a in virtual_work::applied(k, t, p, s) {
            match a {
                Action::Force(pt, f) => {
                    if let Some(b) = g.body_of(pt) {
                        loads.push((b.index(), (pt, f)));
                    }
                }
                Action::Couple(b, m) => couple[b.index()] |= m != 0.0,
            }
        }
    }
    let loads_at = Grouped::new(nb, loads.into_iter());
    let mut rotation_locked = vec![false; nb];
    for joint in &k.inst.joints {
        for a in joint.unit_reactions(g, p).iter().flat_map(|(_, a)| a) {
            if let Action::Couple(bb, _) = a {
                rotation_locked[bb.index()] = true;
            }
        }
    }
    let ends_of = Grouped::new(
        nb,
        model.joints.iter().enumerate().flat_map(|(j, joint)| {
            joint
                .kind
                .points()
                .into_iter()
                .filter_map(move |pt| g.body_of(pt).map(|b| (b.index(), (j, pt))))
        }),
    );
    let l = k.inst.length_scale;
    for (bi, body) in model.bodies.iter().enumerate() {
        let ends = ends_of.of(bi);
        if !bar_like(bi) || couple[bi] || rotation_locked[bi] || ends.len() != 2 {
            continue;
        }
        let (a, b) = (sys.point(ends[0].1), sys.point(ends[1].1));
        let d = sub(b, a);
        let len = d[0].hypot(d[1]);
        if len <= 1e-12 * l {
            continue;
        }
        // loads only at the two ends (by the point, or where it sits)
        let at = |pt: PointId, e: [f64; 2]| {
            let q = sys.point(pt);
            (q[0] - e[0]).hypot(q[1] - e[1]) <= 1e-12 * l
        };
        if !loads_at
            .of(bi)
            .iter()
            .all(|(pt, _)| at(*pt, a) || at(*pt, b))
        {
            continue;
        }
        // the force on the bar at its first end: that joint's reaction (it acts on its first
        // body; the second body gets the opposite) and the loads there
        let Some(r) = reactions.get(&model.joints[ends[0].0].name) else {
            continue;
        };
        let sign = if r.on == body.name { 1.0 } else { -1.0 };
        let mut f = [sign * r.fx, sign * r.fy];
        for (pt, lf) in loads_at.of(bi) {
            if at(*pt, a) {
                f[0] += lf[0];
                f[1] += lf[1];
            }
        }
        // in tension the end is pulled outward, away from the other end
        let axial = -(f[0] * d[0] + f[1] * d[1]) / len;
        out.insert(body.name.clone(), member(axial, r.determined, "bar"));
    }
    out
}
