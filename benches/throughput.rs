//! `cargo bench`: how fast virtwork solves the bundled problems and grades submissions.
//!
//! A plain timing harness (no extra dependency): each measurement repeats its work until at
//! least a second has passed and reports the rate. The checker target from issue 4 is
//! ≥ 5,000 submissions per second per core on the tethered cart (benches/grading.rs measures
//! the checker across the cores and through the CLI).

#[allow(dead_code)]
#[path = "../examples/chain.rs"]
mod chain_example;

#[allow(dead_code)]
#[path = "../examples/scissor.rs"]
mod scissor_example;

#[allow(dead_code)]
#[path = "../examples/truss.rs"]
mod truss_example;

/// The CLI's allocator (src/main.rs), so that these figures are what `virtwork` runs; a library
/// user's own binary chooses its allocator (README, "Benchmarks and fuzzing").
#[cfg(feature = "cli")]
#[path = "../src/allocator.rs"]
// the module's test runs with the binary's (a bench without the harness drops `#[test]`s)
#[cfg_attr(test, allow(unused_imports))]
mod allocator;
#[cfg(feature = "cli")]
#[global_allocator]
static ALLOCATOR: allocator::Mimalloc = allocator::Mimalloc;

use indexmap::IndexMap;
use std::hint::black_box;
use std::time::{Duration, Instant};
use virtwork::check::Checker;
use virtwork::Problem;

fn rate<F: FnMut() -> usize>(what: &str, mut f: F) -> f64 {
    let start = Instant::now();
    let mut n = 0usize;
    while start.elapsed() < Duration::from_secs(1) {
        n += f();
    }
    let per_s = n as f64 / start.elapsed().as_secs_f64();
    println!("{what:<58} {per_s:>12.0} /s  ({:.3} µs each)", 1e6 / per_s);
    per_s
}

fn load(name: &str) -> Problem {
    let path = format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"));
    Problem::from_json(&std::fs::read_to_string(path).expect("problem file"))
        .expect("valid problem")
}

