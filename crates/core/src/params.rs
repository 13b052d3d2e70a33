//! Parameters: one typed structure with the names of MODEL.md Section 11, the four paper presets,
//! overrides by dotted path, and validation into a [`Result`] whose error names the field, the value
//! and the allowed range.
//!
//! The same names serve the JSON parameter file, the CLI's `--set` and the page's URL query.
//! A scenario name selects a preset; every other field overrides it:
//!
//! ```
//! use impedance_core::ParamsBuilder;
//! let mut b = ParamsBuilder::new();
//! b.set("scenario", "paper-3").unwrap();
//! b.set("controller.gamma", "40").unwrap();
//! b.set("controller.force_map", "inverse").unwrap(); // not JSON: taken as a string
//! let p = b.build().unwrap();
//! assert_eq!(p.controller.gamma, 40.0);
//! assert!(p.wall.enabled);
//! ```

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::error::{ParamError, Range};

/// The paper's four simulations (MODEL.md Section 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Scenario {
    /// Robust controller (47), free space.
    #[default]
    #[serde(rename = "paper-1")]
    Paper1,
    /// Adaptive robust controller (57), free space.
    #[serde(rename = "paper-2")]
    Paper2,
    /// Robust controller (47) against the wall.
    #[serde(rename = "paper-3")]
    Paper3,
    /// Adaptive robust controller (57) against the wall.
    #[serde(rename = "paper-4")]
    Paper4,
}

impl Scenario {
    /// All four, in order.
    pub const ALL: [Scenario; 4] = [
        Scenario::Paper1,
        Scenario::Paper2,
        Scenario::Paper3,
        Scenario::Paper4,
    ];

    /// The name used in files, on the command line and in URLs (`"paper-1"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Paper1 => "paper-1",
            Scenario::Paper2 => "paper-2",
            Scenario::Paper3 => "paper-3",
            Scenario::Paper4 => "paper-4",
        }
    }

    /// Parses a scenario name.
    pub fn from_name(name: &str) -> Result<Scenario, ParamError> {
        Scenario::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| ParamError::UnknownScenario {
                name: name.to_string(),
            })
    }

    /// A one-line description for menus and reports.
    pub fn title(self) -> &'static str {
        match self {
            Scenario::Paper1 => "Sim 1: robust controller (47), free space",
            Scenario::Paper2 => "Sim 2: adaptive robust controller (57), free space",
            Scenario::Paper3 => "Sim 3: robust controller (47), contact with a wall",
            Scenario::Paper4 => "Sim 4: adaptive robust controller (57), contact with a wall",
        }
    }
}

/// Which controller computes the torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The robust controller (47) with a fixed bound `eta`.
    Robust,
    /// The adaptive robust controller (57): `eta` estimated online, (48)-(57).
    Adaptive,
}

/// How the measured force is fed forward in (47).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceMap {
    /// `J^T F_e`, the physical environment torque of (1) and (10). The default.
    Transpose,
    /// `J^-1 F_e`, as printed in (26)-(28).
    Inverse,
}

/// Which factorisation the regressor `W` of Property 3 uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegressorForm {
    /// The Christoffel form: `Mdot - 2C` skew-symmetric (Property 2). The default.
    Christoffel,
    /// The regressor printed in Table 3 (another factorisation `C'`, not skew-symmetric).
    Table3,
}

/// Elbow choice of the inverse kinematics for the initial pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Elbow {
    /// `q2 = -acos(D)`: the elbow on the far side from the wall. The default.
    Up,
    /// `q2 = +acos(D)`.
    Down,
}

/// The true plant, eq. (58) and Table 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantParams {
    /// Length of link 1, m.
    pub l1: f64,
    /// Length of link 2, m.
    pub l2: f64,
    /// Point mass at the end of link 1, kg.
    pub m1: f64,
    /// Point mass at the end of link 2, kg.
    pub m2: f64,
    /// Gravity, m/s^2.
    pub g: f64,
    /// Viscous friction `Fd = diag(viscous)`, N m s/rad.
    pub viscous: [f64; 2],
    /// Coulomb friction levels `fs`, N m.
    pub coulomb: [f64; 2],
    /// Smoothing velocity `v_s` of `fs tanh(v / v_s)`, rad/s.
    pub coulomb_smoothing: f64,
    /// Constant disturbance torque `Td`, N m.
    pub disturbance: [f64; 2],
}

