//! Each joint's reaction read off the free-body solution, beside the one virtual work found by
//! releasing the constraint (the textbook method), and the components statics leaves open.

use super::free_body::{Col, Solved, System};
use crate::elements::joint::Component;
use crate::ids::JointId;
use crate::kinematics::Kinematics;
use crate::model::Model;
use crate::solution::{Components, Reaction};
use crate::sparse::Grouped;
use crate::tolerances::SHOWN_AS_ZERO;
use indexmap::IndexMap;

/// Every joint's reaction, the components not determined (`joint.component`), and the largest
/// discrepancy between the two methods over the determined joints.
pub(super) struct Found {
    pub(super) reactions: IndexMap<String, Reaction>,
    pub(super) indeterminate: Vec<String>,
    pub(super) max_discrepancy: f64,
}

/// Round-off below 1e-13 of the problem's scale is shown as zero.
fn clean(v: f64, scale: f64) -> f64 {
    if v.abs() < SHOWN_AS_ZERO * scale {
        0.0
    } else {
        v
    }
}

pub(super) fn reactions(
    model: &Model,
    k: &Kinematics,
    sys: &System,
    solved: &Solved,
    p: &[f64],
    by_virtual_work: &[(JointId, Component, f64)],
) -> Found {
    let g = k.layout();
    let (force_scale, l) = (sys.force_scale, sys.l);
    let scale_of = |c: Component| {
        if c == Component::Moment {
            force_scale * l
        } else {
            force_scale
        }
    };
    let nj = model.joints.len();
    let mut found = Found {
        reactions: IndexMap::with_capacity(nj),
        indeterminate: Vec::new(),
        max_discrepancy: 0.0,
    };
    // each joint's columns, and its reactions by virtual work, grouped by joint in one pass
    // each (no list per joint)
    let cols_of = Grouped::new(
        nj,
        sys.cols
            .iter()
            .enumerate()
            .filter_map(|(c, col)| match col {
                Col::Reaction(jj, comp) => Some((jj.index(), (c, *comp))),
                _ => None,
            }),
    );
    let vw_of = Grouped::new(
        nj,
        by_virtual_work
            .iter()
            .map(|&(jj, c, v)| (jj.index(), (c, v))),
    );
    for (j, jd) in model.joints.iter().enumerate() {
        let comps = cols_of.of(j);
        let determined = comps.iter().all(|(c, _)| !solved.undetermined[*c]);
        for (c, comp) in comps {
            if solved.undetermined[*c] {
                found
                    .indeterminate
                    .push(format!("{}.{}", jd.name, comp.name()));
            }
        }
        let value = |want: Component| {
            comps
                .iter()
                .find(|(_, n)| *n == want)
                .map(|(c, _)| solved.x[*c])
        };
        let joint = &k.inst.joints[j];
        let parts = joint.reaction(&value, g, p);
        let mut by_vw = Components::new();
        let mut disc: f64 = 0.0;
        for &(comp, v) in vw_of.of(j) {
            by_vw.set(comp.name(), clean(v, scale_of(comp)));
            if let (true, Some(ne)) = (determined, value(comp)) {
                disc = disc.max((ne - v).abs() / ne.abs().max(v.abs()).max(scale_of(comp)));
            }
        }
        if determined {
            found.max_discrepancy = found.max_discrepancy.max(disc);
        }
        let mut components = Components::new();
        for (c, comp) in comps {
            components.set(comp.name(), clean(solved.x[*c], scale_of(*comp)));
        }
        let body_name = |pt| {
            g.body_of(pt)
                .map(|b: crate::ids::BodyId| model.body(b).name.clone())
        };
        let (fx, fy) = (clean(parts.fx, force_scale), clean(parts.fy, force_scale));
        found.reactions.insert(
            jd.name.clone(),
            Reaction {
                kind: joint.kind().to_string(),
                on: body_name(parts.site).unwrap_or_else(|| "ground".to_string()),
                fx,
                fy,
                magnitude: fx.hypot(fy),
                moment: parts.moment.map(|m| clean(m, force_scale * l)),
                normal: parts.normal.map(|v| clean(v, force_scale)),
                axial: parts.axial.map(|v| clean(v, force_scale)),
                point: sys.point(parts.site),
                second: parts.other.and_then(body_name),
                second_point: parts.other.map(|o| sys.point(o)),
                determined,
                components,
                by_virtual_work: by_vw,
                relative_discrepancy: disc,
            },
        );
    }
    found
}
