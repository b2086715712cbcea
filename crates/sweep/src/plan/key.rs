//! Dotted config keys (`controller.alpha`) on TOML tables: looked up, and set.

use oaca_lab::error::ConfigError;

/// The value at a dotted key, if the table has one.
pub(super) fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for part in parts {
        value = value.as_table()?.get(part)?;
    }
    Some(value)
}

/// The value at a dotted key, to change it.
pub(super) fn lookup_mut<'a>(table: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get_mut(parts.next()?)?;
    for part in parts {
        value = value.as_table_mut()?.get_mut(part)?;
    }
    Some(value)
}

/// Sets a dotted key, creating the tables on the way.
pub(super) fn set(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
) -> Result<(), ConfigError> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("a key has a part");
    let mut t = table;
    for (i, part) in parts.iter().enumerate() {
        let entry = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            ConfigError::new(
                parts[..=i].join("."),
                format!("is not a table in the base config, so `{key}` cannot be set"),
            )
        })?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_set_into_the_base_creating_tables() {
        let mut t: toml::Table = "[controller]\nalpha = 1.0\n".parse().unwrap();
        set(&mut t, "controller.alpha", toml::Value::Float(2.0)).unwrap();
        set(&mut t, "plant.payload", toml::Value::Float(3.0)).unwrap();
        assert_eq!(
            lookup(&t, "controller.alpha"),
            Some(&toml::Value::Float(2.0))
        );
        assert_eq!(lookup(&t, "plant.payload"), Some(&toml::Value::Float(3.0)));
        let e = set(&mut t, "controller.alpha.x", toml::Value::Float(1.0)).unwrap_err();
        assert_eq!(e.path, "controller.alpha");
    }
}