/// The controller's estimate of the plant, Table 2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimateParams {
    /// Estimated length of link 1, m.
    pub l1: f64,
    /// Estimated length of link 2, m.
    pub l2: f64,
    /// Estimated mass 1, kg.
    pub m1: f64,
    /// Estimated mass 2, kg.
    pub m2: f64,
    /// Estimated gravity, m/s^2.
    pub g: f64,
}

/// Desired impedance, (14), diagonal per task axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceParams {
    /// Desired mass `Md`, kg.
    pub mass: [f64; 2],
    /// Desired damping `Bd`, N s/m.
    pub damping: [f64; 2],
    /// Desired stiffness `Kd`, N/m.
    pub stiffness: [f64; 2],
    /// Force reference `F_ref` along x, N (0 = the paper's pure impedance (15)).
    pub force_reference: f64,
}

/// Gains and options of the controllers (47) and (57), Table 2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// Robust (47) or adaptive robust (57).
    pub kind: ControllerKind,
    /// `gamma`, the gain on `M^ S_q` in (47), 1/s.
    pub gamma: f64,
    /// `alpha`, the sliding-surface slope of (18), (20), 1/s.
    pub alpha: f64,
    /// `rho`, the gain of the robust term `u` (39).
    pub rho: f64,
    /// `epsilon` of (39).
    pub epsilon: f64,
    /// `lambda` of `u_r`, N m.
    pub lambda: f64,
    /// `beta`, the decay rate of `exp(-beta t)`, 1/s.
    pub beta: f64,
    /// `eta`, the bound on the unstructured uncertainty (robust controller), N m.
    pub eta: f64,
    /// `Gamma_phi`, the adaptation gain of (57).
    pub adaptation_gain: f64,
    /// Initial estimate `phi^(0)` (adaptive controller).
    pub phi0: [f64; 2],
    /// Force feed-forward: `J^T` (default) or the printed `J^-1`.
    pub force_map: ForceMap,
    /// Regressor: Christoffel (default) or the printed Table 3.
    pub regressor: RegressorForm,
    /// Actuator saturation `|tau_i| <= torque_limit`, N m; `None` = no limit.
    pub torque_limit: Option<f64>,
}

/// The wall, MODEL.md Section 5.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// Whether the wall is there.
    pub enabled: bool,
    /// Its position `x_w`, m.
    pub position: f64,
    /// Its stiffness `k_w`, N/m.
    pub stiffness: f64,
    /// Its damping `b_w`, N s/m.
    pub damping: f64,
}

/// The desired trajectory `Xd(t) = [cx + ax sin(w t), cy + ay cos(w t)]` and the initial pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryParams {
    /// `(cx, cy)`, m.
    pub center: [f64; 2],
    /// `(ax, ay)`, m.
    pub amplitude: [f64; 2],
    /// `w`, rad/s.
    pub frequency: f64,
    /// `X(0)`, m: the end effector's initial position (the arm starts at rest).
    pub start: [f64; 2],
    /// Elbow of the initial pose.
    pub elbow: Elbow,
}

/// Integration, MODEL.md Section 8.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Simulated time, s.
    pub duration: f64,
    /// RK4 step, s.
    pub dt: f64,
    /// Record one sample every this many steps.
    pub record_every: u32,
}

/// Every parameter of a run (MODEL.md Section 11).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// The preset the other fields override.
    pub scenario: Scenario,
    /// True plant.
    pub plant: PlantParams,
    /// Controller's estimate of the plant.
    pub estimate: EstimateParams,
    /// Desired impedance.
    pub impedance: ImpedanceParams,
    /// Controller.
    pub controller: ControllerParams,
    /// Environment.
    pub wall: WallParams,
    /// Desired trajectory and initial pose.
    pub trajectory: TrajectoryParams,
    /// Integration.
    pub sim: SimParams,
}

