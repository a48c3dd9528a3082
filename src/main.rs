//! The `virtwork` command line: a thin layer over the library.

use clap::{Parser, Subcommand};

/// mimalloc, not the system's allocator: a solve allocates its report's tables, the parse its
/// names and values, and glibc's malloc and free were a quarter of the instructions of a small
/// problem's solve (the hanging bar: 97 000 per solve with them, 68 000 with mimalloc) and a
/// fifth of a large file's parse. The library leaves the choice to its user's binary.
mod allocator;
#[global_allocator]
static ALLOCATOR: allocator::Mimalloc = allocator::Mimalloc;

use std::io::Read;
use std::process::ExitCode;
use virtwork::report::fmt_num;
use virtwork::{check, Error, ErrorKind, Problem};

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
    Solve(SolveArgs),
    /// Draw the mechanism at its equilibrium as SVG: to scale, y up, with its joints, loads
    /// (arrows ending at their points) and coordinates.
    ///
    /// Exit codes as for solve.
    Draw(DrawArgs),
    /// The equilibrium path: solve at each step of a parameter from the previous step's
    /// solution (continuation), marking singular positions, folds and changes of stability.
    ///
    /// Exit codes: 0 when some step was solved; 1 when none was; 2 for bad input.
    Sweep(SweepArgs),
    /// The potential energy V along one coordinate, the others held at their equilibrium
    /// values; minima (stable equilibria) and maxima (unstable ones) located.
    ///
    /// Exit codes: 0 done; 1 no equilibrium to start from; 2 bad input.
    Energy(EnergyArgs),
    /// Vibration about the equilibrium: the mass, damping and stiffness matrices, natural
    /// frequencies, damping ratios and mode shapes (Lagrange's equations, linearized).
    ///
    /// Exit codes: 0 done; 1 no equilibrium or a singular mass matrix; 2 bad input.
    Modes(ModesArgs),
    /// Integrate the equations of motion in time from the file's coordinates and their
    /// `velocity` (Dormand–Prince, adaptive), with the energy balance as the check.
    ///
    /// Exit codes: 0 done; 1 the integration failed; 2 bad input.
    Simulate(SimulateArgs),
    /// Check students' answers (numbers or formulas in the parameters) against the solver.
    ///
    /// Exit codes: 0 when the check ran (whatever the verdicts); 2 for bad input.
    Check {
        /// The problem file (JSON), or `-` for standard input.
        file: String,
        /// An answer: NAME = ANSWER, e.g. 'R = F/(2*tan(theta))' or 'x = 0.1' (repeatable).
        /// Steps: 'dy_B/dtheta = l*cos(theta)', 'Q_theta = ...', 'V = ...', 'equilibrium = lhs = rhs'.
        #[arg(long, value_name = "NAME = ANSWER", conflicts_with_all = ["answers", "submissions"])]
        answer: Vec<String>,
        /// A JSON file of answers: {"R": "F/(2*tan(theta))", "x": "0.1"} (at most 1 MiB).
        #[arg(long, value_name = "FILE", conflicts_with = "submissions")]
        answers: Option<String>,
        /// Grade many students: a JSON-lines file, one {"id": ..., "answers": {...}} per line,
        /// graded on every core and written in input order as it goes (`-`: standard input).
        #[arg(long, value_name = "FILE")]
        submissions: Option<String>,
        /// An exercise file (quantities, points, tolerances) instead of the problem's own section.
        #[arg(long, value_name = "FILE")]
        exercise: Option<String>,
        /// A file holding the course secret the graded draws are drawn with (default: the
        /// environment variable VIRTWORK_SECRET; without either, anyone with the problem file
        /// can compute them).
        #[arg(long, value_name = "FILE")]
        secret_file: Option<String>,
        /// Print JSON (same as --format json).
        #[arg(long, conflicts_with_all = ["format", "csv"])]
        json: bool,
        /// With --submissions: a CSV gradebook (id, score, max_score, a column per quantity,
        /// error).
        #[arg(long, requires = "submissions", conflicts_with = "format")]
        csv: bool,
        /// Output format (default: text for one submission, JSON lines for --submissions).
        #[arg(long, value_enum)]
        format: Option<Format>,
        /// Write the results here instead of standard output.
        #[arg(long, value_name = "FILE")]
        output: Option<String>,
        /// Override a parameter: NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Grade inside a course platform's autograder: read the submission where the platform
    /// puts it and always write its results file (graders/ has the scripts).
    ///
    /// Exit codes: 0 when the results file was written (whatever the submission); 1 when it
    /// could not be.
    Grade {
        /// The platform.
        #[arg(value_enum)]
        platform: Platform,
        /// The platform's root folder (default: VIRTWORK_AUTOGRADER_ROOT or /autograder for
        /// Gradescope, VIRTWORK_GRADE_ROOT or /grade for PrairieLearn).
        #[arg(long, value_name = "DIR")]
        root: Option<String>,
    },
    /// Print the JSON Schema of problem files.
    Schema,
}

