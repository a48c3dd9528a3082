//! Conservative loads give the same generalized forces whether taken as forces (f·∂r/∂q) or
//! through the potential (−∂V/∂q), at configurations away from equilibrium too; and the Newton
//! iteration with the exact Jacobian converges quadratically.

mod common;
use common::{parameter_sets, problem};
use virtwork::equilibrium::Equilibrium;
use virtwork::sample::Rng;

#[test]
fn forces_equal_minus_gradient_of_potential() {
    for &name in common::BUNDLED {
        let p = problem(name);
        let model = p.model();
        let mut rng = Rng::new(42);
        for params in parameter_sets(&p, 10, 7) {
            let inst = model.instantiate(&params).unwrap();
            let eq = Equilibrium::new(model, &inst).unwrap();
            // perturb every coordinate from its starting value; unknown magnitudes random
            let q: Vec<f64> = inst
                .coords
                .iter()
                .zip(&model.coords)
                .map(|(v, c)| {
                    if c.is_angle() {
                        v + rng.uniform(-0.3, 0.3)
                    } else {
                        v + rng.uniform(-0.2, 0.2) * inst.length_scale
                    }
                })
                .collect();
            let u: Vec<f64> = (0..eq.nu()).map(|_| rng.uniform(-50.0, 50.0)).collect();
            let ev = eq.evaluate_at(&q, &u).unwrap();
            let from_v = eq.potential_forces(&ev).unwrap();
            for (j, (a, b)) in ev.forces.iter().zip(&from_v).enumerate() {
                let scale = ev.scales[j].max(1e-300);
                assert!(
                    (a - b).abs() <= 1e-11 * scale,
                    "{name} Q_{j}: f·∂r/∂q = {a:.17e}, −∂V/∂q = {b:.17e} (scale {scale:.3e}) at {params:?}"
                );
            }
        }
    }
}

#[test]
fn pendulum_released_at_60_degrees_converges_quadratically() {
    // A plain pendulum under gravity: a solver without the geometric stiffness (∂²r/∂q²)
    // has a singular or wrong Jacobian here. Start at 60° from the bottom with no side load.
    let json = r#"{
      "parameters": { "m": 2, "g": 9.81, "l": 1.5 },
      "bodies": [ { "name": "rod", "type": "bar", "length": "l", "mass": "m", "mass_center": "end" } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "rod.start", "at": [0, 0] } ],
      "loads": [ { "type": "gravity", "g": "g" } ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": "60 deg" } ],
      "unknowns": ["theta"]
    }"#;
    let s = virtwork::Problem::from_json(json).unwrap().solve().unwrap();
    assert!(
        s.unknowns["theta"].abs() < 1e-12,
        "theta = {}",
        s.unknowns["theta"]
    );
    assert_eq!(s.stability.kind, "stable");
    let h = &s.solver.history;
    assert!(h.len() >= 3, "history {h:?}");
    // quadratic: once in the basin, r_{k+1} ≤ C r_k² with a modest C
    let mut quadratic_steps = 0;
    for w in h.windows(2) {
        if w[0] < 0.1 && w[1] > 1e-15 {
            assert!(w[1] <= 5.0 * w[0] * w[0], "not quadratic: {h:?}");
            quadratic_steps += 1;
        }
    }
    assert!(quadratic_steps >= 1, "history {h:?}");
}

#[test]
fn an_upside_down_pendulum_is_found_and_called_unstable() {
    let json = r#"{
      "bodies": [ { "name": "rod", "type": "bar", "length": 1, "mass": 1 } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "rod.start", "at": [0, 0] } ],
      "loads": [ { "type": "gravity", "g": 9.81 } ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": "170 deg" } ],
      "unknowns": ["theta"]
    }"#;
    let s = virtwork::Problem::from_json(json).unwrap().solve().unwrap();
    assert!((s.unknowns["theta"] - std::f64::consts::PI).abs() < 1e-10);
    assert_eq!(s.stability.kind, "unstable");
    assert!(s.warnings.iter().any(|w| w.contains("unstable")));
}

