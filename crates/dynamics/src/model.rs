//! The robot: the kinematic tree, inertias, joint data and limits. Immutable during a
//! computation; the parameter overrides below change numbers, never sizes, so a
//! [`Data`](crate::Data) made for a model stays valid after an override.
//!
//! # Bodies and frames
//! Body 0 is the fixed base (the URDF root link and everything welded to it by fixed
//! joints); body `j + 1` is moved by joint `j`. Fixed joints are merged: the child link's
//! inertia is added to the body that carries it, and the link keeps its placement in that
//! body's frame, so the pose of every link can still be computed.
//!
//! Internally each body frame is the child link frame of its joint rotated so that its `z`
//! axis is the joint axis (`Se3` from [`Link::placement`] maps link frames into it). For
//! axes along `±x`, `±y`, `±z` that rotation is an exact permutation. Every joint is then a
//! rotation about, or a translation along, `z`, which keeps the inner loops short. The
//! per-body quantities in [`Data`](crate::Data) are expressed in these body frames.
//!
//! # Joint order
//! Joints are numbered depth-first from the root. With [`ChildOrder::JointName`] (the
//! default) the children of a link are visited in the byte order of their joint names,
//! which is the order urdfdom gives them and therefore the order of Pinocchio's
//! `buildModelFromUrdf`; [`ChildOrder::Document`] keeps the URDF document order. For a
//! serial chain both give the same order.
//!
//! # Mimic joints
//! Like Pinocchio's URDF parser by default, a `<mimic>` joint is an independent joint with
//! its own coordinate; the `<mimic>` element is kept in [`Joint::mimic`] for information.

use crate::spatial::{Inertia, Se3};
use crate::ModelError;
use nalgebra::{Matrix3, Vector3};

/// How a joint moves its child. `Continuous` is a revolute joint without position limits,
/// with one angle as its coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Continuous,
    Prismatic,
}

impl JointType {
    /// Revolute or continuous.
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointType::Prismatic)
    }
}

/// The body-frame motion of a joint: rotation about or translation along `z`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Revolute,
    Prismatic,
}

/// Joint limits from `<limit>`. Position limits of a continuous joint are infinite; URDF
/// 1.2 files that omit a limit get an infinite one (as urdf-rs reads them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

impl JointLimits {
    /// The range to draw random positions from: the limits, or [-π, π] where they are
    /// missing, infinite or empty (double_pendulum_simple says lower = upper = 0).
    pub fn sampling_range(&self) -> (f64, f64) {
        if self.lower.is_finite() && self.upper.is_finite() && self.upper > self.lower {
            (self.lower, self.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        }
    }
}

/// A `<mimic>` element, kept for information only (the joint is independent).
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// A moving joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    /// Unit axis in the child link frame (the URDF `<axis>`, normalised).
    pub axis: Vector3<f64>,
    /// Index into [`Model::links`] of the parent and child links.
    pub parent_link: usize,
    pub child_link: usize,
    pub limits: JointLimits,
    /// `<dynamics damping>` (N·m·s/rad or N·s/m); not used by the algorithms.
    pub damping: f64,
    /// `<dynamics friction>` (N·m or N); not used by the algorithms.
    pub friction: f64,
    pub mimic: Option<Mimic>,
}

/// A URDF link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// The moving joint whose body carries this link, `None` for the fixed base.
    pub joint: Option<usize>,
    /// The URDF joint (moving or fixed) whose child this link is; `None` for the root.
    pub parent_joint_name: Option<String>,
    /// Placement of the link frame in the frame of the body that carries it.
    pub placement: Se3,
    pub(crate) body: usize,
    /// The link's own inertia from `<inertial>` (or an override), in the link frame.
    pub(crate) inertia: Inertia,
    /// Payloads added to this link, in the link frame.
    pub(crate) payload: Inertia,
}

impl Link {
    /// The link's own inertia (URDF `<inertial>` or an override), in the link frame.
    pub fn inertia(&self) -> &Inertia {
        &self.inertia
    }

    /// The sum of the payloads added to the link, in the link frame.
    pub fn payload(&self) -> &Inertia {
        &self.payload
    }
}

/// Options of the URDF loader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UrdfOptions {
    pub child_order: ChildOrder,
}

/// The order in which the children of a link are numbered (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ChildOrder {
    /// By joint name, as urdfdom and Pinocchio do.
    #[default]
    JointName,
    /// In URDF document order.
    Document,
}

