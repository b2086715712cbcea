//! Building a [`Model`] from a URDF with `urdf-rs`, with every check that keeps a bad file
//! from turning into a panic or a silent NaN. Visual and collision elements (meshes) are
//! ignored. A link without `<inertial>` is massless.

use crate::model::{
    finite3, joint_element, link_element, not_finite, validate_inertia, ChildOrder, Joint,
    JointLimits, JointType, Kind, Link, Mimic, Model, UrdfOptions, DEFAULT_GRAVITY,
};
use crate::spatial::{Inertia, Se3};
use crate::ModelError;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

pub(crate) fn parse_file(path: &Path, options: &UrdfOptions) -> Result<Model, ModelError> {
    let xml = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    parse_str(&xml, options)
}

pub(crate) fn parse_str(xml: &str, options: &UrdfOptions) -> Result<Model, ModelError> {
    check_depth(xml)?;
    let robot = quietly(|| urdf_rs::read_from_string(xml))
        .ok_or_else(|| {
            ModelError::Parse(
                "the XML reader failed on this document (a namespaced attribute it cannot print, such as xmlns:xmlns)".into(),
            )
        })?
        .map_err(|e| explain_parse_error(xml, &e.to_string()))?;
    build(&robot, options)
}

/// The most joints (moving or fixed) a URDF may have. A model's workspace holds `nv × nv`
/// matrices: 20 000 joints took 10 GB to load, while real robots have tens.
const MAX_JOINTS: usize = 1024;

/// The deepest nesting of elements a URDF may have. Real ones nest a handful of levels
/// (a `<gazebo>` plugin a few more); urdf-rs's deserializer recurses once per level, and a
/// document nested some ten thousand deep overflows the stack.
const MAX_DEPTH: usize = 64;

/// Reads the document's events (the reader itself does not recurse) and refuses one whose
/// elements nest deeper than [`MAX_DEPTH`]. Syntax errors are left to the parser proper.
fn check_depth(xml: &str) -> Result<(), ModelError> {
    let mut depth = 0usize;
    for event in xml::reader::EventReader::from_str(xml) {
        match event {
            Ok(xml::reader::XmlEvent::StartElement { .. }) => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(ModelError::Parse(format!(
                        "its elements nest more than {MAX_DEPTH} levels deep"
                    )));
                }
            }
            Ok(xml::reader::XmlEvent::EndElement { .. }) => depth = depth.saturating_sub(1),
            Ok(_) => {}
            Err(_) => break,
        }
    }
    Ok(())
}

