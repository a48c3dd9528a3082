//! The sparse maximal-coordinate engine (issue 9): the closed hanging chain against the
//! discrete catenary at growing sizes, the bundled problems against the dense path, the
//! virtual-work table for the coordinates asked, and its errors.

mod common;

#[allow(dead_code)]
#[path = "../examples/chain.rs"]
mod chain_example;

#[allow(dead_code)]
#[path = "../examples/scissor.rs"]
mod scissor_example;

use serde_json::{json, Value};
use virtwork::{ErrorKind, Problem, Solution};

/// The chain of examples/chain.rs: total length 1.5, span 1, weight 1 per unit length.
const TOTAL: f64 = 1.5;
const SPAN: f64 = 1.0;

/// The discrete catenary computed independently of the solver: tan φ_k = (k − (N+1)/2)·w/H
/// with w = s the weight of a link, H by bisection on the span Σ s cos φ_k = D.
fn catenary(n: usize) -> (Vec<f64>, f64) {
    let s = TOTAL / n as f64;
    let angles = |h: f64| -> Vec<f64> {
        (1..=n)
            .map(|k| ((k as f64 - (n as f64 + 1.0) / 2.0) * s / h).atan())
            .collect()
    };
    let span = |h: f64| angles(h).iter().map(|p| s * p.cos()).sum::<f64>();
    let (mut lo, mut hi) = (1e-12, 1e6);
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if span(mid) < SPAN {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let h = 0.5 * (lo + hi);
    (angles(h), h)
}

/// How far the solution's joints are from the discrete catenary of `n` links (largest
/// coordinate difference), and the catenary's horizontal force H.
fn from_catenary(sol: &Solution, n: usize) -> (f64, f64) {
    let (exact, h) = catenary(n);
    let s = TOTAL / n as f64;
    let (mut x, mut y, mut worst) = (0.0f64, 0.0f64, 0.0f64);
    for (k, phi) in exact.iter().enumerate() {
        let pose = &sol.poses[&format!("L{k}")];
        worst = worst.max((pose.x - x).abs()).max((pose.y - y).abs());
        x += s * phi.cos();
        y += s * phi.sin();
    }
    (worst, h)
}

/// The problem text with `settings` added (as text: a round trip through `Value` would sort
/// the parameters, whose order matters).
fn with_settings(text: &str, settings: Value) -> String {
    assert!(!text.contains("\"settings\""));
    let at = text.find('{').unwrap() + 1;
    format!("{}\"settings\": {settings},{}", &text[..at], &text[at..])
}

fn solve_text(text: &str) -> Solution {
    Problem::from_json(text)
        .unwrap_or_else(|e| panic!("{e}"))
        .solve()
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_loose_tolerance_on_a_long_chain_still_gives_the_catenary_to_round_off() {
    // at 10⁻⁹ the residual alone would stop one iteration early, at 2.5·10⁻¹⁰, with the
    // joints 1.2·10⁻⁸·L from the catenary (measured without the error estimate): the estimate
    // there, above the tolerance, takes one more step
    let n = 1000;
    let text = with_settings(
        &chain_example::chain(n),
        json!({ "engine": "maximal", "tolerance": 1e-9 }),
    );
    let sol = solve_text(&text);
    let (worst, h) = from_catenary(&sol, n);
    assert!(
        worst <= 1e-12 * TOTAL,
        "a joint is {worst:.3e} from the catenary"
    );
    common::close("A.fx", -sol.cross_check.reactions["A"].fx, h, 1e-12);
    let reason = &sol.solver.stopping_reason;
    assert!(reason.contains("one more step taken"), "{reason}");
    assert!(reason.contains("above it"), "{reason}");
    // the answer's own estimate is at round-off; the default tolerance needs no extra step
    let estimate = sol.solver.error_estimate.expect("an error estimate");
    assert!(estimate < 1e-12, "estimate {estimate:e}");
    let sol = solve_text(&with_settings(
        &chain_example::chain(n),
        json!({ "engine": "maximal" }),
    ));
    assert!(!sol.solver.stopping_reason.contains("one more step"));
    assert_eq!(sol.solver.iterations, 5);
    assert!(sol.solver.error_estimate.is_some_and(|e| e < 1e-12));
}

#[test]
fn the_closed_chain_is_the_discrete_catenary_at_every_size() {
    let mut iterations = Vec::new();
    for n in [10usize, 100, 1000] {
        // 1000 links take the sparse engine by themselves; the smaller ones are sent to it
        let text = with_settings(&chain_example::chain(n), json!({ "engine": "maximal" }));
        let sol = solve_text(&text);
        let (worst, h) = from_catenary(&sol, n);
        assert!(
            worst <= 1e-12 * TOTAL,
            "N = {n}: a joint is {worst:.3e} from the catenary"
        );
        // the horizontal force H at both supports, the vertical ones carry half the weight each
        let r = &sol.cross_check.reactions;
        common::close(&format!("N = {n}: A.fx"), -r["A"].fx, h, 1e-10);
        common::close(&format!("N = {n}: B.fx"), r["B"].fx, h, 1e-10);
        common::close(&format!("N = {n}: A.fy"), r["A"].fy, TOTAL / 2.0, 1e-10);
        // the multipliers are the reactions by virtual work
        common::close(
            &format!("N = {n}: A.x by virtual work"),
            -r["A"].by_virtual_work["x"],
            h,
            1e-10,
        );
        assert_eq!(sol.stability.kind, "stable", "N = {n}");
        assert!(sol.cross_check.agrees, "N = {n}");
        assert!(
            sol.solver.iterations <= 12,
            "N = {n}: {} iterations",
            sol.solver.iterations
        );
        iterations.push(sol.solver.iterations);
    }
    // the iteration count does not grow with the size
    assert!(
        iterations.windows(2).all(|w| w[1] <= w[0] + 1),
        "iterations {iterations:?}"
    );
}

#[test]
fn the_bundled_problems_agree_between_the_engines() {
    for name in common::BUNDLED {
        let path = format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("\"stiffness\": \"EA") {
            // elastic members: maximal coordinates only (tests/elastic.rs refuses "reduced")
            continue;
        }
        let dense = solve_text(&with_settings(&text, json!({ "engine": "reduced" })));
        let sparse = solve_text(&with_settings(&text, json!({ "engine": "maximal" })));
        let fs = dense.cross_check.force_scale;
        for (u, want) in &dense.unknowns {
            common::close(&format!("{name}: {u}"), sparse.unknowns[u], *want, 1e-9);
        }
        for (b, want) in &dense.poses {
            let got = &sparse.poses[b];
            assert!(
                (got.x - want.x).abs() <= 1e-9 && (got.y - want.y).abs() <= 1e-9,
                "{name}: {b} at {got:?}, dense {want:?}"
            );
        }
        for (j, want) in &dense.cross_check.reactions {
            let got = &sparse.cross_check.reactions[j];
            for (c, w) in &want.components {
                let g = got.components[c];
                assert!(
                    (g - w).abs() <= 1e-9 * w.abs().max(fs),
                    "{name}: {j}.{c} {g}, dense {w}"
                );
            }
            for (c, w) in &want.by_virtual_work {
                let g = got.by_virtual_work[c];
                assert!(
                    (g - w).abs() <= 1e-9 * w.abs().max(fs),
                    "{name}: {j}.{c} by virtual work {g}, dense {w}"
                );
            }
        }
        for (q, want) in &dense.generalized_forces {
            let got = &sparse.generalized_forces[q];
            for (t, w) in &want.terms {
                let g = got.terms[t];
                assert!(
                    (g - w).abs() <= 1e-9 * want.scale.max(1e-300),
                    "{name}: the term of {t} in Q_{q}: {g}, dense {w}"
                );
            }
        }
        assert_eq!(
            sparse.virtual_displacements.len(),
            dense.virtual_displacements.len(),
            "{name}"
        );
        for (a, b) in sparse
            .virtual_displacements
            .iter()
            .zip(&dense.virtual_displacements)
        {
            for (q, w) in &b.dx {
                assert!(
                    (a.dx[q] - w).abs() <= 1e-9,
                    "{name}: δx of {} per δ{q}",
                    b.point
                );
            }
            for (q, w) in &b.dy {
                assert!(
                    (a.dy[q] - w).abs() <= 1e-9,
                    "{name}: δy of {} per δ{q}",
                    b.point
                );
            }
        }
        assert_eq!(sparse.stability.kind, dense.stability.kind, "{name}");
        assert!(sparse.cross_check.agrees, "{name}");
    }
}

#[test]
fn the_virtual_work_table_is_given_for_the_coordinates_asked() {
    let text = chain_example::chain(20);
    let dense = solve_text(&with_settings(&text, json!({ "engine": "reduced" })));
    // 18 coordinates: more than the engine shows by default
    let sparse = solve_text(&with_settings(&text, json!({ "engine": "maximal" })));
    assert!(sparse.generalized_forces.is_empty());
    assert_eq!(sparse.displacements_left_out, 18);
    assert!(sparse
        .warnings
        .iter()
        .any(|w| w.contains("shown for 0 of 18 coordinates") && w.contains("--displacements")));
    let asked = solve_text(&with_settings(
        &text,
        json!({ "engine": "maximal", "displacements": ["phi5", "phi11"] }),
    ));
    let names: Vec<&String> = asked.generalized_forces.keys().collect();
    assert_eq!(names, ["phi5", "phi11"]);
    assert_eq!(asked.displacements_left_out, 16);
    assert_eq!(dense.displacements_left_out, 0);
    for q in ["phi5", "phi11"] {
        let (got, want) = (&asked.generalized_forces[q], &dense.generalized_forces[q]);
        // at equilibrium Q vanishes; its scale and every term are the dense path's
        common::close(&format!("scale of Q_{q}"), got.scale, want.scale, 1e-9);
        assert!(got.value.abs() <= 1e-10 * got.scale);
        for (t, w) in &want.terms {
            assert!(
                (got.terms[t] - w).abs() <= 1e-9 * want.scale,
                "{t} in Q_{q}"
            );
        }
    }
    for (a, b) in asked
        .virtual_displacements
        .iter()
        .zip(&dense.virtual_displacements)
    {
        assert_eq!(a.dx.len(), 2);
        for q in ["phi5", "phi11"] {
            assert!((a.dx[q] - b.dx[q]).abs() <= 1e-9 && (a.dy[q] - b.dy[q]).abs() <= 1e-9);
        }
    }
    let e = Problem::from_json(&with_settings(&text, json!({ "displacements": ["phi99"] })))
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("settings.displacements[0]"), "{e}");
}

#[test]
fn counting_errors_name_what_to_do() {
    // one unknown fewer than the degrees of freedom
    let mut v: Value = serde_json::from_str(&chain_example::chain(300)).unwrap();
    v["unknowns"].as_array_mut().unwrap().pop();
    v["coordinates"][297]["value"] = json!(0.5);
    let e = Problem::from_json(&v.to_string())
        .unwrap()
        .solve()
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::IllPosed);
    let text = e.to_string();
    assert!(
        text.contains("298 degrees of freedom but 297 unknowns") && text.contains("hint:"),
        "{text}"
    );
    // a joint too many: the first link pinned to ground at its end too
    let mut v: Value = serde_json::from_str(&chain_example::chain(300)).unwrap();
    v["joints"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "name": "X", "type": "pivot", "point": "L0.end", "at": [0.005, 0] }));
    let e = Problem::from_json(&v.to_string())
        .unwrap()
        .solve()
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::IllPosed);
    let text = e.to_string();
    assert!(
        text.contains("296 degrees of freedom but 298 coordinates") && text.contains("hint:"),
        "{text}"
    );
}