/// The robot model. See the module docs for frames and joint order.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) nv: usize,
    // Body-indexed (0 = base, j + 1 = moved by joint j).
    pub(crate) parents: Vec<usize>,
    pub(crate) kinds: Vec<Kind>,
    /// Placement of body `i` in its parent body at `q = 0` (Featherstone's `X_T`).
    pub(crate) placements: Vec<Se3>,
    pub(crate) inertias: Vec<Inertia>,
    pub(crate) armature: Vec<f64>,
    /// `k_r I_m` of a rotor on the parent body geared to this joint (0 if none).
    pub(crate) rotor_coupling: Vec<f64>,
    /// The bodies of the subtree of `i` are `i..subtree_end[i]`.
    pub(crate) subtree_end: Vec<usize>,
    pub(crate) joints: Vec<Joint>,
    /// Links in depth-first order.
    pub(crate) links: Vec<Link>,
}

/// Gravity along `-z`, of magnitude [`oaca_robot::GRAVITY`] (9.81 m/s²).
pub const DEFAULT_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -oaca_robot::GRAVITY);

impl Model {
    /// Loads a URDF document (see [`UrdfOptions`] for the defaults).
    pub fn from_urdf_str(xml: &str) -> Result<Model, ModelError> {
        crate::urdf::parse_str(xml, &UrdfOptions::default())
    }

