//! The closed loop as one ODE, integrated by classic fixed-step RK4 (docs/model.md §8), and
//! [`crate::simulate`], which runs it from start to end.
//!
//! The state is [`State`]: `q`, `qd`, the impedance filter's `y` and `ydot`, and `phi^` of
//! (57). In the continuous-time loop (the paper's, the default) the control law and the contact
//! force are evaluated at every RK4 stage ([`ClosedLoop::eval_at`]). In the sampled loop of docs/model.md §13 the controller
//! runs at the ticks only ([`ClosedLoop::control_at_tick`]) and its torque, `phi^_dot` and
//! measured force are held in between ([`ClosedLoop::eval_held`]). Step `k` is at `t = k dt`; a
//! sample is recorded every `record_every` steps, `t = 0` and the last step included. The
//! stepping itself lives in [`crate::stepper`] (with [`crate::simulate`], a stepper run from start to
//! end); no allocation happens inside the step loop but the
//! samples' own vector, which is reserved up front.

use nalgebra::{Matrix2, Vector2};

use crate::control::{
    Command, ControlError, Controller, Law, Observation, Planar, PlanarModel, PlanarPose,
};
use crate::dynamics::{Body, Friction};
use crate::environment::{contact_force, push_force, ExternalForce, NoForce};
use crate::error::SimError;
use crate::impedance::Filter;
use crate::kinematics::{inverse2, is_singular, Links, Trig};
use crate::params::Params;
use crate::record::{Sample, Terms};
use crate::regressor::{
    coriolis_times, gravity_from_params, inertia_from_params, param_vector, ParamVector,
};
use crate::trajectory::desired_at_phase;

/// The ODE state of the closed loop (docs/model.md §8), one named field per quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// Joint angles `q`, rad.
    pub q: Vector2<f64>,
    /// Joint velocities `qd`, rad/s.
    pub qd: Vector2<f64>,
    /// The impedance filter's offset `y` (14), m.
    pub y: Vector2<f64>,
    /// Its rate `ydot`, m/s.
    pub ydot: Vector2<f64>,
    /// The adaptive estimate `phi^` of (57) (constant for the other laws).
    pub phi: Vector2<f64>,
}

impl State {
    /// The number of scalars in the state.
    pub const LEN: usize = 10;

    /// The scalars' names, in the order of [`State::to_array`].
    pub const NAMES: [&'static str; State::LEN] = [
        "q1", "q2", "qd1", "qd2", "y1", "y2", "ydot1", "ydot2", "phi1", "phi2",
    ];

    /// The scalars in the order `[q1, q2, qd1, qd2, y1, y2, ydot1, ydot2, phi1, phi2]`.
    #[inline(always)]
    pub fn to_array(&self) -> [f64; State::LEN] {
        let (q, qd, y, yd, p) = (self.q, self.qd, self.y, self.ydot, self.phi);
        [
            q[0], q[1], qd[0], qd[1], y[0], y[1], yd[0], yd[1], p[0], p[1],
        ]
    }

    /// The state of scalars in the order of [`State::to_array`].
    pub fn from_array(a: [f64; State::LEN]) -> State {
        State {
            q: Vector2::new(a[0], a[1]),
            qd: Vector2::new(a[2], a[3]),
            y: Vector2::new(a[4], a[5]),
            ydot: Vector2::new(a[6], a[7]),
            phi: Vector2::new(a[8], a[9]),
        }
    }

    /// `self + h k`, field by field (an RK4 stage's state).
    #[inline(always)]
    pub fn axpy(&self, h: f64, k: &State) -> State {
        State {
            q: self.q + k.q * h,
            qd: self.qd + k.qd * h,
            y: self.y + k.y * h,
            ydot: self.ydot + k.ydot * h,
            phi: self.phi + k.phi * h,
        }
    }

