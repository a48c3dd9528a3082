//! Statically indeterminate structures with elastic members (issue 10): a link with a
//! `stiffness` (EA/L) stretches. The small-displacement answer is tested against the closed
//! form and against the force method written out here; the geometrically exact one against
//! equilibrium on the deformed shape, computed here without the solver.

mod common;
use virtwork::solution::{MemberState, StabilityKind};
use virtwork::{ErrorKind, Problem};

fn three_bars(h: f64, theta_deg: f64, ea: f64, p: f64) -> Problem {
    let mut pr = common::problem("three_bar_truss.json");
    pr.set_parameter("h", h).unwrap();
    pr.set_parameter("theta", theta_deg.to_radians()).unwrap();
    pr.set_parameter("EA", ea).unwrap();
    pr.set_parameter("P", p).unwrap();
    pr
}

fn close(what: &str, got: f64, want: f64, rel: f64, scale: f64) {
    assert!(
        (got - want).abs() <= rel * scale,
        "{what}: got {got}, want {want} (relative {})",
        (got - want).abs() / scale
    );
}

/// The node's downward displacement v on the deformed shape, by bisection on the vertical
/// balance BD + 2 CD cos(angle) = P (symmetry keeps D on the axis).
fn three_bars_exact(h: f64, theta: f64, ea: f64, p: f64) -> (f64, f64, f64) {
    let a = h * theta.tan();
    let (k_mid, k_side, l_side) = (ea / h, ea * theta.cos() / h, h / theta.cos());
    let forces = |v: f64| {
        let y = h + v;
        let len = a.hypot(y);
        (k_mid * v, k_side * (len - l_side), y / len)
    };
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let (n_mid, n_side, c) = forces(mid);
        if n_mid + 2.0 * n_side * c > p {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (n_mid, n_side, _) = forces(lo);
    (lo, n_mid, n_side)
}

#[test]
fn three_bars_to_a_ceiling_small_displacement_closed_form() {
    for (h, theta, ea, p) in [
        (2.0, 40.0, 2e7, 1e4),
        (1.0, 30.0, 2e8, 5e3),
        (3.5, 62.0, 4e5, 2e3),
    ] {
        let s = three_bars(h, theta, ea, p).solve().unwrap();
        let c = theta.to_radians().cos();
        let mid = p / (1.0 + 2.0 * c.powi(3));
        let side = p * c * c / (1.0 + 2.0 * c.powi(3));
        let m = |n: &str| s.members[n].small_displacement.unwrap();
        close("BD small", m("BD"), mid, 1e-10, p);
        close("AD small", m("AD"), side, 1e-10, p);
        close("CD small", m("CD"), side, 1e-10, p);
        let d = s.deformation.as_ref().unwrap();
        let v = p * h / (ea * (1.0 + 2.0 * c.powi(3)));
        close("D down", -d.small_displacements["D"].dy, v, 1e-10, v);
        assert!(d.small_displacements["D"].dx.abs() <= 1e-12 * v);
        assert_eq!(s.members["BD"].state, MemberState::Tension);
        assert_eq!(s.members["BD"].kind, "elastic link");
        assert!(s.cross_check.agrees, "{:?}", s.cross_check);
        assert_eq!(s.stability.kind, StabilityKind::Stable);
        assert_eq!(s.degrees_of_freedom.count, 2);
    }
}

#[test]
fn three_bars_geometrically_exact_on_the_deformed_shape() {
    // EA/P from 2000 (strains of 1e-4: the answers agree to that) down to 10 (strains of 5%:
    // they differ by as much)
    for (ea, p, differ) in [(2e7, 1e4, false), (1e5, 1e4, true)] {
        let (h, theta) = (2.0, 40.0);
        let s = three_bars(h, theta, ea, p).solve().unwrap();
        let (v, n_mid, n_side) = three_bars_exact(h, theta.to_radians(), ea, p);
        close("BD exact", s.members["BD"].force.unwrap(), n_mid, 1e-10, p);
        close("AD exact", s.members["AD"].force.unwrap(), n_side, 1e-10, p);
        close("CD exact", s.members["CD"].force.unwrap(), n_side, 1e-10, p);
        let d = s.deformation.as_ref().unwrap();
        close("D exact", -d.displacements["D"].dy, v, 1e-10, v);
        close("BD stretch", s.members["BD"].stretch.unwrap(), v, 1e-10, v);
        let small = s.members["BD"].small_displacement.unwrap();
        let gap = (s.members["BD"].force.unwrap() - small).abs() / p;
        if differ {
            assert!(gap > 1e-3, "gap {gap}");
        } else {
            assert!(gap < 1e-3 && gap > 0.0, "gap {gap}");
        }
        assert!(s.cross_check.agrees);
        assert!(s.solver.relative_residual <= 1e-10);
    }
}

/// Node D at the origin hangs from three anchors by elastic bars of different stiffness under
/// an inclined load: statically indeterminate to degree 1. The force method: release BD
/// (redundant X), solve the two-bar truss for the load (N0) and for a unit tension in BD
/// (N1) by the joint's equilibrium, and close the gap in BD: X = −Σ N0 N1 f / (Σ N1² f + f_BD),
/// f = 1/k each member's flexibility.
#[test]
fn an_indeterminate_truss_against_the_force_method() {
    let anchors = [(-2.0, 1.5), (0.3, 2.0), (1.5, 1.0)];
    let ks = [3e6, 7e6, 1.2e7];
    let load = (3000.0, -8000.0);
    let json = format!(
        r#"{{ "title": "force method", "parameters": {{}},
  "bodies": [ {{ "name": "D", "type": "particle", "guess": {{ "x": 0, "y": 0 }} }} ],
  "joints": [
    {{ "name": "AD", "type": "link", "points": [[{}, {}], "D"], "length": {}, "stiffness": {} }},
    {{ "name": "BD", "type": "link", "points": [[{}, {}], "D"], "length": {}, "stiffness": {} }},
    {{ "name": "CD", "type": "link", "points": [[{}, {}], "D"], "length": {}, "stiffness": {} }}
  ],
  "loads": [ {{ "name": "F", "type": "force", "point": "D", "vector": [{}, {}] }} ],
  "coordinates": [], "unknowns": [] }}"#,
        anchors[0].0,
        anchors[0].1,
        f64::hypot(anchors[0].0, anchors[0].1),
        ks[0],
        anchors[1].0,
        anchors[1].1,
        f64::hypot(anchors[1].0, anchors[1].1),
        ks[1],
        anchors[2].0,
        anchors[2].1,
        f64::hypot(anchors[2].0, anchors[2].1),
        ks[2],
        load.0,
        load.1
    );
    let s = Problem::from_json(&json).unwrap().solve().unwrap();
    // unit vectors from D to each anchor: a tension N pulls D along them
    let e: Vec<(f64, f64)> = anchors
        .iter()
        .map(|&(x, y)| {
            let l = x.hypot(y);
            (x / l, y / l)
        })
        .collect();
    // N_A e_A + N_C e_C = −(force on D), by Cramer's rule
    let two_bar = |fx: f64, fy: f64| {
        let det = e[0].0 * e[2].1 - e[2].0 * e[0].1;
        let na = (-fx * e[2].1 + fy * e[2].0) / det;
        let nc = (-fy * e[0].0 + fx * e[0].1) / det;
        (na, nc)
    };
    let (a0, c0) = two_bar(load.0, load.1);
    let (a1, c1) = two_bar(e[1].0, e[1].1); // a unit tension in BD pulls D along e_B
    let f: Vec<f64> = ks.iter().map(|k| 1.0 / k).collect();
    let x = -(a0 * a1 * f[0] + c0 * c1 * f[2]) / (a1 * a1 * f[0] + c1 * c1 * f[2] + f[1]);
    let size = load.0.hypot(load.1);
    let m = |n: &str| s.members[n].small_displacement.unwrap();
    close("AD", m("AD"), a0 + x * a1, 1e-10, size);
    close("BD", m("BD"), x, 1e-10, size);
    close("CD", m("CD"), c0 + x * c1, 1e-10, size);
    // the exact answer balances D on its deformed position with each bar's k·(|r − D| − L)
    let pose = &s.poses["D"];
    let (mut fx, mut fy) = load;
    for (i, (n, &(ax, ay))) in ["AD", "BD", "CD"].iter().zip(&anchors).enumerate() {
        let (dx, dy) = (ax - pose.x, ay - pose.y);
        let len = dx.hypot(dy);
        let tension = ks[i] * (len - ax.hypot(ay));
        close(n, s.members[*n].force.unwrap(), tension, 1e-10, size);
        fx += tension * dx / len;
        fy += tension * dy / len;
    }
    assert!(fx.hypot(fy) <= 1e-9 * size, "ΣF on D = ({fx}, {fy})");
    assert!(s.cross_check.agrees);
}

