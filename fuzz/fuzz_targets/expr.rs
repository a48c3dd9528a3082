//! Expression parser + evaluator (f64 and dual numbers): never a panic, never a stack overflow.
#![no_main]
use libfuzzer_sys::fuzz_target;
use virtwork::expr::Expr;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let names = ["a", "b", "x", "theta"];
    let resolve = |n: &str| names.iter().position(|m| *m == n);
    if let Ok(e) = Expr::parse(text, &resolve) {
        if let Ok(v) = e.eval(&[1.5, -2.0, 0.25, 0.5]) {
            assert!(v.is_finite());
        }
        let d = [
            num_dual::Dual64::from(1.5),
            num_dual::Dual64::from(-2.0),
            num_dual::Dual64::new(0.25, 1.0),
            num_dual::Dual64::from(0.5),
        ];
        let _ = e.eval(&d);
    }
    let _ = Expr::names_in(text);
});
