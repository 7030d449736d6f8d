//! Strict JSON reading for user files and patches (scenario files, SYS.json, stored settings,
//! the page's `set()`): a wrong type is reported with its JSON path (`blade.zeta: invalid
//! type: null, expected f64`), a UTF-8 byte-order mark is skipped, and a struct must be a JSON
//! object: serde's derive also reads a struct from an array by position (`"rates": [10000,
//! 2000, 1000]`), which hides a misplaced value, so that is refused here.

use serde::de::{
    self, DeserializeOwned, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess,
    Visitor,
};
use serde_json::{Number, Value};
use thiserror::Error;

/// Why a JSON text could not be read as the expected type.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum JsonError {
    /// Not JSON at all (the message has the line and column).
    #[error("not valid JSON: {0}")]
    Syntax(String),
    /// Valid JSON whose value at `path` does not fit (wrong type, unknown or missing field,
    /// a struct given as an array).
    #[error("{}{message}", path_prefix(path))]
    Shape {
        /// The JSON path of the offending value (`rates.plant_hz`, `weights[2]`), empty for
        /// the whole document.
        path: String,
        /// What is wrong there.
        message: String,
    },
}

fn path_prefix(path: &str) -> String {
    if path.is_empty() || path == "." {
        String::new()
    } else {
        format!("{path}: ")
    }
}

impl JsonError {
    /// The JSON path of the offending value (empty for a syntax error or the whole document).
    pub fn path(&self) -> &str {
        match self {
            Self::Syntax(_) => "",
            Self::Shape { path, .. } => path,
        }
    }
}

/// Parses `text` (a leading UTF-8 BOM is skipped) and reads it as a `T` with [`from_value`].
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, JsonError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| JsonError::Syntax(e.to_string()))?;
    from_value(&value)
}

/// Reads `value` as a `T`: errors carry the JSON path, and a struct given as an array is an
/// error instead of being read by position.
pub fn from_value<T: DeserializeOwned>(value: &Value) -> Result<T, JsonError> {
    serde_path_to_error::deserialize(Strict(value)).map_err(|e| JsonError::Shape {
        path: e.path().to_string(),
        message: e.into_inner().to_string(),
    })
}

/// A deserializer over a borrowed [`Value`] that refuses arrays where a struct is expected.
struct Strict<'a>(&'a Value);

type Error = serde_json::Error;

fn visit_number<'de, V: Visitor<'de>>(n: &Number, visitor: V) -> Result<V::Value, Error> {
    if let Some(u) = n.as_u64() {
        visitor.visit_u64(u)
    } else if let Some(i) = n.as_i64() {
        visitor.visit_i64(i)
    } else {
        visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
    }
}

impl<'de, 'a> Deserializer<'de> for Strict<'a> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => visit_number(n, visitor),
            Value::String(s) => visitor.visit_str(s),
            Value::Array(a) => visitor.visit_seq(Seq(a.iter())),
            Value::Object(m) => visitor.visit_map(Obj {
                iter: m.iter(),
                value: None,
            }),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Error> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        match self.0 {
            Value::Object(_) => self.deserialize_any(visitor),
            Value::Array(_) => Err(de::Error::custom(format!(
                "expected a JSON object {{\"field\": value, ...}} for {}, found an array \
                 (fields are named, not read by position)",
                readable(name)
            ))),
            other => Err(de::Error::invalid_type(unexpected(other), &visitor)),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.as_str().into_deserializer()),
            Value::Object(m) if m.len() == 1 => {
                let (k, v) = m.iter().next().unwrap_or_else(|| unreachable!());
                visitor.visit_enum(Enum {
                    variant: k,
                    value: v,
                })
            }
            other => Err(de::Error::invalid_type(unexpected(other), &visitor)),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map identifier ignored_any
    }
}

/// A type name in words for messages (`RatesSection` -> `rates section`).
fn readable(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push(' ');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

fn unexpected(v: &Value) -> de::Unexpected<'_> {
    match v {
        Value::Null => de::Unexpected::Unit,
        Value::Bool(b) => de::Unexpected::Bool(*b),
        Value::Number(n) => match n.as_f64() {
            Some(f) => de::Unexpected::Float(f),
            None => de::Unexpected::Other("number"),
        },
        Value::String(s) => de::Unexpected::Str(s),
        Value::Array(_) => de::Unexpected::Seq,
        Value::Object(_) => de::Unexpected::Map,
    }
}

struct Seq<'a>(std::slice::Iter<'a, Value>);

