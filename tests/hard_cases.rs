//! Hard cases: singular positions, ill-posed mechanisms, convergence, hostile input. Each has a
//! problem that triggers it and an assertion on the message and the exit code.

mod common;
use std::io::Write;
use std::process::{Command, Stdio};

fn problem_text(name: &str) -> String {
    std::fs::read_to_string(format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// Runs `virtwork solve - ARGS` on `text`: (exit code, stdout, stderr).
fn solve(text: &str, args: &[&str]) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_virtwork"))
        .arg("solve")
        .arg("-")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // a large input may be refused before it is all read: ignore a broken pipe
    let _ = child.stdin.take().unwrap().write_all(text.as_bytes());
    let out = child.wait_with_output().unwrap();
    let (o, e) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(!e.contains("panicked"), "{e}");
    (out.status.code().unwrap_or(-1), o, e)
}

#[track_caller]
fn expect(text: &str, args: &[&str], code: i32, fragments: &[&str]) -> String {
    let (c, o, e) = solve(text, args);
    assert_eq!(
        c, code,
        "expected exit {code}, got {c}\nstdout:\n{o}\nstderr:\n{e}"
    );
    for f in fragments {
        assert!(
            e.contains(f) || o.contains(f),
            "expected {f:?} in\n{e}\n{o}"
        );
    }
    o
}

// 1. singular positions

#[test]
fn toggle_of_the_tethered_cart() {
    let cart = problem_text("tethered_cart.json");
    expect(
        &cart,
        &["--set", "theta=0"],
        1,
        &[
            "toggle position: O, B and C are collinear",
            "no finite \"R\"",
        ],
    );
}

#[test]
fn dead_centres_of_the_slider_crank() {
    let sc = problem_text("slider_crank.json");
    for at in ["0", "180 deg"] {
        expect(
            &sc,
            &["--set", &format!("theta={at}")],
            1,
            &["O, A and B are collinear", "no finite \"P\""],
        );
    }
}

#[test]
fn near_a_singular_position_the_answer_comes_with_a_warning() {
    let sc = problem_text("slider_crank.json");
    let out = expect(&sc, &["--set", "theta=1e-7", "--json"], 0, &[]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let w = v["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("near a singular position") && w.contains("condition number"),
        "{w}"
    );
    assert!(v["solver"]["condition_number"].as_f64().unwrap() > 1e6);
    // the answer is the exact one for this geometry: P = M / (r sin θ (1 + r cos θ / √(L² − r² sin² θ)))
    let (m, r, l, t): (f64, f64, f64, f64) = (50.0, 0.1, 0.35, 1e-7);
    let want = m / (r * t.sin() * (1.0 + r * t.cos() / (l * l - r * r * t.sin().powi(2)).sqrt()));
    let got = v["unknowns"]["P"].as_f64().unwrap();
    assert!((got - want).abs() <= 1e-6 * want, "{got} vs {want}");
    assert_eq!(v["cross_check"]["agrees"], true);
}

#[test]
fn a_coordinate_that_stops_parametrizing_at_a_dead_centre() {
    // the piston's x as the coordinate: at its largest value (crank and rod in line) the crank
    // angle is not determined by it
    let sc = problem_text("slider_crank.json").replace(
        r#"{ "name": "theta", "type": "angle", "body": "crank", "value": "theta" }"#,
        r#"{ "name": "xB", "type": "x", "point": "piston", "value": "r + L" }"#,
    );
    expect(
        &sc,
        &["--set", "theta=0"],
        1,
        &[
            "do not parametrize the mechanism at this configuration",
            "can still rotate",
        ],
    );
}

// 2. ill-posed mechanisms

#[test]
fn a_structure_has_no_degree_of_freedom() {
    let json = r#"{
      "bodies": [ { "name": "beam", "type": "bar", "length": 2 } ],
      "joints": [
        { "name": "A", "type": "pivot", "point": "beam.start", "at": [0, 0] },
        { "name": "B", "type": "slider", "point": "beam.end", "through": [2, 0], "direction": [1, 0] },
        { "name": "C", "type": "slider", "point": "beam.end", "through": [2, 0], "direction": [0, 1] }
      ],
      "loads": [ { "name": "F", "type": "force", "point": "beam.center", "vector": [0, -10] } ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "beam", "value": 0 } ],
      "unknowns": []
    }"#;
    expect(
        json,
        &[],
        2,
        &[
            "0 degrees of freedom (it is a structure)",
            "a structure has no coordinates",
        ],
    );
}

