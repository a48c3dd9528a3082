//! The parts of a drawing: bodies, the joints' and loads' marks, coordinates, reactions, the
//! virtual displacement field, free bodies and the legend.

use super::canvas::{text_width, Canvas, FONT};
use super::{colour, Ctx, DrawOptions, ARROW_MAX, ARROW_MIN};
use crate::body::BodyKind;
use crate::elements::load::Site;
use crate::elements::sketch::Mark;
use crate::ids::{BodyId, PointId};
use crate::model::CoordKind;

/// A number as drawings label it: four significant digits.
pub(crate) fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 3 - v.abs().log10().floor() as i32;
    if (-4..12).contains(&(3 - digits)) {
        let s = format!("{:.*}", digits.max(0) as usize, v);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// The mechanism at its equilibrium, with what the options ask.
pub(super) fn mechanism(c: &mut Canvas, x: &Ctx, opts: &DrawOptions) {
    // tracks and curves under the bodies (a beam on a roller lies along its track), the rest
    // of the joints over them
    let marks: Vec<Vec<Mark>> = x
        .inst
        .joints
        .iter()
        .map(|j| j.sketch(&x.inst.layout, &x.p, &x.view))
        .collect();
    for (j, def) in x.model.joints.iter().enumerate() {
        let under = |m: &&Mark| matches!(m, Mark::Slider { .. } | Mark::Curve { .. });
        if marks[j].iter().any(|m| under(&m)) {
            c.open(
                &format!("joint {} track", x.inst.joints[j].kind()),
                &def.name,
            );
            for m in marks[j].iter().filter(under) {
                ground(c, x, m);
            }
            c.close();
        }
    }
    for b in 0..x.model.bodies.len() {
        body(c, x, BodyId::new(b));
    }
    for (j, def) in x.model.joints.iter().enumerate() {
        c.open(&format!("joint {}", x.inst.joints[j].kind()), &def.name);
        for m in &marks[j] {
            mark(c, x, m, colour::JOINT, None);
        }
        c.close();
    }
    for b in 0..x.model.bodies.len() {
        body_label(c, x, BodyId::new(b));
    }
    loads(c, x);
    coordinates(c, x);
    if opts.reactions {
        reactions(c, x, None);
    }
    if let Some(q) = &opts.displacements {
        displacements(c, x, q);
    }
}

/// A body's points, in pixels.
fn body_points(x: &Ctx, b: BodyId) -> Vec<(PointId, [f64; 2])> {
    let g = &x.inst.layout;
    x.points_of[b.index()]
        .iter()
        .map(|&pt| (pt, x.px(g.pos(pt, &x.p))))
        .collect()
}

/// Where a body's name and its couples go: a bar's middle, else its origin.
fn body_middle(x: &Ctx, b: BodyId) -> [f64; 2] {
    let g = &x.inst.layout;
    let pts = body_points(x, b);
    if x.model.body(b).kind == BodyKind::Bar {
        if let Some((_, m)) = pts
            .iter()
            .find(|(pt, _)| x.model.point(*pt).label.ends_with(".center"))
        {
            return *m;
        }
    }
    x.px(g.origin(b, &x.p))
}

/// A body: a bar as a thick line between its extreme points, a block as the hull of its points
/// (a small rectangle when it has too few), a particle as a dot.
fn body(c: &mut Canvas, x: &Ctx, b: BodyId) {
    let def = x.model.body(b);
    let g = &x.inst.layout;
    let pts = body_points(x, b);
    c.open(&format!("body {}", kind_name(def.kind)), &def.name);
    match def.kind {
        BodyKind::Bar => {
            // the extreme points along the bar's own axis
            let along = |pt: PointId| g.local(pt)[0];
            let lo = pts.iter().min_by(|a, b| along(a.0).total_cmp(&along(b.0)));
            let hi = pts.iter().max_by(|a, b| along(a.0).total_cmp(&along(b.0)));
            if let (Some(a), Some(e)) = (lo, hi) {
                c.line(a.1, e.1, colour::BODY, 7.0);
                c.obstacle(a.1, e.1);
            }
        }
        BodyKind::Block => {
            let hull = hull(&pts.iter().map(|p| p.1).collect::<Vec<_>>());
            if hull.len() >= 3 {
                c.polygon(&hull, "#d5d8dc", colour::BODY, 2.0);
                for i in 0..hull.len() {
                    c.obstacle(hull[i], hull[(i + 1) % hull.len()]);
                }
            } else {
                let o = x.px(g.origin(b, &x.p));
                let phi = g.angle(b, &x.p);
                let corner = |u: f64, v: f64| {
                    let (s, co) = phi.sin_cos();
                    [o[0] + u * co + v * s, o[1] - u * s + v * co]
                };
                let rect = [
                    corner(-18.0, -12.0),
                    corner(18.0, -12.0),
                    corner(18.0, 12.0),
                    corner(-18.0, 12.0),
                ];
                c.polygon(&rect, "#d5d8dc", colour::BODY, 2.0);
                for i in 0..4 {
                    c.obstacle(rect[i], rect[(i + 1) % 4]);
                }
            }
        }
        BodyKind::Particle => {
            let o = x.px(g.origin(b, &x.p));
            c.circle(o, 6.0, colour::BODY, colour::BODY, 1.0);
        }
    }
    c.close();
}

/// A body's name, near its middle (after every bar is drawn, so that it crosses none).
fn body_label(c: &mut Canvas, x: &Ctx, b: BodyId) {
    let name = &x.model.body(b).name;
    c.open("label body-name", name);
    c.label(body_middle(x, b), 10.0, name, colour::BODY);
    c.close();
}

fn kind_name(k: BodyKind) -> &'static str {
    match k {
        BodyKind::Bar => "bar",
        BodyKind::Block => "block",
        BodyKind::Particle => "particle",
    }
}

