//! Every validation message of the problem model, driven once each: a small file that triggers
//! it, and the message (with its JSON path) that must come back.

use virtwork::{ErrorKind, Problem};

/// A pendulum-and-cart skeleton; `patch` replaces one part of it.
fn base() -> serde_json::Value {
    serde_json::json!({
        "parameters": { "l": 1, "m": 2 },
        "bodies": [
            { "name": "cart", "type": "block", "mass": "m" },
            { "name": "rod", "type": "bar", "length": "l", "mass": 1 },
            { "name": "bob", "type": "particle", "mass": 1 }
        ],
        "joints": [
            { "name": "rail", "type": "slider", "point": "cart", "rotation": false },
            { "name": "hinge", "type": "pin", "points": ["cart", "rod.start"] },
            { "name": "tip", "type": "pin", "points": ["rod.end", "bob"] }
        ],
        "loads": [
            { "name": "gravity", "type": "gravity", "g": 9.81 },
            { "name": "F", "type": "force", "point": "bob", "direction": [1, 0], "magnitude": 2 },
            { "name": "k", "type": "spring", "points": [[-1, 0], "cart"], "stiffness": 100, "rest_length": 1 }
        ],
        "coordinates": [
            { "name": "x", "type": "x", "point": "cart", "guess": 0 },
            { "name": "theta", "type": "angle", "body": "rod", "reference": "down", "guess": 0 }
        ],
        "unknowns": ["x", "theta"]
    })
}

#[track_caller]
fn refused(v: serde_json::Value, path: &str, fragment: &str) {
    let text = v.to_string();
    let err = match Problem::from_json(&text) {
        Err(e) => e,
        Ok(p) => match p.solve() {
            Err(e) => e,
            Ok(_) => panic!("expected {fragment:?}, but it solved:\n{text}"),
        },
    };
    let shown = err.to_string();
    assert!(
        shown.contains(fragment),
        "expected {fragment:?} in:\n{shown}"
    );
    assert!(
        shown.contains(path),
        "expected the path {path:?} in:\n{shown}"
    );
    assert!(!matches!(err.kind, ErrorKind::CrossCheck));
}

#[test]
fn the_base_problem_solves() {
    let s = Problem::from_json(&base().to_string())
        .unwrap()
        .solve()
        .unwrap();
    assert!(s.cross_check.agrees);
}

#[test]
fn names() {
    let mut v = base();
    v["bodies"][1]["name"] = "cart".into();
    refused(v, "bodies[1].name", "a second body named \"cart\"");
    let mut v = base();
    v["bodies"][0]["name"] = "ground".into();
    refused(v, "bodies[0].name", "\"ground\" is reserved");
    let mut v = base();
    v["bodies"][0]["name"] = "2cart".into();
    refused(v, "bodies[0].name", "must be letters, digits and '_'");
    let mut v = base();
    v["parameters"]["sin"] = 1.into();
    refused(v, "parameters.sin", "reserved by the expression language");
    let mut v = base();
    v["joints"][1]["name"] = "rail".into();
    refused(v, "joints[1].name", "a second joint named \"rail\"");
    let mut v = base();
    v["loads"][1]["name"] = "gravity".into();
    refused(v, "loads[1].name", "a second load named \"gravity\"");
    let mut v = base();
    v["coordinates"][1]["name"] = "x".into();
    refused(v, "coordinates[1].name", "a second coordinate named \"x\"");
    let mut v = base();
    v["bodies"][1]["points"] = serde_json::json!({ "end": [1, 0] });
    refused(
        v,
        "bodies[1].points.end",
        "already has a point named \"end\"",
    );
    let mut v = base();
    v["joints"][1]["points"][0] = "ground.origin".into();
    refused(
        v,
        "joints[1].points[0]",
        "a ground point is written as coordinates",
    );
}

