//! [`ArmLoop`]: a URDF arm's closed loop as one ODE (docs/model.md §18), set up once from
//! [`ArmParams`] and evaluated without allocating.
//!
//! State `[q (n), qd (n), y (3), ydot (3), phi^ (2), y_o (3), y_o_dot (3)]`. One evaluation at
//! `t`: the kinematics of `q`; the plane wall, the push and an external force on the tool; the
//! impedance filter (14) per translational axis driven by the force, and per rotational axis
//! driven by the push's torque `T_e`; the modified target `X~d = (p_d - y, Exp(-y_o) R_d)`
//! (docs/model.md §18.6); the controller; the plant
//! `M qdd = tau - C qd - G - Fv qd - Fc tanh(qd / v_s) - Td - J_v^T Fe - J_w^T T_e` with the
//! plant's `p` (the URDF's plus the payload).

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::params::{
    ArmControllerParams, ArmEstimateParams, ArmParams, ArmPlantParams, PlaneParams, Task,
    TorqueLimit,
};
use super::rotation::rotational_target;
use super::task::orientation_error;
use super::ArmError;
use crate::control::{
    Command, ControlError, Controller, Observation, Serial, SerialClassical, SerialModel,
    SerialPose, SerialRobust,
};
use crate::multibody::linalg::{cholesky, cholesky_solve};
use crate::multibody::{Data, Model, ModelOptions, SHIPPED};
use crate::params::ControllerKind;
use crate::params::ForceMap;

/// A force on the tool from outside the run (the page's hand, a test), evaluated at every stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmExternal {
    /// None.
    None,
    /// A constant force, N (world frame).
    Force([f64; 3]),
    /// A spring-damper from a hand at an anchor to the tool: the hand pulls the tool with
    /// `k (anchor - p) - b pdot`, so `Fe` (the force the tool exerts, as the wall's) gains
    /// `k (p - anchor) + b pdot`, as the planar arm's hand (docs/model.md §14).
    Spring {
        /// Where the spring is held, m.
        anchor: [f64; 3],
        /// Its stiffness, N/m.
        stiffness: f64,
        /// Its damping, N s/m.
        damping: f64,
    },
    /// A hand holding the tool in position and orientation ([`super::HandSpring`]): the
    /// force of `Spring`, and the torque `k_o e_h + b_o w` the tool exerts on it
    /// (docs/model.md §18.8).
    Hand(super::HandSpring),
}

impl ArmExternal {
    fn force(&self, p: &Vector3<f64>, pdot: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            ArmExternal::None => Vector3::zeros(),
            ArmExternal::Force(f) => Vector3::new(f[0], f[1], f[2]),
            ArmExternal::Spring {
                anchor,
                stiffness,
                damping,
            } => (p - Vector3::new(anchor[0], anchor[1], anchor[2])) * stiffness + pdot * damping,
            ArmExternal::Hand(h) => h.force(p, pdot),
        }
    }

    /// The torque the tool of rotation `r` turning at `w` exerts, N m (the hand's alone).
    fn torque(&self, r: &Matrix3<f64>, w: &Vector3<f64>) -> Option<Vector3<f64>> {
        match self {
            ArmExternal::Hand(h) => Some(h.torque(r, w)),
            _ => None,
        }
    }
}

/// Why one evaluation failed.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmEvalError {
    /// The task Jacobian is singular.
    Singular,
    /// The plant's `M` is not positive definite.
    InertiaSingular,
    /// The control law failed (a law from outside: what it said).
    Controller(String),
}

/// What one evaluation yields besides the derivative: what is recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmOutputs {
    /// Tool position, m.
    pub x: [f64; 3],
    /// Desired position p_d, m.
    pub xd: [f64; 3],
    /// Modified target p_d - y, m.
    pub xt: [f64; 3],
    /// Position error X~d - X, m.
    pub e: [f64; 3],
    /// Orientation error `sin(theta) k` (zero unless the task is the pose).
    pub e_o: [f64; 3],
    /// The force on the tool (wall, push, external), N.
    pub fe: [f64; 3],
    /// The tool's velocity, m/s.
    pub xdot: [f64; 3],
    /// The controller's command (its torque after the actuator's clamp, its terms before).
    pub control: Command<Serial>,
}

/// The built-in law of `controller.kind`: (47) or (57), or the classical law of docs/model.md §19.
#[derive(Clone, Debug)]
enum Builtin {
    Robust(SerialRobust),
    Classical(SerialClassical),
}

impl Builtin {
    fn new(params: &ArmParams, q_rest: &[f64]) -> Builtin {
        let (c, threshold) = (&params.controller, params.robot.singular_threshold);
        match c.kind {
            ControllerKind::Classical => Builtin::Classical(SerialClassical::new(
                &params.impedance,
                c,
                q_rest,
                threshold,
            )),
            ControllerKind::Robust | ControllerKind::Adaptive => {
                Builtin::Robust(SerialRobust::new(c, q_rest, threshold))
            }
        }
    }

    fn law(&self) -> &dyn Controller<Serial> {
        match self {
            Builtin::Robust(l) => l,
            Builtin::Classical(l) => l,
        }
    }
}

