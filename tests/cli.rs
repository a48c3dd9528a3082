//! The `virtwork` binary as a user runs it: reports, JSON, overrides, standard input, exit
//! codes, and a clear message for every kind of bad input.

mod common;
use std::io::Write;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_virtwork");

fn problems(name: &str) -> String {
    format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn read(name: &str) -> String {
    std::fs::read_to_string(problems(name)).unwrap()
}

struct Out {
    code: i32,
    stdout: String,
    stderr: String,
}

fn run(args: &[&str], stdin: Option<&str>) -> Out {
    let mut cmd = Command::new(BIN);
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let mut child = cmd.spawn().expect("run virtwork");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
    }
    let out = child.wait_with_output().unwrap();
    Out {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `solve -` on `text` and expects exit 2 with every fragment in the message.
#[track_caller]
fn bad(text: &str, fragments: &[&str]) {
    let o = run(&["solve", "-"], Some(text));
    assert_eq!(
        o.code, 2,
        "expected exit 2; stderr:\n{}\nstdout:\n{}",
        o.stderr, o.stdout
    );
    assert!(
        o.stdout.is_empty(),
        "nothing may be written on bad input: {}",
        o.stdout
    );
    for f in fragments {
        assert!(o.stderr.contains(f), "expected {f:?} in:\n{}", o.stderr);
    }
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
}

#[test]
fn every_bundled_problem_solves_from_the_cli() {
    for &name in common::BUNDLED {
        let o = run(&["solve", &problems(name)], None);
        assert_eq!(o.code, 0, "{name}: {}", o.stderr);
        for section in [
            "Unknowns",
            "Virtual work",
            "Solver",
            "Newton–Euler cross-check: agrees",
        ] {
            assert!(
                o.stdout.contains(section),
                "{name}: no {section:?} in\n{}",
                o.stdout
            );
        }
    }
}

#[test]
fn text_report_of_the_tethered_cart() {
    let o = run(&["solve", &problems("tethered_cart.json")], None);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains("R = 86.60254038"), "{}", o.stdout);
    // the student's table: δy_B = l cos θ = 0.866, δx_C = −2 l sin θ · ½... per unit δθ
    assert!(o.stdout.contains("0.8660254038"), "{}", o.stdout);
    // OB and BC are members (OB is loaded at its pin B only): each pushes with F / (2 sin θ)
    // = 100 at θ = 30°
    assert!(
        o.stdout.contains("members (axial force, tension positive)"),
        "{}",
        o.stdout
    );
    let member = |n: &str| {
        o.stdout
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{n} ")) && l.contains("bar"))
            .unwrap_or_default()
            .to_string()
    };
    assert!(
        member("BC").contains("-100") && member("BC").contains("compression"),
        "{}",
        o.stdout
    );
    assert!(
        member("OB").contains("-100") && member("OB").contains("compression"),
        "{}",
        o.stdout
    );
}

#[test]
fn json_output_has_the_promised_objects() {
    let o = run(&["solve", &problems("tethered_cart.json"), "--json"], None);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let r = v["unknowns"]["R"].as_f64().unwrap();
    assert!((r - 86.60254037844388).abs() < 1e-9 * r);
    assert!((v["coordinates"]["theta"].as_f64().unwrap() - 30f64.to_radians()).abs() < 1e-15);
    let q = &v["generalized_forces"]["theta"];
    assert!((q["terms"]["F"].as_f64().unwrap() + 86.60254037844388).abs() < 1e-9);
    assert_eq!(v["cross_check"]["agrees"], serde_json::Value::Bool(true));
    assert!(
        v["cross_check"]["max_relative_discrepancy"]
            .as_f64()
            .unwrap()
            < 1e-12
    );
    assert!(v["cross_check"]["reactions"]["O"]["fx"].is_number());
    assert!(v["cross_check"]["bodies"]["OB"]["relative"].is_number());
}

#[test]
fn the_sparse_engine_reports_its_error_estimate_and_the_dense_path_none() {
    // the cart-pendulum by the sparse engine: Newton in maximal coordinates estimates its
    // error by its last factorization (the JSON key, the text report's words)
    let text =
        read("cart_pendulum.json").replacen('{', r#"{"settings": {"engine": "maximal"},"#, 1);
    let o = run(&["solve", "-", "--json"], Some(&text));
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let e = v["solver"]["error_estimate"].as_f64().expect("an estimate");
    assert!(e < 1e-12, "estimate {e:e}");
    let o = run(&["solve", "-"], Some(&text));
    assert!(o.stdout.contains("estimated error"), "{}", o.stdout);
    // the dense path reports the condition number instead: the key is absent
    let o = run(&["solve", &problems("cart_pendulum.json"), "--json"], None);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert!(
        v["solver"].get("error_estimate").is_none(),
        "{}",
        v["solver"]
    );
    assert!(v["solver"]["condition_number"].as_f64().unwrap() > 0.0);
}

#[test]
fn set_overrides_a_parameter_with_an_expression() {
    let o = run(
        &[
            "solve",
            &problems("tethered_cart.json"),
            "--json",
            "--set",
            "theta=45 deg",
            "--set",
            "F=2*50",
        ],
        None,
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let r = v["unknowns"]["R"].as_f64().unwrap();
    assert!((r - 50.0).abs() < 1e-9 * 50.0, "R = {r}");
}

#[test]
fn reads_standard_input() {
    let o = run(&["solve", "-", "--json"], Some(&read("hanging_bar.json")));
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert!((v["unknowns"]["R"].as_f64().unwrap() - 400.0).abs() < 1e-9);
}

#[test]
fn help_on_every_subcommand() {
    for args in [
        vec!["--help"],
        vec!["solve", "--help"],
        vec!["schema", "--help"],
    ] {
        let o = run(&args, None);
        assert_eq!(o.code, 0);
        assert!(o.stdout.contains("Usage"), "{}", o.stdout);
    }
}

#[test]
fn schema_is_json_schema_of_the_format() {
    let o = run(&["schema"], None);
    assert_eq!(o.code, 0);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert!(v["$schema"].as_str().unwrap().contains("json-schema.org"));
    for field in [
        "parameters",
        "bodies",
        "joints",
        "loads",
        "coordinates",
        "unknowns",
    ] {
        assert!(
            v["properties"][field].is_object(),
            "no {field} in the schema"
        );
    }
}

#[test]
fn reaction_by_released_constraint() {
    let o = run(
        &["solve", &problems("hanging_bar.json"), "--reaction", "O"],
        None,
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains("Reaction at O"), "{}", o.stdout);
    assert!(
        o.stdout.contains("y: virtual work -300, Newton–Euler -300"),
        "{}",
        o.stdout
    );
    let o = run(
        &["solve", &problems("hanging_bar.json"), "--reaction", "Q"],
        None,
    );
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("unknown joint \"Q\"") && o.stderr.contains("joints are \"O\""),
        "{}",
        o.stderr
    );
}

#[test]
fn reactions_to_report_may_be_named_in_the_file() {
    let bar = read("hanging_bar.json").replace(
        r#""unknowns": ["R"]"#,
        r#""unknowns": ["R"], "settings": { "reactions": ["O"] }"#,
    );
    let o = run(&["solve", "-"], Some(&bar));
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        o.stdout.contains("y: virtual work -300, Newton–Euler -300"),
        "{}",
        o.stdout
    );
    let bad = read("hanging_bar.json").replace(
        r#""unknowns": ["R"]"#,
        r#""unknowns": ["R"], "settings": { "reactions": ["P"] }"#,
    );
    let o = run(&["solve", "-"], Some(&bad));
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("unknown joint \"P\""), "{}", o.stderr);
}

