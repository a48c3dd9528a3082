//! The checker inside a course platform's autograder: read the student's files where the
//! platform puts them, grade, and always write the results file the platform reads — also for
//! a missing, empty or broken submission (score 0 and a message saying what to fix) and for a
//! misconfigured autograder (saying so).
//!
//! **Gradescope** (`root` = `/autograder`, or `VIRTWORK_AUTOGRADER_ROOT`): the problem is
//! `source/problem.json` (its `exercise` section, or `source/exercise.json`), the optional
//! course secret `source/secret`; the student's file is `submission/answers.txt` (`NAME =
//! ANSWER` lines), `submission/answers.json` (an object), or the one file uploaded; the results
//! go to `results/results.json`.
//!
//! **PrairieLearn** (`root` = `/grade`, or `VIRTWORK_GRADE_ROOT`): the problem is
//! `tests/problem.json` (with `tests/exercise.json`, `tests/secret` as above); the answers are
//! `submitted_answers` in `data/data.json`, each field named by its quantity's `input` (default:
//! the name without characters other than letters, digits and `_`: `dy_B/dtheta` → `dy_Bdtheta`)
//! or by the quantity's own name; fields starting with `_` (`_files`) are not answers; `params`
//! sets the problem's parameters for the variant (in the file's units: degrees where the file
//! gives degrees); the results go to `results/results.json` (the folder is created).

use super::limits::{read_bounded, sanitize, ReadFault, MAX_ANSWERS_FILE};
use super::{Checker, Submission};
use crate::error::Error;
use crate::Problem;
use std::path::{Path, PathBuf};

/// The root a platform's files are under: the environment variable, else the default.
pub fn root_from_env(var: &str, default: &str) -> PathBuf {
    std::env::var_os(var).map_or_else(|| PathBuf::from(default), PathBuf::from)
}

/// Reads a text file of at most `limit` bytes: its text (a BOM dropped), or a sentence saying
/// what is wrong with it.
fn read_text(path: &Path, limit: usize, what: &str) -> Result<String, String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{what} cannot be read: {e}"))?;
    read_bounded(f, limit).map_err(|fault| match fault {
        ReadFault::Io(e) => format!("{what} cannot be read: {e}"),
        ReadFault::TooLarge => format!("{what} is larger than {limit} bytes"),
        ReadFault::NotUtf8(at) => {
            format!("{what} is not UTF-8 text (an invalid byte at byte {at}): save it as UTF-8")
        }
    })
}

/// The checker of an autograder's problem folder, with the parameters set by `params`.
fn checker_in(
    dir: &Path,
    params: Option<&serde_json::Map<String, serde_json::Value>>,
) -> Result<Checker, String> {
    let text = read_text(
        &dir.join("problem.json"),
        crate::MAX_FILE_SIZE,
        "the problem file",
    )?;
    let mut problem = Problem::from_json(&text).map_err(|e| format!("the problem file: {e}"))?;
    if let Some(params) = params {
        for (k, v) in params {
            let Some(i) = problem.parameter_index(k) else {
                continue; // a variant's other data (display strings, choices)
            };
            let value = match v {
                serde_json::Value::Number(n) => n.as_f64(),
                serde_json::Value::String(s) => s.trim().parse::<f64>().ok(),
                _ => None,
            };
            let Some(mut value) = value else {
                return Err(format!("params.{}: not a number", sanitize(k, 80)));
            };
            if problem.model().params[i].in_degrees {
                value = value.to_radians();
            }
            problem
                .set_parameter(k, value)
                .map_err(|e| format!("params.{}: {}", sanitize(k, 80), e.message))?;
        }
    }
    let exercise_path = dir.join("exercise.json");
    let exercise = if exercise_path.exists() {
        let t = read_text(&exercise_path, 1 << 20, "the exercise file")?;
        Some(
            serde_json::from_str::<crate::format::Exercise>(&t)
                .map_err(|e| format!("the exercise file: {e}"))?,
        )
    } else {
        problem.file().exercise.clone()
    };
    let checker = Checker::new(&problem, exercise.as_ref()).map_err(|e: Error| e.to_string())?;
    let secret = std::fs::read(dir.join("secret")).ok().or_else(|| {
        std::env::var("VIRTWORK_SECRET")
            .ok()
            .map(String::into_bytes)
    });
    Ok(match secret {
        Some(s) => checker.with_secret(s.trim_ascii()),
        None => checker,
    })
}