    /// RK4's update, `self += h6 (k1 + 2 k2 + 2 k3 + k4)` with `h6 = dt / 6`.
    #[inline(always)]
    pub fn rk4_update(&mut self, h6: f64, k: [&State; 4]) {
        let [k1, k2, k3, k4] = k;
        let f = |s: Vector2<f64>,
                 a: Vector2<f64>,
                 b: Vector2<f64>,
                 c: Vector2<f64>,
                 d: Vector2<f64>| { s + (a + b * 2.0 + c * 2.0 + d) * h6 };
        self.q = f(self.q, k1.q, k2.q, k3.q, k4.q);
        self.qd = f(self.qd, k1.qd, k2.qd, k3.qd, k4.qd);
        self.y = f(self.y, k1.y, k2.y, k3.y, k4.y);
        self.ydot = f(self.ydot, k1.ydot, k2.ydot, k3.ydot, k4.ydot);
        self.phi = f(self.phi, k1.phi, k2.phi, k3.phi, k4.phi);
    }
}

/// Above this joint speed (rad/s) or filter offset (m) the run is said to have diverged.
pub const DIVERGED_SPEED: f64 = 1e4;
/// Above this impedance-filter offset `|y_i|` (m) the run is said to have diverged.
pub const DIVERGED_OFFSET: f64 = 1e3;

/// Everything one evaluation of the closed loop yields besides the derivative: what is recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// End-effector position `X` (true), m.
    pub x: Vector2<f64>,
    /// Desired `Xd`, m.
    pub xd: Vector2<f64>,
    /// Modified desired `Xt` (15), m.
    pub xt: Vector2<f64>,
    /// Environment force `Fe` (true: wall, push and external), N.
    pub fe: Vector2<f64>,
    /// Applied torque, N m.
    pub tau: Vector2<f64>,
    /// `S_q`, rad/s.
    pub s_q: Vector2<f64>,
    /// `V` (34), J.
    pub v: f64,
    /// `eta` or `eta^`, N m.
    pub eta: f64,
    /// The terms of (47).
    pub terms: Terms,
}

/// What the sensors would read of a state if they were perfect: the kinematics of the true pose
/// and the true environment force.
#[derive(Clone, Copy, Debug)]
pub struct Sensed {
    /// Trigonometry of `q`.
    pub trig: Trig,
    /// `X`, m.
    pub x: Vector2<f64>,
    /// `J`, m/rad.
    pub j: Matrix2<f64>,
    /// `Xdot = J qd`, m/s.
    pub xdot: Vector2<f64>,
    /// `Fe`: wall, push and external, N.
    pub fe: Vector2<f64>,
    /// `det J`, m^2.
    pub det: f64,
}

/// What the controller holds between two ticks of the sampled loop (docs/model.md §13):
/// the torque, `phi^_dot` and the measured force, with the rest of its output for recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    /// The law's command at the last tick (`tau` after any clamp).
    pub out: Command<Planar>,
    /// The measured force `Fe_m` that drives the impedance filter (14) until the next tick, N.
    pub fe_m: Vector2<f64>,
}

/// The closed loop: plant, wall, impedance filter, trajectory and controller, set up once.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    params: Params,
    links: Links,
    /// The plant's `p` of (59): its `M`, `C` and `G` (Property 3).
    plant: ParamVector,
    friction: Friction,
    filter: Filter,
    /// The control law (47), (57), the classical one or one from outside.
    law: Law,
    /// The controller's model of the arm, for a law's `M^`, `C^`, `G^`.
    model: PlanarModel,
    /// `(sin, cos)` of `w dt/2` and `w dt`, and `exp(-beta dt/2)`, `exp(-beta dt)`: the time terms
    /// of a step's later stages from its first ([`ClosedLoop::time_terms_after`]).
    shifts: [(f64, f64, f64); 2],
}

impl ClosedLoop {
    /// Sets up the loop for validated parameters, with the built-in law of `controller.kind`.
    pub fn new(params: &Params) -> ClosedLoop {
        ClosedLoop::with_law(params, Law::builtin(params))
    }

