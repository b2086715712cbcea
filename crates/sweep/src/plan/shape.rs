//! What a swept key holds over its runs, which decides its result columns.

use serde::Deserialize;

/// What a swept key holds in every run, which decides its result columns.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KeyShape {
    /// Integers (one column).
    Int,
    /// Numbers (one column).
    Float,
    Bool,
    Text,
    /// Lists of numbers, up to this length (columns `key_1 … key_n`).
    Floats(usize),
    /// Anything else: one text column of each value in TOML.
    Toml,
}

pub(super) fn shape(values: &[toml::Value]) -> KeyShape {
    use toml::Value as V;
    let floats = |v: &V| {
        v.as_array()
            .filter(|a| a.iter().all(|x| x.is_float() || x.is_integer()))
            .map(Vec::len)
    };
    if values.iter().all(V::is_integer) {
        KeyShape::Int
    } else if values.iter().all(|v| v.is_float() || v.is_integer()) {
        KeyShape::Float
    } else if values.iter().all(V::is_bool) {
        KeyShape::Bool
    } else if values.iter().all(V::is_str) {
        KeyShape::Text
    } else if let Some(lens) = values.iter().map(floats).collect::<Option<Vec<_>>>() {
        KeyShape::Floats(lens.into_iter().max().unwrap_or(0))
    } else {
        KeyShape::Toml
    }
}

/// One shape for a key two parts sweep: the wider of two numbers or lists, else one
/// text column of TOML.
pub(super) fn merge_shapes(a: KeyShape, b: KeyShape) -> KeyShape {
    use KeyShape as S;
    match (a, b) {
        (a, b) if a == b => a,
        (S::Int | S::Float, S::Int | S::Float) => S::Float,
        (S::Floats(m), S::Floats(n)) => S::Floats(m.max(n)),
        _ => S::Toml,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixed_values_keep_one_text_column() {
        use toml::Value as V;
        let list = |v: &[f64]| V::Array(v.iter().map(|&x| V::Float(x)).collect());
        assert_eq!(shape(&[V::Integer(1), V::Float(2.5)]), KeyShape::Float);
        assert_eq!(
            shape(&[list(&[1.0]), list(&[1.0, 2.0])]),
            KeyShape::Floats(2)
        );
        assert_eq!(
            shape(&[V::String("urdf".into()), list(&[1.0])]),
            KeyShape::Toml
        );
        assert_eq!(shape(&[V::Boolean(true)]), KeyShape::Bool);
    }
}
