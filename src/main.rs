//! The `virtwork` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use std::io::Read;
use std::process::ExitCode;
use virtwork::{Error, ErrorKind, Problem};

/// Statics of planar mechanisms by virtual work, cross-checked by Newton–Euler.
#[derive(Parser)]
#[command(name = "virtwork", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a problem file: unknowns, virtual-work table, convergence, free-body cross-check.
    ///
    /// Exit codes: 0 solved; 1 no equilibrium, singular position or no convergence;
    /// 2 bad input; 3 the Newton–Euler cross-check disagrees.
    Solve {
        /// The problem file (JSON), or `-` for standard input.
        file: String,
        /// Print the solution as JSON.
        #[arg(long)]
        json: bool,
        /// Override a parameter: NAME=VALUE, VALUE an expression such as `45 deg` (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Also report this joint's reaction found by virtual work (releasing the constraint).
        #[arg(long, value_name = "JOINT")]
        reaction: Vec<String>,
    },
    /// Check students' answers (numbers or formulas in the parameters) against the solver.
    ///
    /// Exit codes: 0 when the check ran (whatever the verdicts); 2 for bad input.
    Check {
        /// The problem file (JSON), or `-` for standard input.
        file: String,
        /// An answer: NAME = ANSWER, e.g. 'R = F/(2*tan(theta))' or 'x = 0.1' (repeatable).
        /// Steps: 'dy_B/dtheta = l*cos(theta)', 'Q_theta = ...', 'V = ...', 'equilibrium = lhs = rhs'.
        #[arg(long, value_name = "NAME = ANSWER")]
        answer: Vec<String>,
        /// A JSON file of answers: {"R": "F/(2*tan(theta))", "x": "0.1"}.
        #[arg(long, value_name = "FILE")]
        answers: Option<String>,
        /// Grade many students: a JSON-lines file, one {"id": ..., "answers": {...}} per line.
        #[arg(long, value_name = "FILE")]
        submissions: Option<String>,
        /// An exercise file (quantities, points, tolerances) instead of the problem's own section.
        #[arg(long, value_name = "FILE")]
        exercise: Option<String>,
        /// Print JSON (same as --format json).
        #[arg(long)]
        json: bool,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Write the results here instead of standard output.
        #[arg(long, value_name = "FILE")]
        output: Option<String>,
        /// Override a parameter: NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Print the JSON Schema of problem files.
    Schema,
}

/// Output formats of `check`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    /// A readable report.
    Text,
    /// JSON with top-level `answers`, `score`, `max_score`, `draws`.
    Json,
    /// Gradescope's autograder results.json.
    Gradescope,
    /// PrairieLearn's external-grader results.json.
    Prairielearn,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Writes to standard output. A closed pipe (`virtwork … | head`) ends the program quietly with
/// status 0, as ripgrep does: the reader has what it wanted.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(74);
    }
}

fn read_input(file: &str) -> Result<String, Error> {
    let limit = virtwork::MAX_FILE_SIZE as u64 + 1;
    let mut text = String::new();
    let res = if file == "-" {
        std::io::stdin().take(limit).read_to_string(&mut text)
    } else {
        std::fs::File::open(file).and_then(|f| f.take(limit).read_to_string(&mut text))
    };
    res.map_err(|e| {
        Error::new(
            ErrorKind::Invalid,
            file,
            format!("cannot read the file: {e}"),
        )
        .hint("give the path of a problem file (JSON), or - for standard input")
    })?;
    Ok(text)
}

fn parse_set(s: &str) -> Result<(String, f64), Error> {
    let Some((name, value)) = s.split_once('=') else {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--set",
            format!("\"{s}\" is not NAME=VALUE"),
        )
        .hint("for example --set theta='45 deg'"));
    };
    let v = virtwork::expr::eval_constant(value.trim()).map_err(|e| {
        Error::new(
            ErrorKind::Expression,
            "--set",
            format!("the value of {} {e}", name.trim()),
        )
    })?;
    Ok((name.trim().to_string(), v))
}

