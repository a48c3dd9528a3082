//! The checker, trusted (issue 12): no false verdicts, no way to pass without the right
//! answer, feedback that is true, hostile input bounded, and the CLI's batch contracts.

mod common;
use std::process::Command;
use virtwork::check::{Checker, Submission, Verdict, NUMBER_TOL};
use virtwork::format::{Exercise, Quantity};

fn checker(name: &str) -> Checker {
    Checker::new(&common::problem(name), None).unwrap()
}

fn fixture_checker(name: &str) -> Checker {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let p = virtwork::Problem::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    Checker::new(&p, None).unwrap()
}

fn grade(c: &Checker, name: &str, answer: &str) -> virtwork::check::AnswerResult {
    c.check_one(name, answer, 1.0, NUMBER_TOL)
}

#[track_caller]
fn verdict(c: &Checker, name: &str, answer: &str, want: Verdict, fragment: &str) -> String {
    let r = grade(c, name, answer);
    assert_eq!(r.verdict, want, "{name} = {answer}: {}", r.feedback);
    assert!(
        r.feedback.contains(fragment),
        "{name} = {answer}: expected {fragment:?} in {:?}",
        r.feedback
    );
    r.feedback
}

// ---- false verdicts ----

#[test]
fn a_right_q_and_v_where_q_vanishes_at_the_equilibrium() {
    // four-bar, diagonal spring from the crank's tip B to the rocker's pivot D, weight on the
    // crank: |BD| = sqrt(d² + a² − 2 a d cos θ), V = m g a/2 sin θ + k/2 (|BD| − L0)²
    let c = fixture_checker("four_bar_spring.json");
    let s = "sqrt(d^2 + a^2 - 2*a*d*cos(theta))";
    verdict(
        &c,
        "Q_theta",
        &format!("-m*g*a/2*cos(theta) - k*({s} - L0)*a*d*sin(theta)/{s}"),
        Verdict::Correct,
        "",
    );
    verdict(
        &c,
        "V",
        &format!("m*g*a/2*sin(theta) + k/2*({s} - L0)^2"),
        Verdict::Correct,
        "",
    );
    verdict(
        &c,
        "V",
        &format!("m*g*a*sin(theta) + k/2*({s} - L0)^2"),
        Verdict::Incorrect,
        "−∂V/∂q",
    );
}

#[test]
fn steps_may_use_the_coordinate_when_it_is_the_unknown() {
    let c = checker("rod_pivot.json");
    verdict(&c, "dx_P/dtheta", "l*cos(theta)", Verdict::Correct, "");
    verdict(&c, "dy_P/dtheta", "l*sin(theta)", Verdict::Correct, "");
    verdict(
        &c,
        "dx_P/dtheta",
        "l*sin(theta)",
        Verdict::Incorrect,
        "not right",
    );
    let c = checker("bead_on_wire.json");
    verdict(&c, "dy_P/dx", "2*c*x", Verdict::Correct, "");
    verdict(&c, "dy_bead/dx", "2*c*x", Verdict::Correct, ""); // a body's name: its origin
}

#[test]
fn equivalent_equations_whatever_their_factor() {
    let c = checker("tethered_cart.json");
    for e in [
        "tan(theta) = F/(2*R)",
        "F/R = 2*tan(theta)",
        "theta = atan(F/(2*R))",
        "cot(theta) = 2*R/F",
        "F*l*cos(theta) = 2*R*l*sin(theta)",
    ] {
        verdict(&c, "equilibrium", e, Verdict::Correct, "");
    }
    verdict(
        &c,
        "equilibrium",
        "R = R",
        Verdict::Incorrect,
        "determines nothing",
    );
    verdict(
        &c,
        "equilibrium",
        "(R - F/(2*tan(theta)))^2 = 0",
        Verdict::Incorrect,
        "derivative in the unknown vanishes",
    );
    verdict(
        &c,
        "equilibrium",
        "tan(theta) = F/R",
        Verdict::Incorrect,
        "does not hold",
    );
    // two coordinates: the other coordinate's equation mixed in is not the equation of theta2
    let c = checker("two_bar_pendulum.json");
    verdict(
        &c,
        "equilibrium_theta2",
        "tan(theta2) = 2*P/W",
        Verdict::Correct,
        "",
    );
    verdict(
        &c,
        "equilibrium_theta2",
        "tan(theta2) - 2*P/W + tan(theta1) - 2*P/(3*W) = 0",
        Verdict::Incorrect,
        "mixes in another coordinate's equation",
    );
}

