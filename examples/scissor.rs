//! Writes a scissor lift (lazy tongs) of N stages as a problem file: each stage two bars of
//! length 2a pinned at their midpoints, the stages pinned end to end, the bottom left end
//! pivoted to ground and the bottom right end on a horizontal slider. A weight W hangs at the
//! top; the actuator force P that holds the lift at the angle θ pushes the slider toward the
//! pivot. One degree of freedom and N closed loops; by virtual work P = N · W · cot θ.
//!
//! ```text
//! cargo run --example scissor -- 1000 > scissor.json
//! cargo run --release -- solve scissor.json
//! ```

use std::fmt::Write as _;
use std::io::Write as _;

/// The problem file for `n` stages (n ≥ 1) with a = 0.5, W = 100 and θ = 50°.
pub fn scissor(n: usize) -> String {
    let (a, w, theta) = (0.5f64, 100.0f64, 50.0f64.to_radians());
    let mut out = String::new();
    let _ = write!(
        out,
        "{{\n  \"title\": \"Scissor lift, {n} stages: the actuator force P = N W cot(theta)\",\n"
    );
    let _ = write!(
        out,
        "  \"parameters\": {{\n    \"a\": {{ \"value\": {a}, \"range\": [0.1, 2] }},\n    \"W\": {{ \"value\": {w}, \"range\": [1, 1000] }},\n    \"theta\": {{ \"value\": {theta}, \"range\": [\"20 deg\", \"70 deg\"] }}\n  }},\n  \"bodies\": [\n"
    );
    let mut bodies = Vec::new();
    for k in 0..n {
        bodies.push(format!(
            "    {{ \"name\": \"A{k}\", \"type\": \"bar\", \"length\": \"2*a\", \"guess\": {{ \"angle\": \"theta\" }} }}"
        ));
        bodies.push(format!(
            "    {{ \"name\": \"B{k}\", \"type\": \"bar\", \"length\": \"2*a\", \"guess\": {{ \"angle\": \"pi - theta\" }} }}"
        ));
    }
    out.push_str(&bodies.join(",\n"));
    out.push_str("\n  ],\n  \"joints\": [\n");
    let mut joints = vec![
        "    { \"name\": \"O\", \"type\": \"pivot\", \"point\": \"A0.start\", \"at\": [0, 0] }"
            .to_string(),
        "    { \"name\": \"S\", \"type\": \"slider\", \"point\": \"B0.start\", \"through\": [0, 0], \"direction\": [1, 0] }"
            .to_string(),
    ];
    for k in 0..n {
        joints.push(format!(
            "    {{ \"name\": \"X{k}\", \"type\": \"pin\", \"points\": [\"A{k}.center\", \"B{k}.center\"] }}"
        ));
        if k + 1 < n {
            joints.push(format!(
                "    {{ \"name\": \"R{k}\", \"type\": \"pin\", \"points\": [\"A{k}.end\", \"B{}.start\"] }}",
                k + 1
            ));
            joints.push(format!(
                "    {{ \"name\": \"L{k}\", \"type\": \"pin\", \"points\": [\"B{k}.end\", \"A{}.start\"] }}",
                k + 1
            ));
        }
    }
    out.push_str(&joints.join(",\n"));
    let _ = write!(
        out,
        "\n  ],\n  \"loads\": [\n    {{ \"name\": \"W\", \"type\": \"force\", \"point\": \"A{}.end\", \"direction\": [0, -1], \"magnitude\": \"W\" }},\n    {{ \"name\": \"P\", \"type\": \"force\", \"point\": \"B0.start\", \"direction\": [-1, 0] }}\n  ],\n",
        n - 1
    );
    out.push_str("  \"coordinates\": [\n    { \"name\": \"q\", \"type\": \"angle\", \"body\": \"A0\", \"value\": \"theta\" }\n  ],\n");
    out.push_str("  \"unknowns\": [\"P\"]\n}\n");
    out
}

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "10".to_string());
    let n: usize = match arg.parse() {
        Ok(n) if n >= 1 => n,
        _ => {
            eprintln!("usage: cargo run --example scissor -- N   (N ≥ 1 stages)");
            std::process::exit(2);
        }
    };
    let text = scissor(n);
    let mut stdout = std::io::stdout().lock();
    if stdout.write_all(text.as_bytes()).is_err() {
        std::process::exit(1);
    }
}
