//! The dynamics' paths on any problem file: the modes, the equations of motion at a state, a
//! short simulation, the forced response over each parameter, and the checker's dynamics
//! steps. Whatever the input, a result or a typed error, never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(problem) = virtwork::Problem::from_json(text) else { return };
    let flags = data.last().copied().unwrap_or(0);
    if let Ok(m) = problem.modes() {
        assert_eq!(m.modes.len(), m.coordinates.len());
        assert!(m.modes.iter().all(|x| x.omega.is_finite() && x.omega >= 0.0));
        let _ = m.text();
    }
    let n = problem.file().coordinates.len();
    let q = vec![0.1; n];
    let qd = vec![0.3; n];
    if let Ok(e) = problem.equations_of_motion(&q, &qd, 0.5) {
        assert_eq!(e.accelerations.len(), n);
    }
    if flags & 1 != 0 {
        if let Ok(s) = problem.simulate(0.5, Some(0.1), 1e-6) {
            let _ = (s.csv(), s.text());
        }
    }
    if flags & 2 != 0 {
        if let Some(name) = problem.parameter_names().first().map(|s| s.to_string()) {
            if let Ok(r) = problem.forced_response(&name, 0.5, 5.0, 4) {
                let _ = (r.csv(), r.text(), virtwork::plot::response_svg(&r));
            }
        }
    }
    if flags & 4 != 0 {
        if let Ok(c) = virtwork::check::Checker::new(&problem, None) {
            let names = ["T", "V", "eom_x", "eom_theta", "Q_x"];
            let answers = ["xdot^2", "x*xddot = thetadot", "sin(t)*xdot", "1/0", "thetaddot"];
            for (n, a) in names.iter().zip(answers) {
                let _ = c.check_one(n, a, 1.0, virtwork::check::NUMBER_TOL);
            }
        }
    }
});
