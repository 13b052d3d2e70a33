//! [`ArmStepper`]: a URDF arm's closed loop as a running object, advanced by classic RK4 in chunks
//! of steps with an external force on the tool (the page's hand), and [`simulate_arm`], a stepper
//! run from start to end. Step `k` is at `t = k dt`; a sample is recorded every `record_every`
//! steps, `t = 0` and the last step included. Stepping allocates nothing but the samples' rows.
//!
//! With `controller.rate_hz` the loop is sampled (docs/model.md §13, as for the planar arm): at
//! the ticks `k = 0, k_c, 2 k_c, ...`, before the step (and before a sample at that step), the
//! sensors measure the true `q`, `qd`, `Fe` and `T_e` with noise (`2 n + 6` standard normals
//! per tick, in the order `q1..qn, qd1..qdn, fe1..fe3, te1..te3`, whatever the sigmas;
//! docs/model.md §18.8), the measurement joins the history, and the law acts on that of
//! `delay_ticks` ticks ago (tick 0's while there is none); its clamped torque, `phi^_dot`, the
//! measured force and the measured torque are held until the next tick.

use std::collections::VecDeque;

use super::closed_loop::{ArmEvalError, ArmExternal, ArmLoop, UrdfSource};
use super::params::ArmParams;
use super::record::{self, ArmRun};
use super::ArmError;
use crate::noise::SplitMix64;

/// The sampled loop's state besides the ODE's: the clock, the noise, the history, the hold.
#[derive(Clone, Debug)]
struct Sampled {
    steps_per_tick: u64,
    delay: usize,
    sigma: [f64; 4],
    rng: SplitMix64,
    /// Measurements `[q (n), qd (n), fe (3), te (3)]`, the newest last, at most `delay + 1`.
    history: VecDeque<Vec<f64>>,
    /// The measured force and torque held since the last tick, and that tick's step.
    held: Option<(u64, Held)>,
}

impl Sampled {
    fn new(p: &ArmParams, steps_per_tick: u64) -> Sampled {
        let s = &p.sensor;
        let delay = p.controller.delay_ticks as usize;
        Sampled {
            steps_per_tick,
            delay,
            sigma: [
                s.position_noise,
                s.velocity_noise,
                s.force_noise,
                s.torque_noise,
            ],
            rng: SplitMix64::new(s.seed),
            history: VecDeque::with_capacity(delay + 1),
            held: None,
        }
    }

    /// Step 1 of docs/model.md §13 (§18.8): the true `q`, `qd` (the first `2 n` of `s`), `fe`
    /// and `te` with fresh noise, appended to the history; the measurement the law acts on is
    /// the front.
    fn measure(&mut self, s: &[f64], n: usize, fe: [f64; 3], te: [f64; 3]) -> &[f64] {
        let [sq, sqd, sf, st] = self.sigma;
        // The oldest buffer is reused once the history is full: no allocation after that.
        let mut m = if self.history.len() > self.delay {
            self.history.pop_front().unwrap_or_default()
        } else {
            Vec::with_capacity(2 * n + 6)
        };
        m.clear();
        for i in 0..n {
            m.push(s[i] + sq * self.rng.normal());
        }
        for i in 0..n {
            m.push(s[n + i] + sqd * self.rng.normal());
        }
        for f in fe {
            m.push(f + sf * self.rng.normal());
        }
        for x in te {
            m.push(x + st * self.rng.normal());
        }
        self.history.push_back(m);
        // The front is tick k - delay once the history is full, tick 0's before that.
        self.history.front().map_or(&[], |v| v.as_slice())
    }
}

/// The sampled loop's held measurement: the force (N) and the torque (N m) on the tool.
type Held = ([f64; 3], [f64; 3]);

/// Above this joint speed (rad/s or m/s) the run has diverged.
pub const DIVERGED_SPEED: f64 = 1e4;
/// Above this impedance-filter offset (m) the run has diverged.
pub const DIVERGED_OFFSET: f64 = 1e3;

/// The loop, running.
pub struct ArmStepper {
    lp: ArmLoop,
    s: Vec<f64>,
    k: u64,
    dt: f64,
    every: u64,
    ks: [Vec<f64>; 4],
    x: Vec<f64>,
    sampled: Option<Sampled>,
    failed: Option<ArmError>,
}

impl ArmStepper {
    /// The loop of `params` (and `urdf` for a file's arm) at its start, `t = 0`.
    pub fn new(params: &ArmParams, urdf: Option<UrdfSource>) -> Result<ArmStepper, ArmError> {
        ArmStepper::from_loop(ArmLoop::new(params, urdf)?)
    }

