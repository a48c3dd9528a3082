//! Untrusted submissions against a fixed exercise (the tethered cart): any bytes as a batch of
//! lines, as an answers object and as NAME = ANSWER text must be graded or reported, never
//! panic, and every output must carry no raw control character.

#![no_main]
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;
use virtwork::check::{BatchFormat, Checker, Submission};

fn checker() -> &'static Checker {
    static C: OnceLock<Checker> = OnceLock::new();
    C.get_or_init(|| {
        let text = include_str!("../../problems/tethered_cart.json");
        let p = virtwork::Problem::from_json(text).expect("bundled problem");
        let c = Checker::new(&p, None).expect("checker");
        c.prepare().expect("draws");
        c
    })
}

fuzz_target!(|data: &[u8]| {
    let c = checker();
    for format in [BatchFormat::Json, BatchFormat::Text, BatchFormat::Csv] {
        let mut out = Vec::new();
        let _ = virtwork::check::grade_stream(c, data, "fuzz", format, &mut out);
        if format == BatchFormat::Text {
            let text = String::from_utf8_lossy(&out);
            assert!(!text.chars().any(|ch| ch.is_control() && ch != '\n'), "raw control character");
        }
    }
    if let Ok(text) = std::str::from_utf8(data) {
        for sub in [Submission::from_lines(text), Submission::from_json(text, "f").unwrap_or_default()] {
            let r = c.check_submission(&sub);
            let t = virtwork::check::text(&r);
            assert!(!t.chars().any(|ch| ch.is_control() && ch != '\n'), "raw control character");
            let pl = virtwork::check::prairielearn(&r).to_string();
            assert!(pl.len() < 1 << 20);
        }
    }
});
