//! A joint's reaction components by name, held inline: a joint locks at most three components
//! (`x`, `y`, `normal`, `moment`, `axial`), so a reaction's components need no allocation,
//! where a map of owned names would cost several per joint (a 10⁴-member truss has 10⁴ of
//! them, twice). In JSON it is an object, name → value, in the joint's order.

use crate::elements::joint::Component;
use serde::de::{Error as _, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use smallvec::SmallVec;
use std::fmt;

/// Every name a component can have (the joints' own names for them).
const NAMES: [&str; 5] = [
    Component::X.name(),
    Component::Y.name(),
    Component::Normal.name(),
    Component::Moment.name(),
    Component::Axial.name(),
];

/// Component name → value, in insertion order (the joint's order of components).
///
/// ```
/// use virtwork::solution::Components;
/// let mut c = Components::new();
/// c.insert("x", 2.0);
/// c.insert("y", -1.0);
/// assert_eq!(c["y"], -1.0);
/// assert_eq!(c.get("normal"), None);
/// assert_eq!(c.iter().map(|(n, _)| n).collect::<Vec<_>>(), ["x", "y"]);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Components {
    entries: SmallVec<[(&'static str, f64); 3]>,
}

impl Components {
    /// No components.
    pub fn new() -> Self {
        Components::default()
    }

    /// Sets component `name` (one of `x`, `y`, `normal`, `moment`, `axial`) to `value`,
    /// replacing its value if it is there already (keeping its place).
    ///
    /// # Panics
    /// If `name` is not a component name: the names are fixed, and a caller passing another
    /// is a bug in the caller.
    pub fn insert(&mut self, name: &str, value: f64) {
        let Some(name) = NAMES.iter().copied().find(|n| *n == name) else {
            panic!("\"{name}\" is not a reaction component (x, y, normal, moment, axial)");
        };
        self.set(name, value);
    }

    /// [`Components::insert`] for a name already known to be one of [`NAMES`].
    pub(crate) fn set(&mut self, name: &'static str, value: f64) {
        match self.entries.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 = value,
            None => self.entries.push((name, value)),
        }
    }

    /// The value of component `name`, if the joint has it.
    pub fn get(&self, name: &str) -> Option<&f64> {
        self.entries
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v)
    }

    /// Whether the joint has component `name`.
    pub fn contains_key(&self, name: &str) -> bool {
        self.get(name).is_some()
    }

    /// The number of components.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// (name, value) in order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &f64)> + '_ {
        self.entries.iter().map(|(n, v)| (*n, v))
    }

    /// The names in order.
    pub fn keys(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.entries.iter().map(|(n, _)| *n)
    }

    /// The values in order.
    pub fn values(&self) -> impl Iterator<Item = &f64> + '_ {
        self.entries.iter().map(|(_, v)| v)
    }
}

impl std::ops::Index<&str> for Components {
    type Output = f64;

    /// # Panics
    /// If the joint has no component `name` (as a map's index does); [`Components::get`]
    /// does not panic.
    fn index(&self, name: &str) -> &f64 {
        match self.get(name) {
            Some(v) => v,
            None => panic!("no reaction component \"{name}\""),
        }
    }
}

impl<'a> IntoIterator for &'a Components {
    type Item = (&'static str, &'a f64);
    type IntoIter = std::iter::Map<
        std::slice::Iter<'a, (&'static str, f64)>,
        fn(&'a (&'static str, f64)) -> (&'static str, &'a f64),
    >;

    fn into_iter(self) -> Self::IntoIter {
        self.entries.iter().map(|(n, v)| (*n, v))
    }
}

impl Serialize for Components {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.entries.len()))?;
        for (n, v) in &self.entries {
            m.serialize_entry(n, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Components {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Names;
        impl<'de> Visitor<'de> for Names {
            type Value = Components;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of reaction components (x, y, normal, moment, axial)")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Components, A::Error> {
                let mut out = Components::new();
                while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
                    let Some(name) = NAMES.iter().copied().find(|n| *n == key) else {
                        return Err(A::Error::unknown_field(&key, &NAMES));
                    };
                    if out.contains_key(name) {
                        return Err(A::Error::custom(format_args!(
                            "reaction component \"{name}\" given twice"
                        )));
                    }
                    out.set(name, map.next_value()?);
                }
                Ok(out)
            }
        }
        d.deserialize_map(Names)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_order_replaces_in_place_and_round_trips_as_a_json_object() {
        let mut c = Components::new();
        c.insert("normal", 3.5);
        c.insert("x", -1.0);
        c.insert("normal", 4.0);
        assert_eq!(c.len(), 2);
        assert_eq!(c.keys().collect::<Vec<_>>(), ["normal", "x"]);
        assert_eq!(c["normal"], 4.0);
        assert!(!c.contains_key("y"));
        let text = serde_json::to_string(&c).unwrap();
        assert_eq!(text, r#"{"normal":4.0,"x":-1.0}"#);
        let back: Components = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
        let unknown = serde_json::from_str::<Components>(r#"{"z": 1}"#).unwrap_err();
        assert!(
            unknown.to_string().contains("unknown field `z`"),
            "{unknown}"
        );
        let twice = serde_json::from_str::<Components>(r#"{"x": 1, "x": 2}"#).unwrap_err();
        assert!(twice.to_string().contains("given twice"), "{twice}");
    }

    #[test]
    #[should_panic(expected = "not a reaction component")]
    fn an_unknown_name_is_refused() {
        Components::new().insert("torque", 1.0);
    }
}