#[test]
fn bodies() {
    let mut v = base();
    v["bodies"] = serde_json::json!([]);
    refused(v, "bodies", "the problem has no bodies");
    let mut v = base();
    v["bodies"][2]["guess"] = serde_json::json!({ "angle": 1 });
    refused(v, "bodies[2].guess.angle", "a particle has no angle");
    let mut v = base();
    v["bodies"][1]["mass"] = serde_json::Value::Null;
    v["bodies"][1]["mass_center"] = "end".into();
    refused(v, "bodies[1].mass_center", "a mass centre without a mass");
    let mut v = base();
    v["bodies"][1]["mass_center"] = "middle".into();
    refused(v, "bodies[1].mass_center", "has no point \"middle\"");
    let mut v = base();
    v["bodies"][0]["mass"] = "-m".into();
    refused(v, "bodies[0].mass", "must not be negative");
    let mut v = base();
    v["bodies"][1]["length"] = 0.into();
    refused(v, "bodies[1].length", "it must be positive");
}

#[test]
fn joints() {
    let mut v = base();
    v["joints"][1]["points"] = serde_json::json!(["rod.end", "rod.start"]);
    refused(
        v,
        "joints[1].points",
        "a pin must join two different bodies",
    );
    let mut v = base();
    v["joints"][0]["rotation"] = true.into();
    v["joints"][0]["angle"] = 0.5.into();
    refused(v, "joints[0].angle", "needs \"rotation\": false");
    let mut v = base();
    v["joints"][0] = serde_json::json!({ "type": "slider", "point": "bob", "rotation": false });
    refused(v, "joints[0].rotation", "a particle has no angle to lock");
    let mut v = base();
    v["joints"][0]["direction"] = serde_json::json!([0, 0]);
    refused(v, "joints[0].direction", "the direction is the zero vector");
    let mut v = base();
    v["joints"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "link", "points": [[0, 0], [1, 0]], "length": 1 }));
    refused(
        v,
        "joints[3].points",
        "a link between two ground points constrains nothing",
    );
    let mut v = base();
    v["joints"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "link", "points": ["bob", [0, -3]], "length": -1 }));
    refused(v, "joints[3].length", "it must be positive");
    let mut v = base();
    v["joints"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "curve", "point": "bob", "y": "x^" }));
    refused(v, "joints[3].y", "unexpected end of expression");
    // a weld joins two bodies that rotate
    let mut v = base();
    v["joints"][1] = serde_json::json!({ "type": "weld", "points": ["rod.end", "rod.start"] });
    refused(
        v,
        "joints[1].points",
        "a weld must join two different bodies",
    );
    let mut v = base();
    v["joints"][2] = serde_json::json!({ "type": "weld", "points": ["rod.end", "bob"] });
    refused(v, "joints[2].points[1]", "a particle has no angle to weld");
    let mut v = base();
    v["joints"][1] =
        serde_json::json!({ "type": "weld", "points": ["cart", "rod.start"], "angle": "90 dg" });
    refused(v, "joints[1].angle", "expression \"90 dg\"");
    let mut v = base();
    v["joints"][1] = serde_json::json!({ "type": "weld", "points": ["cart", "rod.tip"] });
    refused(
        v,
        "joints[1].points[1]",
        "body \"rod\" has no point \"tip\"",
    );
    // a torsion spring needs a hinge, and a weld is none
    let mut v = base();
    v["joints"][1] =
        serde_json::json!({ "name": "hinge", "type": "weld", "points": ["cart", "rod.start"] });
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "torsion_spring", "joint": "hinge", "stiffness": 1 }));
    refused(v, "loads[3].joint", "is not a pivot or a pin");
}