#[test]
fn a_bare_body_name_is_its_origin() {
    let c = checker("tethered_cart.json");
    verdict(&c, "dy_cart/dtheta", "0", Verdict::Correct, "");
    verdict(
        &c,
        "dx_cart/dtheta",
        "-2*l*sin(theta)",
        Verdict::Correct,
        "",
    );
}

#[test]
fn the_other_equilibrium_is_named_with_its_stability() {
    // rod on a pivot: tan θ = 2P/W hanging (stable); θ + π upright (unstable)
    let c = checker("rod_pivot.json");
    verdict(
        &c,
        "theta",
        "atan(2*P/W) + pi",
        Verdict::Incorrect,
        "an equilibrium too (at every draw shown), but an unstable one",
    );
    verdict(&c, "theta", "3.927", Verdict::Incorrect, "an unstable one");
    verdict(
        &c,
        "theta",
        "atan(2*P/W) - 2*pi",
        Verdict::Incorrect,
        "1 full turn(s)",
    );
}

// ---- ways to pass without the right answer ----

#[test]
fn extra_answers_score_nothing_and_keep_the_submission_gradable() {
    let p = common::problem("tethered_cart.json");
    let ex = Exercise {
        quantities: vec![Quantity {
            name: "R".into(),
            points: Some(4.0),
            tolerance: None,
            input: None,
        }],
        ..Default::default()
    };
    let c = Checker::new(&p, Some(&ex)).unwrap();
    let mut pairs = vec![("R".to_string(), "F".to_string())];
    for i in 0..9 {
        pairs.push((format!("dx_O/dtheta{}", " ".repeat(i)), "0".to_string()));
    }
    pairs.push(("r".to_string(), "F/(2*tan(theta))".to_string()));
    pairs.push(("Q_theta".to_string(), "(".to_string()));
    let r = c.check_submission(&Submission::from_pairs(pairs));
    assert_eq!(r.score, 0.0);
    assert_eq!(r.max_score, 4.0);
    assert_eq!(r.answers.len(), 1);
    assert_eq!(r.extra.len(), 11);
    assert!(r
        .extra
        .iter()
        .all(|e| e.feedback.contains("not part of this exercise")));
    let lower = r.extra.iter().find(|e| e.name == "r").unwrap();
    assert!(
        lower.feedback.contains("did you mean \"R\"?"),
        "{}",
        lower.feedback
    );
    let gs = virtwork::check::gradescope(&r, c.gradescope_options());
    assert_eq!(gs["score"].as_f64(), Some(0.0));
    let pl = virtwork::check::prairielearn(&r);
    assert_eq!(pl["score"].as_f64(), Some(0.0));
    assert_eq!(pl["gradable"], true); // R = F is wrong, not invalid; the extras do not count
}

#[test]
fn an_invalid_extra_does_not_make_the_submission_ungradable() {
    let c = checker("tethered_cart.json");
    let r = c.check_submission(&Submission::from_pairs([
        ("R".to_string(), "F/(2*tan(theta))".to_string()),
        ("Q_theta".to_string(), "(".to_string()),
    ]));
    let pl = virtwork::check::prairielearn(&r);
    assert_eq!(pl["gradable"], true, "{pl}");
    assert_eq!(pl["score"].as_f64(), Some(1.0));
}

