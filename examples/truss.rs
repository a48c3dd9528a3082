//! Writes a Pratt truss of `n` panels as a problem file: bottom nodes B0 … Bn a panel `a`
//! apart, top nodes T1 … T(n−1) at height `h`, joined by links (members) — the bottom and top
//! chords, the verticals, the end posts B0–T1 and Bn–T(n−1), and the diagonals sloping down
//! toward the middle (Ti–B(i+1) in the left half, Ti–B(i−1) in the right) —, a pivot at B0, a
//! roller at Bn, and a load P down at every inner bottom node. 4n − 3 members and 3 support
//! components for 2·2n node equations: statically determinate.
//!
//! ```text
//! cargo run --example truss -- 6 > pratt.json
//! cargo run --release -- solve pratt.json
//! ```

use std::fmt::Write as _;
use std::io::Write as _;

/// The members of an n-panel Pratt truss as (name, first node, second node).
pub fn members(n: usize) -> Vec<(String, String, String)> {
    let mut m = Vec::new();
    let mut add = |a: String, b: String| m.push((format!("{a}{b}"), a, b));
    for i in 0..n {
        add(format!("B{i}"), format!("B{}", i + 1));
    }
    for i in 1..n - 1 {
        add(format!("T{i}"), format!("T{}", i + 1));
    }
    for i in 1..n {
        add(format!("B{i}"), format!("T{i}"));
    }
    add("B0".to_string(), "T1".to_string());
    add(format!("B{n}"), format!("T{}", n - 1));
    for i in 1..n {
        if 2 * i < n {
            add(format!("T{i}"), format!("B{}", i + 1));
        } else if 2 * i > n + n % 2 {
            // an odd truss's middle panel keeps the left half's diagonal only
            add(format!("T{i}"), format!("B{}", i - 1));
        }
    }
    m
}

/// Where a node is, in panels and heights: (x / a, y / h).
pub fn node_at(name: &str) -> (f64, f64) {
    let (kind, i) = name.split_at(1);
    let i: f64 = i.parse().unwrap_or(0.0);
    (i, if kind == "T" { 1.0 } else { 0.0 })
}

/// The problem file for `n` panels (n ≥ 2; symmetric when n is even).
pub fn pratt(n: usize) -> String {
    let mut nodes: Vec<String> = (0..=n).map(|i| format!("B{i}")).collect();
    nodes.extend((1..n).map(|i| format!("T{i}")));
    let mut out = String::new();
    let _ = write!(
        out,
        "{{\n  \"title\": \"Pratt truss of {n} panels, a load P at every inner bottom node\",\n  \"parameters\": {{\n    \"a\": {{ \"value\": 2, \"range\": [0.5, 5], \"description\": \"panel length (m)\" }},\n    \"h\": {{ \"value\": 2, \"range\": [0.5, 5], \"description\": \"height (m)\" }},\n    \"P\": {{ \"value\": 10000, \"range\": [100, 100000], \"description\": \"load at each inner bottom node (N)\" }}\n  }},\n  \"bodies\": [\n"
    );
    for (k, node) in nodes.iter().enumerate() {
        let (x, y) = node_at(node);
        let sep = if k + 1 < nodes.len() { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"{node}\", \"type\": \"particle\", \"guess\": {{ \"x\": \"{x}*a\", \"y\": \"{y}*h\" }} }}{sep}"
        );
    }
    out.push_str("  ],\n  \"joints\": [\n");
    out.push_str(
        "    { \"name\": \"support\", \"type\": \"pivot\", \"point\": \"B0\", \"at\": [0, 0] },\n",
    );
    let _ = writeln!(
        out,
        "    {{ \"name\": \"roller\", \"type\": \"slider\", \"point\": \"B{n}\", \"through\": [\"{n}*a\", 0], \"direction\": [1, 0] }},"
    );
    let ms = members(n);
    for (k, (name, a, b)) in ms.iter().enumerate() {
        let (xa, ya) = node_at(a);
        let (xb, yb) = node_at(b);
        let (dx, dy) = ((xb - xa).abs(), (yb - ya).abs());
        let length = match (dx > 0.0, dy > 0.0) {
            (true, true) => "sqrt(a^2 + h^2)".to_string(),
            (true, false) => "a".to_string(),
            _ => "h".to_string(),
        };
        let sep = if k + 1 < ms.len() { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"{name}\", \"type\": \"link\", \"points\": [\"{a}\", \"{b}\"], \"length\": \"{length}\" }}{sep}"
        );
    }
    out.push_str("  ],\n  \"loads\": [\n");
    for i in 1..n {
        let sep = if i + 1 < n { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"P{i}\", \"type\": \"force\", \"point\": \"B{i}\", \"vector\": [0, \"-P\"] }}{sep}"
        );
    }
    out.push_str("  ],\n  \"coordinates\": [],\n  \"unknowns\": []\n}\n");
    out
}

#[allow(dead_code)]
fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|a| a.parse::<usize>().ok())
        .filter(|&n| n >= 2)
        .unwrap_or(6);
    let _ = std::io::stdout().write_all(pratt(n).as_bytes());
}