#[test]
fn a_scissor_lift_of_many_loops_needs_p_equal_to_n_w_cot_theta() {
    // P = N W cot θ by virtual work (δh = 2Na cos θ δθ, δx_B = −2a sin θ δθ), whatever a
    for n in [1usize, 4, 25, 300] {
        let text = scissor_example::scissor(n);
        let p = Problem::from_json(&text).unwrap();
        let maximal =
            Problem::from_json(&with_settings(&text, json!({ "engine": "maximal" }))).unwrap();
        for params in common::parameter_sets(&p, 4, 7 + n as u64) {
            let get = |name: &str| params[p.parameter_index(name).unwrap()];
            let want = n as f64 * get("W") / get("theta").tan();
            let sparse = maximal.solve_at(&params).unwrap();
            common::close(
                &format!("{n} stages, sparse: P"),
                sparse.unknowns["P"],
                want,
                1e-10,
            );
            assert!(sparse.cross_check.agrees, "{n} stages");
            // the bordered Newton matrix (P's column, θ's row) keeps its factorization for
            // the error estimate as the plain one does
            if sparse.solver.iterations > 0 {
                let estimate = sparse.solver.error_estimate;
                assert!(
                    estimate.is_some_and(|e| e < 1e-8),
                    "{n} stages: estimate {estimate:?}"
                );
            }
            let ne = sparse.cross_check.unknowns["P"].newton_euler.unwrap();
            common::close(&format!("{n} stages: P by Newton–Euler"), ne, want, 1e-9);
            if n <= 25 {
                let dense = p.solve_at(&params).unwrap();
                common::close(
                    &format!("{n} stages, dense: P"),
                    dense.unknowns["P"],
                    want,
                    1e-10,
                );
                assert_eq!(sparse.stability.kind, dense.stability.kind, "{n} stages");
            }
        }
    }
}

