//! [`Stepper`]: the closed loop as a running object, advanced one chunk of steps at a time, with
//! an external end-effector force from the caller and parameters that may change mid-run.
//! [`crate::simulate`] is a stepper run from start to end without an external force, so the two
//! give the same bits.
//!
//! The stepper runs either loop:
//!
//! - **continuous** (`controller.rate_hz = null`, the paper's): RK4 with the controller evaluated
//!   at every stage from perfect measurements;
//! - **sampled** (docs/model.md §13): ticks at the steps `n = 0, k_c, 2 k_c, ...` with
//!   `k_c = 1 / (rate_hz dt)`. At a tick, before the step is taken (and before a sample at that
//!   step is recorded), the sensors measure the true state and force with noise (six standard
//!   normals per tick, in the order q1, q2, qd1, qd2, fe1, fe2), the measurement joins the
//!   history, and the controller acts on the measurement of `delay_ticks` ticks ago (tick 0's
//!   while there is no older one). Torque, `phi^_dot` and the measured force are held until the
//!   next tick (zero-order hold).
//!
//! ```
//! use impedance_core::environment::External;
//! use impedance_core::stepper::Stepper;
//! use impedance_core::{Params, Scenario};
//! let mut p = Params::preset(Scenario::Paper1);
//! p.trajectory.amplitude = [0.0, 0.0];
//! let mut arm = Stepper::new(&p).unwrap();
//! // Pull the end effector 5 cm to the right of where the arm is, through a 200 N/m spring.
//! let x0 = arm.sample_now(External::None).unwrap().x;
//! let hand = External::Spring { anchor: [x0[0] + 0.05, x0[1]], stiffness: 200.0, damping: 5.0 };
//! let mut last = None;
//! arm.advance(5_000, hand, |s| last = Some(s)).unwrap(); // 0.5 s
//! assert!(last.unwrap().x[0] > x0[0] + 0.01);
//! // Stiffen the impedance mid-run: the state carries on.
//! p.impedance.stiffness = [1000.0, 1000.0];
//! arm.set_params(&p).unwrap();
//! arm.advance(100, hand, |_| {}).unwrap();
//! assert!((arm.time() - 0.51).abs() < 1e-12);
//! ```

use std::collections::VecDeque;

use crate::control::{Controller, Law, Planar};
use crate::environment::{External, ExternalForce};
use crate::error::SimError;
use crate::kinematics::Trig;
use crate::noise::SplitMix64;
use crate::params::Params;
use crate::record::{Run, Sample};
use crate::sim::{check, sample, trig_after, trig_of, ClosedLoop, Held, State, TimeTerms};

/// One measurement of the sampled loop's sensors.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Measurement {
    q: [f64; 2],
    qd: [f64; 2],
    fe: [f64; 2],
}

/// The state of the sampled loop besides the ODE state: the tick clock, the sensors' noise
/// generator, the measurement history and the held output.
#[derive(Clone, Debug)]
struct Sampled {
    /// Steps per tick, `k_c`.
    steps_per_tick: u64,
    /// The step of the first tick of the current clock (ticks at `tick_base + i k_c`).
    tick_base: u64,
    delay: usize,
    sigma: [f64; 3],
    rng: SplitMix64,
    history: VecDeque<Measurement>,
    /// The held output and the step of the tick that computed it.
    held: Option<(u64, Held)>,
}

impl Sampled {
    fn new(p: &Params, steps_per_tick: u64, tick_base: u64) -> Sampled {
        let s = &p.sensor;
        Sampled {
            steps_per_tick,
            tick_base,
            delay: p.controller.delay_ticks as usize,
            sigma: [s.position_noise, s.velocity_noise, s.force_noise],
            rng: SplitMix64::new(s.seed),
            history: VecDeque::with_capacity(p.controller.delay_ticks as usize + 1),
            held: None,
        }
    }

    fn is_tick(&self, k: u64) -> bool {
        (k - self.tick_base).is_multiple_of(self.steps_per_tick)
    }

