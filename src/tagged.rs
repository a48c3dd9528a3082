//! Reading an internally tagged element of a problem file (`{"name": "L0", "type": "bar", …}`:
//! a body, joint, load or coordinate) as it streams by.
//!
//! serde's derived reading of an internally tagged enum buffers the whole element into a tree of
//! its own, finds the tag there, then reads the variant from the tree: for the 10⁴-link chain
//! (4·10⁴ elements) a sixth of the reading, 158·10⁶ instructions against 134·10⁶ now. Here
//! only the keys met before the tag are buffered (a file usually gives `name` first, then
//! `type`); once the tag is known, the rest of the element is read by the variant's own
//! derived reader straight from the file. The messages are serde's (``missing field `type` ``,
//! ``unknown variant …, expected one of …``, ``unknown field …, expected one of …`` with the
//! variant's fields, ``duplicate field `type` ``), and a type error after the tag is now placed
//! at its field (its path and line), where the buffered reading placed it at the element.
//!
//! The values of several forms are read by their JSON type in the same way ([`ByType`]):
//! serde's untagged enums buffer a value to try each form on it, and say only that none
//! matched (`data did not match any variant of untagged enum Value`); these say what was
//! expected, at the value's own line and column.
//!
//! [`tagged_enum!`] writes the enum as given (docs, serde attributes for `Serialize` and the
//! schema) and, beside it, one plain struct per variant with the same fields and attributes
//! for serde to derive a reader for, so that each field is written once.

use serde::de::value::{BorrowedStrDeserializer, MapAccessDeserializer, StringDeserializer};
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, Visitor};
use std::borrow::Cow;
use std::fmt;
use std::marker::PhantomData;

/// An internally tagged enum read by [`read`].
pub(crate) trait Tagged<'de>: Sized {
    /// The variants' names, read from the tag's value (a derived `variant_identifier`).
    type Tag: de::Deserialize<'de>;
    /// What an element that is not an object should have been (`a body`), for the message
    /// (followed by [`AN_ELEMENT`]).
    const EXPECTING: &'static str;
    /// Reads the variant `tag` from the rest of the element.
    fn variant<A: MapAccess<'de>>(tag: Self::Tag, rest: Rest<'de, A>) -> Result<Self, A::Error>;
}

/// The key of the tag in every tagged element of the format.
pub(crate) const TAG: &str = "type";

/// What every tagged element is, in the message of one that is not an object
/// (`expected a body: an object with its "type" and fields`).
pub(crate) const AN_ELEMENT: &str = "an object with its \"type\" and fields";

/// Reads `T` from a JSON object whose `"type"` names the variant.
pub(crate) fn read<'de, T: Tagged<'de>, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_map(ElementVisitor(PhantomData))
}

/// Reads the variant struct `V` from the rest of an element (the body of [`Tagged::variant`]).
pub(crate) fn rest_as<'de, V: de::Deserialize<'de>, A: MapAccess<'de>>(
    rest: Rest<'de, A>,
) -> Result<V, A::Error> {
    V::deserialize(MapAccessDeserializer::new(rest))
}

struct ElementVisitor<T>(PhantomData<T>);

impl<'de, T: Tagged<'de>> Visitor<'de> for ElementVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {AN_ELEMENT}", T::EXPECTING)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<T, A::Error> {
        // most often one (the name): held inline, no allocation per element
        let mut before = smallvec::SmallVec::new();
        loop {
            let Some(key) = map.next_key_seed(Key)? else {
                return Err(de::Error::missing_field(TAG));
            };
            if key == TAG {
                let tag = map.next_value::<T::Tag>()?;
                let rest = Rest {
                    before: before.into_iter(),
                    pending: None,
                    map,
                };
                return T::variant(tag, rest);
            }
            let value = map.next_value_seed(Buffer)?;
            before.push((key, value));
        }
    }
}

