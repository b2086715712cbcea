//! What a controller is built from: [`ControllerParams`], checked once, and its typed
//! errors. A [`ParamsError`] names its [`Field`] (and the entry of a list), so that each
//! caller words it in its own terms: a config as a TOML key, Python as a keyword, the C ABI
//! as a status.

use crate::cycle::Space;
use crate::limits::Limits;
use crate::value::{non_negative, positive, positive_or_infinite, ValueError};
use oaca_control::{Oaca, OacaParams, Param, ParamError, MAX_ALPHA_PERIOD};

/// Which controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize, serde::Serialize),
    serde(rename_all = "kebab-case")
)]
pub enum Kind {
    /// Computed torque driven by OACA.
    Oaca,
    /// Computed torque driven by the critically damped PD, no overshoot logic.
    Pd,
    /// Independent-joint PD with gravity compensation.
    IjPd,
    /// Independent-joint PID with gravity compensation and anti-windup.
    IjPid,
}

impl Kind {
    pub const ALL: [Kind; 4] = [Self::Oaca, Self::Pd, Self::IjPd, Self::IjPid];

    pub fn name(self) -> &'static str {
        match self {
            Self::Oaca => "oaca",
            Self::Pd => "pd",
            Self::IjPd => "ij-pd",
            Self::IjPid => "ij-pid",
        }
    }

    /// What the controller is, in one phrase, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Oaca => "computed torque (exact model) driven by OACA",
            Self::Pd => "computed torque (exact model) driven by the critically damped PD, same α, no overshoot logic",
            Self::IjPd => "independent-joint PD + gravity compensation, kp = b_ii α²/4, kd = b_ii α",
            Self::IjPid => "independent-joint PID + gravity compensation, triple pole at -α/2 via b_ii, anti-windup",
        }
    }

    /// Computed torque on the robot's model (OACA, PD), rather than independent joints.
    pub fn is_model_based(self) -> bool {
        matches!(self, Self::Oaca | Self::Pd)
    }
}

impl std::str::FromStr for Kind {
    type Err = UnknownName;

    /// A kind by its [`name`](Kind::name).
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        let names = Kind::ALL.map(Kind::name);
        Kind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| UnknownName::new(name, &names))
    }
}

/// A name that is none of the ones known, worded as serde words an unknown variant.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown variant `{name}`, expected one of {known}")]
pub struct UnknownName {
    pub name: String,
    known: String,
}

impl UnknownName {
    pub(crate) fn new(name: &str, known: &[&str]) -> Self {
        let known: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
        Self {
            name: name.to_string(),
            known: known.join(", "),
        }
    }
}

/// A parameter of [`ControllerParams`]: what a [`ParamsError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    Kind,
    Space,
    Alpha,
    Period,
    AccelBound,
    PositionTolerance,
    Margin,
    Disturbance,
    PlanFloor,
    Damping,
    /// The joint posture the controller is built around.
    Posture,
    TorqueLimit,
    PositionLimit,
    VelocityLimit,
}

impl Field {
    /// The parameter's name, as [`ControllerParams`]' setters spell it.
    pub fn name(self) -> &'static str {
        match self {
            Field::Kind => "kind",
            Field::Space => "space",
            Field::Alpha => "alpha",
            Field::Period => "period",
            Field::AccelBound => "accel_bound",
            Field::PositionTolerance => "position_tolerance",
            Field::Margin => "margin",
            Field::Disturbance => "disturbance",
            Field::PlanFloor => "plan_floor",
            Field::Damping => "damping",
            Field::Posture => "posture",
            Field::TorqueLimit => "limits.torque",
            Field::PositionLimit => "limits.position",
            Field::VelocityLimit => "limits.velocity",
        }
    }

    /// The field of a law's parameter.
    fn of(param: Param) -> Field {
        match param {
            Param::Alpha => Field::Alpha,
            Param::Period => Field::Period,
            Param::AccelBound => Field::AccelBound,
            Param::PositionTolerance => Field::PositionTolerance,
            Param::Margin => Field::Margin,
            Param::Disturbance => Field::Disturbance,
            Param::Position => Field::PositionLimit,
            Param::Velocity => Field::VelocityLimit,
        }
    }
}

