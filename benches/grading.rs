//! `cargo bench --bench grading`: how fast the checker grades, on one core and on all of them,
//! through the library and through the CLI, and what a hostile submission can cost.
//!
//! Targets (issue 12): ≥ 500,000 one-answer submissions per second on the tethered cart across
//! both cores; ≥ 200,000 per second end to end through the CLI on a 200,000-line batch; no
//! single hostile submission over 10 ms or 50 MB. A plain harness: each rate repeats its work
//! for a second; memory is the peak of a counting allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use virtwork::check::{BatchFormat, Checker, Submission};
use virtwork::Problem;

/// The system allocator, counting the bytes live and their peak.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
/// Counting is switched on for the hostile cases only: shared counters slow the threads.
static COUNT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNT.load(Ordering::Relaxed) {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        // SAFETY: the layout is passed on unchanged to the system allocator
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        if COUNT.load(Ordering::Relaxed) {
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        }
        // SAFETY: p was allocated by System with this layout
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn rate(what: &str, mut f: impl FnMut() -> usize) -> f64 {
    let start = Instant::now();
    let mut n = 0usize;
    while start.elapsed() < Duration::from_secs(1) {
        n += f();
    }
    let per_s = n as f64 / start.elapsed().as_secs_f64();
    println!("{what:<64} {per_s:>12.0} /s  ({:.3} µs each)", 1e6 / per_s);
    per_s
}

fn cart() -> (Problem, String) {
    let path = format!("{}/problems/tethered_cart.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("problem file");
    (Problem::from_json(&text).expect("valid problem"), path)
}

fn one(name: &str, answer: &str) -> Submission {
    Submission::from_pairs([(name.to_string(), answer.to_string())])
}

/// A batch of `n` one-answer lines, a mix of right, wrong and invalid answers.
fn batch(n: usize) -> String {
    let forms = [
        "F/(2*tan(theta))",
        "F*cot(theta)/2",
        "86.6",
        "F/tan(theta)",
        "86.60254",
        "F/(2*tan(theta)",
        "-F/(2*tan(theta))",
        "F*l/(2*tan(theta))",
    ];
    let mut s = String::with_capacity(n * 60);
    for i in 0..n {
        s.push_str(&format!(
            "{{\"id\":\"s{i}\",\"answers\":{{\"R\":\"{}\"}}}}\n",
            forms[i % forms.len()]
        ));
    }
    s
}

fn main() {
    let (p, path) = cart();
    let checker = Checker::new(&p, None).expect("checker");
    let t0 = Instant::now();
    checker.prepare().expect("draws solve");
    let info = checker.draw_info();
    println!(
        "{:<64} {:>12.3} ms (once per exercise)",
        format!(
            "checker set-up: {} draws + {} corners solved",
            info.used, info.corners
        ),
        t0.elapsed().as_secs_f64() * 1e3
    );
    // one core, the grading itself (check_one: no verdict memory)
    let tol = virtwork::check::NUMBER_TOL;
    rate(
        "one core: a right formula (file point, 8 corners, 135 draws)",
        || {
            black_box(checker.check_one("R", "F/(2*tan(theta))", 1.0, tol));
            1
        },
    );
    rate("one core: a wrong formula with its feedback", || {
        black_box(checker.check_one("R", "F*l/(2*tan(theta))", 1.0, tol));
        1
    });
    let right = one("R", "F/(2*tan(theta))");
    rate(
        "one core: a submission answered before (verdict remembered)",
        || {
            black_box(checker.check_submission(&right));
            1
        },
    );
    let number = one("R", "86.6");
    rate("one core: a right number", || {
        black_box(checker.check_submission(&number));
        1
    });
    // every core, through the library's batch grader (parse, grade, JSON line per submission)
    let text = batch(200_000);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let per_s = rate(
        &format!("all {cores} cores: a batch of one-answer submissions (library)"),
        || {
            let s = virtwork::check::grade_stream(
                &checker,
                text.as_bytes(),
                "batch",
                BatchFormat::Json,
                &mut std::io::sink(),
            )
            .expect("grades");
            s.submissions
        },
    );
    // every answer distinct: nothing remembered, each one graded
    let mut distinct = String::new();
    for i in 0..100_000 {
        let a = if i % 2 == 0 {
            format!("F/(2*tan(theta)) + {i}*0")
        } else {
            format!("86.6{i}")
        };
        distinct.push_str(&format!(
            "{{\"id\":\"d{i}\",\"answers\":{{\"R\":\"{a}\"}}}}\n"
        ));
    }
    rate(
        &format!("all {cores} cores: every answer distinct (half formulas, half numbers)"),
        || {
            let fresh = checker.clone();
            fresh.prepare().expect("draws solve");
            virtwork::check::grade_stream(
                &fresh,
                distinct.as_bytes(),
                "distinct",
                BatchFormat::Json,
                &mut std::io::sink(),
            )
            .expect("grades")
            .submissions
        },
    );
    println!(
        "target: ≥ 500000 one-answer submissions/s across the cores — {}",
        if per_s >= 500_000.0 { "met" } else { "NOT met" }
    );
    // end to end through the CLI, when the release binary is there
    let exe = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/virtwork");
    if exe.exists() {
        let file =
            std::env::temp_dir().join(format!("virtwork-batch-{}.jsonl", std::process::id()));
        std::fs::write(&file, &text).expect("temporary file");
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let out = std::process::Command::new(&exe)
                .args(["check", &path, "--submissions"])
                .arg(&file)
                .stdout(std::process::Stdio::null())
                .status()
                .expect("runs");
            assert!(out.success());
            best = best.min(t.elapsed().as_secs_f64());
        }
        let _ = std::fs::remove_file(&file);
        let per_s = 200_000.0 / best;
        println!(
            "{:<64} {per_s:>12.0} /s  ({:.3} s for 200000 lines)",
            "CLI end to end: check --submissions, 200000 lines", best
        );
        println!(
            "target: ≥ 200000 lines/s through the CLI — {}",
            if per_s >= 200_000.0 { "met" } else { "NOT met" }
        );
    } else {
        println!("(build target/release/virtwork to time the CLI end to end)");
    }
    hostile(&checker);
}

/// The costliest submissions we can write within the limits: time and peak memory of each.
fn hostile(checker: &Checker) {
    use virtwork::check::limits::{MAX_ANSWERS, MAX_ANSWER_LEN};
    let long = {
        let mut f = String::from("F");
        while f.len() + 16 < MAX_ANSWER_LEN {
            f.push_str("+sin(theta*l)*F");
        }
        f
    };
    let deep = format!("{}F{}", "(".repeat(60), ")".repeat(60));
    let mut cases: Vec<(&str, String)> = Vec::new();
    let json_of = |pairs: Vec<(String, String)>| {
        let m: serde_json::Map<String, serde_json::Value> = pairs
            .into_iter()
            .map(|(k, v)| (k, serde_json::Value::String(v)))
            .collect();
        serde_json::json!({ "id": "x", "answers": m }).to_string()
    };
    cases.push((
        "100 long formulas to V, Q and dx steps",
        json_of(
            (0..MAX_ANSWERS)
                .map(|i| {
                    let name = match i % 4 {
                        0 => "V".to_string(),
                        1 => "Q_theta".to_string(),
                        2 => format!("dx_C/dtheta{}", " ".repeat(i)),
                        _ => format!("equilibrium{}", " ".repeat(i)),
                    };
                    (name, long.clone())
                })
                .collect(),
        ),
    ));
    cases.push((
        "one 1000-byte formula for R (wrong: feedback)",
        json_of(vec![("R".to_string(), long.clone())]),
    ));
    cases.push((
        "a formula nested 60 deep",
        json_of(vec![("R".to_string(), deep)]),
    ));
    cases.push(("a 1 MiB line of 90000 answers", {
        let pairs: Vec<(String, String)> = (0..90_000)
            .map(|i| (format!("a{i}"), "1".to_string()))
            .collect();
        let s = json_of(pairs);
        s[..s.len().min(1024 * 1024 - 2)].to_string() + "}}"
    }));
    cases.push((
        "duplicate keys and terminal escapes",
        r#"{"id":"\u001b[2J","answers":{"R\u001b[2J":"1","R":"F","R":"2"}}"#.to_string(),
    ));
    let mut worst = (0.0f64, 0usize);
    for (what, line) in cases {
        // a fresh checker (its verdict memory empty), draws solved: the submission's own cost
        let fresh = checker.clone();
        fresh.prepare().expect("draws solve");
        LIVE.store(0, Ordering::Relaxed);
        PEAK.store(0, Ordering::Relaxed);
        COUNT.store(true, Ordering::Relaxed);
        let before = 0;
        let t = Instant::now();
        let mut out = Vec::new();
        virtwork::check::grade_stream(&fresh, line.as_bytes(), "x", BatchFormat::Json, &mut out)
            .expect("grades");
        let ms = t.elapsed().as_secs_f64() * 1e3;
        COUNT.store(false, Ordering::Relaxed);
        let mb = PEAK.load(Ordering::Relaxed).saturating_sub(before) as f64 / 1048576.0;
        println!("hostile: {what:<56} {ms:>8.3} ms {mb:>8.2} MB");
        worst = (worst.0.max(ms), worst.1.max((mb * 1048576.0) as usize));
    }
    println!(
        "target: no hostile submission over 10 ms or 50 MB — {} (worst {:.3} ms, {:.2} MB)",
        if worst.0 <= 10.0 && worst.1 <= 50 << 20 {
            "met"
        } else {
            "NOT met"
        },
        worst.0,
        worst.1 as f64 / 1048576.0
    );
}
