//! The closed loop as one ODE, integrated by classic fixed-step RK4 (MODEL.md Section 8).
//!
//! State `[q1, q2, qd1, qd2, y1, y2, ydot1, ydot2, phi1, phi2]`. The controller and the contact
//! force are evaluated at every RK4 stage (continuous-time control, as analysed in the paper).
//! Step `k` is at `t = k dt`; a sample is recorded every `record_every` steps, `t = 0` and the last
//! step included. No allocation happens inside the step loop but the samples' own vector, which
//! is reserved up front.

use nalgebra::Vector2;

use crate::controller::{ControlInput, Controller};
use crate::dynamics::{friction_and_disturbance, Body};
use crate::environment::contact_force;
use crate::error::SimError;
use crate::impedance::filter_acceleration;
use crate::kinematics::{inverse2, is_singular, Links, Trig};
use crate::params::Params;
use crate::record::{Run, Sample, Terms};
use crate::trajectory::desired;

/// Length of the ODE state.
pub const STATE_LEN: usize = 10;
/// The ODE state `[q1, q2, qd1, qd2, y1, y2, ydot1, ydot2, phi1, phi2]` (rad, rad/s, m, m/s, -).
pub type State = [f64; STATE_LEN];

/// Above this joint speed (rad/s) or filter offset (m) the run is said to have diverged.
pub const DIVERGED_SPEED: f64 = 1e4;
/// Above this impedance-filter offset `|y_i|` (m) the run is said to have diverged.
pub const DIVERGED_OFFSET: f64 = 1e3;

/// Everything one evaluation of the closed loop yields besides the derivative: what is recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Measured end-effector position `X`, m.
    pub x: Vector2<f64>,
    /// Desired `Xd`, m.
    pub xd: Vector2<f64>,
    /// Modified desired `Xt` (15), m.
    pub xt: Vector2<f64>,
    /// Contact force `Fe`, N.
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

/// The closed loop: plant, wall, impedance filter, trajectory and controller, set up once.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    params: Params,
    links: Links,
    plant: Body,
    controller: Controller,
}

impl ClosedLoop {
    /// Sets up the loop for validated parameters.
    pub fn new(params: &Params) -> ClosedLoop {
        let plant = Body::from(&params.plant);
        ClosedLoop {
            params: params.clone(),
            links: Links {
                l1: plant.l1,
                l2: plant.l2,
            },
            plant,
            controller: Controller::new(&params.controller, &Body::from(&params.estimate)),
        }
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
        let phi = self.params.controller.phi0;
        Ok([q[0], q[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, phi[0], phi[1]])
    }

    /// What depends on time alone: the desired trajectory and `exp(-beta t)`. RK4 needs three
    /// distinct times per step, so this is computed three times, not four.
    pub fn time_terms(&self, t: f64) -> TimeTerms {
        TimeTerms {
            t,
            desired: desired(&self.params.trajectory, t),
            decay: self.controller.decay(t),
        }
    }

    /// One evaluation of the closed loop at time `t` (s): the state's derivative and the outputs.
    pub fn eval(&self, t: f64, s: &State) -> Result<(State, Outputs), SimError> {
        self.eval_at(&self.time_terms(t), s)
            .map_err(|e| e.into_sim_error(t, s))
    }

    /// [`ClosedLoop::eval`] with the time terms computed beforehand.
    #[inline(always)]
    pub fn eval_at(&self, tt: &TimeTerms, s: &State) -> Result<(State, Outputs), EvalError> {
        let q = Vector2::new(s[0], s[1]);
        let qd = Vector2::new(s[2], s[3]);
        let y = Vector2::new(s[4], s[5]);
        let ydot = Vector2::new(s[6], s[7]);
        let phi = Vector2::new(s[8], s[9]);
        let trig = Trig::new(&q);
        let det = self.links.det_jacobian(&trig);
        if is_singular(det) {
            return Err(EvalError::Singular { det });
        }
        let x = self.links.forward(&trig);
        let j = self.links.jacobian(&trig);
        let jdot = self.links.jacobian_dot(&trig, &qd);
        let xdot = j * qd;
        let fe = contact_force(&self.params.wall, &x, &xdot);
        // (14), (15)
        let yddot = filter_acceleration(&self.params.impedance, &y, &ydot, &fe);
        let d = &tt.desired;
        let xt = d.x - y;
        let input = ControlInput {
            decay: tt.decay,
            trig,
            qd,
            x,
            xdot,
            j,
            jdot,
            fe,
            xt,
            xt_dot: d.v - ydot,
            xt_ddot: d.a - yddot,
            phi,
        };
        let out = self
            .controller
            .compute(&input)
            .ok_or(EvalError::Singular { det })?;
        // (1): M qdd = tau - C qd - G - Fd qd - Fs(qd) - Td - J^T Fe
        let m = self.plant.inertia(&trig);
        let rhs = out.tau
            - self.plant.coriolis(&trig, &qd) * qd
            - self.plant.gravity(&trig)
            - friction_and_disturbance(&self.params.plant, &qd)
            - j.transpose() * fe;
        let m_inv = inverse2(&m).ok_or(EvalError::InertiaSingular)?;
        let qdd = m_inv * rhs;
        let deriv = [
            qd[0],
            qd[1],
            qdd[0],
            qdd[1],
            ydot[0],
            ydot[1],
            yddot[0],
            yddot[1],
            out.phi_dot[0],
            out.phi_dot[1],
        ];
        Ok((
            deriv,
            Outputs {
                x,
                xd: d.x,
                xt,
                fe,
                tau: out.tau,
                s_q: out.s_q,
                v: out.v,
                eta: out.eta,
                terms: out.terms,
            },
        ))
    }
}

/// The time-dependent terms of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeTerms {
    /// Time, s.
    pub t: f64,
    /// `Xd` and its derivatives at `t`.
    pub desired: crate::trajectory::Desired,
    /// `exp(-beta t)`.
    pub decay: f64,
}