    /// Loads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
        crate::urdf::parse_file(path.as_ref(), &UrdfOptions::default())
    }

    pub fn from_urdf_str_with(xml: &str, options: &UrdfOptions) -> Result<Model, ModelError> {
        crate::urdf::parse_str(xml, options)
    }

    pub fn from_urdf_file_with(
        path: impl AsRef<std::path::Path>,
        options: &UrdfOptions,
    ) -> Result<Model, ModelError> {
        crate::urdf::parse_file(path.as_ref(), options)
    }

    /// The `<robot name>`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of velocity coordinates (= moving joints).
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Number of position coordinates; equal to `nv` (a continuous joint has one angle).
    pub fn nq(&self) -> usize {
        self.nv
    }

    /// The moving joints, in coordinate order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// All links, in depth-first order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Names of the moving joints, in coordinate order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The index of a link, or [`ModelError::UnknownLink`].
    pub fn find_link(&self, name: &str) -> Result<usize, ModelError> {
        self.link_index(name)
            .ok_or_else(|| ModelError::UnknownLink(name.to_owned()))
    }

    /// The index of a moving joint, or [`ModelError::UnknownJoint`].
    pub fn find_joint(&self, name: &str) -> Result<usize, ModelError> {
        self.joint_index(name)
            .ok_or_else(|| ModelError::UnknownJoint(name.to_owned()))
    }

    /// The parent moving joint of joint `j` (`None` if `j` hangs from the base).
    pub fn parent_joint(&self, j: usize) -> Option<usize> {
        let p = self.parents[j + 1];
        (p > 0).then(|| p - 1)
    }

    /// The last link in depth-first order (the default tool link).
    pub fn last_link(&self) -> usize {
        self.links.len() - 1
    }

    /// Gravity in the base frame (default [`DEFAULT_GRAVITY`], `(0, 0, -9.81)`).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<(), ModelError> {
        finite3("gravity", "vector", &gravity)?;
        self.gravity = gravity;
        Ok(())
    }

    /// The merged inertia of the body moved by joint `j`, in its internal body frame.
    pub fn body_inertia(&self, j: usize) -> Inertia {
        self.inertias[j + 1]
    }

    /// Total mass of the moving bodies (the base is not counted).
    pub fn total_mass(&self) -> f64 {
        self.inertias[1..].iter().map(|i| i.mass).sum()
    }

    /// The armature of joint `j`: the reflected rotor inertia `k_r² I_m`.
    pub fn armature(&self, j: usize) -> f64 {
        self.armature[j + 1]
    }

    /// Sets the armature of joint `j` (added to `B_jj`, and used by ABA).
    pub fn set_armature(&mut self, j: usize, armature: f64) -> Result<(), ModelError> {
        self.check_joint(j)?;
        non_negative(&self.joints[j].name, "armature", armature)?;
        self.armature[j + 1] = armature;
        Ok(())
    }

    /// `k_r I_m` of the rotor geared to joint `j` (0 when none is set).
    pub fn rotor_coupling(&self, j: usize) -> f64 {
        self.rotor_coupling[j + 1]
    }

    /// Models the motor of joint `j` exactly: a rotor of axial inertia `inertia` (`I_m`)
    /// spinning at `gear_ratio` (`k_r`) times the joint rate about an axis parallel to the
    /// joint axis, mounted on the parent body. Sets the armature to `k_r² I_m` and adds
    /// the gyroscopic coupling `k_r I_m (z_j · ω_parent)` to the kinetic energy, which gives
    /// `B_ij += k_r I_m (z_i · z_j)` for every revolute ancestor `i` (Siciliano eq. 7.82's
    /// `k_r2 I_m2` term) and the matching velocity terms.
    ///
    /// As with armature alone, the rotor's mass and its inertia as a rigid part of the
    /// parent body must be in the parent link's URDF `<inertial>` (or added as a payload).
    /// `set_rotor(j, 0, 0)` removes the rotor and the armature.
    pub fn set_rotor(&mut self, j: usize, inertia: f64, gear_ratio: f64) -> Result<(), ModelError> {
        self.check_joint(j)?;
        let name = self.joints[j].name.clone();
        non_negative(&name, "rotor inertia", inertia)?;
        if !gear_ratio.is_finite() {
            return Err(not_finite(
                &joint_element(&name),
                "rotor gear ratio",
                gear_ratio,
            ));
        }
        self.armature[j + 1] = gear_ratio * gear_ratio * inertia;
        self.rotor_coupling[j + 1] = gear_ratio * inertia;
        Ok(())
    }

    /// The link's own inertia (in its frame), without payloads.
    pub fn link_inertia(&self, link: &str) -> Result<Inertia, ModelError> {
        Ok(self.links[self.find_link(link)?].inertia)
    }

    /// Replaces a link's inertia (in the link frame). Checked like a URDF `<inertial>`.
    pub fn set_link_inertia(&mut self, link: &str, inertia: Inertia) -> Result<(), ModelError> {
        let l = self.find_link(link)?;
        validate_inertia(
            link,
            inertia.mass,
            &inertia.com(),
            &inertia.inertia_about_com(),
        )?;
        self.links[l].inertia = inertia;
        self.rebuild_body(self.links[l].body);
        Ok(())
    }

    /// Sets a link's mass, keeping its centre of mass and its inertia about it.
    pub fn set_link_mass(&mut self, link: &str, mass: f64) -> Result<(), ModelError> {
        let i = self.link_inertia(link)?;
        self.set_link_inertia(link, Inertia::new(mass, i.com(), i.inertia_about_com()))
    }

    /// Scales a link's mass and its rotational inertia by `factor` (same shape, denser),
    /// keeping its centre of mass.
    pub fn scale_link_mass(&mut self, link: &str, factor: f64) -> Result<(), ModelError> {
        let i = self.link_inertia(link)?;
        let s = factor;
        self.set_link_inertia(
            link,
            Inertia::new(i.mass * s, i.com(), i.inertia_about_com() * s),
        )
    }

    /// Moves a link's centre of mass (link frame), keeping its mass and its inertia about
    /// the centre of mass.
    pub fn set_link_com(&mut self, link: &str, com: Vector3<f64>) -> Result<(), ModelError> {
        let i = self.link_inertia(link)?;
        finite3(&link_element(link), "centre of mass", &com)?;
        self.set_link_inertia(link, Inertia::new(i.mass, com, i.inertia_about_com()))
    }

    /// Sets a link's rotational inertia about its centre of mass (link-frame axes).
    pub fn set_link_rotational_inertia(
        &mut self,
        link: &str,
        inertia_com: Matrix3<f64>,
    ) -> Result<(), ModelError> {
        let i = self.link_inertia(link)?;
        let asym = (inertia_com - inertia_com.transpose()).abs().max();
        if asym.is_nan() || asym > 1e-12 * inertia_com.abs().max().max(1.0) {
            return Err(ModelError::InvalidInertia {
                link: link.to_owned(),
                reason: "is not symmetric".to_owned(),
            });
        }
        let sym = (inertia_com + inertia_com.transpose()) * 0.5;
        self.set_link_inertia(link, Inertia::new(i.mass, i.com(), sym))
    }

    /// Adds a payload to a link: `Inertia::point_mass(m, offset)` for a point mass, or
    /// `Inertia::new(m, offset, inertia_about_com)`, all in the link frame.
    pub fn add_payload(&mut self, link: &str, payload: Inertia) -> Result<(), ModelError> {
        let l = self.find_link(link)?;
        validate_inertia(
            link,
            payload.mass,
            &payload.com(),
            &payload.inertia_about_com(),
        )?;
        self.links[l].payload += payload;
        self.rebuild_body(self.links[l].body);
        Ok(())
    }

    /// Removes every payload of a link.
    pub fn clear_payload(&mut self, link: &str) -> Result<(), ModelError> {
        let l = self.find_link(link)?;
        self.links[l].payload = Inertia::zero();
        self.rebuild_body(self.links[l].body);
        Ok(())
    }

    fn check_joint(&self, j: usize) -> Result<(), ModelError> {
        if j < self.nv {
            Ok(())
        } else {
            Err(ModelError::JointIndex {
                index: j,
                nv: self.nv,
            })
        }
    }

    /// Recomputes the merged inertia of body `b` from its links.
    pub(crate) fn rebuild_body(&mut self, b: usize) {
        let mut sum = Inertia::zero();
        for l in self.links.iter().filter(|l| l.body == b) {
            sum += (l.inertia + l.payload).transformed(&l.placement);
        }
        self.inertias[b] = sum;
    }
}