    /// Sets up the loop for validated parameters with the control law `law`: the plant, the
    /// sensors, the sampled loop, the wall, the push and the actuator's clamp are the same
    /// whatever the law.
    pub fn with_law(params: &Params, law: Law) -> ClosedLoop {
        let plant = Body::from(&params.plant);
        ClosedLoop {
            params: params.clone(),
            links: Links {
                l1: plant.l1,
                l2: plant.l2,
            },
            plant: param_vector(&plant),
            friction: Friction::new(&params.plant),
            filter: if law.uses_filter() {
                Filter::new(&params.impedance)
            } else {
                Filter::off(&params.impedance)
            },
            law,
            model: PlanarModel::new(&Body::from(&params.estimate)),
            shifts: [0.5, 1.0].map(|f| {
                let h = f * params.sim.dt;
                let (s, c) = crate::fastmath::sincos(params.trajectory.frequency * h);
                (s, c, crate::fastmath::exp(-params.controller.beta * h))
            }),
        }
    }

    /// The parameters the loop was set up with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The control law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// The initial state: inverse kinematics of `trajectory.start`, at rest, `y = 0`,
    /// `phi^ = phi0`. Errors for an unreachable or singular start.
    pub fn initial_state(&self) -> Result<State, SimError> {
        let tr = &self.params.trajectory;
        let q = self.links.inverse(tr.start, tr.elbow)?;
        let trig = Trig::new(&q);
        let det = self.links.det_jacobian(&trig);
        if is_singular(det) {
            return Err(SimError::Singular {
                t: 0.0,
                q1: q[0],
                q2: q[1],
                det,
            });
        }
        Ok(State {
            q,
            phi: self.params.controller.phi0.into(),
            ..State::default()
        })
    }

    /// What depends on time alone: the desired trajectory, `exp(-beta t)` and the push. RK4
    /// needs three distinct times per step, so this is computed three times, not four.
    pub fn time_terms(&self, t: f64) -> TimeTerms {
        let (s, c) = crate::fastmath::sincos(self.params.trajectory.frequency * t);
        TimeTerms {
            t,
            phase: (s, c),
            desired: desired_at_phase(&self.params.trajectory, s, c),
            decay: self.decay(t),
            push: push_force(&self.params.push, t),
        }
    }

    /// `exp(-beta t)`, the decay of the boundary layers of (39) and `u_r` (out of line: the step
    /// inlines the time terms around it).
    #[inline(never)]
    fn decay(&self, t: f64) -> f64 {
        crate::fastmath::exp(-self.params.controller.beta * t)
    }

    /// The time terms half a step (`which = 0`) or a whole step (`which = 1`) after `tt`, at
    /// `t`: the phase `w t` shifted by the angle-sum identities and `exp(-beta t)` by a factor,
    /// instead of evaluated again (within a few ulps of [`ClosedLoop::time_terms`]).
    #[inline(always)]
    pub fn time_terms_after(&self, tt: &TimeTerms, which: usize, t: f64) -> TimeTerms {
        let (sh, ch, eh) = self.shifts[which];
        let (s0, c0) = tt.phase;
        let (s, c) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
        TimeTerms {
            t,
            phase: (s, c),
            desired: desired_at_phase(&self.params.trajectory, s, c),
            decay: tt.decay * eh,
            push: push_force(&self.params.push, t),
        }
    }

    /// One evaluation of the continuous-time closed loop at time `t` (s), without an external
    /// force: the state's derivative and the outputs.
    pub fn eval(&self, t: f64, s: &State) -> Result<(State, Outputs), SimError> {
        self.eval_at(&self.law, &self.time_terms(t), s, trig_of(s), &NoForce)
            .map_err(|e| e.into_sim_error(t, s))
    }

    /// The kinematics and the environment force of the true state `s`: what perfect sensors read.
    #[inline(always)]
    pub fn sense<E: ExternalForce>(
        &self,
        tt: &TimeTerms,
        s: &State,
        trig: Trig,
        ext: &E,
    ) -> Result<Sensed, EvalError> {
        let det = self.links.det_jacobian(&trig);
        if is_singular(det) {
            return Err(EvalError::Singular { det });
        }
        let x = self.links.forward(&trig);
        let j = self.links.jacobian(&trig);
        let xdot = j * s.qd;
        let mut fe = contact_force(&self.params.wall, &x, &xdot);
        if let Some(p) = tt.push {
            fe += p;
        }
        if let Some(f) = ext.force(&x, &xdot) {
            fe += f;
        }
        Ok(Sensed {
            trig,
            x,
            j,
            xdot,
            fe,
            det,
        })
    }