impl Default for Params {
    fn default() -> Self {
        Params::preset(Scenario::Paper1)
    }
}

/// The most RK4 steps one run may take (memory and time stay bounded whatever the input).
pub const MAX_STEPS: u64 = 20_000_000;
/// The most samples one run may record (each sample is 21 numbers).
pub const MAX_SAMPLES: u64 = 200_000;

impl Params {
    /// The preset of one of the paper's simulations (Tables 1, 2, 4, 5 with MODEL.md's errata).
    pub fn preset(scenario: Scenario) -> Params {
        let adaptive = matches!(scenario, Scenario::Paper2 | Scenario::Paper4);
        let contact = matches!(scenario, Scenario::Paper3 | Scenario::Paper4);
        Params {
            scenario,
            plant: PlantParams {
                l1: 0.38,
                l2: 0.29,
                m1: 1.4,
                m2: 0.8,
                g: 9.8,
                viscous: [0.5, 0.5],
                coulomb: [0.5, 0.5],
                coulomb_smoothing: 0.01,
                disturbance: [0.5, 0.5],
            },
            estimate: EstimateParams {
                l1: 0.48,
                l2: 0.40,
                m1: 1.5,
                m2: 0.9,
                g: 9.0,
            },
            impedance: ImpedanceParams {
                mass: [1.0, 1.0],
                damping: [60.0, 60.0],
                stiffness: [100.0, 100.0],
                force_reference: 0.0,
            },
            controller: ControllerParams {
                kind: if adaptive {
                    ControllerKind::Adaptive
                } else {
                    ControllerKind::Robust
                },
                gamma: 100.0,
                alpha: 250.0,
                rho: 0.1,
                epsilon: 0.5,
                lambda: 15.0,
                beta: 0.01,
                eta: 2.0,
                adaptation_gain: 1.0,
                phi0: [0.0, 0.0],
                force_map: ForceMap::Transpose,
                regressor: RegressorForm::Christoffel,
                torque_limit: None,
            },
            wall: WallParams {
                enabled: contact,
                position: 0.25,
                stiffness: 1000.0,
                damping: 0.0,
            },
            trajectory: if contact {
                TrajectoryParams {
                    center: [0.26, 0.403],
                    amplitude: [0.0, 0.05],
                    frequency: 3.0,
                    start: [0.2, 0.48],
                    elbow: Elbow::Up,
                }
            } else {
                TrajectoryParams {
                    center: [0.284, 0.403],
                    amplitude: [0.05, 0.05],
                    frequency: 3.0,
                    start: [0.255, 0.48],
                    elbow: Elbow::Up,
                }
            },
            sim: SimParams {
                duration: 5.0,
                dt: 1e-4,
                record_every: 10,
            },
        }
    }

    /// Parses a JSON parameter file: its `scenario` (if any) selects the preset, every other field
    /// overrides it. Errors give the line and column, or the field's dotted path.
    pub fn from_json(text: &str) -> Result<Params, ParamError> {
        let mut b = ParamsBuilder::new();
        b.merge_json_str(text)?;
        b.build()
    }

    /// Pretty JSON of every field, which [`Params::from_json`] reads back unchanged.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers, bools and enums cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The number of RK4 steps: `round(duration / dt)`.
    pub fn steps(&self) -> u64 {
        let n = libm::round(self.sim.duration / self.sim.dt);
        if n.is_finite() && n >= 1.0 {
            n as u64
        } else {
            1
        }
    }

    /// The number of recorded samples: every `record_every` steps, `t = 0` and the last step included.
    pub fn samples(&self) -> u64 {
        let n = self.steps();
        let every = u64::from(self.sim.record_every.max(1));
        n / every + 1 + u64::from(!n.is_multiple_of(every))
    }

