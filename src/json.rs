//! JSON the parsers accept silently but a problem file must not have: the same key twice in
//! one object (serde_json, like most parsers, keeps the last one without a word); and the exact
//! place of a type error inside a tagged element (a body, joint, load or coordinate) in a field
//! given before its `type`, which is reported only at the element, because those fields are
//! buffered until the type is known (`tagged`), or in a parameter, which serde buffers to tell
//! its two forms apart.

use crate::tagged::Key;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use std::borrow::Cow;
use std::collections::HashSet;
use std::fmt;

/// The first key that appears twice in one object of `text`, as its JSON path
/// (`parameters.F`, `joints[2].name`); `None` when there is none or the text is not JSON (the
/// parser proper reports that). One pass, no string built until a duplicate is found.
pub(crate) fn duplicate_key(text: &str) -> Option<String> {
    let mut path = Vec::new();
    let mut found = None;
    let mut de = serde_json::Deserializer::from_str(text);
    let walker = Walker {
        path: &mut path,
        found: &mut found,
    };
    walker.deserialize(&mut de).ok()?;
    found
}

/// One step of a JSON path: an array index or an object key (borrowed from the text unless it
/// has escapes).
enum Segment<'t> {
    Index(usize),
    Key(Cow<'t, str>),
}

/// Walks any JSON value, keeping the path to where it is.
struct Walker<'a, 't> {
    path: &'a mut Vec<Segment<'t>>,
    found: &'a mut Option<String>,
}

impl Walker<'_, '_> {
    /// The path of `key` in the object here, written out.
    fn here(&self, key: &str) -> String {
        let mut s = String::new();
        for seg in self.path.iter() {
            match seg {
                Segment::Index(i) => s.push_str(&format!("[{i}]")),
                Segment::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
            }
        }
        if !s.is_empty() {
            s.push('.');
        }
        s.push_str(key);
        s
    }
}

/// The keys met so far in one object: a short list (held inline: most objects have a few keys,
/// and a problem file has one object per element), a hash set once it grows (an uploaded file
/// may hold an object of many keys).
#[derive(Default)]
struct Seen<'t> {
    few: smallvec::SmallVec<[Cow<'t, str>; 8]>,
    many: Option<HashSet<Cow<'t, str>>>,
}

impl<'t> Seen<'t> {
    /// Whether `key` was met before; records it.
    fn repeat(&mut self, key: Cow<'t, str>) -> bool {
        if let Some(set) = &mut self.many {
            return !set.insert(key);
        }
        if self.few.contains(&key) {
            return true;
        }
        self.few.push(key);
        if self.few.len() > 16 {
            self.many = Some(self.few.drain(..).collect());
        }
        false
    }
}

impl<'de> DeserializeSeed<'de> for Walker<'_, 'de> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walker<'_, 'de> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut i = 0usize;
        loop {
            self.path.push(Segment::Index(i));
            let more = seq.next_element_seed(Walker {
                path: &mut *self.path,
                found: &mut *self.found,
            })?;
            self.path.pop();
            if more.is_none() {
                return Ok(());
            }
            i += 1;
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = Seen::default();
        while let Some(key) = map.next_key_seed(Key)? {
            if self.found.is_none() && seen.repeat(key.clone()) {
                *self.found = Some(self.here(&key));
            }
            self.path.push(Segment::Key(key));
            map.next_value_seed(Walker {
                path: &mut *self.path,
                found: &mut *self.found,
            })?;
            self.path.pop();
        }
        Ok(())
    }
}

/// The steps of a JSON path (`joints[1].points`): each key or array index, in order; `None`
/// for an index that is not a number.
fn steps(path: &str) -> impl Iterator<Item = Option<Step<'_>>> {
    path.split('.').filter(|p| !p.is_empty()).flat_map(|part| {
        let (key, rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let key = (!key.is_empty()).then_some(Some(Step::Key(key)));
        let indices = rest
            .split(['[', ']'])
            .filter(|s| !s.is_empty())
            .map(|n| n.parse::<usize>().ok().map(Step::Index));
        key.into_iter().chain(indices)
    })
}

/// One step of a JSON path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// The value at a JSON path (`joints[1].points`), mutably.
fn at_mut<'a>(v: &'a mut serde_json::Value, path: &str) -> Option<&'a mut serde_json::Value> {
    steps(path).try_fold(v, |cur, step| match step? {
        Step::Key(k) => cur.get_mut(k),
        Step::Index(i) => cur.get_mut(i),
    })
}