    /// Step 1 of docs/model.md §13: measure the true state and force with fresh noise, append
    /// to the history, and return the measurement the controller acts on (that of `delay` ticks
    /// ago, or the oldest kept).
    fn measure(&mut self, s: &State, fe: [f64; 2]) -> Measurement {
        let [sq, sqd, sf] = self.sigma;
        let mut z = [0.0; 6];
        for zi in &mut z {
            *zi = self.rng.normal();
        }
        let m = Measurement {
            q: [s.q[0] + sq * z[0], s.q[1] + sq * z[1]],
            qd: [s.qd[0] + sqd * z[2], s.qd[1] + sqd * z[3]],
            fe: [fe[0] + sf * z[4], fe[1] + sf * z[5]],
        };
        self.history.push_back(m);
        while self.history.len() > self.delay + 1 {
            self.history.pop_front();
        }
        // The front is tick k - delay once the history is full, tick 0's before that.
        self.history.front().copied().unwrap_or(m)
    }
}

/// What a change of parameters does to the sampled loop's tick clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Clock {
    /// The clock restarts at the current step: a tick now ([`Stepper::set_params`]).
    Restart,
    /// The clock and the held command carry on when the rate is unchanged
    /// ([`Stepper::change_params`]).
    Keep,
}

/// The closed loop, running. See the module documentation.
#[derive(Clone, Debug)]
pub struct Stepper {
    lp: ClosedLoop,
    s: State,
    /// Steps taken since the start.
    k: u64,
    /// `(k_base, t_base)`: `t = t_base + (k - k_base) dt` (a change of `dt` re-bases the clock).
    base: (u64, f64),
    dt: f64,
    record_every: u64,
    /// The time terms at the current step.
    tt: TimeTerms,
    sampled: Option<Sampled>,
    failed: Option<SimError>,
}

impl Stepper {
    /// The loop of `params` (validated first) at its initial state, `t = 0`, with the built-in
    /// law of `controller.kind`.
    pub fn new(params: &Params) -> Result<Stepper, SimError> {
        params.validate()?;
        Stepper::with_law(params, Law::builtin(params))
    }

    /// The loop of `params` (validated first) with the control law `law`
    /// ([`crate::control`]), at its initial state, `t = 0`.
    pub fn with_law(params: &Params, law: Law) -> Result<Stepper, SimError> {
        params.validate()?;
        let lp = ClosedLoop::with_law(params, law);
        let s = lp.initial_state()?;
        let tt = lp.time_terms(0.0);
        Ok(Stepper {
            sampled: params
                .steps_per_tick()
                .map(|steps| Sampled::new(params, steps, 0)),
            s,
            k: 0,
            base: (0, 0.0),
            dt: params.sim.dt,
            record_every: u64::from(params.sim.record_every),
            tt,
            lp,
            failed: None,
        })
    }

    /// New parameters for the running loop (validated first): gains, impedance, wall, model,
    /// sensors, rate, `dt`, ... take effect at once (a law from outside stays; a built-in one
    /// follows `controller.kind`); the state (`q`, `qd`, `y`, `ydot`, `phi^`)
    /// and the time carry on. The sampled loop's tick clock restarts at the current step (so the
    /// new controller acts now), keeping its noise generator and measurement history when the
    /// sensors' seed is unchanged. `trajectory.start` and `sim.duration` do not apply to a
    /// running loop.
    pub fn set_params(&mut self, params: &Params) -> Result<(), SimError> {
        self.replace_params(params, Clock::Restart)
    }

    /// New parameters for the running loop as an event of the run makes them (docs/model.md
    /// §8): as [`Stepper::set_params`], except that the sampled loop keeps its tick clock, its
    /// held command and its noise generator when its rate is unchanged, so that a change acts
    /// on the plant at once and on the controller at its next tick, as on a real robot. A new
    /// `sensor.seed` starts a new generator; a new rate restarts the clock.
    pub fn change_params(&mut self, params: &Params) -> Result<(), SimError> {
        self.replace_params(params, Clock::Keep)
    }