    /// Checks every number against [`SPECS`] and the run against [`MAX_STEPS`] and [`MAX_SAMPLES`].
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in SPECS {
            let (values, n) = (spec.get)(self);
            for (i, &v) in values.iter().take(n).enumerate() {
                let Some(v) = v else { continue };
                let field = if n == 2 {
                    format!("{}[{}]", spec.path, i)
                } else {
                    spec.path.to_string()
                };
                if !v.is_finite() {
                    return Err(ParamError::NotFinite { field, value: v });
                }
                if !spec.range.contains(v) {
                    return Err(ParamError::OutOfRange {
                        field,
                        value: v,
                        range: spec.range,
                    });
                }
            }
        }
        let steps = libm::round(self.sim.duration / self.sim.dt);
        if steps.is_nan() || steps > MAX_STEPS as f64 {
            return Err(ParamError::TooManySteps {
                steps,
                max: MAX_STEPS,
            });
        }
        let samples = self.samples();
        if samples > MAX_SAMPLES {
            return Err(ParamError::TooManySamples {
                samples,
                max: MAX_SAMPLES,
            });
        }
        Ok(())
    }

    /// Reads one numeric field (or one element, `"impedance.stiffness[1]"`) by its dotted name.
    /// `None` for an unknown name, and for `controller.torque_limit` when it is off.
    pub fn number(&self, path: &str) -> Option<f64> {
        let (base, index) = split_index(path);
        let spec = spec(base)?;
        let (values, n) = (spec.get)(self);
        match (index, n) {
            (None, 1) => values[0],
            (Some(i), 2) if i < 2 => values[i],
            _ => None,
        }
    }
}

fn split_index(path: &str) -> (&str, Option<usize>) {
    if let Some(open) = path
        .strip_suffix(']')
        .and_then(|p| p.rfind('[').map(|i| (p, i)))
    {
        let (p, i) = open;
        if let Ok(idx) = p[i + 1..].parse::<usize>() {
            return (&p[..i], Some(idx));
        }
    }
    (path, None)
}

/// Builds [`Params`] from a preset and layers of overrides (a JSON file, `--set`, a URL query).
///
/// Every override is checked against the structure when it is added: an unknown name is an
/// error that names it. Types and ranges are checked by [`ParamsBuilder::build`].
#[derive(Clone, Debug, Default)]
pub struct ParamsBuilder {
    patches: Vec<(Vec<String>, Value)>,
}

impl ParamsBuilder {
    /// A builder with no override: it builds the paper-1 preset.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds every field of a JSON document (an object, nested as [`Params`]).
    pub fn merge_json_str(&mut self, text: &str) -> Result<(), ParamError> {
        let value: Value = serde_json::from_str(text).map_err(|e| {
            // serde_json's message ends with its own " at line L column C": keep only the words.
            let full = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            ParamError::Json {
                line: e.line(),
                column: e.column(),
                message: full.strip_suffix(&suffix).unwrap_or(&full).to_string(),
            }
        })?;
        if !value.is_object() {
            return Err(ParamError::WrongType {
                path: "(top level)".into(),
                message: "a parameter file is a JSON object".into(),
            });
        }
        self.merge_value(Vec::new(), value)
    }

    /// Sets one field by its dotted path. `raw` is parsed as JSON; text that is not JSON is taken
    /// as a string (`controller.force_map=inverse`).
    pub fn set(&mut self, path: &str, raw: &str) -> Result<(), ParamError> {
        let value =
            serde_json::from_str::<Value>(raw).unwrap_or_else(|_| Value::String(raw.into()));
        self.set_value(path, value)
    }

    /// Sets one field by its dotted path to a JSON value. `"a.b[1]"` sets one element of a pair.
    pub fn set_value(&mut self, path: &str, value: Value) -> Result<(), ParamError> {
        let (base, index) = split_index(path);
        let keys: Vec<String> = base.split('.').map(str::to_string).collect();
        if keys.iter().any(String::is_empty) {
            return Err(ParamError::UnknownField { path: path.into() });
        }
        match index {
            None => self.merge_value(keys, value),
            Some(i) => {
                check_path(&keys, path)?;
                let mut k = keys;
                k.push(format!("[{i}]"));
                check_element(&k, path)?;
                self.patches.push((k, value));
                Ok(())
            }
        }
    }