/// Where the solve starts: parameter overrides and Newton's guesses.
#[derive(clap::Args)]
struct Start {
    /// Override a parameter: NAME=VALUE, VALUE an expression such as `45 deg` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Start Newton at this guess of an unknown coordinate: NAME=VALUE, VALUE an expression
    /// such as `200 deg` (repeatable). Another guess is the way to another equilibrium (in a
    /// sweep, to the branch its first step starts on).
    #[arg(long = "guess", value_name = "NAME=VALUE")]
    guess: Vec<String>,
}

/// How `sweep` and `energy` print their rows, and their plot.
#[derive(clap::Args)]
struct TableOutput {
    /// Print CSV rows instead of the text table.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print JSON instead of the text table.
    #[arg(long)]
    json: bool,
    /// Also write a plot as SVG (plotters).
    #[arg(long, value_name = "FILE")]
    plot: Option<String>,
}

/// The arguments of `solve`.
#[derive(clap::Args)]
struct SolveArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// Print the solution as JSON (same as --format json).
    #[arg(long, conflicts_with = "format")]
    json: bool,
    /// Output format: the text report (default), JSON, or a solution sheet (Markdown,
    /// LaTeX tables, a self-contained HTML page with the drawing inline).
    #[arg(long, value_enum)]
    format: Option<SolveFormat>,
    /// Also report this joint's reaction found by virtual work (releasing the constraint).
    #[arg(long, value_name = "JOINT")]
    reaction: Vec<String>,
    /// Find every equilibrium (one or two unknown coordinates): Newton from a grid of
    /// guesses over a full turn, each distinct equilibrium listed with its stability.
    #[arg(long)]
    all: bool,
    /// The coordinates whose virtual-work table to show, comma-separated: a mechanism of
    /// more than 12 coordinates solved by the sparse engine shows only those asked.
    #[arg(long, value_name = "NAME,NAME", value_delimiter = ',')]
    displacements: Vec<String>,
    #[command(flatten)]
    start: Start,
}

/// The arguments of `draw`.
#[derive(clap::Args)]
struct DrawArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// Write the SVG here (default: standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<String>,
    /// Also draw the supports' reactions (Newton–Euler) as arrows in a second colour.
    #[arg(long)]
    reactions: bool,
    /// Draw free-body diagrams instead: one body's, or `all` side by side.
    #[arg(long, value_name = "BODY|all")]
    fbd: Option<String>,
    /// Draw the virtual displacement field of this coordinate: at each loaded point the
    /// arrow ∂r/∂q·δq.
    #[arg(long, value_name = "COORDINATE")]
    displacements: Option<String>,
    #[command(flatten)]
    start: Start,
}

/// The arguments of `sweep`.
#[derive(clap::Args)]
struct SweepArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// The parameter and its range: NAME=FROM..TO, the ends expressions such as `10 deg`.
    #[arg(long, value_name = "NAME=FROM..TO", allow_hyphen_values = true)]
    param: String,
    /// Number of equal steps (the path has one more row).
    #[arg(long, default_value_t = 50)]
    steps: usize,
    #[command(flatten)]
    start: Start,
    #[command(flatten)]
    out: TableOutput,
}

/// The arguments of `energy`.
#[derive(clap::Args)]
struct EnergyArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// The coordinate V is drawn over.
    #[arg(long, value_name = "NAME")]
    coordinate: String,
    /// The range FROM..TO (default: ±1.1π about the equilibrium for an angle, a
    /// little more than a full turn; ± two length scales for a length).
    #[arg(long, value_name = "FROM..TO", allow_hyphen_values = true)]
    range: Option<String>,
    /// Number of equal steps.
    #[arg(long, default_value_t = 360)]
    steps: usize,
    #[command(flatten)]
    start: Start,
    #[command(flatten)]
    out: TableOutput,
}

/// The arguments of `modes`.
#[derive(clap::Args)]
struct ModesArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// The steady-state response to the loads that depend on t, over their frequency
    /// parameter: NAME=FROM..TO (e.g. omega=0.5..20): each coordinate's amplitude and phase.
    #[arg(long, value_name = "NAME=FROM..TO")]
    forced: Option<String>,
    /// Number of equal frequency steps with --forced.
    #[arg(long, default_value_t = 200, requires = "forced")]
    steps: usize,
    #[command(flatten)]
    out: TableOutput,
    #[command(flatten)]
    start: Start,
}