    fn replace_params(&mut self, params: &Params, clock: Clock) -> Result<(), SimError> {
        params.validate()?;
        let t = self.time();
        let old = self.lp.params().clone();
        let law = match self.lp.law() {
            Law::Custom(c) => Law::Custom(c.clone()),
            _ => Law::builtin(params),
        };
        self.lp = ClosedLoop::with_law(params, law);
        if params.sim.dt != self.dt {
            self.base = (self.k, t);
            self.dt = params.sim.dt;
        }
        self.record_every = u64::from(params.sim.record_every);
        self.tt = self.lp.time_terms(t);
        let keep = self.sampled.take();
        let same_seed = params.sensor.seed == old.sensor.seed;
        self.sampled = params.steps_per_tick().map(|steps| {
            let mut fresh = Sampled::new(params, steps, self.k);
            if let Some(prev) = keep {
                if clock == Clock::Keep && prev.steps_per_tick == steps {
                    fresh.tick_base = prev.tick_base;
                    fresh.held = prev.held;
                }
                if same_seed {
                    // `measure` trims the history to the new delay before it reads it.
                    fresh.rng = prev.rng;
                    fresh.history = prev.history;
                }
            }
            fresh
        });
        self.failed = None;
        Ok(())
    }

    /// The parameters in use.
    pub fn params(&self) -> &Params {
        self.lp.params()
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.time_of(self.k)
    }

    /// Steps taken since the start.
    pub fn steps(&self) -> u64 {
        self.k
    }

    /// The ODE state: `q`, `qd`, `y`, `ydot`, `phi^`.
    pub fn state(&self) -> &State {
        &self.s
    }

    /// The error that stopped the loop, if one did (a diverged or singular run stays stopped
    /// until [`Stepper::set_params`] or a new stepper).
    pub fn failure(&self) -> Option<&SimError> {
        self.failed.as_ref()
    }

    #[inline(always)]
    fn time_of(&self, k: u64) -> f64 {
        self.base.1 + (k - self.base.0) as f64 * self.dt
    }

    #[inline(always)]
    fn half_time_of(&self, k: u64) -> f64 {
        self.base.1 + ((k - self.base.0) as f64 + 0.5) * self.dt
    }

