//! The parameters of a URDF arm's run (docs/model.md §18): one nested structure with the planar
//! names where they mean the same (`controller.gamma`, `impedance.stiffness`, ...) and the new
//! ones of §18, its three presets, overrides by dotted path, and validation against one table
//! ([`ARM_SPECS`]) whose error names the field, the value and the range.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{ParamError, Range};
use crate::params::typed::typed;
use crate::params::{ControllerKind, ForceMap, SensorParams};

/// The task the controller tracks (docs/model.md §18).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Task {
    /// Position and orientation of the tool, 6-D.
    Pose,
    /// Position of the tool, 3-D.
    Position,
    /// x and y of the tool, for arms that move in the x-y plane.
    Planar,
}

impl Task {
    /// The task's dimension.
    pub fn dim(self) -> usize {
        match self {
            Task::Pose => 6,
            Task::Position => 3,
            Task::Planar => 2,
        }
    }
}

/// Which torque limit applies per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueLimit {
    /// `"effort"`: the URDF's effort limits (none for a joint without one).
    Named(String),
    /// One limit for every joint, N m.
    All(f64),
    /// One limit per joint, N m.
    PerJoint(Vec<f64>),
}

/// `robot`: which arm, its tool, locks, gravity, task and postures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    /// A shipped arm (`panda`, `ur5`, `paper-arm`) or a URDF file's name (its text given apart).
    pub model: String,
    /// The tool link (`null`: the arm's default).
    pub tool: Option<String>,
    /// Joints held at a value (`null`: the arm's default locks).
    pub lock: Option<BTreeMap<String, f64>>,
    /// Gravity in the world frame, m/s^2 (`null`: the arm's default).
    pub gravity: Option<[f64; 3]>,
    /// The task (`null`: the pose when the arm has 6 joints or more, else the position).
    pub task: Option<Task>,
    /// The smallest singular value of the task Jacobian below which a pose is singular.
    pub singular_threshold: f64,
    /// The starting joint values, rad or m (`null`: zeros).
    pub q0: Option<Vec<f64>>,
    /// The null-space posture `q_rest` (`null`: the start).
    pub q_rest: Option<Vec<f64>>,
}

/// `plant`: friction, disturbance and the payload the controller does not know.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmPlantParams {
    /// Viscous friction per joint, N m s/rad (empty: none).
    pub viscous: Vec<f64>,
    /// Coulomb friction per joint, N m (empty: none).
    pub coulomb: Vec<f64>,
    /// The smoothing speed `v_s` of `tanh(qd / v_s)`, rad/s.
    pub coulomb_smoothing: f64,
    /// Constant disturbance torque per joint, N m (empty: none).
    pub disturbance: Vec<f64>,
    /// The payload's mass, kg, a point at `payload_offset` in the tool frame.
    pub payload_mass: f64,
    /// The payload's place in the tool frame, m.
    pub payload_offset: [f64; 3],
}

/// `estimate`: the controller's `p^`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmEstimateParams {
    /// Every body's ten parameters times this (1 = the URDF's, without the payload).
    pub mass_scale: f64,
    /// The controller's model from a second URDF of the same chain (docs/model.md §18.5): a
    /// shipped arm's name or a file's (its text given apart, as `robot.model`'s); `null`: the
    /// arm's own URDF.
    #[serde(default)]
    pub urdf: Option<String>,
}

/// `impedance`: the desired impedance per translational axis and per rotational axis
/// (docs/model.md §§4, 18.6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmImpedanceParams {
    /// Md per axis, kg.
    pub mass: [f64; 3],
    /// Bd per axis, N s/m.
    pub damping: [f64; 3],
    /// Kd per axis, N/m.
    pub stiffness: [f64; 3],
    /// F_ref per axis, N (force tracking: with Kd = 0 on an axis, Fe settles at F_ref there).
    pub force_reference: [f64; 3],
    /// The rotational filter's inertia per world axis, kg m^2 (docs/model.md §18.6).
    #[serde(default = "default_rot_mass")]
    pub rot_mass: [f64; 3],
    /// The rotational damping per world axis, N m s/rad: the filter's, and the classical law's
    /// on `w_d - w` (docs/model.md §§18.6, 19).
    #[serde(default = "default_rot_damping")]
    pub rot_damping: [f64; 3],
    /// The rotational stiffness per world axis, N m/rad: the filter's, and the classical law's
    /// on `e_o` (docs/model.md §§18.6, 19).
    #[serde(default = "default_rot_stiffness")]
    pub rot_stiffness: [f64; 3],
}

