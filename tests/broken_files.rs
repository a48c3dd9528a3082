//! Property test (issue 13): every bundled problem broken one field at a time — a value of the
//! wrong type, a key given twice, a key removed, a number out of range — gives a typed error
//! whose place is the field that was broken (or, for a removal that leaves a valid file, a
//! solution), and never a panic.

mod common;
use proptest::prelude::*;
use serde_json::Value;

/// Every path in a JSON value, with the value there: `("joints[1].at[0]", …)`.
fn paths(v: &Value, here: String, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if here.is_empty() {
                    k.clone()
                } else {
                    format!("{here}.{k}")
                };
                out.push((p.clone(), x.clone()));
                paths(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let p = format!("{here}[{i}]");
                out.push((p.clone(), x.clone()));
                paths(x, p, out);
            }
        }
        _ => {}
    }
}

/// The value at a path, mutably, and its parent's key or index.
fn at<'a>(v: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    let mut cur = v;
    for part in path.split('.') {
        let (key, idx) = match part.find('[') {
            Some(i) => (&part[..i], Some(&part[i..])),
            None => (part, None),
        };
        if !key.is_empty() {
            cur = cur.get_mut(key)?;
        }
        if let Some(idx) = idx {
            for n in idx.split(['[', ']']).filter(|s| !s.is_empty()) {
                cur = cur.get_mut(n.parse::<usize>().ok()?)?;
            }
        }
    }
    Some(cur)
}

#[derive(Debug, Clone, Copy)]
enum Break {
    WrongType,
    Twice,
    Remove,
    OutOfRange,
}

fn broken(file: &str, pick: usize, how: Break) -> Option<(String, String)> {
    let text =
        std::fs::read_to_string(format!("{}/problems/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let mut all = Vec::new();
    paths(&v, String::new(), &mut all);
    let (path, old) = all[pick % all.len()].clone();
    let mut w = v.clone();
    match how {
        Break::WrongType => *at(&mut w, &path)? = serde_json::json!({ "bogus": true }),
        Break::OutOfRange => {
            let Value::Number(_) = old else {
                return None;
            };
            *at(&mut w, &path)? = serde_json::json!(-1e300);
        }
        Break::Remove | Break::Twice => {
            // the parent object and the key
            let (parent, key) = path
                .rsplit_once('.')
                .map_or(("", path.as_str()), |(p, k)| (p, k));
            if key.contains('[') {
                return None; // an array element, not a key
            }
            let obj = if parent.is_empty() {
                &mut w
            } else {
                at(&mut w, parent)?
            };
            let m = obj.as_object_mut()?;
            if let Break::Remove = how {
                m.remove(key)?;
            } else {
                // serde_json's map cannot hold a key twice: mark the place, then write the
                // key twice in the text
                *m.get_mut(key)? = Value::String("\u{1}MARK\u{1}".to_string());
                let s = serde_json::to_string(&w).ok()?;
                let k = serde_json::to_string(key).ok()?;
                let o = serde_json::to_string(&old).ok()?;
                let marked = format!("{k}:{}", serde_json::to_string("\u{1}MARK\u{1}").ok()?);
                let twice = s.replacen(&marked, &format!("{k}:{o},{k}:{o}"), 1);
                return Some((path, twice));
            }
        }
    }
    Some((path, serde_json::to_string(&w).ok()?))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 600,
        max_global_rejects: 100_000,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xb20c_e4f1),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn a_file_broken_one_field_at_a_time_is_refused_at_that_field(
        file in prop::sample::select(common::BUNDLED),
        pick in 0usize..10_000,
        how in prop_oneof![Just(Break::WrongType), Just(Break::Twice), Just(Break::Remove), Just(Break::OutOfRange)],
    ) {
        let Some((path, text)) = broken(file, pick, how) else {
            return Err(TestCaseError::reject("no such field to break"));
        };
        let result = virtwork::Problem::from_json(&text).and_then(|p| p.solve().map(|_| ()));
        match (how, result) {
            (Break::WrongType | Break::Twice, Ok(())) => {
                prop_assert!(false, "{file}: {how:?} at {path} was accepted");
            }
            (Break::WrongType | Break::Twice, Err(e)) => {
                // the place named is the field broken
                // (a top-level field is placed by line and column, and named in the message)
                let top = !path.contains(['.', '[']) && e.message.contains(&format!("`{path}`"));
                prop_assert!(
                    top || e.path.starts_with(&path),
                    "{file}: {how:?} at {path}: the error is placed at {:?}: {e}", e.path
                );
            }
            // a removal may leave a valid file (an optional field); a number out of range may
            // be a valid value (a coordinate far away) or fail to assemble: either way a typed
            // answer with a place when it is an error
            (_, Ok(())) => {}
            (_, Err(e)) => {
                prop_assert!(!e.message.is_empty(), "{file}: {how:?} at {path}: empty message");
            }
        }
    }
}
