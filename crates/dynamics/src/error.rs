//! Errors of loading a URDF, of changing model parameters and of the checked API.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong building or changing a [`Model`](crate::Model).
///
/// The message names the URDF element at fault, e.g.
/// `joint "elbow": parent link "foo" does not exist`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("cannot read URDF file {}: {message}", path.display())]
    Io { path: PathBuf, message: String },

    #[error("not a valid URDF document: {0}")]
    Parse(String),

    #[error("the URDF has no links")]
    NoLinks,

    #[error("the URDF has {count} joints, more than the {max} a model may have")]
    TooManyJoints { count: usize, max: usize },

    #[error("two links are named \"{0}\"")]
    DuplicateLink(String),

    #[error("two joints are named \"{0}\"")]
    DuplicateJoint(String),

    #[error("joint \"{joint}\": {role} link \"{link}\" does not exist")]
    MissingLink {
        joint: String,
        role: &'static str,
        link: String,
    },

    #[error(
        "joint \"{joint}\": type \"{kind}\" is not supported (use revolute, continuous, prismatic or fixed)"
    )]
    UnsupportedJointType { joint: String, kind: String },

    #[error("joint \"{joint}\": axis is the zero vector")]
    ZeroAxis { joint: String },

    /// `element` is e.g. `joint "elbow"` or `link "forearm"`.
    #[error("{element}: {field} is {value} (must be a finite number)")]
    NotFinite {
        element: String,
        field: String,
        value: f64,
    },

    #[error("link \"{link}\": mass {mass} is negative")]
    NegativeMass { link: String, mass: f64 },

    #[error("link \"{link}\": inertia {reason}")]
    InvalidInertia { link: String, reason: String },

    #[error("{element}: {reason}")]
    InvalidValue { element: String, reason: String },

    #[error(
        "link \"{link}\" is the child of two joints, \"{first}\" and \"{second}\" (closed kinematic loops are not supported)"
    )]
    MultipleParents {
        link: String,
        first: String,
        second: String,
    },

    #[error("the joints form a cycle through link \"{link}\"")]
    Cycle { link: String },

    #[error("the URDF has several root links ({}): a robot must be one tree", quoted(.roots))]
    MultipleRoots { roots: Vec<String> },

    #[error("no link named \"{0}\"")]
    UnknownLink(String),

    #[error("no moving joint named \"{0}\"")]
    UnknownJoint(String),

    #[error("joint index {index} is out of range (the model has {nv} moving joints)")]
    JointIndex { index: usize, nv: usize },
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An argument of the wrong length, reported by the [`checked`](crate::checked) API.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("{what} has length {got}, expected {expected}")]
pub struct SizeError {
    pub what: &'static str,
    pub expected: usize,
    pub got: usize,
}