#[test]
fn problems_and_solutions_can_be_shared_between_threads() {
    // what a problem keeps between solves (behind a lock) must not cost it Send or Sync
    fn shared<T: Send + Sync>() {}
    shared::<Problem>();
    shared::<Solution>();
    // two threads solving one problem at once: each analyzes for itself where the other holds
    // what is kept, and both get the first solve's answer
    let text = with_settings(&chain_example::chain(120), json!({ "engine": "maximal" }));
    let p = Problem::from_json(&text).unwrap();
    let want = serde_json::to_value(p.solve().unwrap()).unwrap();
    std::thread::scope(|s| {
        let runs: Vec<_> = (0..2)
            .map(|_| s.spawn(|| (0..3).map(|_| p.solve().unwrap()).collect::<Vec<_>>()))
            .collect();
        for run in runs {
            for sol in run.join().unwrap() {
                assert_eq!(serde_json::to_value(sol).unwrap(), want);
            }
        }
    });
}

#[test]
fn a_problem_solved_again_gives_the_same_answer_to_the_bit() {
    // the sparse engine keeps its analyses from one solve of a problem to the next (the
    // Newton matrix's, the start's and the free-body check's least squares): a second solve,
    // a copy's first and a solve after a parameter change must not depend on what was kept
    // (nor on the free-body analysis that a first solve of 10³ bodies or more makes ahead, on
    // a second core, at the guess: the first solve of the 10³-link chain makes it, the second
    // reuses what the first's cross-check kept)
    let files = [
        with_settings(&chain_example::chain(200), json!({ "engine": "maximal" })),
        with_settings(&chain_example::chain(1000), json!({ "engine": "maximal" })),
        with_settings(
            &scissor_example::scissor(40),
            json!({ "engine": "maximal" }),
        ),
        with_settings(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/problems/three_bar_truss.json"
            ))
            .unwrap(),
            json!({ "engine": "maximal" }),
        ),
    ];
    for text in &files {
        let p = Problem::from_json(text).unwrap();
        let first = serde_json::to_value(p.solve().unwrap()).unwrap();
        let again = serde_json::to_value(p.solve().unwrap()).unwrap();
        let copy = serde_json::to_value(p.clone().solve().unwrap()).unwrap();
        assert_eq!(first, again);
        assert_eq!(first, copy);
        assert_eq!(first["cross_check"]["agrees"], true);
    }
    // the scissor lift at other parameters, after its analyses were kept: P = N W cot θ, and
    // the same numbers as a problem that never solved before
    let text = &files[2];
    let warm = Problem::from_json(text).unwrap();
    warm.solve().unwrap();
    for params in common::parameter_sets(&warm, 3, 11) {
        let get = |name: &str| params[warm.parameter_index(name).unwrap()];
        let want = 40.0 * get("W") / get("theta").tan();
        let kept = warm.solve_at(&params).unwrap();
        let cold = Problem::from_json(text).unwrap().solve_at(&params).unwrap();
        common::close("P after kept analyses", kept.unknowns["P"], want, 1e-9);
        assert_eq!(
            serde_json::to_value(&kept).unwrap(),
            serde_json::to_value(&cold).unwrap()
        );
    }
}