fn run(cli: Cli) -> Result<u8, Error> {
    match cli.command {
        Command::Check {
            file,
            answer,
            answers,
            submissions,
            exercise,
            json,
            format,
            output,
            set,
        } => {
            let format = if json { Format::Json } else { format };
            check(CheckArgs {
                file,
                answer,
                answers,
                submissions,
                exercise,
                format,
                output,
                set,
            })
        }
        Command::Schema => {
            emit(&format!("{}\n", virtwork::format::schema_json()));
            Ok(0)
        }
        Command::Solve {
            file,
            json,
            set,
            reaction,
        } => {
            let text = read_input(&file)?;
            let mut problem = Problem::from_json(&text)?;
            for s in &set {
                let (name, v) = parse_set(s)?;
                problem.set_parameter(&name, v)?;
            }
            let options = problem.report_options(&reaction).map_err(|mut e| {
                e.path = "--reaction".to_string();
                e
            })?;
            let solution = problem.solve()?;
            if json {
                let s = serde_json::to_string_pretty(&solution).map_err(|e| {
                    Error::new(ErrorKind::Invalid, "", format!("cannot write JSON: {e}"))
                })?;
                emit(&format!("{s}\n"));
            } else {
                emit(&virtwork::report::text(&solution, &options));
            }
            if !solution.slack_tethers.is_empty() {
                eprintln!(
                    "error: no equilibrium as posed: {} would have to push (negative tension); a tether goes slack",
                    virtwork::error::quoted_list(solution.slack_tethers.iter().map(String::as_str))
                );
                eprintln!(
                    "hint: reverse the tether (anchor it on the other side) or change the loads"
                );
                return Ok(ErrorKind::NoEquilibrium.exit_code());
            }
            if !solution.cross_check.agrees {
                eprintln!(
                    "error: the Newton–Euler cross-check disagrees with virtual work (max relative discrepancy {:.3e} > {:.1e})",
                    solution.cross_check.max_relative_discrepancy, solution.cross_check.tolerance
                );
                return Ok(ErrorKind::CrossCheck.exit_code());
            }
            Ok(0)
        }
    }
}

struct CheckArgs {
    file: String,
    answer: Vec<String>,
    answers: Option<String>,
    submissions: Option<String>,
    exercise: Option<String>,
    format: Format,
    output: Option<String>,
    set: Vec<String>,
}

fn json_error(path: &str, e: serde_json::Error) -> Error {
    Error::new(
        ErrorKind::Json,
        format!("{path}: line {}, column {}", e.line(), e.column()),
        format!("not valid here: {e}"),
    )
}

fn answers_from_json(
    v: &serde_json::Value,
    path: &str,
) -> Result<indexmap::IndexMap<String, String>, Error> {
    let obj = v.as_object().ok_or_else(|| {
        Error::new(
            ErrorKind::Format,
            path,
            "answers must be an object: {\"R\": \"F/(2*tan(theta))\"}",
        )
    })?;
    let mut out = indexmap::IndexMap::new();
    for (k, a) in obj {
        let text = match a {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Number(n) => n.to_string(),
            _ => {
                return Err(Error::new(
                    ErrorKind::Format,
                    format!("{path}.{k}"),
                    "an answer is a number or a string holding a formula",
                ))
            }
        };
        out.insert(k.clone(), text);
    }
    Ok(out)
}

fn render(format: Format, r: &virtwork::check::CheckReport) -> String {
    match format {
        Format::Text => virtwork::check::text(r),
        Format::Json => serde_json::to_string_pretty(r).unwrap_or_default() + "\n",
        Format::Gradescope => {
            serde_json::to_string_pretty(&virtwork::check::gradescope(r)).unwrap_or_default() + "\n"
        }
        Format::Prairielearn => {
            serde_json::to_string_pretty(&virtwork::check::prairielearn(r)).unwrap_or_default()
                + "\n"
        }
    }
}

