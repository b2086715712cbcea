//! A bad configuration value: where it is ([`KeyPath`], the dotted TOML key) and what is
//! wrong with it ([`ConfigErrorKind`]), both typed, so a caller can word the key in its own
//! terms (a flag, a keyword) without reading the message.

use oaca_controller::{Count, Field, ParamsError, Problem, ValueError};
use std::fmt;

/// One step of a key path: a table's key or an array's index.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    Name(String),
    Index(usize),
}

/// A dotted key path in a config, such as `controller.accel_bound[1]`. Empty: the config as
/// a whole.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct KeyPath(Vec<Key>);

impl KeyPath {
    /// The config as a whole.
    pub fn root() -> Self {
        Self::default()
    }

    pub fn keys(&self) -> &[Key] {
        &self.0
    }

    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }

    /// This path, one table's key deeper.
    pub fn key(mut self, name: impl Into<String>) -> Self {
        self.0.push(Key::Name(name.into()));
        self
    }

    /// This path, at entry `index` of its array.
    pub fn index(mut self, index: usize) -> Self {
        self.0.push(Key::Index(index));
        self
    }

    /// The first key, and the path below it.
    pub fn split_first(&self) -> Option<(&Key, KeyPath)> {
        let (first, rest) = self.0.split_first()?;
        Some((first, KeyPath(rest.to_vec())))
    }
}

/// A path written in code as a dotted literal: `"controller.accel_bound[1]"`. The keys of
/// oaca's configs are bare keys, so a dot always separates two of them.
impl From<&str> for KeyPath {
    fn from(dotted: &str) -> Self {
        let mut path = KeyPath::root();
        for part in dotted.split('.').filter(|p| !p.is_empty()) {
            let mut pieces = part.split('[');
            if let Some(name) = pieces.next().filter(|n| !n.is_empty()) {
                path = path.key(name);
            }
            for index in pieces {
                match index.trim_end_matches(']').parse() {
                    Ok(i) => path = path.index(i),
                    Err(_) => path = path.key(format!("[{index}")),
                }
            }
        }
        path
    }
}

impl From<String> for KeyPath {
    fn from(dotted: String) -> Self {
        KeyPath::from(dotted.as_str())
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("config");
        }
        for (i, key) in self.0.iter().enumerate() {
            match key {
                Key::Name(name) => {
                    if i > 0 {
                        f.write_str(".")?;
                    }
                    write_key(f, name)?;
                }
                Key::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// A key as TOML would write it: bare if it can be, quoted (and escaped) if not, so that
/// `"a.b"` is not shown as the path `a.b`, and an empty or control-character key is seen.
fn write_key(f: &mut fmt::Formatter<'_>, name: &str) -> fmt::Result {
    let bare = !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare {
        f.write_str(name)
    } else {
        write!(f, "{name:?}")
    }
}

/// Compares the path as displayed with a dotted literal, without building either.
impl PartialEq<&str> for KeyPath {
    fn eq(&self, other: &&str) -> bool {
        struct Rest<'a>(&'a str);
        impl fmt::Write for Rest<'_> {
            fn write_str(&mut self, s: &str) -> fmt::Result {
                self.0 = self.0.strip_prefix(s).ok_or(fmt::Error)?;
                Ok(())
            }
        }
        let mut rest = Rest(other);
        fmt::write(&mut rest, format_args!("{self}")).is_ok() && rest.0.is_empty()
    }
}

/// What is wrong at a key. Each completes "`<key>`: ...".
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigErrorKind {
    /// The TOML does not parse, or does not fit the schema (a key unknown or missing, a
    /// value of the wrong type): the parser's words.
    #[error("{0}")]
    Parse(String),
    #[error(transparent)]
    Value(#[from] ValueError),
    /// A rule of the controller's (a list's length, a gain's range), as the controller
    /// words it.
    #[error(transparent)]
    Problem(Problem),
    /// Anything else, in words.
    #[error("{0}")]
    Invalid(String),
}

impl From<Problem> for ConfigErrorKind {
    fn from(problem: Problem) -> Self {
        ConfigErrorKind::Problem(problem)
    }
}

impl From<String> for ConfigErrorKind {
    fn from(message: String) -> Self {
        ConfigErrorKind::Invalid(message)
    }
}

impl From<&str> for ConfigErrorKind {
    fn from(message: &str) -> Self {
        ConfigErrorKind::Invalid(message.to_string())
    }
}

/// A bad configuration value: the key it is at, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path}: {kind}")]
pub struct ConfigError {
    pub path: KeyPath,
    pub kind: ConfigErrorKind,
}

impl ConfigError {
    pub fn new(path: impl Into<KeyPath>, kind: impl Into<ConfigErrorKind>) -> Self {
        Self {
            path: path.into(),
            kind: kind.into(),
        }
    }

    /// `got` values where `expected` are needed, at `path`.
    pub fn length(path: impl Into<KeyPath>, expected: Count, got: usize) -> Self {
        Self::new(path, Problem::Length { expected, got })
    }

    /// The same problem, with `path` in front of its key: an error of a table nested in a
    /// bigger config.
    pub fn under(mut self, path: KeyPath) -> Self {
        let mut keys = path.0;
        keys.append(&mut self.path.0);
        self.path = KeyPath(keys);
        self
    }

    /// The message alone, without the key.
    pub fn message(&self) -> String {
        self.kind.to_string()
    }
}

/// The config key each controller parameter is set by, and its error as the config's.
pub fn controller_key(field: Field) -> KeyPath {
    match field {
        Field::Period => KeyPath::root().key("period"),
        Field::TorqueLimit => KeyPath::root().key("limits").key("torque"),
        Field::PositionLimit => KeyPath::root().key("limits").key("position"),
        Field::VelocityLimit => KeyPath::root().key("limits").key("velocity"),
        Field::Posture => KeyPath::root().key("posture"),
        other => KeyPath::root().key("controller").key(other.name()),
    }
}

impl From<ParamsError> for ConfigError {
    fn from(e: ParamsError) -> Self {
        let mut path = controller_key(e.field);
        if let Some(i) = e.index {
            path = path.index(i);
        }
        ConfigError::new(path, e.problem)
    }
}

/// A value rule of the controller's, at `path`.
pub(crate) fn check(
    path: &str,
    rule: fn(f64) -> Result<f64, ValueError>,
    v: f64,
) -> Result<f64, ConfigError> {
    rule(v).map_err(|e| ConfigError::new(path, e))
}
