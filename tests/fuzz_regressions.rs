//! Inputs from fuzzing (`fuzz/`, targets `problem` and `expr`) and hand-made hostile inputs of
//! the same kind: each must give a solution or a typed error, never a panic or a hang.

use virtwork::expr::Expr;
use virtwork::Problem;

/// Problem texts that reach unusual paths of the parser, the model, assembly and the solvers.
const PROBLEMS: &[&str] = &[
    // a curve whose f is undefined where the bead starts
    r#"{"bodies":[{"name":"b","type":"particle","mass":1}],"joints":[{"type":"curve","point":"b","y":"sqrt(x-1)"}],
       "loads":[{"type":"gravity","g":9.81}],"coordinates":[{"name":"x","type":"x","point":"b","guess":0}],"unknowns":["x"]}"#,
    // a link between two points of the same place
    r#"{"bodies":[{"name":"a","type":"bar","length":1}],"joints":[{"type":"pivot","point":"a","at":[0,0]},
       {"type":"link","points":["a.start",[0,0]],"length":1}],"coordinates":[],"unknowns":[]}"#,
    // a spring of zero length between coincident points
    r#"{"bodies":[{"name":"a","type":"bar","length":1}],"joints":[{"type":"pivot","point":"a","at":[0,0]}],
       "loads":[{"type":"spring","points":["a.start",[0,0]],"stiffness":5}],
       "coordinates":[{"name":"t","type":"angle","body":"a","guess":0}],"unknowns":["t"]}"#,
    // a tether anchored at its own point
    r#"{"bodies":[{"name":"a","type":"bar","length":1}],"joints":[{"type":"pivot","point":"a","at":[0,0]}],
       "loads":[{"name":"T","type":"tether","point":"a.start","anchor":[0,0]}],
       "coordinates":[{"name":"t","type":"angle","body":"a","value":0}],"unknowns":["T"]}"#,
    // no loads at all, a coordinate to find: every configuration is an equilibrium
    r#"{"bodies":[{"name":"a","type":"bar","length":1}],"joints":[{"type":"pivot","point":"a","at":[0,0]}],
       "coordinates":[{"name":"t","type":"angle","body":"a","guess":0}],"unknowns":["t"]}"#,
    // enormous and tiny numbers
    r#"{"bodies":[{"name":"a","type":"bar","length":1e300}],"joints":[{"type":"pivot","point":"a","at":[0,0]}],
       "loads":[{"type":"force","point":"a.end","vector":[1e-300,1e300]}],
       "coordinates":[{"name":"t","type":"angle","body":"a","guess":0}],"unknowns":["t"]}"#,
    // a parameter that refers to itself, and one to a later one
    r#"{"parameters":{"a":"a+1","b":"c","c":1},"bodies":[{"name":"x","type":"particle"}],"coordinates":[]}"#,
    // duplicate names everywhere
    r#"{"bodies":[{"name":"a","type":"particle"},{"name":"a","type":"particle"}],
       "joints":[{"name":"j","type":"pivot","point":"a","at":[0,0]},{"name":"j","type":"pivot","point":"a","at":[0,0]}],
       "coordinates":[{"name":"q","type":"x","point":"a"},{"name":"q","type":"x","point":"a"}]}"#,
    // a torsion spring on a slider, a couple on a particle, a relative angle of one body
    r#"{"bodies":[{"name":"p","type":"particle"},{"name":"b","type":"block"}],
       "joints":[{"name":"s","type":"slider","point":"b"}],
       "loads":[{"type":"torsion_spring","joint":"s","stiffness":1},{"type":"couple","body":"p","moment":1}],
       "coordinates":[{"name":"r","type":"relative_angle","bodies":["b","b"],"value":0}]}"#,
    // a pin joining a body to itself; a ground name
    r#"{"bodies":[{"name":"a","type":"bar","length":1}],"joints":[{"type":"pin","points":["a.start","a.end"]},
       {"type":"pivot","point":"ground","at":[0,0]}],"coordinates":[]}"#,
    // unicode and control characters in names
    "{\"bodies\":[{\"name\":\"\u{e9}\u{0}\",\"type\":\"particle\"}],\"coordinates\":[]}",
];

