//! Dynamics (issue 14): Lagrange's equations from the statics kinematics, against the closed
//! forms of the lecture's cart with a pendulum, a damped pendulum, and an inverted one; the
//! Newton–Euler accelerations; energy in simulations.

mod common;
use virtwork::{ErrorKind, Problem};

const M: f64 = 2.0;
const MP: f64 = 1.0;
const L: f64 = 1.0;
const K: f64 = 100.0;
const C: f64 = 2.0;
const KT: f64 = 5.0;
const CT: f64 = 0.5;
const G: f64 = 9.81;
const F0: f64 = 10.0;
const W: f64 = 3.0;

fn cart() -> Problem {
    common::problem("cart_pendulum_dynamics.json")
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1.0),
        "{what}: got {got}, want {want}"
    );
}

/// The lecture's equations of motion solved for (ẍ, θ̈):
/// (M + m) ẍ + m l (θ̈ cos θ − θ̇² sin θ) + k x = −c ẋ + F,
/// m l² θ̈ + m l ẍ cos θ + m g l sin θ + k_t θ = −c_t θ̇ + F l cos θ.
fn lecture_accelerations(q: [f64; 2], qd: [f64; 2], t: f64) -> [f64; 2] {
    let (x, th) = (q[0], q[1]);
    let (xd, thd) = (qd[0], qd[1]);
    let f = F0 * (W * t).sin();
    let a = [[M + MP, MP * L * th.cos()], [MP * L * th.cos(), MP * L * L]];
    let b = [
        -C * xd + f + MP * L * thd * thd * th.sin() - K * x,
        -CT * thd + f * L * th.cos() - MP * G * L * th.sin() - KT * th,
    ];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ]
}

#[test]
fn the_equations_of_motion_are_the_lectures_at_random_states() {
    let p = cart();
    let mut seed = 7u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for _ in 0..20 {
        let q = [uniform(-0.5, 0.5), uniform(-2.5, 2.5)];
        let qd = [uniform(-3.0, 3.0), uniform(-5.0, 5.0)];
        let t = uniform(0.0, 4.0);
        let e = p.equations_of_motion(&q, &qd, t).unwrap();
        let want = lecture_accelerations(q, qd, t);
        for (i, &w) in want.iter().enumerate() {
            close("Lagrange q̈", e.accelerations[i], w, 1e-10);
            close("Newton–Euler q̈", e.newton_euler_accelerations[i], w, 1e-10);
        }
        // M(q) and h(q, q̇) as the lecture writes them
        let th = q[1];
        close("M_xx", e.mass_matrix[0][0], M + MP, 1e-12);
        close("M_xθ", e.mass_matrix[0][1], MP * L * th.cos(), 1e-12);
        close("M_θθ", e.mass_matrix[1][1], MP * L * L, 1e-12);
        close(
            "h_x",
            e.velocity_terms[0],
            -MP * L * qd[1] * qd[1] * th.sin(),
            1e-9,
        );
        close("h_θ", e.velocity_terms[1], 0.0, 1e-9);
        // the dashpots' part of Q: −c ẋ, −c_t θ̇
        close("Q_x dashpot", e.dashpot_forces[0], -C * qd[0], 1e-12);
        close("Q_θ dashpot", e.dashpot_forces[1], -CT * qd[1], 1e-12);
        // Q with the time force: Q_x = −c ẋ − k x + F0 sin ωt, Q_θ = … + F0 sin ωt · l cos θ
        let f = F0 * (W * t).sin();
        close(
            "Q_x",
            e.generalized_forces[0],
            -C * qd[0] - K * q[0] + f,
            1e-9,
        );
        close(
            "Q_θ",
            e.generalized_forces[1],
            -CT * qd[1] - KT * th - MP * G * L * th.sin() + f * L * th.cos(),
            1e-9,
        );
        let kinetic = 0.5 * (M + MP) * qd[0] * qd[0]
            + MP * L * qd[0] * qd[1] * th.cos()
            + 0.5 * MP * L * L * qd[1] * qd[1];
        close("T", e.kinetic_energy, kinetic, 1e-12);
        // V = ½ k x² + ½ k_t θ² − m g l cos θ (the spring's rest length puts its zero at x = 0)
        let v = 0.5 * K * q[0] * q[0] + 0.5 * KT * th * th - MP * G * L * th.cos();
        close("V", e.potential_energy, v, 1e-9);
    }
}