    /// A stepper of a loop set up beforehand (for example with its own `p^`).
    pub fn from_loop(lp: ArmLoop) -> Result<ArmStepper, ArmError> {
        let params = lp.params().clone();
        let s = lp.initial_state();
        let len = s.len();
        let mut st = ArmStepper {
            dt: params.sim.dt,
            every: u64::from(params.sim.record_every),
            ks: std::array::from_fn(|_| vec![0.0; len]),
            x: vec![0.0; len],
            sampled: params.steps_per_tick().map(|k| Sampled::new(&params, k)),
            s,
            k: 0,
            lp,
            failed: None,
        };
        // A singular start is an error before any step.
        let mut k1 = std::mem::take(&mut st.ks[0]);
        let r = st.lp.eval(0.0, &st.s, &ArmExternal::None, &mut k1);
        st.ks[0] = k1;
        r.map_err(|e| st.error(e, 0.0))?;
        Ok(st)
    }

    /// The loop.
    pub fn closed_loop(&self) -> &ArmLoop {
        &self.lp
    }

    /// New parameters for the running loop ([`ArmLoop::set_params`]: gains, impedance, wall,
    /// push, plant and payload), validated first; the state and the time carry on. On an error
    /// nothing changes.
    pub fn set_params(&mut self, params: &ArmParams) -> Result<(), ArmError> {
        self.lp.set_params(params)
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// The ODE state `[q, qd, y, ydot, phi^, y_o, y_o_dot]`.
    pub fn state(&self) -> &[f64] {
        &self.s
    }

    fn error(&self, e: ArmEvalError, t: f64) -> ArmError {
        eval_error(e, t, &self.s, self.lp.model().n(), self.lp.params())
    }

    /// The sample at the current time, appended to `rows`.
    pub fn sample_now(&mut self, ext: ArmExternal, rows: &mut Vec<f64>) -> Result<(), ArmError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let t = self.time();
        let held = self.held(&ext).map_err(|e| self.error(e, t))?;
        let mut k1 = std::mem::take(&mut self.ks[0]);
        let r = match held {
            Some((fe_m, te_m)) => self.lp.eval_held(t, &self.s, &ext, fe_m, te_m, &mut k1),
            None => self.lp.eval(t, &self.s, &ext, &mut k1),
        };
        self.ks[0] = k1;
        r.map_err(|e| self.error(e, t))?;
        record::push_row(rows, t, &self.s, &self.lp);
        Ok(())
    }

    /// The sampled loop's held measured force and torque at the current step, running the tick
    /// when one is due (the law's command is left in the loop's outputs); `None` for the
    /// continuous loop.
    fn held(&mut self, ext: &ArmExternal) -> Result<Option<Held>, ArmEvalError> {
        let k = self.k;
        let t = self.time();
        let n = self.lp.model().n();
        let Some(sm) = self.sampled.as_mut() else {
            return Ok(None);
        };
        match sm.held {
            Some((at, h)) if at == k || !k.is_multiple_of(sm.steps_per_tick) => return Ok(Some(h)),
            _ => {}
        }
        let (fe, te) = self.lp.sense_wrench(t, &self.s, ext);
        let m = sm.measure(&self.s, n, fe, te);
        let (q_m, rest) = m.split_at(n);
        let (qd_m, w) = rest.split_at(n);
        let h = ([w[0], w[1], w[2]], [w[3], w[4], w[5]]);
        self.lp.control_at_tick(t, &self.s, q_m, qd_m, h.0, h.1)?;
        sm.held = Some((k, h));
        Ok(Some(h))
    }