#[test]
fn a_rigid_link_among_elastic_ones_carries_what_they_cannot() {
    // BD rigid: D cannot move down, so the side bars stretch by nothing to first order and BD
    // takes the whole load; by symmetry that holds on the deformed shape too
    let text = std::fs::read_to_string(format!(
        "{}/problems/three_bar_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#""length": "h", "stiffness": "EA/h""#, r#""length": "h""#);
    let s = Problem::from_json(&text).unwrap().solve().unwrap();
    let bd = &s.members["BD"];
    assert_eq!(bd.kind, "link");
    close("BD", bd.force.unwrap(), 1e4, 1e-10, 1e4);
    close("BD small", bd.small_displacement.unwrap(), 1e4, 1e-10, 1e4);
    close("AD", s.members["AD"].force.unwrap(), 0.0, 1e-10, 1e4);
    assert_eq!(s.members["AD"].state, MemberState::Zero);
    assert_eq!(s.degrees_of_freedom.count, 1);
    assert!(s.cross_check.agrees);
}

#[test]
fn the_json_carries_the_deformation_and_both_answers() {
    let s = common::problem("three_bar_truss.json").solve().unwrap();
    let v: serde_json::Value = serde_json::to_value(&s).unwrap();
    let bd = &v["members"]["BD"];
    assert!(bd["force"].is_number() && bd["small_displacement"].is_number());
    assert!(bd["stretch"].is_number());
    assert_eq!(bd["kind"], "elastic link");
    assert!(
        v["deformation"]["displacements"]["D"]["dy"]
            .as_f64()
            .unwrap()
            < 0.0
    );
    assert!(v["deformation"]["small_displacements"]["D"]["dx"].is_number());
    assert!(v["deformation"]["largest_relative"].as_f64().unwrap() < 1e-3);
    let report = virtwork::report::text(&s, &virtwork::report::ReportOptions::default());
    assert!(report.contains("small-displacement force"), "{report}");
    assert!(report.contains("Deformation"), "{report}");
}

#[test]
fn elastic_input_that_cannot_work_says_where() {
    let text = std::fs::read_to_string(format!(
        "{}/problems/three_bar_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let bad = |from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        Problem::from_json(&text.replace(from, to)).and_then(|p| p.solve())
    };
    let e = bad(r#""stiffness": "EA/h""#, r#""stiffness": "-EA/h""#).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("joints[1].stiffness"), "{e}");
    let e = bad(r#""unknowns": []"#, r#""unknowns": ["BD"]"#).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(
        e.to_string()
            .contains("unknowns[0]: \"BD\": an elastic member's force follows from its stretch"),
        "{e}"
    );
    let e = bad(
        r#""coordinates": []"#,
        r#""coordinates": [{ "name": "x", "type": "x", "point": "D", "value": 0 }]"#,
    )
    .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("it takes no coordinates"), "{e}");
    let e = bad(
        r#""unknowns": []"#,
        r#""unknowns": [], "settings": { "engine": "reduced" }"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("settings.engine"), "{e}");
    let e = bad(r#""points": [[0, "h"], "D"]"#, r#""points": ["D", "D"]"#).unwrap_err();
    assert!(
        e.to_string()
            .contains("joints[1].points: a link joins a point to itself"),
        "{e}"
    );
    // one bar alone does not hold D sideways: named as the rigid structure's collapse
    let one = r#"{ "parameters": {}, "bodies": [ { "name": "D", "type": "particle", "guess": { "x": 0, "y": 0 } } ],
      "joints": [ { "name": "BD", "type": "link", "points": [[0, 2], "D"], "length": 2, "stiffness": 1e6 } ],
      "loads": [ { "type": "force", "point": "D", "vector": [0, -1000] } ], "coordinates": [], "unknowns": [] }"#;
    let e = Problem::from_json(one).unwrap().solve().unwrap_err();
    assert_eq!(e.kind, ErrorKind::IllPosed);
    assert!(
        e.to_string().contains("do not hold this structure")
            && e.to_string().contains("\"D\" can still translate"),
        "{e}"
    );
}

#[test]
fn the_checker_grades_the_textbook_answer() {
    use virtwork::check::{Checker, Verdict};
    let p = common::problem("three_bar_truss.json");
    let c = Checker::new(&p, None).unwrap();
    let asked: Vec<&str> = c.quantities().map(|q| q.0).collect();
    assert_eq!(asked, ["AD", "BD", "CD"]);
    let grade = |n: &str, a: &str| c.check_one(n, a, 1.0, virtwork::check::NUMBER_TOL);
    let r = grade("BD", "P/(1 + 2*cos(theta)^3)");
    assert_eq!(r.verdict, Verdict::Correct, "{}", r.feedback);
    let r = grade("F_AD", "P*cos(theta)^2/(1 + 2*cos(theta)^3)");
    assert_eq!(r.verdict, Verdict::Correct, "{}", r.feedback);
    let slip = grade("BD", "-P/(1 + 2*cos(theta)^3)");
    assert_eq!(slip.verdict, Verdict::Incorrect);
    assert!(
        slip.feedback
            .contains("Right magnitude, but BD is in tension"),
        "{}",
        slip.feedback
    );
    // the statically determinate guess (BD alone, or an equal share) is wrong
    assert_eq!(grade("BD", "P/3").verdict, Verdict::Incorrect);
}
