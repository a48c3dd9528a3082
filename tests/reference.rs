//! The reference problems (../shared/REFERENCE-PROBLEMS.md) at the given values and at 25
//! seeded random draws inside their ranges: the solver against the exact formulas, and the
//! Newton–Euler reactions against the free-body values worked by hand.

mod common;
use common::{close, for_each_draw, problem};

/// Linear unknowns: relative 1e-9; iterated ones: 1e-8 (REFERENCE-PROBLEMS.md).
const LINEAR: f64 = 1e-9;
const ITERATED: f64 = 1e-8;
const DRAWS: usize = 25;

#[test]
fn hanging_bar_reaction_is_f_l_over_a() {
    let s = problem("hanging_bar.json").solve().unwrap();
    // R = F·l/a = 100·2/0.5 (REFERENCE-PROBLEMS.md §1)
    close("R", s.unknowns["R"], 400.0, LINEAR);
    // pivot O: (0, F − R) = (0, −300)
    close("O.fy", s.cross_check.reactions["O"].fy, -300.0, LINEAR);
    assert!(s.cross_check.reactions["O"].fx.abs() < 1e-12);
    for_each_draw("hanging_bar.json", DRAWS, |p, s| {
        let r = p("F") * p("l") / p("a");
        close("R", s.unknowns["R"], r, LINEAR);
        close("O.fy", s.cross_check.reactions["O"].fy, p("F") - r, LINEAR);
        close(
            "R (Newton–Euler)",
            s.cross_check.unknowns["R"].newton_euler.unwrap(),
            r,
            LINEAR,
        );
    });
}

#[test]
fn tethered_cart_tension_is_f_over_2_tan_theta() {
    let s = problem("tethered_cart.json").solve().unwrap();
    close("R", s.unknowns["R"], 86.60254037844388, LINEAR);
    for_each_draw("tethered_cart.json", DRAWS, |p, s| {
        let (f, th) = (p("F"), p("theta"));
        let r = f / (2.0 * th.tan());
        close("R", s.unknowns["R"], r, LINEAR);
        let cc = &s.cross_check;
        // whole linkage: O carries (R, F/2); the track's normal force is F/2
        close("O.fx", cc.reactions["O"].fx, r, LINEAR);
        close("O.fy", cc.reactions["O"].fy, f / 2.0, LINEAR);
        close(
            "track.normal",
            cc.reactions["track"].normal.unwrap(),
            f / 2.0,
            LINEAR,
        );
        // BC is a two-force member in compression F/(2 sin θ), along BC (angle −θ)
        let c = f / (2.0 * th.sin());
        close("BC axial", cc.two_force_members["BC"], -c, LINEAR);
        // pin C acts on BC (its first body) along BC, toward B
        close("C.fx", cc.reactions["C"].fx, -c * th.cos(), LINEAR);
        close("C.fy", cc.reactions["C"].fy, c * th.sin(), LINEAR);
        close("|C|", cc.reactions["C"].magnitude, c, LINEAR);
        // and pin B on OB: the opposite of BC's push at B
        close("B.fx", cc.reactions["B"].fx, -c * th.cos(), LINEAR);
        close("B.fy", cc.reactions["B"].fy, c * th.sin(), LINEAR);
    });
}

