//! The scaled-problem property: a mechanism built from the input bytes, with its lengths times
//! 10^k and its forces times 10^m (k, m in −6..=6, also from the bytes), has the same answers,
//! scaled, in the same number of iterations. A difference is a finding.
#![no_main]
use libfuzzer_sys::fuzz_target;
use serde_json::{json, Value};

struct Bytes<'a>(&'a [u8], usize);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        b
    }
    /// A number in [lo, hi) from one byte.
    fn in_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * f64::from(self.byte()) / 256.0
    }
}

/// The mechanism: a chain of bars from a pivot, forces, masses and springs on it; the unknowns
/// are couples (a linear solve) or the bars' angles (Newton).
fn mechanism(b: &mut Bytes, ls: f64, fs: f64) -> (Value, bool) {
    let n = 1 + usize::from(b.byte() % 3);
    let newton = b.byte() % 2 == 1;
    let lengths: Vec<f64> = (0..n).map(|_| b.in_range(0.3, 3.0)).collect();
    let angles: Vec<f64> = (0..n).map(|_| b.in_range(-3.0, 3.0)).collect();
    let bodies: Vec<Value> = (0..n)
        .map(|i| json!({ "name": format!("b{i}"), "type": "bar", "length": lengths[i] * ls,
                         "mass": b.in_range(0.1, 5.0) * fs, "guess": { "angle": angles[i] } }))
        .collect();
    let mut joints = vec![json!({ "name": "O", "type": "pivot", "point": "b0.start", "at": [0, 0] })];
    for i in 1..n {
        joints.push(json!({ "type": "pin", "points": [format!("b{}.end", i - 1), format!("b{i}.start")] }));
    }
    let mut loads = vec![json!({ "type": "gravity", "g": 9.81 })];
    for i in 0..n {
        loads.push(json!({ "type": "force", "point": format!("b{i}.end"),
                           "vector": [b.in_range(-50.0, 50.0) * fs, b.in_range(-50.0, 50.0) * fs] }));
        if b.byte() % 2 == 0 {
            loads.push(json!({ "type": "spring", "points": [format!("b{i}.center"), [b.in_range(-3.0, 3.0) * ls, b.in_range(-3.0, 3.0) * ls]],
                               "stiffness": b.in_range(1.0, 100.0) * fs / ls, "rest_length": b.in_range(0.0, 2.0) * ls }));
        }
    }
    let mut coords = Vec::new();
    let mut unknowns = Vec::new();
    for i in 0..n {
        if newton {
            coords.push(json!({ "name": format!("q{i}"), "type": "angle", "body": format!("b{i}"), "guess": angles[i] }));
            unknowns.push(json!(format!("q{i}")));
        } else {
            coords.push(json!({ "name": format!("q{i}"), "type": "angle", "body": format!("b{i}"), "value": angles[i] }));
            loads.push(json!({ "name": format!("U{i}"), "type": "couple", "body": format!("b{i}") }));
            unknowns.push(json!(format!("U{i}")));
        }
    }
    let v = json!({ "bodies": bodies, "joints": joints, "loads": loads, "coordinates": coords, "unknowns": unknowns });
    (v, newton)
}

fn solve(v: &Value) -> Option<virtwork::Solution> {
    let p = virtwork::Problem::from_json(&v.to_string()).ok()?;
    let s = p.solve().ok()?;
    s.warnings.iter().all(|w| !w.contains("singular")).then_some(s)
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let k = i32::from(data[0] % 13) - 6;
    let m = i32::from(data[1] % 13) - 6;
    let (ls, fs) = (10f64.powi(k), 10f64.powi(m));
    let (base, newton) = mechanism(&mut Bytes(&data[2..], 0), 1.0, 1.0);
    let Some(want) = solve(&base) else { return };
    // Whatever path found the answer (Newton on Q, the linear solve, the sparse engine as the
    // fallback, continuation), the same problem in other units must solve the same way.
    let (scaled, _) = mechanism(&mut Bytes(&data[2..], 0), ls, fs);
    let got = solve(&scaled)
        .unwrap_or_else(|| panic!("solves at unit scale, not at lengths 1e{k}, forces 1e{m}: {scaled}"));
    for (name, w) in &want.unknowns {
        let unit = if name.starts_with('U') { ls * fs } else { 1.0 };
        let g = got.unknowns[name] / unit;
        let scale = if name.starts_with('U') { want.cross_check.force_scale.max(1.0) } else { 1.0 };
        assert!((g - w).abs() <= 1e-7 * w.abs().max(scale), "{name}: {w} vs {g} at 1e{k}, 1e{m}: {scaled}");
    }
    if newton {
        assert_eq!(got.solver.iterations, want.solver.iterations, "iterations at 1e{k}, 1e{m}: {scaled}");
    }
});
