//! The Newton iteration with the exact Jacobian converges quadratically, finds unstable
//! equilibria too, and does not depend on the units. (That the loads' generalized forces equal
//! −∂V/∂q and that ∂Q/∂q matches central differences is tested inside the crate, in
//! src/equilibrium.rs, where the potential route lives.)

mod common;
use common::problem;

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
