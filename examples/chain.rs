//! Writes the closed hanging chain of ../shared/REFERENCE-PROBLEMS.md §7 as a problem file:
//! N equal bars pinned end to end, the first link's start pinned to ground at (0, 0) and the
//! last link's end at (D, 0), total length L = 1.5, span D = 1, each link's weight
//! proportional to its length (1 per unit length), the coordinates the angles of links
//! 2 … N−1, started from the V that meets both ends (the first half of the links at −α, the
//! rest at +α, cos α = D/L).
//!
//! ```text
//! cargo run --example chain -- 10000 > chain.json
//! cargo run --release -- solve chain.json --json
//! ```

use std::fmt::Write as _;
use std::io::Write as _;

/// The problem file for `n` links (n ≥ 3).
pub fn chain(n: usize) -> String {
    let (total, span) = (1.5f64, 1.0f64);
    let s = total / n as f64;
    let alpha = (span / total).acos();
    let angle = |k: usize| if 2 * k < n { -alpha } else { alpha };
    let mut out = String::new();
    let _ = write!(
        out,
        "{{\n  \"title\": \"Closed hanging chain, {n} links (REFERENCE-PROBLEMS §7)\",\n"
    );
    out.push_str("  \"bodies\": [\n");
    for k in 0..n {
        let sep = if k + 1 < n { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"L{k}\", \"type\": \"bar\", \"length\": {s}, \"guess\": {{ \"angle\": {} }} }}{sep}",
            angle(k)
        );
    }
    out.push_str("  ],\n  \"joints\": [\n");
    out.push_str(
        "    { \"name\": \"A\", \"type\": \"pivot\", \"point\": \"L0.start\", \"at\": [0, 0] },\n",
    );
    for k in 1..n {
        let _ = writeln!(
            out,
            "    {{ \"name\": \"P{k}\", \"type\": \"pin\", \"points\": [\"L{}.end\", \"L{k}.start\"] }},",
            k - 1
        );
    }
    let _ = writeln!(
        out,
        "    {{ \"name\": \"B\", \"type\": \"pivot\", \"point\": \"L{}.end\", \"at\": [{span}, 0] }}",
        n - 1
    );
    out.push_str("  ],\n  \"loads\": [\n");
    for k in 0..n {
        let sep = if k + 1 < n { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"w{k}\", \"type\": \"force\", \"point\": \"L{k}.center\", \"vector\": [0, {}] }}{sep}",
            -s
        );
    }
    out.push_str("  ],\n  \"coordinates\": [\n");
    for k in 1..n - 1 {
        let sep = if k + 2 < n { "," } else { "" };
        let _ = writeln!(
            out,
            "    {{ \"name\": \"phi{k}\", \"type\": \"angle\", \"body\": \"L{k}\", \"guess\": {} }}{sep}",
            angle(k)
        );
    }
    out.push_str("  ],\n  \"unknowns\": [");
    let names: Vec<String> = (1..n - 1).map(|k| format!("\"phi{k}\"")).collect();
    out.push_str(&names.join(", "));
    out.push_str("]\n}\n");
    out
}

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "100".to_string());
    let n: usize = match arg.parse() {
        Ok(n) if n >= 3 => n,
        _ => {
            eprintln!("usage: cargo run --example chain -- N   (N ≥ 3 links)");
            std::process::exit(2);
        }
    };
    let text = chain(n);
    let mut stdout = std::io::stdout().lock();
    if stdout.write_all(text.as_bytes()).is_err() {
        std::process::exit(1);
    }
}