    fn merge_value(&mut self, prefix: Vec<String>, value: Value) -> Result<(), ParamError> {
        match value {
            Value::Object(map) if !is_leaf(&prefix) => {
                for (k, v) in map {
                    let mut p = prefix.clone();
                    p.push(k);
                    self.merge_value(p, v)?;
                }
                Ok(())
            }
            v => {
                let shown = prefix.join(".");
                check_path(&prefix, &shown)?;
                if prefix.len() == 1 && prefix[0] == "scenario" {
                    let name = v.as_str().unwrap_or_default();
                    Scenario::from_name(name).map_err(|_| ParamError::UnknownScenario {
                        name: if v.is_string() {
                            name.to_string()
                        } else {
                            v.to_string()
                        },
                    })?;
                }
                self.patches.push((prefix, v));
                Ok(())
            }
        }
    }

    /// The preset of the last `scenario` given (paper-1 if none), with every override applied,
    /// type-checked and validated.
    pub fn build(&self) -> Result<Params, ParamError> {
        let mut scenario = Scenario::Paper1;
        for (path, v) in &self.patches {
            if path.len() == 1 && path[0] == "scenario" {
                if let Some(s) = v.as_str() {
                    scenario = Scenario::from_name(s)?;
                }
            }
        }
        let mut tree =
            serde_json::to_value(Params::preset(scenario)).map_err(|e| ParamError::WrongType {
                path: "(preset)".into(),
                message: e.to_string(),
            })?;
        for (path, v) in &self.patches {
            let shown = display_path(path);
            let slot = slot_mut(&mut tree, path).ok_or(ParamError::UnknownField {
                path: shown.clone(),
            })?;
            *slot = v.clone();
        }
        let params: Params = serde_path_to_error::deserialize(tree).map_err(|e| {
            let path = e.path().to_string();
            ParamError::WrongType {
                path,
                message: e.into_inner().to_string(),
            }
        })?;
        params.validate()?;
        Ok(params)
    }
}

fn display_path(path: &[String]) -> String {
    let mut s = String::new();
    for k in path {
        if k.starts_with('[') {
            s.push_str(k);
        } else {
            if !s.is_empty() {
                s.push('.');
            }
            s.push_str(k);
        }
    }
    s
}

fn slot_mut<'a>(tree: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let mut node = tree;
    for k in path {
        node = if let Some(i) = k.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            node.as_array_mut()?.get_mut(i.parse::<usize>().ok()?)?
        } else {
            node.as_object_mut()?.get_mut(k)?
        };
    }
    Some(node)
}

/// The structure's shape: the preset serialised, used to reject unknown names early.
fn shape() -> Value {
    serde_json::to_value(Params::preset(Scenario::Paper1)).unwrap_or(Value::Object(Map::new()))
}

fn is_leaf(prefix: &[String]) -> bool {
    let mut tree = shape();
    match slot_mut(&mut tree, prefix) {
        Some(v) => !v.is_object(),
        None => true,
    }
}

fn check_path(keys: &[String], shown: &str) -> Result<(), ParamError> {
    let mut tree = shape();
    match slot_mut(&mut tree, keys) {
        Some(v) if !v.is_object() => Ok(()),
        Some(_) if keys.is_empty() => Ok(()),
        _ => Err(ParamError::UnknownField {
            path: shown.to_string(),
        }),
    }
}

fn check_element(keys: &[String], shown: &str) -> Result<(), ParamError> {
    let mut tree = shape();
    match slot_mut(&mut tree, keys) {
        Some(_) => Ok(()),
        None => Err(ParamError::UnknownField {
            path: shown.to_string(),
        }),
    }
}

