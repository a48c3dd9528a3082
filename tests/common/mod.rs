//! Helpers shared by the integration tests.
#![allow(dead_code)]

use virtwork::{Problem, Solution};

/// The bundled problem files (every one in problems/; `every_bundled_problem_solves_and_cross_checks`
/// in tests/reference.rs checks that none is missing from this list).
pub const BUNDLED: &[&str] = &[
    "hanging_bar.json",
    "tethered_cart.json",
    "cart_pendulum.json",
    "bead_on_wire.json",
    "rod_pivot.json",
    "two_bar_pendulum.json",
    "slider_crank.json",
    "welded_bracket.json",
    "roof_truss.json",
    "pratt_truss.json",
    "beam.json",
    "a_frame.json",
    "three_bar_truss.json",
    "cart_pendulum_dynamics.json",
];

/// Loads a bundled problem file.
pub fn problem(name: &str) -> Problem {
    let path = format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Problem::from_json(&text).unwrap_or_else(|e| panic!("{path}:\n{e}"))
}

/// Relative difference against a reference value.
pub fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(f64::MIN_POSITIVE)
}

/// Asserts got ≈ want to a relative tolerance, printing both.
#[track_caller]
pub fn close(what: &str, got: f64, want: f64, tol: f64) {
    let r = if want == 0.0 {
        got.abs()
    } else {
        rel(got, want)
    };
    assert!(
        r <= tol,
        "{what}: expected {want:.17e}, got {got:.17e} (relative {r:.2e} > {tol:.0e})"
    );
}

/// The parameter set given in the file, then `n` seeded random draws inside the ranges.
pub fn parameter_sets(p: &Problem, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut out = vec![p.parameter_values().expect("given values")];
    out.extend(p.parameter_draws(seed, n).expect("draws"));
    out
}

/// Solves at every parameter set and hands each (values, solution) to `check`.
pub fn for_each_draw(name: &str, n: usize, mut check: impl FnMut(&dyn Fn(&str) -> f64, &Solution)) {
    let p = problem(name);
    for params in parameter_sets(&p, n, 0x5eed ^ name.len() as u64) {
        let sol = p
            .solve_at(&params)
            .unwrap_or_else(|e| panic!("{name} at {params:?}:\n{e}"));
        let get = |n: &str| params[p.parameter_index(n).expect("parameter")];
        assert!(
            sol.cross_check.agrees,
            "{name} at {params:?}: cross-check failed ({:.2e})",
            sol.cross_check.max_relative_discrepancy
        );
        check(&get, &sol);
    }
}

/// Runs the `virtwork` binary with `args` and `stdin` on its standard input; its exit status
/// and what it wrote.
pub fn run_cli(args: &[&str], stdin: &str) -> std::process::Output {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_virtwork"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run virtwork");
    child
        .stdin
        .take()
        .expect("a piped stdin")
        .write_all(stdin.as_bytes())
        .expect("write the problem");
    child.wait_with_output().expect("virtwork's output")
}

/// A temporary directory of this test process, removed with everything in it when dropped (also
/// when the test fails and unwinds), so that test runs leave nothing behind in the system's
/// temporary directory.
pub struct Scratch(std::path::PathBuf);

impl Scratch {
    /// A fresh, empty directory `virtwork-{tag}-{pid}` in the system's temporary directory.
    pub fn new(tag: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("virtwork-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        Scratch(dir)
    }

    /// The directory.
    pub fn path(&self) -> &std::path::Path {
        &self.0
    }

    /// Writes `bytes` to the file `name` in the directory and returns its path.
    pub fn file(&self, name: &str, bytes: impl AsRef<[u8]>) -> std::path::PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
