//! A student's submission: the answers as given, duplicates kept (a name answered twice is
//! marked invalid, not silently resolved), at most [`MAX_ANSWERS`] read.

use super::limits::{strip_bom, MAX_ANSWERS};
use crate::error::{Error, ErrorKind};
use serde::de::{Deserialize, Deserializer, IgnoredAny, MapAccess, Visitor};

/// The answers of one submission, in the order given.
#[derive(Debug, Clone, Default)]
pub struct Submission {
    entries: Vec<(String, String)>,
    /// Answers beyond [`MAX_ANSWERS`], counted and not read.
    pub(crate) dropped: usize,
    /// What was wrong with the submission as a whole (a line that is not `NAME = ANSWER`).
    pub(crate) notes: Vec<String>,
}

impl Submission {
    /// An empty submission.
    pub fn new() -> Submission {
        Submission::default()
    }

    /// Adds an answer (beyond [`MAX_ANSWERS`] it is counted, not kept).
    pub fn push(&mut self, name: String, answer: String) {
        if self.entries.len() < MAX_ANSWERS {
            self.entries.push((name, answer));
        } else {
            self.dropped += 1;
        }
    }

    /// A submission of (name, answer) pairs.
    pub fn from_pairs(pairs: impl IntoIterator<Item = (String, String)>) -> Submission {
        let mut s = Submission::new();
        for (n, a) in pairs {
            s.push(n, a);
        }
        s
    }

    /// A JSON object of name → a number or a string holding a formula (a leading byte-order
    /// mark is allowed; a name given twice is kept twice).
    ///
    /// # Errors
    /// [`ErrorKind::Json`] when the text is not such an object, with the line and column.
    pub fn from_json(text: &str, source: &str) -> Result<Submission, Error> {
        let mut de = serde_json::Deserializer::from_str(strip_bom(text));
        let sub = Submission::deserialize(&mut de)
            .and_then(|s| de.end().map(|()| s))
            .map_err(|e| {
                Error::new(
                    ErrorKind::Json,
                    format!("{source}: line {}, column {}", e.line(), e.column()),
                    format!("not an answers object: {e}"),
                )
                .hint("write the answers as {\"R\": \"F/(2*tan(theta))\", \"x\": 0.1}")
            })?;
        Ok(sub)
    }

    /// Plain text of `NAME = ANSWER` lines (the first `=` separates them; empty lines and lines
    /// starting with `#` are skipped). A line without `=` is noted, not graded.
    pub fn from_lines(text: &str) -> Submission {
        let mut s = Submission::new();
        for (i, line) in strip_bom(text).lines().enumerate() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            match t.split_once('=') {
                Some((n, a)) if !n.trim().is_empty() => {
                    s.push(n.trim().to_string(), a.trim().to_string());
                }
                _ => {
                    if s.notes.len() < 10 {
                        s.notes.push(format!(
                            "line {}: \"{}\" is not NAME = ANSWER; it was not graded",
                            i + 1,
                            super::limits::sanitize(t, 60)
                        ));
                    }
                }
            }
        }
        s
    }

    /// Every answer, in order (a name answered twice appears twice).
    pub fn entries(&self) -> impl Iterator<Item = (&String, &String)> {
        self.entries.iter().map(|(n, a)| (n, a))
    }

    /// The answers given to `name`.
    pub fn answers_to<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.entries
            .iter()
            .filter(move |(n, _)| n == name)
            .map(|(_, a)| a.as_str())
    }

    /// How many answers were read.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no answer was read.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Renames answers: `map(name)` gives the quantity a field name stands for (PrairieLearn's
    /// HTML-safe names).
    pub fn renamed(mut self, map: impl Fn(&str) -> Option<String>) -> Submission {
        for (n, _) in &mut self.entries {
            if let Some(m) = map(n) {
                *n = m;
            }
        }
        self
    }

    /// Adds a note about the submission as a whole.
    pub fn note(&mut self, note: String) {
        self.notes.push(note);
    }
}

impl<'de> Deserialize<'de> for Submission {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Submission, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Submission;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of answers: {\"R\": \"F/(2*tan(theta))\"}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Submission, A::Error> {
                let mut s = Submission::new();
                while let Some(k) = map.next_key::<String>()? {
                    if s.entries.len() >= MAX_ANSWERS {
                        map.next_value::<IgnoredAny>()?;
                        s.dropped += 1;
                        continue;
                    }
                    let AnswerText(text) = map.next_value()?;
                    s.entries.push((k, text));
                }
                Ok(s)
            }
        }
        d.deserialize_map(V)
    }
}

/// One answer's text: a string as it is, a number as written; anything else is kept as its
/// JSON text, which does not parse as an answer and is reported so.
struct AnswerText(String);

impl<'de> Deserialize<'de> for AnswerText {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<AnswerText, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = AnswerText;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a string holding a formula")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<AnswerText, E> {
                Ok(AnswerText(v.to_string()))
            }
            fn visit_string<E: serde::de::Error>(self, v: String) -> Result<AnswerText, E> {
                Ok(AnswerText(v))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<AnswerText, E> {
                Ok(AnswerText(
                    serde_json::Number::from_f64(v)
                        .map_or_else(|| v.to_string(), |n| n.to_string()),
                ))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<AnswerText, E> {
                Ok(AnswerText(v.to_string()))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<AnswerText, E> {
                Ok(AnswerText(v.to_string()))
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<AnswerText, E> {
                Ok(AnswerText(v.to_string()))
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<AnswerText, E> {
                Ok(AnswerText("null".to_string()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<AnswerText, A::Error> {
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(AnswerText("[…]".to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<AnswerText, A::Error> {
                while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
                Ok(AnswerText("{…}".to_string()))
            }
        }
        d.deserialize_any(V)
    }
}