#[test]
fn toggle_position_is_refused_not_answered_with_a_huge_number() {
    let o = run(
        &["solve", &problems("tethered_cart.json"), "--set", "theta=0"],
        None,
    );
    assert_eq!(o.code, 1, "{}{}", o.stdout, o.stderr);
    assert!(o.stderr.contains("toggle"), "{}", o.stderr);
    assert!(o.stdout.is_empty());
    // near it: answered, with a warning and the condition number
    let o = run(
        &[
            "solve",
            &problems("tethered_cart.json"),
            "--set",
            "theta=1e-7",
        ],
        None,
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        o.stdout
            .contains("warning: near a singular position: condition number"),
        "{}",
        o.stdout
    );
}

#[test]
fn malformed_json_gives_line_and_column() {
    bad(
        "{\"bodies\": [\n  {\"name\": \"a\",, }\n]}",
        &["line 2, column", "malformed JSON"],
    );
    bad("{\"bodies\": [", &["malformed JSON", "EOF"]);
    bad("", &["malformed JSON"]);
    bad(
        &read("hanging_bar.json").replace("\"F\": { \"value\": 100", "\"F\": { \"value\": 1e999"),
        &["number out of range"],
    );
}

#[test]
fn missing_and_unknown_fields_name_their_path() {
    bad(
        r#"{"bodies": [{"name": "a", "type": "bar"}], "coordinates": []}"#,
        &["bodies[0]", "missing field `length`"],
    );
    bad(
        r#"{"bodies": [{"name": "a", "type": "bar", "length": 1, "colour": 2}], "coordinates": []}"#,
        &["bodies[0]", "unknown field `colour`"],
    );
    bad(
        r#"{"bodies": [{"name": "a", "type": "beam", "length": 1}], "coordinates": []}"#,
        &["bodies[0]", "unknown variant `beam`"],
    );
    bad(
        r#"{"bodies": [], "coordinates": [], "extra": 1}"#,
        &["unknown field `extra`"],
    );
}