/// The description of one numeric parameter: its dotted name, symbol, unit, allowed range.
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// Dotted name (MODEL.md Section 11).
    pub path: &'static str,
    /// The paper's symbol, plain text (`"gamma"`, `"Kd"`).
    pub symbol: &'static str,
    /// Unit, SI; `""` for a dimensionless number.
    pub unit: &'static str,
    /// The allowed range: validation rejects anything outside it.
    pub range: Range,
    /// What it means, one line.
    pub description: &'static str,
    /// Reads the value(s): up to two, and how many the field has (1 or 2).
    pub get: fn(&Params) -> ([Option<f64>; 2], usize),
}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamSpec")
            .field("path", &self.path)
            .field("unit", &self.unit)
            .field("range", &self.range)
            .finish()
    }
}

/// Finds the spec of a numeric field by its dotted name (without an `[i]` index).
pub fn spec(path: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.path == path)
}

macro_rules! one {
    ($($f:ident).+) => {
        |p: &Params| ([Some(p.$($f).+ as f64), None], 1)
    };
}
macro_rules! two {
    ($($f:ident).+) => {
        |p: &Params| ([Some(p.$($f).+[0]), Some(p.$($f).+[1])], 2)
    };
}

const fn open_closed(min: f64, max: f64) -> Range {
    Range {
        min,
        max,
        min_exclusive: true,
    }
}
const fn closed(min: f64, max: f64) -> Range {
    Range {
        min,
        max,
        min_exclusive: false,
    }
}