/// Parameters of a counterexample as the slots of a formula: (name, value in radians for
/// angles given in degrees).
fn bump_at(ce: &virtwork::check::Counterexample, degrees: &[&str]) -> String {
    let terms: Vec<String> = ce
        .parameters
        .iter()
        .map(|(k, v)| {
            let v = if degrees.contains(&k.as_str()) {
                v.to_radians()
            } else {
                *v
            };
            format!("({k}/{v:.9e}-1)^2")
        })
        .collect();
    format!("exp(-1e6*({}))", terms.join(" + "))
}

#[test]
fn a_sum_of_bumps_at_every_counterexample_shown_never_passes() {
    // the attack of the issue: read each counterexample, patch the formula there, resubmit
    let c = checker("tethered_cart.json");
    let mut formula = "F/tan(theta)".to_string();
    let mut shown = Vec::new();
    for round in 0..30 {
        let r = grade(&c, "R", &formula);
        assert_ne!(
            r.verdict,
            Verdict::Correct,
            "passed after {round} rounds: {formula}"
        );
        let Some(ce) = r.counterexample else {
            // every draw shown is patched: still wrong where it is graded, and told so
            assert!(
                r.feedback.contains("though it agrees at the draws shown"),
                "{}",
                r.feedback
            );
            assert!(round >= 20, "round {round}");
            return;
        };
        assert!(
            !shown.contains(&format!("{:?}", ce.parameters)),
            "a point shown twice"
        );
        shown.push(format!("{:?}", ce.parameters));
        formula = format!(
            "{formula}+({:.9e})*{}",
            ce.expected - ce.got,
            bump_at(&ce, &["theta"])
        );
    }
    panic!("counterexamples never ran out");
}

#[test]
fn formulas_are_graded_at_the_file_point_and_the_corners() {
    let c = checker("tethered_cart.json");
    // twice the right value at θ = 30° only
    verdict(
        &c,
        "R",
        "F/(2*tan(theta))*(1 + 1/(1 + 1e12*(theta - pi/6)^2))",
        Verdict::Incorrect,
        "at the file's own parameters",
    );
    // wrong at one corner of the ranges only (F = 1000, l = 10, θ = 85°)
    verdict(
        &c,
        "R",
        "F/(2*tan(theta))*(1 + exp(-1e4*((F - 1000)^2/1e6 + (l - 10)^2/100 + (theta - 85*pi/180)^2)))",
        Verdict::Incorrect,
        "at a corner of the parameters' ranges",
    );
}

#[test]
fn a_secret_changes_the_graded_draws_not_the_verdicts() {
    let p = common::problem("tethered_cart.json");
    let plain = Checker::new(&p, None).unwrap();
    let secret = Checker::new(&p, None)
        .unwrap()
        .with_secret(b"course secret 2026");
    for c in [&plain, &secret] {
        verdict(c, "R", "F/(2*tan(theta))", Verdict::Correct, "");
        verdict(c, "R", "F/tan(theta)", Verdict::Incorrect, "twice");
    }
    // the shown draws do not depend on the secret (they are shown anyway), the graded ones do:
    // a formula wrong only near one graded-looking point is judged at other points with it
    let a = grade(&plain, "R", "F/tan(theta)").counterexample.unwrap();
    let b = grade(&secret, "R", "F/tan(theta)").counterexample.unwrap();
    assert_eq!(format!("{:?}", a.parameters), format!("{:?}", b.parameters));
}

// ---- feedback that is true ----