/// The arguments of `simulate`.
#[derive(clap::Args)]
struct SimulateArgs {
    /// The problem file (JSON), or `-` for standard input.
    file: String,
    /// The end time (from settings.time, default 0).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    to: f64,
    /// The output step (default: 200 rows).
    #[arg(long, value_name = "DT")]
    dt: Option<f64>,
    /// The integrator's relative tolerance.
    #[arg(long, default_value_t = 1e-8)]
    tolerance: f64,
    /// Print CSV rows instead of the text table.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print JSON instead of the text table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    start: Start,
}

/// The course platforms `grade` runs in.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Platform {
    /// Gradescope's autograder (/autograder/submission → /autograder/results/results.json).
    Gradescope,
    /// PrairieLearn's external grader (/grade/data/data.json → /grade/results/results.json).
    Prairielearn,
}

/// Output formats of `solve`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SolveFormat {
    /// The readable report.
    Text,
    /// The solution as JSON.
    Json,
    /// A Markdown solution sheet.
    Md,
    /// LaTeX tables (a `tabular` per table).
    Tex,
    /// A self-contained HTML page with the drawing.
    Html,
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

/// The exit code of a failure: 2 for bad input, 1 when there is no equilibrium or no
/// convergence, 3 when the cross-check fails (README, "Exit codes").
fn exit_code(kind: ErrorKind) -> u8 {
    match kind {
        ErrorKind::Json
        | ErrorKind::Format
        | ErrorKind::Invalid
        | ErrorKind::Expression
        | ErrorKind::Limit
        | ErrorKind::IllPosed
        | ErrorKind::Assembly => 2,
        ErrorKind::Singular | ErrorKind::NoConvergence | ErrorKind::NoEquilibrium => 1,
        ErrorKind::CrossCheck => 3,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(exit_code(e.kind))
        }
    }
}

/// Writes `v` as pretty JSON and a newline to standard output, streamed (a large mechanism's
/// answer is megabytes: it is not built as one string first), as [`emit`] writes text.
///
/// # Errors
/// A value serde_json cannot write (never for our types: every map key is a string).
fn emit_json<T: serde::Serialize>(v: &T) -> Result<(), Error> {
    use std::io::Write;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let mut ser = serde_json::Serializer::with_formatter(&mut out, Pretty::default());
    let written = v.serialize(&mut ser);
    let io = match written {
        Ok(()) => out.write_all(b"\n").and_then(|()| out.flush()),
        Err(e) => match e.io_error_kind() {
            Some(kind) => Err(std::io::Error::from(kind)),
            None => {
                return Err(Error::new(
                    ErrorKind::Invalid,
                    "",
                    format!("cannot write JSON: {e}"),
                ))
            }
        },
    };
    if let Err(e) = io {
        stdout_failed(&e);
    }
    Ok(())
}

/// serde_json's pretty layout (two spaces a level), with each line's break and indent written
/// at once: serde_json's `PrettyFormatter` writes an indent one level at a time, a write per
/// level on every line of a megabyte answer. The output is the same byte for byte.
#[derive(Default)]
struct Pretty {
    depth: usize,
    has_value: bool,
}

/// How deep an indent [`Pretty`] writes from [`LINE`] at once (deeper ones level by level).
const LINE_DEPTH: usize = 32;

/// `,`, a line break and the indent of [`LINE_DEPTH`] levels.
static LINE: [u8; 2 + 2 * LINE_DEPTH] = {
    let mut line = [b' '; 2 + 2 * LINE_DEPTH];
    line[0] = b',';
    line[1] = b'\n';
    line
};

impl Pretty {
    /// An array's or object's opening `bracket`, one level deeper.
    fn open<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        bracket: &[u8],
    ) -> std::io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        w.write_all(bracket)
    }

    /// Its closing `bracket`, on a line of its own after any values, one level up.
    fn close<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        bracket: &[u8],
    ) -> std::io::Result<()> {
        self.depth -= 1;
        if self.has_value {
            self.line(w, true)?;
        }
        w.write_all(bracket)
    }

    /// A line break (after a comma unless `first`) and the indent of the current depth.
    fn line<W: ?Sized + std::io::Write>(&self, w: &mut W, first: bool) -> std::io::Result<()> {
        let from = usize::from(first);
        if self.depth <= LINE_DEPTH {
            return w.write_all(&LINE[from..2 + 2 * self.depth]);
        }
        w.write_all(&LINE[from..2])?;
        for _ in 0..self.depth {
            w.write_all(b"  ")?;
        }
        Ok(())
    }
}

impl serde_json::ser::Formatter for Pretty {
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.open(w, b"[")
    }

    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"]")
    }

    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.line(w, first)
    }

    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.open(w, b"{")
    }

    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"}")
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.line(w, first)
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
}