/// Every numeric parameter, with its range. The source of validation, of the CLI's `params`
/// listing and of the page's labels.
pub static SPECS: &[ParamSpec] = &[
    ParamSpec {
        path: "plant.l1",
        symbol: "l1",
        unit: "m",
        range: open_closed(0.0, 10.0),
        description: "true length of link 1",
        get: one!(plant.l1),
    },
    ParamSpec {
        path: "plant.l2",
        symbol: "l2",
        unit: "m",
        range: open_closed(0.0, 10.0),
        description: "true length of link 2",
        get: one!(plant.l2),
    },
    ParamSpec {
        path: "plant.m1",
        symbol: "m1",
        unit: "kg",
        range: open_closed(0.0, 1000.0),
        description: "true point mass at the end of link 1",
        get: one!(plant.m1),
    },
    ParamSpec {
        path: "plant.m2",
        symbol: "m2",
        unit: "kg",
        range: open_closed(0.0, 1000.0),
        description: "true point mass at the end of link 2",
        get: one!(plant.m2),
    },
    ParamSpec {
        path: "plant.g",
        symbol: "g",
        unit: "m/s^2",
        range: closed(0.0, 100.0),
        description: "true gravity",
        get: one!(plant.g),
    },
    ParamSpec {
        path: "plant.viscous",
        symbol: "Fd",
        unit: "N m s/rad",
        range: closed(0.0, 1000.0),
        description: "viscous friction per joint",
        get: two!(plant.viscous),
    },
    ParamSpec {
        path: "plant.coulomb",
        symbol: "fs",
        unit: "N m",
        range: closed(0.0, 1000.0),
        description: "Coulomb friction level per joint",
        get: two!(plant.coulomb),
    },
    ParamSpec {
        path: "plant.coulomb_smoothing",
        symbol: "v_s",
        unit: "rad/s",
        range: open_closed(0.0, 10.0),
        description: "smoothing velocity of fs tanh(v / v_s)",
        get: one!(plant.coulomb_smoothing),
    },
    ParamSpec {
        path: "plant.disturbance",
        symbol: "Td",
        unit: "N m",
        range: closed(-1000.0, 1000.0),
        description: "constant disturbance torque per joint",
        get: two!(plant.disturbance),
    },
    ParamSpec {
        path: "estimate.l1",
        symbol: "l1^",
        unit: "m",
        range: open_closed(0.0, 10.0),
        description: "estimated length of link 1",
        get: one!(estimate.l1),
    },
    ParamSpec {
        path: "estimate.l2",
        symbol: "l2^",
        unit: "m",
        range: open_closed(0.0, 10.0),
        description: "estimated length of link 2",
        get: one!(estimate.l2),
    },
    ParamSpec {
        path: "estimate.m1",
        symbol: "m1^",
        unit: "kg",
        range: closed(0.0, 1000.0),
        description: "estimated mass 1",
        get: one!(estimate.m1),
    },
    ParamSpec {
        path: "estimate.m2",
        symbol: "m2^",
        unit: "kg",
        range: closed(0.0, 1000.0),
        description: "estimated mass 2",
        get: one!(estimate.m2),
    },
    ParamSpec {
        path: "estimate.g",
        symbol: "g^",
        unit: "m/s^2",
        range: closed(0.0, 100.0),
        description: "estimated gravity",
        get: one!(estimate.g),
    },
    ParamSpec {
        path: "impedance.mass",
        symbol: "Md",
        unit: "kg",
        range: open_closed(0.0, 10000.0),
        description: "desired impedance mass per axis",
        get: two!(impedance.mass),
    },
    ParamSpec {
        path: "impedance.damping",
        symbol: "Bd",
        unit: "N s/m",
        range: closed(0.0, 1e6),
        description: "desired impedance damping per axis",
        get: two!(impedance.damping),
    },
    ParamSpec {
        path: "impedance.stiffness",
        symbol: "Kd",
        unit: "N/m",
        range: closed(0.0, 1e7),
        description: "desired impedance stiffness per axis",
        get: two!(impedance.stiffness),
    },
    ParamSpec {
        path: "impedance.force_reference",
        symbol: "F_ref",
        unit: "N",
        range: closed(-10000.0, 10000.0),
        description: "force reference along x in (14); 0 = pure impedance",
        get: one!(impedance.force_reference),
    },
    ParamSpec {
        path: "controller.gamma",
        symbol: "gamma",
        unit: "1/s",
        range: closed(0.0, 1e5),
        description: "gain on M^ S_q in (47)",
        get: one!(controller.gamma),
    },
    ParamSpec {
        path: "controller.alpha",
        symbol: "alpha",
        unit: "1/s",
        range: closed(0.0, 1e5),
        description: "slope of the sliding surface S_x = alpha e + edot (20)",
        get: one!(controller.alpha),
    },
    ParamSpec {
        path: "controller.rho",
        symbol: "rho",
        unit: "",
        range: closed(0.0, 1e4),
        description: "gain of the robust term u (39)",
        get: one!(controller.rho),
    },
    ParamSpec {
        path: "controller.epsilon",
        symbol: "epsilon",
        unit: "",
        range: closed(0.0, 1e4),
        description: "boundary-layer size of u (39)",
        get: one!(controller.epsilon),
    },
    ParamSpec {
        path: "controller.lambda",
        symbol: "lambda",
        unit: "N m",
        range: closed(0.0, 1e4),
        description: "boundary-layer size of u_r",
        get: one!(controller.lambda),
    },
    ParamSpec {
        path: "controller.beta",
        symbol: "beta",
        unit: "1/s",
        range: closed(0.0, 100.0),
        description: "decay rate of exp(-beta t) in u and u_r",
        get: one!(controller.beta),
    },
    ParamSpec {
        path: "controller.eta",
        symbol: "eta",
        unit: "N m",
        range: closed(0.0, 1e4),
        description: "bound on the unstructured uncertainty (robust controller)",
        get: one!(controller.eta),
    },
    ParamSpec {
        path: "controller.adaptation_gain",
        symbol: "Gamma_phi",
        unit: "",
        range: closed(0.0, 1e4),
        description: "adaptation gain of phi^ (57)",
        get: one!(controller.adaptation_gain),
    },
    ParamSpec {
        path: "controller.phi0",
        symbol: "phi^(0)",
        unit: "",
        range: closed(0.0, 1e4),
        description: "initial estimate phi^(0) (adaptive controller)",
        get: two!(controller.phi0),
    },
    ParamSpec {
        path: "controller.torque_limit",
        symbol: "tau_max",
        unit: "N m",
        range: open_closed(0.0, 1e6),
        description: "actuator saturation |tau_i| <= tau_max; null = none",
        get: |p: &Params| ([p.controller.torque_limit, None], 1),
    },
    ParamSpec {
        path: "wall.position",
        symbol: "x_w",
        unit: "m",
        range: closed(-10.0, 10.0),
        description: "position of the vertical wall",
        get: one!(wall.position),
    },
    ParamSpec {
        path: "wall.stiffness",
        symbol: "k_w",
        unit: "N/m",
        range: closed(0.0, 1e7),
        description: "stiffness of the wall",
        get: one!(wall.stiffness),
    },
    ParamSpec {
        path: "wall.damping",
        symbol: "b_w",
        unit: "N s/m",
        range: closed(0.0, 1e5),
        description: "damping of the wall",
        get: one!(wall.damping),
    },
    ParamSpec {
        path: "trajectory.center",
        symbol: "(cx, cy)",
        unit: "m",
        range: closed(-20.0, 20.0),
        description: "centre of the desired trajectory",
        get: two!(trajectory.center),
    },
    ParamSpec {
        path: "trajectory.amplitude",
        symbol: "(ax, ay)",
        unit: "m",
        range: closed(-20.0, 20.0),
        description: "amplitude of the desired trajectory",
        get: two!(trajectory.amplitude),
    },
    ParamSpec {
        path: "trajectory.frequency",
        symbol: "w",
        unit: "rad/s",
        range: closed(0.0, 1000.0),
        description: "angular frequency of the desired trajectory",
        get: one!(trajectory.frequency),
    },
    ParamSpec {
        path: "trajectory.start",
        symbol: "X(0)",
        unit: "m",
        range: closed(-20.0, 20.0),
        description: "initial end-effector position (arm at rest)",
        get: two!(trajectory.start),
    },
    ParamSpec {
        path: "sim.duration",
        symbol: "T",
        unit: "s",
        range: open_closed(0.0, 600.0),
        description: "simulated time",
        get: one!(sim.duration),
    },
    ParamSpec {
        path: "sim.dt",
        symbol: "dt",
        unit: "s",
        range: closed(1e-6, 0.1),
        description: "RK4 step",
        get: one!(sim.dt),
    },
    ParamSpec {
        path: "sim.record_every",
        symbol: "n_rec",
        unit: "steps",
        range: closed(1.0, 1e6),
        description: "record one sample every this many steps",
        get: one!(sim.record_every),
    },
];