/// The presets' rotational inertia, kg m^2: with [`default_rot_stiffness`] and
/// [`default_rot_damping`] the rotational filter has the translational one's 10 rad/s and
/// damping ratio 3 (docs/model.md §18.9).
pub fn default_rot_mass() -> [f64; 3] {
    [0.1; 3]
}

/// The presets' rotational damping, N m s/rad.
pub fn default_rot_damping() -> [f64; 3] {
    [6.0; 3]
}

/// The presets' rotational stiffness, N m/rad.
pub fn default_rot_stiffness() -> [f64; 3] {
    [10.0; 3]
}

/// The presets' null-space damping of the classical law, N m s/rad (docs/model.md §19).
pub fn default_null_damping() -> f64 {
    6.0
}

/// `controller`: (47) or (57) and their options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmControllerParams {
    /// Robust (47) or adaptive (57).
    pub kind: ControllerKind,
    /// gamma, 1/s.
    pub gamma: f64,
    /// alpha, 1/s.
    pub alpha: f64,
    /// rho of (39).
    pub rho: f64,
    /// epsilon of (39).
    pub epsilon: f64,
    /// lambda of u_r.
    pub lambda: f64,
    /// beta, 1/s.
    pub beta: f64,
    /// eta, N m.
    pub eta: f64,
    /// Gamma_phi of (57).
    pub adaptation_gain: f64,
    /// phi^(0).
    pub phi0: [f64; 2],
    /// The force feed-forward: transpose (J^T Fe), inverse (J^-1, square tasks), none.
    pub force_map: ForceMap,
    /// Whether W p^ is in the torque.
    pub model_feedforward: bool,
    /// Per-joint torque limit: "effort" (the URDF's), null (none), a number or one per joint.
    pub torque_limit: Option<TorqueLimit>,
    /// k_null of the null-space posture: for (47) and (57) the gain of the posture velocity
    /// `z = -k_null (q - q_rest)`, 1/s; for the classical law the joint stiffness of
    /// `-k_null (q - q_rest) - d_null qd`, N m/rad (docs/model.md §§18.7, 19).
    pub null_stiffness: f64,
    /// d_null of the classical law's null-space term, N m s/rad (docs/model.md §19; unused by
    /// (47) and (57)).
    #[serde(default = "default_null_damping")]
    pub null_damping: f64,
    /// The control rate of the sampled loop, Hz (docs/model.md §13); null: the continuous loop.
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// The controller acts on the measurement of this many ticks ago (sampled loop).
    #[serde(default)]
    pub delay_ticks: u32,
}

/// `wall`: a plane (docs/model.md §18).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneParams {
    /// Whether the plane is there.
    pub enabled: bool,
    /// Unit normal into the wall (normalised on use).
    pub normal: [f64; 3],
    /// A point on the plane, m.
    pub point: [f64; 3],
    /// k_w, N/m.
    pub stiffness: f64,
    /// b_w, N s/m.
    pub damping: f64,
}

/// `push`: a 3-D force on the tool's origin, and a torque on the tool.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmPushParams {
    /// The force, N (world frame).
    pub force: [f64; 3],
    /// When it starts, s.
    pub start: f64,
    /// How long it lasts, s.
    pub duration: f64,
    /// A torque on the tool over the same interval, N m (world frame; the torque the tool
    /// exerts, as `force` is): the plant feels `J_w^T` of it and it drives the rotational
    /// filter (docs/model.md §18.6).
    #[serde(default)]
    pub torque: [f64; 3],
}

