//! Structures (issue 10): 0 degrees of freedom is a problem, not an error. Every solver path
//! takes a structure; members report their axial forces (tension positive) against the
//! method of joints in closed form.

mod common;
use virtwork::solution::{MemberState, StabilityKind};
use virtwork::Problem;

fn roof(l: f64, h: f64, p: f64) -> Problem {
    let mut pr = common::problem("roof_truss.json");
    pr.set_parameter("L", l).unwrap();
    pr.set_parameter("h", h).unwrap();
    pr.set_parameter("P", p).unwrap();
    pr
}

#[test]
fn the_roof_truss_by_the_method_of_joints() {
    for (l, h, p) in [(4.0, 1.5, 1000.0), (10.0, 0.3, 7.0), (1.0, 5.0, 1e4)] {
        let s = roof(l, h, p).solve().unwrap();
        assert_eq!(s.stability.kind, StabilityKind::Rigid);
        assert_eq!(s.degrees_of_freedom.count, 0);
        assert!(s.cross_check.agrees);
        let alpha = (2.0 * h / l).atan();
        let m = &s.members;
        common::close("AB", m["AB"].force.unwrap(), p / (2.0 * alpha.tan()), 1e-12);
        common::close(
            "AC",
            m["AC"].force.unwrap(),
            -p / (2.0 * alpha.sin()),
            1e-12,
        );
        common::close(
            "BC",
            m["BC"].force.unwrap(),
            -p / (2.0 * alpha.sin()),
            1e-12,
        );
        assert_eq!(m["AB"].state, MemberState::Tension);
        assert_eq!(m["AC"].state, MemberState::Compression);
        let ra = &s.cross_check.reactions["support_A"];
        common::close("A.y", ra.fy, p / 2.0, 1e-12);
        assert!(ra.fx.abs() <= 1e-12 * p);
    }
}

/// Two bars pinned to a wall at A (0, 0) and C (0, 1), joined at B (1, 1), a load P down at
/// B on bar AB's end: AB = −P√2 (compression), CB = P (tension).
const WALL: &str = r#"{
  "bodies": [
    { "name": "AB", "type": "bar", "length": 1.4142135623730951, "guess": { "angle": "45 deg" } },
    { "name": "CB", "type": "bar", "length": 1, "guess": { "angle": 0 } }
  ],
  "joints": [
    { "name": "A", "type": "pivot", "point": "AB.start", "at": [0, 0] },
    { "name": "C", "type": "pivot", "point": "CB.start", "at": [0, 1] },
    { "name": "B", "type": "pin", "points": ["AB.end", "CB.end"] }
  ],
  "loads": [ { "name": "P", "type": "force", "point": "AB.end", "vector": [0, -10] } ],
  "coordinates": [], "unknowns": [] ENGINE
}"#;

#[test]
fn a_frame_on_a_wall_through_every_solver_path() {
    for engine in [
        "",
        r#", "settings": {"engine": "maximal"}"#,
        r#", "settings": {"engine": "reduced"}"#,
    ] {
        let p = Problem::from_json(&WALL.replace("ENGINE", engine)).unwrap();
        let s = p.solve().unwrap_or_else(|e| panic!("{engine}: {e}"));
        assert_eq!(s.stability.kind, StabilityKind::Rigid, "{engine}");
        assert!(s.cross_check.agrees, "{engine}");
        // a bar loaded at its pin is still a member
        common::close(
            "AB",
            s.members["AB"].force.unwrap(),
            -10.0 * 2f64.sqrt(),
            1e-12,
        );
        common::close("CB", s.members["CB"].force.unwrap(), 10.0, 1e-12);
        assert_eq!(s.cross_check.two_force_members.len(), 2);
        let text = virtwork::report::text(&s, &p.report_options(&[]).unwrap());
        assert!(text.contains("a structure: no degree of freedom"), "{text}");
        assert!(
            text.contains("members (axial force, tension positive)"),
            "{text}"
        );
        assert!(!text.contains("no load does work"), "{text}");
    }
    // the other entry points: --all says it needs a coordinate, the checker takes it
    let p = Problem::from_json(&WALL.replace("ENGINE", "")).unwrap();
    let e = p.all_equilibria().unwrap_err();
    assert!(e.message.contains("unknown coordinates"), "{e}");
    assert!(virtwork::check::Checker::new(&p, None).is_ok());
}