    /// The control law from a measurement (`q`, `qd`, with `trig`, `x`, `j`, `xdot` of `q`;
    /// the force `fe`) and the controller's own exact state: the filter `y`, `ydot`, the time
    /// terms and `phi^`. Returns the command (its torque clamped to `controller.torque_limit`,
    /// the actuator's) and the filter's `yddot` (14).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn control<L: Controller<Planar> + ?Sized>(
        &self,
        law: &L,
        tt: &TimeTerms,
        m: &Sensed,
        q: Vector2<f64>,
        qd: Vector2<f64>,
        y: Vector2<f64>,
        ydot: Vector2<f64>,
        phi: Vector2<f64>,
    ) -> Result<(Command<Planar>, Vector2<f64>), EvalError> {
        // (14), (15)
        let yddot = self.filter.acceleration(&y, &ydot, &m.fe);
        let d = &tt.desired;
        let obs = Observation {
            t: tt.t,
            decay: tt.decay,
            q,
            qd,
            x: m.x,
            x_dot: m.xdot,
            xd: d.x,
            xd_dot: d.v,
            xd_ddot: d.a,
            xt: d.x - y,
            xt_dot: d.v - ydot,
            xt_ddot: d.a - yddot,
            fe: m.fe,
            j: m.j,
            jdot: self.links.jacobian_dot(&m.trig, &qd),
            pose: PlanarPose {
                trig: m.trig,
                det: m.det,
            },
            phi: phi.into(),
            model: &self.model,
        };
        let mut out = law.control(&obs)?;
        if let Some(limit) = self.params.controller.torque_limit {
            for i in 0..2 {
                out.tau[i] = out.tau[i].clamp(-limit, limit);
            }
        }
        Ok((out, yddot))
    }

    /// (1): `qdd = M^-1 (tau - C qd - G - Fd qd - Fs(qd) - Td - J^T Fe)` with the true `Fe`.
    #[inline(always)]
    fn plant_acceleration(
        &self,
        sensed: &Sensed,
        qd: &Vector2<f64>,
        tau: &Vector2<f64>,
    ) -> Result<Vector2<f64>, EvalError> {
        let trig = &sensed.trig;
        let m = inertia_from_params(&self.plant, trig);
        let rhs = tau
            - coriolis_times(&self.plant, trig, qd, qd)
            - gravity_from_params(&self.plant, trig)
            - self.friction.torque(qd)
            - sensed.j.transpose() * sensed.fe;
        let m_inv = inverse2(&m).ok_or(EvalError::InertiaSingular)?;
        Ok(m_inv * rhs)
    }

    /// One evaluation of the continuous-time loop (the controller at this stage, from perfect
    /// measurements) with the time terms computed beforehand.
    ///
    /// Inlined into the RK4 step natively; called on wasm32, where V8's code for the step with
    /// four inlined copies is slower (docs/performance.md).
    #[cfg_attr(not(target_arch = "wasm32"), inline(always))]
    #[cfg_attr(target_arch = "wasm32", inline(never))]
    pub fn eval_at<E: ExternalForce, L: Controller<Planar> + ?Sized>(
        &self,
        law: &L,
        tt: &TimeTerms,
        s: &State,
        trig: Trig,
        ext: &E,
    ) -> Result<(State, Outputs), EvalError> {
        let sensed = self.sense(tt, s, trig, ext)?;
        let (out, yddot) = self.control(law, tt, &sensed, s.q, s.qd, s.y, s.ydot, s.phi)?;
        let qdd = self.plant_acceleration(&sensed, &s.qd, &out.tau)?;
        Ok((
            derivative(s, qdd, yddot, out.phi_dot),
            outputs(tt, &sensed, &s.y, &out),
        ))
    }

    /// The controller of the sampled loop at a tick: from a (noisy, possibly delayed)
    /// measurement `q_m`, `qd_m`, `fe_m` and the exact filter state, time and `phi^` of `s`.
    pub fn control_at_tick(
        &self,
        tt: &TimeTerms,
        s: &State,
        q_m: [f64; 2],
        qd_m: [f64; 2],
        fe_m: [f64; 2],
    ) -> Result<Held, EvalError> {
        self.control_at_tick_with(&self.law, tt, s, q_m, qd_m, fe_m)
    }

    /// [`ClosedLoop::control_at_tick`] with the law `law`.
    pub fn control_at_tick_with<L: Controller<Planar> + ?Sized>(
        &self,
        law: &L,
        tt: &TimeTerms,
        s: &State,
        q_m: [f64; 2],
        qd_m: [f64; 2],
        fe_m: [f64; 2],
    ) -> Result<Held, EvalError> {
        let q = Vector2::new(q_m[0], q_m[1]);
        let qd = Vector2::new(qd_m[0], qd_m[1]);
        let trig = Trig::new(&q);
        let det = self.links.det_jacobian(&trig);
        if is_singular(det) {
            return Err(EvalError::Singular { det });
        }
        let j = self.links.jacobian(&trig);
        let m = Sensed {
            trig,
            x: self.links.forward(&trig),
            j,
            xdot: j * qd,
            fe: Vector2::new(fe_m[0], fe_m[1]),
            det,
        };
        let (out, _) = self.control(law, tt, &m, q, qd, s.y, s.ydot, s.phi)?;
        Ok(Held { out, fe_m: m.fe })
    }

    /// One evaluation of the sampled loop between ticks: the plant under the held torque and the
    /// true `Fe` of this stage, the filter (14) driven by the held `Fe_m`, `phi^` by the held
    /// `phi^_dot` (docs/model.md §13). Inlined natively, called on wasm32, as
    /// [`ClosedLoop::eval_at`].
    #[cfg_attr(not(target_arch = "wasm32"), inline(always))]
    #[cfg_attr(target_arch = "wasm32", inline(never))]
    pub fn eval_held<E: ExternalForce>(
        &self,
        tt: &TimeTerms,
        s: &State,
        trig: Trig,
        ext: &E,
        held: &Held,
    ) -> Result<(State, Outputs), EvalError> {
        let sensed = self.sense(tt, s, trig, ext)?;
        let yddot = self.filter.acceleration(&s.y, &s.ydot, &held.fe_m);
        let qdd = self.plant_acceleration(&sensed, &s.qd, &held.out.tau)?;
        Ok((
            derivative(s, qdd, yddot, held.out.phi_dot),
            outputs(tt, &sensed, &s.y, &held.out),
        ))
    }
}