/// The closed chain of `n` links with the middle link's angle given (0.05 rad, where the V
/// guess has it at +α = 0.84) and held there by an unknown horizontal force P at its center.
fn chain_with_a_link_held(n: usize, settings: Value) -> String {
    let mid = n / 2;
    let mut d: Value = serde_json::from_str(&chain_example::chain(n)).unwrap();
    for c in d["coordinates"].as_array_mut().unwrap() {
        if c["name"] == format!("phi{mid}").as_str() {
            c["value"] = json!(0.05);
            c.as_object_mut().unwrap().remove("guess");
        }
    }
    d["loads"].as_array_mut().unwrap().push(json!({
        "name": "P", "type": "force", "point": format!("L{mid}.center"), "direction": [1, 0]
    }));
    let unknowns = d["unknowns"].as_array_mut().unwrap();
    unknowns.retain(|u| *u != format!("phi{mid}").as_str());
    unknowns.push(json!("P"));
    d["settings"] = settings;
    d.to_string()
}

#[test]
fn a_link_held_far_from_its_guess_is_found_from_the_guess_assembled() {
    // the guess does not meet the given angle: Newton from it stalls; from the guess assembled
    // first the engine finds the dense path's equilibrium (which assembles before its Newton
    // too), where continuation found an unstable one far away and, at 10³ links, nothing
    let n = 100;
    let sparse = solve_text(&chain_with_a_link_held(n, json!({ "engine": "maximal" })));
    let dense = solve_text(&chain_with_a_link_held(n, json!({ "engine": "reduced" })));
    let reason = &sparse.solver.stopping_reason;
    assert!(
        reason.contains("from the guess assembled first"),
        "{reason}"
    );
    assert_eq!(sparse.stability.kind, "stable");
    assert_eq!(dense.stability.kind, "stable");
    let p = dense.unknowns["P"];
    common::close("P", sparse.unknowns["P"], p, 1e-9);
    for (name, v) in &dense.unknowns {
        assert!(
            (sparse.unknowns[name] - v).abs() <= 1e-9 * (1.0 + v.abs()),
            "{name}: {} against {v}",
            sparse.unknowns[name]
        );
    }
    // 10³ links: the supports and P balance the chain's weight (Newton–Euler, independently)
    let n = 1000;
    let sol = solve_text(&chain_with_a_link_held(n, json!({ "engine": "maximal" })));
    assert!(sol.cross_check.agrees);
    assert_eq!(sol.stability.kind, "stable");
    let r = &sol.cross_check.reactions;
    let p = sol.unknowns["P"];
    let sum_x = r["A"].fx + r["B"].fx + p;
    assert!(sum_x.abs() <= 1e-9 * TOTAL, "ΣFx = {sum_x:e}");
    common::close("ΣFy", r["A"].fy + r["B"].fy, TOTAL, 1e-9);
}