thread_local! {
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, turning a panic into `None` without printing it. urdf-rs re-prints the XML it
/// parsed with RustyXML, which panics on some attributes instead of failing (found by
/// `fuzz/`, input `<t xmlns:xmlns="5"/>`); bad input must give an error, never a panic.
/// The panic hook is wrapped once, and stays silent only on this thread, only here.
fn quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    static WRAP: std::sync::Once = std::sync::Once::new();
    WRAP.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                previous(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    result.ok()
}

const KNOWN_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// urdf-rs reports an unknown joint type as a serde "unknown variant" without naming the
/// joint: look for it in the text to say which joint it is.
fn explain_parse_error(xml: &str, message: &str) -> ModelError {
    for (name, kind) in joint_tags(xml) {
        if let Some(kind) = kind {
            if !KNOWN_TYPES.contains(&kind.as_str()) {
                return ModelError::UnsupportedJointType {
                    joint: name.unwrap_or_default(),
                    kind,
                };
            }
        }
    }
    ModelError::Parse(message.trim().to_owned())
}

/// `(name, type)` of every `<joint ...>` start tag, by a plain scan of the text.
fn joint_tags(xml: &str) -> Vec<(Option<String>, Option<String>)> {
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(pos) = rest.find("<joint") {
        rest = &rest[pos + "<joint".len()..];
        if !rest.starts_with(|c: char| c.is_whitespace()) {
            continue;
        }
        let end = rest.find('>').unwrap_or(rest.len());
        let tag = &rest[..end];
        out.push((attribute(tag, "name"), attribute(tag, "type")));
    }
    out
}

fn attribute(tag: &str, name: &str) -> Option<String> {
    let mut rest = tag;
    loop {
        let pos = rest.find(name)?;
        let before_ok = pos == 0 || rest[..pos].ends_with(|c: char| c.is_whitespace());
        let after = rest[pos + name.len()..].trim_start();
        rest = &rest[pos + name.len()..];
        if !before_ok {
            continue;
        }
        let Some(after) = after.strip_prefix('=') else {
            continue;
        };
        let after = after.trim_start();
        let quote = after.chars().next()?;
        if quote != '"' && quote != '\'' {
            continue;
        }
        let value = &after[1..];
        let close = value.find(quote)?;
        return Some(value[..close].to_owned());
    }
}

fn pose(element: &str, p: &urdf_rs::Pose) -> Result<Se3, ModelError> {
    let xyz = Vector3::from(*p.xyz);
    let rpy = Vector3::from(*p.rpy);
    finite3(element, "origin xyz", &xyz)?;
    finite3(element, "origin rpy", &rpy)?;
    Ok(Se3::from_xyz_rpy(*p.xyz, *p.rpy))
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia, ModelError> {
    let element = link_element(&link.name);
    let inertial = &link.inertial;
    let origin = pose(&element, &inertial.origin).map_err(|e| match e {
        ModelError::NotFinite {
            element,
            field,
            value,
        } => ModelError::NotFinite {
            element,
            field: format!("inertial {field}"),
            value,
        },
        e => e,
    })?;
    let i = &inertial.inertia;
    for (field, v) in [
        ("ixx", i.ixx),
        ("ixy", i.ixy),
        ("ixz", i.ixz),
        ("iyy", i.iyy),
        ("iyz", i.iyz),
        ("izz", i.izz),
    ] {
        if !v.is_finite() {
            return Err(not_finite(&element, &format!("inertia {field}"), v));
        }
    }
    let mass = inertial.mass.value;
    #[rustfmt::skip]
    let i_frame = Matrix3::new(
        i.ixx, i.ixy, i.ixz,
        i.ixy, i.iyy, i.iyz,
        i.ixz, i.iyz, i.izz,
    );
    validate_inertia(&link.name, mass, &origin.trans, &i_frame)?;
    // The inertia is given in the <inertial><origin> frame: rotate it to the link frame.
    let i_link = origin.rot * i_frame * origin.rot.transpose();
    Ok(Inertia::new(mass, origin.trans, i_link))
}

/// A rotation `R` with `R e_z = axis` (unit): exact permutations for `±x`, `±y`, `±z`.
fn axis_frame(a: &Vector3<f64>) -> Matrix3<f64> {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let cols =
        |c0: Vector3<f64>, c1: Vector3<f64>, c2: Vector3<f64>| Matrix3::from_columns(&[c0, c1, c2]);
    match (a.x, a.y, a.z) {
        (0.0, 0.0, 1.0) => Matrix3::identity(),
        (0.0, 0.0, -1.0) => cols(x, -y, -z),
        (1.0, 0.0, 0.0) => cols(y, z, x),
        (-1.0, 0.0, 0.0) => cols(y, -z, -x),
        (0.0, 1.0, 0.0) => cols(z, x, y),
        (0.0, -1.0, 0.0) => cols(z, -x, -y),
        _ => {
            let e = if a.x.abs() <= a.y.abs() && a.x.abs() <= a.z.abs() {
                x
            } else if a.y.abs() <= a.z.abs() {
                y
            } else {
                z
            };
            let c0 = (e - a * e.dot(a)).normalize();
            let c1 = a.cross(&c0);
            cols(c0, c1, *a)
        }
    }
}

/// A joint checked and converted, before the tree is known.
struct RawJoint {
    name: String,
    kind: Option<JointType>,
    origin: Se3,
    axis: Vector3<f64>,
    parent: usize,
    child: usize,
    limits: JointLimits,
    damping: f64,
    friction: f64,
    mimic: Option<Mimic>,
}

fn check_joint(
    j: &urdf_rs::Joint,
    link_ids: &HashMap<&str, usize>,
) -> Result<RawJoint, ModelError> {
    let element = joint_element(&j.name);
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => Some(JointType::Revolute),
        urdf_rs::JointType::Continuous => Some(JointType::Continuous),
        urdf_rs::JointType::Prismatic => Some(JointType::Prismatic),
        urdf_rs::JointType::Fixed => None,
        ref other => {
            let kind = match other {
                urdf_rs::JointType::Floating => "floating",
                urdf_rs::JointType::Planar => "planar",
                _ => "spherical",
            };
            return Err(ModelError::UnsupportedJointType {
                joint: j.name.clone(),
                kind: kind.to_owned(),
            });
        }
    };
    let parent = *link_ids
        .get(j.parent.link.as_str())
        .ok_or_else(|| ModelError::MissingLink {
            joint: j.name.clone(),
            role: "parent",
            link: j.parent.link.clone(),
        })?;
    let child = *link_ids
        .get(j.child.link.as_str())
        .ok_or_else(|| ModelError::MissingLink {
            joint: j.name.clone(),
            role: "child",
            link: j.child.link.clone(),
        })?;
    if parent == child {
        return Err(ModelError::Cycle {
            link: j.child.link.clone(),
        });
    }
    let origin = pose(&element, &j.origin)?;
    let mut axis = Vector3::z();
    if kind.is_some() {
        let a = Vector3::from(*j.axis.xyz);
        finite3(&element, "axis", &a)?;
        // The norm taken on the vector scaled to its largest entry cannot overflow.
        let largest = a.amax();
        let scaled = if largest > 0.0 { a / largest } else { a };
        if largest * scaled.norm() <= 1e-12 {
            return Err(ModelError::ZeroAxis {
                joint: j.name.clone(),
            });
        }
        let norm = a.norm();
        axis = if norm == 1.0 {
            a
        } else {
            scaled / scaled.norm()
        };
    }
    let l = &j.limit;
    for (field, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ] {
        if v.is_nan() {
            return Err(not_finite(&element, &format!("limit {field}"), v));
        }
    }
    let mut limits = JointLimits {
        lower: l.lower,
        upper: l.upper,
        velocity: l.velocity,
        effort: l.effort,
    };
    if kind == Some(JointType::Continuous) {
        limits.lower = f64::NEG_INFINITY;
        limits.upper = f64::INFINITY;
    } else if kind.is_some() && limits.lower > limits.upper {
        return Err(ModelError::InvalidValue {
            element,
            reason: format!(
                "lower limit {} is above upper limit {}",
                limits.lower, limits.upper
            ),
        });
    }
    let (damping, friction) = j
        .dynamics
        .as_ref()
        .map_or((0.0, 0.0), |d| (d.damping, d.friction));
    for (field, v) in [
        ("dynamics damping", damping),
        ("dynamics friction", friction),
    ] {
        if !v.is_finite() {
            return Err(not_finite(&element, field, v));
        }
        if v < 0.0 {
            return Err(ModelError::InvalidValue {
                element,
                reason: format!("{field} {v} is negative"),
            });
        }
    }
    let mimic = match &j.mimic {
        None => None,
        Some(m) => {
            let multiplier = m.multiplier.unwrap_or(1.0);
            let offset = m.offset.unwrap_or(0.0);
            for (field, v) in [("mimic multiplier", multiplier), ("mimic offset", offset)] {
                if !v.is_finite() {
                    return Err(not_finite(&element, field, v));
                }
            }
            Some(Mimic {
                joint: m.joint.clone(),
                multiplier,
                offset,
            })
        }
    };
    Ok(RawJoint {
        name: j.name.clone(),
        kind,
        origin,
        axis,
        parent,
        child,
        limits,
        damping,
        friction,
        mimic,
    })
}

/// Follows parent links from `start` until one repeats: a link on the cycle.
fn link_on_cycle(start: usize, parent_of: &[Option<usize>], joints: &[RawJoint]) -> usize {
    let mut seen = vec![false; parent_of.len()];
    let mut l = start;
    while !seen[l] {
        seen[l] = true;
        match parent_of[l] {
            Some(j) => l = joints[j].parent,
            None => break,
        }
    }
    l
}

fn build(robot: &urdf_rs::Robot, options: &UrdfOptions) -> Result<Model, ModelError> {
    if robot.links.is_empty() {
        return Err(ModelError::NoLinks);
    }
    if robot.joints.len() > MAX_JOINTS {
        return Err(ModelError::TooManyJoints {
            count: robot.joints.len(),
            max: MAX_JOINTS,
        });
    }
    let mut link_ids: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_ids.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateLink(l.name.clone()));
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for j in &robot.joints {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(ModelError::DuplicateJoint(j.name.clone()));
        }
    }
    let inertias: Vec<Inertia> = robot
        .links
        .iter()
        .map(link_inertia)
        .collect::<Result<_, _>>()?;
    let joints: Vec<RawJoint> = robot
        .joints
        .iter()
        .map(|j| check_joint(j, &link_ids))
        .collect::<Result<_, _>>()?;

    // The tree: one parent joint per link, one root.
    let n_links = robot.links.len();
    let mut parent_of: Vec<Option<usize>> = vec![None; n_links];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n_links];
    for (ji, j) in joints.iter().enumerate() {
        if let Some(first) = parent_of[j.child] {
            return Err(ModelError::MultipleParents {
                link: robot.links[j.child].name.clone(),
                first: joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_of[j.child] = Some(ji);
        children[j.parent].push(ji);
    }
    let roots: Vec<usize> = (0..n_links).filter(|&l| parent_of[l].is_none()).collect();
    match roots.len() {
        0 => {
            let l = link_on_cycle(0, &parent_of, &joints);
            return Err(ModelError::Cycle {
                link: robot.links[l].name.clone(),
            });
        }
        1 => {}
        _ => {
            return Err(ModelError::MultipleRoots {
                roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
            })
        }
    }
    if options.child_order == ChildOrder::JointName {
        for c in &mut children {
            c.sort_by(|&a, &b| joints[a].name.as_bytes().cmp(joints[b].name.as_bytes()));
        }
    }

    // Depth-first, preorder: links, then bodies for the moving joints.
    let mut model = Model {
        name: robot.name.clone(),
        gravity: DEFAULT_GRAVITY,
        nv: 0,
        parents: vec![0],
        kinds: vec![Kind::Revolute],
        placements: vec![Se3::identity()],
        inertias: vec![Inertia::zero()],
        armature: vec![0.0],
        rotor_coupling: vec![0.0],
        subtree_end: vec![1],
        joints: Vec::new(),
        links: Vec::with_capacity(n_links),
    };
    let mut dfs_index = vec![usize::MAX; n_links];
    let mut stack = vec![roots[0]];
    while let Some(l) = stack.pop() {
        let (body, joint, placement, parent_joint_name) = match parent_of[l] {
            None => (0, None, Se3::identity(), None),
            Some(ji) => {
                let j = &joints[ji];
                let parent = &model.links[dfs_index[j.parent]];
                let x = parent.placement.mul(&j.origin);
                match j.kind {
                    None => (parent.body, parent.joint, x, Some(j.name.clone())),
                    Some(kind) => {
                        let r_a = axis_frame(&j.axis);
                        let b = model.parents.len();
                        model.parents.push(parent.body);
                        model.kinds.push(if kind.is_rotational() {
                            Kind::Revolute
                        } else {
                            Kind::Prismatic
                        });
                        model.placements.push(x.mul(&Se3::from_rotation(r_a)));
                        model.inertias.push(Inertia::zero());
                        model.armature.push(0.0);
                        model.rotor_coupling.push(0.0);
                        model.subtree_end.push(b + 1);
                        model.joints.push(Joint {
                            name: j.name.clone(),
                            kind,
                            axis: j.axis,
                            parent_link: dfs_index[j.parent],
                            child_link: model.links.len(),
                            limits: j.limits,
                            damping: j.damping,
                            friction: j.friction,
                            mimic: j.mimic.clone(),
                        });
                        (
                            b,
                            Some(b - 1),
                            Se3::from_rotation(r_a.transpose()),
                            Some(j.name.clone()),
                        )
                    }
                }
            }
        };
        dfs_index[l] = model.links.len();
        model.links.push(Link {
            name: robot.links[l].name.clone(),
            joint,
            parent_joint_name,
            placement,
            body,
            inertia: inertias[l],
            payload: Inertia::zero(),
        });
        for &ji in children[l].iter().rev() {
            stack.push(joints[ji].child);
        }
    }
    if model.links.len() < n_links {
        let unreached = (0..n_links)
            .find(|&l| dfs_index[l] == usize::MAX)
            .unwrap_or(0);
        let l = link_on_cycle(unreached, &parent_of, &joints);
        return Err(ModelError::Cycle {
            link: robot.links[l].name.clone(),
        });
    }
    let nb = model.parents.len();
    model.nv = nb - 1;
    model.subtree_end[0] = nb;
    for b in (1..nb).rev() {
        let p = model.parents[b];
        model.subtree_end[p] = model.subtree_end[p].max(model.subtree_end[b]);
    }
    for b in 0..nb {
        model.rebuild_body(b);
    }
    Ok(model)
}