/// The trigonometry of a state's joint angles.
#[inline(always)]
pub fn trig_of(s: &State) -> Trig {
    Trig::new(&s.q)
}

/// The trigonometry of a stage's state `x` from that of the step's state `s` ([`Trig::shifted`]).
#[inline(always)]
pub fn trig_after(base: &Trig, s: &State, x: &State) -> Trig {
    base.shifted(&(x.q - s.q), &x.q)
}

/// The state's derivative: `qd`, the plant's `qdd`, the filter's `ydot` and `yddot`, the law's
/// `phi^_dot`.
#[inline(always)]
fn derivative(s: &State, qdd: Vector2<f64>, yddot: Vector2<f64>, phi_dot: [f64; 2]) -> State {
    State {
        q: s.qd,
        qd: qdd,
        y: s.ydot,
        ydot: yddot,
        phi: phi_dot.into(),
    }
}

#[inline(always)]
fn outputs(tt: &TimeTerms, sensed: &Sensed, y: &Vector2<f64>, out: &Command<Planar>) -> Outputs {
    Outputs {
        x: sensed.x,
        xd: tt.desired.x,
        xt: tt.desired.x - y,
        fe: sensed.fe,
        tau: out.tau,
        s_q: out.s_q,
        v: out.v,
        eta: out.eta,
        terms: out.terms.map(Into::into),
    }
}

