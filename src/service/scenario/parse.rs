//! From request bytes to wire types, with a JSON pointer on every data error.
//!
//! serde_json and serde_path_to_error do the work; this module sorts their
//! errors into "not JSON" ([`ParseError::Syntax`], an HTTP 400) and "JSON of
//! the wrong shape" ([`ParseError::Data`], a 422 naming the field), and closes
//! two gaps in serde's derived impls: a struct is accepted only as a JSON
//! object (never as an array of its fields), and a [`Pair`] of the wrong
//! length is a data error (serde_json reports a longer array given for
//! `[f64; 2]` as "trailing characters", a syntax error).

use std::fmt;

use serde::de::{self, DeserializeOwned, Deserializer, IgnoredAny, SeqAccess, Visitor};
use serde::Deserialize;
use serde_json::error::Category;
use serde_path_to_error::Segment;

use super::wire::Pair;
use super::FieldError;

/// Why request bytes did not parse into a wire type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    /// The bytes are not JSON (malformed, truncated, trailing characters):
    /// answered with 400. `detail` is serde_json's message with the line and
    /// column.
    #[error("the body is not valid JSON: {detail}")]
    Syntax {
        /// What is wrong, and where (line and column).
        detail: String,
    },
    /// The bytes are JSON but not of the expected shape: a wrong type, an
    /// unknown, missing or repeated field, a number too large to represent.
    /// Answered with 422. serde stops at the first such problem, so there is
    /// exactly one.
    #[error("the body does not have the expected shape")]
    Data(Vec<FieldError>),
}

/// Parses a JSON document into `T`, rejecting unknown fields (where `T`
/// says so), repeated fields, trailing characters and structs written as
/// arrays.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ParseError> {
    let mut deserializer = serde_json::Deserializer::from_slice(bytes);
    let value: T =
        serde_path_to_error::deserialize(MapOnly(&mut deserializer)).map_err(classify)?;
    deserializer.end().map_err(|error| ParseError::Syntax {
        detail: error.to_string(),
    })?;
    Ok(value)
}

/// Sorts one error and gives a data error its pointer and a plain detail.
fn classify(error: serde_path_to_error::Error<serde_json::Error>) -> ParseError {
    let pointer = pointer_of(error.path());
    let inner = error.into_inner();
    let message = message_of(&inner);
    match inner.classify() {
        Category::Data => ParseError::Data(vec![data_error(pointer, &message)]),
        // JSON allows any number, serde_json only what fits an f64: 1e400 is
        // valid JSON of an unusable value, so a data error at its field.
        Category::Syntax if message == "number out of range" => {
            ParseError::Data(vec![FieldError {
                pointer,
                detail: "is a number too large to represent; magnitudes above 1e6 are not allowed"
                    .to_owned(),
            }])
        }
        Category::Syntax | Category::Eof | Category::Io => ParseError::Syntax {
            detail: inner.to_string(),
        },
    }
}

/// serde_json's message without its " at line L column C" suffix.
fn message_of(error: &serde_json::Error) -> String {
    let full = error.to_string();
    let suffix = format!(" at line {} column {}", error.line(), error.column());
    full.strip_suffix(&suffix).unwrap_or(&full).to_owned()
}

/// The RFC 6901 pointer of a serde_path_to_error path.
fn pointer_of(path: &serde_path_to_error::Path) -> String {
    let mut pointer = String::new();
    for segment in path {
        match segment {
            Segment::Seq { index } => pointer.push_str(&format!("/{index}")),
            Segment::Map { key } => push_token(&mut pointer, key),
            Segment::Enum { variant } => push_token(&mut pointer, variant),
            // Only non-string map keys and the root of a failed parse, which
            // JSON and these types do not produce for data errors.
            Segment::Unknown => {}
        }
    }
    pointer
}

/// Appends `/token` with RFC 6901 escaping (`~` as `~0`, `/` as `~1`).
fn push_token(pointer: &mut String, token: &str) {
    pointer.push('/');
    pointer.push_str(&token.replace('~', "~0").replace('/', "~1"));
}

/// The field error for a serde data message at `pointer`. A missing or
/// repeated field is reported at the field itself, not at its parent.
fn data_error(pointer: String, message: &str) -> FieldError {
    let field_in = |prefix: &str| {
        message
            .strip_prefix(prefix)
            .and_then(|rest| rest.split('`').next())
            .map(str::to_owned)
    };
    if let Some(field) = field_in("missing field `") {
        let mut pointer = pointer;
        push_token(&mut pointer, &field);
        return FieldError {
            pointer,
            detail: "is required but missing".to_owned(),
        };
    }
    if let Some(field) = field_in("duplicate field `") {
        let mut pointer = pointer;
        push_token(&mut pointer, &field);
        return FieldError {
            pointer,
            detail: "appears more than once; each field may be given only once".to_owned(),
        };
    }
    FieldError {
        pointer,
        detail: plain(message),
    }
}