    /// The sample at the current time (running the tick that is due, in the sampled loop).
    pub fn sample_now(&mut self, ext: External) -> Result<Sample, SimError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let t = self.tt.t;
        let trig = trig_of(&self.s);
        let law = self.lp.law().clone();
        let out = match self.held(&law, &ext) {
            Ok(Some(held)) => self.lp.eval_held(&self.tt, &self.s, trig, &ext, &held),
            Ok(None) => self.lp.eval_at(&law, &self.tt, &self.s, trig, &ext),
            Err(e) => Err(e),
        };
        match out {
            Ok((_, o)) => Ok(sample(t, &self.s, &o)),
            Err(e) => Err(self.fail(e.into_sim_error(t, &self.s))),
        }
    }

    fn fail(&mut self, e: SimError) -> SimError {
        self.failed = Some(e.clone());
        e
    }

    /// The held output of the sampled loop at the current step, running the tick when one is
    /// due; `None` for the continuous loop.
    fn held<E: ExternalForce, L: Controller<Planar> + ?Sized>(
        &mut self,
        law: &L,
        ext: &E,
    ) -> Result<Option<Held>, crate::sim::EvalError> {
        let k = self.k;
        let Some(sm) = self.sampled.as_mut() else {
            return Ok(None);
        };
        match sm.held {
            Some((at, held)) if at == k || !sm.is_tick(k) => return Ok(Some(held)),
            _ => {}
        }
        // A tick: measure the true state and force, act on the (delayed) measurement.
        let sensed = self.lp.sense(&self.tt, &self.s, trig_of(&self.s), ext)?;
        let m = sm.measure(&self.s, sensed.fe.into());
        let held = self
            .lp
            .control_at_tick_with(law, &self.tt, &self.s, m.q, m.qd, m.fe)?;
        sm.held = Some((k, held));
        Ok(Some(held))
    }

    /// Advances the loop by `steps` RK4 steps with the external force `ext` (evaluated at every
    /// stage), calling `record` with every sample due (every `record_every` steps, counted from
    /// the start, before the step is taken). An error (divergence, singular pose) stops the
    /// loop and is returned, now and by every later call.
    pub fn advance(
        &mut self,
        steps: u64,
        ext: External,
        mut record: impl FnMut(Sample),
    ) -> Result<(), SimError> {
        self.advance_to(self.k + steps, &ext, &mut record)
    }

    /// [`Stepper::advance`]'s body, not generic: the recording callback is called through a
    /// pointer (once per recorded sample) and the external force is matched at every stage
    /// (External::None included), so that the module holds one loop per law rather than one
    /// per law, callback and force type (docs/performance.md, "Site size").
    fn advance_to(
        &mut self,
        end: u64,
        ext: &External,
        record: &mut dyn FnMut(Sample),
    ) -> Result<(), SimError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        // One copy of the loop per law, with the law inlined into its step.
        let law = self.lp.law().clone();
        let result = match &law {
            Law::Robust(c) => self.run(end, ext, c, record),
            Law::Adaptive(c) => self.run(end, ext, c, record),
            Law::Classical(c) => self.run(end, ext, c, record),
            Law::Custom(c) => self.run(end, ext, c.as_ref(), record),
        };
        result.map_err(|e| self.fail(e))
    }

    fn run<L: Controller<Planar> + ?Sized>(
        &mut self,
        end: u64,
        ext: &External,
        law: &L,
        record: &mut dyn FnMut(Sample),
    ) -> Result<(), SimError> {
        if self.sampled.is_some() {
            self.run_sampled(end, ext, law, record)
        } else {
            self.run_continuous(end, ext, law, record)
        }
    }

    /// The paper's continuous-time loop: the controller at every RK4 stage.
    fn run_continuous<L: Controller<Planar> + ?Sized>(
        &mut self,
        end: u64,
        ext: &External,
        law: &L,
        record: &mut dyn FnMut(Sample),
    ) -> Result<(), SimError> {
        let lp = &self.lp;
        let dt = self.dt;
        let h6 = dt / 6.0;
        let every = self.record_every;
        let mut s = self.s;
        let mut tt = self.tt;
        let mut k = self.k;
        let stage = |tt: &TimeTerms, x: &State, trig: Trig| {
            lp.eval_at(law, tt, x, trig, ext)
                .map_err(|e| e.into_sim_error(tt.t, x))
        };
        let result = (|| {
            while k < end {
                let t_next = self.time_of(k + 1);
                let tt_half = lp.time_terms_after(&tt, 0, self.half_time_of(k));
                let tt_next = lp.time_terms_after(&tt, 1, t_next);
                let trig = trig_of(&s);
                let (k1, out) = stage(&tt, &s, trig)?;
                if k.is_multiple_of(every) {
                    record(sample(tt.t, &s, &out));
                }
                let x2 = s.axpy(0.5 * dt, &k1);
                let (k2, _) = stage(&tt_half, &x2, trig_after(&trig, &s, &x2))?;
                let x3 = s.axpy(0.5 * dt, &k2);
                let (k3, _) = stage(&tt_half, &x3, trig_after(&trig, &s, &x3))?;
                let x4 = s.axpy(dt, &k3);
                let (k4, _) = stage(&tt_next, &x4, trig_after(&trig, &s, &x4))?;
                s.rk4_update(h6, [&k1, &k2, &k3, &k4]);
                k += 1;
                tt = lp.time_terms(t_next);
                check(t_next, &s)?;
            }
            Ok(())
        })();
        self.s = s;
        self.tt = tt;
        self.k = k;
        result
    }

    /// The sampled loop of docs/model.md §13: a tick when one is due, then RK4 under the hold.
    ///
    /// Its RK4 step is written out as in [`Stepper::run_continuous`], on purpose: one shared step
    /// taking the stage as a closure loses the stage's inlining (docs/performance.md).
    fn run_sampled<L: Controller<Planar> + ?Sized>(
        &mut self,
        end: u64,
        ext: &External,
        law: &L,
        record: &mut dyn FnMut(Sample),
    ) -> Result<(), SimError> {
        let dt = self.dt;
        let h6 = dt / 6.0;
        let every = self.record_every;
        while self.k < end {
            let k = self.k;
            let tt = self.tt;
            let s = self.s;
            let held = self
                .held(law, ext)
                .map_err(|e| e.into_sim_error(tt.t, &s))?
                .ok_or(SimError::Diverged {
                    t: tt.t,
                    what: "the sampled loop lost its clock".into(),
                })?;
            let lp = &self.lp;
            let stage = |tt: &TimeTerms, x: &State, trig: Trig| {
                lp.eval_held(tt, x, trig, ext, &held)
                    .map_err(|e| e.into_sim_error(tt.t, x))
            };
            let t_next = self.time_of(k + 1);
            let tt_half = lp.time_terms_after(&tt, 0, self.half_time_of(k));
            let tt_next = lp.time_terms_after(&tt, 1, t_next);
            let trig = trig_of(&s);
            let (k1, out) = stage(&tt, &s, trig)?;
            if k.is_multiple_of(every) {
                record(sample(tt.t, &s, &out));
            }
            let x2 = s.axpy(0.5 * dt, &k1);
            let (k2, _) = stage(&tt_half, &x2, trig_after(&trig, &s, &x2))?;
            let x3 = s.axpy(0.5 * dt, &k2);
            let (k3, _) = stage(&tt_half, &x3, trig_after(&trig, &s, &x3))?;
            let x4 = s.axpy(dt, &k3);
            let (k4, _) = stage(&tt_next, &x4, trig_after(&trig, &s, &x4))?;
            let mut next = s;
            next.rk4_update(h6, [&k1, &k2, &k3, &k4]);
            self.s = next;
            self.tt = lp.time_terms(t_next);
            self.k = k + 1;
            check(t_next, &self.s)?;
        }
        Ok(())
    }
}

