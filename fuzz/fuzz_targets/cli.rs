//! The CLI's paths through the library on any problem file: parameter overrides, guesses,
//! released-constraint reactions, the report, every equilibrium, and the checker with answers.
//! Whatever the input, a result or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut problem) = virtwork::Problem::from_json(text) else { return };
    // the last byte picks the paths, as the flags would
    let flags = data.last().copied().unwrap_or(0);
    let names: Vec<String> = problem.parameter_names().iter().map(|s| s.to_string()).collect();
    if let Ok(values) = problem.parameter_values() {
        for (name, v) in names.iter().zip(values) {
            let _ = problem.set_parameter(name, v * (1.0 + f64::from(flags % 7) / 10.0));
        }
    }
    if flags & 1 != 0 {
        for name in ["theta", "x", "phi", "q0"] {
            let _ = problem.set_guess(name, f64::from(flags) / 40.0);
        }
    }
    let reactions: Vec<String> = ["O", "A", "B", "C", "pin2"].iter().map(|s| s.to_string()).collect();
    let options = problem.report_options(&reactions[..usize::from(flags % 3)]);
    if let Ok(s) = problem.solve() {
        if let Ok(o) = &options {
            let _ = virtwork::report::text(&s, o);
        }
        let _ = serde_json::to_string(&s);
    }
    // every equilibrium is up to 576 solves: for one input in eight
    if flags & 0x70 == 0x70 {
        let _ = problem.all_equilibria();
    }
    if flags & 4 != 0 {
        if let Ok(c) = virtwork::check::Checker::new(&problem, None) {
            let mut answers = indexmap::IndexMap::new();
            for (i, n) in names.iter().enumerate().take(3) {
                answers.insert(n.clone(), ["1", "x", "(", "F/(2*tan(theta))"][i % 4].to_string());
            }
            answers.insert("R".to_string(), "F/tan(theta)".to_string());
            answers.insert("dx_O/dtheta".to_string(), "0".to_string());
            let r = c.check(&answers);
            let _ = virtwork::check::gradescope(&r, c.gradescope_options());
            let _ = virtwork::check::prairielearn(&r);
        }
    }
});
