//! TOML into typed configs, each error at its key: serde_path_to_error tracks the key a
//! value failed at, and where the parser points only at a place in the text (a syntax
//! error, an unknown key), the key is found at that place by toml's lexer
//! ([`key_at`](crate::locate::key_at)).

use crate::error::{ConfigError, ConfigErrorKind, KeyPath};
use crate::locate::key_at;
use serde::de::DeserializeOwned;
use serde::Deserializer;
use serde_path_to_error::Segment;

/// Parses a TOML text into `T`; an error names the key it is about.
pub fn parse_toml<T: DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let path = e
            .span()
            .map_or_else(KeyPath::root, |s| key_at(text, s.start));
        ConfigError::new(path, ConfigErrorKind::Parse(e.message().to_string()))
    })?;
    deserialize_named(de, Some(text))
}

/// Deserializes `T` from a table of a config's keys; an error names the key.
pub fn parse_table<T: DeserializeOwned>(table: toml::Table) -> Result<T, ConfigError> {
    deserialize_named(toml::Value::Table(table), None)
}

/// Deserializes `T`, naming the key that failed. `text`, when there is one, locates the
/// errors the path leaves at a table (an unknown key) by their place in it.
fn deserialize_named<'de, T: DeserializeOwned, D>(
    de: D,
    text: Option<&str>,
) -> Result<T, ConfigError>
where
    D: Deserializer<'de, Error = toml::de::Error>,
{
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut path = KeyPath::root();
        for segment in e.path() {
            path = match segment {
                Segment::Map { key } => path.key(key),
                Segment::Seq { index } => path.index(*index),
                Segment::Enum { .. } | Segment::Unknown => path,
            };
        }
        let e = e.into_inner();
        let message = e.message().to_string();
        // A missing key is named only by serde, which says "missing field `k`": the path
        // ends at the table it belongs to. Where the path says nothing else (an unknown key
        // at the top), the place the parser points at names the key.
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next());
        match (missing, text, e.span()) {
            (Some(key), _, _) => path = path.key(key),
            (None, Some(text), Some(span)) if path.is_root() => path = key_at(text, span.start),
            _ => {}
        }
        ConfigError::new(path, ConfigErrorKind::Parse(message))
    })
}