/// The time-dependent terms of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeTerms {
    /// Time, s.
    pub t: f64,
    /// `(sin w t, cos w t)` of the desired trajectory.
    pub phase: (f64, f64),
    /// `Xd` and its derivatives at `t`.
    pub desired: crate::trajectory::Desired,
    /// `exp(-beta t)`.
    pub decay: f64,
    /// The push of docs/model.md §14 at `t`, if one acts, N.
    pub push: Option<Vector2<f64>>,
}

/// Why one evaluation failed.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// `|det J| < 1e-6 m^2`.
    Singular {
        /// det J, m^2.
        det: f64,
    },
    /// The plant's inertia matrix could not be inverted.
    InertiaSingular,
    /// The control law failed (a law from outside: what it said).
    Controller(String),
}

impl From<ControlError> for EvalError {
    fn from(e: ControlError) -> EvalError {
        match e {
            ControlError::Singular { det } => EvalError::Singular { det },
            ControlError::SingularTask => {
                EvalError::Controller("the law found the pose singular for its task".into())
            }
            ControlError::Failed(message) => EvalError::Controller(message),
        }
    }
}

impl EvalError {
    /// The full error, with the time and the pose.
    pub fn into_sim_error(self, t: f64, s: &State) -> SimError {
        match self {
            EvalError::Singular { det } => SimError::Singular {
                t,
                q1: s.q[0],
                q2: s.q[1],
                det,
            },
            EvalError::InertiaSingular => SimError::Diverged {
                t,
                what: "the inertia matrix is singular".into(),
            },
            EvalError::Controller(message) => SimError::Controller { t, message },
        }
    }
}

/// The divergence check after each step: a state that is not finite, a joint speed above
/// [`DIVERGED_SPEED`] or a filter offset above [`DIVERGED_OFFSET`] ends the run, saying what and
/// when.
#[inline(always)]
pub(crate) fn check(t: f64, s: &State) -> Result<(), SimError> {
    // The common case in a few compares: `!(a <= limit)` is also true for a NaN. Infinities are
    // caught by the sum (an infinite or NaN entry makes it NaN or infinite).
    let sum = s.to_array().iter().fold(0.0, |acc, v| acc + v);
    let fine = sum.is_finite()
        && libm::fabs(s.qd[0]) <= DIVERGED_SPEED
        && libm::fabs(s.qd[1]) <= DIVERGED_SPEED
        && libm::fabs(s.y[0]) <= DIVERGED_OFFSET
        && libm::fabs(s.y[1]) <= DIVERGED_OFFSET;
    if fine {
        Ok(())
    } else {
        diverged(t, s)
    }
}

/// What [`check`] found wrong (out of line: the step loop never gets here but once).
#[cold]
#[inline(never)]
fn diverged(t: f64, s: &State) -> Result<(), SimError> {
    if let Some(i) = s.to_array().iter().position(|v| !v.is_finite()) {
        return Err(SimError::Diverged {
            t,
            what: format!("{} is not finite", State::NAMES[i]),
        });
    }
    let speed = libm::fabs(s.qd[0]).max(libm::fabs(s.qd[1]));
    if speed > DIVERGED_SPEED {
        return Err(SimError::Diverged {
            t,
            what: format!("a joint speed reached {speed:.3e} rad/s (limit {DIVERGED_SPEED:e})"),
        });
    }
    let offset = libm::fabs(s.y[0]).max(libm::fabs(s.y[1]));
    if offset > DIVERGED_OFFSET {
        return Err(SimError::Diverged {
            t,
            what: format!("the impedance filter offset reached {offset:.3e} m"),
        });
    }
    Ok(())
}