/// Why one evaluation failed (small and `Copy`, so the hot path returns it cheaply).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EvalError {
    /// `|det J| < 1e-6 m^2`.
    Singular {
        /// det J, m^2.
        det: f64,
    },
    /// The plant's inertia matrix could not be inverted.
    InertiaSingular,
}

impl EvalError {
    /// The full error, with the time and the pose.
    pub fn into_sim_error(self, t: f64, s: &State) -> SimError {
        match self {
            EvalError::Singular { det } => SimError::Singular {
                t,
                q1: s[0],
                q2: s[1],
                det,
            },
            EvalError::InertiaSingular => SimError::Diverged {
                t,
                what: "the inertia matrix is singular".into(),
            },
        }
    }
}

fn axpy(s: &State, h: f64, k: &State) -> State {
    let mut out = [0.0; STATE_LEN];
    for i in 0..STATE_LEN {
        out[i] = s[i] + h * k[i];
    }
    out
}

fn check(t: f64, s: &State) -> Result<(), SimError> {
    if let Some(i) = s.iter().position(|v| !v.is_finite()) {
        const NAMES: [&str; STATE_LEN] = [
            "q1", "q2", "qd1", "qd2", "y1", "y2", "ydot1", "ydot2", "phi1", "phi2",
        ];
        return Err(SimError::Diverged {
            t,
            what: format!("{} is not finite", NAMES[i]),
        });
    }
    let speed = libm::fabs(s[2]).max(libm::fabs(s[3]));
    if speed > DIVERGED_SPEED {
        return Err(SimError::Diverged {
            t,
            what: format!("a joint speed reached {speed:.3e} rad/s (limit {DIVERGED_SPEED:e})"),
        });
    }
    let offset = libm::fabs(s[4]).max(libm::fabs(s[5]));
    if offset > DIVERGED_OFFSET {
        return Err(SimError::Diverged {
            t,
            what: format!("the impedance filter offset reached {offset:.3e} m"),
        });
    }
    Ok(())
}

fn sample(t: f64, s: &State, o: &Outputs) -> Sample {
    Sample {
        t,
        q: [s[0], s[1]],
        qd: [s[2], s[3]],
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

/// Runs the parameters' simulation (validating them first).
pub fn simulate(params: &Params) -> Result<Run, SimError> {
    simulate_with_progress(params, |_| true)
}

/// Runs the simulation, calling `progress(fraction done)` every few thousand steps; the run stops
/// with [`SimError::Cancelled`] when it returns `false`.
pub fn simulate_with_progress(
    params: &Params,
    mut progress: impl FnMut(f64) -> bool,
) -> Result<Run, SimError> {
    params.validate()?;
    let lp = ClosedLoop::new(params);
    let mut s = lp.initial_state()?;
    let n = params.steps();
    let every = u64::from(params.sim.record_every);
    let dt = params.sim.dt;
    let h6 = dt / 6.0;
    let mut samples = Vec::with_capacity(params.samples() as usize);
    let mut tt = lp.time_terms(0.0);
    for k in 0..n {
        let t = k as f64 * dt;
        let t_next = (k + 1) as f64 * dt;
        let tt_half = lp.time_terms((k as f64 + 0.5) * dt);
        let tt_next = lp.time_terms(t_next);
        let stage =
            |tt: &TimeTerms, x: &State| lp.eval_at(tt, x).map_err(|e| e.into_sim_error(tt.t, x));
        let (k1, out) = stage(&tt, &s)?;
        if k % every == 0 {
            samples.push(sample(t, &s, &out));
        }
        let (k2, _) = stage(&tt_half, &axpy(&s, 0.5 * dt, &k1))?;
        let (k3, _) = stage(&tt_half, &axpy(&s, 0.5 * dt, &k2))?;
        let (k4, _) = stage(&tt_next, &axpy(&s, dt, &k3))?;
        tt = tt_next;
        for i in 0..STATE_LEN {
            s[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        check(t_next, &s)?;
        if (k + 1) % 4096 == 0 && !progress((k + 1) as f64 / n as f64) {
            return Err(SimError::Cancelled { t: t_next });
        }
    }
    let t_end = n as f64 * dt;
    let (_, out) = lp.eval(t_end, &s)?;
    samples.push(sample(t_end, &s, &out));
    progress(1.0);
    Ok(Run {
        params: params.clone(),
        samples,
    })
}