#[test]
fn millimetres_and_kilonewtons_solve_like_metres_and_newtons() {
    // The two-bar pendulum in m/N and in mm/kN: same iterations, same angles, reactions scaled.
    let si = problem("two_bar_pendulum.json");
    let mut mm = problem("two_bar_pendulum.json");
    mm.set_parameter("l", 1000.0).unwrap();
    mm.set_parameter("W", 0.010).unwrap();
    mm.set_parameter("P", 0.005).unwrap();
    let (a, b) = (si.solve().unwrap(), mm.solve().unwrap());
    assert_eq!(a.solver.iterations, b.solver.iterations);
    for k in ["theta1", "theta2"] {
        common::close(k, b.unknowns[k], a.unknowns[k], 1e-12);
    }
    common::close(
        "A.fx",
        b.cross_check.reactions["A"].fx * 1000.0,
        a.cross_check.reactions["A"].fx,
        1e-12,
    );
}

#[test]
fn exact_jacobian_of_q_matches_central_differences() {
    // ∂Q/∂q by dual numbers through the position analysis, against central differences, for
    // open chains, a closed loop and a mechanism with springs
    let fourbar = r#"{
      "bodies": [
        { "name": "crank", "type": "bar", "length": 1, "mass": 1 },
        { "name": "coupler", "type": "bar", "length": 2.5, "mass": 2, "guess": { "angle": 0.3 } },
        { "name": "rocker", "type": "bar", "length": 2, "mass": 1.5, "guess": { "angle": 1.9 } }
      ],
      "joints": [
        { "name": "O", "type": "pivot", "point": "crank.start", "at": [0, 0] },
        { "name": "A", "type": "pin", "points": ["crank.end", "coupler.start"] },
        { "name": "B", "type": "pin", "points": ["coupler.end", "rocker.end"] },
        { "name": "D", "type": "pivot", "point": "rocker.start", "at": [3, 0] }
      ],
      "loads": [ { "type": "gravity", "g": 9.81 }, { "name": "F", "type": "force", "point": "coupler.center", "vector": [5, -3] },
                 { "type": "spring", "points": ["rocker.end", [4, 3]], "stiffness": 20, "rest_length": 1 } ],
      "coordinates": [ { "name": "phi", "type": "angle", "body": "crank", "guess": 1.0 } ],
      "unknowns": ["phi"]
    }"#;
    let mut texts = vec![fourbar.to_string()];
    for name in [
        "cart_pendulum.json",
        "two_bar_pendulum.json",
        "bead_on_wire.json",
        "slider_crank.json",
    ] {
        texts.push(
            std::fs::read_to_string(format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR")))
                .unwrap(),
        );
    }
    for text in texts {
        let p = virtwork::Problem::from_json(&text).unwrap();
        let model = p.model();
        let inst = model.instantiate(&p.parameter_values().unwrap()).unwrap();
        let eq = Equilibrium::new(model, &inst).unwrap();
        let q0: Vec<f64> = inst.coords.iter().map(|v| v + 0.05).collect();
        let u: Vec<f64> = (0..eq.nu()).map(|i| 10.0 + i as f64).collect();
        let ev = eq.evaluate_at(&q0, &u).unwrap();
        let d = eq.derivatives(&ev).unwrap();
        let n = ev.q.len();
        for c in 0..n {
            let h = 1e-6
                * if model.coords[c].is_angle() {
                    1.0
                } else {
                    inst.length_scale
                };
            let mut qp = ev.q.clone();
            qp[c] += h;
            let mut qm = ev.q.clone();
            qm[c] -= h;
            let (fp, fm) = (
                eq.evaluate_at(&qp, &u).unwrap(),
                eq.evaluate_at(&qm, &u).unwrap(),
            );
            for r in 0..n {
                let fd = (fp.forces[r] - fm.forces[r]) / (2.0 * h);
                let scale = ev.scales[r].max(1e-300)
                    / if model.coords[c].is_angle() {
                        1.0
                    } else {
                        inst.length_scale
                    };
                assert!(
                    (fd - d[(r, c)]).abs() <= 1e-6 * scale,
                    "∂Q_{r}/∂q_{c}: exact {} vs differences {fd}",
                    d[(r, c)]
                );
            }
        }
    }
}
