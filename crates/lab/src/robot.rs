//! The robot a config names: the paper's two-link arm or a URDF robot, loaded once. The
//! controller's model, the plant and the limits are made from it.

use crate::config::{LimitSource, LimitsConfig, PlantConfig, RobotConfig};
use crate::error::ConfigError;
use nalgebra::Vector3;
use oaca_controller::Limits;
use oaca_dynamics::{Inertia, JointLimits, Model, ModelError, UrdfRobot};
use oaca_robot::{Robot, TwoLinkArm, TwoLinkParams};

/// A loaded robot, before its copies for controller and plant are made.
#[derive(Clone, Debug)]
pub enum LoadedRobot {
    TwoLink(TwoLinkParams),
    Urdf(Box<UrdfRobot>),
}

/// Robots already loaded, by their `[robot]`: the runs of a sweep share a few robots, and
/// parsing a URDF costs as much as many periods. Shared by threads.
#[derive(Debug, Default)]
pub struct RobotCache(std::sync::Mutex<Vec<(RobotConfig, LoadedRobot)>>);

impl RobotCache {
    /// The most robots kept (a sweep that draws a robot key at random keeps the first).
    const MAX: usize = 16;

    /// [`LoadedRobot::load`], once per distinct `[robot]`.
    pub fn load(&self, r: &RobotConfig) -> Result<LoadedRobot, ConfigError> {
        let known = |arms: &[(RobotConfig, LoadedRobot)]| {
            arms.iter().find(|(c, _)| c == r).map(|(_, a)| a.clone())
        };
        if let Some(arm) = known(&self.0.lock().expect("arms")) {
            return Ok(arm);
        }
        // Loaded unlocked: other threads go on meanwhile.
        let arm = LoadedRobot::load(r)?;
        let mut arms = self.0.lock().expect("arms");
        if arms.len() < Self::MAX && known(&arms).is_none() {
            arms.push((r.clone(), arm.clone()));
        }
        Ok(arm)
    }
}

impl LoadedRobot {
    /// Loads `[robot]`; errors name `robot.urdf`, `robot.gravity` or `robot.tool`.
    pub fn load(r: &RobotConfig) -> Result<Self, ConfigError> {
        let Some(path) = &r.urdf else {
            let mut p = TwoLinkParams::default();
            if let Some(g) = &r.gravity {
                if g[0] != 0.0 || g[2] != 0.0 || g[1] > 0.0 {
                    return Err(ConfigError::new(
                        "robot.gravity",
                        "the two-link arm moves in the x-y plane with gravity along -y: give [0, -g, 0]",
                    ));
                }
                p.g = -g[1];
            }
            return Ok(LoadedRobot::TwoLink(p));
        };
        let bad =
            |e: ModelError| ConfigError::new("robot.urdf", format!("{}: {e}", path.display()));
        let mut model = match r.urdf_text {
            Some(text) => Model::from_urdf_str(text),
            None => Model::from_urdf_file(path),
        }
        .map_err(bad)?;
        if model.nv() == 0 {
            return Err(ConfigError::new(
                "robot.urdf",
                format!(
                    "{}: no moving joint: there is nothing to control",
                    path.display()
                ),
            ));
        }
        if let Some(g) = &r.gravity {
            model
                .set_gravity(Vector3::new(g[0], g[1], g[2]))
                .map_err(|e| ConfigError::new("robot.gravity", e.to_string()))?;
        }
        let mut robot = UrdfRobot::new(model);
        if r.tool.is_some() || r.tool_offset.is_some() {
            let link = r
                .tool
                .clone()
                .unwrap_or_else(|| robot.tool_link().to_string());
            let o = r.tool_offset.as_deref().unwrap_or(&[0.0; 3]);
            robot
                .set_tool(&link, Vector3::new(o[0], o[1], o[2]))
                .map_err(|e| {
                    let field = match e {
                        ModelError::NotFinite { .. } => "robot.tool_offset",
                        _ => "robot.tool",
                    };
                    ConfigError::new(field, e.to_string())
                })?;
        }
        Ok(LoadedRobot::Urdf(Box::new(robot)))
    }

    /// A fresh copy of the robot as the controller knows it.
    pub fn model(&self) -> Box<dyn Robot> {
        match self {
            LoadedRobot::TwoLink(p) => Box::new(TwoLinkArm::new(*p)),
            LoadedRobot::Urdf(r) => r.clone(),
        }
    }

