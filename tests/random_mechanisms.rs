//! Property test: random planar mechanisms (open and closed chains of 1–6 bars with random
//! lengths, pivots, sliders, forces, couples, springs and gravity). Virtual work and the
//! independent Newton–Euler solution must agree to 1e-9 relative, and every reaction found by
//! releasing its constraint (virtual work) must equal the Newton–Euler reaction.

use proptest::prelude::*;
use serde_json::{json, Value};

#[derive(Debug, Clone)]
enum Closure {
    /// The chain's free end is free.
    Open,
    /// The last bar's end is pinned to ground (needs ≥ 3 bars for a mechanism).
    Pivot,
    /// The last bar's end slides on a ground line of this direction angle.
    Slider(f64),
}

#[derive(Debug, Clone)]
enum LoadSpec {
    Force {
        bar: usize,
        at: usize,
        fx: f64,
        fy: f64,
    },
    Couple {
        bar: usize,
        m: f64,
    },
    Spring {
        bar: usize,
        at: usize,
        ground: (f64, f64),
        k: f64,
        rest: f64,
    },
    Mass {
        bar: usize,
        m: f64,
    },
}

#[derive(Debug, Clone)]
struct Mech {
    lengths: Vec<f64>,
    angles: Vec<f64>,
    closure: Closure,
    loads: Vec<LoadSpec>,
    gravity: f64,
}

fn mech() -> impl Strategy<Value = Mech> {
    (1usize..=6)
        .prop_flat_map(|n| {
            let closure = if n >= 3 {
                prop_oneof![
                    Just(Closure::Open),
                    Just(Closure::Pivot),
                    (-3.0f64..3.0).prop_map(Closure::Slider)
                ]
                .boxed()
            } else if n == 2 {
                prop_oneof![
                    Just(Closure::Open),
                    (-3.0f64..3.0).prop_map(Closure::Slider)
                ]
                .boxed()
            } else {
                Just(Closure::Open).boxed()
            };
            let load = prop_oneof![
                (0..n, 0usize..3, -100.0f64..100.0, -100.0f64..100.0)
                    .prop_map(|(bar, at, fx, fy)| LoadSpec::Force { bar, at, fx, fy }),
                (0..n, -50.0f64..50.0).prop_map(|(bar, m)| LoadSpec::Couple { bar, m }),
                (
                    0..n,
                    0usize..3,
                    (-3.0f64..3.0, -3.0f64..3.0),
                    1.0f64..100.0,
                    0.0f64..2.0
                )
                    .prop_map(|(bar, at, ground, k, rest)| LoadSpec::Spring {
                        bar,
                        at,
                        ground,
                        k,
                        rest
                    }),
                (0..n, 0.1f64..10.0).prop_map(|(bar, m)| LoadSpec::Mass { bar, m }),
            ];
            (
                proptest::collection::vec(0.3f64..3.0, n),
                proptest::collection::vec(-3.1f64..3.1, n),
                closure,
                proptest::collection::vec(load, 1..6),
                prop_oneof![Just(0.0), Just(9.81)],
            )
        })
        .prop_map(|(lengths, angles, closure, loads, gravity)| Mech {
            lengths,
            angles,
            closure,
            loads,
            gravity,
        })
}

const POINTS: [&str; 3] = ["start", "center", "end"];

/// How a mechanism is posed: unknown couples (one per coordinate: a linear solve), or the
/// couples known and the coordinates unknown (Newton from the drawn angles).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Couples,
    Angles,
}

fn to_json(m: &Mech) -> (Value, usize) {
    to_json_scaled(m, 1.0, 1.0, Mode::Couples)
}