fn write_results(dir: &Path, v: &serde_json::Value) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join("results.json");
    let text = serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string());
    std::fs::write(&path, text + "\n")
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// The student's file in a Gradescope submission folder.
fn gradescope_submission(dir: &Path) -> Result<Submission, String> {
    let fix =
        "upload answers.txt with one NAME = ANSWER per line (for example R = F/(2*tan(theta)))";
    let mut files: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(rd) => rd
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .collect(),
        Err(_) => return Err(format!("no submission was found: {fix}")),
    };
    files.sort();
    let pick = ["answers.txt", "answers.json"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.is_file())
        .or_else(|| (files.len() == 1).then(|| files[0].clone()));
    let Some(path) = pick else {
        return Err(if files.is_empty() {
            format!("the submission has no file: {fix}")
        } else {
            format!(
                "the submission has {} files and none is answers.txt or answers.json: {fix}",
                files.len()
            )
        });
    };
    let name = path
        .file_name()
        .map_or(String::new(), |n| sanitize(&n.to_string_lossy(), 80));
    let text = read_text(&path, MAX_ANSWERS_FILE, &format!("the file {name}"))?;
    if text.trim().is_empty() {
        return Err(format!("the file {name} is empty: {fix}"));
    }
    let sub = if path.extension().is_some_and(|e| e == "json") || text.trim_start().starts_with('{')
    {
        Submission::from_json(&text, &name).map_err(|e| e.to_string())?
    } else {
        Submission::from_lines(&text)
    };
    if sub.is_empty() {
        let mut msg = format!("the file {name} has no answer: {fix}");
        for n in &sub.notes {
            msg.push_str(&format!("\n{n}"));
        }
        return Err(msg);
    }
    Ok(sub)
}

/// Grades a Gradescope submission under `root` and writes `results/results.json`.
///
/// # Errors
/// Only when the results file cannot be written (the message says why).
pub fn run_gradescope(root: &Path) -> Result<PathBuf, String> {
    let results = root.join("results");
    let checker = match checker_in(&root.join("source"), None) {
        Ok(c) => c,
        Err(e) => {
            return write_results(
                &results,
                &serde_json::json!({
                    "score": 0.0,
                    "output": format!("The autograder is misconfigured (tell the instructor): {e}"),
                    "tests": [],
                }),
            )
        }
    };
    let v = match gradescope_submission(&root.join("submission")) {
        Ok(sub) => super::gradescope(
            &checker.check_submission(&sub),
            checker.gradescope_options(),
        ),
        Err(msg) => serde_json::json!({
            "score": 0.0,
            "output": msg,
            "tests": checker.quantities().map(|(n, points, _)| serde_json::json!({
                "name": super::limits::echo_name(n), "score": 0.0, "max_score": points,
                "status": "failed", "output": "not graded: see above",
            })).collect::<Vec<_>>(),
        }),
    };
    write_results(&results, &v)
}

/// Grades a PrairieLearn submission under `root` and writes `results/results.json`.
///
/// # Errors
/// Only when the results file cannot be written (the message says why).
pub fn run_prairielearn(root: &Path) -> Result<PathBuf, String> {
    let results = root.join("results");
    let not_gradable = |msg: String| {
        serde_json::json!({
            "succeeded": true, "gradable": false, "score": 0.0,
            "message": msg.clone(), "format_errors": [msg], "tests": [],
        })
    };
    let data = match read_text(&root.join("data").join("data.json"), 8 << 20, "data.json").and_then(
        |t| {
            serde_json::from_str::<serde_json::Value>(&t)
                .map_err(|e| format!("data.json is not JSON: {e}"))
        },
    ) {
        Ok(d) => d,
        Err(e) => {
            return write_results(
                &results,
                &serde_json::json!({
                    "succeeded": false, "message": format!("the grader could not read the submission: {e}"),
                }),
            )
        }
    };
    let checker = match checker_in(
        &root.join("tests"),
        data.get("params").and_then(|p| p.as_object()),
    ) {
        Ok(c) => c,
        Err(e) => {
            return write_results(
                &results,
                &serde_json::json!({
                    "succeeded": false,
                    "message": format!("the autograder is misconfigured (tell the instructor): {e}"),
                }),
            )
        }
    };
    let Some(answers) = data.get("submitted_answers").and_then(|a| a.as_object()) else {
        return write_results(
            &results,
            &not_gradable("no submitted_answers: nothing to grade".to_string()),
        );
    };
    let inputs: Vec<(String, String)> = checker
        .quantities()
        .map(|(n, _, input)| (input.to_string(), n.to_string()))
        .collect();
    let mut sub = Submission::new();
    for (k, v) in answers {
        if k.starts_with('_') {
            continue; // _files and PrairieLearn's own fields
        }
        let name = inputs
            .iter()
            .find(|(input, _)| input == k)
            .map_or_else(|| k.clone(), |(_, n)| n.clone());
        let text = match v {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Null => String::new(),
            other => other.to_string(),
        };
        sub.push(name, text);
    }
    if sub.is_empty() {
        return write_results(
            &results,
            &not_gradable("no answer was submitted".to_string()),
        );
    }
    write_results(
        &results,
        &super::prairielearn(&checker.check_submission(&sub)),
    )
}