/// serde's Rust words in JSON's: "f64" is a number, a "map" an object.
fn plain(message: &str) -> String {
    let mut text = message
        .replace("expected f64", "expected a number")
        .replace("expected u64", "expected a non-negative integer")
        .replace("invalid type: map", "invalid type: object")
        .replace("invalid type: sequence", "invalid type: array")
        .replace("expected a sequence", "expected an array")
        .replace("unit value", "null");
    const STRUCT: &str = "expected struct ";
    if let Some(start) = text.find(STRUCT) {
        let rest = &text[start + STRUCT.len()..];
        let name_len = rest
            .find(|c: char| !c.is_alphanumeric() && c != '_')
            .unwrap_or(rest.len());
        text = format!("{}expected an object{}", &text[..start], &rest[name_len..]);
    }
    text
}

/// Deserializes `T`, a struct, from a JSON object only. serde's derived
/// impls also accept a struct written as an array of its fields in order,
/// which the contract does not allow; put this on every field of a struct
/// type (`#[serde(deserialize_with = "map_only")]`), for instance the
/// `scenario` of a job request.
pub fn map_only<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    deserializer: D,
) -> Result<T, D::Error> {
    T::deserialize(MapOnly(deserializer))
}

/// [`map_only`] for each element of an array.
pub(super) fn vec_of_maps<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    deserializer: D,
) -> Result<Vec<T>, D::Error> {
    let elements = Vec::<Strict<T>>::deserialize(deserializer)?;
    Ok(elements
        .into_iter()
        .map(|Strict(element)| element)
        .collect())
}

/// [`map_only`] for an optional field (`null` is absent).
pub(super) fn option_map<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    deserializer: D,
) -> Result<Option<T>, D::Error> {
    Ok(Option::<Strict<T>>::deserialize(deserializer)?.map(|Strict(value)| value))
}

/// [`vec_of_maps`] for an optional field (`null` is absent).
pub(super) fn option_vec_of_maps<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    deserializer: D,
) -> Result<Option<Vec<T>>, D::Error> {
    Ok(Option::<Vec<Strict<T>>>::deserialize(deserializer)?
        .map(|v| v.into_iter().map(|Strict(element)| element).collect()))
}

/// A `T` deserialized through [`map_only`].
struct Strict<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Strict<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        map_only(deserializer).map(Strict)
    }
}

/// A deserializer that reads structs as maps only and forwards the rest.
struct MapOnly<D>(D);

macro_rules! forward {
    ($($method:ident($($arg:ident: $ty:ty),*);)*) => {
        $(
            fn $method<V: Visitor<'de>>(self, $($arg: $ty,)* visitor: V) -> Result<V::Value, D::Error> {
                self.0.$method($($arg,)* visitor)
            }
        )*
    };
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for MapOnly<D> {
    type Error = D::Error;

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, D::Error> {
        self.0.deserialize_map(visitor)
    }

    fn is_human_readable(&self) -> bool {
        self.0.is_human_readable()
    }

    forward! {
        deserialize_any();
        deserialize_bool();
        deserialize_i8();
        deserialize_i16();
        deserialize_i32();
        deserialize_i64();
        deserialize_i128();
        deserialize_u8();
        deserialize_u16();
        deserialize_u32();
        deserialize_u64();
        deserialize_u128();
        deserialize_f32();
        deserialize_f64();
        deserialize_char();
        deserialize_str();
        deserialize_string();
        deserialize_bytes();
        deserialize_byte_buf();
        deserialize_option();
        deserialize_unit();
        deserialize_unit_struct(name: &'static str);
        deserialize_newtype_struct(name: &'static str);
        deserialize_seq();
        deserialize_tuple(len: usize);
        deserialize_tuple_struct(name: &'static str, len: usize);
        deserialize_map();
        deserialize_enum(name: &'static str, variants: &'static [&'static str]);
        deserialize_identifier();
        deserialize_ignored_any();
    }
}

impl<'de> Deserialize<'de> for Pair {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_seq(PairVisitor)
    }
}

/// Reads exactly two numbers, and counts the elements of a longer array so
/// the error can say how many there were.
struct PairVisitor;

impl<'de> Visitor<'de> for PairVisitor {
    type Value = Pair;

    fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
        formatter.write_str("an array of two numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Pair, A::Error> {
        let Some(first) = seq.next_element::<f64>()? else {
            return Err(de::Error::invalid_length(0, &self));
        };
        let Some(second) = seq.next_element::<f64>()? else {
            return Err(de::Error::invalid_length(1, &self));
        };
        let mut extra = 0;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(de::Error::invalid_length(2 + extra, &self));
        }
        Ok(Pair([first, second]))
    }
}
