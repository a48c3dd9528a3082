//! Builds the hanging-bar problem in Rust, without JSON, and solves it.
//!
//! `cargo run --example build_in_rust`

use indexmap::IndexMap;
use virtwork::format::{Body, Coordinate, Joint, Load, Parameter, ProblemFile, Value};

fn main() -> Result<(), virtwork::Error> {
    let mut parameters = IndexMap::new();
    for (name, v) in [("F", 100.0), ("l", 2.0), ("a", 0.5)] {
        parameters.insert(name.to_string(), Parameter::Value(Value::Number(v)));
    }
    let mut points = IndexMap::new();
    points.insert("A".to_string(), ["a".into(), 0.0.into()]);
    let file = ProblemFile {
        title: Some("Hanging bar, built in Rust".into()),
        parameters,
        bodies: vec![Body::Bar {
            name: "bar".into(),
            length: "l".into(),
            points,
            mass: None,
            mass_center: None,
            inertia: None,
            guess: None,
        }],
        joints: vec![Joint::Pivot {
            name: Some("O".into()),
            point: "bar.start".into(),
            at: [0.0.into(), 0.0.into()],
        }],
        loads: vec![
            Load::Force {
                name: Some("F".into()),
                point: "bar.end".into(),
                vector: Some([0.0.into(), "-F".into()]),
                direction: None,
                magnitude: None,
            },
            Load::Force {
                name: Some("R".into()),
                point: "bar.A".into(),
                vector: None,
                direction: Some([0.0.into(), 1.0.into()]),
                magnitude: None,
            },
        ],
        coordinates: vec![Coordinate::Angle {
            name: "theta".into(),
            body: "bar".into(),
            reference: None,
            value: Some(0.0.into()),
            guess: None,
            velocity: None,
        }],
        unknowns: vec!["R".into()],
        ..Default::default()
    };
    let solution = virtwork::Problem::new(file)?.solve()?;
    println!("R = {} (F·l/a = 400)", solution.unknowns["R"]);
    println!(
        "pivot O: ({}, {})",
        solution.cross_check.reactions["O"].fx, solution.cross_check.reactions["O"].fy
    );
    Ok(())
}