/// `trajectory`: `p_d,i(t) = c_i + a_i sin(w t + phi_i)`; the orientation held at the start's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmTrajectoryParams {
    /// The centre c, m (`null`: chosen so that p_d(0) is the start).
    pub center: Option<[f64; 3]>,
    /// The amplitudes a, m.
    pub amplitude: [f64; 3],
    /// The phases phi, rad.
    pub phase: [f64; 3],
    /// w, rad/s.
    pub frequency: f64,
    /// A start position to reach from `robot.q0` by inverse kinematics (`null`: `q0` itself).
    pub start: Option<[f64; 3]>,
}

/// `sim`: duration and step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSimParams {
    /// Duration, s.
    pub duration: f64,
    /// RK4 step, s.
    pub dt: f64,
    /// Record every this many steps.
    pub record_every: u32,
}

/// Every parameter of a URDF arm's run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmParams {
    /// The preset's name.
    pub scenario: String,
    /// The arm.
    pub robot: RobotParams,
    /// The plant's extras.
    pub plant: ArmPlantParams,
    /// The estimate.
    pub estimate: ArmEstimateParams,
    /// The desired impedance.
    pub impedance: ArmImpedanceParams,
    /// The controller.
    pub controller: ArmControllerParams,
    /// The plane wall.
    pub wall: PlaneParams,
    /// The push.
    pub push: ArmPushParams,
    /// The desired trajectory.
    pub trajectory: ArmTrajectoryParams,
    /// Step and duration.
    pub sim: ArmSimParams,
    /// The sensors' noise in the sampled loop (docs/model.md §§13, 18.8).
    #[serde(default)]
    pub sensor: ArmSensorParams,
}

/// `sensor`: the sampled loop's sensors of a URDF arm (docs/model.md §§13, 18.8): the planar
/// arm's [`SensorParams`] and the wrist sensor's torque channels. Standard deviations of the
/// white noise added to each measurement at each tick, drawn from SplitMix64 seeded with `seed`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSensorParams {
    /// Encoder noise on `q`, rad (m on a prismatic joint).
    pub position_noise: f64,
    /// Noise on `qd`, rad/s (m/s).
    pub velocity_noise: f64,
    /// Force-sensor noise on each axis of `Fe`, N.
    pub force_noise: f64,
    /// Torque-sensor noise on each axis of `T_e`, N m (a document without it: 0).
    #[serde(default)]
    pub torque_noise: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for ArmSensorParams {
    fn default() -> Self {
        let s = SensorParams::default();
        ArmSensorParams {
            position_noise: s.position_noise,
            velocity_noise: s.velocity_noise,
            force_noise: s.force_noise,
            torque_noise: 0.0,
            seed: s.seed,
        }
    }
}

/// The Panda's start and rest posture in the presets (Franka's "ready" pose), rad.
pub const PANDA_READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The presets of URDF arms.
pub const ARM_SCENARIOS: [&str; 3] = ["panda-free", "panda-table", "panda-adaptive"];