#[test]
fn continuation_rescues_a_poor_start_in_maximal_coordinates() {
    // the rod held nearly horizontal by a large side force (θ = atan(P/(W/2)) = atan 100),
    // Newton capped at 4 iterations: the direct run from the hanging guess cannot get there,
    // the homotopy from the guess does
    let path = format!("{}/problems/rod_pivot.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let text = with_settings(&text, json!({ "engine": "maximal", "max_iterations": 4 }));
    let mut p = Problem::from_json(&text).unwrap();
    p.set_parameter("W", 1.0).unwrap();
    p.set_parameter("P", 50.0).unwrap();
    let sol = p.solve().unwrap();
    common::close("theta", sol.unknowns["theta"], 100f64.atan(), 1e-12);
    assert!(
        sol.solver.stopping_reason.contains("continuation"),
        "{}",
        sol.solver.stopping_reason
    );
    assert!(sol.cross_check.agrees);
    // the chain started from a V twice as deep as its links allow (past vertical, its ends
    // apart): Newton from it stalls; from the guess assembled first (the ends joined) Newton
    // gets to the discrete catenary, where continuation in t did not and relaxation had to
    let n = 300;
    let folded = chain_example::chain(n).replace("0.8410686705679303", "1.6821373411358606");
    let sol = solve_text(&folded);
    assert!(
        sol.solver
            .stopping_reason
            .contains("from the guess assembled first"),
        "{}",
        sol.solver.stopping_reason
    );
    let (worst, h) = from_catenary(&sol, n);
    assert!(
        worst <= 1e-12 * TOTAL,
        "a joint is {worst:.3e} from the catenary"
    );
    common::close("A.fx", -sol.cross_check.reactions["A"].fx, h, 1e-10);
    assert_eq!(sol.stability.kind, "stable");
    assert!(sol.cross_check.agrees);
    // a block pushed along its slider has no equilibrium: every method is tried, and the
    // message says so and what to do
    let runaway = json!({
        "settings": { "engine": "maximal" },
        "bodies": [{ "name": "cart", "type": "block" }],
        "joints": [{ "name": "S", "type": "slider", "point": "cart.origin",
                     "through": [0, 0], "direction": [1, 0] }],
        "loads": [{ "name": "P", "type": "force", "point": "cart.origin", "vector": [1, -1] },
                  { "name": "M", "type": "couple", "body": "cart" }],
        "coordinates": [{ "name": "x", "type": "x", "point": "cart.origin", "guess": 0 },
                        { "name": "phi", "type": "angle", "body": "cart", "value": 0 }],
        "unknowns": ["x", "M"]
    });
    let e = Problem::from_json(&runaway.to_string())
        .unwrap()
        .solve()
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::NoConvergence);
    let text = e.to_string();
    assert!(
        text.contains("did not converge")
            && text.contains("continuation")
            && text.contains("relaxation")
            && text.contains("hint: give guesses closer"),
        "{text}"
    );
}