/// The observation's vectors and matrices, kept between evaluations so that building an
/// observation allocates nothing (they are moved into it and back).
#[derive(Clone, Debug)]
struct ObsBuffers {
    q: DVector<f64>,
    qd: DVector<f64>,
    task: [DVector<f64>; 9],
    j: DMatrix<f64>,
    jdot: DMatrix<f64>,
}

fn take<T: Clone>(slot: &mut T, empty: &T) -> T {
    std::mem::replace(slot, empty.clone())
}

/// The closed loop of a URDF arm, set up once.
pub struct ArmLoop {
    params: ArmParams,
    model: Arc<Model>,
    data: Data,
    p_plant: Vec<f64>,
    /// The controller's model: the arm with `p^`.
    estimate: SerialModel,
    /// Whether `p^` is the URDF's `p`, bit for bit: the plant's `M` then starts from the law's
    /// `M^` at the same `q` instead of a CRBA of its own.
    share_mass: bool,
    task: Task,
    m: usize,
    rows: [usize; 6],
    /// The built-in law of `controller.kind`.
    builtin: Builtin,
    /// A law from outside, in place of the built-in one.
    custom: Option<Arc<dyn Controller<Serial>>>,
    bufs: ObsBuffers,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    disturbance: Vec<f64>,
    inv_vs: f64,
    r_d: Matrix3<f64>,
    center: [f64; 3],
    normal: Vector3<f64>,
    limits: Vec<Option<f64>>,
    q0: Vec<f64>,
    q_rest: Vec<f64>,
    // Workspace.
    jlin: Vec<f64>,
    h: Vec<f64>,
    /// `J_w^T T_e` of the external torque.
    jtt: Vec<f64>,
    zeros: Vec<f64>,
    mchol: Vec<f64>,
    /// The outputs of the last evaluation.
    pub out: ArmOutputs,
}

/// A URDF given by the caller: its name (for errors) and text.
#[derive(Clone, Copy, Debug)]
pub struct UrdfSource<'a> {
    /// The file's name.
    pub name: &'a str,
    /// Its text.
    pub text: &'a str,
}

fn per_joint(v: &[f64], n: usize, field: &str) -> Result<Vec<f64>, ArmError> {
    match v.len() {
        0 => Ok(vec![0.0; n]),
        k if k == n => Ok(v.to_vec()),
        k => Err(ArmError::Setup(format!(
            "`{field}` has {k} entries; the arm has {n} joints (or give none)"
        ))),
    }
}

/// The per-joint torque limits of `controller.torque_limit` for `model`.
fn torque_limits(model: &Model, c: &ArmControllerParams) -> Result<Vec<Option<f64>>, ArmError> {
    let n = model.n();
    Ok(match &c.torque_limit {
        None => vec![None; n],
        Some(TorqueLimit::Named(_)) => model
            .joints
            .iter()
            .map(|j| j.limit.and_then(|l| l.effort))
            .collect(),
        Some(TorqueLimit::All(l)) => vec![Some(*l); n],
        Some(TorqueLimit::PerJoint(v)) => {
            model.check_len("controller.torque_limit", v.len())?;
            v.iter().map(|l| Some(*l)).collect()
        }
    })
}

/// The plant's `p`: the URDF's with the payload added to the last body.
fn plant_parameters(model: &Model, plant: &ArmPlantParams) -> Vec<f64> {
    let n = model.n();
    let mut p = model.p.clone();
    let payload = model.payload(plant.payload_mass, &plant.payload_offset);
    for (k, v) in payload.iter().enumerate() {
        p[10 * (n - 1) + k] += v;
    }
    p
}

/// Whether `a` and `b` are the same numbers, bit for bit.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The wall's unit normal (zero for a zero normal, which validation refuses for a wall in use).
fn unit_normal(wall: &PlaneParams) -> Vector3<f64> {
    let wn = wall.normal;
    let norm = libm::sqrt(wn[0] * wn[0] + wn[1] * wn[1] + wn[2] * wn[2]);
    if norm > 0.0 {
        Vector3::new(wn[0] / norm, wn[1] / norm, wn[2] / norm)
    } else {
        Vector3::zeros()
    }
}

/// The parameters of the controller's model: the arm's own, or those of `estimate.urdf` (a
/// shipped arm's name, or the file whose text is `text`) when its joints are the arm's.
fn estimate_parameters(
    model: &Model,
    e: &ArmEstimateParams,
    text: Option<UrdfSource>,
    opts: &ModelOptions,
) -> Result<Vec<f64>, ArmError> {
    let Some(name) = &e.urdf else {
        return Ok(model.p.clone());
    };
    let named =
        |e: crate::urdf::UrdfError| ArmError::Setup(format!("estimate.urdf = `{name}`: {e}"));
    let other = match text {
        Some(u) => Model::from_urdf(u.text, u.name, opts).map_err(named)?,
        None if SHIPPED.iter().any(|s| s.name == name) => {
            Model::shipped(name, opts).map_err(named)?
        }
        None => {
            return Err(ArmError::Setup(format!(
                "estimate.urdf = `{name}` is not a shipped arm ({}): give its file's text",
                SHIPPED.map(|s| s.name).join(", ")
            )))
        }
    };
    let names = |m: &Model| m.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
    if names(&other) != names(model) {
        return Err(ArmError::Setup(format!(
            "estimate.urdf = `{name}`: its chain's joints {:?} are not the arm's {:?}",
            names(&other),
            names(model)
        )));
    }
    Ok(other.p)
}