#[test]
fn welded_bracket_holding_force_is_f_a_over_b() {
    // an L: bar A pivoted at O along +x, bar B welded to A's end pointing down (−90°); F down at
    // A's end, R horizontal at B's end. δW = −F a cos θ δθ + R (b cos θ − a sin θ) δθ.
    let s = problem("welded_bracket.json").solve().unwrap();
    close("R", s.unknowns["R"], 100.0 * 0.8 / 0.5, LINEAR);
    assert_eq!(s.degrees_of_freedom.count, 1);
    assert_eq!(s.degrees_of_freedom.grubler, 1);
    for_each_draw("welded_bracket.json", DRAWS, |p, s| {
        let (f, a, b, th) = (p("F"), p("a"), p("b"), p("theta"));
        let r = f * a * th.cos() / (b * th.cos() - a * th.sin());
        close("R", s.unknowns["R"], r, LINEAR);
        let cc = &s.cross_check;
        // the weld on A: B's free body gives the force (R, 0) and the moment b R cos θ
        let w = &cc.reactions["W"];
        assert_eq!(w.kind, "weld");
        assert_eq!((w.on.as_str(), w.second.as_deref()), ("A", Some("B")));
        close("W.fx", w.fx, r, LINEAR);
        assert!(w.fy.abs() <= 1e-9 * f, "W.fy = {}", w.fy);
        close("W.moment", w.moment.unwrap(), b * r * th.cos(), LINEAR);
        // the pivot: (−R, F)
        close("O.fx", cc.reactions["O"].fx, -r, LINEAR);
        close("O.fy", cc.reactions["O"].fy, f, LINEAR);
        // the weld's reaction by virtual work (each component released in turn) is the same
        close("W.x by virtual work", w.by_virtual_work["x"], r, LINEAR);
        close(
            "W.moment by virtual work",
            w.by_virtual_work["moment"],
            b * r * th.cos(),
            LINEAR,
        );
        assert!(w.by_virtual_work["y"].abs() <= 1e-9 * f);
        // a welded bar is not a two-force member
        assert!(cc.two_force_members.is_empty());
    });
}

#[test]
fn a_straight_weld_makes_two_bars_one() {
    // bars of 1.2 and 0.8 welded end to end at 0°: the hanging bar of length 2, R = F·2/a
    let json = r#"{
      "parameters": { "F": 100, "a": 0.5, "theta": "20 deg" },
      "bodies": [ { "name": "inner", "type": "bar", "length": 1.2, "points": { "A": ["a", 0] } },
                  { "name": "outer", "type": "bar", "length": 0.8 } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "inner.start", "at": [0, 0] },
                  { "name": "W", "type": "weld", "points": ["inner.end", "outer.start"] } ],
      "loads": [ { "name": "F", "type": "force", "point": "outer.end", "vector": [0, "-F"] },
                 { "name": "R", "type": "force", "point": "inner.A", "direction": [0, 1] } ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "inner", "value": "theta" } ],
      "unknowns": ["R"]
    }"#;
    let s = virtwork::Problem::from_json(json).unwrap().solve().unwrap();
    close("R", s.unknowns["R"], 100.0 * 2.0 / 0.5, LINEAR);
    // the outer bar sits on the inner one's line
    close(
        "outer angle",
        s.poses["outer"].angle,
        20f64.to_radians(),
        LINEAR,
    );
    // the weld carries the outer bar's load: F down and its moment F·0.8·cos θ
    let w = &s.cross_check.reactions["W"];
    assert!(w.fx.abs() < 1e-9);
    close("W.fy", w.fy, -100.0, LINEAR);
    close(
        "W.moment",
        w.moment.unwrap(),
        -100.0 * 0.8 * 20f64.to_radians().cos(),
        LINEAR,
    );
    assert!(s.cross_check.agrees);
}

#[test]
fn a_welded_l_hangs_with_its_mass_centre_below_the_pivot() {
    // bars A (length a, mass ma) and B (length b, mass mb) welded at −90°, pivoted at A's start:
    // x of the mass centre vanishes, ma (a/2) cos θ + mb (a cos θ + (b/2) sin θ) = 0, so
    // tan θ = −(ma a + 2 mb a)/(mb b). Newton through the weld's rows, from a guess of −45°.
    for (a, b, ma, mb) in [
        (1.0f64, 1.0f64, 1.0f64, 1.0f64),
        (0.6, 1.4, 2.0, 0.5),
        (2.0, 0.3, 0.2, 3.0),
    ] {
        let json = format!(
            r#"{{
          "bodies": [ {{ "name": "A", "type": "bar", "length": {a}, "mass": {ma} }},
                      {{ "name": "B", "type": "bar", "length": {b}, "mass": {mb} }} ],
          "joints": [ {{ "name": "O", "type": "pivot", "point": "A.start", "at": [0, 0] }},
                      {{ "name": "W", "type": "weld", "points": ["A.end", "B.start"], "angle": "-90 deg" }} ],
          "loads": [ {{ "type": "gravity", "g": 9.81 }} ],
          "coordinates": [ {{ "name": "theta", "type": "angle", "body": "A", "guess": "-45 deg" }} ],
          "unknowns": ["theta"]
        }}"#
        );
        let s = virtwork::Problem::from_json(&json)
            .unwrap()
            .solve()
            .unwrap();
        let want = (-(ma * a + 2.0 * mb * a) / (mb * b)).atan();
        close("theta", s.unknowns["theta"], want, ITERATED);
        assert_eq!(s.stability.kind, "stable");
        assert!(s.cross_check.agrees);
        // the pivot carries the whole weight
        close(
            "O.fy",
            s.cross_check.reactions["O"].fy,
            (ma + mb) * 9.81,
            ITERATED,
        );
    }
}