impl<'de, 'a> SeqAccess<'de> for Seq<'a> {
    type Error = Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Strict(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

struct Obj<'a> {
    iter: serde_json::map::Iter<'a>,
    value: Option<&'a Value>,
}

impl<'de, 'a> MapAccess<'de> for Obj<'a> {
    type Error = Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Error> {
        match self.iter.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(k.as_str().into_deserializer()).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Error> {
        let v = self
            .value
            .take()
            .ok_or_else(|| <Error as de::Error>::custom("a map value without its key"))?;
        seed.deserialize(Strict(v))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.iter.len())
    }
}

struct Enum<'a> {
    variant: &'a str,
    value: &'a Value,
}

impl<'de, 'a> de::EnumAccess<'de> for Enum<'a> {
    type Error = Error;
    type Variant = Strict<'a>;

    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Strict<'a>), Error> {
        let v = seed.deserialize(self.variant.into_deserializer())?;
        Ok((v, Strict(self.value)))
    }
}

impl<'de, 'a> de::VariantAccess<'de> for Strict<'a> {
    type Error = Error;

    fn unit_variant(self) -> Result<(), Error> {
        match self.0 {
            Value::Null => Ok(()),
            other => Err(de::Error::invalid_type(
                unexpected(other),
                &"a unit variant",
            )),
        }
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, Error> {
        seed.deserialize(self)
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value, Error> {
        self.deserialize_any(visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        self.deserialize_struct("variant", fields, visitor)
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::*;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Rates {
        plant_hz: f64,
        #[serde(default)]
        control_hz: Option<f64>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Doc {
        name: String,
        rates: Rates,
        list: Vec<u64>,
        #[serde(default)]
        kind: Option<Kind>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum Kind {
        Plain,
        Tuned { gain: f64 },
    }

    #[test]
    fn reads_objects_and_names_the_path_of_a_wrong_type() {
        let d: Doc =
            from_str(r#"{"name": "x", "rates": {"plant_hz": 10}, "list": [1, 2]}"#).unwrap();
        assert_eq!(d.rates.plant_hz, 10.0);
        assert_eq!(d.list, vec![1, 2]);
        let err = from_str::<Doc>(r#"{"name": "x", "rates": {"plant_hz": null}, "list": []}"#)
            .unwrap_err();
        assert_eq!(err.path(), "rates.plant_hz");
        assert!(
            err.to_string()
                .starts_with("rates.plant_hz: invalid type: null"),
            "{err}"
        );
        let err = from_str::<Doc>(r#"{"name": "x", "rates": {"plant_hz": 1}, "list": [1, "a"]}"#)
            .unwrap_err();
        assert_eq!(err.path(), "list[1]");
        let err =
            from_str::<Doc>(r#"{"name": "x", "rates": {"plant": 1}, "list": []}"#).unwrap_err();
        assert!(err.to_string().contains("unknown field `plant`"), "{err}");
        assert_eq!(err.path(), "rates.plant");
    }

    #[test]
    fn a_struct_given_as_an_array_is_refused() {
        let err =
            from_str::<Doc>(r#"{"name": "x", "rates": [10000, 2000], "list": []}"#).unwrap_err();
        assert_eq!(err.path(), "rates");
        assert!(err.to_string().contains("found an array"), "{err}");
        // serde_json alone reads it by position (the defect this module closes)
        assert!(
            serde_json::from_str::<Doc>(r#"{"name": "x", "rates": [10000, 2000], "list": []}"#)
                .is_ok()
        );
    }

    #[test]
    fn bom_enums_and_syntax_errors() {
        let d: Doc = from_str("\u{feff}{\"name\": \"x\", \"rates\": {\"plant_hz\": 1}, \"list\": [], \"kind\": {\"tuned\": {\"gain\": 2}}}").unwrap();
        assert_eq!(d.kind, Some(Kind::Tuned { gain: 2.0 }));
        let d: Doc =
            from_str(r#"{"name": "x", "rates": {"plant_hz": 1}, "list": [], "kind": "plain"}"#)
                .unwrap();
        assert_eq!(d.kind, Some(Kind::Plain));
        let err = from_str::<Doc>("{\"name\": ").unwrap_err();
        assert!(
            matches!(err, JsonError::Syntax(_)) && err.to_string().contains("line 1"),
            "{err}"
        );
        assert!(
            from_str::<Doc>(
                r#"{"name": "x", "rates": {"plant_hz": 1}, "list": [], "kind": "other"}"#
            )
            .is_err()
        );
    }
}