fn check_force_map(c: &ArmControllerParams) -> Result<(), ArmError> {
    if c.force_map == ForceMap::Inverse {
        return Err(ArmError::Setup(
            "controller.force_map = \"inverse\" is the planar arm's option; a URDF arm takes \"transpose\" or \"none\"".into(),
        ));
    }
    Ok(())
}

/// The first field of `new` that shapes a running loop and differs from `old`, if any: the arm,
/// its start, the estimate, the trajectory, the step and the recording.
fn fixed_field_changed(old: &ArmParams, new: &ArmParams) -> Option<&'static str> {
    let r = (&old.robot, &new.robot);
    [
        ("robot.model", r.0.model != r.1.model),
        ("robot.tool", r.0.tool != r.1.tool),
        ("robot.lock", r.0.lock != r.1.lock),
        ("robot.gravity", r.0.gravity != r.1.gravity),
        ("robot.task", r.0.task != r.1.task),
        (
            "robot.singular_threshold",
            r.0.singular_threshold != r.1.singular_threshold,
        ),
        ("robot.q0", r.0.q0 != r.1.q0),
        ("robot.q_rest", r.0.q_rest != r.1.q_rest),
        ("estimate", old.estimate != new.estimate),
        (
            "controller.phi0",
            old.controller.phi0 != new.controller.phi0,
        ),
        ("trajectory", old.trajectory != new.trajectory),
        ("sim.dt", old.sim.dt != new.sim.dt),
        (
            "controller.rate_hz",
            old.controller.rate_hz != new.controller.rate_hz,
        ),
        (
            "controller.delay_ticks",
            old.controller.delay_ticks != new.controller.delay_ticks,
        ),
        ("sensor", old.sensor != new.sensor),
        (
            // The classical law records other terms (docs/model.md §19): a run keeps its columns.
            "controller.kind",
            (old.controller.kind == ControllerKind::Classical)
                != (new.controller.kind == ControllerKind::Classical),
        ),
        (
            "sim.record_every",
            old.sim.record_every != new.sim.record_every,
        ),
    ]
    .into_iter()
    .find_map(|(name, changed)| changed.then_some(name))
}

impl ArmLoop {
    /// Sets up the loop of validated parameters: the model of `robot.model` (a shipped arm, or
    /// `urdf` when given), the plant's and the estimate's parameters, the start. An
    /// `estimate.urdf` names a shipped arm here; a file's needs [`ArmLoop::with_estimate`].
    pub fn new(params: &ArmParams, urdf: Option<UrdfSource>) -> Result<ArmLoop, ArmError> {
        ArmLoop::with_estimate(params, urdf, None)
    }