/// The convex hull of points (pixels), counter-clockwise on the page.
fn hull(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = pts.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 1e-9 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    // a hull of collinear points has no area: not a polygon
    if h.len() < 3 {
        return Vec::new();
    }
    h
}

/// Every load: its marks and a label with its name and size.
fn loads(c: &mut Canvas, x: &Ctx) {
    let k = crate::kinematics::Kinematics::new(x.model, &x.inst);
    for term in crate::virtual_work::terms(&k) {
        let def = x.model.load(term.load);
        let s = def
            .unknown
            .and_then(|_| x.sol.unknowns.get(&def.name).copied())
            .unwrap_or(1.0);
        let marks = x
            .inst
            .load(term.load)
            .sketch(term.part, &x.inst.layout, &x.p, s);
        c.open(&format!("load {}", def.kind.kind_name()), &def.name);
        for m in &marks {
            mark(c, x, m, colour::LOAD, Some(&term.label));
        }
        c.close();
    }
}

/// A force arrow ending at `at` (pixels), labelled at its tail; returns the tail.
fn force(c: &mut Canvas, x: &Ctx, at: [f64; 2], f: [f64; 2], col: &str, label: Option<String>) {
    let size = f[0].hypot(f[1]);
    if !size.is_finite() || size <= 1e-12 * x.force_max.max(f64::MIN_POSITIVE) {
        return;
    }
    let len = x.arrow_length(size);
    // pixels are y down
    let u = [f[0] / size, -f[1] / size];
    let tail = [at[0] - len * u[0], at[1] - len * u[1]];
    c.arrow(tail, at, col, 2.5);
    if let Some(l) = label {
        c.open("label", &l);
        c.label(tail, 5.0, &l, col);
        c.close();
    }
}