/// How much the narrowing may read: each try reads the whole file again, so the tries are
/// bounded by the file's size (16 MiB read in all, about 0.1 s), and a file too large for a
/// few tries keeps the place serde gave. Without a bound the tries were quadratic in the file
/// (one per element of an array): a 330 kB file with one unknown field took 34 s to refuse.
const NARROW_BUDGET: usize = 16 << 20;

/// The values tried by [`narrow_path`]: the file's value, the error to reproduce, and how many
/// more reads of the whole file are allowed.
struct Narrowing<'m> {
    root: serde_json::Value,
    message: &'m str,
    tries: usize,
}

impl Narrowing<'_> {
    /// The error the file's value `v` gives, without its position; `None` once the budget is
    /// spent (`Err`), so that the search stops.
    fn error_of(&mut self, v: serde_json::Value) -> Result<Option<String>, ()> {
        if self.tries == 0 {
            return Err(());
        }
        self.tries -= 1;
        Ok(serde_json::from_value::<crate::format::ProblemFile>(v)
            .err()
            .map(|e| e.to_string()))
    }

    /// Whether the file's value, changed at `here` by `change`, still gives the same error
    /// (`Err` once the budget is spent).
    fn same_with(
        &mut self,
        here: &str,
        change: impl FnOnce(&mut serde_json::Value),
    ) -> Result<Option<String>, ()> {
        let mut v = self.root.clone();
        if let Some(node) = at_mut(&mut v, here) {
            change(node);
        }
        self.error_of(v)
    }
}

/// Narrows the place of a type error `message` reported at `path` of `text` (a tagged element)
/// down to the field that causes it: the first key whose removal makes the error go away (a
/// field's type error is met while its element is read, a missing one only at the end, so
/// removing any other key leaves the same error), descending through objects. Returns `path`
/// when nothing narrower is found, or when the budget of reads ([`NARROW_BUDGET`]) is spent.
pub(crate) fn narrow_path(text: &str, path: &str, message: &str) -> String {
    let Ok(root) = serde_json::from_str::<serde_json::Value>(text) else {
        return path.to_string();
    };
    // an unknown field is named by the message: at the path, or a key of the object there
    if let Some(field) = message
        .strip_prefix("unknown field `")
        .and_then(|m| m.split('`').next())
    {
        if path.rsplit(['.', ']']).next() == Some(field) {
            return path.to_string();
        }
        if let Some(serde_json::Value::Object(m)) = at(&root, path) {
            if m.contains_key(field) {
                return format!("{path}.{field}");
            }
        }
    }
    let mut n = Narrowing {
        tries: NARROW_BUDGET / text.len().max(1),
        root,
        message,
    };
    if n.error_of(n.root.clone()).ok().flatten().as_deref() != Some(message) {
        return path.to_string(); // not the error this function can reproduce (or too large)
    }
    let mut here = path.to_string();
    // at most a few levels: elements hold objects of points, guesses, specs
    for _ in 0..5 {
        let culprit = match at(&n.root, &here) {
            Some(serde_json::Value::Object(m)) => {
                let keys: Vec<String> = m.keys().filter(|k| *k != "type").cloned().collect();
                object_culprit(&mut n, &here, &keys)
            }
            Some(serde_json::Value::Array(a)) => {
                let len = a.len();
                array_culprit(&mut n, &here, len)
            }
            _ => Ok(None),
        };
        match culprit {
            Ok(Some(next)) => here = next,
            _ => break,
        }
    }
    here
}

/// The value at a JSON path (`joints[1].points`).
fn at<'a>(v: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    steps(path).try_fold(v, |cur, step| match step? {
        Step::Key(k) => cur.get(k),
        Step::Index(i) => cur.get(i),
    })
}

/// In an object (its `keys` but `type`): the first key whose removal makes the error go away
/// (a field's type error is met while the object is read, a missing field only at its end).
fn object_culprit(n: &mut Narrowing, here: &str, keys: &[String]) -> Result<Option<String>, ()> {
    for key in keys {
        let e = n.same_with(here, |node| {
            if let serde_json::Value::Object(obj) = node {
                obj.remove(key);
            }
        })?;
        if e.as_deref() != Some(n.message) {
            return Ok(Some(format!("{here}.{key}")));
        }
    }
    // an untagged value (a parameter given as a number or an object) fails as a whole, with or
    // without the field: the field is the one whose plain replacement makes it read
    for key in keys.iter().rev() {
        for p in PLAIN.iter() {
            let e = n.same_with(here, |node| {
                if let serde_json::Value::Object(obj) = node {
                    obj.insert(key.clone(), p.clone());
                }
            })?;
            if e.is_none() {
                return Ok(Some(format!("{here}.{key}")));
            }
        }
    }
    Ok(None)
}