/// The mechanism with every length times `ls` and every force times `fs` (couples by both,
/// stiffnesses by fs/ls, masses by fs): the same problem in other units.
fn to_json_scaled(m: &Mech, ls: f64, fs: f64, mode: Mode) -> (Value, usize) {
    let n = m.lengths.len();
    let mut masses = vec![0.0; n];
    for l in &m.loads {
        if let LoadSpec::Mass { bar, m } = l {
            masses[*bar] += m;
        }
    }
    let bodies: Vec<Value> = (0..n)
        .map(|i| {
            let mut b = json!({ "name": format!("b{i}"), "type": "bar", "length": m.lengths[i] * ls,
                                "guess": { "angle": m.angles[i] } });
            if masses[i] > 0.0 {
                b["mass"] = json!(masses[i] * fs);
            }
            b
        })
        .collect();
    let mut joints =
        vec![json!({ "name": "O", "type": "pivot", "point": "b0.start", "at": [0, 0] })];
    for i in 1..n {
        joints.push(json!({ "name": format!("P{i}"), "type": "pin",
                            "points": [format!("b{}.end", i - 1), format!("b{i}.start")] }));
    }
    let end = (0..n).fold((0.0, 0.0), |(x, y), i| {
        (
            x + m.lengths[i] * ls * m.angles[i].cos(),
            y + m.lengths[i] * ls * m.angles[i].sin(),
        )
    });
    let dof = match m.closure {
        Closure::Open => n,
        Closure::Pivot => {
            joints.push(json!({ "name": "E", "type": "pivot", "point": format!("b{}.end", n - 1), "at": [end.0, end.1] }));
            n - 2
        }
        Closure::Slider(a) => {
            joints.push(
                json!({ "name": "E", "type": "slider", "point": format!("b{}.end", n - 1),
                                "through": [end.0, end.1], "direction": [a.cos(), a.sin()] }),
            );
            n - 1
        }
    };
    let mut loads = Vec::new();
    for (i, l) in m.loads.iter().enumerate() {
        match l {
            LoadSpec::Force { bar, at, fx, fy } => loads.push(json!({ "name": format!("f{i}"), "type": "force",
                "point": format!("b{bar}.{}", POINTS[*at]), "vector": [fx * fs, fy * fs] })),
            LoadSpec::Couple { bar, m } => loads.push(json!({ "name": format!("c{i}"), "type": "couple", "body": format!("b{bar}"), "moment": m * fs * ls })),
            LoadSpec::Spring { bar, at, ground, k, rest } => loads.push(json!({ "name": format!("s{i}"), "type": "spring",
                "points": [format!("b{bar}.{}", POINTS[*at]), [ground.0 * ls, ground.1 * ls]], "stiffness": k * fs / ls, "rest_length": rest * ls })),
            LoadSpec::Mass { .. } => {}
        }
    }
    if m.gravity > 0.0 && masses.iter().any(|&v| v > 0.0) {
        loads.push(json!({ "name": "gravity", "type": "gravity", "g": m.gravity }));
    }
    // unknowns: a couple on each bar that has a coordinate (its angle)
    let mut coords = Vec::new();
    let mut unknowns = Vec::new();
    for i in 0..dof {
        match mode {
            Mode::Couples => {
                coords.push(json!({ "name": format!("q{i}"), "type": "angle", "body": format!("b{i}"), "value": m.angles[i] }));
                loads.push(
                    json!({ "name": format!("U{i}"), "type": "couple", "body": format!("b{i}") }),
                );
                unknowns.push(json!(format!("U{i}")));
            }
            Mode::Angles => {
                coords.push(json!({ "name": format!("q{i}"), "type": "angle", "body": format!("b{i}"), "guess": m.angles[i] }));
                unknowns.push(json!(format!("q{i}")));
            }
        }
    }
    (
        json!({ "bodies": bodies, "joints": joints, "loads": loads, "coordinates": coords, "unknowns": unknowns }),
        dof,
    )
}