/// The part of a joint's mark that lies under the bodies: a slider's track across the
/// picture, a curve over the visible range.
fn ground(c: &mut Canvas, x: &Ctx, m: &Mark) {
    match m {
        Mark::Slider {
            through, direction, ..
        } => {
            if let Some([a, b]) = x.view.clip_line(*through, *direction) {
                let (a, b) = (x.px(a), x.px(b));
                c.line(a, b, colour::JOINT, 1.5);
                c.obstacle(a, b);
                // hatching on the track's right side, every 14 px
                let d = [b[0] - a[0], b[1] - a[1]];
                let len = d[0].hypot(d[1]);
                if len > 0.0 {
                    let u = [d[0] / len, d[1] / len];
                    let nrm = [-u[1], u[0]];
                    let mut t = 0.0;
                    while t < len {
                        let p0 = [a[0] + t * u[0], a[1] + t * u[1]];
                        let p1 = [
                            p0[0] + 7.0 * nrm[0] - 5.0 * u[0],
                            p0[1] + 7.0 * nrm[1] - 5.0 * u[1],
                        ];
                        c.line(p0, p1, colour::JOINT, 0.8);
                        t += 14.0;
                    }
                }
            }
        }
        Mark::Curve { samples, .. } => {
            let pts: Vec<[f64; 2]> = samples.iter().map(|s| x.px(*s)).collect();
            c.polyline(&pts, colour::JOINT, 1.5);
            for w in pts.windows(2) {
                c.obstacle(w[0], w[1]);
            }
        }
        _ => {}
    }
}

/// One mark of a joint or a load; `name` labels a load's arrows.
fn mark(c: &mut Canvas, x: &Ctx, m: &Mark, col: &str, name: Option<&str>) {
    let text = |v: f64| name.map(|n| format!("{n} = {}", short(v)));
    match m {
        Mark::Support(at) => support(c, x.px(*at)),
        Mark::Pin(at) => c.circle(x.px(*at), 4.5, "white", colour::JOINT, 2.0),
        Mark::Weld(at) => {
            let a = x.px(*at);
            c.polygon(
                &[
                    [a[0] - 6.0, a[1] - 6.0],
                    [a[0] + 6.0, a[1] - 6.0],
                    [a[0] + 6.0, a[1] + 6.0],
                    [a[0] - 6.0, a[1] + 6.0],
                ],
                colour::JOINT,
                colour::JOINT,
                1.0,
            );
        }
        Mark::Slider { at, locked, .. } => {
            let a = x.px(*at);
            c.circle(a, 4.0, "white", colour::JOINT, 1.5);
            if *locked {
                c.circle(a, 1.5, colour::JOINT, colour::JOINT, 1.0);
            }
        }
        Mark::Link(a, b) => {
            let (a, b) = (x.px(*a), x.px(*b));
            c.line(a, b, colour::JOINT, 3.0);
            c.obstacle(a, b);
        }
        Mark::Curve { at, .. } => c.circle(x.px(*at), 4.0, "white", colour::JOINT, 1.5),
        Mark::Spring { a, b, tension } => {
            let (pa, pb) = (x.px(*a), x.px(*b));
            zigzag(c, pa, pb, col);
            c.obstacle(pa, pb);
            let (a, b) = (pa, pb);
            if let Some(n) = name {
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                let l = format!("{n}: tension {}", short(*tension));
                c.open("label", n);
                c.label(mid, 8.0, &l, col);
                c.close();
            }
        }
        Mark::Tether {
            point,
            anchor,
            tension,
        } => {
            let (p, a) = (x.px(*point), x.px(*anchor));
            c.line(p, a, colour::JOINT, 1.2);
            c.obstacle(p, a);
            c.circle(a, 3.0, colour::JOINT, colour::JOINT, 1.0);
            let d = [anchor[0] - point[0], anchor[1] - point[1]];
            let len = d[0].hypot(d[1]);
            if len > 0.0 {
                let f = [tension * d[0] / len, tension * d[1] / len];
                force(c, x, p, f, col, text(*tension));
            }
        }
        Mark::Coil { at, moment } => {
            let a = x.px(*at);
            let turns = 2.5 * std::f64::consts::TAU;
            let pts: Vec<[f64; 2]> = (0..=60)
                .map(|i| {
                    let t = turns * i as f64 / 60.0;
                    let r = 4.0 + 10.0 * i as f64 / 60.0;
                    [a[0] + r * t.cos(), a[1] - r * t.sin()]
                })
                .collect();
            c.polyline(&pts, col, 1.2);
            if let Some(l) = text(*moment) {
                c.open("label", name.unwrap_or_default());
                c.label([a[0] + 14.0, a[1]], 4.0, &l, col);
                c.close();
            }
        }
        Mark::Force { at, force: f } => force(c, x, x.px(*at), *f, col, text(f[0].hypot(f[1]))),
        Mark::Couple { body, moment } => {
            couple(c, body_middle(x, *body), *moment, col, text(*moment))
        }
        Mark::Spread {
            a,
            b,
            fa,
            fb,
            direction,
        } => spread(c, x, (*a, *b), (*fa, *fb), *direction, col, name),
    }
}

