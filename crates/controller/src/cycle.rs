//! The cycle API shared by every controller: [`Controller::update`] takes one period's
//! [`Input`] and fills an [`Output`] allocated once, and every problem is a typed error.

use oaca_control::Law;

/// The space the controller's errors live in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize, serde::Serialize),
    serde(rename_all = "kebab-case")
)]
pub enum Space {
    /// One axis per joint.
    #[default]
    Joint,
    /// One axis per coordinate of the tool point (x, y for the planar arm; x, y, z).
    Task,
}

impl Space {
    pub fn name(self) -> &'static str {
        match self {
            Space::Joint => "joint",
            Space::Task => "task",
        }
    }
}

impl std::str::FromStr for Space {
    type Err = crate::params::UnknownName;

    /// A space by its [`name`](Space::name).
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        [Space::Joint, Space::Task]
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| crate::params::UnknownName::new(name, &["joint", "task"]))
    }
}

/// What a controller reads each period: the measured joint state and the reference in the
/// controller's space.
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// Joint positions and velocities at the sample, one per joint.
    pub q: &'a [f64],
    pub dq: &'a [f64],
    /// The reference's position and velocity at the sample, one per axis.
    pub ref_pos: &'a [f64],
    pub ref_vel: &'a [f64],
    /// The feedforward acceleration to hold over the coming period: the reference's
    /// acceleration at mid-period. The sample's own would lag a curving reference by half a
    /// period, which a held torque turns into a tracking floor (1.4e-5 rad on the article's
    /// circle at α = 4, against 0 with the mid-period value).
    pub ref_acc: &'a [f64],
}

/// What a controller writes each period. Allocated once, reused every cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Joint torques to hold over the coming period.
    pub tau: Vec<f64>,
    /// The law applied on each axis of the controller's space.
    pub laws: Vec<Law>,
}

impl Output {
    /// The output of `controller`, sized for it.
    pub fn for_controller(controller: &(impl Controller + ?Sized)) -> Self {
        Self {
            tau: vec![0.0; controller.dof()],
            laws: vec![Law::Pd; controller.axes()],
        }
    }

    /// One torque per joint and one law per axis, as `dof` joints and `axes` axes need.
    pub fn check(&self, dof: usize, axes: usize) -> Result<(), ControlError> {
        Signal::TorqueOutput.check_length(self.tau.len(), dof)?;
        Signal::LawOutput.check_length(self.laws.len(), axes)
    }
}

/// The arrays of one cycle, by what they carry: what a [`ControlError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    JointPosition,
    JointVelocity,
    ReferencePosition,
    ReferenceVelocity,
    ReferenceAcceleration,
    TorqueOutput,
    LawOutput,
    /// The torque the controller computed.
    Torque,
}

impl Signal {
    /// The inputs, in the order [`Controller::validate`] checks them.
    pub const INPUTS: [Signal; 5] = [
        Signal::JointPosition,
        Signal::JointVelocity,
        Signal::ReferencePosition,
        Signal::ReferenceVelocity,
        Signal::ReferenceAcceleration,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Signal::JointPosition => "joint position",
            Signal::JointVelocity => "joint velocity",
            Signal::ReferencePosition => "reference position",
            Signal::ReferenceVelocity => "reference velocity",
            Signal::ReferenceAcceleration => "reference acceleration",
            Signal::TorqueOutput => "torque output",
            Signal::LawOutput => "law output",
            Signal::Torque => "computed torque",
        }
    }

    /// The input this signal is, in `input`.
    fn of<'a>(self, input: &Input<'a>) -> &'a [f64] {
        match self {
            Signal::JointPosition => input.q,
            Signal::JointVelocity => input.dq,
            Signal::ReferencePosition => input.ref_pos,
            Signal::ReferenceVelocity => input.ref_vel,
            _ => input.ref_acc,
        }
    }

    fn check_length(self, got: usize, expected: usize) -> Result<(), ControlError> {
        if got == expected {
            Ok(())
        } else {
            Err(ControlError::Length {
                signal: self,
                expected,
                got,
            })
        }
    }

    /// Every value finite, or the error that says this signal is not.
    pub fn check_finite(self, values: &[f64]) -> Result<(), ControlError> {
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ControlError::NonFinite { signal: self })
        }
    }
}

impl std::fmt::Display for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a controller could not produce a torque this period. The output is then unspecified.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("the {signal} has {got} values, the controller needs {expected}")]
    Length {
        signal: Signal,
        expected: usize,
        got: usize,
    },
    #[error("the {signal} is not finite")]
    NonFinite { signal: Signal },
    #[error("the tool Jacobian is singular (det(J Jᵀ) = {det:e})")]
    SingularJacobian { det: f64 },
}

/// One controller: called once per control period `h`, the period it was built for.
pub trait Controller: Send {
    /// A short name for reports (`oaca`, `pd`, ...).
    fn name(&self) -> &str;

    fn space(&self) -> Space;

    /// Number of joints of the robot it drives.
    fn dof(&self) -> usize;

    /// Number of axes in the controller's space.
    fn axes(&self) -> usize;

    /// The control period `h` (s) the torque is held over.
    fn period(&self) -> f64;

    /// Checks that `input` and `output` fit this controller and that the input is finite.
    /// [`update`](Self::update) calls it first; it allocates nothing.
    fn validate(&self, input: &Input, output: &Output) -> Result<(), ControlError> {
        let (dof, axes) = (self.dof(), self.axes());
        for signal in Signal::INPUTS {
            let expected = match signal {
                Signal::JointPosition | Signal::JointVelocity => dof,
                _ => axes,
            };
            signal.check_length(signal.of(input).len(), expected)?;
        }
        output.check(dof, axes)?;
        for signal in Signal::INPUTS {
            signal.check_finite(signal.of(input))?;
        }
        Ok(())
    }

    /// From one period's input, the torque to hold over the period and the law per axis.
    fn update(&mut self, input: &Input, output: &mut Output) -> Result<(), ControlError>;

    /// Forgets every period so far: the controller is as built (OACA's axes remember the
    /// last period, a PID its integral).
    fn reset(&mut self);
}