/// Runs the parameters' simulation (validating them first).
pub fn simulate(params: &Params) -> Result<Run, SimError> {
    simulate_with_progress(params, |_| true)
}

/// Runs the parameters' simulation (validating them first) with the control law `law` in place
/// of `controller.kind`'s ([`crate::control`]); the same loop as [`simulate`] otherwise.
pub fn simulate_with_law(params: &Params, law: Law) -> Result<Run, SimError> {
    run_stepper(params, Stepper::with_law(params, law)?, |_| true)
}

/// Steps between two calls of the progress callback.
const PROGRESS_EVERY: u64 = 4096;

/// Runs the simulation, calling `progress(fraction done)` every few thousand steps; the run stops
/// with [`SimError::Cancelled`] when it returns `false`. The same loop as a
/// stepper advanced chunk by chunk without an external force.
pub fn simulate_with_progress(
    params: &Params,
    progress: impl FnMut(f64) -> bool,
) -> Result<Run, SimError> {
    run_stepper(params, Stepper::new(params)?, progress)
}

fn run_stepper(
    params: &Params,
    mut stepper: Stepper,
    mut progress: impl FnMut(f64) -> bool,
) -> Result<Run, SimError> {
    let n = params.steps();
    let schedule = params.event_schedule()?;
    let mut events = schedule.iter().peekable();
    let mut samples = Vec::with_capacity(params.samples() as usize);
    let mut done = 0;
    loop {
        // The events of this step boundary act before the step (and before its sample).
        while let Some(e) = events.next_if(|e| e.step == done) {
            stepper.change_params(&e.params)?;
        }
        if done >= n {
            break;
        }
        let next_event = events.peek().map_or(n, |e| e.step);
        let chunk = (n - done)
            .min(PROGRESS_EVERY - done % PROGRESS_EVERY)
            .min(next_event - done);
        stepper.advance(chunk, External::None, |s| samples.push(s))?;
        done += chunk;
        if done % PROGRESS_EVERY == 0 && done < n && !progress(done as f64 / n as f64) {
            return Err(SimError::Cancelled { t: stepper.time() });
        }
    }
    samples.push(stepper.sample_now(External::None)?);
    progress(1.0);
    Ok(Run {
        params: params.clone(),
        samples,
    })
}