impl ArmParams {
    /// A preset by name, or `None` for a name that is not one.
    pub fn preset(name: &str) -> Option<ArmParams> {
        let mut p = ArmParams {
            scenario: name.to_string(),
            robot: RobotParams {
                model: "panda".into(),
                tool: None,
                lock: None,
                gravity: None,
                task: Some(Task::Pose),
                singular_threshold: 1e-3,
                q0: Some(PANDA_READY.to_vec()),
                q_rest: None,
            },
            plant: ArmPlantParams {
                viscous: vec![],
                coulomb: vec![],
                coulomb_smoothing: 0.01,
                disturbance: vec![],
                payload_mass: 1.0,
                payload_offset: [0.0, 0.0, 0.0],
            },
            estimate: ArmEstimateParams {
                mass_scale: 1.0,
                urdf: None,
            },
            impedance: ArmImpedanceParams {
                mass: [1.0; 3],
                damping: [60.0; 3],
                stiffness: [100.0; 3],
                force_reference: [0.0; 3],
                rot_mass: default_rot_mass(),
                rot_damping: default_rot_damping(),
                rot_stiffness: default_rot_stiffness(),
            },
            controller: ArmControllerParams {
                kind: ControllerKind::Robust,
                gamma: 30.0,
                alpha: 60.0,
                rho: 0.1,
                epsilon: 0.5,
                lambda: 15.0,
                beta: 0.01,
                eta: 2.0,
                adaptation_gain: 1.0,
                phi0: [0.0, 0.0],
                force_map: ForceMap::Transpose,
                model_feedforward: true,
                torque_limit: Some(TorqueLimit::Named("effort".into())),
                null_stiffness: 10.0,
                null_damping: default_null_damping(),
                rate_hz: None,
                delay_ticks: 0,
            },
            wall: PlaneParams {
                enabled: false,
                normal: [0.0, 0.0, -1.0],
                point: [0.0, 0.0, 0.0],
                stiffness: 5000.0,
                damping: 0.0,
            },
            push: ArmPushParams {
                force: [0.0; 3],
                start: 0.0,
                duration: 0.0,
                torque: [0.0; 3],
            },
            trajectory: ArmTrajectoryParams {
                center: None,
                amplitude: [0.0, 0.03, 0.03],
                phase: [0.0, 0.0, core::f64::consts::FRAC_PI_2],
                frequency: core::f64::consts::PI,
                start: None,
            },
            sim: ArmSimParams {
                duration: 5.0,
                dt: 1e-3,
                record_every: 1,
            },
            sensor: ArmSensorParams::default(),
        };
        match name {
            "panda-free" => {}
            "panda-adaptive" => p.controller.kind = ControllerKind::Adaptive,
            "panda-table" => {
                // The tool starts 1 cm above a table; along z the impedance has no stiffness and a
                // force reference, so the filter lowers the target until the table pushes back
                // with F_ref (docs/model.md §18).
                p.wall.enabled = true;
                p.wall.point = [0.0, 0.0, PANDA_READY_TCP_Z - 0.01];
                p.impedance.stiffness = [100.0, 100.0, 0.0];
                p.impedance.force_reference = [0.0, 0.0, -10.0];
                p.trajectory.amplitude = [0.03, 0.0, 0.0];
                p.trajectory.phase = [0.0; 3];
                p.trajectory.frequency = core::f64::consts::PI / 2.0;
            }
            _ => return None,
        }
        Some(p)
    }

    /// Pretty JSON of every field.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Whether a scenario name is a URDF arm's.
    pub fn is_arm_scenario(name: &str) -> bool {
        ARM_SCENARIOS.contains(&name)
    }