#[test]
fn unknown_names_get_a_hint_with_the_names_that_exist() {
    let cart = read("tethered_cart.json");
    bad(
        &cart.replace("\"BC.start\"", "\"BD.start\""),
        &[
            "joints[1].points[1]",
            "unknown body \"BD\"",
            "bodies are \"OB\", \"BC\", \"cart\"",
        ],
    );
    bad(
        &cart.replace("\"OB.end\", \"BC.start\"", "\"OB.tip\", \"BC.start\""),
        &[
            "joints[1].points[0]",
            "no point \"tip\"",
            "\"start\", \"end\", \"center\"",
        ],
    );
    bad(
        &cart.replace("\"magnitude\": \"F\"", "\"magnitude\": \"G\""),
        &[
            "loads[0].magnitude",
            "unknown name 'G'",
            "the parameters are \"F\", \"l\", \"theta\"",
        ],
    );
    bad(
        &cart.replace("\"unknowns\": [\"R\"]", "\"unknowns\": [\"S\"]"),
        &[
            "unknowns[0]",
            "\"S\" is neither a coordinate, a load nor a joint",
        ],
    );
    let pend = read("cart_pendulum.json");
    bad(
        &pend.replace("\"joint\": \"hinge\"", "\"joint\": \"hing\""),
        &[
            "loads[2].joint",
            "unknown joint \"hing\"",
            "joints are \"rail\", \"hinge\"",
        ],
    );
}

#[test]
fn impossible_values_are_refused() {
    let cart = read("tethered_cart.json");
    bad(
        &cart.replace("\"length\": \"l\" }", "\"length\": \"l*0\" }"),
        &["bodies[0].length", "it must be positive"],
    );
    bad(
        &cart.replace("\"length\": \"l\" }", "\"length\": \"-l\" }"),
        &["bodies[0].length", "is -1"],
    );
    bad(
        &cart.replace("\"direction\": [0, -1]", "\"direction\": [0, 0]"),
        &["loads[0].direction", "zero vector"],
    );
    let pend = read("cart_pendulum.json");
    bad(
        &pend.replace("\"mass\": \"M\"", "\"mass\": \"-M\""),
        &["bodies[0].mass", "must not be negative"],
    );
}

#[test]
fn expressions_that_do_not_parse_or_are_undefined() {
    let cart = read("tethered_cart.json");
    bad(
        &cart.replace("\"magnitude\": \"F\"", "\"magnitude\": \"F*\""),
        &[
            "loads[0].magnitude",
            "position 3",
            "unexpected end of expression",
        ],
    );
    bad(
        &cart.replace("\"magnitude\": \"F\"", "\"magnitude\": \"F/(l-1)\""),
        &["loads[0].magnitude", "division by zero"],
    );
    bad(
        &cart.replace("\"value\": \"30 deg\"", "\"value\": \"sqrt(-1)\""),
        &["parameters.theta", "sqrt of a negative"],
    );
    bad(
        &cart.replace("\"magnitude\": \"F\"", "\"magnitude\": \"sin(F\""),
        &["expected ')'"],
    );
    let deep = format!("{}1{}", "(".repeat(500), ")".repeat(500));
    bad(
        &cart.replace(
            "\"magnitude\": \"F\"",
            &format!("\"magnitude\": \"{deep}\""),
        ),
        &["nested deeper than"],
    );
}