/// Writes to standard output. A closed pipe (`virtwork … | head`) ends the program quietly with
/// status 0, as ripgrep does: the reader has what it wanted.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        stdout_failed(&e);
    }
}

/// Ends the program after a failed write to standard output: quietly with status 0 on a closed
/// pipe, else with the error and status 74 (EX_IOERR).
fn stdout_failed(e: &std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: cannot write to standard output: {e}");
    std::process::exit(74);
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
            label(file),
            format!("cannot read the file: {e}"),
        )
        .hint("give the path of a problem file (JSON), or - for standard input")
    })?;
    if text.len() > virtwork::MAX_FILE_SIZE {
        let size = std::fs::metadata(file)
            .ok()
            .filter(|_| file != "-")
            .map_or("more than 8 MiB".to_string(), |m| {
                format!("{} bytes ({:.1} MiB)", m.len(), m.len() as f64 / 1048576.0)
            });
        return Err(Error::new(
            ErrorKind::Limit,
            label(file),
            format!(
                "the file is {size}; at most {} bytes (8 MiB) are accepted",
                virtwork::MAX_FILE_SIZE
            ),
        )
        .hint("is this the problem file you meant? a problem file is a few kilobytes"));
    }
    Ok(text)
}

/// How messages name a file: its path, or `<stdin>` for `-`.
fn label(file: &str) -> String {
    if file == "-" {
        "<stdin>".to_string()
    } else {
        file.to_string()
    }
}

/// The error with the file it is about in front of its place (a place that is a command-line
/// flag is left as it is), so that every message names the file.
fn in_file(mut e: Error, file: &str) -> Error {
    let name = label(file);
    let one = |e: &mut Error| {
        if e.path.is_empty() {
            e.path = name.clone();
        } else if !e.path.starts_with("--") && !e.path.starts_with(&name) {
            e.path = format!("{name}: {}", e.path);
        }
    };
    one(&mut e);
    for m in &mut e.more {
        one(m);
    }
    e
}

/// Applies `--set NAME=VALUE` overrides; the library's errors get the flag as their place.
fn apply_sets(problem: &mut Problem, sets: &[String]) -> Result<(), Error> {
    for s in sets {
        let (name, v) = parse_set(s)?;
        problem.set_parameter(&name, v).map_err(|mut e| {
            e.path = "--set".to_string();
            e
        })?;
    }
    Ok(())
}

/// `NAME = ANSWER` of `--answer`.
fn parse_answer(s: &str) -> Result<(String, String), Error> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.trim().to_string())),
        _ => Err(Error::new(
            ErrorKind::Invalid,
            "--answer",
            format!("\"{s}\" is not NAME = ANSWER"),
        )
        .hint("for example --answer 'R = F/(2*tan(theta))'")),
    }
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
        .hint("a value is a number or an expression without names, such as 45 deg or 2*pi/3")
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
            secret_file,
            json,
            csv,
            format,
            output,
            set,
        } => {
            let format = if json { Some(Format::Json) } else { format };
            check(CheckArgs {
                file,
                answer,
                answers,
                submissions,
                exercise,
                secret_file,
                format,
                csv,
                output,
                set,
            })
        }
        Command::Grade { platform, root } => {
            let (var, default) = match platform {
                Platform::Gradescope => ("VIRTWORK_AUTOGRADER_ROOT", "/autograder"),
                Platform::Prairielearn => ("VIRTWORK_GRADE_ROOT", "/grade"),
            };
            let root = root.map_or_else(
                || check::platform::root_from_env(var, default),
                std::path::PathBuf::from,
            );
            let written = match platform {
                Platform::Gradescope => check::platform::run_gradescope(&root),
                Platform::Prairielearn => check::platform::run_prairielearn(&root),
            };
            match written {
                Ok(path) => {
                    eprintln!("wrote {}", path.display());
                    Ok(0)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    Ok(1)
                }
            }
        }
        Command::Draw(a) => draw_command(a),
        Command::Sweep(a) => sweep_command(a),
        Command::Energy(a) => energy_command(a),
        Command::Modes(a) => modes_command(a),
        Command::Simulate(a) => simulate_command(a),
        Command::Schema => {
            emit(&format!("{}\n", virtwork::format::schema_json()));
            Ok(0)
        }
        Command::Solve(a) => solve_command(a),
    }
}

/// The command-line flag an error of the pictures' library calls is about: the library names
/// the option (`fbd`), the command line its flag (`--fbd`); `--param`'s ends are `--param` too.
fn as_flag(mut e: Error) -> Error {
    let flag = match e.path.as_str() {
        "fbd" | "displacements" | "steps" | "range" | "coordinate" | "plot" => {
            Some(format!("--{}", e.path))
        }
        "parameter" => Some("--param".to_string()),
        _ => None,
    };
    if let Some(f) = flag {
        e.path = f;
    }
    e
}