/// An element's keys and values after its tag: first those met before it (buffered as JSON
/// values: most often the name, a string it holds anyway), then the rest as the file has
/// them. A second tag is refused as serde refuses it.
pub(crate) struct Rest<'de, A> {
    before: smallvec::IntoIter<[(Cow<'de, str>, serde_json::Value); 2]>,
    pending: Option<serde_json::Value>,
    map: A,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Rest<'de, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        if let Some((key, value)) = self.before.next() {
            self.pending = Some(value);
            return str_into(seed, key).map(Some);
        }
        match self.map.next_key_seed(Key)? {
            None => Ok(None),
            Some(key) if key == TAG => Err(de::Error::duplicate_field(TAG)),
            Some(key) => str_into(seed, key).map(Some),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        match self.pending.take() {
            // serde_json's message, without a place (the element's is added above)
            Some(v) => seed.deserialize(v).map_err(de::Error::custom),
            None => self.map.next_value_seed(seed),
        }
    }
}

/// Hands a string (borrowed from the file when it can be) to `seed`.
fn str_into<'de, S: DeserializeSeed<'de>, E: de::Error>(
    seed: S,
    s: Cow<'de, str>,
) -> Result<S::Value, E> {
    match s {
        Cow::Borrowed(b) => seed.deserialize(BorrowedStrDeserializer::new(b)),
        Cow::Owned(o) => seed.deserialize(StringDeserializer::new(o)),
    }
}

/// An object's key as the text has it: borrowed, with no copy, unless it has escapes.
pub(crate) struct Key;