#[test]
fn a_zero_force_member_is_named() {
    // the roof truss with a node D at the middle of AB and a post CD: CD carries nothing
    let text = std::fs::read_to_string(format!(
        "{}/problems/roof_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        r#"{ "name": "C", "type": "particle", "guess": { "x": "L/2", "y": "h" } }"#,
        r#"{ "name": "C", "type": "particle", "guess": { "x": "L/2", "y": "h" } },
    { "name": "D", "type": "particle", "guess": { "x": "L/2", "y": 0 } }"#,
    )
    .replace(
        r#"{ "name": "AB", "type": "link", "points": ["A", "B"], "length": "L" },"#,
        r#"{ "name": "AD", "type": "link", "points": ["A", "D"], "length": "L/2" },
    { "name": "DB", "type": "link", "points": ["D", "B"], "length": "L/2" },
    { "name": "CD", "type": "link", "points": ["C", "D"], "length": "h" },"#,
    );
    let p = Problem::from_json(&text).unwrap();
    let s = p.solve().unwrap();
    assert_eq!(
        s.members["CD"].state,
        MemberState::Zero,
        "{:?}",
        s.members["CD"]
    );
    common::close(
        "AD",
        s.members["AD"].force.unwrap(),
        1000.0 * 4.0 / (4.0 * 1.5),
        1e-12,
    );
    let report = virtwork::report::text(&s, &p.report_options(&[]).unwrap());
    assert!(report.contains("zero-force members: CD"), "{report}");
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["members"]["CD"]["state"], "zero");
    assert_eq!(json["members"]["AD"]["state"], "tension");
}

#[test]
fn a_statically_indeterminate_truss_says_so_and_solves_what_is_determined() {
    // the roof truss on two pivots: the tie AB and the supports' x components are redundant
    // (degree 1); the rafters and the vertical reactions stay determined
    let text = std::fs::read_to_string(format!("{}/problems/roof_truss.json", env!("CARGO_MANIFEST_DIR")))
        .unwrap()
        .replace(
            r#"{ "name": "roller_B", "type": "slider", "point": "B", "through": ["L", 0], "direction": [1, 0] }"#,
            r#"{ "name": "support_B", "type": "pivot", "point": "B", "at": ["L", 0] }"#,
        );
    let p = Problem::from_json(&text).unwrap();
    let s = p.solve().unwrap();
    assert_eq!(s.degrees_of_freedom.redundant.len(), 1);
    assert_eq!(s.members["AB"].state, MemberState::Indeterminate);
    assert_eq!(s.members["AB"].force, None);
    common::close("AC", s.members["AC"].force.unwrap(), -1000.0 / 1.2, 1e-12);
    common::close("A.y", s.cross_check.reactions["support_A"].fy, 500.0, 1e-12);
    let report = virtwork::report::text(&s, &p.report_options(&[]).unwrap());
    assert!(
        report.contains("statically indeterminate to degree 1"),
        "{report}"
    );
    assert!(report.contains("AB.axial"), "{report}");
}