/// Reads and validates a problem file with the `--set` overrides and `--guess` starts.
fn load_problem(file: &str, start: &Start) -> Result<Problem, Error> {
    let (set, guess) = (&start.set, &start.guess);
    let text = read_input(file)?;
    let mut problem = Problem::from_json(&text).map_err(|e| in_file(e, file))?;
    apply_sets(&mut problem, set)?;
    for g in guess {
        let (name, v) = parse_set(g).map_err(|mut e| {
            e.path = "--guess".to_string();
            e
        })?;
        problem.set_guess(&name, v).map_err(|mut e| {
            e.path = "--guess".to_string();
            e
        })?;
    }
    Ok(problem)
}

/// FROM..TO, each end a constant expression (`10 deg`).
fn parse_range(s: &str, flag: &str) -> Result<(f64, f64), Error> {
    let Some((a, b)) = s.split_once("..") else {
        return Err(
            Error::new(ErrorKind::Invalid, flag, format!("\"{s}\" is not FROM..TO"))
                .hint("for example '10 deg..80 deg' or 0.5..2"),
        );
    };
    let end = |v: &str, which: &str| {
        virtwork::expr::eval_constant(v.trim()).map_err(|e| {
            Error::new(
                ErrorKind::Expression,
                flag,
                format!("the range's {which} {e}"),
            )
            .hint("an end is a number or an expression without names, such as 45 deg or 2*pi/3")
        })
    };
    Ok((end(a, "start")?, end(b, "end")?))
}

/// Writes `text` to the file `path`, or to standard output without one.
fn write_output(path: Option<&str>, text: &str) -> Result<(), Error> {
    match path {
        Some(p) if p != "-" => std::fs::write(p, text).map_err(|e| {
            Error::new(ErrorKind::Invalid, p, format!("cannot write: {e}"))
                .hint("is the folder there, and may it be written?")
        }),
        _ => {
            emit(text);
            Ok(())
        }
    }
}

/// `virtwork draw`.
fn draw_command(a: DrawArgs) -> Result<u8, Error> {
    let DrawArgs {
        file,
        output,
        reactions,
        fbd,
        displacements,
        start,
    } = a;
    let mut problem = load_problem(&file, &start)?;
    if let Some(q) = &displacements {
        problem
            .show_displacements(std::slice::from_ref(q))
            .map_err(|mut e| {
                e.path = "--displacements".to_string();
                e
            })?;
    }
    let solution = problem.solve().map_err(|e| in_file(e, &file))?;
    let options = virtwork::draw::DrawOptions {
        reactions,
        fbd: fbd.map(|b| {
            if b == "all" {
                virtwork::draw::Fbd::All
            } else {
                virtwork::draw::Fbd::Body(b)
            }
        }),
        displacements,
    };
    let drawing = problem.draw(&solution, &options).map_err(as_flag)?;
    write_output(output.as_deref(), &drawing.svg)?;
    Ok(0)
}

/// `virtwork sweep`.
fn sweep_command(a: SweepArgs) -> Result<u8, Error> {
    let SweepArgs {
        file,
        param,
        steps,
        start,
        out: TableOutput { csv, json, plot },
    } = a;
    let problem = load_problem(&file, &start)?;
    let (name, range) = param.split_once('=').ok_or_else(|| {
        Error::new(
            ErrorKind::Invalid,
            "--param",
            format!("\"{param}\" is not NAME=FROM..TO"),
        )
        .hint("for example --param theta='10 deg..80 deg'")
    })?;
    let (from, to) = parse_range(range, "--param")?;
    let path = problem
        .sweep(name.trim(), from, to, steps)
        .map_err(|e| in_file(as_flag(e), &file))?;
    if let Some(out) = &plot {
        write_output(
            Some(out),
            &virtwork::plot::sweep_svg(&path).map_err(as_flag)?,
        )?;
    }
    if csv {
        emit(&path.csv());
    } else if json {
        emit_json(&path)?;
    } else {
        emit(&path.text());
    }
    Ok(if path.rows.iter().any(|r| r.error.is_none()) {
        0
    } else {
        1
    })
}

/// `virtwork energy`.
fn energy_command(a: EnergyArgs) -> Result<u8, Error> {
    let EnergyArgs {
        file,
        coordinate,
        range,
        steps,
        start,
        out: TableOutput { csv, json, plot },
    } = a;
    let problem = load_problem(&file, &start)?;
    let range = range
        .as_deref()
        .map(|r| parse_range(r, "--range"))
        .transpose()?;
    let curve = problem
        .energy(&coordinate, range, steps)
        .map_err(|e| in_file(as_flag(e), &file))?;
    if let Some(out) = &plot {
        write_output(
            Some(out),
            &virtwork::plot::energy_svg(&curve).map_err(as_flag)?,
        )?;
    }
    if csv {
        emit(&curve.csv());
    } else if json {
        emit_json(&curve)?;
    } else {
        emit(&curve.text());
    }
    Ok(0)
}