#[test]
fn a_mechanism_that_cannot_be_assembled() {
    // a link too short to close the loop: bar of length 1 from the origin, its end tied by a
    // link of length 0.5 to the ground point (3, 0)
    let json = r#"{
      "bodies": [ { "name": "crank", "type": "bar", "length": 1 } ],
      "joints": [
        { "name": "O", "type": "pivot", "point": "crank.start", "at": [0, 0] },
        { "name": "tie", "type": "link", "points": ["crank.end", [3, 0]], "length": 0.5 }
      ],
      "loads": [],
      "coordinates": [],
      "unknowns": []
    }"#;
    bad(json, &["cannot be assembled", "tie"]);
}

#[test]
fn a_missing_coordinate_is_named() {
    let two = read("two_bar_pendulum.json");
    let one = two
        .replace(",\n    { \"name\": \"theta2\", \"type\": \"angle\", \"body\": \"bar2\", \"reference\": \"down\", \"guess\": 0 }", "")
        .replace("\"unknowns\": [\"theta1\", \"theta2\"]", "\"unknowns\": [\"theta1\"]");
    assert_ne!(one, two);
    bad(
        &one,
        &[
            "2 degrees of freedom but 1 coordinate",
            "add one, e.g. the angle of bar2",
        ],
    );
    // too many unknowns for the degrees of freedom
    let cart = read("tethered_cart.json");
    bad(
        &cart.replace("\"unknowns\": [\"R\"]", "\"unknowns\": [\"R\", \"theta\"]"),
        &["1 degree of freedom but 2 unknowns"],
    );
}

#[test]
fn bad_command_line_values() {
    let o = run(
        &["solve", &problems("tethered_cart.json"), "--set", "zeta=1"],
        None,
    );
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("unknown parameter \"zeta\""),
        "{}",
        o.stderr
    );
    let o = run(
        &[
            "solve",
            &problems("tethered_cart.json"),
            "--set",
            "theta=30 dge",
        ],
        None,
    );
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("position 4"), "{}", o.stderr);
    let o = run(
        &["solve", &problems("tethered_cart.json"), "--set", "theta"],
        None,
    );
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("NAME=VALUE"), "{}", o.stderr);
    let o = run(&["solve", "no/such/file.json"], None);
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("cannot read the file"), "{}", o.stderr);
}