proptest! {
    // a fixed seed: CI sees the same 96 mechanisms every run (change it to explore others)
    #![proptest_config(ProptestConfig {
        cases: 96,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5157_a71c),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn virtual_work_and_newton_euler_agree(m in mech()) {
        let (problem, dof) = to_json(&m);
        prop_assume!(dof > 0);
        let text = problem.to_string();
        let p = virtwork::Problem::from_json(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let s = match p.solve() {
            Ok(s) => s,
            // a random closed chain can land at (or next to) a singular position: skip it
            Err(e) if e.kind == virtwork::ErrorKind::Singular => return Err(TestCaseError::reject("singular")),
            Err(e) => return Err(TestCaseError::fail(format!("{e}\n{text}"))),
        };
        // next to a singular position round-off grows with the condition number: keep to
        // mechanisms the solver calls well conditioned
        prop_assume!(s.warnings.iter().all(|w| !w.contains("singular")));
        let cc = &s.cross_check;
        prop_assert!(cc.max_relative_discrepancy <= 1e-9,
            "discrepancy {:.3e}\n{text}", cc.max_relative_discrepancy);
        for (name, u) in &cc.unknowns {
            let ne = u.newton_euler.ok_or_else(|| TestCaseError::fail(format!("{name} not determined\n{text}")))?;
            let d = (ne - u.virtual_work).abs() / ne.abs().max(u.virtual_work.abs()).max(cc.force_scale);
            prop_assert!(d <= 1e-9, "{name}: VW {} NE {ne}\n{text}", u.virtual_work);
        }
        for (j, r) in &cc.reactions {
            prop_assert!(r.determined, "{j} undetermined\n{text}");
            prop_assert!(!r.by_virtual_work.is_empty(), "{j}: no released-constraint reaction\n{text}");
            let ne = |c: &str| match c { "x" => Some(r.fx), "y" => Some(r.fy), "normal" => r.normal, _ => None };
            for (c, v) in &r.by_virtual_work {
                let want = ne(c).unwrap();
                let d = (want - v).abs() / want.abs().max(v.abs()).max(cc.force_scale);
                prop_assert!(d <= 1e-9, "{j}.{c}: released {v}, Newton–Euler {want}\n{text}");
            }
        }
        for (b, r) in &cc.bodies {
            prop_assert!(r.relative <= 1e-9, "body {b} residual {:.3e}\n{text}", r.relative);
        }
    }
}

/// Solves a posed mechanism; `None` where the draw is not a fair case (singular, near singular,
/// or Newton does not converge from the drawn angles).
fn solve(problem: &Value) -> Result<Option<virtwork::Solution>, TestCaseError> {
    let text = problem.to_string();
    let p = virtwork::Problem::from_json(&text)
        .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    match p.solve() {
        Ok(s) if s.warnings.iter().all(|w| !w.contains("singular")) => Ok(Some(s)),
        Ok(_) => Ok(None),
        Err(e) => match e.kind {
            virtwork::ErrorKind::Singular | virtwork::ErrorKind::NoConvergence => Ok(None),
            _ => Err(TestCaseError::fail(format!("{e}\n{text}"))),
        },
    }
}

proptest! {
    // Regression (issue 13): a problem in other units solved differently — the dimensionless
    // Jacobian mixed L and 1/L, so ranks were lost beyond lengths of about 1.5e4 or below 5e-5
    // ("the coordinates are not independent", "2 degrees of freedom but 1 coordinate").
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ca1_e000),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn lengths_times_10_to_the_k_and_forces_times_10_to_the_m_give_the_same_answers(
        m in mech(),
        k in -6i32..=6,
        f in -6i32..=6,
        newton in any::<bool>(),
    ) {
        let mode = if newton { Mode::Angles } else { Mode::Couples };
        let (base, dof) = to_json_scaled(&m, 1.0, 1.0, mode);
        prop_assume!(dof > 0);
        let Some(want) = solve(&base)? else {
            return Err(TestCaseError::reject("not a fair case at unit scale"));
        };
        let (ls, fs) = (10f64.powi(k), 10f64.powi(f));
        let (scaled, _) = to_json_scaled(&m, ls, fs, mode);
        let text = scaled.to_string();
        let got = solve(&scaled)?.ok_or_else(|| {
            TestCaseError::fail(format!("solves at unit scale but not at lengths 1e{k}, forces 1e{f}\n{text}"))
        })?;
        for (name, w) in &want.unknowns {
            let g = got.unknowns[name];
            // couples scale with force × length; angles do not scale
            let unit = if name.starts_with('U') { fs * ls } else { 1.0 };
            let tol = if newton { 1e-8 } else { 1e-9 };
            let scale = want.cross_check.force_scale.max(1.0) * if name.starts_with('U') { 1.0 } else { 0.0 } + 1.0;
            prop_assert!((g / unit - w).abs() <= tol * w.abs().max(scale),
                "{name}: {w} at unit scale, {} at lengths 1e{k}, forces 1e{f}\n{text}", g / unit);
        }
        prop_assert_eq!(got.solver.iterations, want.solver.iterations,
            "iterations at lengths 1e{}, forces 1e{}\n{}", k, f, text);
        prop_assert!(got.cross_check.agrees, "cross-check at lengths 1e{k}, forces 1e{f}\n{text}");
    }
}

