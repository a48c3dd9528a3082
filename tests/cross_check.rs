//! The Newton–Euler cross-check as a certificate another program can verify, and the cases
//! that need care: redundant constraints, slack tethers, two-force members.

mod common;
use common::problem;
use serde_json::Value;

/// Recomputes every body's Σ F and Σ M from the reported reactions and applied loads alone.
fn verify_certificate(name: &str, sol: &Value) {
    let cc = &sol["cross_check"];
    let scale = cc["force_scale"].as_f64().unwrap();
    let poses = sol["poses"].as_object().unwrap();
    let mut sums: std::collections::BTreeMap<String, [f64; 3]> =
        poses.keys().map(|k| (k.clone(), [0.0; 3])).collect();
    let mut add = |body: &str, at: Option<[f64; 2]>, f: [f64; 2], m: f64| {
        let Some(s) = sums.get_mut(body) else { return };
        let o = [
            poses[body]["x"].as_f64().unwrap(),
            poses[body]["y"].as_f64().unwrap(),
        ];
        s[0] += f[0];
        s[1] += f[1];
        s[2] += m;
        if let Some(r) = at {
            s[2] += (r[0] - o[0]) * f[1] - (r[1] - o[1]) * f[0];
        }
    };
    let pt = |v: &Value| -> Option<[f64; 2]> { Some([v[0].as_f64()?, v[1].as_f64()?]) };
    for a in cc["applied"].as_array().unwrap() {
        let f = pt(&a["force"]).unwrap();
        add(
            a["body"].as_str().unwrap(),
            pt(&a["point"]),
            f,
            a["moment"].as_f64().unwrap(),
        );
    }
    for (j, r) in cc["reactions"].as_object().unwrap() {
        let f = [r["fx"].as_f64().unwrap(), r["fy"].as_f64().unwrap()];
        let m = r["moment"].as_f64().unwrap_or(0.0);
        add(r["on"].as_str().unwrap(), pt(&r["point"]), f, m);
        if let Some(b) = r["second"].as_str() {
            add(b, pt(&r["second_point"]), [-f[0], -f[1]], -m);
        }
        assert!(r["fx"].is_number(), "{name}: reaction {j} has no fx");
    }
    // moments are compared with force × the size of the mechanism
    let mut size: f64 = 1e-300;
    for v in cc["applied"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| &a["point"])
        .chain(
            cc["reactions"]
                .as_object()
                .unwrap()
                .values()
                .map(|r| &r["point"]),
        )
    {
        if let Some(p) = pt(v) {
            size = size.max(p[0].abs()).max(p[1].abs());
        }
    }
    for (b, s) in &sums {
        assert!(
            s[0].abs() <= 1e-9 * scale && s[1].abs() <= 1e-9 * scale,
            "{name}: body {b} ΣF = ({}, {})",
            s[0],
            s[1]
        );
        assert!(
            s[2].abs() <= 1e-9 * scale * size,
            "{name}: body {b} ΣM = {}",
            s[2]
        );
    }
}

#[test]
fn reported_reactions_and_loads_balance_every_body() {
    for &name in common::BUNDLED {
        let sol = serde_json::to_value(problem(name).solve().unwrap()).unwrap();
        assert_eq!(sol["cross_check"]["agrees"], Value::Bool(true), "{name}");
        verify_certificate(name, &sol);
    }
}

#[test]
fn redundant_constraints_are_named_and_the_unknown_still_cross_checked() {
    // A cart on two rails, each locking its rotation: 4 constraint rows, rank 2, so two rows are
    // redundant (Grübler says −1 degrees of freedom; the rank says 1). A tether balances a push P.
    let json = r#"{
      "parameters": { "P": 30 },
      "bodies": [ { "name": "cart", "type": "block", "points": { "front": [1, 0], "rear": [-1, 0] } } ],
      "joints": [
        { "name": "wheel1", "type": "slider", "point": "cart.front", "rotation": false },
        { "name": "wheel2", "type": "slider", "point": "cart.rear", "rotation": false }
      ],
      "loads": [
        { "name": "P", "type": "force", "point": "cart.front", "vector": ["P", "-P"] },
        { "name": "T", "type": "tether", "point": "cart.rear", "anchor": [-10, 0] }
      ],
      "coordinates": [ { "name": "x", "type": "x", "point": "cart", "value": 0 } ],
      "unknowns": ["T"]
    }"#;
    let s = virtwork::Problem::from_json(json).unwrap().solve().unwrap();
    common::close("T", s.unknowns["T"], 30.0, 1e-12);
    assert_eq!(s.degrees_of_freedom.count, 1);
    assert_eq!(s.degrees_of_freedom.grubler, -1);
    assert_eq!(s.degrees_of_freedom.redundant.len(), 2);
    let cc = &s.cross_check;
    assert!(cc.agrees);
    common::close(
        "T (Newton–Euler)",
        cc.unknowns["T"].newton_euler.unwrap(),
        30.0,
        1e-12,
    );
    // how the weight is shared between the wheels, and the lock moments, is not determined
    assert!(!cc.indeterminate.is_empty());
    assert!(
        cc.indeterminate.iter().any(|c| c.starts_with("wheel")),
        "{:?}",
        cc.indeterminate
    );
    assert!(!cc.reactions["wheel1"].determined);
    // ... but the shown (minimum-norm) choice still balances the cart
    assert!(cc.bodies["cart"].relative < 1e-12);
    let total_normal =
        cc.reactions["wheel1"].normal.unwrap() + cc.reactions["wheel2"].normal.unwrap();
    common::close("total normal", total_normal, 30.0, 1e-12);
}