/// A fixed pin support: a triangle under the hinge and hatched ground.
fn support(c: &mut Canvas, a: [f64; 2]) {
    let (w, h) = (11.0, 14.0);
    c.polygon(
        &[a, [a[0] - w, a[1] + h], [a[0] + w, a[1] + h]],
        "#eaecee",
        colour::JOINT,
        1.5,
    );
    let y = a[1] + h;
    c.line([a[0] - 1.6 * w, y], [a[0] + 1.6 * w, y], colour::JOINT, 1.5);
    let mut t = -1.6 * w;
    while t < 1.6 * w {
        c.line([a[0] + t, y + 6.0], [a[0] + t + 5.0, y], colour::JOINT, 0.8);
        t += 5.0;
    }
    c.circle(a, 3.5, "white", colour::JOINT, 1.5);
}

/// A spring between two pixel points, as a zigzag with straight ends.
fn zigzag(c: &mut Canvas, a: [f64; 2], b: [f64; 2], col: &str) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    if len == 0.0 {
        return;
    }
    let u = [d[0] / len, d[1] / len];
    let nrm = [-u[1], u[0]];
    let end = (0.15 * len).min(12.0);
    let teeth = 10;
    let mut pts = vec![a, [a[0] + end * u[0], a[1] + end * u[1]]];
    for i in 0..teeth {
        let t = end + (len - 2.0 * end) * (i as f64 + 0.5) / teeth as f64;
        let side = if i % 2 == 0 { 6.0 } else { -6.0 };
        pts.push([
            a[0] + t * u[0] + side * nrm[0],
            a[1] + t * u[1] + side * nrm[1],
        ]);
    }
    pts.push([b[0] - end * u[0], b[1] - end * u[1]]);
    pts.push(b);
    c.polyline(&pts, col, 1.5);
}

/// A couple about `at`: an arc with a head the way it turns.
fn couple(c: &mut Canvas, at: [f64; 2], m: f64, col: &str, label: Option<String>) {
    if m == 0.0 || !m.is_finite() {
        return;
    }
    let (a0, a1) = if m > 0.0 { (-0.6, 3.6) } else { (3.6, -0.6) };
    c.arc(at, 20.0, a0, a1, col, true);
    if let Some(l) = label {
        c.open("label", &l);
        c.label([at[0], at[1] - 20.0], 6.0, &l, col);
        c.close();
    }
}

/// A distributed load: arrows along the bar, their lengths proportional to the intensity
/// (the largest end 40 px), tips on the bar.
fn spread(
    c: &mut Canvas,
    x: &Ctx,
    (a, b): ([f64; 2], [f64; 2]),
    (fa, fb): (f64, f64),
    d: [f64; 2],
    col: &str,
    name: Option<&str>,
) {
    let big = fa.abs().max(fb.abs());
    if big == 0.0 || !big.is_finite() {
        return;
    }
    let (pa, pb) = (x.px(a), x.px(b));
    let u = [d[0], -d[1]];
    let mut tops = Vec::new();
    for i in 0..=8 {
        let t = i as f64 / 8.0;
        let w = fa + (fb - fa) * t;
        let at = [pa[0] + (pb[0] - pa[0]) * t, pa[1] + (pb[1] - pa[1]) * t];
        let len = 40.0 * w / big;
        let tail = [at[0] - len * u[0], at[1] - len * u[1]];
        if len.abs() > 2.0 {
            c.arrow(tail, at, col, 1.2);
        }
        tops.push(tail);
    }
    c.polyline(&tops, col, 1.2);
    if let Some(n) = name {
        let l = format!("{n}: {} … {} per unit length", short(fa), short(fb));
        c.open("label", n);
        c.label(tops[4], 4.0, &l, col);
        c.close();
    }
}