pub(crate) fn joint_element(name: &str) -> String {
    format!("joint \"{name}\"")
}

pub(crate) fn link_element(name: &str) -> String {
    format!("link \"{name}\"")
}

pub(crate) fn not_finite(element: &str, field: &str, value: f64) -> ModelError {
    ModelError::NotFinite {
        element: element.to_owned(),
        field: field.to_owned(),
        value,
    }
}

pub(crate) fn finite3(element: &str, field: &str, v: &Vector3<f64>) -> Result<(), ModelError> {
    for (k, c) in ["x", "y", "z"].iter().zip(v.iter()) {
        if !c.is_finite() {
            return Err(not_finite(element, &format!("{field} {k}"), *c));
        }
    }
    Ok(())
}

fn non_negative(joint: &str, field: &str, value: f64) -> Result<(), ModelError> {
    if !value.is_finite() {
        return Err(not_finite(&joint_element(joint), field, value));
    }
    if value < 0.0 {
        return Err(ModelError::InvalidValue {
            element: joint_element(joint),
            reason: format!("{field} {value} is negative"),
        });
    }
    Ok(())
}

/// Checks mass, centre of mass and rotational inertia about the centre of mass: all
/// finite, mass ≥ 0, inertia symmetric positive semi-definite with principal moments
/// obeying the triangle inequality (`I1 + I2 ≥ I3`), up to a relative 1e-9.
pub(crate) fn validate_inertia(
    link: &str,
    mass: f64,
    com: &Vector3<f64>,
    inertia_com: &Matrix3<f64>,
) -> Result<(), ModelError> {
    let element = link_element(link);
    if !mass.is_finite() {
        return Err(not_finite(&element, "mass", mass));
    }
    if mass < 0.0 {
        return Err(ModelError::NegativeMass {
            link: link.to_owned(),
            mass,
        });
    }
    finite3(&element, "centre of mass", com)?;
    // The spatial inertia holds m c and m |c|²: they must not overflow either.
    let moment = mass * com.amax() * com.amax();
    if !moment.is_finite() {
        return Err(not_finite(
            &element,
            "mass times centre of mass squared",
            moment,
        ));
    }
    for (k, v) in inertia_com.iter().enumerate() {
        if !v.is_finite() {
            return Err(not_finite(
                &element,
                &format!("inertia entry ({}, {})", k % 3, k / 3),
                *v,
            ));
        }
    }
    // Scaled to its largest entry first, so that entries near f64::MAX do not overflow
    // the eigenvalue computation into a false pass.
    let largest = inertia_com.amax();
    let unit = if largest > 0.0 { largest } else { 1.0 };
    let mut ev: Vec<f64> = (inertia_com / unit)
        .symmetric_eigenvalues()
        .iter()
        .map(|e| e * unit)
        .collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    let scale = ev.iter().map(|e| e.abs()).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    let invalid = |reason: String| ModelError::InvalidInertia {
        link: link.to_owned(),
        reason,
    };
    if ev[0] < -tol {
        return Err(invalid(format!(
            "is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
            ev[0], ev[1], ev[2]
        )));
    }
    if ev[0] + ev[1] < ev[2] - tol {
        return Err(invalid(format!(
            "violates the triangle inequality (principal moments {:.6e} + {:.6e} < {:.6e})",
            ev[0], ev[1], ev[2]
        )));
    }
    Ok(())
}