/// The same problem with `settings.engine` set, and (for unknown angles) every body's and
/// coordinate's guess moved to `angles` (radians, per bar).
fn with_engine(problem: &Value, engine: &str, angles: Option<&[f64]>) -> Value {
    let mut v = problem.clone();
    v["settings"] = json!({ "engine": engine });
    if let Some(a) = angles {
        for (i, b) in v["bodies"].as_array_mut().unwrap().iter_mut().enumerate() {
            b["guess"] = json!({ "angle": a[i] });
        }
        for c in v["coordinates"].as_array_mut().unwrap() {
            if c.get("guess").is_some() {
                let bar: usize = c["body"].as_str().unwrap()[1..].parse().unwrap();
                c["guess"] = json!(a[bar]);
            }
        }
    }
    v
}

proptest! {
    // The sparse maximal-coordinate engine against the dense minimal-coordinate path: the same
    // configuration, every reaction and the same stability, to 1e-9. For unknown angles the
    // engine starts 1e-3 rad from the dense answer (both must find the same equilibrium, not
    // merely an equilibrium).
    #![proptest_config(ProptestConfig {
        cases: 96,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ba2_5e00),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn the_sparse_engine_agrees_with_the_dense_path(m in mech(), newton in any::<bool>()) {
        let mode = if newton { Mode::Angles } else { Mode::Couples };
        let (base, dof) = to_json_scaled(&m, 1.0, 1.0, mode);
        prop_assume!(dof > 0);
        let Some(dense) = solve(&with_engine(&base, "reduced", None))? else {
            return Err(TestCaseError::reject("not a fair case for the dense path"));
        };
        // a neutral equilibrium with free coordinates is a continuum: any nearby configuration
        // is one too
        let eig = &dense.stability.eigenvalues;
        let top = eig.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        prop_assume!(!(newton && eig.iter().any(|v| v.abs() <= 1e-6 * top)));
        let n = m.lengths.len();
        let near: Vec<f64> = (0..n).map(|i| dense.poses[&format!("b{i}")].angle + 1e-3).collect();
        let problem = with_engine(&base, "maximal", newton.then_some(near.as_slice()));
        let text = problem.to_string();
        let sparse = virtwork::Problem::from_json(&text)
            .and_then(|p| p.solve())
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let total: f64 = m.lengths.iter().sum();
        // the size of the loads as drawn (a spring can be at its rest length at equilibrium,
        // where the forces, and the cross-check's force scale, vanish)
        let drawn = m.loads.iter().fold(0.0f64, |a, l| a.max(match l {
            LoadSpec::Force { fx, fy, .. } => fx.hypot(*fy),
            LoadSpec::Couple { m, .. } => m.abs() / total,
            LoadSpec::Spring { k, .. } => k * total,
            LoadSpec::Mass { m: mass, .. } => mass * m.gravity,
        }));
        for (b, want) in &dense.poses {
            let got = &sparse.poses[b];
            prop_assert!((got.x - want.x).abs() <= 1e-9 * total && (got.y - want.y).abs() <= 1e-9 * total
                && (got.angle - want.angle).abs() <= 1e-9,
                "{b}: dense {want:?}, sparse {got:?}\n{text}");
        }
        let fs = dense.cross_check.force_scale.max(drawn);
        for (name, w) in &dense.unknowns {
            let g = sparse.unknowns[name];
            let scale = if name.starts_with('U') { fs * total } else { 1.0 };
            prop_assert!((g - w).abs() <= 1e-9 * w.abs().max(scale), "{name}: dense {w}, sparse {g}\n{text}");
        }
        for (j, want) in &dense.cross_check.reactions {
            let got = &sparse.cross_check.reactions[j];
            for (c, w) in &want.components {
                let g = got.components[c];
                let scale = if c == "moment" { fs * total } else { fs };
                prop_assert!((g - w).abs() <= 1e-9 * w.abs().max(scale), "{j}.{c}: dense {w}, sparse {g}\n{text}");
            }
            for (c, w) in &want.by_virtual_work {
                let g = got.by_virtual_work[c];
                let scale = if c == "moment" { fs * total } else { fs };
                prop_assert!((g - w).abs() <= 1e-9 * w.abs().max(scale),
                    "{j}.{c} by virtual work: dense {w}, sparse (multiplier) {g}\n{text}");
            }
        }
        prop_assert_eq!(sparse.stability.kind, dense.stability.kind, "stability\n{}", text);
        // where every load vanishes at equilibrium (a spring at its rest length) the check's
        // force scale is round-off and so are its discrepancies, on either path
        if dense.cross_check.force_scale > 1e-9 * drawn {
            prop_assert!(sparse.cross_check.agrees, "cross-check\n{text}");
        }
    }
}