#[test]
fn the_cart_pendulums_modes_solve_det_k_minus_w2_m() {
    let m = cart().modes().unwrap();
    assert_eq!(m.coordinates, ["x", "theta"]);
    let want_m = [[M + MP, MP * L], [MP * L, MP * L * L]];
    let want_k = [[K, 0.0], [0.0, MP * G * L + KT]];
    let want_c = [[C, 0.0], [0.0, CT]];
    for i in 0..2 {
        for j in 0..2 {
            close("M", m.mass_matrix[i][j], want_m[i][j], 1e-12);
            close("K", m.stiffness_matrix[i][j], want_k[i][j], 1e-10);
            close("C", m.damping_matrix[i][j], want_c[i][j], 1e-12);
        }
    }
    // det(K − ω² M) = 0: a (ω²)² − b ω² + c = 0
    let a = want_m[0][0] * want_m[1][1] - want_m[0][1] * want_m[1][0];
    let b = want_k[0][0] * want_m[1][1] + want_k[1][1] * want_m[0][0];
    let c = want_k[0][0] * want_k[1][1];
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w = [
        ((b - disc) / (2.0 * a)).sqrt(),
        ((b + disc) / (2.0 * a)).sqrt(),
    ];
    assert!(m.stable, "{}", m.statement);
    for (i, &wi) in w.iter().enumerate() {
        close("ω", m.modes[i].omega, wi, 1e-10);
        close(
            "Hz",
            m.modes[i].frequency_hz,
            wi / (2.0 * std::f64::consts::PI),
            1e-10,
        );
        // the shape solves (K − ω² M) v = 0, its largest entry 1
        let v = [m.modes[i].shape["x"], m.modes[i].shape["theta"]];
        let w2 = wi * wi;
        let r = (want_k[0][0] - w2 * want_m[0][0]) * v[0] - w2 * want_m[0][1] * v[1];
        assert!(r.abs() < 1e-8 * K, "mode {i}: residual {r}");
        assert!(v.iter().any(|x| (x - 1.0).abs() < 1e-12));
        assert!(m.modes[i].damping_ratio > 0.0 && m.modes[i].damping_ratio < 0.2);
    }
}

/// A point mass m on a massless rod of length l from a pivot, a torsion dashpot c_t there:
/// ω_n = √(g/l), ζ = c_t / (2 m l² ω_n), ω_d = ω_n √(1 − ζ²). The same with a uniform bar
/// (inertia m l²/12 by default): ω_n = √(3g/(2l)).
fn pendulum(inertia: &str, c_t: f64, hang: &str) -> Problem {
    let text = format!(
        r#"{{ "parameters": {{ "m": 2, "l": 1.5, "g": 9.81, "c_t": {c_t} }},
  "bodies": [ {{ "name": "rod", "type": "bar", "length": "l", "mass": "m", "mass_center": "{hang}"{inertia} }} ],
  "joints": [ {{ "name": "O", "type": "pivot", "point": "rod.start", "at": [0, 0] }} ],
  "loads": [ {{ "type": "gravity", "g": "g" }}, {{ "type": "torsion_dashpot", "joint": "O", "coefficient": "c_t" }} ],
  "coordinates": [ {{ "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": 0.1 }} ],
  "unknowns": ["theta"] }}"#
    );
    Problem::from_json(&text).unwrap()
}