/// How many values a list needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    Exactly(usize),
    /// One for every axis, or one per axis.
    OneOr(usize),
    /// One per joint of a robot of this many.
    PerJoint(usize),
}

impl std::fmt::Display for Count {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Count::Exactly(n) => write!(f, "{n} values"),
            Count::OneOr(n) => write!(f, "1 or {n} values"),
            Count::PerJoint(n) => write!(f, "{n} values, one per joint"),
        }
    }
}

/// What is wrong with a field. The message completes "`<field>`: ...".
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error(transparent)]
    Value(#[from] ValueError),
    #[error("needs {expected}, got {got}")]
    Length { expected: Count, got: usize },
    #[error("applies to {0} only")]
    AppliesTo(&'static str),
    #[error("α h = {alpha_period} must be at most {MAX_ALPHA_PERIOD}, the range of OACA's guarantee (docs/guarantee.md §8)")]
    OacaRange { alpha_period: f64 },
    #[error("α h = {alpha_period} must be below 2, or the sampled PD loop is unstable (docs/paper.md §5)")]
    UnstablePd { alpha_period: f64 },
    /// The law's own rule, as it words it.
    #[error("{}", .0.reason)]
    Law(ParamError),
    #[error("{0} is an independent-joint controller: it needs space = \"joint\"")]
    JointSpaceOnly(&'static str),
    #[error("{why} needs the joint posture it is built around ({dof} values)")]
    PostureNeeded { why: &'static str, dof: usize },
    #[error("task space of dimension {0} is not supported")]
    TaskDimension(usize),
    #[error("task space needs at least {task} joints, the robot has {dof}")]
    TooFewJoints { task: usize, dof: usize },
    #[error("OACA is built for a period of {law:e} s, the controller for {controller:e} s")]
    PeriodMismatch { law: f64, controller: f64 },
    #[error("needs lower < upper, got [{lower}, {upper}]")]
    EmptyRange { lower: f64, upper: f64 },
    #[error("torque limits must be given for every joint or for none")]
    PartialTorqueLimits,
    #[error("the position range [{lower}, {upper}] is narrower than the {reserve:e} OACA keeps inside it")]
    NarrowRange {
        lower: f64,
        upper: f64,
        reserve: f64,
    },
    #[error("the posture gives joint {joint} no inertia, so no gain can be tuned from alpha")]
    NoInertia { joint: usize },
    #[error("joint {joint}: alpha = {alpha:e} gives no usable gain (kp = {kp:e})")]
    Gain { joint: usize, alpha: f64, kp: f64 },
}

/// A parameter a controller cannot be built with: nothing was built.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamsError {
    pub field: Field,
    /// The entry of a list (an axis, a joint) the problem is at, if it is at one.
    pub index: Option<usize>,
    pub problem: Problem,
}

impl ParamsError {
    pub fn new(field: Field, problem: impl Into<Problem>) -> Self {
        Self {
            field,
            index: None,
            problem: problem.into(),
        }
    }

    /// The problem at entry `index` of the field's list.
    pub fn at(field: Field, index: usize, problem: impl Into<Problem>) -> Self {
        Self {
            index: Some(index),
            ..Self::new(field, problem)
        }
    }

    /// A law's parameter error, on its field.
    pub fn law(e: ParamError) -> Self {
        Self::new(Field::of(e.param), Problem::Law(e))
    }
}

impl std::fmt::Display for ParamsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.field.name())?;
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        write!(f, ": {}", self.problem)
    }
}

impl std::error::Error for ParamsError {}

