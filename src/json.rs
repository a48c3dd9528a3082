//! JSON the parsers accept silently but a problem file must not have: the same key twice in
//! one object (serde_json, like most parsers, keeps the last one without a word).

use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use std::collections::HashSet;
use std::fmt;

/// The first key that appears twice in one object of `text`, as its JSON path
/// (`parameters.F`, `joints[2].name`); `None` when there is none or the text is not JSON (the
/// parser proper reports that).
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

/// Walks any JSON value, keeping the path to where it is.
struct Walker<'a> {
    path: &'a mut Vec<String>,
    found: &'a mut Option<String>,
}

impl Walker<'_> {
    fn here(&self, key: &str) -> String {
        let mut s: String = self.path.concat();
        if !s.is_empty() {
            s.push('.');
        }
        s.push_str(key);
        s
    }
}

impl<'de> DeserializeSeed<'de> for Walker<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walker<'_> {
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
            self.path.push(format!("[{i}]"));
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
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) && self.found.is_none() {
                *self.found = Some(self.here(&key));
            }
            let segment = if self.path.is_empty() {
                key
            } else {
                format!(".{key}")
            };
            self.path.push(segment);
            map.next_value_seed(Walker {
                path: &mut *self.path,
                found: &mut *self.found,
            })?;
            self.path.pop();
        }
        Ok(())
    }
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
    }
}