#[test]
fn a_tether_that_would_have_to_push_is_reported_slack() {
    let cart = std::fs::read_to_string(format!(
        "{}/problems/tethered_cart.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // push B upward instead of down: holding it needs the tether to push
    let up = cart.replace("\"direction\": [0, -1]", "\"direction\": [0, 1]");
    let s = virtwork::Problem::from_json(&up).unwrap().solve().unwrap();
    assert!(s.unknowns["R"] < 0.0);
    assert_eq!(s.slack_tethers, vec!["R".to_string()]);
    let out = common::run_cli(&["solve", "-"], &up);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("would have to push") && err.contains("slack"),
        "{err}"
    );
}

#[test]
fn two_force_members_carry_axial_force_only() {
    // tethered cart: BC is massless and loaded only at its pins: the pin forces on BC are
    // along BC (their component across BC vanishes)
    let s = problem("tethered_cart.json").solve().unwrap();
    let cc = &s.cross_check;
    let th = 30f64.to_radians();
    let along = [th.cos(), -th.sin()]; // B → C
    for j in ["B", "C"] {
        let r = &cc.reactions[j];
        let across = r.fx * along[1] - r.fy * along[0];
        assert!(
            across.abs() < 1e-12 * cc.force_scale,
            "{j}: across = {across}"
        );
    }
    assert!(cc.two_force_members.contains_key("BC"));
    // OB carries F at its pin B, an end: a member too (issue 10); both push with F/(2 sin θ)
    let push = -100.0 / (2.0 * th.sin());
    for m in ["OB", "BC"] {
        let f = s.members[m].force.unwrap();
        assert!((f - push).abs() < 1e-12 * 100.0, "{m}: {f} vs {push}");
    }
}

#[test]
fn a_spring_at_its_rest_length_is_no_false_alarm() {
    // a bar of length 1 on a pivot at O, a spring (k = 63.7, rest length 1.5) from its end to
    // (2, 0), and no other load: the equilibrium is where the spring is at its rest length,
    // |end − (2, 0)| = 1.5, cos φ = (1 + 4 − 1.5²)/4 = 11/16, and every force there is zero.
    // The spring's force is then round-off (about ε·k·L), and so are the reactions: the check
    // measured those against each other (a relative 0.36) and called a right answer wrong.
    let text = r#"{
      "bodies": [{ "name": "bar", "type": "bar", "length": 1.0 }],
      "joints": [{ "name": "O", "type": "pivot", "point": "bar.start", "at": [0, 0] }],
      "loads": [{ "name": "s", "type": "spring", "points": ["bar.end", [2, 0]], "stiffness": 63.7, "rest_length": 1.5 }],
      "coordinates": [{ "name": "phi", "type": "angle", "body": "bar", "guess": 0.5 }],
      "unknowns": ["phi"]
    }"#;
    let sol = virtwork::Problem::from_json(text).unwrap().solve().unwrap();
    let phi = sol.unknowns["phi"];
    assert!((phi - (11.0f64 / 16.0).acos()).abs() < 1e-12, "phi = {phi}");
    let cc = &sol.cross_check;
    assert!(cc.agrees, "discrepancy {:.3e}", cc.max_relative_discrepancy);
    // the pivot carries nothing, to round-off of the spring's k·L
    let o = &cc.reactions["O"];
    assert!(o.fx.hypot(o.fy) <= 1e-12 * 63.7, "O: ({}, {})", o.fx, o.fy);
    assert_eq!(sol.stability.kind, "stable");
    // and the same through the CLI: exit 0, not the cross-check's 3
    let out = common::run_cli(&["solve", "-", "--json"], text);
    assert_eq!(out.status.code(), Some(0));
}
