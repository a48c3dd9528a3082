//! Problem parser + solver: any bytes must give a solution or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(problem) = virtwork::Problem::from_json(text) {
        if let Ok(s) = problem.solve() {
            // whatever comes out is finite
            for v in s.unknowns.values() {
                assert!(v.is_finite(), "non-finite unknown in {text}");
            }
            let _ = serde_json::to_string(&s);
        }
    }
});