#[test]
fn hostile_problems_give_a_solution_or_a_typed_error() {
    for (i, text) in PROBLEMS.iter().enumerate() {
        match Problem::from_json(text) {
            Ok(p) => match p.solve() {
                Ok(s) => {
                    for (k, v) in &s.unknowns {
                        assert!(v.is_finite(), "problem {i}: {k} = {v}");
                    }
                }
                Err(e) => assert!(!e.message.is_empty(), "problem {i}"),
            },
            Err(e) => assert!(!e.message.is_empty(), "problem {i}"),
        }
    }
}

#[test]
fn hostile_expressions_parse_or_fail_cleanly() {
    let names = ["a", "b", "x", "theta"];
    let resolve = |n: &str| names.iter().position(|m| *m == n);
    let cases = [
        "((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((1))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))",
        "-------------------------------------------------------------------------------------1",
        "1e999",
        "1e",
        "..5",
        "2^2^2^2^2^2^2^2^2^2",
        "(-8)^(1/3)",
        "0^-1",
        "atan2(0, 0)",
        "deg deg",
        "30 deg deg",
        "sin()",
        "sin(1,2)",
        "pi(1)",
        "a b",
        "\u{0}",
        "é",
        "ln(0)",
        "acos(1.0000001)",
        "tan(pi/2)",
        "exp(710)",
        "theta deg",
    ];
    for c in cases {
        if let Ok(e) = Expr::parse(c, &resolve) {
            if let Ok(v) = e.eval(&[1.5, -2.0, 0.25, 0.5]) {
                assert!(v.is_finite(), "{c} gave {v}");
            }
        }
        let _ = Expr::names_in(c);
    }
}

/// Crashing inputs found by `cargo fuzz run problem`, kept as files in tests/fixtures/fuzz/.
#[test]
fn fuzz_findings_stay_fixed() {
    let dir = format!("{}/tests/fixtures/fuzz", env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        n += 1;
        if let Ok(p) = Problem::from_json(text) {
            match p.solve() {
                Ok(s) => {
                    for v in s.unknowns.values() {
                        assert!(v.is_finite(), "{}: {v}", path.display());
                    }
                    let _ = serde_json::to_string(&s).unwrap();
                }
                Err(e) => assert!(!e.message.is_empty()),
            }
        }
    }
    assert!(n >= 1);
}

#[test]
fn a_spring_of_zero_length_at_the_solution_does_not_crash() {
    // found by fuzzing: a spring of rest length 0 anchored at (1, 0) reaches zero length when
    // the cart is at x = 1; its direction and its derivative are undefined there, and nalgebra's
    // SVD panicked on the NaN this put into the Jacobian
    let text = std::fs::read_to_string(format!(
        "{}/tests/fixtures/fuzz/zero_length_spring_nan_jacobian.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let p = Problem::from_json(&text).unwrap();
    match p.solve() {
        Ok(s) => assert!(s.unknowns.values().all(|v| v.is_finite())),
        Err(e) => assert!(!e.message.is_empty()),
    }
}

#[test]
fn hostile_answers_get_a_verdict_not_a_panic() {
    use indexmap::IndexMap;
    use virtwork::check::Checker;
    let text = std::fs::read_to_string(format!(
        "{}/problems/two_bar_pendulum.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let p = Problem::from_json(&text).unwrap();
    let c = Checker::new(&p, None).unwrap();
    let names = [
        "theta1",
        "theta2",
        "Q_theta1",
        "V",
        "equilibrium_theta2",
        "dx_P/dtheta1",
        "dy_bar2.end/dtheta2",
        "dx_/d",
        "Q_",
        "equilibrium",
        "",
        "=",
    ];
    let answers = [
        "",
        "=",
        "==",
        "(",
        ")",
        "1e999",
        "-0",
        "0/0",
        "theta1",
        "W/0",
        "((((",
        "sqrt(-W)",
        "W^W^W^W^W",
        "1 = 1",
        "x = = y",
        "\u{0}",
        "atan2(0,0)",
        "exp(1e9)",
    ];
    for n in names {
        for a in answers {
            let mut m = IndexMap::new();
            m.insert(n.to_string(), a.to_string());
            let r = c.check(&m);
            for x in &r.answers {
                assert!(!x.feedback.is_empty(), "{n} = {a}");
                assert!(x.score.is_finite());
            }
        }
    }
}