/// A chain of n links pinned at (0, 0) and (0.7 L, 0), guessed as a V.
fn chain(n: usize) -> String {
    let s = 1.0 / n as f64;
    let guess = |k: usize| if 2 * k < n { -0.8 } else { 0.8 };
    let bodies: Vec<String> = (0..n)
        .map(|k| {
            format!(
                r#"{{"name":"L{k}","type":"bar","length":{s},"guess":{{"angle":{}}}}}"#,
                guess(k)
            )
        })
        .collect();
    let mut joints = vec![r#"{"type":"pivot","point":"L0.start","at":[0,0]}"#.to_string()];
    for k in 1..n {
        joints.push(format!(
            r#"{{"type":"pin","points":["L{}.end","L{k}.start"]}}"#,
            k - 1
        ));
    }
    joints.push(format!(
        r#"{{"type":"pivot","point":"L{}.end","at":[0.7,0]}}"#,
        n - 1
    ));
    let loads: Vec<String> = (0..n)
        .map(|k| format!(r#"{{"type":"force","point":"L{k}.center","vector":[0,-1]}}"#))
        .collect();
    let coords: Vec<String> = (0..n - 2)
        .map(|k| {
            format!(
                r#"{{"name":"q{k}","type":"angle","body":"L{k}","guess":{}}}"#,
                guess(k)
            )
        })
        .collect();
    let unknowns: Vec<String> = (0..n - 2).map(|k| format!("\"q{k}\"")).collect();
    format!(
        r#"{{"bodies":[{}],"joints":[{}],"loads":[{}],"coordinates":[{}],"unknowns":[{}]}}"#,
        bodies.join(","),
        joints.join(","),
        loads.join(","),
        coords.join(","),
        unknowns.join(",")
    )
}

fn main() {
    // the harness is also run by `cargo test --benches` with --bench absent: keep it short then
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    println!(
        "single thread; {} cores on this machine; allocator: {}",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        if cfg!(feature = "cli") {
            "mimalloc (as the CLI)"
        } else {
            "the system's"
        }
    );
    for name in [
        "hanging_bar.json",
        "tethered_cart.json",
        "cart_pendulum.json",
        "bead_on_wire.json",
        "rod_pivot.json",
        "two_bar_pendulum.json",
    ] {
        let p = load(name);
        rate(&format!("solve + cross-check {name}"), || {
            black_box(p.solve().expect("solves"));
            1
        });
    }
    for n in [10usize, 30] {
        let chain = chain(n);
        let p = Problem::from_json(&chain).expect("chain");
        rate(
            &format!("solve a hanging chain of {n} links (closed, {} DOF)", n - 2),
            || {
                black_box(p.solve().expect("solves"));
                1
            },
        );
    }
    closed_chains();
    trusses();
    let p = load("tethered_cart.json");
    let t0 = Instant::now();
    let checker = Checker::new(&p, None).expect("checker");
    println!(
        "{:<58} {:>12.3} ms (once per exercise)",
        "checker set-up: the file's point (draws: when a formula needs them)",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let forms = [
        "F/(2*tan(theta))",
        "F*cot(theta)/2",
        "F/tan(theta)",
        "-F/(2*tan(theta))",
        "F*tan(theta)/2",
        "86.6",
        "F/(2*tan(theta)",
        "F*l/(2*tan(theta))",
    ];
    let subs: Vec<IndexMap<String, String>> = (0..1000)
        .map(|i| {
            let mut m = IndexMap::new();
            m.insert("R".to_string(), forms[i % forms.len()].to_string());
            m
        })
        .collect();
    let mut i = 0;
    let per_s = rate(
        "grade one-answer submissions (mix: right, wrong, invalid)",
        || {
            black_box(checker.check(&subs[i % subs.len()]));
            i += 1;
            1
        },
    );
    let right: IndexMap<String, String> =
        [("R".to_string(), "F/(2*tan(theta))".to_string())].into();
    rate(
        "grade a right formula (file point, corners, 135 draws)",
        || {
            black_box(checker.check(&right));
            1
        },
    );
    let wrong: IndexMap<String, String> =
        [("R".to_string(), "F*l/(2*tan(theta))".to_string())].into();
    rate("grade a wrong formula with feedback", || {
        black_box(checker.check(&wrong));
        1
    });
    println!(
        "target: ≥ 5000 submissions/s per core — {}",
        if per_s >= 5000.0 { "met" } else { "NOT met" }
    );
}

/// The best of `reps` runs of `f`, in seconds, with its result.
fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(v);
    }
    // reps ≥ 1: the loop ran
    (best, out.expect("at least one run"))
}

/// The best of `reps` first solves: each of a fresh copy of `p`, which has kept no analysis
/// (a problem keeps the sparse engine's analyses from one solve to the next; the figures
/// beside this are repeated solves of one problem).
fn best_first_solve(reps: usize, p: &Problem) -> f64 {
    let copies: Vec<Problem> = (0..reps.max(1)).map(|_| p.clone()).collect();
    copies
        .into_iter()
        .map(|c| {
            let t = Instant::now();
            let sol = c.solve().expect("solves");
            let elapsed = t.elapsed().as_secs_f64();
            black_box(sol);
            elapsed
        })
        .fold(f64::INFINITY, f64::min)
}

/// Pratt trusses (examples/truss.rs) of 10 to 10⁴ members on the sparse engine: a structure's
/// solve, its free-body member forces and reactions.
fn trusses() {
    println!(
        "Pratt truss (a structure: 0 degrees of freedom), sparse engine: solve + member forces"
    );
    for panels in [25usize, 250, 2_500] {
        let text =
            truss_example::pratt(panels).replacen('{', r#"{"settings": {"engine": "maximal"},"#, 1);
        let p = Problem::from_json(&text).expect("truss");
        let reps = if panels <= 250 { 10 } else { 3 };
        let (t, sol) = best_of(reps, || p.solve().expect("solves"));
        let first = best_first_solve(reps, &p);
        println!(
            "  {:>5} members: {:>10.3} ms, first solve {:>10.3} ms  (cross-check {})",
            sol.members.len(),
            t * 1e3,
            first * 1e3,
            if sol.cross_check.agrees {
                "agrees"
            } else {
                "DISAGREES"
            }
        );
    }
}

/// The closed hanging chain of REFERENCE-PROBLEMS §7 (examples/chain.rs) by the sparse engine:
/// solve + cross-check + stability (repeated solves of one problem, which keeps its analyses,
/// and first solves), then end to end as the CLI runs it (parse, solve, JSON).
fn closed_chains() {
    println!("closed hanging chain (§7), sparse engine: solve + cross-check + stability");
    let mut times = Vec::new();
    for n in [10usize, 100, 1_000, 10_000, 100_000] {
        let text = chain_example::chain(n);
        let text = text.replacen('{', r#"{"settings": {"engine": "maximal"},"#, 1);
        let p = Problem::from_json(&text).expect("chain");
        let reps = if n <= 1_000 {
            20
        } else if n <= 10_000 {
            5
        } else {
            2
        };
        let (t, sol) = best_of(reps, || p.solve().expect("solves"));
        let first = best_first_solve(reps, &p);
        println!(
            "  N = {n:>6}: {:>10.3} ms, first solve {:>10.3} ms  ({} iterations, {}, cross-check {})",
            t * 1e3,
            first * 1e3,
            sol.solver.iterations,
            sol.stability.kind,
            if sol.cross_check.agrees {
                "agrees"
            } else {
                "DISAGREES"
            }
        );
        times.push((n as f64, t));
        if n == 10_000 {
            let (t, len) = best_of(3, || {
                let p = Problem::from_json(&text).expect("chain");
                let sol = p.solve().expect("solves");
                serde_json::to_string(&sol).expect("json").len()
            });
            println!(
                "  N = {n:>6} end to end (parse + solve + JSON, {:.1} MB out): {:.3} ms",
                len as f64 / 1e6,
                t * 1e3
            );
        }
    }
    let at = |n: f64| {
        times
            .iter()
            .find(|(m, _)| *m == n)
            .map_or(f64::NAN, |x| x.1)
    };
    let exponent = (at(1e5) / at(1e3)).ln() / (1e5f64 / 1e3).ln();
    println!("  cost exponent over N = 10³ … 10⁵: {exponent:.2}");
    // many closed loops, one degree of freedom, an unknown actuator force: P = N W cot θ
    for n in [100usize, 1_000] {
        let p = Problem::from_json(&scissor_example::scissor(n)).expect("scissor");
        let (t, sol) = best_of(5, || p.solve().expect("solves"));
        let first = best_first_solve(5, &p);
        let want = n as f64 * 100.0 / 50f64.to_radians().tan();
        println!(
            "  scissor lift, {n} stages ({} bars, {n} loops): {:>10.3} ms, first solve {:>10.3} ms  (P relative error {:.1e})",
            2 * n,
            t * 1e3,
            first * 1e3,
            (sol.unknowns["P"] - want).abs() / want
        );
    }
}