fn roof_with_unknowns(unknowns: &str) -> Result<virtwork::Solution, virtwork::Error> {
    let text = std::fs::read_to_string(format!(
        "{}/problems/roof_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#""unknowns": []"#, &format!(r#""unknowns": {unknowns}"#));
    Problem::from_json(&text)?.solve()
}

#[test]
fn a_member_force_and_a_support_reaction_by_virtual_work() {
    // release AC: C swings about B; per unit shortening of AC, C moves (−0.625, −0.8333)
    // (perpendicular to BC, 1/cos of the angle between AC and that motion), so P does
    // 1000·0.8333 of work and AC = −833.33; release A's y: the triangle turns about B, the apex
    // rises half as much as A, and A.y = P/2
    let s = roof_with_unknowns(r#"["AC", "support_A.y", "roller_B.normal"]"#).unwrap();
    common::close("AC", s.unknowns["AC"], -1000.0 / 1.2, 1e-12);
    common::close("A.y", s.unknowns["support_A.y"], 500.0, 1e-12);
    common::close("B.normal", s.unknowns["roller_B.normal"], 500.0, 1e-12);
    let ac = &s.released["AC"];
    assert_eq!(ac.component, "axial");
    common::close("δx_C", ac.virtual_displacements[0].dx["AC"], -0.625, 1e-12);
    common::close(
        "δy_C",
        ac.virtual_displacements[0].dy["AC"],
        -1.0 / 1.2,
        1e-12,
    );
    common::close("work of P", ac.terms["P"], 1000.0 / 1.2, 1e-12);
    // checked against the free-body value like every other unknown
    let check = &s.cross_check.unknowns["AC"];
    common::close(
        "Newton–Euler",
        check.newton_euler.unwrap(),
        -1000.0 / 1.2,
        1e-12,
    );
    assert!(s.cross_check.agrees);
    common::close(
        "δy_C for A.y",
        s.released["support_A.y"].virtual_displacements[0].dy["support_A.y"],
        0.5,
        1e-12,
    );
}

#[test]
fn released_unknowns_that_cannot_be_found_say_why() {
    for (unknowns, kind, fragment) in [
        (
            r#"["support_A"]"#,
            virtwork::ErrorKind::Invalid,
            "carries several components: name one",
        ),
        (
            r#"["support_A.z"]"#,
            virtwork::ErrorKind::Invalid,
            "has no component \"z\"",
        ),
        (
            r#"["nothing"]"#,
            virtwork::ErrorKind::Invalid,
            "neither a coordinate, a load nor a joint",
        ),
    ] {
        let e = roof_with_unknowns(unknowns).unwrap_err();
        assert_eq!(e.kind, kind, "{unknowns}: {e}");
        assert!(e.to_string().contains(fragment), "{unknowns}: {e}");
        assert!(e.to_string().contains("unknowns[0]"), "{unknowns}: {e}");
    }
    // a redundant member of an indeterminate truss cannot be released alone
    let text = std::fs::read_to_string(format!("{}/problems/roof_truss.json", env!("CARGO_MANIFEST_DIR")))
        .unwrap()
        .replace(
            r#"{ "name": "roller_B", "type": "slider", "point": "B", "through": ["L", 0], "direction": [1, 0] }"#,
            r#"{ "name": "support_B", "type": "pivot", "point": "B", "at": ["L", 0] }"#,
        )
        .replace(r#""unknowns": []"#, r#""unknowns": ["AB"]"#);
    let e = Problem::from_json(&text).unwrap().solve().unwrap_err();
    assert_eq!(e.kind, virtwork::ErrorKind::IllPosed, "{e}");
    assert!(e.to_string().contains("statically indeterminate"), "{e}");
}

#[allow(dead_code)]
#[path = "../examples/truss.rs"]
mod truss;

/// The method of joints on its own: at every node Σ T·e + loads + reactions = 0 (e the unit
/// vector toward the member's other node), solved as one linear system for the member forces
/// and the three support components.
fn method_of_joints(n: usize, a: f64, h: f64, p: f64) -> std::collections::HashMap<String, f64> {
    let members = truss::members(n);
    let mut nodes: Vec<String> = (0..=n).map(|i| format!("B{i}")).collect();
    nodes.extend((1..n).map(|i| format!("T{i}")));
    let at = |name: &str| {
        let (x, y) = truss::node_at(name);
        (x * a, y * h)
    };
    let idx = |name: &str| nodes.iter().position(|m| m == name).unwrap();
    let unknowns = members.len() + 3;
    let mut m = nalgebra::DMatrix::<f64>::zeros(2 * nodes.len(), unknowns);
    let mut rhs = nalgebra::DVector::<f64>::zeros(2 * nodes.len());
    for (k, (_, na, nb)) in members.iter().enumerate() {
        let (pa, pb) = (at(na), at(nb));
        let len = (pb.0 - pa.0).hypot(pb.1 - pa.1);
        let e = ((pb.0 - pa.0) / len, (pb.1 - pa.1) / len);
        // tension pulls node a toward b, node b toward a
        m[(2 * idx(na), k)] += e.0;
        m[(2 * idx(na) + 1, k)] += e.1;
        m[(2 * idx(nb), k)] -= e.0;
        m[(2 * idx(nb) + 1, k)] -= e.1;
    }
    let r = members.len();
    m[(2 * idx("B0"), r)] = 1.0;
    m[(2 * idx("B0") + 1, r + 1)] = 1.0;
    m[(2 * idx(&format!("B{n}")) + 1, r + 2)] = 1.0;
    for i in 1..n {
        rhs[2 * idx(&format!("B{i}")) + 1] = p; // Σ = 0 with the load −P moved across
    }
    let x = m.lu().solve(&rhs).expect("determinate");
    members
        .iter()
        .enumerate()
        .map(|(k, (name, ..))| (name.clone(), x[k]))
        .collect()
}

#[test]
fn a_pratt_truss_against_an_independent_method_of_joints() {
    let mut p = common::problem("pratt_truss.json");
    for (a, h, load) in [(2.0, 2.0, 1e4), (1.3, 3.1, 250.0), (4.0, 0.7, 7.5e4)] {
        p.set_parameter("a", a).unwrap();
        p.set_parameter("h", h).unwrap();
        p.set_parameter("P", load).unwrap();
        let s = p.solve().unwrap();
        assert!(s.cross_check.agrees);
        let joints = method_of_joints(6, a, h, load);
        assert_eq!(s.members.len(), joints.len());
        for (name, want) in &joints {
            let got = s.members[name].force.unwrap();
            assert!(
                (got - want).abs() <= 1e-10 * load,
                "{name}: {got} vs {want}"
            );
        }
        // sections: the top chord at the middle carries 4.5 P a / h, the bottom chord next to
        // it 4 P a / h; the middle vertical carries nothing
        common::close(
            "T2T3",
            s.members["T2T3"].force.unwrap(),
            -4.5 * load * a / h,
            1e-11,
        );
        common::close(
            "B2B3",
            s.members["B2B3"].force.unwrap(),
            4.0 * load * a / h,
            1e-11,
        );
        assert_eq!(s.members["B3T3"].state, MemberState::Zero);
    }
}

#[test]
fn a_pratt_member_by_virtual_work() {
    // the textbook's own use of the method: release the diagonal T1B2 alone
    let text = std::fs::read_to_string(format!(
        "{}/problems/pratt_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#""unknowns": []"#, r#""unknowns": ["T1B2", "B2B3"]"#);
    let s = Problem::from_json(&text).unwrap().solve().unwrap();
    let joints = method_of_joints(6, 2.0, 2.0, 1e4);
    for m in ["T1B2", "B2B3"] {
        assert!(
            (s.unknowns[m] - joints[m]).abs() <= 1e-9 * 1e4,
            "{m}: {} vs {}",
            s.unknowns[m],
            joints[m]
        );
        assert!(s.cross_check.unknowns[m].relative_discrepancy < 1e-12);
    }
    // the diagonal of panel 2 carries the shear there, (5/2 − 1) P, as T = shear / sin 45°
    common::close("T1B2", s.unknowns["T1B2"], 1.5e4 * 2f64.sqrt(), 1e-12);
}

#[test]
fn a_structure_that_is_really_a_mechanism_names_its_collapse() {
    // the roof truss without its tie AB: B rolls away and the apex falls
    let text = std::fs::read_to_string(format!(
        "{}/problems/roof_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        r#"{ "name": "AB", "type": "link", "points": ["A", "B"], "length": "L" },"#,
        "",
    );
    let e = Problem::from_json(&text).unwrap().solve().unwrap_err();
    assert_eq!(e.kind, virtwork::ErrorKind::IllPosed);
    let msg = e.to_string();
    assert!(
        msg.contains("this structure is a mechanism (1 degree of freedom): it collapses"),
        "{msg}"
    );
    assert!(msg.contains("\"B\" can still translate"), "{msg}");
    assert!(
        msg.contains("add a member or a support where it moves"),
        "{msg}"
    );
}

#[test]
fn a_beam_with_a_uniform_and_a_point_load() {
    let mut p = common::problem("beam.json");
    for (l, w, load, a) in [
        (6.0, 2000.0, 5000.0, 2.0),
        (10.0, 35.0, 12.0, 9.5),
        (1.5, 8000.0, 1.0, 0.0),
    ] {
        for (n, v) in [("L", l), ("w", w), ("P", load), ("a", a)] {
            p.set_parameter(n, v).unwrap();
        }
        let s = p.solve().unwrap();
        let rb = (w * l * l / 2.0 + load * a) / l;
        common::close("B.normal", s.unknowns["B.normal"], rb, 1e-12);
        common::close("A.y", s.unknowns["A.y"], w * l + load - rb, 1e-12);
        assert!(s.cross_check.agrees);
        let r = &s.distributed_loads["w"];
        common::close("resultant", r.force[1], -w * l, 1e-12);
        common::close("where", r.at[0], l / 2.0, 1e-12);
    }
}

fn bar_with(load: &str, extra: &str) -> Result<virtwork::Solution, virtwork::Error> {
    Problem::from_json(&format!(
        r#"{{ "bodies": [ {{ "name": "bar", "type": "bar", "length": 3 }} ],
             "joints": [ {{ "name": "A", "type": "pivot", "point": "bar.start", "at": [0, 0] }},
                         {{ "name": "B", "type": "slider", "point": "bar.end", "through": [3, 0], "direction": [1, 0] }} ],
             "loads": [ {load} ], "coordinates": [], "unknowns": ["A.y", "B.normal"] {extra} }}"#
    ))?
    .solve()
}

#[test]
fn a_trapezoidal_load_on_part_of_the_bar() {
    // w from 100 at s = 1 to 400 at s = 2.5: R = 1.5·250 = 375 at 1 + 1.5·(100 + 800)/(3·500)
    // = 1.9 from A, so R_B = 375·1.9/3 = 237.5 and R_A = 137.5
    let s = bar_with(
        r#"{ "name": "q", "type": "distributed", "body": "bar", "from": 1, "to": 2.5, "intensity": [100, 400], "direction": [0, -1] }"#,
        "",
    )
    .unwrap();
    common::close("B", s.unknowns["B.normal"], 237.5, 1e-12);
    common::close("A", s.unknowns["A.y"], 137.5, 1e-12);
    common::close("at", s.distributed_loads["q"].at[0], 1.9, 1e-12);
}

#[test]
fn a_pressure_turns_with_its_bar() {
    // a bar on a pivot with a torsion spring k, a uniform pressure w normal to it: the moment
    // about the pivot is w L²/2 whatever the angle, so θ = w L²/(2k) (Newton with the
    // follower's exact stiffness)
    let text = r#"{
      "bodies": [ { "name": "bar", "type": "bar", "length": 2 } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "bar.start", "at": [0, 0] } ],
      "loads": [
        { "name": "p", "type": "distributed", "body": "bar", "intensity": [0.3, 0.3], "direction": "normal" },
        { "name": "k", "type": "torsion_spring", "joint": "O", "stiffness": 1 }
      ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "bar", "guess": 0 } ],
      "unknowns": ["theta"]
    }"#;
    let s = Problem::from_json(text).unwrap().solve().unwrap();
    common::close("theta", s.unknowns["theta"], 0.3 * 4.0 / 2.0, 1e-12);
    assert!(
        s.solver.iterations <= 6,
        "{} iterations",
        s.solver.iterations
    );
    assert!(s.cross_check.agrees);
}

#[test]
fn a_distributed_load_that_does_not_fit_says_where() {
    for (load, fragment) in [
        (
            r#"{ "type": "distributed", "body": "bar", "from": 1, "to": 4, "intensity": [1, 1], "direction": [0, -1] }"#,
            "must lie on the bar",
        ),
        (
            r#"{ "type": "distributed", "body": "bar", "from": 2, "to": 1, "intensity": [1, 1], "direction": [0, -1] }"#,
            "from < to",
        ),
        (
            r#"{ "type": "distributed", "body": "bar", "intensity": [1, 1], "direction": "sideways" }"#,
            "write [dx, dy] or \"normal\"",
        ),
        (
            r#"{ "type": "distributed", "body": "nobody", "intensity": [1, 1], "direction": [0, -1] }"#,
            "unknown body",
        ),
    ] {
        let e = bar_with(load, "").unwrap_err();
        assert!(matches!(e.kind, virtwork::ErrorKind::Invalid), "{e}");
        let msg = e.to_string();
        assert!(msg.contains("loads[0]") && msg.contains(fragment), "{msg}");
    }
}

#[test]
fn members_by_virtual_work_on_the_sparse_engine_too() {
    let text = std::fs::read_to_string(format!(
        "{}/problems/pratt_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        r#""unknowns": []"#,
        r#""unknowns": ["T1B2", "B2B3", "support.y"], "settings": {"engine": "maximal"}"#,
    );
    let s = Problem::from_json(&text).unwrap().solve().unwrap();
    common::close("T1B2", s.unknowns["T1B2"], 1.5e4 * 2f64.sqrt(), 1e-12);
    common::close("B2B3", s.unknowns["B2B3"], 4e4, 1e-12);
    common::close("support.y", s.unknowns["support.y"], 2.5e4, 1e-12);
    assert_eq!(s.stability.kind, StabilityKind::Rigid);
    assert!(s.cross_check.agrees);
    assert_eq!(s.released["T1B2"].virtual_displacements.len(), 5);
}

#[test]
fn bad_structures_get_exit_2_with_the_place() {
    let roof = std::fs::read_to_string(format!(
        "{}/problems/roof_truss.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let same = roof.replace(
        r#"{ "name": "AB", "type": "link", "points": ["A", "B"], "length": "L" },"#,
        r#"{ "name": "AB", "type": "link", "points": ["A", "B"], "length": "L" },
    { "name": "AA", "type": "link", "points": ["A", "A"], "length": 1 },"#,
    );
    let e = Problem::from_json(&same).unwrap_err();
    assert_eq!(e.kind, virtwork::ErrorKind::Invalid);
    assert!(
        e.to_string()
            .contains("joints[3].points: a link joins a point to itself"),
        "{e}"
    );
    let loose = roof.replace(
        r#"{ "name": "C", "type": "particle", "guess": { "x": "L/2", "y": "h" } }"#,
        r#"{ "name": "C", "type": "particle", "guess": { "x": "L/2", "y": "h" } },
    { "name": "E", "type": "particle", "guess": { "x": 9, "y": 9 } }"#,
    );
    let e = Problem::from_json(&loose).unwrap().solve().unwrap_err();
    assert_eq!(e.kind, virtwork::ErrorKind::IllPosed);
    assert!(e.to_string().contains("\"E\" is joined to nothing"), "{e}");
}

#[test]
fn the_checker_grades_member_forces() {
    use virtwork::check::{Checker, Verdict};
    let p = common::problem("roof_truss.json");
    let c = Checker::new(&p, None).unwrap();
    // a structure without unknowns asks for every member
    let asked: Vec<&str> = c.quantities().map(|q| q.0).collect();
    assert_eq!(asked, ["AB", "AC", "BC"]);
    let grade = |n: &str, a: &str| c.check_one(n, a, 1.0, virtwork::check::NUMBER_TOL);
    assert_eq!(grade("AB", "P*L/(4*h)").verdict, Verdict::Correct);
    assert_eq!(
        grade("F_AC", "-P*sqrt(L^2/4 + h^2)/(2*h)").verdict,
        Verdict::Correct
    );
    assert_eq!(grade("AB", "666.667").verdict, Verdict::Correct);
    let slip = grade("AC", "P*sqrt(L^2/4 + h^2)/(2*h)");
    assert_eq!(slip.verdict, Verdict::Incorrect);
    assert!(
        slip.feedback
            .contains("Right magnitude, but AC is in compression"),
        "{}",
        slip.feedback
    );
    // a zero-force member accepts "zero"; F_ and the name both answer it
    let p = common::problem("pratt_truss.json");
    let c = Checker::new(&p, None).unwrap();
    let r = c.check_submission(&virtwork::check::Submission::from_pairs([
        ("B3T3".to_string(), "zero".to_string()),
        ("F_T2T3".to_string(), "-4.5*P*a/h".to_string()),
    ]));
    let by = |n: &str| r.answers.iter().find(|a| a.name == n).unwrap();
    assert_eq!(
        by("B3T3").verdict,
        Verdict::Correct,
        "{}",
        by("B3T3").feedback
    );
    assert_eq!(
        by("T2T3").verdict,
        Verdict::Correct,
        "{}",
        by("T2T3").feedback
    );
    assert!(r.extra.is_empty());
    // released unknowns are the quantities of a structure that lists them
    let p = common::problem("beam.json");
    let c = Checker::new(&p, None).unwrap();
    assert_eq!(
        c.quantities().map(|q| q.0).collect::<Vec<_>>(),
        ["A.y", "B.normal"]
    );
    assert_eq!(
        c.check_one(
            "B.normal",
            "(w*L^2/2 + P*a)/L",
            1.0,
            virtwork::check::NUMBER_TOL
        )
        .verdict,
        Verdict::Correct
    );
}

/// The A-frame with a load P at the middle of AC and Q at the apex on BC's end: BC is a
/// two-force member (loads only at its ends). Moments about A on AC with the node C:
/// (r_mid − A) × P + (C − A) × (Q + N u_CB) = 0.
fn a_frame_bc(b: f64, h: f64, p: f64, q: [f64; 2]) -> f64 {
    let cross = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
    let (a, c, bb) = ([-b, 0.0], [0.0, h], [b, 0.0]);
    let mid = [(a[0] + c[0]) / 2.0, (a[1] + c[1]) / 2.0];
    let l = b.hypot(h);
    let u_cb = [(bb[0] - c[0]) / l, (bb[1] - c[1]) / l];
    let ac = [c[0] - a[0], c[1] - a[1]];
    let m = cross([mid[0] - a[0], mid[1] - a[1]], [0.0, -p]) + cross(ac, q);
    -m / cross(ac, u_cb)
}

#[test]
fn a_bar_member_by_virtual_work_on_both_engines() {
    let text = std::fs::read_to_string(format!(
        "{}/problems/a_frame.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let asked = text.replace(
        r#""unknowns": ["A.x", "A.y", "B.x", "B.y"]"#,
        r#""unknowns": ["BC"]"#,
    );
    assert_ne!(asked, text);
    let with_q = asked.replace(
        r#""vector": [0, "-P"] } ]"#,
        r#""vector": [0, "-P"] }, { "name": "Q", "type": "force", "point": "BC.end", "vector": [300, -500] } ]"#,
    );
    assert_ne!(with_q, asked);
    for (file, q) in [(&asked, [0.0, 0.0]), (&with_q, [300.0, -500.0])] {
        for engine in ["reduced", "maximal"] {
            let f = file.replacen(
                '{',
                &format!(r#"{{ "settings": {{ "engine": "{engine}" }},"#),
                1,
            );
            let s = Problem::from_json(&f).unwrap().solve().unwrap();
            let want = a_frame_bc(1.5, 2.0, 800.0, q);
            let r = &s.released["BC"];
            assert!(
                (r.value - want).abs() <= 1e-9 * want.abs(),
                "{engine}: BC = {}, want {want}",
                r.value
            );
            assert!((s.unknowns["BC"] - want).abs() <= 1e-9 * want.abs());
            assert!(s.cross_check.agrees);
            assert!((r.newton_euler.unwrap() - want).abs() <= 1e-9 * want.abs());
            // δW = BC · 1 + Σ work = 0
            let sum: f64 = r.terms.values().sum();
            assert!((r.value + sum).abs() <= 1e-9 * want.abs());
        }
    }
    // no loads at its apex end: the work of P alone, 250 per unit shortening (BC = −P√(b²+H²)/(4H))
    let s = Problem::from_json(&asked).unwrap().solve().unwrap();
    assert!((s.released["BC"].terms["P"] - 250.0).abs() < 1e-9);
    // AC carries P between its ends: not a member
    let e = Problem::from_json(&asked.replace(r#"["BC"]"#, r#"["AC"]"#))
        .unwrap()
        .solve()
        .unwrap_err();
    assert_eq!(e.kind, virtwork::ErrorKind::Invalid);
    assert!(
        e.to_string()
            .contains("unknowns[0]: bar \"AC\" is not a two-force member here"),
        "{e}"
    );
}