/// Everything a controller is built from, set with the builder's methods and checked
/// once by [`ControllerParams::validate`] (what needs no robot) and
/// [`build`](ControllerParams::build) (the rest, against the robot).
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerParams {
    pub kind: Kind,
    pub space: Space,
    /// The critically damped gain α (1/s).
    pub alpha: f64,
    /// The control period `h` (s) each torque is held over.
    pub period: f64,
    /// OACA only: the bound on `|ë|`, one for every axis or one per axis; `None` for none.
    pub accel_bound: Option<Vec<f64>>,
    /// OACA's arrival box (axis units): within it, and with `|ė| ≤ α` times it, the axis
    /// counts as arrived and PD applies.
    pub position_tolerance: f64,
    /// OACA only: the share of the braking bound held back (0 to 0.5,
    /// `docs/guarantee.md` §11).
    pub margin: f64,
    /// OACA only: the bound δ on the error acceleration that reaches an axis besides the
    /// command (axis units/s², one for every axis or one per axis); stops are planned for it
    /// and end in a band around the target (`docs/guarantee.md` §12). `None` for 0.
    pub disturbance: Option<Vec<f64>>,
    /// Joint-space OACA only: plan each joint's stop for the arm's floor too, the drift of
    /// its acceleration within a period (`docs/guarantee.md` §10.1). Two forward dynamics
    /// more per period.
    pub plan_floor: bool,
    /// Task space: damping λ of the pseudo-inverse `Jᵀ(J Jᵀ + λ² I)⁻¹`; `None` for 0 on a
    /// square Jacobian and [`REDUNDANT_DAMPING`] on a redundant arm.
    pub damping: Option<f64>,
    /// The robot's limits. OACA keeps them itself; PD, like an industrial drive, leaves them
    /// to the plant's clipping; the independent-joint baselines bound their output by the
    /// torque limits. `None`: no limits.
    pub limits: Option<Limits>,
    /// The joint posture the independent-joint baselines are tuned at, and that a redundant
    /// arm's task-space null space pulls towards. Needed by those two, ignored by the rest.
    pub posture: Option<Vec<f64>>,
}

/// A value of each of `axes` axes: one widened to all, none as `default`.
fn per_axis(
    field: Field,
    values: &Option<Vec<f64>>,
    default: f64,
    axes: usize,
) -> Result<Vec<f64>, ParamsError> {
    match values.as_deref() {
        None => Ok(vec![default; axes]),
        Some([v]) => Ok(vec![*v; axes]),
        Some(v) if v.len() == axes => Ok(v.to_vec()),
        Some(v) => Err(ParamsError::new(
            field,
            Problem::Length {
                expected: Count::OneOr(axes),
                got: v.len(),
            },
        )),
    }
}

/// Damping of the task-space pseudo-inverse for a redundant arm, unless set.
pub const REDUNDANT_DAMPING: f64 = 1e-3;

impl ControllerParams {
    /// `kind` with gain `alpha` at the control period `period`, in joint space, with no
    /// bound, OACA's default arrival box of 1e-6, no margin and no limits.
    pub fn new(kind: Kind, alpha: f64, period: f64) -> Self {
        Self {
            kind,
            space: Space::Joint,
            alpha,
            period,
            accel_bound: None,
            position_tolerance: 1e-6,
            margin: 0.0,
            disturbance: None,
            plan_floor: false,
            damping: None,
            limits: None,
            posture: None,
        }
    }

    pub fn space(mut self, space: Space) -> Self {
        self.space = space;
        self
    }

    /// One bound for every axis, or one per axis.
    pub fn accel_bound(mut self, bound: Vec<f64>) -> Self {
        self.accel_bound = Some(bound);
        self
    }

    pub fn position_tolerance(mut self, tolerance: f64) -> Self {
        self.position_tolerance = tolerance;
        self
    }

    pub fn margin(mut self, margin: f64) -> Self {
        self.margin = margin;
        self
    }

    /// One disturbance bound for every axis, or one per axis.
    pub fn disturbance(mut self, disturbance: Vec<f64>) -> Self {
        self.disturbance = Some(disturbance);
        self
    }

    pub fn plan_floor(mut self, plan: bool) -> Self {
        self.plan_floor = plan;
        self
    }

    pub fn damping(mut self, damping: Option<f64>) -> Self {
        self.damping = damping;
        self
    }

    pub fn limits(mut self, limits: Option<Limits>) -> Self {
        self.limits = limits;
        self
    }

    pub fn posture(mut self, posture: Option<Vec<f64>>) -> Self {
        self.posture = posture;
        self
    }