// Regression: `virtwork solve … --json | head -c 10` panicked with exit 101 ("failed printing
// to stdout: Broken pipe"). A reader that closes the pipe early has what it wanted: exit 0.
#[test]
fn a_closed_stdout_ends_quietly() {
    for args in [vec!["solve", "--json"], vec!["solve"], vec!["schema"]] {
        let mut cmd = Command::new(BIN);
        let mut args = args.clone();
        if args[0] == "solve" {
            args.insert(1, "");
        }
        let file = problems("tethered_cart.json");
        let args: Vec<&str> = args
            .iter()
            .map(|a| if a.is_empty() { file.as_str() } else { a })
            .collect();
        cmd.args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().expect("run virtwork");
        // close the reading end before the program writes anything
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

// The JSON output is a contract: a grader or another crate reads it back into the library's
// own type, and gets the same solution.
#[test]
fn json_output_reads_back_into_a_solution() {
    for &name in common::BUNDLED {
        let out = run(&["solve", &problems(name), "--json"], None);
        assert_eq!(out.code, 0, "{name}: {}", out.stderr);
        let read: virtwork::Solution = serde_json::from_str(&out.stdout)
            .unwrap_or_else(|e| panic!("{name}: {e}\n{}", out.stdout));
        let solved = common::problem(name).solve().unwrap();
        assert_eq!(read, solved, "{name}");
    }
}

// Regression (issue 13): a parameter given twice was accepted silently, the later value winning.
// Every duplicate key, anywhere in the file, is refused with its path.
#[test]
fn a_key_given_twice_is_refused_with_its_path() {
    let cart = read("tethered_cart.json");
    let twice = cart.replacen(
        r#""F": { "value": 100"#,
        r#""F": 1, "F": { "value": 100"#,
        1,
    );
    assert_ne!(twice, cart);
    bad(
        &twice,
        &["parameters.F", "\"F\" is given twice", "hint: keep one"],
    );
    // a field of a fixed shape
    let twice = cart.replacen(
        r#"{ "name": "O", "type": "pivot","#,
        r#"{ "name": "O", "name": "P", "type": "pivot","#,
        1,
    );
    assert_ne!(twice, cart);
    bad(&twice, &["joints[0].name", "\"name\" is given twice"]);
    // a named point of a body
    let hanging = read("hanging_bar.json");
    let twice = hanging.replacen(r#""A": ["a", 0]"#, r#""A": ["a", 0], "A": [1, 0]"#, 1);
    assert_ne!(twice, hanging);
    bad(&twice, &["bodies[0].points.A", "\"A\" is given twice"]);
}

// Regression (issue 13): messages that did not say which file, echoed 200 KB of input, named a
// ground point by its text instead of its place, reported the bytes read instead of the file's
// size, or had no hint.
#[test]
fn every_message_names_the_file_and_the_place_and_says_what_to_do() {
    let readme = format!("{}/README.md", env!("CARGO_MANIFEST_DIR"));
    let o = run(&["solve", &readme], None);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr
            .contains("README.md: line 1, column 1: malformed JSON"),
        "{}",
        o.stderr
    );
    // a file over the limit: its own size
    let dir = common::Scratch::new("msg");
    let size = virtwork::MAX_FILE_SIZE + 1024 * 1024;
    let big = dir.file("big.json", vec![b' '; size]);
    let o = run(&["solve", big.to_str().unwrap()], None);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains(&format!(
            "the file is {size} bytes ({:.1} MiB); at most {}",
            size as f64 / (1024.0 * 1024.0),
            virtwork::MAX_FILE_SIZE
        )),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains("hint:"), "{}", o.stderr);
    drop(dir);
    // a 100,000-deep expression: quoted around the place, not whole
    let mut v: serde_json::Value = serde_json::from_str(&read("hanging_bar.json")).unwrap();
    v["parameters"]["F"] = ("(".repeat(100_000) + "1" + &")".repeat(100_000)).into();
    let o = run(&["solve", "-"], Some(&v.to_string()));
    assert_eq!(o.code, 2);
    assert!(o.stderr.len() < 1000, "{} bytes on stderr", o.stderr.len());
    assert!(
        o.stderr
            .contains("<stdin>: parameters.F: expression \"…(((("),
        "{}",
        o.stderr
    );
    // a ground point's coordinate is located where it is written
    let cart =
        read("tethered_cart.json").replace(r#""anchor": ["-l", 0]"#, r#""anchor": ["-l", "1/0"]"#);
    bad(&cart, &["loads[1].anchor[1]", "division by zero"]);
    // a missing section and a --set value that does not parse come with a hint
    bad(
        r#"{"bodies": []}"#,
        &["missing field `coordinates`", "hint: a problem file has"],
    );
    let o = run(
        &[
            "solve",
            &problems("tethered_cart.json"),
            "--set",
            "theta=45 dg",
        ],
        None,
    );
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("error: --set: the value of theta"),
        "{}",
        o.stderr
    );
    assert!(
        o.stderr
            .contains("hint: a value is a number or an expression"),
        "{}",
        o.stderr
    );
}

// Issue 13: another root without editing the file (--guess), and every equilibrium (--all).
#[test]
fn guess_and_all_find_the_other_equilibria() {
    let rod = problems("rod_pivot.json");
    let o = run(&["solve", &rod, "--guess", "theta=200 deg", "--json"], None);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    // tan θ = 2P/W on the upper branch: 225°, unstable
    let t = v["unknowns"]["theta"].as_f64().unwrap();
    assert!((t - 225f64.to_radians()).abs() < 1e-9, "{t}");
    assert_eq!(v["stability"]["kind"], "unstable");
    let o = run(&["solve", &rod, "--guess", "phi=2"], None);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr
            .contains("error: --guess: \"phi\" is not an unknown coordinate"),
        "{}",
        o.stderr
    );
    // the two-bar pendulum under a side force P: each bar hangs or stands, tan θ1 = 2P/(3W),
    // tan θ2 = 2P/W; only both hanging is stable
    let o = run(
        &[
            "solve",
            &problems("two_bar_pendulum.json"),
            "--all",
            "--json",
        ],
        None,
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let all = v["equilibria"].as_array().unwrap();
    assert_eq!(all.len(), 4, "{}", o.stdout);
    let (a1, a2) = ((2.0 * 5.0 / 30.0f64).atan(), (2.0 * 5.0 / 10.0f64).atan());
    let turn = |x: f64| x.rem_euclid(std::f64::consts::TAU);
    let mut stable = 0;
    for s in all {
        let (t1, t2) = (
            s["unknowns"]["theta1"].as_f64().unwrap(),
            s["unknowns"]["theta2"].as_f64().unwrap(),
        );
        let near = |t: f64, a: f64| {
            (turn(t) - turn(a)).abs() < 1e-9
                || (turn(t) - turn(a + std::f64::consts::PI)).abs() < 1e-9
        };
        assert!(near(t1, a1) && near(t2, a2), "{t1}, {t2}");
        if s["stability"]["kind"] == "stable" {
            stable += 1;
            assert!((t1 - a1).abs() < 1e-9 && (t2 - a2).abs() < 1e-9);
        }
    }
    assert_eq!(stable, 1);
    let o = run(
        &["solve", &problems("two_bar_pendulum.json"), "--all"],
        None,
    );
    assert!(o.stdout.starts_with("4 equilibria found"), "{}", o.stdout);
    // nothing to search without an unknown coordinate
    let o = run(&["solve", &problems("hanging_bar.json"), "--all"], None);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("needs one or two unknown coordinates"),
        "{}",
        o.stderr
    );
}