#[test]
fn loads() {
    let mut v = base();
    v["loads"][1] = serde_json::json!({ "name": "F", "type": "force", "point": "bob" });
    refused(
        v,
        "loads[1]",
        "a force needs a \"vector\" or a \"direction\"",
    );
    let mut v = base();
    v["loads"][1] = serde_json::json!({ "name": "F", "type": "force", "point": "bob", "vector": [1, 0], "direction": [1, 0] });
    refused(
        v,
        "loads[1]",
        "give either \"vector\", or \"direction\" and \"magnitude\", not both",
    );
    let mut v = base();
    v["loads"][1] =
        serde_json::json!({ "name": "F", "type": "force", "point": "bob", "direction": [1, 0] });
    refused(
        v,
        "loads[1]",
        "load \"F\" has no magnitude and is not an unknown",
    );
    let mut v = base();
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "couple", "body": "bob", "moment": 1 }));
    refused(v, "loads[3].body", "a couple cannot act on a particle");
    let mut v = base();
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "gravity", "g": 1 }));
    refused(v, "loads[3]", "gravity is given twice");
    let mut v = base();
    v["loads"].as_array_mut().unwrap().push(serde_json::json!({ "type": "spring", "points": ["bob", [0, 0]], "stiffness": 1, "rest_length": -1 }));
    refused(
        v,
        "loads[3].rest_length",
        "the rest length must not be negative",
    );
    let mut v = base();
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "torsion_spring", "joint": "rail", "stiffness": 1 }));
    refused(
        v,
        "loads[3].joint",
        "joint \"rail\" is not a pivot or a pin",
    );
    let mut v = base();
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "torsion_spring", "joint": "tip", "stiffness": 1 }));
    refused(
        v,
        "loads[3].joint",
        "a torsion spring needs bodies that rotate",
    );
    let mut v = base();
    v["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "type": "torsion_spring", "joint": "nope", "stiffness": 1 }));
    refused(v, "loads[3].joint", "unknown joint \"nope\"");
}

#[test]
fn coordinates_and_unknowns() {
    let mut v = base();
    v["coordinates"][1]["body"] = "bob".into();
    refused(
        v,
        "coordinates[1].body",
        "a particle has no angle; use an \"x\" or \"y\" coordinate",
    );
    let mut v = base();
    v["unknowns"] = serde_json::json!(["x", "x"]);
    refused(v, "unknowns[1]", "\"x\" is listed twice");
    let mut v = base();
    v["loads"][1]["name"] = "x".into();
    refused(v, "unknowns[0]", "\"x\" names both a coordinate and a load");
    let mut v = base();
    v["loads"][1] =
        serde_json::json!({ "name": "F", "type": "force", "point": "bob", "vector": [1, 0] });
    v["unknowns"] = serde_json::json!(["x", "F"]);
    refused(
        v,
        "unknowns[1]",
        "a force given as a vector cannot have an unknown magnitude",
    );
    let mut v = base();
    v["unknowns"] = serde_json::json!(["x", "gravity"]);
    refused(
        v,
        "unknowns[1]",
        "only a force's magnitude, a couple's moment or a tether's tension can be an unknown",
    );
    let mut v = base();
    v["unknowns"] = serde_json::json!(["x"]);
    refused(
        v,
        "coordinates[1]",
        "coordinate \"theta\" has no value and is not an unknown",
    );
}

#[test]
fn parameters_and_settings() {
    let mut v = base();
    // (serde_json's Value sorts keys: "a" comes first, "z" last)
    v["parameters"]["a"] = "l + 1".into();
    refused(
        v,
        "parameters.a",
        "a parameter may use only the parameters before it",
    );
    let mut v = base();
    v["parameters"]["z"] = "1/(l-1)".into();
    refused(v, "parameters.z", "is undefined: division by zero");
    for (field, value, msg) in [
        (
            "tolerance",
            serde_json::json!(0.5),
            "the tolerance must be in (0, 0.01)",
        ),
        (
            "cross_check_tolerance",
            serde_json::json!(2),
            "the cross-check tolerance must be in (0, 1)",
        ),
        (
            "max_iterations",
            serde_json::json!(0),
            "max_iterations must be in 1..=100000",
        ),
    ] {
        let mut v = base();
        v["settings"] = serde_json::json!({ field: value });
        refused(v, &format!("settings.{field}"), msg);
    }
    let mut v = base();
    let many: serde_json::Map<String, serde_json::Value> =
        (0..1001).map(|i| (format!("p{i}"), 1.into())).collect();
    v["parameters"] = serde_json::Value::Object(many);
    refused(v, "parameters", "at most 1000 parameters");
    let mut v = base();
    let loads: Vec<serde_json::Value> = (0..400_001)
        .map(|_| serde_json::json!({ "type": "couple", "body": "rod", "moment": 0 }))
        .collect();
    v["loads"] = serde_json::Value::Array(loads);
    refused(v, "loads", "400001 loads; at most 400000");
}