/// Each coordinate: an angle's arc from its reference, a length's dimension line.
fn coordinates(c: &mut Canvas, x: &Ctx) {
    let g = &x.inst.layout;
    for (i, def) in x.model.coords.iter().enumerate() {
        let Some(&v) = x.sol.coordinates.get(&def.name) else {
            continue;
        };
        c.open("coordinate", &def.name);
        match &def.kind {
            CoordKind::Angle { body, .. } => {
                let at = x.px(g.origin(*body, &x.p));
                let from = x.inst.references[i];
                let ref_end = [at[0] + 48.0 * from.cos(), at[1] - 48.0 * from.sin()];
                c.dashed(at, ref_end, colour::COORDINATE, 1.0);
                angle_arc(c, at, 34.0, from, from + v, &def.name);
            }
            CoordKind::Relative(a, b) => {
                let at = hinge_between(x, *a, *b).unwrap_or_else(|| x.px(g.origin(*b, &x.p)));
                let from = g.angle(*a, &x.p);
                angle_arc(c, at, 26.0, from, from + v, &def.name);
            }
            CoordKind::X(pt) => {
                let q = x.px(g.pos(*pt, &x.p));
                let y = q[1] + 24.0;
                dimension(c, [0.0, y], [q[0], y], &def.name);
            }
            CoordKind::Y(pt) => {
                let q = x.px(g.pos(*pt, &x.p));
                let xx = q[0] + 24.0;
                dimension(c, [xx, 0.0], [xx, q[1]], &def.name);
            }
            CoordKind::Distance(a, b) => {
                let (pa, pb) = (x.px(g.pos(*a, &x.p)), x.px(g.pos(*b, &x.p)));
                let d = [pb[0] - pa[0], pb[1] - pa[1]];
                let len = d[0].hypot(d[1]).max(1e-9);
                let off = [-d[1] / len * 18.0, d[0] / len * 18.0];
                dimension(
                    c,
                    [pa[0] + off[0], pa[1] + off[1]],
                    [pb[0] + off[0], pb[1] + off[1]],
                    &def.name,
                );
            }
        }
        c.close();
    }
}

/// Where two bodies are pinned together, in pixels.
fn hinge_between(x: &Ctx, a: BodyId, b: BodyId) -> Option<[f64; 2]> {
    use crate::elements::joint::Hinge;
    let g = &x.inst.layout;
    x.model.joints.iter().find_map(|j| match j.kind.hinge() {
        Some(Hinge::Bodies(p, q)) => {
            let pair = [g.body_of(p), g.body_of(q)];
            (pair == [Some(a), Some(b)] || pair == [Some(b), Some(a)]).then(|| x.px(g.pos(p, &x.p)))
        }
        _ => None,
    })
}

/// An angle's arc from `from` to `to` (radians, counter-clockwise) with its name.
fn angle_arc(c: &mut Canvas, at: [f64; 2], r: f64, from: f64, to: f64, name: &str) {
    if (to - from).abs() > 1e-9 {
        c.arc(at, r, from, to, colour::COORDINATE, true);
    }
    let mid = 0.5 * (from + to);
    let l = [
        at[0] + (r + 10.0) * mid.cos(),
        at[1] - (r + 10.0) * mid.sin(),
    ];
    c.label(l, 2.0, name, colour::COORDINATE);
}

/// A dimension line with ticks and its name.
fn dimension(c: &mut Canvas, a: [f64; 2], b: [f64; 2], name: &str) {
    c.line(a, b, colour::COORDINATE, 1.0);
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    if len > 0.0 {
        let n = [-d[1] / len * 5.0, d[0] / len * 5.0];
        for p in [a, b] {
            c.line(
                [p[0] - n[0], p[1] - n[1]],
                [p[0] + n[0], p[1] + n[1]],
                colour::COORDINATE,
                1.0,
            );
        }
    }
    c.label(
        [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0],
        4.0,
        name,
        colour::COORDINATE,
    );
}