#[test]
fn a_damped_pendulum_has_w_d_equal_w_n_sqrt_one_minus_zeta_squared() {
    let (m, l, g) = (2.0f64, 1.5f64, 9.81f64);
    for c_t in [0.0, 0.8, 3.0] {
        let modes = pendulum(r#", "inertia": 0"#, c_t, "end").modes().unwrap();
        let wn = (g / l).sqrt();
        let zeta = c_t / (2.0 * m * l * l * wn);
        let mode = &modes.modes[0];
        close("ω_n", mode.omega, wn, 1e-10);
        close("ζ", mode.damping_ratio, zeta, 1e-10);
        close(
            "ω_d",
            mode.damped_omega,
            wn * (1.0 - zeta * zeta).sqrt(),
            1e-10,
        );
        close("θ₀", modes.equilibrium["theta"], 0.0, 1e-12);
    }
    // a uniform bar: the default inertia m l²/12 about its centre
    let modes = pendulum("", 0.0, "center").modes().unwrap();
    close(
        "ω_n bar",
        modes.modes[0].omega,
        (3.0 * g / (2.0 * l)).sqrt(),
        1e-10,
    );
}

#[test]
fn an_inverted_pendulum_is_unstable_with_its_divergence_rate() {
    // balanced upright by a torsion spring weaker than gravity: ω² = (k_t − m g l)/(m l²) < 0
    let text = r#"{ "parameters": { "m": 1, "l": 1, "g": 9.81, "k_t": 4 },
      "bodies": [ { "name": "rod", "type": "bar", "length": "l", "mass": "m", "mass_center": "end", "inertia": 0 } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "rod.start", "at": [0, 0] } ],
      "loads": [ { "type": "gravity", "g": "g" }, { "type": "torsion_spring", "joint": "O", "stiffness": "k_t", "rest_angle": "90 deg" } ],
      "coordinates": [ { "name": "theta", "type": "angle", "body": "rod", "reference": "up", "guess": 0 } ],
      "unknowns": ["theta"] }"#;
    let modes = Problem::from_json(text).unwrap().modes().unwrap();
    assert!(!modes.stable);
    assert!(
        modes.statement.starts_with("unstable"),
        "{}",
        modes.statement
    );
    let rate = modes.modes[0].divergence_rate.unwrap();
    close("divergence rate", rate, (9.81f64 - 4.0).sqrt(), 1e-10);
}

/// T and V of the cart and pendulum from a row of the simulation, by the lecture's formulas.
fn energy(row: &[f64], k: f64, k_t: f64) -> f64 {
    let (x, th, xd, thd) = (row[1], row[2], row[3], row[4]);
    0.5 * (M + MP) * xd * xd
        + MP * L * xd * thd * th.cos()
        + 0.5 * MP * L * L * thd * thd
        + 0.5 * k * x * x
        + 0.5 * k_t * th * th
        - MP * G * L * th.cos()
}

