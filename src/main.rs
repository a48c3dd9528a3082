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
    /// Print the JSON Schema of problem files.
    Schema,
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
        Command::Schema => {
            println!("{}", virtwork::format::schema_json());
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
            for r in &reaction {
                if !problem.model().joints.iter().any(|j| &j.name == r) {
                    return Err(Error::new(
                        ErrorKind::Invalid,
                        "--reaction",
                        format!("unknown joint \"{r}\""),
                    )
                    .hint(format!(
                        "joints are {}",
                        virtwork::error::quoted_list(
                            problem.model().joints.iter().map(|j| j.name.as_str())
                        )
                    )));
                }
            }
            let solution = problem.solve()?;
            if json {
                let s = serde_json::to_string_pretty(&solution).map_err(|e| {
                    Error::new(ErrorKind::Invalid, "", format!("cannot write JSON: {e}"))
                })?;
                println!("{s}");
            } else {
                let angles: Vec<String> = problem
                    .model()
                    .coords
                    .iter()
                    .filter(|c| c.is_angle())
                    .map(|c| c.name.clone())
                    .collect();
                let mut out = virtwork::report::text(&solution, &angles, None);
                for r in &reaction {
                    let part = virtwork::report::text(&solution, &angles, Some(r));
                    if let Some(i) = part.find(&format!("\nReaction at {r} ")) {
                        let tail = &part[i..];
                        let end = tail.find("\nwarning:").unwrap_or(tail.len());
                        out.push_str(&tail[..end]);
                    }
                }
                print!("{out}");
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