/// The reactions: of the supports only (`body` = `None`; pins between bodies cancel in the
/// whole), or every joint's on one body.
fn reactions(c: &mut Canvas, x: &Ctx, body: Option<&str>) {
    for (name, r) in &x.sol.cross_check.reactions {
        let mut on: Vec<([f64; 2], [f64; 2], f64)> = Vec::new();
        let m = r.moment.unwrap_or(0.0);
        match body {
            None if r.second.is_none() => on.push((r.point, [r.fx, r.fy], m)),
            None => {}
            Some(b) => {
                if r.on == b {
                    on.push((r.point, [r.fx, r.fy], m));
                }
                if r.second.as_deref() == Some(b) {
                    on.push((r.second_point.unwrap_or(r.point), [-r.fx, -r.fy], -m));
                }
            }
        }
        for (at, f, m) in on {
            c.open("reaction", name);
            let size = f[0].hypot(f[1]);
            let mut l = format!("{name}: {}", short(size));
            if !r.determined {
                l.push_str(" (indeterminate)");
            }
            force(c, x, x.px(at), f, colour::REACTION, Some(l));
            if m != 0.0 {
                couple(
                    c,
                    x.px(at),
                    m,
                    colour::REACTION,
                    Some(format!("{name}: M = {}", short(m))),
                );
            }
            c.close();
        }
    }
}

/// The virtual displacement field of coordinate `q`: at each loaded point the arrow
/// ∂r/∂q·δq from the point, δq chosen so that the longest is [`ARROW_MAX`] pixels.
fn displacements(c: &mut Canvas, x: &Ctx, q: &str) {
    let k = crate::kinematics::Kinematics::new(x.model, &x.inst);
    let g = &x.inst.layout;
    let mut rows: Vec<([f64; 2], [f64; 2], String)> = Vec::new();
    let mut turns: Vec<(BodyId, f64, String)> = Vec::new();
    // the solution's table rows by (load, point) and, for rotations, by load
    let mut table = std::collections::HashMap::new();
    let mut turn_rows = std::collections::HashMap::new();
    for d in &x.sol.virtual_displacements {
        if d.dphi.is_empty() {
            table.insert((d.load.as_str(), d.point.as_str()), d);
        } else {
            turn_rows.insert(d.load.as_str(), d);
        }
    }
    for term in crate::virtual_work::terms(&k) {
        for site in x.inst.load(term.load).sites(term.part, g) {
            let row = match site {
                Site::Point(pt) => {
                    table.get(&(term.label.as_str(), x.model.point(pt).label.as_str()))
                }
                Site::Turn { .. } => turn_rows.get(term.label.as_str()),
            };
            let Some(row) = row else { continue };
            match site {
                Site::Point(pt) => {
                    let d = [
                        row.dx.get(q).copied().unwrap_or(0.0),
                        row.dy.get(q).copied().unwrap_or(0.0),
                    ];
                    rows.push((g.pos(pt, &x.p), d, row.point.clone()));
                }
                Site::Turn { body, .. } => {
                    turns.push((
                        body,
                        row.dphi.get(q).copied().unwrap_or(0.0),
                        row.point.clone(),
                    ));
                }
            }
        }
    }
    let big = rows
        .iter()
        .map(|r| r.1[0].hypot(r.1[1]))
        .fold(0.0, f64::max);
    let dq = if big > 0.0 {
        ARROW_MAX / (x.scale * big)
    } else {
        0.0
    };
    let angle = x
        .model
        .coords
        .iter()
        .find(|c| c.name == q)
        .is_some_and(|c| c.is_angle());
    for (at, d, point) in rows {
        let from = x.px(at);
        let to = [from[0] + d[0] * dq * x.scale, from[1] - d[1] * dq * x.scale];
        c.open("displacement", &point);
        if (to[0] - from[0]).hypot(to[1] - from[1]) > 0.5 {
            c.arrow(from, to, colour::DISPLACEMENT, 2.0);
            c.label(to, 4.0, &format!("δr({point})"), colour::DISPLACEMENT);
        } else {
            c.label(from, 6.0, &format!("δr({point}) = 0"), colour::DISPLACEMENT);
        }
        c.close();
    }
    for (b, w, label) in turns {
        c.open("displacement", &label);
        let l = format!("δφ({label}) = {}·δ{q}", short(w));
        couple(c, body_middle(x, b), w, colour::DISPLACEMENT, Some(l));
        c.close();
    }
    let unit = if angle { " rad" } else { "" };
    c.open("legend", "displacements");
    let b = c.bounds();
    c.note(
        [b[0], b[3] + 8.0],
        &format!(
            "virtual displacements ∂r/∂{q}·δ{q}, drawn for δ{q} = {}{unit}",
            short(dq)
        ),
        colour::DISPLACEMENT,
    );
    c.close();
}