    /// Checks every value that does not depend on the robot; the first problem found is
    /// returned. [`build`](Self::build) does it first.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let oaca = self.kind == Kind::Oaca;
        positive(self.period).map_err(|e| ParamsError::new(Field::Period, e))?;
        positive(self.alpha).map_err(|e| ParamsError::new(Field::Alpha, e))?;
        let alpha_period = self.alpha * self.period;
        if oaca && alpha_period > MAX_ALPHA_PERIOD {
            return Err(ParamsError::new(
                Field::Alpha,
                Problem::OacaRange { alpha_period },
            ));
        }
        if !oaca && alpha_period >= 2.0 {
            return Err(ParamsError::new(
                Field::Alpha,
                Problem::UnstablePd { alpha_period },
            ));
        }
        if let Some(bounds) = &self.accel_bound {
            if !oaca {
                return Err(ParamsError::new(
                    Field::AccelBound,
                    Problem::AppliesTo("OACA"),
                ));
            }
            for (i, &v) in bounds.iter().enumerate() {
                positive_or_infinite(v).map_err(|e| ParamsError::at(Field::AccelBound, i, e))?;
            }
        }
        non_negative(self.position_tolerance)
            .map_err(|e| ParamsError::new(Field::PositionTolerance, e))?;
        if self.margin != 0.0 {
            if !oaca {
                return Err(ParamsError::new(Field::Margin, Problem::AppliesTo("OACA")));
            }
            self.axis_law(f64::INFINITY, 0.0)
                .build()
                .map_err(ParamsError::law)?;
        }
        if let Some(disturbances) = &self.disturbance {
            if !oaca {
                return Err(ParamsError::new(
                    Field::Disturbance,
                    Problem::AppliesTo("OACA"),
                ));
            }
            for (i, &v) in disturbances.iter().enumerate() {
                non_negative(v).map_err(|e| ParamsError::at(Field::Disturbance, i, e))?;
            }
        }
        if self.plan_floor && !(oaca && self.space == Space::Joint) {
            return Err(ParamsError::new(
                Field::PlanFloor,
                Problem::AppliesTo("joint-space OACA"),
            ));
        }
        if let Some(d) = self.damping {
            non_negative(d).map_err(|e| ParamsError::new(Field::Damping, e))?;
            if self.space != Space::Task {
                return Err(ParamsError::new(
                    Field::Damping,
                    Problem::AppliesTo("task space"),
                ));
            }
        }
        if !self.kind.is_model_based() && self.space == Space::Task {
            return Err(ParamsError::new(
                Field::Space,
                Problem::JointSpaceOnly(self.kind.name()),
            ));
        }
        Ok(())
    }

    /// The parameters of OACA on one axis whose bound is `accel_bound` and disturbance
    /// bound `disturbance`.
    pub fn axis_law(&self, accel_bound: f64, disturbance: f64) -> OacaParams {
        OacaParams {
            accel_bound,
            position_tolerance: self.position_tolerance,
            margin: self.margin,
            disturbance,
            ..OacaParams::new(self.alpha, self.period)
        }
    }

    /// OACA's law on each of `axes` axes, from the bound and disturbance of each; a law's
    /// error names the axis where the values are given per axis.
    pub(crate) fn axis_laws(&self, axes: usize) -> Result<Vec<Oaca>, ParamsError> {
        let bounds = per_axis(Field::AccelBound, &self.accel_bound, f64::INFINITY, axes)?;
        let disturbances = per_axis(Field::Disturbance, &self.disturbance, 0.0, axes)?;
        let listed = |list: &Option<Vec<f64>>| list.as_ref().is_some_and(|l| l.len() > 1);
        let per_axis_error = listed(&self.accel_bound) || listed(&self.disturbance);
        (0..axes)
            .map(|i| {
                self.axis_law(bounds[i], disturbances[i])
                    .build()
                    .map_err(|e| ParamsError {
                        index: per_axis_error.then_some(i),
                        ..ParamsError::law(e)
                    })
            })
            .collect()
    }

    /// Whether the controller needs [`posture`](Self::posture) for a robot of `dof` joints
    /// whose space has `axes` axes, and why.
    pub fn needs_posture(&self, dof: usize, axes: usize) -> Option<&'static str> {
        if !self.kind.is_model_based() {
            Some("an independent-joint controller")
        } else if self.space == Space::Task && dof > axes {
            Some("task-space control of a redundant arm")
        } else {
            None
        }
    }
}