#[test]
fn degrees_feedback_the_right_way_round_and_only_where_it_applies() {
    let c = checker("tethered_cart.json");
    verdict(
        &c,
        "R",
        "F/(2*tan(theta*180/pi))",
        Verdict::Incorrect,
        "converts the angles to degrees",
    );
    verdict(
        &c,
        "R",
        "F/(2*tan(theta*pi/180))",
        Verdict::Incorrect,
        "converts the angles from degrees",
    );
    // hanging bar: R = F l / a does not depend on theta
    let c = checker("hanging_bar.json");
    for a in ["F*l/a*(1+theta^4)", "F*l/a*cos(theta^2)"] {
        let fb = verdict(
            &c,
            "R",
            a,
            Verdict::Incorrect,
            "depends on theta, but the right answer does not",
        );
        assert!(!fb.contains("degree"), "{fb}");
    }
}

#[test]
fn grows_and_falls_are_true_statements() {
    let c = checker("two_bar_pendulum.json");
    // negative values: no grows/falls clause that contradicts the derivative
    let fb = verdict(
        &c,
        "theta2",
        "atan(2*P/W) - 2*pi",
        Verdict::Incorrect,
        "full turn",
    );
    assert!(!fb.contains("grows") && !fb.contains("falls"), "{fb}");
    // slider-crank: P depends on L, so no "should not depend on L"
    let c = checker("slider_crank.json");
    for a in ["M/(r*sin(theta))", "M/(L*sin(theta))", "M*L/(r*sin(theta))"] {
        let fb = verdict(&c, "P", a, Verdict::Incorrect, "");
        assert!(!fb.contains("should not depend on L"), "{a}: {fb}");
    }
    // a missing division is said as one
    let c = checker("hanging_bar.json");
    verdict(
        &c,
        "R",
        "F*l",
        Verdict::Incorrect,
        "missing the division by a: divide by a",
    );
    verdict(
        &c,
        "R",
        "F*l/a^2",
        Verdict::Incorrect,
        "divides by a once too often",
    );
}

#[test]
fn a_zero_answer_is_named_as_leaving_out_a_load() {
    let c = checker("bead_on_wire.json");
    verdict(
        &c,
        "x",
        "0*P",
        Verdict::Incorrect,
        "you leave out the work of P",
    );
    verdict(
        &c,
        "x",
        "0",
        Verdict::Incorrect,
        "you leave out the work of P",
    );
    let c = checker("two_bar_pendulum.json");
    verdict(
        &c,
        "theta1",
        "0",
        Verdict::Incorrect,
        "you leave out the work of P",
    );
    verdict(
        &c,
        "theta1",
        "0*P",
        Verdict::Incorrect,
        "you leave out the work of P",
    );
}

#[test]
fn counterexamples_in_the_files_units() {
    let c = checker("tethered_cart.json");
    let r = grade(&c, "R", "F/tan(theta)");
    let ce = r.counterexample.unwrap();
    let theta = ce.parameters["theta"];
    assert!(
        (5.0..=85.0).contains(&theta),
        "theta {theta} is not in degrees"
    );
    assert!(
        r.feedback
            .contains(&format!("theta = {}°", virtwork::report::fmt_num(theta))),
        "{}",
        r.feedback
    );
    assert!(!r.feedback.starts_with("correct"));
}

// ---- hostile input ----