    /// Advances by `steps` RK4 steps with the external force `ext` (at every stage), appending
    /// the samples due (before each step) to `rows`. An error stops the loop for good.
    pub fn advance(
        &mut self,
        steps: u64,
        ext: ArmExternal,
        rows: &mut Vec<f64>,
    ) -> Result<(), ArmError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let r = self.run(steps, &ext, rows);
        if let Err(e) = &r {
            self.failed = Some(e.clone());
        }
        r
    }

    /// `steps` RK4 steps: continuous (the law at every stage) or sampled (docs/model.md §13: a
    /// tick when one is due, then the stages under the hold).
    fn run(&mut self, steps: u64, ext: &ArmExternal, rows: &mut Vec<f64>) -> Result<(), ArmError> {
        for _ in 0..steps {
            let t = self.time();
            match self.held(ext).map_err(|e| self.error(e, t))? {
                None => self.rk4_step(rows, |lp, t, x, k| lp.eval(t, x, ext, k))?,
                Some((fe_m, te_m)) => {
                    self.rk4_step(rows, |lp, t, x, k| lp.eval_held(t, x, ext, fe_m, te_m, k))?
                }
            }
        }
        Ok(())
    }

    /// One classic RK4 step from step `k` (`t = k dt`) with the stage evaluation `eval(loop, t,
    /// x, dx)`, the sample at `t` appended to `rows` when due (after the first stage, whose
    /// outputs it records), then the divergence check.
    fn rk4_step(
        &mut self,
        rows: &mut Vec<f64>,
        mut eval: impl FnMut(&mut ArmLoop, f64, &[f64], &mut [f64]) -> Result<(), ArmEvalError>,
    ) -> Result<(), ArmError> {
        let dt = self.dt;
        let len = self.s.len();
        let n = self.lp.model().n();
        let t = self.k as f64 * dt;
        let th = (self.k as f64 + 0.5) * dt;
        let tn = (self.k + 1) as f64 * dt;
        let ArmStepper {
            lp,
            s,
            x,
            ks,
            k,
            every,
            ..
        } = self;
        let [k1, k2, k3, k4] = ks;
        let fail = |e: ArmEvalError, t: f64, st: &[f64], lp: &ArmLoop| {
            eval_error(e, t, st, n, lp.params())
        };
        eval(lp, t, s, k1).map_err(|e| fail(e, t, s, lp))?;
        if k.is_multiple_of(*every) {
            record::push_row(rows, t, s, lp);
        }
        for i in 0..len {
            x[i] = s[i] + 0.5 * dt * k1[i];
        }
        eval(lp, th, x, k2).map_err(|e| fail(e, th, x, lp))?;
        for i in 0..len {
            x[i] = s[i] + 0.5 * dt * k2[i];
        }
        eval(lp, th, x, k3).map_err(|e| fail(e, th, x, lp))?;
        for i in 0..len {
            x[i] = s[i] + dt * k3[i];
        }
        eval(lp, tn, x, k4).map_err(|e| fail(e, tn, x, lp))?;
        let h6 = dt / 6.0;
        for i in 0..len {
            s[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        *k += 1;
        check(tn, s, n)
    }
}

/// The run's error for a failed evaluation at `t` of the state `s`.
fn eval_error(e: ArmEvalError, t: f64, s: &[f64], n: usize, params: &ArmParams) -> ArmError {
    match e {
        ArmEvalError::Singular => ArmError::Singular {
            t,
            q: s[..n].to_vec(),
            threshold: params.robot.singular_threshold,
        },
        ArmEvalError::InertiaSingular => ArmError::Diverged {
            t,
            what: "the plant's inertia matrix is not positive definite".into(),
        },
        ArmEvalError::Controller(message) => ArmError::Controller { t, message },
    }
}

/// The divergence check after each step.
fn check(t: f64, s: &[f64], n: usize) -> Result<(), ArmError> {
    if let Some(i) = s.iter().position(|v| !v.is_finite()) {
        return Err(ArmError::Diverged {
            t,
            what: format!("state entry {i} is not finite"),
        });
    }
    let speed = s[n..2 * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if speed > DIVERGED_SPEED {
        return Err(ArmError::Diverged {
            t,
            what: format!("a joint speed reached {speed:.3e} (limit {DIVERGED_SPEED:e})"),
        });
    }
    let offset = s[2 * n..2 * n + 3]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if offset > DIVERGED_OFFSET {
        return Err(ArmError::Diverged {
            t,
            what: format!("the impedance filter offset reached {offset:.3e} m"),
        });
    }
    Ok(())
}

/// Runs a URDF arm's simulation from start to end (`urdf` for a file's arm).
pub fn simulate_arm(params: &ArmParams, urdf: Option<UrdfSource>) -> Result<ArmRun, ArmError> {
    run_to_end(ArmStepper::new(params, urdf)?)
}

/// Runs a stepper from its start to `sim.duration`.
pub fn run_to_end(mut st: ArmStepper) -> Result<ArmRun, ArmError> {
    let params = st.lp.params().clone();
    let steps = libm::round(params.sim.duration / params.sim.dt) as u64;
    let width = record::columns(st.lp.model()).len();
    let mut rows = Vec::with_capacity(width * (steps / st.every + 2) as usize);
    st.advance(steps, ArmExternal::None, &mut rows)?;
    st.sample_now(ArmExternal::None, &mut rows)?;
    Ok(ArmRun::new(&st.lp, rows))
}
