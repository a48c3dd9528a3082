//! `virtwork check`: right answers in equivalent forms, each kind of mistake detected and
//! named, invalid answers, numeric tolerance modes, Gradescope and PrairieLearn results, and
//! batch grading.

mod common;
use indexmap::IndexMap;
use std::process::Command;
use virtwork::check::{Checker, Verdict};
use virtwork::format::{Exercise, Quantity, Tolerance};

fn checker(name: &str) -> Checker {
    let p = common::problem(name);
    Checker::new(&p, None).unwrap()
}

fn grade(c: &Checker, name: &str, answer: &str) -> virtwork::check::AnswerResult {
    let mut a = IndexMap::new();
    a.insert(name.to_string(), answer.to_string());
    let r = c.check(&a);
    // a quantity the exercise asks is graded as asked; any other, as a step on its own
    match r.answers.into_iter().find(|x| x.name == name) {
        Some(x) => x,
        None => c.check_one(name, answer, 1.0, virtwork::check::NUMBER_TOL),
    }
}

#[track_caller]
fn correct(c: &Checker, name: &str, answer: &str) {
    let r = grade(c, name, answer);
    assert_eq!(
        r.verdict,
        Verdict::Correct,
        "{name} = {answer}: {}",
        r.feedback
    );
    assert_eq!(r.score, r.max_score);
}

#[track_caller]
fn wrong(c: &Checker, name: &str, answer: &str, fragment: &str) {
    let r = grade(c, name, answer);
    assert_eq!(
        r.verdict,
        Verdict::Incorrect,
        "{name} = {answer}: {}",
        r.feedback
    );
    assert_eq!(r.score, 0.0);
    assert!(
        r.feedback.contains(fragment),
        "{name} = {answer}: expected {fragment:?} in {:?}",
        r.feedback
    );
}

#[track_caller]
fn invalid(c: &Checker, name: &str, answer: &str, fragment: &str) {
    let r = grade(c, name, answer);
    assert_eq!(
        r.verdict,
        Verdict::Invalid,
        "{name} = {answer}: {}",
        r.feedback
    );
    assert!(
        r.feedback.contains(fragment),
        "{name} = {answer}: expected {fragment:?} in {:?}",
        r.feedback
    );
}

#[test]
fn right_answers_of_every_problem_in_equivalent_forms() {
    let c = checker("hanging_bar.json");
    for a in ["F*l/a", "l*F/a", "F/(a/l)", "400"] {
        correct(&c, "R", a);
    }
    let c = checker("tethered_cart.json");
    for a in [
        "F/(2*tan(theta))",
        "F*cos(theta)/(2*sin(theta))",
        "F*cot(theta)/2",
        "86.6",
    ] {
        correct(&c, "R", a);
    }
    let c = checker("cart_pendulum.json");
    for a in ["F0/k", "F0*k^-1", "0.1"] {
        correct(&c, "x", a);
    }
    // θ solves m g l sin θ + k_t θ = F0 l cos θ: no closed form; numbers in two forms
    for a in ["0.5847", "33.503 deg"] {
        correct(&c, "theta", a);
    }
    let c = checker("bead_on_wire.json");
    for a in ["P/(2*c*m*g)", "P/c/m/g/2", "0.2039"] {
        correct(&c, "x", a);
    }
    let c = checker("rod_pivot.json");
    for a in ["atan(2*P/W)", "atan2(2*P, W)", "45 deg", "pi/4"] {
        correct(&c, "theta", a);
    }
    let c = checker("slider_crank.json");
    for a in [
        "M/(r*sin(theta)*(1 + r*cos(theta)/sqrt(L^2 - r^2*sin(theta)^2)))",
        "M*sqrt(L^2 - (r*sin(theta))^2)/(r*sin(theta)*(sqrt(L^2 - (r*sin(theta))^2) + r*cos(theta)))",
        "503.16",
    ] {
        correct(&c, "P", a);
    }
    let c = checker("two_bar_pendulum.json");
    for a in ["atan(2*P/(3*W))", "atan2(2*P, 3*W)"] {
        correct(&c, "theta1", a);
    }
    for a in ["atan(2*P/W)", "asin(2*P/sqrt(W^2 + 4*P^2))"] {
        correct(&c, "theta2", a);
    }
}