#[test]
fn a_submission_is_bounded() {
    let c = checker("tethered_cart.json");
    use virtwork::check::limits::{MAX_ANSWERS, MAX_ANSWER_LEN};
    // more answers than are read: counted, said, not echoed
    let pairs: Vec<(String, String)> = (0..MAX_ANSWERS + 50)
        .map(|i| (format!("a{i}"), "1".into()))
        .collect();
    let r = c.check_submission(&Submission::from_pairs(pairs));
    assert_eq!(r.extra.len(), MAX_ANSWERS);
    assert!(
        r.notes[0].contains("150 answers were given; the first 100 were read"),
        "{:?}",
        r.notes
    );
    // a long answer
    let long = format!("F{}", "+F".repeat(MAX_ANSWER_LEN));
    verdict_sub(&c, &long, "at most 1000 are graded");
    // a name answered twice
    let r = c.check_submission(
        &Submission::from_json(r#"{"R": "1", "R": "F/(2*tan(theta))"}"#, "x").unwrap(),
    );
    assert_eq!(r.answers[0].verdict, Verdict::Invalid);
    assert!(
        r.answers[0].feedback.contains("answered 2 times"),
        "{}",
        r.answers[0].feedback
    );
    // control characters never come back raw
    let r = c.check_submission(&Submission::from_pairs([(
        "R\u{1b}[2J".to_string(),
        "\u{1b}]0;x\u{7}".to_string(),
    )]));
    let text = virtwork::check::text(&r);
    assert!(
        !text.contains('\u{1b}') && !text.contains('\u{7}'),
        "{text:?}"
    );
    assert!(text.contains("R\\u{1b}[2J"), "{text}");
}

fn verdict_sub(c: &Checker, answer: &str, fragment: &str) {
    let r = c.check_submission(&Submission::from_pairs([(
        "R".to_string(),
        answer.to_string(),
    )]));
    assert_eq!(r.answers[0].verdict, Verdict::Invalid);
    assert!(
        r.answers[0].feedback.contains(fragment),
        "{}",
        r.answers[0].feedback
    );
    assert!(r.answers[0].answer.chars().count() <= virtwork::check::limits::MAX_ANSWER_ECHO + 1);
}

fn cli(args: &[&str], stdin: Option<&[u8]>) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_virtwork"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(bytes) = stdin {
        child.stdin.take().unwrap().write_all(bytes).unwrap();
    }
    drop(child.stdin.take());
    let o = child.wait_with_output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn cart() -> String {
    format!("{}/problems/tethered_cart.json", env!("CARGO_MANIFEST_DIR"))
}

/// Writes a file into `dir` and returns its path as a string for the command line.
fn temp(dir: &common::Scratch, name: &str, bytes: &[u8]) -> String {
    dir.file(name, bytes).to_string_lossy().into_owned()
}

#[test]
fn a_batch_grades_every_line_it_can_in_input_order() {
    // a BOM on line 1, invalid UTF-8 on line 2, then 300 good lines (graded on every core)
    let mut input = b"\xef\xbb\xbf{\"id\": \"first\", \"answers\": {\"R\": \"86.6\"}}\n".to_vec();
    input.extend_from_slice(b"{\"id\": \"bad\", \"answers\": {\"R\": \"\xff\"}}\n");
    // extra names score nothing and stay out of the summary (keyed by the exercise's quantities)
    input.extend_from_slice(
        b"{\"id\": \"x\", \"answers\": {\"R\": \"1\", \"mallory\\u001b\": \"1\"}}\n",
    );
    for i in 0..300 {
        input.extend_from_slice(
            format!("{{\"id\": {i}, \"answers\": {{\"R\": \"F/(2*tan(theta))\"}}}}\n").as_bytes(),
        );
    }
    let (code, out, err) = cli(&["check", &cart(), "--submissions", "-"], Some(&input));
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 304);
    assert_eq!(lines[0]["id"], "first");
    assert_eq!(lines[0]["score"], 1.0);
    assert!(
        lines[1]["error"].as_str().unwrap().contains("not UTF-8"),
        "{}",
        lines[1]
    );
    assert_eq!(lines[2]["score"], 0.0);
    assert_eq!(lines[2]["extra"][0]["name"], "mallory\\u{1b}");
    for (i, l) in lines[3..303].iter().enumerate() {
        assert_eq!(l["id"], i as u64);
        assert_eq!(l["score"], 1.0);
    }
    let summary = &lines[303]["summary"];
    assert_eq!(summary["graded"], 302);
    assert_eq!(summary["not_graded"], 1);
    assert_eq!(summary["extra_answers"], 1);
    let keys: Vec<&String> = summary["quantities"].as_object().unwrap().keys().collect();
    assert_eq!(keys, ["R"]);
}