#[test]
fn too_many_and_too_few_coordinates() {
    let two = problem_text("two_bar_pendulum.json");
    let one = two
        .replace(",\n    { \"name\": \"theta2\", \"type\": \"angle\", \"body\": \"bar2\", \"reference\": \"down\", \"guess\": 0 }", "")
        .replace("\"unknowns\": [\"theta1\", \"theta2\"]", "\"unknowns\": [\"theta1\"]");
    expect(
        &one,
        &[],
        2,
        &[
            "2 degrees of freedom but 1 coordinate",
            "\"bar2\" can still rotate about A",
            "e.g. the angle of bar2",
        ],
    );
    let rod = problem_text("rod_pivot.json").replace(
        r#"{ "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": 0 }"#,
        r#"{ "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": 0 },
    { "name": "xe", "type": "x", "point": "rod.end", "value": 0.5 }"#,
    );
    expect(
        &rod,
        &[],
        2,
        &["1 degree of freedom but 2 coordinates", "remove 1"],
    );
}

#[test]
fn dependent_coordinates() {
    let dep = problem_text("two_bar_pendulum.json").replace(
        r#""body": "bar2", "reference": "down", "guess": 0"#,
        r#""body": "bar1", "reference": "up", "guess": "-180 deg""#,
    );
    expect(
        &dep,
        &[],
        2,
        &["are not independent", "\"bar2\" can still rotate about A"],
    );
}