    /// As [`ArmLoop::new`], with the text of `estimate.urdf`'s file (docs/model.md §18.5): the
    /// controller's `p^` is that URDF's parameters times `estimate.mass_scale`. Its chain must
    /// be the arm's (the same joints by name, with the same locks and tool).
    pub fn with_estimate(
        params: &ArmParams,
        urdf: Option<UrdfSource>,
        estimate: Option<UrdfSource>,
    ) -> Result<ArmLoop, ArmError> {
        params.validate()?;
        let r = &params.robot;
        let opts = ModelOptions {
            tool: r.tool.clone(),
            lock: r
                .lock
                .as_ref()
                .map(|l| l.iter().map(|(k, v)| (k.clone(), *v)).collect()),
            gravity: r.gravity,
        };
        let model = match urdf {
            Some(u) => Model::from_urdf(u.text, u.name, &opts)?,
            None => Model::shipped(&r.model, &opts)?,
        };
        let n = model.n();
        let task = r
            .task
            .unwrap_or(if n >= 6 { Task::Pose } else { Task::Position });
        let m = task.dim();
        if n < m {
            return Err(ArmError::Setup(format!(
                "robot.task = {task:?} needs {m} joints; the arm has {n} (choose \"position\" or \"planar\")"
            )));
        }
        check_force_map(&params.controller)?;
        let rows = match task {
            Task::Pose => [0, 1, 2, 3, 4, 5],
            Task::Position => [0, 1, 2, 0, 0, 0],
            Task::Planar => [0, 1, 0, 0, 0, 0],
        };
        let q0 = match &r.q0 {
            Some(q) => {
                model.check_len("robot.q0", q.len())?;
                q.clone()
            }
            None => vec![0.0; n],
        };
        let limits = torque_limits(&model, &params.controller)?;
        let p_plant = plant_parameters(&model, &params.plant);
        // The estimate's chain is the arm's: its tool, and its locks (a shipped arm's own when
        // none are given).
        let shipped = SHIPPED.iter().find(|s| urdf.is_none() && s.name == r.model);
        let est_opts = ModelOptions {
            tool: Some(model.tool_link.clone()),
            lock: opts.lock.clone().or_else(|| {
                shipped.map(|s| s.lock.iter().map(|(k, v)| (k.to_string(), *v)).collect())
            }),
            gravity: opts.gravity,
        };
        let p_hat: Vec<f64> = estimate_parameters(&model, &params.estimate, estimate, &est_opts)?
            .iter()
            .map(|v| v * params.estimate.mass_scale)
            .collect();
        let normal = unit_normal(&params.wall);
        let mut data = Data::new(&model);
        // The start: q0, or inverse kinematics from it to trajectory.start.
        let q0 = match params.trajectory.start {
            None => q0,
            Some(target) => super::ik::solve(
                &model,
                &mut data,
                &q0,
                &target,
                rows,
                m,
                r.singular_threshold,
            )?,
        };
        model.forward(&mut data, &q0)?;
        let r_d = data.tool.e;
        let p0 = data.tool.r;
        let tr = &params.trajectory;
        let center = tr.center.unwrap_or_else(|| {
            std::array::from_fn(|i| p0[i] - tr.amplitude[i] * libm::sin(tr.phase[i]))
        });
        let q_rest = match &r.q_rest {
            Some(q) => {
                model.check_len("robot.q_rest", q.len())?;
                q.clone()
            }
            None => q0.clone(),
        };
        let builtin = Builtin::new(params, &q_rest);
        let pl = &params.plant;
        let model = Arc::new(model);
        let dv = |k: usize| DVector::zeros(k);
        Ok(ArmLoop {
            viscous: per_joint(&pl.viscous, n, "plant.viscous")?,
            coulomb: per_joint(&pl.coulomb, n, "plant.coulomb")?,
            disturbance: per_joint(&pl.disturbance, n, "plant.disturbance")?,
            inv_vs: 1.0 / pl.coulomb_smoothing,
            params: params.clone(),
            data,
            p_plant,
            share_mass: same_bits(&p_hat, &model.p),
            estimate: SerialModel::new(model.clone(), &p_hat),
            task,
            m,
            rows,
            builtin,
            custom: None,
            bufs: ObsBuffers {
                q: dv(n),
                qd: dv(n),
                task: std::array::from_fn(|_| dv(3)),
                j: DMatrix::zeros(6, n),
                jdot: DMatrix::zeros(6, n),
            },
            r_d,
            center,
            normal,
            limits,
            q0,
            q_rest,
            jlin: vec![0.0; 3 * n],
            h: vec![0.0; n],
            jtt: vec![0.0; n],
            zeros: vec![0.0; n],
            mchol: vec![0.0; n * n],
            out: ArmOutputs {
                x: [0.0; 3],
                xd: [0.0; 3],
                xt: [0.0; 3],
                e: [0.0; 3],
                e_o: [0.0; 3],
                fe: [0.0; 3],
                xdot: [0.0; 3],
                control: Command::torque(dv(n)),
            },
            model,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ArmParams {
        &self.params
    }

    /// The arm's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The plant's parameters (the URDF's with the payload).
    pub fn p_plant(&self) -> &[f64] {
        &self.p_plant
    }

    /// The controller's `p^`.
    pub fn p_hat(&self) -> &[f64] {
        self.estimate.p_hat()
    }

    /// The controller's model: the arm with `p^` ([`crate::control::Dynamics`]).
    pub fn estimate(&self) -> &SerialModel {
        &self.estimate
    }

    /// Runs the control law `law` in place of the built-in one of `controller.kind`
    /// ([`crate::control`]): the plant, the environment, the filter, the actuator's clamp and
    /// the recording stay the loop's. It stays through [`ArmLoop::set_params`].
    pub fn set_law(&mut self, law: Arc<dyn Controller<Serial>>) {
        self.custom = Some(law);
    }

    /// Replaces the controller's `p^` (10 n entries; for an estimate from a second URDF of the
    /// same chain, docs/model.md §18).
    pub fn set_p_hat(&mut self, p_hat: &[f64]) -> Result<(), ArmError> {
        let want = self.estimate.p_hat().len();
        if p_hat.len() != want {
            return Err(ArmError::Setup(format!(
                "p^ has {} entries; the arm needs {want}",
                p_hat.len(),
            )));
        }
        self.estimate = SerialModel::new(self.model.clone(), p_hat);
        self.share_mass = same_bits(p_hat, &self.model.p);
        Ok(())
    }

    /// New parameters for the running loop, validated first as at setup: the controller's gains,
    /// kind and options (`phi0` excepted), the impedance, the wall, the push and the plant
    /// (friction, disturbance, payload) take effect at the next evaluation. What shapes the loop
    /// (`robot`, `estimate`, `trajectory`, `controller.phi0`, `sim.dt`, `sim.record_every`) must
    /// be unchanged: an error names the first that is not. `sim.duration` does not apply to a
    /// running loop. On an error nothing changes.
    pub fn set_params(&mut self, params: &ArmParams) -> Result<(), ArmError> {
        params.validate()?;
        if let Some(field) = fixed_field_changed(&self.params, params) {
            return Err(ArmError::Setup(format!(
                "`{field}` cannot change in a running loop; set up a new one"
            )));
        }
        check_force_map(&params.controller)?;
        let n = self.model.n();
        let pl = &params.plant;
        let limits = torque_limits(&self.model, &params.controller)?;
        let viscous = per_joint(&pl.viscous, n, "plant.viscous")?;
        let coulomb = per_joint(&pl.coulomb, n, "plant.coulomb")?;
        let disturbance = per_joint(&pl.disturbance, n, "plant.disturbance")?;
        self.builtin = Builtin::new(params, &self.q_rest);
        self.limits = limits;
        self.viscous = viscous;
        self.coulomb = coulomb;
        self.disturbance = disturbance;
        self.inv_vs = 1.0 / pl.coulomb_smoothing;
        self.p_plant = plant_parameters(&self.model, pl);
        self.normal = unit_normal(&params.wall);
        self.params = params.clone();
        Ok(())
    }

    /// Whether the law in force runs the impedance filter (14) (docs/model.md §19: the classical
    /// law does not; its `y` stays zero and `X~d = Xd`).
    fn filtered(&self) -> bool {
        match &self.custom {
            Some(c) => c.uses_filter(),
            None => self.builtin.law().uses_filter(),
        }
    }

    /// The recorded columns of this loop's law ([`super::record::columns_for`]).
    pub fn columns(&self) -> Vec<String> {
        super::record::columns_for(&self.model, self.params.controller.kind)
    }

    /// The per-joint torque limits in force.
    pub fn limits(&self) -> &[Option<f64>] {
        &self.limits
    }

    /// The desired position's centre, m.
    pub fn center(&self) -> [f64; 3] {
        self.center
    }

    /// The length of the ODE state, `2 n + 14`: `[q, qd, y, ydot, phi^, y_o, y_o_dot]`.
    pub fn state_len(&self) -> usize {
        2 * self.model.n() + 14
    }

    /// The initial state: the start at rest, `y = 0`, `phi^ = phi0`, `y_o = 0`.
    pub fn initial_state(&self) -> Vec<f64> {
        let n = self.model.n();
        let mut s = vec![0.0; 2 * n + 14];
        s[..n].copy_from_slice(&self.q0);
        s[2 * n + 6] = self.params.controller.phi0[0];
        s[2 * n + 7] = self.params.controller.phi0[1];
        s
    }

    /// The desired position, velocity and acceleration at `t`: `c + a sin(w t + phi)`.
    pub fn desired(&self, t: f64) -> [[f64; 3]; 3] {
        let tr = &self.params.trajectory;
        let w = tr.frequency;
        let mut out = [[0.0; 3]; 3];
        for i in 0..3 {
            let (s, c) = libm::sincos(w * t + tr.phase[i]);
            let a = tr.amplitude[i];
            out[0][i] = self.center[i] + a * s;
            out[1][i] = a * w * c;
            out[2][i] = -a * w * w * s;
        }
        out
    }

    /// One evaluation of the continuous loop at `t` of the state `s` (the law at this stage,
    /// from perfect measurements): the derivative into `ds`, the outputs into [`ArmLoop::out`].
    pub fn eval(
        &mut self,
        t: f64,
        s: &[f64],
        ext: &ArmExternal,
        ds: &mut [f64],
    ) -> Result<(), ArmEvalError> {
        self.eval_with(t, s, ext, None, ds)
    }

    /// One evaluation of the sampled loop between ticks (docs/model.md §§13, 18.8): the plant
    /// at the true state under the last tick's held torque and `phi^_dot` ([`ArmLoop::out`]'s
    /// command, which [`ArmLoop::control_at_tick`] set) and the true external torque, the
    /// filter (14) driven by the held measured force `fe_m` (N) and the rotational filter by
    /// the held measured torque `te_m` (N m).
    pub fn eval_held(
        &mut self,
        t: f64,
        s: &[f64],
        ext: &ArmExternal,
        fe_m: [f64; 3],
        te_m: [f64; 3],
        ds: &mut [f64],
    ) -> Result<(), ArmEvalError> {
        self.eval_with(t, s, ext, Some((fe_m, te_m)), ds)
    }

    /// The kinematics of `q` along `qd` into the workspace: the tool's position, rotation,
    /// velocity and angular velocity.
    fn kinematics(
        &mut self,
        q: &[f64],
        qd: &[f64],
    ) -> (Vector3<f64>, Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let model = &self.model;
        let data = &mut self.data;
        // Lengths are fixed at setup: these cannot fail.
        let _ = model.forward(data, q);
        model.jacobian(data);
        let twist = model.jacobian_dot(data, qd).unwrap_or([0.0; 6]);
        (
            data.tool.r,
            data.tool.e,
            Vector3::new(twist[0], twist[1], twist[2]),
            Vector3::new(twist[3], twist[4], twist[5]),
        )
    }

    /// The force on the tool at `t`: the plane wall, the push and the external force.
    fn environment(
        &self,
        t: f64,
        p: &Vector3<f64>,
        pdot: &Vector3<f64>,
        ext: &ArmExternal,
    ) -> Vector3<f64> {
        let pw = &self.params.wall;
        let mut fe = ext.force(p, pdot);
        if pw.enabled {
            let d = self
                .normal
                .dot(&(p - Vector3::new(pw.point[0], pw.point[1], pw.point[2])));
            if d > 0.0 {
                let f = pw.stiffness * d + pw.damping * self.normal.dot(pdot);
                if f > 0.0 {
                    fe += self.normal * f;
                }
            }
        }
        let push = &self.params.push;
        if t >= push.start && t < push.start + push.duration {
            fe += Vector3::new(push.force[0], push.force[1], push.force[2]);
        }
        fe
    }

    /// The torque on the tool at `t`, N m (world frame): the push's (docs/model.md §18.8), what
    /// a perfect wrist sensor reads.
    pub fn torque(&self, t: f64) -> [f64; 3] {
        let push = &self.params.push;
        if t >= push.start && t < push.start + push.duration {
            push.torque
        } else {
            [0.0; 3]
        }
    }

    /// The rotational filter per world axis driven by the torque `te` (docs/model.md §18.6):
    /// `y_o_ddot = (T_e - B_o y_o_dot - K_o y_o) / M_o` (zero for a law without the filter),
    /// and the modified rotational target with its exact angular velocity and acceleration.
    fn rot_filter(&self, yo: &[f64], yod: &[f64], te: &[f64; 3]) -> ([f64; 3], RotTarget) {
        let imp = &self.params.impedance;
        let mut ydd = [0.0; 3];
        if self.filtered() {
            for i in 0..3 {
                ydd[i] = (te[i] - imp.rot_damping[i] * yod[i] - imp.rot_stiffness[i] * yo[i])
                    / imp.rot_mass[i];
            }
        }
        let y = [yo[0], yo[1], yo[2]];
        let yd = [yod[0], yod[1], yod[2]];
        let (r, w, w_dot) = rotational_target(&self.r_d, &y, &yd, &ydd);
        (
            ydd,
            RotTarget {
                r,
                w,
                w_dot,
                torque: *te,
            },
        )
    }

    /// What perfect sensors read of the state `s` at `t`: the true force on the tool, N.
    pub fn sense(&mut self, t: f64, s: &[f64], ext: &ArmExternal) -> [f64; 3] {
        self.sense_wrench(t, s, ext).0
    }

    /// What a perfect wrist sensor reads of the state `s` at `t`: the true force (N) and
    /// torque (N m) on the tool (docs/model.md §18.8).
    pub fn sense_wrench(&mut self, t: f64, s: &[f64], ext: &ArmExternal) -> ([f64; 3], [f64; 3]) {
        let n = self.model.n();
        let (p, rot, pdot, w) = self.kinematics(&s[..n], &s[n..2 * n]);
        let fe = self.environment(t, &p, &pdot, ext);
        ([fe[0], fe[1], fe[2]], self.torque_on(t, &rot, &w, ext))
    }

    /// The torque on the tool at `t` of rotation `rot` turning at `w`, N m: the push's and
    /// the hand's (docs/model.md §18.8).
    fn torque_on(
        &self,
        t: f64,
        rot: &Matrix3<f64>,
        w: &Vector3<f64>,
        ext: &ArmExternal,
    ) -> [f64; 3] {
        let mut te = self.torque(t);
        if let Some(h) = ext.torque(rot, w) {
            for i in 0..3 {
                te[i] += h[i];
            }
        }
        te
    }

    /// The filter (14) per translational axis driven by `fe`, and the modified target (15):
    /// `(yddot, X~d, X~d_dot, X~d_ddot)`.
    /// Without the filter (a law that has none) `yddot = 0`, so `y` stays zero.
    fn filter(&self, des: &[[f64; 3]; 3], y: &[f64], yd: &[f64], fe: &[f64; 3]) -> [[f64; 3]; 4] {
        let imp = &self.params.impedance;
        let mut ydd = [0.0; 3];
        let on = self.filtered();
        for i in (0..3).filter(|_| on) {
            ydd[i] =
                (fe[i] - imp.force_reference[i] - imp.damping[i] * yd[i] - imp.stiffness[i] * y[i])
                    / imp.mass[i];
        }
        let mut xt_dot = [0.0; 3];
        let mut xt_ddot = [0.0; 3];
        let mut xt = [0.0; 3];
        for i in 0..3 {
            xt[i] = des[0][i] - y[i];
            xt_dot[i] = des[1][i] - yd[i];
            xt_ddot[i] = des[2][i] - ydd[i];
        }
        [ydd, xt, xt_dot, xt_ddot]
    }

    /// The sampled loop's tick (docs/model.md §13, step 2; §18.8): the law from the
    /// measurement `q_m`, `qd_m`, `fe_m` (N), `te_m` (N m) and the controller's own exact state
    /// of `s` (the filters' `y`, `ydot`, `y_o`, `y_o_dot`, the time and `phi^`). The command
    /// (its torque clamped) is left in [`ArmLoop::out`] to be held until the next tick.
    pub fn control_at_tick(
        &mut self,
        t: f64,
        s: &[f64],
        q_m: &[f64],
        qd_m: &[f64],
        fe_m: [f64; 3],
        te_m: [f64; 3],
    ) -> Result<(), ArmEvalError> {
        let n = self.model.n();
        let rest = &s[2 * n..];
        let des = self.desired(t);
        let (p, rot, pdot, w) = self.kinematics(q_m, qd_m);
        let [_, xt, xt_dot, xt_ddot] = self.filter(&des, &rest[0..3], &rest[3..6], &fe_m);
        let phi = [rest[6], rest[7]];
        // The measured torque, as the force (docs/model.md §18.8).
        let (_, rt) = self.rot_filter(&rest[8..11], &rest[11..14], &te_m);
        let k = Kinematics { p, rot, pdot, w };
        self.run_law(
            t,
            q_m,
            qd_m,
            &k,
            &des,
            [xt, xt_dot, xt_ddot],
            &rt,
            fe_m,
            phi,
            n,
        )
    }

    /// The law on an observation of `q`, `qd` (whose kinematics `k` are in the workspace), the
    /// desired and modified targets and the force `fe`; the command into [`ArmLoop::out`], its
    /// torque checked and clamped to the actuator's limits.
    /// `n` is the arm's number of joints.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run_law(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        k: &Kinematics,
        des: &[[f64; 3]; 3],
        target: [[f64; 3]; 3],
        rt: &RotTarget,
        fe: [f64; 3],
        phi: [f64; 2],
        n: usize,
    ) -> Result<(), ArmEvalError> {
        let [xt, xt_dot, xt_ddot] = target;
        let (p, rot, pdot, w) = (k.p, k.rot, k.pdot, k.w);
        let (e_o, e_o_dot) = orientation_error(&rt.r, &rt.w, &rot, &w);
        let decay = libm::exp(-self.params.controller.beta * t);
        let data = &self.data;
        // The observation, from buffers moved in and back.
        let b = &mut self.bufs;
        b.q.copy_from_slice(q);
        b.qd.copy_from_slice(qd);
        let vectors = [
            [p[0], p[1], p[2]],
            [pdot[0], pdot[1], pdot[2]],
            des[0],
            des[1],
            des[2],
            xt,
            xt_dot,
            xt_ddot,
            fe,
        ];
        for (v, x) in b.task.iter_mut().zip(vectors) {
            v.copy_from_slice(&x);
        }
        for i in 0..n {
            for r in 0..6 {
                b.j[(r, i)] = data.j[r * n + i];
                b.jdot[(r, i)] = data.jdot[r * n + i];
            }
        }
        let ev = DVector::zeros(0);
        let em = DMatrix::zeros(0, 0);
        let [x0, x1, x2, x3, x4, x5, x6, x7, x8] = &mut b.task;
        let m3 = |a: &Matrix3<f64>| std::array::from_fn(|i| std::array::from_fn(|k| a[(i, k)]));
        let obs = Observation {
            t,
            decay,
            q: take(&mut b.q, &ev),
            qd: take(&mut b.qd, &ev),
            x: take(x0, &ev),
            x_dot: take(x1, &ev),
            xd: take(x2, &ev),
            xd_dot: take(x3, &ev),
            xd_ddot: take(x4, &ev),
            xt: take(x5, &ev),
            xt_dot: take(x6, &ev),
            xt_ddot: take(x7, &ev),
            fe: take(x8, &ev),
            j: take(&mut b.j, &em),
            jdot: take(&mut b.jdot, &em),
            pose: SerialPose {
                task: self.task,
                m: self.m,
                rows: self.rows,
                rotation: m3(&rot),
                rotation_d: m3(&rt.r),
                omega: [w[0], w[1], w[2]],
                e_o: [e_o[0], e_o[1], e_o[2]],
                e_o_dot: [e_o_dot[0], e_o_dot[1], e_o_dot[2]],
                omega_t: [rt.w[0], rt.w[1], rt.w[2]],
                omega_t_dot: [rt.w_dot[0], rt.w_dot[1], rt.w_dot[2]],
                torque: rt.torque,
            },
            phi,
            model: &self.estimate,
        };
        // The workspace holds the kinematics of `q`: the estimate's model reuses them.
        self.estimate.share_kinematics(data, q);
        let law: &dyn Controller<Serial> = match &self.custom {
            Some(c) => c.as_ref(),
            None => self.builtin.law(),
        };
        let result = law.control_into(&obs, &mut self.out.control);
        // The buffers back.
        b.q = obs.q;
        b.qd = obs.qd;
        for (slot, v) in b.task.iter_mut().zip([
            obs.x,
            obs.x_dot,
            obs.xd,
            obs.xd_dot,
            obs.xd_ddot,
            obs.xt,
            obs.xt_dot,
            obs.xt_ddot,
            obs.fe,
        ]) {
            *slot = v;
        }
        b.j = obs.j;
        b.jdot = obs.jdot;
        result.map_err(|e| match e {
            ControlError::Singular { .. } | ControlError::SingularTask => ArmEvalError::Singular,
            ControlError::Failed(m) => ArmEvalError::Controller(m),
        })?;
        let c = &mut self.out.control;
        if c.tau.len() != n || !c.tau.iter().all(|x| x.is_finite()) {
            return Err(ArmEvalError::Controller(format!(
                "the law's torque {:?} is not {n} finite numbers",
                c.tau.as_slice()
            )));
        }
        // The actuator's clamp, per joint.
        for (tau, limit) in c.tau.iter_mut().zip(&self.limits) {
            if let Some(l) = *limit {
                *tau = tau.clamp(-l, l);
            }
        }
        Ok(())
    }

    /// One evaluation at `t` of the state `s`: continuous (`held = None`: the law at this
    /// stage) or between the sampled loop's ticks (`held = Some((fe_m, te_m))`).
    fn eval_with(
        &mut self,
        t: f64,
        s: &[f64],
        ext: &ArmExternal,
        held: Option<([f64; 3], [f64; 3])>,
        ds: &mut [f64],
    ) -> Result<(), ArmEvalError> {
        // The Panda's n = 7 as a copy whose short loops the compiler unrolls for the constant:
        // the same operations in the same order, the same bits.
        match self.model.n() {
            7 => self.eval_of(t, s, ext, held, ds, 7),
            n => self.eval_of(t, s, ext, held, ds, n),
        }
    }

    /// [`ArmLoop::eval_with`] for the arm's `n` joints.
    #[inline(always)]
    fn eval_of(
        &mut self,
        t: f64,
        s: &[f64],
        ext: &ArmExternal,
        held: Option<([f64; 3], [f64; 3])>,
        ds: &mut [f64],
        n: usize,
    ) -> Result<(), ArmEvalError> {
        let (q, rest) = s.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let y = &rest[0..3];
        let yd = &rest[3..6];
        let phi = [rest[6], rest[7]];
        let des = self.desired(t);
        let (p, rot, pdot, w) = self.kinematics(q, qd);
        let fe = self.environment(t, &p, &pdot, ext);
        let fe3 = [fe[0], fe[1], fe[2]];
        // (14), (15) per translational axis, driven by the force the controller measured.
        let [ydd, xt, xt_dot, xt_ddot] =
            self.filter(&des, y, yd, held.as_ref().map_or(&fe3, |h| &h.0));
        let mut e = [0.0; 3];
        for i in 0..3 {
            e[i] = xt[i] - p[i];
        }
        // The rotational filter, driven by the torque the controller measured; the plant by
        // the true one.
        let te = self.torque_on(t, &rot, &w, ext);
        let (yodd, rt) = self.rot_filter(
            &rest[8..11],
            &rest[11..14],
            held.as_ref().map_or(&te, |h| &h.1),
        );
        let torqued = te.iter().any(|v| *v != 0.0);
        self.jlin.copy_from_slice(&self.data.j[..3 * n]);
        if torqued {
            for i in 0..n {
                self.jtt[i] = (0..3).map(|r| self.data.j[(r + 3) * n + i] * te[r]).sum();
            }
        }
        if held.is_none() {
            let k = Kinematics { p, rot, pdot, w };
            self.run_law(t, q, qd, &k, &des, [xt, xt_dot, xt_ddot], &rt, fe3, phi, n)?;
        }
        // The plant (1): M qdd = tau - (C qd + G) - friction - J^T Fe, with the plant's
        // `M = M(p) + m J_c^T J_c`: the URDF's (the law's `M^` at this `q` when `p^` is the
        // URDF's `p`) and the payload, a point mass (docs/model.md §18).
        let model = &self.model;
        let shared = self.share_mass && self.estimate.mass_at(q, &mut self.mchol);
        let data = &mut self.data;
        if !shared {
            model.crba(data, &model.p);
            self.mchol.copy_from_slice(&data.m);
        }
        let pl = &self.params.plant;
        if pl.payload_mass != 0.0 {
            model.add_point_mass(data, pl.payload_mass, &pl.payload_offset, &mut self.mchol);
        }
        let _ = model.rnea(data, &self.p_plant, qd, &self.zeros, &mut self.h);
        let tau = &self.out.control.tau;
        let qdd = &mut ds[n..2 * n];
        for i in 0..n {
            let jtf: f64 = (0..3).map(|r| self.jlin[r * n + i] * fe[r]).sum();
            qdd[i] = tau[i]
                - self.h[i]
                - self.viscous[i] * qd[i]
                - self.coulomb[i] * crate::fastmath::tanh(qd[i] * self.inv_vs)
                - self.disturbance[i]
                - jtf;
            if torqued {
                qdd[i] -= self.jtt[i];
            }
        }
        if !cholesky(&mut self.mchol, n) {
            return Err(ArmEvalError::InertiaSingular);
        }
        cholesky_solve(&self.mchol, n, qdd);
        ds[..n].copy_from_slice(qd);
        ds[2 * n..2 * n + 3].copy_from_slice(yd);
        ds[2 * n + 3..2 * n + 6].copy_from_slice(&ydd);
        ds[2 * n + 6..2 * n + 8].copy_from_slice(&self.out.control.phi_dot);
        ds[2 * n + 8..2 * n + 11].copy_from_slice(&rest[11..14]);
        ds[2 * n + 11..2 * n + 14].copy_from_slice(&yodd);
        let (e_o, _) = orientation_error(&rt.r, &rt.w, &rot, &w);
        let o = &mut self.out;
        o.x = [p[0], p[1], p[2]];
        o.xd = des[0];
        o.xt = xt;
        o.e = e;
        o.e_o = if self.task == Task::Pose {
            [e_o[0], e_o[1], e_o[2]]
        } else {
            [0.0; 3]
        };
        o.fe = fe3;
        o.xdot = [pdot[0], pdot[1], pdot[2]];
        Ok(())
    }
}

/// The modified rotational target `Exp(-y_o) R_d` with its angular velocity and acceleration
/// (world frame), and the torque that drives it, N m.
struct RotTarget {
    r: Matrix3<f64>,
    w: Vector3<f64>,
    w_dot: Vector3<f64>,
    torque: [f64; 3],
}

/// The tool's kinematics at one state: position, rotation, velocity, angular velocity.
struct Kinematics {
    p: Vector3<f64>,
    rot: Matrix3<f64>,
    pdot: Vector3<f64>,
    w: Vector3<f64>,
}