/// How wide a row of free-body diagrams may grow before the next starts below, in pixels.
const ROW_WIDTH: f64 = 1400.0;

/// Free-body diagrams of `bodies` (indices), side by side in rows, each with every force and couple on
/// it: the applied loads and the reactions of its joints.
pub(super) fn free_bodies(c: &mut Canvas, x: &Ctx, bodies: &[usize]) {
    let (mut at, mut row_top, mut row_height) = (0.0, 0.0, 0.0f64);
    for &b in bodies {
        let id = BodyId::new(b);
        let name = &x.model.body(id).name;
        let mut panel = Canvas::default();
        body(&mut panel, x, id);
        body_label(&mut panel, x, id);
        for a in x.sol.cross_check.applied.iter().filter(|a| &a.body == name) {
            panel.open("load", &a.load);
            let label = |v: f64| Some(format!("{} = {}", a.load, short(v)));
            match a.point {
                Some(pt) => force(
                    &mut panel,
                    x,
                    x.px(pt),
                    a.force,
                    colour::LOAD,
                    label(a.force[0].hypot(a.force[1])),
                ),
                None => couple(
                    &mut panel,
                    body_middle(x, id),
                    a.moment,
                    colour::LOAD,
                    label(a.moment),
                ),
            }
            panel.close();
        }
        reactions(&mut panel, x, Some(name));
        let [x0, y0, x1, _] = panel.bounds();
        panel.note(
            [x0, y0 - FONT * 2.0],
            &format!("free body: {name}"),
            colour::JOINT,
        );
        let [_, top, _, bottom] = panel.bounds();
        let width = (x1 - x0).max(text_width(name) + 80.0);
        // panels side by side, in rows at most ROW_WIDTH wide
        if at > 0.0 && at + width > ROW_WIDTH {
            (at, row_top, row_height) = (0.0, row_top + row_height + 40.0, 0.0);
        }
        c.embed(panel, "fbd", name, [at - x0, row_top - top]);
        at += width + 60.0;
        row_height = row_height.max(bottom - top);
    }
}

/// The legend: colours and the arrows' scale.
pub(super) fn legend(c: &mut Canvas, x: &Ctx, opts: &DrawOptions) {
    let b = c.bounds();
    let mut lines = vec![format!(
        "force arrows: length ∝ magnitude, {} px = {} (forces below {} drawn {} px long)",
        ARROW_MAX,
        short(x.force_max),
        short(x.force_max * ARROW_MIN / ARROW_MAX),
        ARROW_MIN
    )];
    let mut colours = "loads red".to_string();
    if opts.reactions || opts.fbd.is_some() {
        colours.push_str(", reactions blue");
    }
    if opts.fbd.is_none() {
        colours.push_str(", coordinates green");
    }
    if opts.displacements.is_some() {
        colours.push_str(", virtual displacements purple");
    }
    lines.push(colours);
    c.open("legend", "scale");
    for (i, l) in lines.iter().enumerate() {
        c.note([b[0], b[3] + 28.0 + 16.0 * i as f64], l, "#555555");
    }
    c.close();
}