    /// Parameters from a preset and a list of `(dotted path, JSON value)` overrides, validated.
    pub fn build(scenario: &str, sets: &[(String, Value)]) -> Result<ArmParams, ParamError> {
        let base = ArmParams::preset(scenario).ok_or_else(|| ParamError::UnknownScenario {
            name: scenario.to_string(),
        })?;
        let mut tree = serde_json::to_value(&base).map_err(|e| ParamError::WrongType {
            path: "(top level)".into(),
            message: e.to_string(),
        })?;
        for (path, value) in sets {
            set_path(&mut tree, path, value.clone())?;
        }
        let reference = || serde_json::to_value(&base).unwrap_or_default();
        let p: ArmParams = typed(&tree, &reference).map_err(|m| {
            if m.message.starts_with("unknown field") {
                ParamError::UnknownField { path: m.path }
            } else {
                ParamError::WrongType {
                    path: m.path,
                    message: m.message,
                }
            }
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Parameters from a preset, a JSON document nested as [`ArmParams`] (its `scenario`, when
    /// given, selects the preset; every other leaf overrides it; `robot.lock` is one value), a
    /// URDF file's name, and `(dotted path, value)` overrides applied last, validated. With a
    /// file, a scenario that is not an arm's becomes `panda-free`, and the file's arm starts
    /// from its own defaults (zeros, its own task) unless the document or the overrides say
    /// otherwise. The CLI's `run` and `sweep` and the Python package build their parameters
    /// here.
    pub fn from_document(
        scenario: &str,
        doc: Option<&Value>,
        urdf_name: Option<&str>,
        sets: &[(String, Value)],
    ) -> Result<ArmParams, ParamError> {
        let mut scenario = scenario.to_string();
        let mut all: Vec<(String, Value)> = Vec::new();
        if let Some(doc) = doc {
            if !doc.is_object() {
                return Err(ParamError::WrongType {
                    path: "(top level)".into(),
                    message: "the parameters are a JSON object nested as docs/model.md §18".into(),
                });
            }
            if let Some(s) = doc.get("scenario").and_then(Value::as_str) {
                scenario = s.to_string();
            }
            leaves("", doc, &mut all);
            all.retain(|(p, _)| p != "scenario");
        }
        if let Some(name) = urdf_name {
            if !ArmParams::is_arm_scenario(&scenario) {
                scenario = "panda-free".into();
            }
            let defaults = [
                ("robot.model", Value::String(name.to_string())),
                ("robot.q0", Value::Null),
                ("robot.q_rest", Value::Null),
                ("robot.task", Value::Null),
            ];
            all.splice(0..0, defaults.map(|(p, v)| (p.to_string(), v)));
        }
        all.extend(sets.iter().cloned());
        ArmParams::build(&scenario, &all)
    }

    /// Every numeric field within its range ([`ARM_SPECS`]), and the cross-field rules that need
    /// no model (the rest are checked when the loop is set up, where `n` is known).
    pub fn validate(&self) -> Result<(), ParamError> {
        let tree = serde_json::to_value(self).map_err(|e| ParamError::WrongType {
            path: "(top level)".into(),
            message: e.to_string(),
        })?;
        for s in ARM_SPECS {
            let Some(v) = get_path(&tree, s.path) else {
                continue;
            };
            let check = |field: String, x: f64| -> Result<(), ParamError> {
                if !x.is_finite() {
                    return Err(ParamError::NotFinite { field, value: x });
                }
                if !s.range.contains(x) {
                    return Err(ParamError::OutOfRange {
                        field,
                        value: x,
                        range: s.range,
                    });
                }
                Ok(())
            };
            match v {
                Value::Number(x) => check(s.path.to_string(), x.as_f64().unwrap_or(f64::NAN))?,
                Value::Array(a) => {
                    for (i, x) in a.iter().enumerate() {
                        let x = x.as_f64().unwrap_or(f64::NAN);
                        check(format!("{}[{i}]", s.path), x)?;
                    }
                }
                _ => {}
            }
        }
        let steps = self.sim.duration / self.sim.dt;
        if steps > crate::params::MAX_STEPS as f64 {
            return Err(ParamError::TooManySteps {
                steps,
                max: crate::params::MAX_STEPS,
            });
        }
        let n = self.wall.normal;
        if self.wall.enabled && n[0] * n[0] + n[1] * n[1] + n[2] * n[2] < 1e-12 {
            return Err(ParamError::OutOfRange {
                field: "wall.normal".into(),
                value: 0.0,
                range: Range {
                    min: 0.0,
                    max: 1.0,
                    min_exclusive: true,
                },
            });
        }
        self.validate_sampling()?;
        if let Some(TorqueLimit::Named(name)) = &self.controller.torque_limit {
            if name != "effort" {
                return Err(ParamError::WrongType {
                    path: "controller.torque_limit".into(),
                    message: format!(
                        "`{name}`: expected \"effort\", null, a number or one number per joint"
                    ),
                });
            }
        }
        Ok(())
    }
}

impl ArmParams {
    /// RK4 steps per control tick, `k_c = 1 / (rate_hz dt)`, for the sampled loop; `None` for
    /// the continuous loop.
    pub fn steps_per_tick(&self) -> Option<u64> {
        let rate = self.controller.rate_hz?;
        let k = libm::round(1.0 / (rate * self.sim.dt));
        Some(if k >= 1.0 { k as u64 } else { 1 })
    }

    /// docs/model.md §13 as for the planar arm: the control period is a whole number of steps
    /// (within a relative 1e-9); noise and delay need a sampled loop.
    fn validate_sampling(&self) -> Result<(), ParamError> {
        let s = &self.sensor;
        let planar = SensorParams {
            position_noise: s.position_noise,
            velocity_noise: s.velocity_noise,
            force_noise: s.force_noise,
            seed: s.seed,
        };
        crate::params::validate_sampling(
            self.controller.rate_hz,
            self.sim.dt,
            &planar,
            self.controller.delay_ticks,
        )?;
        if self.controller.rate_hz.is_none() && s.torque_noise != 0.0 {
            return Err(ParamError::NeedsSampledLoop {
                field: "sensor.torque_noise".into(),
                value: s.torque_noise,
            });
        }
        Ok(())
    }
}

/// The tool's height (m) at [`PANDA_READY`], the table presets' reference.
pub const PANDA_READY_TCP_Z: f64 = 0.486_869_558_276_644_5;

/// Sets `path` (dotted, `a.b[1]` for one element) in a JSON tree; an unknown name is an error.
pub fn set_path(tree: &mut Value, path: &str, value: Value) -> Result<(), ParamError> {
    let unknown = || ParamError::UnknownField { path: path.into() };
    let mut node = tree;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let i: usize = rest
                    .strip_suffix(']')
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(unknown)?;
                (n, Some(i))
            }
            None => (*part, None),
        };
        let last = k + 1 == parts.len();
        let obj = node.as_object_mut().ok_or_else(unknown)?;
        // Maps (robot.lock) take new keys; structures do not.
        let is_map = path.starts_with("robot.lock.") && k == 2;
        if !obj.contains_key(name) && !is_map {
            return Err(unknown());
        }
        if last && index.is_none() {
            obj.insert(name.to_string(), value);
            return Ok(());
        }
        let child = obj.entry(name.to_string()).or_insert(Value::Null);
        if child.is_null() && is_map {
            *child = Value::Object(Default::default());
        }
        node = match index {
            Some(i) => {
                let arr = child.as_array_mut().ok_or_else(unknown)?;
                let slot = arr.get_mut(i).ok_or_else(unknown)?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            None => {
                if child.is_null() {
                    *child = Value::Object(Default::default());
                }
                child
            }
        };
    }
    Err(unknown())
}

/// The leaves of a JSON object as `(dotted path, value)`; `robot.lock` stays one value.
fn leaves(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(map) if prefix != "robot.lock" => {
            for (k, x) in map {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(&p, x, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

/// The value at a dotted path (no index), if there is one.
pub fn get_path<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(tree, |node, part| node.get(part))
}

/// One numeric parameter of a URDF arm: dotted name, unit, range, meaning.
#[derive(Clone, Copy, Debug)]
pub struct ArmSpec {
    /// Dotted name.
    pub path: &'static str,
    /// Unit, SI.
    pub unit: &'static str,
    /// Allowed range (each element of a vector).
    pub range: Range,
    /// What it means.
    pub description: &'static str,
}

const fn r(min: f64, max: f64) -> Range {
    Range {
        min,
        max,
        min_exclusive: false,
    }
}

const fn pos(max: f64) -> Range {
    Range {
        min: 0.0,
        max,
        min_exclusive: true,
    }
}

/// Every numeric parameter of a URDF arm's run, with its unit and range.
pub const ARM_SPECS: &[ArmSpec] = &[
    ArmSpec {
        path: "robot.gravity",
        unit: "m/s^2",
        range: r(-100.0, 100.0),
        description: "gravity in the world frame (null: the arm's default)",
    },
    ArmSpec {
        path: "robot.singular_threshold",
        unit: "m",
        range: r(0.0, 1.0),
        description:
            "smallest singular value of the task Jacobian below which the pose is singular",
    },
    ArmSpec {
        path: "robot.q0",
        unit: "rad or m",
        range: r(-100.0, 100.0),
        description: "starting joint values (null: zeros)",
    },
    ArmSpec {
        path: "robot.q_rest",
        unit: "rad or m",
        range: r(-100.0, 100.0),
        description: "null-space posture (null: the start)",
    },
    ArmSpec {
        path: "plant.viscous",
        unit: "N m s/rad",
        range: r(0.0, 1e4),
        description: "viscous friction per joint (empty: none)",
    },
    ArmSpec {
        path: "plant.coulomb",
        unit: "N m",
        range: r(0.0, 1e4),
        description: "Coulomb friction per joint (empty: none)",
    },
    ArmSpec {
        path: "plant.coulomb_smoothing",
        unit: "rad/s",
        range: pos(10.0),
        description: "v_s of tanh(qd / v_s)",
    },
    ArmSpec {
        path: "plant.disturbance",
        unit: "N m",
        range: r(-1e4, 1e4),
        description: "constant disturbance torque per joint (empty: none)",
    },
    ArmSpec {
        path: "plant.payload_mass",
        unit: "kg",
        range: r(0.0, 100.0),
        description: "a point mass on the tool that the controller does not know",
    },
    ArmSpec {
        path: "plant.payload_offset",
        unit: "m",
        range: r(-2.0, 2.0),
        description: "the payload's place in the tool frame",
    },
    ArmSpec {
        path: "estimate.mass_scale",
        unit: "",
        range: r(0.0, 10.0),
        description: "every body's parameters in p^ times this (1: the URDF's)",
    },
    ArmSpec {
        path: "impedance.mass",
        unit: "kg",
        range: pos(1e4),
        description: "Md per translational axis",
    },
    ArmSpec {
        path: "impedance.damping",
        unit: "N s/m",
        range: r(0.0, 1e5),
        description: "Bd per translational axis",
    },
    ArmSpec {
        path: "impedance.stiffness",
        unit: "N/m",
        range: r(0.0, 1e6),
        description: "Kd per translational axis",
    },
    ArmSpec {
        path: "impedance.force_reference",
        unit: "N",
        range: r(-1e4, 1e4),
        description: "F_ref per axis (with Kd = 0 there, the force settles at it)",
    },
    ArmSpec {
        path: "impedance.rot_mass",
        unit: "kg m^2",
        range: pos(1e4),
        description: "inertia of the rotational filter per world axis (driven by push.torque)",
    },
    ArmSpec {
        path: "impedance.rot_damping",
        unit: "N m s/rad",
        range: r(0.0, 1e5),
        description: "rotational damping per world axis (the filter's; the classical law's on w_d - w)",
    },
    ArmSpec {
        path: "impedance.rot_stiffness",
        unit: "N m/rad",
        range: r(0.0, 1e6),
        description: "rotational stiffness per world axis (the filter's; the classical law's on e_o)",
    },
    ArmSpec {
        path: "controller.gamma",
        unit: "1/s",
        range: r(0.0, 1e4),
        description: "gain of gamma M^ S_q",
    },
    ArmSpec {
        path: "controller.alpha",
        unit: "1/s",
        range: r(0.0, 1e4),
        description: "task error gain of (18)",
    },
    ArmSpec {
        path: "controller.rho",
        unit: "",
        range: r(0.0, 1e3),
        description: "bound on |p - p^| in (39)",
    },
    ArmSpec {
        path: "controller.epsilon",
        unit: "",
        range: r(0.0, 1e3),
        description: "boundary layer of (39)",
    },
    ArmSpec {
        path: "controller.lambda",
        unit: "",
        range: r(0.0, 1e4),
        description: "boundary layer of u_r",
    },
    ArmSpec {
        path: "controller.beta",
        unit: "1/s",
        range: r(0.0, 100.0),
        description: "decay of the boundary layers",
    },
    ArmSpec {
        path: "controller.eta",
        unit: "N m",
        range: r(0.0, 1e4),
        description: "bound on the unstructured uncertainty",
    },
    ArmSpec {
        path: "controller.adaptation_gain",
        unit: "",
        range: r(0.0, 1e3),
        description: "Gamma_phi of (57)",
    },
    ArmSpec {
        path: "controller.phi0",
        unit: "",
        range: r(0.0, 1e4),
        description: "phi^(0) of (57)",
    },
    ArmSpec {
        path: "controller.torque_limit",
        unit: "N m",
        range: pos(1e6),
        description: "per-joint limit: \"effort\" (the URDF's), null, a number or one per joint",
    },
    ArmSpec {
        path: "controller.null_stiffness",
        unit: "1/s or N m/rad",
        range: r(0.0, 1e3),
        description: "k_null of the null-space posture: robust, adaptive: velocity gain (1/s); classical: joint stiffness (N m/rad)",
    },
    ArmSpec {
        path: "controller.null_damping",
        unit: "N m s/rad",
        range: r(0.0, 1e3),
        description: "d_null of the classical law's null-space term (unused by robust, adaptive)",
    },
    ArmSpec {
        path: "controller.rate_hz",
        unit: "Hz",
        range: pos(1e7),
        description: "control rate of the sampled loop, zero-order hold between ticks; null = continuous-time control",
    },
    ArmSpec {
        path: "controller.delay_ticks",
        unit: "ticks",
        range: r(0.0, 1000.0),
        description: "the controller acts on the measurement of this many ticks ago (sampled loop)",
    },
    ArmSpec {
        path: "sensor.position_noise",
        unit: "rad",
        range: r(0.0, 10.0),
        description: "standard deviation of the encoder noise on q (sampled loop; m for a prismatic joint)",
    },
    ArmSpec {
        path: "sensor.velocity_noise",
        unit: "rad/s",
        range: r(0.0, 1e3),
        description: "standard deviation of the noise on qd (sampled loop)",
    },
    ArmSpec {
        path: "sensor.force_noise",
        unit: "N",
        range: r(0.0, 1e4),
        description: "standard deviation of the force-sensor noise on each axis (sampled loop)",
    },
    ArmSpec {
        path: "sensor.torque_noise",
        unit: "N m",
        range: r(0.0, 1e3),
        description: "standard deviation of the wrist sensor's torque noise on each axis (sampled loop)",
    },
    ArmSpec {
        path: "sensor.seed",
        unit: "",
        range: r(0.0, 9007199254740992.0),
        description: "seed of the SplitMix64 noise generator",
    },
    ArmSpec {
        path: "wall.normal",
        unit: "",
        range: r(-1.0, 1.0),
        description: "the plane's normal into the wall (normalised)",
    },
    ArmSpec {
        path: "wall.point",
        unit: "m",
        range: r(-10.0, 10.0),
        description: "a point on the plane",
    },
    ArmSpec {
        path: "wall.stiffness",
        unit: "N/m",
        range: r(0.0, 1e7),
        description: "k_w",
    },
    ArmSpec {
        path: "wall.damping",
        unit: "N s/m",
        range: r(0.0, 1e5),
        description: "b_w",
    },
    ArmSpec {
        path: "push.force",
        unit: "N",
        range: r(-1e4, 1e4),
        description: "a force on the tool, world frame",
    },
    ArmSpec {
        path: "push.torque",
        unit: "N m",
        range: r(-1e4, 1e4),
        description: "a torque on the tool, world frame (drives the rotational filter)",
    },
    ArmSpec {
        path: "push.start",
        unit: "s",
        range: r(0.0, 1e4),
        description: "when the push starts",
    },
    ArmSpec {
        path: "push.duration",
        unit: "s",
        range: r(0.0, 1e4),
        description: "how long it lasts",
    },
    ArmSpec {
        path: "trajectory.center",
        unit: "m",
        range: r(-10.0, 10.0),
        description: "centre c of p_d (null: p_d(0) is the start)",
    },
    ArmSpec {
        path: "trajectory.amplitude",
        unit: "m",
        range: r(-2.0, 2.0),
        description: "amplitudes a of p_d = c + a sin(w t + phi)",
    },
    ArmSpec {
        path: "trajectory.phase",
        unit: "rad",
        range: r(-10.0, 10.0),
        description: "phases phi",
    },
    ArmSpec {
        path: "trajectory.frequency",
        unit: "rad/s",
        range: r(0.0, 1e3),
        description: "w",
    },
    ArmSpec {
        path: "trajectory.start",
        unit: "m",
        range: r(-10.0, 10.0),
        description: "a start position reached from q0 by inverse kinematics (null: q0)",
    },
    ArmSpec {
        path: "sim.duration",
        unit: "s",
        range: pos(1e4),
        description: "duration",
    },
    ArmSpec {
        path: "sim.dt",
        unit: "s",
        range: Range {
            min: 1e-6,
            max: 0.01,
            min_exclusive: false,
        },
        description: "RK4 step",
    },
    ArmSpec {
        path: "sim.record_every",
        unit: "steps",
        range: Range {
            min: 1.0,
            max: 1e6,
            min_exclusive: false,
        },
        description: "record every this many steps",
    },
];