fn check(a: CheckArgs) -> Result<u8, Error> {
    use std::io::BufRead;
    use virtwork::check::{parse_answer, Checker, Verdict};
    let text = read_input(&a.file)?;
    let mut problem = Problem::from_json(&text)?;
    for s in &a.set {
        let (name, v) = parse_set(s)?;
        problem.set_parameter(&name, v)?;
    }
    let exercise = match &a.exercise {
        Some(path) => {
            let t = read_input(path)?;
            let mut de = serde_json::Deserializer::from_str(&t);
            let ex: virtwork::format::Exercise = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| {
                    let p = e.path().to_string();
                    Error::new(
                        ErrorKind::Format,
                        format!("{path}: {p}"),
                        e.into_inner().to_string(),
                    )
                })?;
            Some(ex)
        }
        None => problem.file().exercise.clone(),
    };
    let checker = Checker::new(&problem, exercise.as_ref())?;
    let mut out = String::new();
    if let Some(path) = &a.submissions {
        let f = std::fs::File::open(path).map_err(|e| {
            Error::new(
                ErrorKind::Invalid,
                path.as_str(),
                format!("cannot read the file: {e}"),
            )
        })?;
        let mut n = 0usize;
        let mut graded = 0usize;
        let mut total = 0.0;
        let mut max_total = 0.0;
        let mut counts: indexmap::IndexMap<String, [usize; 3]> = indexmap::IndexMap::new();
        for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
            let line =
                line.map_err(|e| Error::new(ErrorKind::Invalid, path.as_str(), e.to_string()))?;
            if line.trim().is_empty() {
                continue;
            }
            n += 1;
            let where_ = format!("{path}: line {}", i + 1);
            let parsed: Result<serde_json::Value, _> = serde_json::from_str(&line);
            let result = parsed.map_err(|e| format!("not JSON: {e}")).and_then(|v| {
                let id = v.get("id").cloned().unwrap_or(serde_json::Value::Null);
                let ans = v
                    .get("answers")
                    .ok_or("no \"answers\" object".to_string())?;
                let ans = answers_from_json(ans, "answers").map_err(|e| e.message)?;
                Ok((id, checker.check(&ans)))
            });
            let line_out = match result {
                Ok((id, r)) => {
                    graded += 1;
                    total += r.score;
                    max_total += r.max_score;
                    for ans in &r.answers {
                        let c = counts.entry(ans.name.clone()).or_insert([0; 3]);
                        c[match ans.verdict {
                            Verdict::Correct => 0,
                            Verdict::Incorrect => 1,
                            Verdict::Invalid => 2,
                        }] += 1;
                    }
                    serde_json::json!({ "id": id, "score": r.score, "max_score": r.max_score, "answers": r.answers })
                }
                Err(e) => serde_json::json!({ "line": i + 1, "error": format!("{where_}: {e}") }),
            };
            out.push_str(&line_out.to_string());
            out.push('\n');
        }
        let per: serde_json::Map<String, serde_json::Value> = counts
            .iter()
            .map(|(k, c)| {
                (
                    k.clone(),
                    serde_json::json!({ "correct": c[0], "incorrect": c[1], "invalid": c[2] }),
                )
            })
            .collect();
        let summary = serde_json::json!({ "summary": {
            "submissions": n,
            "graded": graded,
            "not_graded": n - graded,
            "mean_score": if graded > 0 { total / graded as f64 } else { 0.0 },
            "max_score": if graded > 0 { max_total / graded as f64 } else { 0.0 },
            "quantities": per,
            "draws": checker.draw_info(),
        }});
        out.push_str(&summary.to_string());
        out.push('\n');
    } else {
        let mut answers = indexmap::IndexMap::new();
        if let Some(path) = &a.answers {
            let t = read_input(path)?;
            let v: serde_json::Value = serde_json::from_str(&t).map_err(|e| json_error(path, e))?;
            answers.extend(answers_from_json(&v, path)?);
        }
        for s in &a.answer {
            let (n, v) = parse_answer(s)?;
            answers.insert(n, v);
        }
        if answers.is_empty() {
            return Err(Error::new(ErrorKind::Invalid, "check", "no answers given")
                .hint("give --answer 'NAME = ANSWER', --answers FILE.json or --submissions FILE.jsonl"));
        }
        out = render(a.format, &checker.check(&answers));
    }
    match &a.output {
        Some(path) => std::fs::write(path, &out).map_err(|e| {
            Error::new(
                ErrorKind::Invalid,
                path.as_str(),
                format!("cannot write: {e}"),
            )
        })?,
        None => emit(&out),
    }
    Ok(0)
}