#[test]
fn steps_are_checked_by_their_invariant() {
    let c = checker("tethered_cart.json");
    correct(&c, "dy_B/dtheta", "l*cos(theta)");
    correct(&c, "dx_C/dtheta", "-2*l*sin(theta)");
    correct(&c, "dx_F/dtheta", "-l*sin(theta)"); // a load's name means its point
    correct(&c, "Q_theta", "-F*l*cos(theta) + 2*R*l*sin(theta)");
    correct(&c, "Q_theta", "2*l*(R*sin(theta) - F*cos(theta)/2)");
    // V up to an additive constant (which may depend on the parameters)
    correct(&c, "V", "F*l*sin(theta) + 2*R*l*cos(theta)");
    correct(&c, "V", "F*l*sin(theta) + 2*R*l*cos(theta) + 17*F*l + R");
    // the equilibrium equation up to a nonzero factor
    correct(&c, "equilibrium", "F*l*cos(theta) = 2*R*l*sin(theta)");
    correct(&c, "equilibrium", "F/(2*tan(theta)) - R");
    wrong(&c, "dy_B/dtheta", "l*sin(theta)", "not right");
    wrong(
        &c,
        "Q_theta",
        "F*l*cos(theta) + 2*R*l*sin(theta)",
        "does not match the generalized force",
    );
    wrong(&c, "V", "F*l*cos(theta)", "−∂V/∂q");
    wrong(
        &c,
        "equilibrium",
        "F*l*cos(theta) = R*l*sin(theta)",
        "does not hold at the equilibrium",
    );
    // two coordinates: Q per coordinate, V, and the equations by name
    let c = checker("two_bar_pendulum.json");
    correct(&c, "Q_theta1", "-3*W*l/2*sin(theta1) + P*l*cos(theta1)");
    correct(&c, "Q_theta2", "-W*l/2*sin(theta2) + P*l*cos(theta2)");
    correct(&c, "V", "-W*l/2*cos(theta1) - W*(l*cos(theta1) + l/2*cos(theta2)) - P*(l*sin(theta1) + l*sin(theta2))");
    correct(&c, "equilibrium_theta2", "tan(theta2) = 2*P/W");
    wrong(
        &c,
        "Q_theta2",
        "-W*l*sin(theta2) + P*l*cos(theta2)",
        "does not match",
    );
}

#[test]
fn each_kind_of_mistake_is_found_and_named() {
    let c = checker("tethered_cart.json");
    // (a) from the solver's own derivation
    wrong(&c, "R", "0", "you leave out the work of F");
    wrong(
        &c,
        "R",
        "F/2",
        "sin and cos are swapped in the virtual displacement of B (where F acts)",
    );
    wrong(
        &c,
        "R",
        "-F/(2*tan(theta))",
        "the virtual work of F has the wrong sign",
    );
    // (b) transformations of the right answer
    wrong(
        &c,
        "R",
        "F/tan(theta)",
        "twice the correct value; check δx_C",
    );
    wrong(&c, "R", "F/(4*tan(theta))", "half the correct value");
    wrong(&c, "R", "2*tan(theta)/F", "reciprocal");
    wrong(&c, "R", "F*tan(theta)/2", "tan and cot are swapped");
    wrong(&c, "R", "F*l/(2*tan(theta))", "extra factor l");
    wrong(&c, "R", "1/(2*tan(theta))", "missing a factor F");
    wrong(
        &c,
        "R",
        "F/(2*tan(theta*pi/180))",
        "converts the angles from degrees (×π/180), but they are already in radians",
    );
    wrong(
        &c,
        "R",
        "F/(2*tan(theta*180/pi))",
        "converts the angles to degrees (×180/π), but the functions take radians",
    );
    wrong(&c, "R", "-7.806", "degrees taken as radians");
    wrong(&c, "R", "173.2", "twice the correct value");
    // (a) also where a coordinate is the unknown: the modified equilibrium solved again
    let c = checker("rod_pivot.json");
    wrong(&c, "theta", "pi/2", "you leave out the work of W");
    let c = checker("two_bar_pendulum.json");
    wrong(
        &c,
        "theta1",
        "atan(2*P/W)",
        "the virtual work of W1 has the wrong sign",
    );
    // (c) scaling with the parameters
    let c = checker("hanging_bar.json");
    wrong(
        &c,
        "R",
        "F*a/l",
        "your R grows with a (in proportion) but should fall with a as 1/a",
    );
    let c = checker("rod_pivot.json");
    wrong(
        &c,
        "theta",
        "atan(W/(2*P))",
        "your theta falls with P but should grow with P",
    );
}