/// Plain values a field may be replaced by to see whether it is the trouble.
static PLAIN: std::sync::LazyLock<[serde_json::Value; 3]> = std::sync::LazyLock::new(|| {
    [
        serde_json::json!(0),
        serde_json::json!("0"),
        serde_json::json!([0, 0]),
    ]
});

/// In an array, read in order: the last element whose replacement by some plain value makes
/// the error go away (changing a later element cannot, the error being met first).
fn array_culprit(n: &mut Narrowing, here: &str, len: usize) -> Result<Option<String>, ()> {
    for i in (0..len).rev() {
        for p in PLAIN.iter() {
            let e = n.same_with(here, |node| {
                if let serde_json::Value::Array(a) = node {
                    if let Some(slot) = a.get_mut(i) {
                        *slot = p.clone();
                    }
                }
            })?;
            if e.as_deref() != Some(n.message) {
                return Ok(Some(format!("{here}[{i}]")));
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::duplicate_key;

    #[test]
    fn finds_the_first_key_given_twice_with_its_path() {
        assert_eq!(duplicate_key(r#"{"a": 1, "b": {"c": 2}}"#), None);
        assert_eq!(
            duplicate_key(r#"{"parameters": {"F": {"value": 1}, "F": 100}}"#).as_deref(),
            Some("parameters.F")
        );
        assert_eq!(
            duplicate_key(r#"{"joints": [{"name": "O"}, {"type": "pin", "type": "pivot"}]}"#)
                .as_deref(),
            Some("joints[1].type")
        );
        assert_eq!(duplicate_key(r#"{"a": 1, "a": 2}"#).as_deref(), Some("a"));
        // the same key in different objects is fine
        assert_eq!(duplicate_key(r#"[{"x": 1}, {"x": 2}]"#), None);
        assert_eq!(duplicate_key("not json"), None);
        // past the short list, in an object of many keys
        let mut many: Vec<String> = (0..40).map(|i| format!("\"k{i}\": {i}")).collect();
        many.push("\"k31\": 0".to_string());
        let text = format!("{{\"parameters\": {{{}}}}}", many.join(", "));
        assert_eq!(duplicate_key(&text).as_deref(), Some("parameters.k31"));
        let nested = r#"{"a": [{"b": 1}, {"c": {"d": 1, "e": 2, "d": 3}}]}"#;
        assert_eq!(duplicate_key(nested).as_deref(), Some("a[1].c.d"));
    }

    #[test]
    fn a_key_written_with_an_escape_is_the_same_key() {
        // "\u0062" is "b": the escaped key is decoded (owned), the plain one borrowed
        let text = r#"{"p": {"a\u0062": 1, "ab": 2}}"#;
        assert_eq!(duplicate_key(text).as_deref(), Some("p.ab"));
        let text = r#"{"q\n": {"x": 1}, "q\n": 2}"#;
        assert_eq!(duplicate_key(text).as_deref(), Some("q\n"));
    }
}

/// Reads a JSON object into an [`indexmap::IndexMap`], refusing a key given twice (serde's
/// maps keep the last one without a word). With it on every map of a problem file, serde's
/// own reading finds every repeated key (its derived structs and tagged enums refuse a field
/// given twice), so a file that reads needs no separate pass for them: [`duplicate_key`] runs
/// only on a file that fails, to say where.
pub(crate) fn unique_keys<'de, D, V>(d: D) -> Result<indexmap::IndexMap<String, V>, D::Error>
where
    D: Deserializer<'de>,
    V: serde::Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: serde::Deserialize<'de>> Visitor<'de> for Unique<V> {
        type Value = indexmap::IndexMap<String, V>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("an object")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = indexmap::IndexMap::with_capacity(map.size_hint().unwrap_or(0).min(64));
            while let Some(key) = map.next_key::<String>()? {
                let value = map.next_value()?;
                if let (i, Some(_)) = out.insert_full(key, value) {
                    let key = out.get_index(i).map_or("", |(k, _)| k.as_str());
                    return Err(serde::de::Error::custom(format_args!(
                        "\"{}\" is given twice in the same object",
                        key.escape_debug()
                    )));
                }
            }
            Ok(out)
        }
    }
    d.deserialize_map(Unique(std::marker::PhantomData))
}

#[cfg(test)]
mod unique_key_tests {
    use crate::format::ProblemFile;

    /// The fast path of `parse_file` relies on this: serde's own reading of a problem file
    /// refuses every key given twice, wherever it is, so that a file that reads has none.
    #[test]
    fn serde_refuses_a_key_given_twice_anywhere_in_a_problem_file() {
        let base = r#"{"parameters": {"F": 1, "G": {"value": 2}},
            "bodies": [{"name": "b", "type": "bar", "length": 1, "points": {"A": [0, 0]}}],
            "joints": [{"type": "pivot", "point": "b.start", "at": [0, 0]}],
            "coordinates": [{"name": "q", "type": "angle", "body": "b", "value": 0}]}"#;
        assert!(serde_json::from_str::<ProblemFile>(base).is_ok());
        for (from, to) in [
            (r#""F": 1"#, r#""F": 1, "F": 2"#),
            (r#"{"value": 2}"#, r#"{"value": 2, "value": 3}"#),
            (r#""A": [0, 0]"#, r#""A": [0, 0], "A": [1, 0]"#),
            (r#""type": "bar""#, r#""type": "bar", "type": "bar""#),
            (r#""length": 1"#, r#""length": 1, "length": 2"#),
            (r#""type": "pivot""#, r#""type": "pivot", "type": "pivot""#),
            (r#""at": [0, 0]"#, r#""at": [0, 0], "at": [0, 0]"#),
            (r#""value": 0"#, r#""value": 0, "value": 0"#),
            (r#""joints""#, r#""title": "a", "title": "b", "joints""#),
        ] {
            let twice = base.replacen(from, to, 1);
            assert_ne!(twice, base, "{from}");
            assert!(
                serde_json::from_str::<ProblemFile>(&twice).is_err(),
                "accepted {to}"
            );
        }
    }

    /// The hanging bar's file with `extra` joints and a top-level field `field` added.
    fn bar_with(extra: usize, field: &str) -> String {
        let text = include_str!("../problems/hanging_bar.json");
        let pivots: String = (0..extra)
            .map(|i| {
                format!(
                    r#", {{ "name": "J{i}", "type": "pivot", "point": "bar.B", "at": [2, 0] }}"#
                )
            })
            .collect();
        let text = text.replacen(
            r#""at": [0, 0] }"#,
            &format!(r#""at": [0, 0] }}{pivots}"#),
            1,
        );
        text.replacen("\"unknowns\"", &format!("\"{field}\": 1, \"unknowns\""), 1)
    }

    #[test]
    fn an_unknown_field_is_placed_by_its_name_without_reading_the_file_again() {
        // at the top level: the path serde gave is the field itself
        let text = bar_with(3, "jionts");
        let msg = "unknown field `jionts`, expected one of `bodies`";
        assert_eq!(super::narrow_path(&text, "jionts", msg), "jionts");
        // in a tagged element (read from a buffer, placed at the element): its key
        let text = include_str!("../problems/hanging_bar.json").replacen(
            r#""at": [0, 0] }"#,
            r#""at": [0, 0], "angel": 1 }"#,
            1,
        );
        let msg = "unknown field `angel`, expected one of `name`";
        assert_eq!(
            super::narrow_path(&text, "joints[0]", msg),
            "joints[0].angel"
        );
    }

    #[test]
    fn the_narrowing_reads_the_file_a_bounded_number_of_times() {
        // a type error in the last of many elements: each try reads the whole file again
        let text = bar_with(3000, "x").replacen(r#""x": 1, "#, "", 1);
        let text = text.replacen(
            r#""name": "J2999", "type": "pivot", "point": "bar.B""#,
            r#""name": "J2999", "type": "pivot", "point": 5"#,
            1,
        );
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        let message = serde_json::from_value::<crate::format::ProblemFile>(value.clone())
            .err()
            .map(|e| e.to_string())
            .expect("the file has a type error");
        let mut n = super::Narrowing {
            root: value,
            message: &message,
            tries: 3,
        };
        for _ in 0..3 {
            assert!(n.same_with("joints", |_| {}).is_ok());
        }
        assert!(
            n.same_with("joints", |_| {}).is_err(),
            "a fourth read past a budget of 3"
        );
        // the budget is the file's size into NARROW_BUDGET: this 200 kB file gets ~80 reads,
        // not the 9000 the array's elements would take, and the error is still placed
        assert!(text.len() > 150_000);
        assert!(super::NARROW_BUDGET / text.len() < 120);
        let placed = super::narrow_path(&text, "joints[3000]", &message);
        assert_eq!(placed, "joints[3000].point");
    }
}