#[test]
fn more_or_fewer_unknowns_than_degrees_of_freedom() {
    let cart = problem_text("tethered_cart.json");
    let no_unknowns = cart
        .replace(r#""unknowns": ["R"]"#, r#""unknowns": []"#)
        .replace(
            r#""anchor": ["-l", 0] }"#,
            r#""anchor": ["-l", 0], "tension": 50 }"#,
        );
    expect(&no_unknowns, &[], 1, &["not in equilibrium", "Q_theta"]);
    expect(
        &cart.replace(r#""unknowns": ["R"]"#, r#""unknowns": ["R", "theta"]"#),
        &[],
        2,
        &["1 degree of freedom but 2 unknowns"],
    );
    let two = problem_text("two_bar_pendulum.json").replace(
        r#""unknowns": ["theta1", "theta2"]"#,
        r#""unknowns": ["theta1"]"#,
    );
    expect(
        &two,
        &[],
        2,
        &["coordinate \"theta2\" has no value and is not an unknown"],
    );
}

#[test]
fn a_link_too_short_to_close_the_loop() {
    // a four-bar whose coupler cannot reach: O–A crank 1, A–B coupler 0.5, B pinned at (4, 0)
    let json = r#"{
      "bodies": [
        { "name": "crank", "type": "bar", "length": 1 },
        { "name": "coupler", "type": "bar", "length": 0.5 },
        { "name": "rocker", "type": "bar", "length": 1 }
      ],
      "joints": [
        { "name": "O", "type": "pivot", "point": "crank.start", "at": [0, 0] },
        { "name": "A", "type": "pin", "points": ["crank.end", "coupler.start"] },
        { "name": "B", "type": "pin", "points": ["coupler.end", "rocker.end"] },
        { "name": "D", "type": "pivot", "point": "rocker.start", "at": [4, 0] }
      ],
      "loads": [ { "name": "M", "type": "couple", "body": "crank" } ],
      "coordinates": [ { "name": "phi", "type": "angle", "body": "crank", "value": 0 } ],
      "unknowns": ["M"]
    }"#;
    expect(
        json,
        &[],
        2,
        &["cannot be assembled", "stay", "long enough"],
    );
}

// 3. convergence

#[test]
fn no_convergence_reports_iterations_residual_and_last_iterate() {
    let pend = problem_text("cart_pendulum.json").replace(
        r#""unknowns": ["x", "theta"]"#,
        r#""unknowns": ["x", "theta"], "settings": { "max_iterations": 1 }"#,
    );
    expect(
        &pend,
        &[],
        1,
        &[
            "did not converge",
            "after 1 iterations",
            "relative residual",
            "last iterate x = ",
            "guess",
        ],
    );
}

#[test]
fn continuation_rescues_a_poor_start() {
    // a rod held nearly horizontal by a large side force, Newton capped at 4 iterations: from
    // the hanging guess the direct run cannot get there, the homotopy from the guess does
    let rod = problem_text("rod_pivot.json").replace(
        r#""unknowns": ["theta"]"#,
        r#""unknowns": ["theta"], "settings": { "max_iterations": 4 }"#,
    );
    let out = expect(&rod, &["--set", "W=1", "--set", "P=50", "--json"], 0, &[]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let th = v["unknowns"]["theta"].as_f64().unwrap();
    assert!((th - 100f64.atan()).abs() < 1e-10, "theta = {th}");
    assert!(v["solver"]["stopping_reason"]
        .as_str()
        .unwrap()
        .contains("continuation"));
}

// 4. hostile input

#[test]
fn limits_on_size_and_counts() {
    let big = format!(
        "{{\"bodies\": [], \"coordinates\": [], \"description\": \"{}\"}}",
        "x".repeat(virtwork::MAX_FILE_SIZE + 1)
    );
    expect(&big, &[], 2, &["at most"]);
    let bodies: Vec<String> = (0..200_001)
        .map(|i| format!(r#"{{"name": "b{i}", "type": "particle"}}"#))
        .collect();
    let many = format!(r#"{{"bodies": [{}], "coordinates": []}}"#, bodies.join(","));
    expect(&many, &[], 2, &["200001 bodies; at most 200000"]);
}

#[test]
fn deep_json_and_deep_expressions_do_not_overflow_the_stack() {
    // a tagged body's fields before its type are buffered, and a parameter is buffered to
    // tell its forms apart: nesting in either recurses in serde_json, which stops it
    let nest = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let deep = format!(
        r#"{{"bodies": [{{"name": "b", "x": {nest}, "type": "bar"}}], "coordinates": []}}"#
    );
    expect(&deep, &[], 2, &["recursion limit"]);
    let deep = format!(r#"{{"parameters": {{"F": {nest}}}, "bodies": [], "coordinates": []}}"#);
    expect(&deep, &[], 2, &["recursion limit"]);
    // after the type, a field the kind does not have is refused before its value is read,
    // and a number-or-expression at the array's first bracket
    let deep = format!(
        r#"{{"bodies": [{{"type": "bar", "name": "b", "x": {nest}}}], "coordinates": []}}"#
    );
    expect(&deep, &[], 2, &["bodies[0]", "unknown field `x`"]);
    let deep = format!(
        r#"{{"bodies": [{{"type": "bar", "name": "b", "length": {nest}}}], "coordinates": []}}"#
    );
    expect(
        &deep,
        &[],
        2,
        &[
            "bodies[0].length",
            "invalid type: sequence, expected a number",
        ],
    );
    let cart = problem_text("tethered_cart.json");
    let e = format!("{}F{}", "(".repeat(3000), ")".repeat(3000));
    expect(
        &cart.replace(r#""magnitude": "F""#, &format!(r#""magnitude": "{e}""#)),
        &[],
        2,
        &["longer than 4096"],
    );
    let e = format!("{}F", "-".repeat(2000));
    expect(
        &cart.replace(r#""magnitude": "F""#, &format!(r#""magnitude": "{e}""#)),
        &[],
        2,
        &["nested deeper than 64"],
    );
}

#[test]
fn nan_and_infinity_never_enter_the_numerics() {
    let cart = problem_text("tethered_cart.json");
    expect(
        &cart.replace(r#""magnitude": "F""#, r#""magnitude": "exp(1000)""#),
        &[],
        2,
        &["not a finite number"],
    );
    expect(
        &cart.replace(r#""magnitude": "F""#, r#""magnitude": "0/0""#),
        &[],
        2,
        &["division by zero"],
    );
    expect(
        &cart.replace(r#""magnitude": "F""#, r#""magnitude": NaN"#),
        &[],
        2,
        &["malformed JSON"],
    );
    expect(&cart, &["--set", "F=1e308*10"], 2, &["not a finite number"]);
}

// Regression (issue 13): the dimensionless Jacobian multiplied angle columns by L and divided
// length rows by L, so its entries differed by L²: the tethered cart with l = 20000 (20 m in
// mm) was "not independent", with l = 1e-5 it had "2 degrees of freedom". Lengths from 1e-6 to
// 1e6 and forces from 1e-6 to 1e6 now give the same answers.
#[test]
fn the_lecture_problems_solve_at_any_length_and_force_scale() {
    for e in [-6, -5, -3, 0, 3, 4, 6] {
        let ls = 10f64.powi(e);
        let fs = 10f64.powi(-e);
        let mut cart = common::problem("tethered_cart.json");
        cart.set_parameter("l", ls).unwrap();
        cart.set_parameter("F", 100.0 * fs).unwrap();
        let s = cart.solve().unwrap_or_else(|err| panic!("l = {ls}: {err}"));
        // R = F / (2 tan θ), whatever the length
        common::close("R", s.unknowns["R"] / fs, 86.60254037844388, 1e-12);
        for name in ["rod_pivot.json", "two_bar_pendulum.json"] {
            let mut p = common::problem(name);
            p.set_parameter("l", ls).unwrap();
            p.set_parameter("W", 10.0 * fs).unwrap();
            p.set_parameter("P", 5.0 * fs).unwrap();
            let s = p
                .solve()
                .unwrap_or_else(|err| panic!("{name} at l = {ls}: {err}"));
            let base = common::problem(name).solve().unwrap();
            for (q, v) in &base.unknowns {
                common::close(q, s.unknowns[q], *v, 1e-10);
            }
            assert_eq!(
                s.solver.iterations, base.solver.iterations,
                "{name} at l = {ls}"
            );
        }
    }
}

// Regression (issue 13): a ladder (a bar with its ends on two guides) with its mass at the top
// end B, held up by a spring of rest length 0 from the wall point (0, l). At θ = 90° B is at a
// dead point of its guide and the spring has shrunk to a point: both terms of Q vanish. Newton
// "did not converge" there (relative residual 0.43 at the exact answer: round-off divided by
// round-off; and d/|d| of the spring has no derivative at |d| = 0, which put NaN into the
// Jacobian). Q = l cos θ (k l (1 − sin θ) − m g), so the roots are 90° and sin θ = 1 − m g/(k l).
#[test]
fn a_spring_that_shrinks_to_a_point_at_a_dead_point_converges() {
    let json = |guess: &str| {
        format!(
            r#"{{
      "parameters": {{ "l": 1, "k": 100, "m": 2, "g": 9.81 }},
      "bodies": [ {{ "name": "bar", "type": "bar", "length": "l", "mass": "m", "mass_center": "end" }} ],
      "joints": [
        {{ "name": "A", "type": "slider", "point": "bar.start", "through": [0, 0], "direction": [1, 0] }},
        {{ "name": "B", "type": "slider", "point": "bar.end", "through": [0, 0], "direction": [0, 1] }}
      ],
      "loads": [
        {{ "type": "gravity", "g": "g" }},
        {{ "name": "s", "type": "spring", "points": ["bar.end", [0, "l"]], "stiffness": "k", "rest_length": 0 }}
      ],
      "coordinates": [ {{ "name": "theta", "type": "angle", "body": "bar", "guess": "{guess}" }} ],
      "unknowns": ["theta"]
    }}"#
        )
    };
    let s = virtwork::Problem::from_json(&json("80 deg"))
        .unwrap()
        .solve()
        .unwrap();
    assert!((s.unknowns["theta"] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(s.solver.iterations <= 6, "{:?}", s.solver);
    assert!(s.cross_check.agrees);
    assert!(
        s.warnings.iter().any(|w| w.contains("no load does work")),
        "{:?}",
        s.warnings
    );
    // from lower down, the other root, where the loads do work and no such warning is given
    let s = virtwork::Problem::from_json(&json("40 deg"))
        .unwrap()
        .solve()
        .unwrap();
    let want = (1.0f64 - 2.0 * 9.81 / 100.0).asin();
    common::close("theta", s.unknowns["theta"], want, 1e-10);
    assert!(s.warnings.iter().all(|w| !w.contains("no load does work")));
}

// Regression (issue 13): the tethered cart at θ = 1e-4° returned R = 28,647,889.76 (exact) with
// no warning, the threshold being a condition number of 1e6 (this is 2.9e5). Now a condition
// number above 1e4, or an unknown more than 1e3 times the applied loads, is reported, with the
// joints that are nearly in line.
#[test]
fn near_a_toggle_the_amplification_is_reported_with_the_joints_in_line() {
    let solve_at = |deg: f64| {
        let mut p = common::problem("tethered_cart.json");
        p.set_parameter("theta", deg.to_radians()).unwrap();
        p.solve().unwrap()
    };
    // these angles are below the file's declared range of 5°…85°, which is said as well
    let toggle = |s: &virtwork::Solution| -> Vec<String> {
        s.warnings
            .iter()
            .filter(|w| !w.contains("outside its declared range"))
            .cloned()
            .collect()
    };
    // condition number 2.9e5
    let s = solve_at(1e-4);
    let want = 100.0 / (2.0 * 1e-4f64.to_radians().tan());
    common::close("R", s.unknowns["R"], want, 1e-9);
    let w = toggle(&s);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("condition number 2.865e5"), "{}", w[0]);
    assert!(w[0].contains("O, B and C are nearly collinear"), "{}", w[0]);
    assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
    // condition number 1.4e3, but R is 1432 times F
    let w = toggle(&solve_at(0.02));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("R is 1432.39443 times the applied loads"),
        "{}",
        w[0]
    );
    assert!(w[0].contains("O, B and C are nearly collinear"), "{}", w[0]);
    // R = 573 F: below both thresholds; nothing but the range to say
    assert!(toggle(&solve_at(0.05)).is_empty());
    assert!(solve_at(30.0).warnings.is_empty());
}

// Regression (issue 13): `"value": 30` for an angle is 30 rad, and `--set theta=45` outside a
// range declared in degrees was taken silently. Both are warned about, with the fix.
#[test]
fn angles_without_units_and_values_outside_their_range_are_warned_about() {
    let mut cart = common::problem("tethered_cart.json");
    cart.set_parameter("theta", 45.0).unwrap();
    let s = cart.solve().unwrap();
    assert!(
        s.warnings.iter().any(
            |w| w.contains("\"theta\" = 45 lies outside its declared range")
                && w.contains("write \"45 deg\"")
        ),
        "{:?}",
        s.warnings
    );
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("45 rad") && w.contains("more than a full turn")),
        "{:?}",
        s.warnings
    );
    // within its range, in radians: nothing to say
    let mut cart = common::problem("tethered_cart.json");
    cart.set_parameter("theta", 0.7).unwrap();
    assert!(cart.solve().unwrap().warnings.is_empty());
    // an angle coordinate's value of 30 in the file
    let text = std::fs::read_to_string(format!(
        "{}/problems/hanging_bar.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#""value": "theta""#, r#""value": 30"#);
    let s = virtwork::Problem::from_json(&text)
        .unwrap()
        .solve()
        .unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("\"theta\" is 30 rad") && w.contains("\"30 deg\"")),
        "{:?}",
        s.warnings
    );
}

// Regression (issue 13, found by fuzz/scaled): the square Jacobian [Φ_p; s_p] was factorized as
// it stands, its entries spanning a factor L, so the relative pivot test and the round-off of
// ∂p/∂q depended on the units: this 3-bar chain took 6 Newton iterations at lengths ×1, 8 at
// ×1e6 and was "singular" at ×1e7. It is now factorized dimensionless (W J C).
#[test]
fn a_chain_at_lengths_up_to_1e7_takes_the_same_newton_path() {
    let base: serde_json::Value = serde_json::from_str(r#"{"bodies":[{"guess":{"angle":2.484375},"length":2.989453125,"mass":4.57890625,"name":"b0","type":"bar"},{"guess":{"angle":2.484375},"length":2.76796875,"mass":4.57890625,"name":"b1","type":"bar"},{"guess":{"angle":2.484375},"length":2.76796875,"mass":4.57890625,"name":"b2","type":"bar"}],"coordinates":[{"body":"b0","guess":2.484375,"name":"q0","type":"angle"},{"body":"b1","guess":2.484375,"name":"q1","type":"angle"},{"body":"b2","guess":2.484375,"name":"q2","type":"angle"}],"joints":[{"at":[0,0],"name":"O","point":"b0.start","type":"pivot"},{"points":["b0.end","b1.start"],"type":"pin"},{"points":["b1.end","b2.start"],"type":"pin"}],"loads":[{"g":9.81,"type":"gravity"},{"point":"b0.end","type":"force","vector":[-49.21875,49.609375]},{"point":"b1.end","type":"force","vector":[19.921875,-26.953125]},{"point":"b2.end","type":"force","vector":[-12.5,37.109375]},{"points":["b2.center",[-3.0,-3.0]],"rest_length":0.0,"stiffness":1.0,"type":"spring"}],"unknowns":["q0","q1","q2"]}"#).unwrap();
    let scaled = |ls: f64| {
        let mut v = base.clone();
        for b in v["bodies"].as_array_mut().unwrap() {
            b["length"] = (b["length"].as_f64().unwrap() * ls).into();
        }
        for l in v["loads"].as_array_mut().unwrap() {
            if l["type"] == "spring" {
                l["stiffness"] = (l["stiffness"].as_f64().unwrap() / ls).into();
                l["rest_length"] = (l["rest_length"].as_f64().unwrap() * ls).into();
                let g = l["points"][1].clone();
                l["points"][1] =
                    serde_json::json!([g[0].as_f64().unwrap() * ls, g[1].as_f64().unwrap() * ls]);
            }
        }
        virtwork::Problem::from_json(&v.to_string())
            .unwrap()
            .solve()
            .unwrap()
    };
    let unit = scaled(1.0);
    for ls in [1e-6, 1e6, 1e7] {
        let s = scaled(ls);
        assert_eq!(s.solver.iterations, unit.solver.iterations, "lengths ×{ls}");
        for (q, v) in &unit.unknowns {
            common::close(q, s.unknowns[q], *v, 1e-9);
        }
    }
}

/// A hanging chain of `n` bars in series from a pivot, with only the first bar's angle as a
/// coordinate: n degrees of freedom, one given.
fn chain_with_one_coordinate(n: usize) -> String {
    let bodies: Vec<String> = (0..n)
        .map(|i| format!(r#"{{ "name": "L{i}", "type": "bar", "length": 1 }}"#))
        .collect();
    let mut joints =
        vec![r#"{ "name": "O", "type": "pivot", "point": "L0.start", "at": [0, 0] }"#.to_string()];
    joints.extend((1..n).map(|i| {
        format!(
            r#"{{ "name": "J{i}", "type": "pin", "points": ["L{}.end", "L{i}.start"] }}"#,
            i - 1
        )
    }));
    let loads: Vec<String> = (0..n)
        .map(|i| format!(r#"{{ "name": "W{i}", "type": "force", "point": "L{i}.center", "vector": [0, -1] }}"#))
        .collect();
    format!(
        r#"{{ "title": "chain", "bodies": [{}], "joints": [{}], "loads": [{}],
  "coordinates": [{{ "name": "q", "type": "angle", "body": "L0", "reference": "down", "guess": 0.1 }}],
  "unknowns": ["q"] }}"#,
        bodies.join(", "),
        joints.join(", "),
        loads.join(", ")
    )
}

/// Too few coordinates on a long mechanism (found by fuzz/cli: a 200-bar scissor lift with a
/// broken stage took seconds, one SVD per body to find a coordinate to suggest, and named
/// every body that moves): the first body that can still move is suggested, and the motion
/// names a few bodies and counts the rest. 30 bars take the dense path; 120 the sparse engine,
/// which leaves the counting error to the dense path.
#[test]
fn too_few_coordinates_on_a_long_chain_suggest_the_first_free_body_and_stay_short() {
    for n in [30, 120] {
        let (code, _, e) = solve(&chain_with_one_coordinate(n), &[]);
        assert_eq!(code, 2, "{e}");
        assert!(
            e.contains(&format!("{n} degrees of freedom but 1 coordinate")),
            "{e}"
        );
        // with L0's angle held, L1 is the first body free to turn
        assert!(
            e.contains(&format!("add {}, e.g. the angle of L1", n - 1)),
            "{e}"
        );
        let named = e.matches("can still").count();
        assert!((1..=8).contains(&named), "{named} bodies named: {e}");
        if named == 8 {
            assert!(
                e.contains("more bodies") || e.contains("1 more body"),
                "{e}"
            );
        }
        assert!(e.len() < 1200, "{} bytes: {e}", e.len());
    }
}
