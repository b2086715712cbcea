//! Python values as TOML values: a config given as a dict is the TOML file's table.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// `obj` as the TOML value of the config key `key` (dotted, for errors): dicts with string
/// keys are tables, sequences and arrays are arrays, paths are strings.
pub fn toml_value(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    nested(obj, key, 0)
}

/// The deepest a config's values nest (a list that holds itself would nest for ever).
const MAX_DEPTH: usize = 32;

fn nested(obj: &Bound<'_, PyAny>, key: &str, depth: usize) -> PyResult<toml::Value> {
    let named =
        |message: String| format!("{}: {message}", if key.is_empty() { "config" } else { key });
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(named(format!(
            "values nest more than {MAX_DEPTH} levels deep"
        ))));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    // numpy's bool is a boolean too, not the integer its `__index__` gives, and its complex
    // numbers are no more a config's values than Python's.
    let class = obj.get_type();
    if class.module()? == "numpy" {
        let name = class.name()?;
        if name.to_cow()?.starts_with("bool") {
            return Ok(toml::Value::Boolean(obj.is_truthy()?));
        }
        if name.to_cow()?.starts_with("complex") {
            return Err(PyTypeError::new_err(named(format!(
                "a {name} has no value in a config"
            ))));
        }
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    // An integer, or an integer-like number that is not a sequence (numpy's int64; an
    // array has `__index__` too).
    if obj.is_instance_of::<PyInt>() || (obj.hasattr("__index__")? && !obj.hasattr("__len__")?) {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| PyValueError::new_err(named("the integer is out of range".into())));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.cast::<PyString>() else {
                return Err(PyTypeError::new_err(named(format!(
                    "keys must be strings, got {}",
                    k.get_type().name()?
                ))));
            };
            let k: String = k.extract()?;
            let child = if key.is_empty() {
                k.to_string()
            } else {
                format!("{key}.{k}")
            };
            table.insert(k, nested(&v, &child, depth + 1)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.is_none() {
        return Err(PyTypeError::new_err(named(
            "None has no value in a config: leave the key out".into(),
        )));
    }
    let os = obj.py().import("os")?;
    if obj.is_instance(&os.getattr("PathLike")?)? {
        return nested(&os.call_method1("fspath", (obj,))?, key, depth);
    }
    // A float-like number that is not a float (numpy's float32).
    if obj.hasattr("__float__")? && !obj.hasattr("__len__")? {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if let Ok(items) = obj.try_iter() {
        let mut array = Vec::new();
        for (i, item) in items.enumerate() {
            array.push(nested(&item?, &format!("{key}[{i}]"), depth + 1)?);
        }
        return Ok(toml::Value::Array(array));
    }
    Err(PyTypeError::new_err(named(format!(
        "a {} has no value in a config",
        obj.get_type().name()?
    ))))
}

/// `[limits]` alone, so that errors name `limits.torque` as a config's do.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsTable {
    #[serde(default)]
    limits: oaca_lab::config::LimitsConfig,
}

/// The `[limits]` a dict names (`None`: the robot's own).
pub fn limits_config(
    limits: Option<&Bound<'_, PyDict>>,
) -> PyResult<oaca_lab::config::LimitsConfig> {
    let mut table = toml::Table::new();
    if let Some(l) = limits {
        table.insert("limits".into(), toml_value(l.as_any(), "limits")?);
    }
    oaca_lab::parse::parse_table::<LimitsTable>(table)
        .map(|t| t.limits)
        .map_err(crate::arrays::value_error)
}
