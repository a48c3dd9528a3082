//! The platform entrypoints (graders/gradescope/run_autograder, graders/prairielearn/run.sh)
//! run against temporary roots with right, wrong, invalid, empty and malformed submissions:
//! each run leaves a results file that the platform accepts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh temporary root.
fn root(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("virtwork-graders-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The tethered cart with an exercise: R for 4 points, dx_C/dtheta for 1.
fn problem_into(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let text = std::fs::read_to_string(manifest().join("problems/tethered_cart.json"))
        .unwrap()
        .replace(
            r#""unknowns": ["R"]"#,
            r#""unknowns": ["R"],
  "exercise": { "quantities": [ { "name": "R", "points": 4 }, { "name": "dx_C/dtheta", "points": 1, "input": "dxC" } ],
                "gradescope": { "counterexamples": "after_due_date" } }"#,
        );
    std::fs::write(dir.join("problem.json"), text).unwrap();
}

fn run(script: &str, var: &str, root: &Path) -> serde_json::Value {
    let out = Command::new("bash")
        .arg(manifest().join(script))
        .env(var, root)
        .env("VIRTWORK_BIN", env!("CARGO_BIN_EXE_virtwork"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = root.join("results/results.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.len() < 1 << 20, "results over 1 MiB");
    serde_json::from_str(&text).unwrap()
}

fn gradescope(tag: &str, files: &[(&str, &[u8])]) -> serde_json::Value {
    let r = root(&format!("gs-{tag}"));
    problem_into(&r.join("source"));
    if !files.is_empty() {
        std::fs::create_dir_all(r.join("submission")).unwrap();
    }
    for (name, bytes) in files {
        std::fs::write(r.join("submission").join(name), bytes).unwrap();
    }
    let v = run(
        "graders/gradescope/run_autograder",
        "VIRTWORK_AUTOGRADER_ROOT",
        &r,
    );
    // Gradescope needs a score
    assert!(v["score"].as_f64().is_some_and(f64::is_finite), "{v}");
    let _ = std::fs::remove_dir_all(&r);
    v
}

#[test]
fn gradescope_right_wrong_invalid_empty_and_broken_submissions() {
    // right (with a BOM and a comment): 5 of 5
    let v = gradescope(
        "right",
        &[(
            "answers.txt",
            "\u{feff}# mine\nR = F/(2*tan(theta))\ndx_C/dtheta = -2*l*sin(theta)\n".as_bytes(),
        )],
    );
    assert_eq!(v["score"].as_f64(), Some(5.0), "{v}");
    assert_eq!(v["tests"][0]["status"], "passed");
    // wrong: the counterexample is its own test, shown after the due date
    let v = gradescope(
        "wrong",
        &[(
            "answers.txt",
            b"R = F/tan(theta)\ndx_C/dtheta = -2*l*sin(theta)\n",
        )],
    );
    assert_eq!(v["score"].as_f64(), Some(1.0), "{v}");
    let tests = v["tests"].as_array().unwrap();
    assert!(tests[0]["output"]
        .as_str()
        .unwrap()
        .contains("twice the correct value"));
    assert_eq!(tests[1]["name"], "R: counterexample");
    assert_eq!(tests[1]["visibility"], "after_due_date");
    // invalid answer and a line without '=': scored 0, said why
    let v = gradescope(
        "invalid",
        &[(
            "answers.txt",
            b"R = F/(2*tan(theta)\nthis line has no equals sign\n",
        )],
    );
    assert_eq!(v["score"].as_f64(), Some(0.0));
    assert!(
        v["tests"][0]["output"]
            .as_str()
            .unwrap()
            .starts_with("invalid"),
        "{v}"
    );
    assert!(
        v["output"]
            .as_str()
            .unwrap()
            .contains("is not NAME = ANSWER"),
        "{v}"
    );
    // JSON answers
    let v = gradescope(
        "json",
        &[(
            "answers.json",
            br#"{"R": "F*cot(theta)/2", "dx_C/dtheta": -1}"#,
        )],
    );
    assert_eq!(v["score"].as_f64(), Some(5.0), "{v}");
    // empty, malformed, missing, not UTF-8, too many files: score 0 and what to fix
    for (tag, files, fragment) in [
        ("empty", vec![("answers.txt", &b"  \n"[..])], "is empty"),
        (
            "malformed",
            vec![("answers.json", &b"{\"R\": "[..])],
            "line 1",
        ),
        ("missing", vec![], "no submission"),
        (
            "utf8",
            vec![("answers.txt", &b"R = \xff\xfe\n"[..])],
            "not UTF-8",
        ),
        (
            "many",
            vec![("a.txt", &b"R = 1"[..]), ("b.txt", &b"R = 2"[..])],
            "none is answers.txt",
        ),
    ] {
        let v = gradescope(tag, &files);
        assert_eq!(v["score"].as_f64(), Some(0.0), "{tag}: {v}");
        let out = v["output"].as_str().unwrap();
        assert!(out.contains(fragment), "{tag}: {out}");
    }
}

#[test]
fn gradescope_misconfigured_autograder_still_writes_results() {
    let r = root("noproblem");
    std::fs::create_dir_all(r.join("submission")).unwrap();
    std::fs::write(r.join("submission/answers.txt"), "R = 1").unwrap();
    let v = run(
        "graders/gradescope/run_autograder",
        "VIRTWORK_AUTOGRADER_ROOT",
        &r,
    );
    assert_eq!(v["score"].as_f64(), Some(0.0));
    assert!(
        v["output"].as_str().unwrap().contains("misconfigured"),
        "{v}"
    );
    let _ = std::fs::remove_dir_all(&r);
}

fn prairielearn(tag: &str, data: Option<&str>) -> serde_json::Value {
    let r = root(&format!("pl-{tag}"));
    problem_into(&r.join("tests"));
    if let Some(d) = data {
        std::fs::create_dir_all(r.join("data")).unwrap();
        std::fs::write(r.join("data/data.json"), d).unwrap();
    }
    // PrairieLearn does not create /grade/results: the grader must
    assert!(!r.join("results").exists());
    let v = run("graders/prairielearn/run.sh", "VIRTWORK_GRADE_ROOT", &r);
    let _ = std::fs::remove_dir_all(&r);
    v
}

/// What PrairieLearn needs of a gradable result.
fn accepted(v: &serde_json::Value) {
    if v["gradable"] == true {
        let s = v["score"].as_f64().unwrap();
        assert!(s.is_finite() && (0.0..=1.0).contains(&s), "{v}");
        for t in v["tests"].as_array().unwrap() {
            assert!(
                t["points"].is_number() && t["max_points"].is_number(),
                "{t}"
            );
        }
    }
}

#[test]
fn prairielearn_right_wrong_invalid_empty_and_broken_submissions() {
    // right, by the HTML-safe input name, with _files beside it
    let v = prairielearn(
        "right",
        Some(
            r#"{"submitted_answers": {"R": "F/(2*tan(theta))", "dxC": "-2*l*sin(theta)", "_files": []}, "params": {}}"#,
        ),
    );
    accepted(&v);
    assert_eq!(v["gradable"], true, "{v}");
    assert_eq!(v["score"].as_f64(), Some(1.0), "{v}");
    // per-variant parameters: theta = 45 (degrees, as the file writes it) gives R = F/2 = 50
    let v = prairielearn(
        "params",
        Some(
            r#"{"submitted_answers": {"R": "50", "dxC": "-2*l*sin(theta)"}, "params": {"theta": 45, "label": "x"}}"#,
        ),
    );
    assert_eq!(v["score"].as_f64(), Some(1.0), "{v}");
    // wrong: gradable, 1 of 5
    let v = prairielearn(
        "wrong",
        Some(r#"{"submitted_answers": {"R": "F/tan(theta)", "dxC": "-2*l*sin(theta)"}}"#),
    );
    accepted(&v);
    assert!((v["score"].as_f64().unwrap() - 0.2).abs() < 1e-12, "{v}");
    // invalid: not gradable, format_errors says why
    let v = prairielearn(
        "invalid",
        Some(r#"{"submitted_answers": {"R": "F/(2*tan(theta)", "dxC": "1"}}"#),
    );
    assert_eq!(v["gradable"], false, "{v}");
    assert!(v["format_errors"][0].as_str().unwrap().contains("R"), "{v}");
    // an extra field does not make it ungradable and scores nothing
    let v = prairielearn(
        "extra",
        Some(
            r#"{"submitted_answers": {"R": "1", "dxC": "1", "dx_O/dtheta": "0", "dx_O/dtheta ": "0"}}"#,
        ),
    );
    assert_eq!(v["gradable"], true, "{v}");
    assert_eq!(v["score"].as_f64(), Some(0.0), "{v}");
    // no answers at all, only _files, no data.json, broken data.json
    let v = prairielearn(
        "none",
        Some(r#"{"submitted_answers": {"_files": [{"name": "x"}]}}"#),
    );
    assert_eq!(v["gradable"], false, "{v}");
    let v = prairielearn("nodata", None);
    assert_eq!(v["succeeded"], false, "{v}");
    let v = prairielearn("broken", Some("{not json"));
    assert_eq!(v["succeeded"], false, "{v}");
    // a 350 KB key: echoed cut, the file stays far under 1 MiB
    let key = "k".repeat(350_000);
    let v = prairielearn(
        "huge",
        Some(&format!(
            r#"{{"submitted_answers": {{"R": "1", "{key}": "2"}}}}"#
        )),
    );
    assert!(v.to_string().len() < 100_000, "{}", v.to_string().len());
}