#[test]
fn without_dashpots_or_forcing_t_plus_v_stays_constant() {
    let text = std::fs::read_to_string(format!(
        "{}/problems/cart_pendulum_dynamics.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        r#""guess": 0 },
    { "name": "theta""#,
        r#""guess": 0, "value": 0.05, "velocity": 0.3 },
    { "name": "theta""#,
    )
    .replace(
        r#""reference": "down", "guess": 0 }"#,
        r#""reference": "down", "guess": 0, "value": 0.8, "velocity": -1 }"#,
    );
    let mut p = Problem::from_json(&text).unwrap();
    for (name, v) in [("c", 0.0), ("c_t", 0.0), ("F0", 0.0)] {
        p.set_parameter(name, v).unwrap();
    }
    let sim = p.simulate(10.0, Some(0.05), 1e-10).unwrap();
    assert_eq!(sim.rows.len(), 201);
    assert_eq!(sim.rows[0][1..5], [0.05, 0.8, 0.3, -1.0]);
    let e0 = energy(&sim.rows[0], K, KT);
    for row in &sim.rows {
        let e = energy(row, K, KT);
        assert!(
            (e - e0).abs() <= 1e-7 * e0.abs(),
            "t = {}: {e} vs {e0}",
            row[0]
        );
    }
    assert!(sim.relative_energy_error < 1e-7);
    assert!((sim.rows.last().unwrap()[0] - 10.0).abs() < 1e-12);
}

#[test]
fn with_dashpots_and_forcing_the_energy_balance_holds() {
    let sim = cart().simulate(5.0, Some(0.01), 1e-10).unwrap();
    let col = |name: &str| sim.columns.iter().position(|c| c == name).unwrap();
    let (d, w) = (col("dissipated"), col("work_in"));
    // dissipated = ∫ (c ẋ² + c_t θ̇²) dt, by the trapezoidal rule on the rows
    let mut integral = 0.0;
    for pair in sim.rows.windows(2) {
        let power = |r: &[f64]| C * r[3] * r[3] + CT * r[4] * r[4];
        integral += 0.5 * (pair[1][0] - pair[0][0]) * (power(&pair[0]) + power(&pair[1]));
    }
    let last = sim.rows.last().unwrap();
    assert!(last[d] > 0.1, "the dashpots dissipate: {}", last[d]);
    close("dissipated", last[d], integral, 1e-3);
    for row in &sim.rows {
        let balance = energy(row, K, KT) + row[d] - row[w] - energy(&sim.rows[0], K, KT);
        assert!(
            balance.abs() < 1e-6 * last[w].abs().max(1.0),
            "t = {}: {balance}",
            row[0]
        );
    }
}

#[test]
fn statics_reads_the_time_from_settings() {
    // at t = π/(2ω) the force is F0: the statics answer of problems/cart_pendulum.json
    let text = std::fs::read_to_string(format!(
        "{}/problems/cart_pendulum_dynamics.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let at_peak = text.replacen(
        '{',
        &format!(
            r#"{{ "settings": {{ "time": {} }},"#,
            std::f64::consts::PI / (2.0 * W)
        ),
        1,
    );
    let s = Problem::from_json(&at_peak).unwrap().solve().unwrap();
    close("x", s.unknowns["x"], F0 / K, 1e-10);
    let th = s.unknowns["theta"];
    close(
        "θ balance",
        MP * G * L * th.sin() + KT * th,
        F0 * L * th.cos(),
        1e-9,
    );
    let s = cart().solve().unwrap(); // t = 0: no force
    close("x at t = 0", s.unknowns["x"], 0.0, 1e-12);
    assert!(!s.parameters.contains_key("t"), "t is not a parameter");
}

#[test]
fn dynamics_input_that_cannot_work_says_where() {
    let text = std::fs::read_to_string(format!(
        "{}/problems/cart_pendulum_dynamics.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // a block that turns needs an inertia
    let turning = r#"{ "parameters": {}, "bodies": [ { "name": "b", "type": "block", "mass": 1, "points": { "P": [1, 0] }, "mass_center": "P" } ],
      "joints": [ { "name": "O", "type": "pivot", "point": "b.origin", "at": [0, 0] } ],
      "loads": [ { "type": "gravity", "g": 9.81 } ],
      "coordinates": [ { "name": "phi", "type": "angle", "body": "b", "guess": -1 } ], "unknowns": ["phi"] }"#;
    let e = Problem::from_json(turning).unwrap().modes().unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("bodies[0].inertia"), "{e}");
    let e = Problem::from_json(&text.replace(r#""coefficient": "c" "#, r#""coefficient": "-c" "#))
        .unwrap()
        .solve()
        .unwrap_err();
    assert!(e.to_string().contains("loads[2].coefficient"), "{e}");
    let e = cart().simulate(-1.0, None, 1e-8).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("--to"), "{e}");
    let e = cart().simulate(1.0, Some(1e-9), 1e-8).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Limit);
    // t only in loads; no negative inertia; a dashpot's joint must exist
    let e = Problem::from_json(&text.replace(
        r#""length": "l", "mass": "m""#,
        r#""length": "l*(1 + t)", "mass": "m""#,
    ))
    .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(
        e.to_string().contains("bodies[1].length") && e.to_string().contains("only a load may use"),
        "{e}"
    );
    let e = Problem::from_json(&text.replace(r#""mass": "m""#, r#""mass": "-m""#))
        .unwrap()
        .solve()
        .unwrap_err();
    assert!(e.to_string().contains("bodies[1].mass"), "{e}");
    let e = Problem::from_json(&text.replace(r#""inertia": 0"#, r#""inertia": -1"#))
        .unwrap()
        .solve()
        .unwrap_err();
    assert!(e.to_string().contains("bodies[1].inertia"), "{e}");
    let e = Problem::from_json(&text.replace(
        r#""joint": "hinge", "coefficient""#,
        r#""joint": "elbow", "coefficient""#,
    ))
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("loads[4].joint: unknown joint \"elbow\""),
        "{e}"
    );
    // a torsion dashpot needs a pivot or a pin
    let e = Problem::from_json(&text.replace(
        r#""joint": "hinge", "coefficient""#,
        r#""joint": "rail", "coefficient""#,
    ))
    .unwrap_err();
    assert!(e.to_string().contains("is not a pivot or a pin"), "{e}");
}

/// The lecture's printed answers for the cart and pendulum, and the slips printed derivations
/// of it make, each told by its sentence.
#[test]
fn the_checker_grades_the_lectures_dynamics_steps() {
    use virtwork::check::{Checker, Verdict};
    let p = cart();
    let c = Checker::new(&p, p.file().exercise.as_ref()).unwrap();
    let asked: Vec<&str> = c.quantities().map(|q| q.0).collect();
    assert_eq!(asked, ["T", "V", "Q_x", "Q_theta", "eom_x", "eom_theta"]);
    let grade = |n: &str, a: &str| c.check_one(n, a, 1.0, virtwork::check::NUMBER_TOL);
    let right = [
        ("T", "(M+m)*xdot^2/2 + m*l*xdot*thetadot*cos(theta) + m*l^2*thetadot^2/2"),
        ("V", "k*x^2/2 + k_t*theta^2/2 - m*g*l*cos(theta)"),
        ("Q_x", "-c*xdot + F0*sin(omega*t) - k*x"),
        (
            "Q_theta",
            "-c_t*thetadot + F0*sin(omega*t)*l*cos(theta) - k_t*theta - m*g*l*sin(theta)",
        ),
        (
            "eom_x",
            "(M+m)*xddot + m*l*(thetaddot*cos(theta) - thetadot^2*sin(theta)) + k*x = -c*xdot + F0*sin(omega*t)",
        ),
        (
            "eom_theta",
            "m*l^2*thetaddot + m*l*xddot*cos(theta) + m*g*l*sin(theta) + k_t*theta = -c_t*thetadot + F0*sin(omega*t)*l*cos(theta)",
        ),
        // the same equation divided by l, rearranged: still right
        (
            "eom_theta",
            "m*l*thetaddot + m*xddot*cos(theta) + m*g*sin(theta) + k_t*theta/l + c_t*thetadot/l - F0*sin(omega*t)*cos(theta) = 0",
        ),
    ];
    for (n, a) in right {
        let r = grade(n, a);
        assert_eq!(r.verdict, Verdict::Correct, "{n} = {a}: {}", r.feedback);
    }
    let slips = [
        (
            "eom_x",
            "(M+m)*xddot + m*l*thetaddot*cos(theta) + k*x = -c*xdot + F0*sin(omega*t)",
            "misses the velocity terms",
        ),
        (
            "eom_theta",
            "m*l^2*thetaddot + m*l*xddot*cos(theta) + m*g*l*sin(theta) + k_t*theta = -c_t*theta + F0*sin(omega*t)*l*cos(theta)",
            "proportional to a rate: −c_t θ̇, not −c_t θ",
        ),
        (
            "Q_theta",
            "-c_t*theta + F0*sin(omega*t)*l*cos(theta) - k_t*theta - m*g*l*sin(theta)",
            "proportional to a rate",
        ),
        (
            "V",
            "k*xdot^2/2 + k_t*theta^2/2 - m*g*l*cos(theta)",
            "depends on the rate xdot",
        ),
        (
            "eom_x",
            "(M+m)*xddot + m*thetaddot*cos(theta) - m*l*thetadot^2*sin(theta) + k*x = -c*xdot + F0*sin(omega*t)",
            "lacks a factor l",
        ),
        (
            "T",
            "(M+m)*xdot^2/2 + m*l^2*thetadot^2/2",
            "is not the kinetic energy",
        ),
    ];
    for (n, a, why) in slips {
        let r = grade(n, a);
        assert_eq!(r.verdict, Verdict::Incorrect, "{n} = {a}");
        assert!(r.feedback.contains(why), "{n} = {a}: {}", r.feedback);
    }
    // a rate's name outside a step is not a parameter
    let r = grade("eom_x", "xddot = ");
    assert_eq!(r.verdict, Verdict::Invalid, "{}", r.feedback);
}

/// Newton–Euler's q̈ (each body's ΣF = m a_G, ΣM = I α, the reactions unknown) equals
/// Lagrange's at 100 random states of every bundled problem that moves. Massless bodies are
/// given a mass first (a massless mechanism has no dynamics), an unknown magnitude holds its
/// equilibrium value.
#[test]
fn newton_euler_agrees_with_lagrange_on_every_bundled_problem() {
    let mut tested = 0;
    for name in common::BUNDLED {
        let text =
            std::fs::read_to_string(format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR")))
                .unwrap();
        let mut file: virtwork::ProblemFile = serde_json::from_str(&text).unwrap();
        if file.coordinates.is_empty() {
            continue; // a structure: nothing moves
        }
        for body in &mut file.bodies {
            use virtwork::format::Body;
            match body {
                Body::Bar { mass, .. } | Body::Particle { mass, .. } => {
                    mass.get_or_insert(1.5.into());
                }
                Body::Block { mass, inertia, .. } => {
                    mass.get_or_insert(1.5.into());
                    inertia.get_or_insert(0.7.into());
                }
            }
        }
        let angle: Vec<bool> = file
            .coordinates
            .iter()
            .map(|c| {
                matches!(
                    c,
                    virtwork::format::Coordinate::Angle { .. }
                        | virtwork::format::Coordinate::RelativeAngle { .. }
                )
            })
            .collect();
        let p = Problem::new(file).unwrap();
        let base = p.solve().unwrap_or_else(|e| panic!("{name}: {e}"));
        let q0: Vec<f64> = base.coordinates.values().copied().collect();
        let mut seed = 11u64;
        let mut uniform = |lo: f64, hi: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        for _ in 0..100 {
            let q: Vec<f64> = q0
                .iter()
                .zip(&angle)
                .map(|(v, &a)| {
                    v + if a {
                        uniform(-0.15, 0.15)
                    } else {
                        uniform(-0.02, 0.02)
                    }
                })
                .collect();
            let qd: Vec<f64> = q.iter().map(|_| uniform(-1.0, 1.0)).collect();
            let e = p
                .equations_of_motion(&q, &qd, uniform(0.0, 2.0))
                .unwrap_or_else(|e| panic!("{name} at {q:?}: {e}"));
            let scale = e.accelerations.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            for (l, n) in e.accelerations.iter().zip(&e.newton_euler_accelerations) {
                assert!(
                    (l - n).abs() <= 1e-10 * scale,
                    "{name} at {q:?}, {qd:?}: Lagrange {l}, Newton–Euler {n}"
                );
            }
        }
        tested += 1;
    }
    assert!(tested >= 8, "only {tested} problems move");
}

#[test]
fn the_forced_response_is_the_closed_forms() {
    // one degree of freedom: |X| = F0/√((k − M Ω²)² + (c Ω)²), lagging by atan2(c Ω, k − M Ω²)
    let text = r#"{ "parameters": { "M": 2, "k": 50, "c": 3, "F0": 4, "omega": 1 },
      "bodies": [ { "name": "cart", "type": "block", "mass": "M" } ],
      "joints": [ { "name": "rail", "type": "slider", "point": "cart", "direction": [1, 0], "rotation": false } ],
      "loads": [
        { "type": "spring", "points": [[-1, 0], "cart"], "stiffness": "k", "rest_length": 1 },
        { "type": "dashpot", "points": [[-1, 0], "cart"], "coefficient": "c" },
        { "type": "force", "point": "cart", "vector": ["F0*sin(omega*t)", 0] } ],
      "coordinates": [ { "name": "x", "type": "x", "point": "cart", "guess": 0 } ],
      "unknowns": ["x"] }"#;
    let r = Problem::from_json(text)
        .unwrap()
        .forced_response("omega", 1.0, 10.0, 18)
        .unwrap();
    assert_eq!(r.rows.len(), 19);
    for row in &r.rows {
        let w = row.omega;
        let (re, im) = (50.0 - 2.0 * w * w, 3.0 * w);
        close("|X|", row.amplitude["x"], 4.0 / re.hypot(im), 1e-10);
        close(
            "phase",
            row.phase_deg["x"],
            -im.atan2(re).to_degrees(),
            1e-9,
        );
    }
    // the cart and pendulum at Ω = 2: (K − Ω² M + iΩ C) X̂ = F̂, F̂ = −i F0 (1, l)
    let r = cart().forced_response("omega", 2.0, 3.0, 1).unwrap();
    let w = 2.0;
    let a = [
        [K - w * w * (M + MP), -w * w * MP * L],
        [-w * w * MP * L, MP * G * L + KT - w * w * MP * L * L],
    ];
    let b = [[w * C, 0.0], [0.0, w * CT]];
    // solve the complex 2×2 system by Cramer's rule
    type Cx = (f64, f64);
    let mul = |x: Cx, y: Cx| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let sub = |x: Cx, y: Cx| (x.0 - y.0, x.1 - y.1);
    let div = |x: Cx, y: Cx| {
        let d = y.0 * y.0 + y.1 * y.1;
        ((x.0 * y.0 + x.1 * y.1) / d, (x.1 * y.0 - x.0 * y.1) / d)
    };
    let m = |i: usize, j: usize| (a[i][j], b[i][j]);
    let f = [(0.0, -F0), (0.0, -F0 * L)];
    let det = sub(mul(m(0, 0), m(1, 1)), mul(m(0, 1), m(1, 0)));
    let x = div(sub(mul(f[0], m(1, 1)), mul(m(0, 1), f[1])), det);
    let th = div(sub(mul(m(0, 0), f[1]), mul(m(1, 0), f[0])), det);
    close("|x|", r.rows[0].amplitude["x"], x.0.hypot(x.1), 1e-10);
    close("|θ|", r.rows[0].amplitude["theta"], th.0.hypot(th.1), 1e-10);
    // the phase relative to the forcing (−i F0: −90°)
    let phase = |z: Cx| {
        let mut p = (z.1.atan2(z.0) + std::f64::consts::FRAC_PI_2).to_degrees();
        if p > 180.0 {
            p -= 360.0;
        }
        p
    };
    close("x phase", r.rows[0].phase_deg["x"], phase(x), 1e-9);
    close("θ phase", r.rows[0].phase_deg["theta"], phase(th), 1e-9);
    // nothing forces a problem whose loads do not depend on t
    let e = pendulum(r#", "inertia": 0"#, 0.5, "end")
        .forced_response("m", 1.0, 2.0, 4)
        .unwrap_err();
    assert!(e.to_string().contains("no load depends on t"), "{e}");
}

#[test]
fn the_statics_report_names_the_terms_in_motion_and_in_time() {
    // the lecture's Q_x = −c ẋ + F0 sin ωt, Q_θ = −c_t θ̇ + F0 sin ωt · l cos θ: at rest the
    // dashpots' terms vanish, and the solution says what they become in motion
    let s = cart().solve().unwrap();
    let gx = &s.generalized_forces["x"];
    close("∂Q_x/∂ẋ", gx.rate_terms["dashpot"]["xdot"], -C, 1e-12);
    let gt = &s.generalized_forces["theta"];
    close(
        "∂Q_θ/∂θ̇",
        gt.rate_terms["torsion_dashpot"]["thetadot"],
        -CT,
        1e-12,
    );
    assert!(!gx.rate_terms.contains_key("torsion_dashpot"));
    assert_eq!(s.time_dependent, ["F"]);
    let report = virtwork::report::text(&s, &virtwork::report::ReportOptions::default());
    assert!(
        report.contains("in motion dashpot adds -2·xdot to Q_x"),
        "{report}"
    );
    assert!(report.contains("F depends on t"), "{report}");
    // a problem without dashpots or time says nothing of them
    let s = common::problem("cart_pendulum.json").solve().unwrap();
    assert!(s.time_dependent.is_empty());
    assert!(s.generalized_forces["x"].rate_terms.is_empty());
}
