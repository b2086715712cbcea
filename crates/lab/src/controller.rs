//! A config's controller: `period`, `[controller]` and `[limits]` as the controller's
//! parameters ([`ControllerParams`]), whose errors come back at their config keys.

use crate::config::{ControllerConfig, LimitsConfig};
use crate::error::ConfigError;
use crate::reference::space_dim;
use crate::robot::LoadedRobot;
use oaca_controller::{Controller, ControllerParams, Limits};

/// A controller alone, for a loop the caller runs (an external simulator or a robot): the
/// `period`, `[controller]` and `[limits]` of a config, checked as a config's are.
#[derive(Clone, Debug, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    pub period: f64,
    pub controller: ControllerConfig,
    /// Unset entries take the URDF's values, as in a config.
    #[serde(default)]
    pub limits: LimitsConfig,
}

impl ControllerSpec {
    /// Parses the table of a config's keys; an error names the key.
    pub fn from_table(table: toml::Table) -> Result<Self, ConfigError> {
        crate::parse::parse_table(table)
    }

    /// The controller's parameters for `arm`, with its limits resolved and `posture` (the
    /// joint posture the independent-joint baselines are tuned at and a redundant arm's
    /// task-space null space pulls towards; the others ignore it).
    pub fn params(
        &self,
        arm: &LoadedRobot,
        posture: Option<&[f64]>,
    ) -> Result<ControllerParams, ConfigError> {
        let limits = limits(arm, &self.limits)?;
        Ok(self
            .controller
            .params(self.period)
            .limits(Some(limits))
            .posture(posture.map(<[f64]>::to_vec)))
    }

    /// The controller for `arm`, built around `posture` ([`params`](Self::params)).
    pub fn build(
        &self,
        arm: &LoadedRobot,
        posture: Option<&[f64]>,
    ) -> Result<Box<dyn Controller>, ConfigError> {
        Ok(self.params(arm, posture)?.build(arm.model())?)
    }
}

/// The limits `l` names for `arm`, checked as a config's are and URDF values filled in.
pub fn limits(arm: &LoadedRobot, l: &LimitsConfig) -> Result<Limits, ConfigError> {
    l.validate(matches!(arm, LoadedRobot::Urdf(_)))?;
    l.check_sizes(arm.model().dof())?;
    arm.limits(l)
}

/// The posture the controller `params` describes needs for `arm`, and which of the two a
/// run has it is: the reference at t = 0 (`tuning`, where the independent-joint baselines
/// are tuned), or the start `q0` (where a redundant arm's null space pulls).
pub fn posture_for(
    params: &ControllerParams,
    arm: &LoadedRobot,
    tuning: &[f64],
    start: &[f64],
) -> Option<Vec<f64>> {
    let model = arm.model();
    let axes = space_dim(params.space, model.as_ref());
    params.needs_posture(model.dof(), axes)?;
    Some(if params.kind.is_model_based() {
        start.to_vec()
    } else {
        tuning.to_vec()
    })
}