/// `virtwork modes`.
fn modes_command(a: ModesArgs) -> Result<u8, Error> {
    let problem = load_problem(&a.file, &a.start)?;
    let TableOutput { csv, json, plot } = a.out;
    if let Some(forced) = &a.forced {
        let (name, range) = forced.split_once('=').ok_or_else(|| {
            Error::new(
                ErrorKind::Invalid,
                "--forced",
                format!("\"{forced}\" is not NAME=FROM..TO"),
            )
            .hint("for example --forced omega=0.5..20")
        })?;
        let (from, to) = parse_range(range, "--forced")?;
        let r = problem
            .forced_response(name.trim(), from, to, a.steps)
            .map_err(|e| in_file(as_flag(e), &a.file))?;
        if let Some(out) = &plot {
            write_output(
                Some(out),
                &virtwork::plot::response_svg(&r).map_err(as_flag)?,
            )?;
        }
        if csv {
            emit(&r.csv());
        } else if json {
            emit_json(&r)?;
        } else {
            emit(&r.text());
        }
        return Ok(0);
    }
    if csv || plot.is_some() {
        return Err(Error::new(
            ErrorKind::Invalid,
            if csv { "--csv" } else { "--plot" },
            "a table and a plot are of the forced response: give --forced NAME=FROM..TO",
        ));
    }
    let modes = problem.modes().map_err(|e| in_file(as_flag(e), &a.file))?;
    if json {
        emit_json(&modes)?;
    } else {
        emit(&modes.text());
    }
    Ok(0)
}

/// `virtwork simulate`.
fn simulate_command(a: SimulateArgs) -> Result<u8, Error> {
    if !(a.tolerance > 0.0 && a.tolerance < 1e-2) {
        return Err(Error::new(
            ErrorKind::Invalid,
            "--tolerance",
            "the tolerance must be in (0, 0.01)",
        ));
    }
    let problem = load_problem(&a.file, &a.start)?;
    let sim = problem
        .simulate(a.to, a.dt, a.tolerance)
        .map_err(|e| in_file(as_flag(e), &a.file))?;
    if a.csv {
        emit(&sim.csv());
    } else if a.json {
        emit_json(&sim)?;
    } else {
        emit(&sim.text());
    }
    Ok(0)
}

/// `virtwork solve`.
fn solve_command(a: SolveArgs) -> Result<u8, Error> {
    let SolveArgs {
        file,
        json,
        format,
        reaction,
        all,
        displacements,
        start,
    } = a;
    let mut problem = load_problem(&file, &start)?;
    problem
        .show_displacements(&displacements)
        .map_err(|mut e| {
            e.path = "--displacements".to_string();
            e
        })?;
    let format = if json {
        SolveFormat::Json
    } else {
        format.unwrap_or(SolveFormat::Text)
    };
    if all {
        if matches!(
            format,
            SolveFormat::Md | SolveFormat::Tex | SolveFormat::Html
        ) {
            return Err(Error::new(
                ErrorKind::Invalid,
                "--format",
                "a solution sheet is of one equilibrium; --all lists several",
            )
            .hint("solve with --guess NAME=VALUE near one of them for its sheet"));
        }
        return solve_all(&problem, &file, format == SolveFormat::Json);
    }
    let options = problem.report_options(&reaction).map_err(|mut e| {
        e.path = "--reaction".to_string();
        e
    })?;
    let solution = problem.solve().map_err(|e| in_file(e, &file))?;
    let drawing = match format {
        SolveFormat::Html => {
            Some(problem.draw(&solution, &virtwork::draw::DrawOptions::default())?)
        }
        _ => None,
    };
    // the problem (its model and the sparse engine's kept analyses) is not needed to write
    // the answer out: it is freed on another core while the answer is written (a mechanism of
    // 10⁴ bodies takes milliseconds to free), here where no thread is to be had
    let _ = std::thread::Builder::new().spawn(move || drop(problem));
    use virtwork::sheet::{sheet, SheetFormat};
    match format {
        SolveFormat::Json => emit_json(&solution)?,
        SolveFormat::Text => emit(&virtwork::report::text(&solution, &options)),
        SolveFormat::Md => emit(&sheet(&solution, &options, SheetFormat::Markdown, None)),
        SolveFormat::Tex => emit(&sheet(&solution, &options, SheetFormat::Latex, None)),
        SolveFormat::Html => emit(&sheet(
            &solution,
            &options,
            SheetFormat::Html,
            drawing.as_ref().map(|d| d.svg.as_str()),
        )),
    }
    if !solution.slack_tethers.is_empty() {
        eprintln!(
            "error: no equilibrium as posed: {} would have to push (negative tension); a tether goes slack",
            virtwork::error::quoted_list(solution.slack_tethers.iter().map(String::as_str))
        );
        eprintln!("hint: reverse the tether (anchor it on the other side) or change the loads");
        return Ok(exit_code(ErrorKind::NoEquilibrium));
    }
    let code = if solution.cross_check.agrees {
        0
    } else {
        eprintln!(
            "error: the Newton–Euler cross-check disagrees with virtual work (max relative discrepancy {:.3e} > {:.1e})",
            solution.cross_check.max_relative_discrepancy, solution.cross_check.tolerance
        );
        exit_code(ErrorKind::CrossCheck)
    };
    // the process ends here: the answer's memory goes with it, without freeing its maps one
    // entry at a time
    std::mem::forget(solution);
    Ok(code)
}