#[test]
fn modes_and_simulate_from_the_command_line() {
    let file = problems("cart_pendulum_dynamics.json");
    let out = run(&["modes", &file], None);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("mode 1: ω = 3.51775"), "{}", out.stdout);
    assert!(out.stdout.contains("stable"), "{}", out.stdout);
    let out = run(&["modes", &file, "--json"], None);
    assert_eq!(out.code, 0);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for key in ["omega", "frequency_hz", "damping_ratio", "shape"] {
        assert!(!modes[0][key].is_null(), "{key}");
    }
    assert_eq!(v["equilibrium"]["x"], 0.0);
    let out = run(
        &["simulate", &file, "--to", "1", "--dt", "0.5", "--csv"],
        None,
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines.len(), 4, "{}", out.stdout);
    assert!(lines[0].starts_with("t,x,theta,xdot,thetadot,T,V"));
    let out = run(&["simulate", &file, "--to", "1", "--json"], None);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 201);
    // bad input: exit 2 with the flag
    let out = run(&["simulate", &file, "--to", "-3"], None);
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("--to"), "{}", out.stderr);
    let out = run(
        &["simulate", &file, "--to", "1", "--tolerance", "0.5"],
        None,
    );
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("--tolerance"), "{}", out.stderr);
    // the forced response: a CSV row per frequency, and its plot
    let dir = common::Scratch::new("response");
    let svg = dir.path().join("response.svg");
    let svg_path = svg.to_str().unwrap();
    let out = run(
        &[
            "modes",
            &file,
            "--forced",
            "omega=1..10",
            "--steps",
            "9",
            "--csv",
            "--plot",
            svg_path,
        ],
        None,
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines.len(), 11, "{}", out.stdout);
    assert!(lines[0].starts_with("omega,x_amplitude,x_phase_deg,theta_amplitude"));
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.starts_with("<svg") && drawn.contains("theta"));
    let out = run(&["modes", &file, "--forced", "zeta=1..2"], None);
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("--forced"), "{}", out.stderr);
    let out = run(&["modes", &file, "--csv"], None);
    assert_eq!(out.code, 2);
    // a structure does not move
    let out = run(&["modes", &problems("roof_truss.json")], None);
    assert_ne!(out.code, 0);
    assert!(out.stderr.contains("nothing moves"), "{}", out.stderr);
}