#[test]
fn several_errors_are_reported_together() {
    let mut v = base();
    v["joints"][1]["points"][0] = "kart".into();
    v["loads"][1]["point"] = "bobb".into();
    let e = Problem::from_json(&v.to_string()).unwrap_err();
    let shown = e.to_string();
    assert!(
        shown.contains("unknown body \"kart\"") && shown.contains("unknown body \"bobb\""),
        "{shown}"
    );
    assert_eq!(e.more.len(), 1);
}

/// A value of the wrong JSON type: the message says what was expected, placed at the value
/// (its path and its line), with a hint where serde's own message says less.
#[test]
fn values_of_the_wrong_json_type_say_what_was_expected() {
    let err = |v: serde_json::Value| {
        Problem::from_json(&serde_json::to_string_pretty(&v).unwrap()).unwrap_err()
    };
    // serde_json writes the keys in order ("length" before "type"): a field before the type is
    // buffered, and placed by its path
    let mut v = base();
    v["bodies"][1]["length"] = true.into();
    let e = err(v);
    assert_eq!(e.kind, ErrorKind::Format);
    assert_eq!(e.path, "bodies[1].length", "{e}");
    assert!(
        e.message
            .starts_with("invalid type: boolean `true`, expected a number or an expression string"),
        "{e}"
    );
    // after the type (as the bundled files have it): placed by its path and its line too
    let path = format!("{}/problems/hanging_bar.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let (good, bad) = (
        r#""type": "bar", "length": "l""#,
        r#""type": "bar", "length": true"#,
    );
    assert!(text.contains(good));
    let text = text.replace(good, bad);
    let e = Problem::from_json(&text).unwrap_err();
    let line = 1 + text[..text.find(bad).unwrap()].matches('\n').count();
    assert!(
        e.path
            .starts_with(&format!("bodies[0].length (line {line}, column ")),
        "{e}"
    );
    assert!(
        e.message
            .contains("expected a number or an expression string"),
        "{e}"
    );
    let mut v = base();
    v["loads"][2]["points"][0] = 7.into();
    let e = err(v);
    assert_eq!(e.path, "loads[2].points[0]", "{e}");
    assert!(
        e.message
            .contains("expected a point: \"body.point\", or a ground point [x, y]"),
        "{e}"
    );
    let mut v = base();
    v["joints"][0] = serde_json::json!(["slider", "cart"]);
    let e = err(v);
    assert!(e.path.starts_with("joints[0] (line "), "{e}");
    assert!(
        e.message
            .contains("expected a joint: an object with its \"type\""),
        "{e}"
    );
    assert!(e.hints.iter().any(|h| h.contains("virtwork schema")), "{e}");
    let mut v = base();
    v["bodies"][2].as_object_mut().unwrap().remove("type");
    let e = err(v);
    assert_eq!(e.message, "missing field `type`");
    assert!(
        e.hints
            .iter()
            .any(|h| h.contains("says its kind in \"type\"")),
        "{e}"
    );
    // a parameter is still read by serde's untagged enum: the hint says its forms
    let mut v = base();
    v["parameters"]["l"] = true.into();
    let e = err(v);
    assert!(e.message.contains("untagged enum Parameter"), "{e}");
    assert!(e.hints.iter().any(|h| h.contains("\"range\"")), "{e}");
}
