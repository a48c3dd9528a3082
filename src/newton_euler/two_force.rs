//! Two-force members: massless bodies without loads of their own, held by exactly two joints
//! at two distinct points, with no joint locking their rotation. They carry a force along the
//! line between the two points.

use crate::elements::Action;
use crate::kinematics::Kinematics;
use crate::model::{BodyKind, Model};
use crate::pose::sub;
use crate::solution::Reaction;
use crate::virtual_work;
use indexmap::IndexMap;

/// Body name → axial force (tension positive).
pub(super) fn members(
    model: &Model,
    k: &Kinematics,
    terms: &[virtual_work::Term],
    reactions: &IndexMap<String, Reaction>,
    p: &[f64],
) -> IndexMap<String, f64> {
    let g = k.layout();
    let mut out = IndexMap::new();
    // one pass over the loads and one over the joints: which bodies are loaded, where each
    // body is joined, which bodies a joint holds against rotation
    let nb = model.bodies.len();
    let mut loaded = vec![false; nb];
    for t in terms {
        for b in k.inst.load(t.load).acts_on(t.part, g) {
            loaded[b.index()] = true;
        }
    }
    let mut ends_of: Vec<Vec<(usize, crate::ids::PointId)>> = vec![Vec::new(); nb];
    let mut rotation_locked = vec![false; nb];
    for (j, joint) in k.inst.joints.iter().enumerate() {
        for pt in model.joints[j].kind.points() {
            if let Some(b) = g.body_of(pt) {
                ends_of[b.index()].push((j, pt));
            }
        }
        for a in joint.unit_reactions(g, p).iter().flat_map(|(_, a)| a) {
            if let Action::Couple(bb, _) = a {
                rotation_locked[bb.index()] = true;
            }
        }
    }
    for (bi, body) in model.bodies.iter().enumerate() {
        if body.kind == BodyKind::Particle || k.inst.masses[bi].is_some_and(|(m, _)| m != 0.0) {
            continue;
        }
        if loaded[bi] {
            continue;
        }
        let ends = &ends_of[bi];
        if rotation_locked[bi] || ends.len() != 2 {
            continue;
        }
        let d = sub(k.pos(ends[1].1, p), k.pos(ends[0].1, p));
        let len = d[0].hypot(d[1]);
        if len == 0.0 {
            continue;
        }
        // the force on the body at its first end: the joint's reaction acts on its first body,
        // the second body gets the opposite
        let Some(r) = reactions.get(&model.joints[ends[0].0].name) else {
            continue;
        };
        let sign = if r.on == body.name { 1.0 } else { -1.0 };
        let f = [sign * r.fx, sign * r.fy];
        // in tension the joint pulls the body's end outward, away from the other end
        let axial = -(f[0] * d[0] + f[1] * d[1]) / len;
        out.insert(body.name.clone(), axial);
    }
    out
}