/// `solve --all`: every equilibrium, each with its stability.
fn solve_all(problem: &Problem, file: &str, json: bool) -> Result<u8, Error> {
    let all = problem.all_equilibria().map_err(|e| in_file(e, file))?;
    if json {
        let v = serde_json::json!({ "equilibria": all });
        let s = serde_json::to_string_pretty(&v)
            .map_err(|e| Error::new(ErrorKind::Invalid, "", format!("cannot write JSON: {e}")))?;
        emit(&format!("{s}\n"));
    } else {
        let options = problem.report_options(&[])?;
        let mut out = format!(
            "{} equilibri{} found (Newton from a grid of guesses):\n",
            all.len(),
            if all.len() == 1 { "um" } else { "a" }
        );
        for (i, s) in all.iter().enumerate() {
            let values: Vec<String> = s
                .unknowns
                .iter()
                .map(|(n, v)| {
                    if options.angles.contains(n) {
                        format!("{n} = {} rad ({}°)", fmt_num(*v), fmt_num(v.to_degrees()))
                    } else {
                        format!("{n} = {}", fmt_num(*v))
                    }
                })
                .collect();
            out.push_str(&format!(
                "  {}. {}: {}\n",
                i + 1,
                values.join(", "),
                s.stability.kind
            ));
        }
        out.push_str("  (solve with --guess NAME=VALUE near one of them for its full report)\n");
        emit(&out);
    }
    Ok(if all.iter().all(|s| s.cross_check.agrees) {
        0
    } else {
        exit_code(ErrorKind::CrossCheck)
    })
}

struct CheckArgs {
    file: String,
    answer: Vec<String>,
    answers: Option<String>,
    submissions: Option<String>,
    exercise: Option<String>,
    secret_file: Option<String>,
    /// `None`: text for one submission, JSON lines for a batch.
    format: Option<Format>,
    csv: bool,
    output: Option<String>,
    set: Vec<String>,
}

fn render(format: Format, r: &check::CheckReport, c: &check::Checker) -> String {
    let pretty = |v: &serde_json::Value| serde_json::to_string_pretty(v).unwrap_or_default() + "\n";
    match format {
        Format::Text => check::text(r),
        Format::Json => serde_json::to_string_pretty(r).unwrap_or_default() + "\n",
        Format::Gradescope => pretty(&check::gradescope(r, c.gradescope_options())),
        Format::Prairielearn => pretty(&check::prairielearn(r)),
    }
}

fn read_exercise(path: &str) -> Result<virtwork::format::Exercise, Error> {
    let t = read_input(path)?;
    let t = check::limits::strip_bom(&t);
    let mut de = serde_json::Deserializer::from_str(t);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let p = e.path().to_string();
        Error::new(
            ErrorKind::Format,
            format!("{path}: {p}"),
            e.into_inner().to_string(),
        )
    })
}

/// An answers file: at most 1 MiB of JSON.
fn read_answers(path: &str) -> Result<check::Submission, Error> {
    use check::limits::{read_bounded, ReadFault};
    let limit = check::limits::MAX_ANSWERS_FILE;
    let read = if path == "-" {
        read_bounded(std::io::stdin(), limit)
    } else {
        std::fs::File::open(path)
            .map_err(ReadFault::Io)
            .and_then(|f| read_bounded(f, limit))
    };
    let text = read.map_err(|fault| match fault {
        ReadFault::Io(e) => Error::new(
            ErrorKind::Invalid,
            label(path),
            format!("cannot read the answers file: {e}"),
        ),
        ReadFault::TooLarge => Error::new(
            ErrorKind::Limit,
            label(path),
            format!("the answers file is larger than {limit} bytes (1 MiB)"),
        )
        .hint("an answers file holds a few answers: {\"R\": \"F/(2*tan(theta))\"}; grade many students with --submissions"),
        ReadFault::NotUtf8(at) => Error::new(
            ErrorKind::Format,
            label(path),
            format!("not UTF-8 text (an invalid byte at byte {at})"),
        ),
    })?;
    check::Submission::from_json(&text, &label(path))
}