/// The closed chain of `n` links with a horizontal force `pull` added at the center of link
/// `k`, by shooting, independently of the solver: a link with the force F at its start (from
/// the link before, or the support) and the load w at its center is in tension along
/// −(2F + w) (its moment about the center vanishes), and passes F + w on; the force at the
/// support A is the root of "the last link ends at B", found by Newton on those two equations
/// (central differences, each step halved until the miss shrinks). The joints' positions, and the force of the support A on the chain.
fn pulled_chain(n: usize, k: usize, pull: f64) -> (Vec<(f64, f64)>, (f64, f64)) {
    let s = TOTAL / n as f64;
    let shoot = |a: (f64, f64)| -> Vec<(f64, f64)> {
        let (mut f, mut at) = (a, (0.0, 0.0));
        let mut joints = vec![at];
        for i in 0..n {
            let w = (if i == k { pull } else { 0.0 }, -s);
            let d = (-(2.0 * f.0 + w.0), -(2.0 * f.1 + w.1));
            let len = d.0.hypot(d.1);
            at = (at.0 + s * d.0 / len, at.1 + s * d.1 / len);
            joints.push(at);
            f = (f.0 + w.0, f.1 + w.1);
        }
        joints
    };
    let miss = |a: (f64, f64)| {
        let end = *shoot(a).last().unwrap();
        (end.0 - SPAN, end.1)
    };
    // Newton from the supports' share of the loads, the pull on A's side
    let mut a = (-pull, TOTAL / 2.0);
    for _ in 0..100 {
        let r = miss(a);
        if r.0.hypot(r.1) < 1e-15 {
            break;
        }
        let e = 1e-7;
        let (px, mx) = (miss((a.0 + e, a.1)), miss((a.0 - e, a.1)));
        let (py, my) = (miss((a.0, a.1 + e)), miss((a.0, a.1 - e)));
        let j = [
            [(px.0 - mx.0) / (2.0 * e), (py.0 - my.0) / (2.0 * e)],
            [(px.1 - mx.1) / (2.0 * e), (py.1 - my.1) / (2.0 * e)],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let d = (
            -(j[1][1] * r.0 - j[0][1] * r.1) / det,
            -(-j[1][0] * r.0 + j[0][0] * r.1) / det,
        );
        // halved until the miss shrinks
        let mut t = 1.0;
        while t > 1e-6 {
            let m = miss((a.0 + t * d.0, a.1 + t * d.1));
            if m.0.hypot(m.1) < r.0.hypot(r.1) {
                break;
            }
            t *= 0.5;
        }
        a = (a.0 + t * d.0, a.1 + t * d.1);
    }
    let r = miss(a);
    assert!(r.0.hypot(r.1) < 1e-14, "the shooting did not close: {r:?}");
    (shoot(a), a)
}

#[test]
fn a_chain_pulled_sideways_far_from_its_guess_is_found_by_relaxation() {
    // the closed chain, the link at 39 % of it pulled sideways by 1 (67 times the weight of
    // one of 100 links): from the V, Newton stalls and the homotopy's path turns back in t
    // (the chain snaps through); relaxation reaches the equilibrium, which shooting computes
    // on its own. 20 and 30 links go to the minimal-coordinate path first, whose fallbacks
    // (the engine's Newton, the homotopy in Q) fail the same way, and the engine's relaxation
    // last: the homotopy's stages each get a few iterations, as the direct run does (each got
    // max_iterations: at 30 links a release build spent 7 s failing them).
    for n in [20usize, 30, 100, 1000] {
        let (k, pull) = (39 * n / 100, 1.0);
        let s = TOTAL / n as f64;
        let weight = |v: f64| {
            format!("\"name\": \"w{k}\", \"type\": \"force\", \"point\": \"L{k}.center\", \"vector\": [{v}, ")
        };
        let text = chain_example::chain(n).replacen(&weight(0.0), &weight(pull), 1);
        assert!(text.contains(&format!("\"vector\": [{pull}, {}]", -s)));
        let sol = solve_text(&text);
        assert!(
            sol.solver.stopping_reason.contains("relaxation"),
            "N = {n}: {}",
            sol.solver.stopping_reason
        );
        let (joints, (ax, ay)) = pulled_chain(n, k, pull);
        let mut worst = 0.0f64;
        for (i, &(x, y)) in joints.iter().take(n).enumerate() {
            let pose = &sol.poses[&format!("L{i}")];
            worst = worst.max((pose.x - x).abs()).max((pose.y - y).abs());
        }
        assert!(
            worst <= 1e-10 * TOTAL,
            "N = {n}: a joint is {worst:.3e} from the shooting's"
        );
        let r = &sol.cross_check.reactions;
        common::close(&format!("N = {n}: A.fx"), r["A"].fx, ax, 1e-9);
        common::close(&format!("N = {n}: A.fy"), r["A"].fy, ay, 1e-9);
        // the supports carry the pull and the weight between them
        common::close("A.fx + B.fx", r["A"].fx + r["B"].fx, -pull, 1e-10);
        common::close("A.fy + B.fy", r["A"].fy + r["B"].fy, TOTAL, 1e-10);
        assert_eq!(sol.stability.kind, "stable", "N = {n}");
        assert!(sol.cross_check.agrees, "N = {n}");
    }
}

#[test]
fn a_chain_file_from_the_example_solves_through_the_cli() {
    // what a user runs: `cargo run --example chain -- N > chain.json; virtwork solve chain.json --json`
    let text = chain_example::chain(2000);
    let out = common::run_cli(&["solve", "-", "--json", "--displacements", "phi7"], &text);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sol: Solution = serde_json::from_slice(&out.stdout).unwrap();
    let (exact, h) = catenary(2000);
    common::close("phi7", sol.unknowns["phi7"], exact[7], 1e-10);
    common::close("B.fx", sol.cross_check.reactions["B"].fx, h, 1e-10);
    assert_eq!(sol.stability.kind, "stable");
    assert!(sol.cross_check.agrees);
    assert_eq!(sol.generalized_forces.keys().collect::<Vec<_>>(), ["phi7"]);
    assert_eq!(sol.displacements_left_out, 1997);
    let e = std::process::Command::new(env!("CARGO_BIN_EXE_virtwork"))
        .args([
            "solve",
            "problems/rod_pivot.json",
            "--displacements",
            "nope",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(e.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        msg.contains("--displacements") && msg.contains("unknown coordinate \"nope\""),
        "{msg}"
    );
}

/// A wheel (a block pivoted at its centre) carrying `spokes` bars, each hanging from its own
/// point on the lower half of the rim, under their weights: every spoke hangs straight down
/// and the wheel stays at angle 0 (the spokes' pins are symmetric about the vertical), a stable
/// equilibrium (the weights hang below the pivot: V''(0) = −Σ w r sin θ_i > 0).
fn hanging_wheel(spokes: usize) -> String {
    let r = 1.0;
    let rim =
        |i: usize| -std::f64::consts::FRAC_PI_2 + 2.0 * (i as f64 / (spokes - 1) as f64 - 0.5);
    let points: serde_json::Map<String, Value> = (0..spokes)
        .map(|i| (format!("p{i}"), json!([r * rim(i).cos(), r * rim(i).sin()])))
        .collect();
    let mut bodies = vec![json!({ "name": "wheel", "type": "block", "points": points })];
    let mut joints = vec![json!({ "name": "O", "type": "pivot", "point": "wheel", "at": [0, 0] })];
    let mut loads = Vec::new();
    let mut coords =
        vec![json!({ "name": "alpha", "type": "angle", "body": "wheel", "guess": 0.05 })];
    let mut unknowns = vec![json!("alpha")];
    for i in 0..spokes {
        let guess = -std::f64::consts::FRAC_PI_2 + 0.1 * ((i % 5) as f64 - 2.0);
        bodies.push(json!({ "name": format!("s{i}"), "type": "bar", "length": 1, "guess": { "angle": guess } }));
        joints.push(json!({ "name": format!("J{i}"), "type": "pin", "points": [format!("wheel.p{i}"), format!("s{i}.start")] }));
        loads.push(json!({ "name": format!("w{i}"), "type": "force", "point": format!("s{i}.center"), "vector": [0, -1] }));
        coords.push(json!({ "name": format!("phi{i}"), "type": "angle", "body": format!("s{i}"), "guess": guess }));
        unknowns.push(json!(format!("phi{i}")));
    }
    json!({
        "title": format!("a wheel with {spokes} hanging spokes"),
        "settings": { "engine": "maximal" },
        "bodies": bodies,
        "joints": joints,
        "loads": loads,
        "coordinates": coords,
        "unknowns": unknowns,
    })
    .to_string()
}

#[test]
fn a_wheel_of_many_hanging_spokes_is_found_stable() {
    // 400 spokes: with every pin's rows after the wheel the wheel's block would be 803 wide
    // (5·10⁸ multiply-adds), over the fill budget; the rows go after their spokes instead
    for spokes in [12usize, 400] {
        let sol = solve_text(&hanging_wheel(spokes));
        assert_eq!(sol.stability.kind, "stable", "{spokes} spokes");
        assert!(sol.cross_check.agrees, "{spokes} spokes");
        assert!(
            sol.coordinates["alpha"].abs() <= 1e-12,
            "{}",
            sol.coordinates["alpha"]
        );
        for i in 0..spokes {
            let phi = sol.coordinates[&format!("phi{i}")];
            assert!(
                (phi + std::f64::consts::FRAC_PI_2).abs() <= 1e-12,
                "phi{i} = {phi}"
            );
        }
        // each pin carries its spoke's weight; the pivot all of them
        let r = &sol.cross_check.reactions;
        common::close("O.fy", r["O"].fy, spokes as f64, 1e-10);
        assert!(
            r["O"].fx.abs() <= 1e-10 * spokes as f64,
            "O.fx = {}",
            r["O"].fx
        );
    }
}