/// The recorded sample of a state and its outputs at time `t`.
pub(crate) fn sample(t: f64, s: &State, o: &Outputs) -> Sample {
    Sample {
        t,
        q: s.q.into(),
        qd: s.qd.into(),
        x: o.x.into(),
        xd: o.xd.into(),
        xt: o.xt.into(),
        e: (o.xt - o.x).into(),
        fe: o.fe.into(),
        tau: o.tau.into(),
        s: o.s_q.into(),
        v: o.v,
        eta: o.eta,
        terms: o.terms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resting() -> State {
        State::from_array([0.3, -1.2, 0.5, -0.5, 0.01, 0.0, 0.1, 0.0, 1.0, 2.0])
    }

    /// The typed state's stage and RK4 update are the scalar formulas `s_i + h k_i` and
    /// `s_i + h6 (k1_i + 2 k2_i + 2 k3_i + k4_i)` in index order, bit for bit.
    #[test]
    fn typed_steps_are_the_scalar_formulas() {
        let s = resting();
        let k: [State; 4] = [1.0, -2.5, 3.25, 0.125]
            .map(|f| State::from_array(std::array::from_fn(|i| f * (i as f64 + 0.3).sin() * 1e3)));
        let (a, h, h6) = (s.to_array(), 0.5e-4, 1e-4 / 6.0);
        let bits = |x: [f64; State::LEN]| x.map(f64::to_bits);
        let want: [f64; State::LEN] = std::array::from_fn(|i| a[i] + h * k[0].to_array()[i]);
        assert_eq!(bits(s.axpy(h, &k[0]).to_array()), bits(want));
        let [k1, k2, k3, k4] = k.map(|x| x.to_array());
        let want: [f64; State::LEN] =
            std::array::from_fn(|i| a[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        let mut next = s;
        next.rk4_update(h6, [&k[0], &k[1], &k[2], &k[3]]);
        assert_eq!(bits(next.to_array()), bits(want));
        assert_eq!(State::from_array(a), s);
    }

    /// The fast path of `check` and its exact cold path say the same: finite states within the
    /// limits pass (even one whose entries' sum overflows), and every kind of failure names the
    /// entry or the quantity.
    #[test]
    fn the_divergence_check() {
        assert_eq!(check(0.5, &resting()), Ok(()));
        let mut huge = resting();
        huge.q = Vector2::new(f64::MAX, f64::MAX); // the sum overflows; angles are not limited
        assert_eq!(check(0.5, &huge), Ok(()));
        huge.qd[0] = -DIVERGED_SPEED; // and the limits themselves are fine
        huge.y[1] = DIVERGED_OFFSET;
        assert_eq!(check(0.5, &huge), Ok(()));
        let what = |s: State| match check(0.25, &s) {
            Err(SimError::Diverged { t, what }) => {
                assert_eq!(t, 0.25);
                what
            }
            other => panic!("expected a divergence, got {other:?}"),
        };
        for (i, name) in State::NAMES.iter().enumerate() {
            let with = |v: f64| {
                let mut a = resting().to_array();
                a[i] = v;
                State::from_array(a)
            };
            assert_eq!(what(with(f64::NAN)), format!("{name} is not finite"));
            assert_eq!(
                what(with(f64::NEG_INFINITY)),
                format!("{name} is not finite")
            );
        }
        // Each joint's speed and each axis's offset on its own.
        for j in 0..2 {
            let mut fast = resting();
            fast.qd[j] = -1.5 * DIVERGED_SPEED;
            assert!(
                what(fast).starts_with("a joint speed reached 1.500e4"),
                "joint {j}"
            );
            fast.qd[j] = DIVERGED_SPEED; // at the limit: fine
            assert_eq!(check(0.25, &fast), Ok(()));
            let mut far = resting();
            far.y[j] = 2.0 * DIVERGED_OFFSET;
            far.qd[j] = DIVERGED_SPEED; // a speed at its limit is not what is wrong
            assert!(
                what(far).starts_with("the impedance filter offset reached 2.000e3"),
                "axis {j}"
            );
            far.y[j] = -DIVERGED_OFFSET; // at the limit: fine
            assert_eq!(check(0.25, &far), Ok(()));
        }
    }
}