impl<'de> DeserializeSeed<'de> for Key {
    type Value = Cow<'de, str>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Cow<'de, str>, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for Key {
    type Value = Cow<'de, str>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a key")
    }
    fn visit_borrowed_str<E>(self, v: &'de str) -> Result<Cow<'de, str>, E> {
        Ok(Cow::Borrowed(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Cow<'de, str>, E> {
        Ok(Cow::Owned(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> Result<Cow<'de, str>, E> {
        Ok(Cow::Owned(v))
    }
}

/// Reads a value met before the tag into a JSON value, refusing a key given twice in any object
/// in it as serde's derived readers do (`serde_json::Value` keeps the last without a word, and
/// a problem file that reads must have no repeated key: see `json::unique_keys`).
struct Buffer;

impl<'de> DeserializeSeed<'de> for Buffer {
    type Value = serde_json::Value;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<serde_json::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Buffer {
    type Value = serde_json::Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<serde_json::Value, E> {
        Ok(v.into())
    }
    fn visit_i64<E>(self, v: i64) -> Result<serde_json::Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<serde_json::Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<serde_json::Value, E> {
        // a JSON number is finite (serde_json refuses the others before they come here)
        serde_json::Number::from_f64(v)
            .map(serde_json::Value::Number)
            .ok_or_else(|| de::Error::invalid_value(de::Unexpected::Float(v), &"a finite number"))
    }
    fn visit_str<E>(self, v: &str) -> Result<serde_json::Value, E> {
        Ok(v.into())
    }
    fn visit_string<E>(self, v: String) -> Result<serde_json::Value, E> {
        Ok(v.into())
    }
    fn visit_unit<E>(self) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E>(self) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_seq<S: de::SeqAccess<'de>>(self, mut seq: S) -> Result<serde_json::Value, S::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element_seed(Buffer)? {
            items.push(item);
        }
        Ok(serde_json::Value::Array(items))
    }
    fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<serde_json::Value, M::Error> {
        let mut object = serde_json::Map::new();
        while let Some(key) = map.next_key_seed(Key)? {
            let value = map.next_value_seed(Buffer)?;
            if object.insert(key.to_string(), value).is_some() {
                return Err(de::Error::custom(format_args!("duplicate field `{key}`")));
            }
        }
        Ok(serde_json::Value::Object(object))
    }
}

/// Writes an internally tagged enum of struct variants as given (its `#[derive]` without
/// `Deserialize`, its `#[serde(tag = "type", rename_all = "snake_case", …)]` for `Serialize` and
/// the schema) and reads it with [`read`]: a `variant_identifier` for the tag, and per variant a
/// struct of the same fields and field attributes, `deny_unknown_fields`, that serde derives a
/// reader for. It starts with `expecting = "a body";`: what an element that is not an object
/// should have been ([`Tagged::EXPECTING`]).
macro_rules! tagged_enum {
    (
        expecting = $expecting:literal;
        $(#[$meta:meta])*
        pub enum $name:ident {
            $(
                $(#[$vmeta:meta])*
                $variant:ident {
                    $( $(#[$fmeta:meta])* $field:ident : $ty:ty ),* $(,)?
                }
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        pub enum $name {
            $(
                $(#[$vmeta])*
                $variant { $( $(#[$fmeta])* $field: $ty ),* },
            )*
        }

        const _: () = {
            #[derive(serde::Deserialize)]
            #[serde(variant_identifier, rename_all = "snake_case")]
            pub(crate) enum Tag {
                $( $variant ),*
            }

            $(
                #[derive(serde::Deserialize)]
                #[serde(deny_unknown_fields)]
                struct $variant {
                    $( $(#[$fmeta])* $field: $ty ),*
                }
            )*

            impl<'de> $crate::tagged::Tagged<'de> for $name {
                type Tag = Tag;
                const EXPECTING: &'static str = $expecting;
                fn variant<A: serde::de::MapAccess<'de>>(
                    tag: Tag,
                    rest: $crate::tagged::Rest<'de, A>,
                ) -> Result<Self, A::Error> {
                    match tag {
                        $(
                            Tag::$variant => {
                                let $variant { $( $field ),* } = $crate::tagged::rest_as(rest)?;
                                Ok($name::$variant { $( $field ),* })
                            }
                        )*
                    }
                }
            }

            impl<'de> serde::Deserialize<'de> for $name {
                fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                    $crate::tagged::read(d)
                }
            }
        };
    };
}

pub(crate) use tagged_enum;

/// Makes a value of one of several forms from what the file gives for it.
pub(crate) type Make<X, T> = fn(X) -> T;

/// A value of several forms, read by its JSON type: a number (where `number` is given), a
/// string, an array read as `P` (where `seq` is given); anything else is refused as not what
/// `expecting` says (`1.5` or `"l/2"`; `"body.point"` or `[x, y]`).
pub(crate) struct ByType<T, P = ()> {
    pub(crate) expecting: &'static str,
    pub(crate) number: Option<Make<f64, T>>,
    pub(crate) text: Make<String, T>,
    pub(crate) seq: Option<Make<P, T>>,
}

impl<T, P> ByType<T, P> {
    /// Reads the value from `d`.
    pub(crate) fn read<'de, D: Deserializer<'de>>(self, d: D) -> Result<T, D::Error>
    where
        P: de::Deserialize<'de>,
    {
        d.deserialize_any(self)
    }

    fn number<E: de::Error>(self, v: f64, unexpected: de::Unexpected) -> Result<T, E> {
        match self.number {
            Some(f) => Ok(f(v)),
            None => Err(de::Error::invalid_type(unexpected, &self.expecting)),
        }
    }
}

impl<'de, T, P: de::Deserialize<'de>> Visitor<'de> for ByType<T, P> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        self.number(v, de::Unexpected::Float(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        // as serde reads an integer into an f64
        self.number(v as f64, de::Unexpected::Signed(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        self.number(v as f64, de::Unexpected::Unsigned(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<T, E> {
        Ok((self.text)(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> Result<T, E> {
        Ok((self.text)(v))
    }
    fn visit_seq<S: de::SeqAccess<'de>>(self, seq: S) -> Result<T, S::Error> {
        match self.seq {
            Some(f) => P::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(f),
            None => Err(de::Error::invalid_type(
                de::Unexpected::Seq,
                &self.expecting,
            )),
        }
    }
}