/// The course secret: `--secret-file`, else VIRTWORK_SECRET.
fn read_secret(path: Option<&str>) -> Result<Option<Vec<u8>>, Error> {
    match path {
        Some(p) => std::fs::read(p)
            .map(|b| Some(b.trim_ascii().to_vec()))
            .map_err(|e| {
                Error::new(
                    ErrorKind::Invalid,
                    p,
                    format!("cannot read the secret: {e}"),
                )
            }),
        None => Ok(std::env::var("VIRTWORK_SECRET")
            .ok()
            .map(String::into_bytes)),
    }
}

fn check(a: CheckArgs) -> Result<u8, Error> {
    let text = read_input(&a.file)?;
    let mut problem = Problem::from_json(&text).map_err(|e| in_file(e, &a.file))?;
    apply_sets(&mut problem, &a.set)?;
    let exercise = match &a.exercise {
        Some(path) => Some(read_exercise(path)?),
        None => problem.file().exercise.clone(),
    };
    let mut checker =
        check::Checker::new(&problem, exercise.as_ref()).map_err(|e| in_file(e, &a.file))?;
    if let Some(secret) = read_secret(a.secret_file.as_deref())? {
        checker = checker.with_secret(&secret);
    }
    let mut sink: Box<dyn std::io::Write> = match &a.output {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(|e| {
                Error::new(
                    ErrorKind::Invalid,
                    path.as_str(),
                    format!("cannot write: {e}"),
                )
            })?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    if let Some(path) = &a.submissions {
        let format = match (a.csv, a.format.unwrap_or(Format::Json)) {
            (true, _) => check::BatchFormat::Csv,
            (_, Format::Json) => check::BatchFormat::Json,
            (_, Format::Text) => check::BatchFormat::Text,
            (_, Format::Gradescope) => check::BatchFormat::Gradescope,
            (_, Format::Prairielearn) => check::BatchFormat::Prairielearn,
        };
        let input: Box<dyn std::io::BufRead> = if path == "-" {
            Box::new(std::io::BufReader::new(std::io::stdin()))
        } else {
            Box::new(std::io::BufReader::new(std::fs::File::open(path).map_err(
                |e| {
                    Error::new(
                        ErrorKind::Invalid,
                        path.as_str(),
                        format!("cannot read the file: {e}"),
                    )
                },
            )?))
        };
        let written = check::grade_stream(&checker, input, &label(path), format, &mut sink);
        return match written {
            Ok(_) => Ok(0),
            Err(e) if e.message.contains("Broken pipe") => Ok(0),
            Err(e) => Err(e),
        };
    }
    let mut sub = match &a.answers {
        Some(path) => read_answers(path)?,
        None => check::Submission::new(),
    };
    for s in &a.answer {
        let (n, v) = parse_answer(s)?;
        sub.push(n, v);
    }
    if sub.is_empty() {
        return Err(
            Error::new(ErrorKind::Invalid, "check", "no answers given").hint(
                "give --answer 'NAME = ANSWER', --answers FILE.json or --submissions FILE.jsonl",
            ),
        );
    }
    let out = render(
        a.format.unwrap_or(Format::Text),
        &checker.check_submission(&sub),
        &checker,
    );
    if a.output.is_some() {
        sink.write_all(out.as_bytes())
            .and_then(|()| sink.flush())
            .map_err(|e| {
                Error::new(ErrorKind::Invalid, "--output", format!("cannot write: {e}"))
            })?;
    } else {
        drop(sink);
        emit(&out);
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::Pretty;
    use serde::Serialize;

    fn ours(v: &serde_json::Value) -> String {
        let mut out = Vec::new();
        let mut ser = serde_json::Serializer::with_formatter(&mut out, Pretty::default());
        v.serialize(&mut ser).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn the_pretty_layout_is_serde_jsons_byte_for_byte() {
        // empty and nested containers, and nesting deeper than one write's indent
        let mut deep = serde_json::json!({"leaf": [1, {"x": []}]});
        for i in 0..40 {
            deep = serde_json::json!({ format!("k{i}"): [deep, {}], "n": i });
        }
        for v in [
            serde_json::json!({}),
            serde_json::json!([]),
            serde_json::json!({"a": [], "b": {}, "c": [1, 2.5, "x"], "d": {"e": null}}),
            deep,
        ] {
            assert_eq!(ours(&v), serde_json::to_string_pretty(&v).unwrap());
        }
    }
}