    /// The closed-form arm, which has inverse kinematics.
    pub fn two_link(&self) -> Option<TwoLinkArm> {
        match self {
            LoadedRobot::TwoLink(p) => Some(TwoLinkArm::new(*p)),
            LoadedRobot::Urdf(_) => None,
        }
    }

    /// The limits `[limits]` names, URDF values filled in.
    pub fn limits(&self, l: &LimitsConfig) -> Result<Limits, ConfigError> {
        let urdf: &[oaca_dynamics::Joint] = match self {
            LoadedRobot::TwoLink(_) => &[],
            LoadedRobot::Urdf(r) => r.model().joints(),
        };
        let dof = self.model().dof();
        // Unset entries take the URDF's values; the two-link arm has none.
        let by_default = !urdf.is_empty();
        let mut out = Limits::none(dof);
        let from_urdf = |field: &str, pick: &dyn Fn(&JointLimits) -> f64| {
            urdf.iter()
                .map(|j| {
                    let v = pick(&j.limits);
                    if v.is_finite() && v > 0.0 {
                        Ok(v)
                    } else {
                        Err(ConfigError::new(
                            field,
                            format!("joint {} has no usable <limit> in the URDF ({v}): give a list or \"none\"", j.name),
                        ))
                    }
                })
                .collect::<Result<Vec<f64>, _>>()
        };
        fn wants_urdf<T>(source: &Option<LimitSource<T>>, by_default: bool) -> bool {
            match source {
                Some(LimitSource::Urdf) => true,
                None => by_default,
                _ => false,
            }
        }
        if let Some(LimitSource::Values(v)) = &l.torque {
            out.torque.clone_from(v);
        } else if wants_urdf(&l.torque, by_default) {
            out.torque = from_urdf("limits.torque", &|l| l.effort)?;
        }
        if let Some(LimitSource::Values(v)) = &l.velocity {
            out.velocity.clone_from(v);
        } else if wants_urdf(&l.velocity, by_default) {
            out.velocity = from_urdf("limits.velocity", &|l| l.velocity)?;
        }
        if let Some(LimitSource::Values(v)) = &l.position {
            for (i, [lo, hi]) in v.iter().enumerate() {
                (out.lower[i], out.upper[i]) = (*lo, *hi);
            }
        } else if wants_urdf(&l.position, by_default) {
            for (i, j) in urdf.iter().enumerate() {
                // A continuous joint has none (infinite); an empty range counts as none.
                if j.limits.lower < j.limits.upper {
                    (out.lower[i], out.upper[i]) = (j.limits.lower, j.limits.upper);
                }
            }
        }
        Ok(out)
    }

    /// The simulated robot: the model with the mismatch the controller does not know.
    pub fn plant(&self, pc: &PlantConfig) -> Result<Box<dyn Robot>, ConfigError> {
        match self {
            LoadedRobot::TwoLink(p) => {
                let mut p = *p;
                if let Some(s) = pc.mass_scale {
                    for v in [
                        &mut p.m_l1,
                        &mut p.m_l2,
                        &mut p.i_l1,
                        &mut p.i_l2,
                        &mut p.m_m1,
                        &mut p.m_m2,
                        &mut p.i_m1,
                        &mut p.i_m2,
                    ] {
                        *v *= s;
                    }
                }
                Ok(Box::new(TwoLinkArm::new(p.with_tip_payload(pc.payload))))
            }
            LoadedRobot::Urdf(r) => {
                let mut r = r.clone();
                let bad = |field: &'static str| {
                    move |e: ModelError| ConfigError::new(field, e.to_string())
                };
                if let Some(s) = pc.mass_scale {
                    let links: Vec<String> =
                        r.model().links().iter().map(|l| l.name.clone()).collect();
                    for link in links {
                        r.model_mut()
                            .scale_link_mass(&link, s)
                            .map_err(bad("plant.mass_scale"))?;
                    }
                }
                if pc.payload > 0.0 {
                    let (link, offset) = (r.tool_link().to_string(), r.tool_offset());
                    r.model_mut()
                        .add_payload(&link, Inertia::point_mass(pc.payload, offset))
                        .map_err(bad("plant.payload"))?;
                }
                Ok(r)
            }
        }
    }
}