#[test]
fn a_csv_gradebook() {
    let dir = common::Scratch::new("integrity-csv");
    let subs = temp(
        &dir,
        "gradebook.jsonl",
        b"{\"id\": \"ann\", \"answers\": {\"R\": \"F/(2*tan(theta))\", \"dx_C/dtheta\": \"-2*l*sin(theta)\"}}\n{\"id\": \"=cmd()\", \"answers\": {\"R\": \"1\"}}\nnot json\n",
    );
    let ex = format!(
        "{}/tests/fixtures/cart_exercise.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let (code, out, err) = cli(
        &[
            "check",
            &cart(),
            "--exercise",
            &ex,
            "--submissions",
            &subs,
            "--csv",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(rows[0], "id,score,max_score,R,dx_C/dtheta,Q_theta,error");
    assert_eq!(rows[1], "ann,5,7,4,1,0,");
    // a spreadsheet formula in an id is defused
    assert!(rows[2].starts_with("'=cmd()"), "{}", rows[2]);
    assert!(rows[3].starts_with("line 3,,,,,,"), "{}", rows[3]);
}

#[test]
fn cli_conflicts_and_file_limits() {
    let (code, _, err) = cli(
        &["check", &cart(), "--answer", "R = 1", "--answers", "x.json"],
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
    let (code, _, err) = cli(
        &[
            "check",
            &cart(),
            "--answer",
            "R = 1",
            "--json",
            "--format",
            "text",
        ],
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
    // an answers file over 1 MiB: said so, no hint about problem files
    let dir = common::Scratch::new("integrity-limits");
    let big = temp(&dir, "big.json", &vec![b' '; 2 << 20]);
    let (code, _, err) = cli(&["check", &cart(), "--answers", &big], None);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("larger than 1048576 bytes") && !err.contains("problem file"),
        "{err}"
    );
    // byte-order marks are not errors: problem file, answers file
    let problem = std::fs::read(cart()).unwrap();
    let bom_problem = temp(
        &dir,
        "bom.json",
        &[b"\xef\xbb\xbf".as_slice(), &problem].concat(),
    );
    let bom_answers = temp(
        &dir,
        "bom-answers.json",
        b"\xef\xbb\xbf{\"R\": \"F/(2*tan(theta))\"}",
    );
    let (code, out, err) = cli(&["check", &bom_problem, "--answers", &bom_answers], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("R: correct"), "{out}");
    // duplicate keys in an answers file: that answer is invalid
    let dup = temp(&dir, "dup.json", br#"{"R": "1", "R": "F/(2*tan(theta))"}"#);
    let (code, out, _) = cli(&["check", &cart(), "--answers", &dup], None);
    assert_eq!(code, 0);
    assert!(
        out.contains("R: invalid") && out.contains("answered 2 times"),
        "{out}"
    );
}

#[test]
fn a_number_solves_no_draws() {
    // the 20-link chain of the issue: a number is compared at the file's point only
    let c = checker("tethered_cart.json");
    let r = c.check_submission(&Submission::from_pairs([(
        "R".to_string(),
        "86.6".to_string(),
    )]));
    assert_eq!(r.answers[0].verdict, Verdict::Correct);
    assert_eq!(r.draws.used, 0);
    assert_eq!(c.draw_info().used, 0);
}

#[test]
fn every_draw_is_on_the_branch_the_file_selects() {
    // the guess 170° selects the upright (unstable) equilibrium θ = atan(2P/W) + π; solved from
    // that guess at far draws, Newton lands on the hanging one at some of them: by continuation
    // from the file's solution every draw stays upright, and the right formula is right
    let c = fixture_checker("rod_upright.json");
    verdict(
        &c,
        "theta",
        "atan(2*P/W) + pi",
        Verdict::Correct,
        "135 random parameter draws",
    );
    verdict(
        &c,
        "theta",
        "atan(2*P/W)",
        Verdict::Incorrect,
        "the stable one; the exercise asks for the unstable equilibrium its guess selects",
    );
}