/// m g l sin θ + k_t θ − F0 l cos θ, solved by bisection: an independent reference.
fn pendulum_theta(m: f64, g: f64, l: f64, kt: f64, f0: f64) -> f64 {
    let f = |t: f64| m * g * l * t.sin() + kt * t - f0 * l * t.cos();
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn cart_pendulum_equilibrium() {
    let s = problem("cart_pendulum.json").solve().unwrap();
    close("x", s.unknowns["x"], 0.1, ITERATED);
    close("theta", s.unknowns["theta"], 0.5847350269319396, ITERATED);
    assert_eq!(s.stability.kind, "stable");
    for_each_draw("cart_pendulum.json", DRAWS, |p, s| {
        let (m, g, l, kt, f0) = (p("m"), p("g"), p("l"), p("k_t"), p("F0"));
        close("x", s.unknowns["x"], f0 / p("k"), ITERATED);
        close(
            "theta",
            s.unknowns["theta"],
            pendulum_theta(m, g, l, kt, f0),
            ITERATED,
        );
        // hinge: the pendulum pulls the cart with (F0, −m g)
        let h = &s.cross_check.reactions["hinge"];
        close("hinge.fx", h.fx, f0, ITERATED);
        close("hinge.fy", h.fy, -m * g, ITERATED);
        // rail: carries the weight of both, and the torsion spring's moment
        close(
            "rail.normal",
            s.cross_check.reactions["rail"].normal.unwrap(),
            (m + p("M")) * g,
            ITERATED,
        );
    });
}

#[test]
fn bead_on_wire_position() {
    let s = problem("bead_on_wire.json").solve().unwrap();
    close("x", s.unknowns["x"], 0.20387359836901123, ITERATED);
    for_each_draw("bead_on_wire.json", DRAWS, |p, s| {
        let (m, c, g, pp) = (p("m"), p("c"), p("g"), p("P"));
        close("x", s.unknowns["x"], pp / (2.0 * c * m * g), ITERATED);
        close(
            "wire.normal",
            s.cross_check.reactions["wire"].normal.unwrap(),
            pp.hypot(m * g),
            ITERATED,
        );
    });
}

#[test]
fn rod_on_pivot_angle() {
    let s = problem("rod_pivot.json").solve().unwrap();
    close(
        "theta",
        s.unknowns["theta"],
        std::f64::consts::FRAC_PI_4,
        ITERATED,
    );
    for_each_draw("rod_pivot.json", DRAWS, |p, s| {
        close(
            "theta",
            s.unknowns["theta"],
            (2.0 * p("P") / p("W")).atan(),
            ITERATED,
        );
        let o = &s.cross_check.reactions["O"];
        close("O.fx", o.fx, -p("P"), ITERATED);
        close("O.fy", o.fy, p("W"), ITERATED);
    });
}

#[test]
fn two_bar_pendulum_angles() {
    let s = problem("two_bar_pendulum.json").solve().unwrap();
    close(
        "theta1",
        s.unknowns["theta1"].to_degrees(),
        18.434948822922,
        1e-11,
    );
    close("theta2", s.unknowns["theta2"].to_degrees(), 45.0, ITERATED);
    for_each_draw("two_bar_pendulum.json", DRAWS, |p, s| {
        let (w, pp) = (p("W"), p("P"));
        close(
            "theta1",
            s.unknowns["theta1"],
            (2.0 * pp / (3.0 * w)).atan(),
            ITERATED,
        );
        close(
            "theta2",
            s.unknowns["theta2"],
            (2.0 * pp / w).atan(),
            ITERATED,
        );
        // pin A acts on bar1 with the pull of bar2: (P, −W)
        let a = &s.cross_check.reactions["A"];
        close("A.fx", a.fx, pp, ITERATED);
        close("A.fy", a.fy, -w, ITERATED);
    });
}

#[test]
fn hanging_bar_holds_at_any_angle() {
    // REFERENCE-PROBLEMS.md §1: the same R with the bar rotated by any θ (forces stay vertical)
    let mut p = problem("hanging_bar.json");
    for deg in [-60.0f64, -25.0, 10.0, 45.0, 80.0] {
        p.set_parameter("theta", deg.to_radians()).unwrap();
        close("R", p.solve().unwrap().unknowns["R"], 400.0, LINEAR);
    }
}

#[test]
fn roof_truss_members_by_the_method_of_joints() {
    // L = 4, h = 1.5, P = 1000: tan α = 2h/L = 3/4, sin α = 3/5; at the apex C the two rafters
    // carry P/(2 sin α) each in compression, at A the tie carries (P/2)/tan α in tension
    let s = problem("roof_truss.json").solve().unwrap();
    close(
        "AB",
        s.members["AB"].force.unwrap(),
        1000.0 * 4.0 / (4.0 * 1.5),
        LINEAR,
    );
    close(
        "AC",
        s.members["AC"].force.unwrap(),
        -1000.0 / (2.0 * 0.6),
        LINEAR,
    );
    close(
        "BC",
        s.members["BC"].force.unwrap(),
        -1000.0 / (2.0 * 0.6),
        LINEAR,
    );
    close(
        "A.y",
        s.cross_check.reactions["support_A"].fy,
        500.0,
        LINEAR,
    );
    close("B.N", s.cross_check.reactions["roller_B"].fy, 500.0, LINEAR);
}

#[test]
fn a_frame_reactions_and_its_two_force_leg() {
    // moments about A with the reaction at B along BC (a two-force member)
    let mut p = problem("a_frame.json");
    for (b, h, load) in [(1.5, 2.0, 800.0), (0.4, 5.0, 13.0), (4.0, 0.7, 9000.0)] {
        p.set_parameter("b", b).unwrap();
        p.set_parameter("H", h).unwrap();
        p.set_parameter("P", load).unwrap();
        let s = p.solve().unwrap();
        close("A.x", s.unknowns["A.x"], load * b / (4.0 * h), LINEAR);
        close("A.y", s.unknowns["A.y"], 0.75 * load, LINEAR);
        close("B.x", s.unknowns["B.x"], -load * b / (4.0 * h), LINEAR);
        close("B.y", s.unknowns["B.y"], 0.25 * load, LINEAR);
        close(
            "BC",
            s.members["BC"].force.unwrap(),
            -load * b.hypot(h) / (4.0 * h),
            LINEAR,
        );
        assert!(
            !s.members.contains_key("AC"),
            "AC is loaded mid-span: not a member"
        );
    }
}

#[test]
fn beam_reactions_by_moments() {
    let s = problem("beam.json").solve().unwrap();
    close(
        "B",
        s.unknowns["B.normal"],
        (2000.0 * 18.0 + 5000.0 * 2.0) / 6.0,
        LINEAR,
    );
    close(
        "A",
        s.unknowns["A.y"],
        12000.0 + 5000.0 - (36000.0 + 10000.0) / 6.0,
        LINEAR,
    );
}

#[test]
fn every_bundled_problem_solves_and_cross_checks() {
    let dir = format!("{}/problems", env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        assert!(
            common::BUNDLED.contains(&name.as_str()),
            "{name} is missing from tests/common BUNDLED"
        );
        let s = problem(&name)
            .solve()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(s.cross_check.agrees, "{name}: cross-check failed");
        assert!(
            s.solver.relative_residual <= 1e-10,
            "{name}: residual {}",
            s.solver.relative_residual
        );
        n += 1;
    }
    assert!(n >= 7, "only {n} problem files found");
}

#[test]
fn slider_crank_piston_force() {
    let s = problem("slider_crank.json").solve().unwrap();
    close("P", s.unknowns["P"], 503.16294091627867, LINEAR);
    for_each_draw("slider_crank.json", DRAWS, |p, s| {
        let (m, r, l, th) = (p("M"), p("r"), p("L"), p("theta"));
        let root = (l * l - r * r * th.sin().powi(2)).sqrt();
        let want = m / (r * th.sin() * (1.0 + r * th.cos() / root));
        close("P", s.unknowns["P"], want, LINEAR);
        // the piston's cylinder carries the rod's sideways push: the rod is a two-force member
        let rod_angle = -(r * th.sin() / l).asin();
        let axial = s.cross_check.two_force_members["rod"];
        close(
            "cylinder.normal",
            s.cross_check.reactions["cylinder"].normal.unwrap(),
            axial * rod_angle.sin(),
            1e-8,
        );
    });
}

/// The discrete catenary (REFERENCE-PROBLEMS.md §7): link k's angle from +x satisfies
/// tan φ_k = (k − (N+1)/2)·w/H, with H found from Σ s cos φ_k = D by bisection.
fn catenary_angles(n: usize, s: f64, w: f64, d: f64) -> Vec<f64> {
    let angles = |h: f64| -> Vec<f64> {
        (1..=n)
            .map(|k| ((k as f64 - (n as f64 + 1.0) / 2.0) * w / h).atan())
            .collect()
    };
    let span = |h: f64| angles(h).iter().map(|p| s * p.cos()).sum::<f64>();
    let (mut lo, mut hi) = (1e-9 * w, 1e9 * w); // span grows with H
    for _ in 0..400 {
        let mid = (lo * hi).sqrt();
        if span(mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    angles((lo * hi).sqrt())
}

fn chain_problem(n: usize, s: f64, w: f64, d: f64, guess: &[f64]) -> String {
    let bodies: Vec<String> = (0..n)
        .map(|k| {
            format!(
                r#"{{ "name": "L{k}", "type": "bar", "length": {s}, "guess": {{ "angle": {} }} }}"#,
                guess[k]
            )
        })
        .collect();
    let mut joints =
        vec![r#"{ "name": "A", "type": "pivot", "point": "L0.start", "at": [0, 0] }"#.to_string()];
    for k in 1..n {
        joints.push(format!(
            r#"{{ "name": "P{k}", "type": "pin", "points": ["L{}.end", "L{k}.start"] }}"#,
            k - 1
        ));
    }
    joints.push(format!(
        r#"{{ "name": "B", "type": "pivot", "point": "L{}.end", "at": [{d}, 0] }}"#,
        n - 1
    ));
    let loads: Vec<String> = (0..n)
        .map(|k| format!(r#"{{ "name": "w{k}", "type": "force", "point": "L{k}.center", "vector": [0, {}] }}"#, -w))
        .collect();
    let coords: Vec<String> = (0..n - 2)
        .map(|k| {
            format!(
                r#"{{ "name": "phi{k}", "type": "angle", "body": "L{k}", "guess": {} }}"#,
                guess[k]
            )
        })
        .collect();
    let unknowns: Vec<String> = (0..n - 2).map(|k| format!("\"phi{k}\"")).collect();
    format!(
        r#"{{ "bodies": [{}], "joints": [{}], "loads": [{}], "coordinates": [{}], "unknowns": [{}] }}"#,
        bodies.join(","),
        joints.join(","),
        loads.join(","),
        coords.join(","),
        unknowns.join(",")
    )
}

#[test]
fn hanging_chain_is_the_discrete_catenary() {
    for (n, total, w, d) in [
        (6usize, 6.0, 2.0, 4.0),
        (10, 5.0, 0.5, 3.5),
        (16, 8.0, 1.0, 2.0),
    ] {
        let s = total / n as f64;
        let exact = catenary_angles(n, s, w, d);
        // start 0.05 rad off the answer, alternating, so Newton has work to do
        let guess: Vec<f64> = exact
            .iter()
            .enumerate()
            .map(|(k, p)| p + if k % 2 == 0 { 0.05 } else { -0.05 })
            .collect();
        let sol = virtwork::Problem::from_json(&chain_problem(n, s, w, d, &guess))
            .unwrap()
            .solve()
            .unwrap();
        assert!(sol.cross_check.agrees);
        // joint positions against the cumulative sums of the exact angles, to 1e-9 of the length
        let (mut x, mut y) = (0.0, 0.0);
        for (k, phi) in exact.iter().enumerate() {
            let pose = &sol.poses[&format!("L{k}")];
            assert!(
                (pose.x - x).abs() <= 1e-9 * total && (pose.y - y).abs() <= 1e-9 * total,
                "N = {n}, joint {k}: ({}, {}) vs ({x}, {y})",
                pose.x,
                pose.y
            );
            x += s * phi.cos();
            y += s * phi.sin();
        }
        // the horizontal pin force is the same everywhere: H at both supports
        let h = w / ((exact[n - 1]).tan() / ((n as f64 - 1.0) / 2.0));
        close("A.fx", -sol.cross_check.reactions["A"].fx, h, 1e-8);
        close("B.fx", sol.cross_check.reactions["B"].fx, h, 1e-8);
        assert_eq!(sol.stability.kind, "stable");
    }
}

#[test]
fn hanging_chain_from_a_rough_guess() {
    // the shape of a chain with the wrong horizontal force (1.5 H): the guessed angles do not
    // even close the loop; the known coordinates close it, and Newton on Q(q) hands over to
    // Newton in maximal coordinates when it stalls
    let (n, total, w, d) = (16usize, 8.0, 1.0, 6.0);
    let s = total / n as f64;
    let exact = catenary_angles(n, s, w, d);
    let h = w * ((n as f64 - 1.0) / 2.0) / exact[n - 1].tan();
    let guess: Vec<f64> = (1..=n)
        .map(|k| ((k as f64 - (n as f64 + 1.0) / 2.0) * w / (1.5 * h)).atan())
        .collect();
    let sol = virtwork::Problem::from_json(&chain_problem(n, s, w, d, &guess))
        .unwrap()
        .solve()
        .unwrap();
    assert!(sol.cross_check.agrees);
    for (k, phi) in exact.iter().enumerate().take(n - 2) {
        close(
            &format!("phi{k}"),
            sol.unknowns[&format!("phi{k}")],
            *phi,
            1e-8,
        );
    }
}

#[test]
fn mixed_unknowns_a_coordinate_and_a_load_magnitude() {
    // the cart-pendulum with the cart held at x = F0/k and F0 unknown: Newton on (θ, F0) together
    let text = std::fs::read_to_string(format!(
        "{}/problems/cart_pendulum.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["loads"][3] = serde_json::json!({ "name": "F", "type": "force", "point": "pendulum.end", "direction": [1, 0] });
    v["coordinates"][0] =
        serde_json::json!({ "name": "x", "type": "x", "point": "cart", "value": "F0/k" });
    v["unknowns"] = serde_json::json!(["theta", "F"]);
    let p = virtwork::Problem::from_json(&v.to_string()).unwrap();
    for params in common::parameter_sets(&p, 25, 99) {
        let s = p.solve_at(&params).unwrap();
        let get = |n: &str| params[p.parameter_index(n).unwrap()];
        let (m, g, l, kt, f0) = (get("m"), get("g"), get("l"), get("k_t"), get("F0"));
        assert_eq!(s.solver.method, "newton");
        close("F", s.unknowns["F"], f0, ITERATED);
        close(
            "theta",
            s.unknowns["theta"],
            pendulum_theta(m, g, l, kt, f0),
            ITERATED,
        );
        assert!(s.cross_check.agrees);
    }
}