proptest! {
    // The sparse engine is dimensionless by construction (unknowns scaled by L and the load
    // scale, equations weighted by their units): a mechanism at lengths 10^k and forces 10^m
    // takes the same Newton iterations to the same answers (scaled).
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ca1_e009),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn the_sparse_engine_gives_the_same_answers_in_any_units(
        m in mech(),
        k in -6i32..=6,
        f in -6i32..=6,
        newton in any::<bool>(),
    ) {
        let mode = if newton { Mode::Angles } else { Mode::Couples };
        let (base, dof) = to_json_scaled(&m, 1.0, 1.0, mode);
        prop_assume!(dof > 0);
        let solve_maximal = |v: &Value| {
            let text = with_engine(v, "maximal", None).to_string();
            virtwork::Problem::from_json(&text).and_then(|p| p.solve())
        };
        let Ok(want) = solve_maximal(&base) else {
            return Err(TestCaseError::reject("not solved at unit scale"));
        };
        prop_assume!(want.stability.kind != "neutral");
        let (ls, fs) = (10f64.powi(k), 10f64.powi(f));
        let (scaled, _) = to_json_scaled(&m, ls, fs, mode);
        let text = scaled.to_string();
        let got = solve_maximal(&scaled).map_err(|e| {
            TestCaseError::fail(format!("solves at unit scale, not at lengths 1e{k}, forces 1e{f}: {e}\n{text}"))
        })?;
        for (name, w) in &want.unknowns {
            let g = got.unknowns[name];
            let unit = if name.starts_with('U') { fs * ls } else { 1.0 };
            let scale = if name.starts_with('U') { want.cross_check.force_scale.max(1.0) } else { 1.0 };
            prop_assert!((g / unit - w).abs() <= 1e-8 * w.abs().max(scale),
                "{name}: {w} at unit scale, {} at lengths 1e{k}, forces 1e{f}\n{text}", g / unit);
        }
        prop_assert_eq!(got.solver.iterations, want.solver.iterations,
            "iterations at lengths 1e{}, forces 1e{}\n{}", k, f, text);
        prop_assert_eq!(got.stability.kind, want.stability.kind, "stability\n{}", text);
    }
}
