//! Refusal of a JSON object with a key given twice. serde_json keeps the last of repeated
//! keys silently, so `"length": 1.25, "length": 9.0` would read as 9.0; every tau reader of
//! a JSON file runs [`unique_keys`] on the text first.

use serde::de::{DeserializeSeed, Deserializer, Error as _, MapAccess, SeqAccess, Visitor};
use std::collections::HashSet;
use std::fmt;

/// A key that appears twice in one JSON object.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: key `{path}` is given twice (a key is given once)")]
pub struct DuplicateKey {
    /// The key's path from the document's root (`links[2].length`).
    pub path: String,
    /// The line of its second appearance, 1-based.
    pub line: usize,
}

/// `Ok` when no object of `text` repeats a key; the first repeated key with its path and line
/// otherwise. Text that is not JSON is `Ok` here: its reader reports why.
pub fn unique_keys(text: &str) -> Result<(), DuplicateKey> {
    let mut de = serde_json::Deserializer::from_str(text);
    match (Walk {
        path: String::new(),
    })
    .deserialize(&mut de)
    {
        Ok(()) => Ok(()),
        Err(e) => match e.to_string().strip_prefix(MARK) {
            Some(rest) => {
                // serde_json appends " at line L column C" to a custom error.
                let path = rest.rsplit_once(" at line ").map_or(rest, |(p, _)| p);
                Err(DuplicateKey {
                    path: path.to_string(),
                    line: e.line(),
                })
            }
            None => Ok(()),
        },
    }
}

/// A geometry file's repeated key as the geometry error naming the field.
impl From<DuplicateKey> for crate::KinError {
    fn from(e: DuplicateKey) -> crate::KinError {
        crate::KinError::InvalidGeometry {
            field: e.path,
            reason: format!("given twice (line {}); a key is given once", e.line),
        }
    }
}

const MARK: &str = "duplicate key: ";

/// One value at `path`, its objects' keys checked.
struct Walk {
    path: String,
}

impl<'de> DeserializeSeed<'de> for Walk {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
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
        let mut i = 0;
        while seq
            .next_element_seed(Walk {
                path: format!("{}[{i}]", self.path),
            })?
            .is_some()
        {
            i += 1;
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if !seen.insert(key) {
                // The value is not read: the error's position is the repeated key's.
                return Err(A::Error::custom(format!("{MARK}{path}")));
            }
            map.next_value_seed(Walk { path })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_key_is_named_with_its_path_and_line() {
        let text = "{\n  \"links\": [\n    {\"length\": 1.25},\n    {\"length\": 1.25,\n     \"length\": 9.0}\n  ]\n}";
        let e = unique_keys(text).unwrap_err();
        assert_eq!(e.path, "links[1].length");
        assert_eq!(e.line, 5);
        assert!(
            e.to_string().contains("`links[1].length` is given twice"),
            "{e}"
        );
    }

    #[test]
    fn the_same_key_in_two_objects_and_text_that_is_not_json_pass() {
        assert_eq!(
            unique_keys(r#"{"a": {"x": 1}, "b": {"x": [1, {"x": 2}]}}"#),
            Ok(())
        );
        assert_eq!(unique_keys("not json"), Ok(()));
        assert_eq!(unique_keys(r#"{"a": 1, "a": }"#).unwrap_err().path, "a");
    }
}