#[test]
fn invalid_answers_say_why() {
    let c = checker("tethered_cart.json");
    invalid(&c, "R", "F/(2*tan(theta)", "expected ')'");
    invalid(&c, "R", "G/2", "'G' (at position 1) is not a name");
    invalid(&c, "R", "R/2", "not a parameter");
    invalid(&c, "R", "1/(theta - theta)", "undefined (division by zero)");
    invalid(&c, "R", "", "empty");
    invalid(&c, "S", "1", "\"S\" is not a quantity of this problem");
    invalid(&c, "dy_Z/dtheta", "1", "\"Z\" is not a point");
    invalid(
        &c,
        "dy_B/dphi",
        "1",
        "\"phi\" in dy_B/dphi is not a coordinate",
    );
    invalid(&c, "equilibrium", "a = b = c", "one '='");
}

#[test]
fn numeric_tolerance_modes() {
    let p = common::problem("tethered_cart.json");
    let ex = |t: Tolerance| Exercise {
        quantities: vec![Quantity {
            name: "R".into(),
            points: Some(2.0),
            tolerance: Some(t),
            input: None,
        }],
        ..Default::default()
    };
    // R = 86.60254037844388
    let relative = Checker::new(&p, Some(&ex(Tolerance::Relative(1e-3)))).unwrap();
    correct(&relative, "R", "86.55");
    wrong(&relative, "R", "86.5", "to within 0.1%");
    let absolute = Checker::new(&p, Some(&ex(Tolerance::Absolute(0.5)))).unwrap();
    correct(&absolute, "R", "86.2");
    wrong(&absolute, "R", "86.0", "±0.5");
    let sig = Checker::new(&p, Some(&ex(Tolerance::Sigfigs(3)))).unwrap();
    correct(&sig, "R", "86.6");
    wrong(&sig, "R", "86.5", "3 significant figures");
    wrong(&sig, "R", "86.7", "3 significant figures");
    // points come from the exercise
    let r = grade(&sig, "R", "86.6");
    assert_eq!(r.max_score, 2.0);
    // a bad tolerance is refused
    assert!(Checker::new(&p, Some(&ex(Tolerance::Relative(0.0)))).is_err());
}

#[test]
fn draws_are_solved_when_a_formula_needs_them_and_reported() {
    let c = checker("tethered_cart.json");
    // a number is compared at the file's point only: no draw is solved for it
    assert_eq!(grade(&c, "R", "86.6").verdict, Verdict::Correct);
    assert_eq!(c.draw_info().used, 0);
    let r = grade(&c, "R", "F/(2*tan(theta))");
    let info = c.draw_info();
    assert_eq!(info.used, virtwork::check::DEFAULT_DRAWS);
    assert_eq!(info.corners, 8); // three ranged parameters
    assert!(
        r.feedback
            .contains("8 corners of the ranges and 135 random parameter draws"),
        "{}",
        r.feedback
    );
    // the default number of draws follows from the detection guarantee: p = 5 % caught with
    // 99.9 %, (1 − 0.05)^135 < 0.001 ≤ (1 − 0.05)^134
    assert_eq!(virtwork::check::draws_for(0.05, 0.999), 135);
    assert!(0.95f64.powi(135) < 1e-3 && 0.95f64.powi(134) > 1e-3);
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_virtwork"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn cart() -> String {
    format!("{}/problems/tethered_cart.json", env!("CARGO_MANIFEST_DIR"))
}

fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn cli_json_has_answers_with_verdict_score_feedback() {
    let (code, out, err) = cli(&[
        "check",
        &cart(),
        "--answer",
        "R = F/(2*tan(theta))",
        "--answer",
        "dx_C/dtheta = -l*sin(theta)",
        "--answer",
        "Q_theta = (",
        "--answer",
        "dy_B/dtheta = l*cos(theta)",
        "--exercise",
        &fixture("cart_exercise.json"),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let answers = v["answers"].as_array().unwrap();
    assert_eq!(answers.len(), 3);
    let by = |n: &str| answers.iter().find(|a| a["name"] == n).unwrap().clone();
    assert_eq!(by("R")["verdict"], "correct");
    assert_eq!(by("R")["score"], 4.0);
    assert_eq!(by("dx_C/dtheta")["verdict"], "incorrect");
    assert!(by("dx_C/dtheta")["counterexample"]["expected"].is_number());
    assert_eq!(by("Q_theta")["verdict"], "invalid");
    for a in answers {
        assert!(a["feedback"].is_string());
    }
    // dy_B/dtheta is not asked: checked, reported apart, scoring nothing
    assert_eq!(v["extra"][0]["name"], "dy_B/dtheta");
    assert_eq!(v["extra"][0]["verdict"], "correct");
    assert!(v["extra"][0]["feedback"]
        .as_str()
        .unwrap()
        .contains("not part of this exercise"));
    assert_eq!(v["score"], 4.0);
    assert_eq!(v["max_score"], 7.0);
}

#[test]
fn cli_answers_file_and_exit_codes() {
    let scratch = common::Scratch::new("check");
    let dir = scratch.path();
    let answers = dir.join("answers.json");
    std::fs::write(&answers, r#"{"R": "F*cot(theta)/2", "dx_C/dtheta": -1}"#).unwrap();
    let (code, out, err) = cli(&[
        "check",
        &cart(),
        "--exercise",
        &fixture("cart_exercise.json"),
        "--answers",
        answers.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("R: correct"), "{out}");
    assert!(out.contains("dx_C/dtheta: correct"), "{out}"); // −2 l sin 30° = −1 at l = 1
                                                            // bad input: exit 2
    std::fs::write(&answers, "{\"R\": ").unwrap();
    let (code, _, err) = cli(&["check", &cart(), "--answers", answers.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 1"), "{err}");
    let (code, _, err) = cli(&["check", &cart()]);
    assert_eq!(code, 2);
    assert!(err.contains("no answers given"), "{err}");
    let (code, _, err) = cli(&["check", &cart(), "--answer", "F/2"]);
    assert_eq!(code, 2);
    assert!(err.contains("NAME = ANSWER"), "{err}");
    // an exercise naming a quantity the problem does not have
    let ex = dir.join("ex.json");
    std::fs::write(&ex, r#"{"quantities": [{"name": "S"}]}"#).unwrap();
    let (code, _, err) = cli(&[
        "check",
        &cart(),
        "--exercise",
        ex.to_str().unwrap(),
        "--answer",
        "R = 1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("exercise.quantities[0].name"), "{err}");
    // wrong and invalid answers still exit 0: the check ran
    let (code, _, _) = cli(&["check", &cart(), "--answer", "R = 3", "--answer", "R = ("]);
    assert_eq!(code, 0);
}

#[test]
fn gradescope_results_json_field_by_field() {
    let (code, out, err) = cli(&[
        "check",
        &cart(),
        "--exercise",
        &fixture("cart_exercise.json"),
        "--format",
        "gradescope",
        "--answer",
        "R = F/(2*tan(theta))",
        "--answer",
        "dx_C/dtheta = -l*sin(theta)",
        "--answer",
        "Q_theta = oops(",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // https://gradescope-autograders.readthedocs.io/en/latest/specs/ : score, output, tests[]
    assert_eq!(v["score"].as_f64(), Some(4.0));
    assert!(v["output"].is_string());
    assert_eq!(v["visibility"], "visible");
    assert_eq!(v["stdout_visibility"], "hidden");
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 4);
    assert_eq!(tests[0]["name"], "R");
    assert_eq!(tests[0]["score"].as_f64(), Some(4.0));
    assert_eq!(tests[0]["max_score"].as_f64(), Some(4.0));
    assert_eq!(tests[0]["status"], "passed");
    // never "correct: correct: …"
    assert!(!tests[0]["output"]
        .as_str()
        .unwrap()
        .contains("correct: correct"));
    assert_eq!(tests[1]["name"], "dx_C/dtheta");
    assert_eq!(tests[1]["score"].as_f64(), Some(0.0));
    assert_eq!(tests[1]["max_score"].as_f64(), Some(1.0));
    assert_eq!(tests[1]["status"], "failed");
    assert!(tests[1]["output"]
        .as_str()
        .unwrap()
        .starts_with("incorrect"));
    // the counterexample is a test of its own, with the exercise's visibility (default visible)
    assert_eq!(tests[2]["name"], "dx_C/dtheta: counterexample");
    assert_eq!(tests[2]["visibility"], "visible");
    assert!(tests[2].get("score").is_none());
    assert_eq!(tests[3]["max_score"].as_f64(), Some(2.0));
    assert!(tests[3]["output"].as_str().unwrap().starts_with("invalid"));
    for t in tests {
        let keys: Vec<&str> = t.as_object().unwrap().keys().map(String::as_str).collect();
        for k in &keys {
            assert!(
                [
                    "name",
                    "score",
                    "max_score",
                    "status",
                    "output",
                    "visibility"
                ]
                .contains(k),
                "unexpected field {k}"
            );
        }
    }
}

#[test]
fn prairielearn_results_json_field_by_field() {
    let args = |q: &str| {
        vec![
            "check".to_string(),
            cart(),
            "--exercise".into(),
            fixture("cart_exercise.json"),
            "--format".into(),
            "prairielearn".into(),
            "--answer".into(),
            "R = F/(2*tan(theta))".into(),
            "--answer".into(),
            "dx_C/dtheta = -2*l*sin(theta)".into(),
            "--answer".into(),
            format!("Q_theta = {q}"),
        ]
    };
    let run = |q: &str| {
        let a = args(q);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let (code, out, err) = cli(&a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    // https://prairielearn.readthedocs.io/en/latest/externalGrading/ : gradable, score in [0, 1], tests[]
    let v = run("F*l*cos(theta)");
    assert_eq!(v["gradable"], true);
    assert_eq!(v["succeeded"], true);
    let score = v["score"].as_f64().unwrap();
    assert!((score - 5.0 / 7.0).abs() < 1e-12, "score {score}");
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 3);
    assert_eq!(tests[0]["name"], "R");
    assert_eq!(tests[0]["points"].as_f64(), Some(4.0));
    assert_eq!(tests[0]["max_points"].as_f64(), Some(4.0));
    assert!(tests[0]["message"].is_string());
    assert_eq!(tests[2]["points"].as_f64(), Some(0.0));
    assert_eq!(tests[2]["max_points"].as_f64(), Some(2.0));
    // an invalid answer: not gradable
    let v = run("(");
    assert_eq!(v["gradable"], false);
    assert!(v["message"].as_str().unwrap().contains("Q_theta"));
}

#[test]
fn batch_grading_of_a_fixture() {
    let (code, out, err) = cli(&[
        "check",
        &cart(),
        "--exercise",
        &fixture("cart_exercise.json"),
        "--submissions",
        &fixture("submissions.jsonl"),
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 7, "{out}"); // 6 non-empty lines + summary
    let by = |id: &str| lines.iter().find(|l| l["id"] == id).unwrap().clone();
    assert_eq!(by("alice")["score"].as_f64(), Some(7.0));
    assert_eq!(by("erin")["score"].as_f64(), Some(7.0));
    assert_eq!(by("bob")["score"].as_f64(), Some(0.0));
    let bob = by("bob");
    let bob_r = bob["answers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == "R")
        .unwrap()
        .clone();
    assert!(
        bob_r["feedback"].as_str().unwrap().contains("twice"),
        "{bob_r}"
    );
    let carol = by("carol");
    let verdicts: Vec<&str> = carol["answers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["verdict"].as_str().unwrap())
        .collect();
    assert_eq!(verdicts, vec!["invalid", "invalid", "incorrect"]); // R, dx_C (phi), Q missing
    assert_eq!(by("dave")["score"].as_f64(), Some(4.0)); // 86.6 within 0.1 %
    let bad = lines.iter().find(|l| l.get("error").is_some()).unwrap();
    assert_eq!(bad["line"], 5);
    let s = &lines.last().unwrap()["summary"];
    assert_eq!(s["submissions"], 6);
    assert_eq!(s["graded"], 5);
    assert_eq!(s["quantities"]["R"]["correct"], 3);
    assert_eq!(s["quantities"]["R"]["incorrect"], 1);
    assert_eq!(s["quantities"]["R"]["invalid"], 1);
    assert!(s["draws"]["used"].as_u64().unwrap() >= 24);
}

#[test]
fn the_exercise_can_be_a_section_of_the_problem_file() {
    let text = std::fs::read_to_string(cart()).unwrap().replace(
        r#""unknowns": ["R"]"#,
        r#""unknowns": ["R"],
  "exercise": { "quantities": [ { "name": "R", "points": 3, "tolerance": { "absolute": 1 } }, { "name": "V", "points": 2 } ], "draws": 30 }"#,
    );
    let dir = common::Scratch::new("ex");
    let file = dir.file("cart.json", text);
    let (code, out, err) = cli(&[
        "check",
        file.to_str().unwrap(),
        "--answer",
        "R = 86",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["answers"][0]["name"], "R");
    assert_eq!(v["answers"][0]["verdict"], "correct"); // within ±1
    assert_eq!(v["answers"][0]["max_score"], 3.0);
    assert_eq!(v["answers"][1]["name"], "V");
    assert_eq!(v["answers"][1]["feedback"], "no answer given");
    assert_eq!(v["max_score"], 5.0);
    // a number needs no draws: none were solved
    assert_eq!(v["draws"]["used"], 0);
    let (code, out, err) = cli(&[
        "check",
        file.to_str().unwrap(),
        "--answer",
        "R = F/(2*tan(theta))",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["draws"]["used"], 30);
}

#[test]
fn batch_grading_honours_the_format() {
    let base = [
        "check",
        &cart(),
        "--exercise",
        &fixture("cart_exercise.json"),
        "--submissions",
        &fixture("submissions.jsonl"),
        "--format",
    ];
    // Gradescope and PrairieLearn: each graded line holds that platform's results.json
    for (format, score_key) in [("gradescope", "score"), ("prairielearn", "score")] {
        let mut args = base.to_vec();
        args.push(format);
        let (code, out, err) = cli(&args);
        assert_eq!(code, 0, "{err}");
        let lines: Vec<serde_json::Value> = out
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let alice = lines.iter().find(|l| l["id"] == "alice").unwrap();
        let score = alice["results"][score_key].as_f64().unwrap();
        // alice has every answer right: 7 points, PrairieLearn's score is the fraction
        let want = if format == "gradescope" { 7.0 } else { 1.0 };
        assert_eq!(score, want, "{format}: {alice}");
        assert!(lines.last().unwrap().get("summary").is_some());
    }
    let mut args = base.to_vec();
    args.push("text");
    let (code, out, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("== alice"), "{out}");
    assert!(
        out.contains("6 submissions, 5 graded, 1 not graded"),
        "{out}"
    );
    assert!(out.contains("not graded:"), "{out}");
}

#[test]
fn batch_grading_in_the_library_bounds_each_line() {
    let p = common::problem("tethered_cart.json");
    let c = Checker::new(&p, None).unwrap();
    let huge = format!(
        "{{\"id\": \"mallory\", \"answers\": {{\"R\": \"{}\"}}}}",
        "1+".repeat(virtwork::check::MAX_SUBMISSION_LINE)
    );
    let input = format!(
        "{{\"id\": \"ann\", \"answers\": {{\"R\": \"F/(2*tan(theta))\"}}}}\n\n{huge}\nnot json\n"
    );
    let b = virtwork::check::grade_batch(&c, input.as_bytes(), "subs.jsonl").unwrap();
    assert_eq!(b.lines.len(), 3);
    assert_eq!(b.lines[0].result.as_ref().unwrap().score, 1.0);
    let long = b.lines[1].result.as_ref().unwrap_err();
    assert!(
        long.contains("subs.jsonl: line 3") && long.contains("longer than"),
        "{long}"
    );
    let bad = b.lines[2].result.as_ref().unwrap_err();
    assert!(bad.contains("line 4: not a submission"), "{bad}");
    assert_eq!(b.summary.graded, 1);
    assert_eq!(b.summary.quantities["R"].correct, 1);
}