/// A parameter that takes one of a few names (or a boolean), for listings and menus.
#[derive(Clone, Copy, Debug)]
pub struct ChoiceSpec {
    /// Dotted name.
    pub path: &'static str,
    /// The allowed values, as written in JSON (strings without their quotes).
    pub values: &'static [&'static str],
    /// What it means.
    pub description: &'static str,
}

/// Every parameter that is not a number.
pub static CHOICES: &[ChoiceSpec] = &[
    ChoiceSpec {
        path: "scenario",
        values: &["paper-1", "paper-2", "paper-3", "paper-4"],
        description: "the preset every other field overrides",
    },
    ChoiceSpec {
        path: "controller.kind",
        values: &["robust", "adaptive"],
        description: "robust controller (47) or adaptive robust controller (57)",
    },
    ChoiceSpec {
        path: "controller.force_map",
        values: &["transpose", "inverse"],
        description: "force feed-forward J^T Fe (physical) or J^-1 Fe (as printed in (26)-(28))",
    },
    ChoiceSpec {
        path: "controller.regressor",
        values: &["christoffel", "table3"],
        description: "regressor W: Christoffel form (Property 2 holds) or as printed in Table 3",
    },
    ChoiceSpec {
        path: "wall.enabled",
        values: &["true", "false"],
        description: "whether the wall is there",
    },
    ChoiceSpec {
        path: "trajectory.elbow",
        values: &["up", "down"],
        description: "elbow of the initial pose",
    },
];
