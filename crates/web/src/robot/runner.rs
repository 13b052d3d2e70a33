//! A URDF arm's runs, every one in the worker: each change of the setup is an input; while one
//! run computes, later inputs wait and the newest goes next (newest input wins). The answer's
//! rows become an [`ArmRun`] beside a loop of the same parameters built here (its model draws
//! the 3-D view).
//!
//! **Previews** (issue 18 item 5: a slider answered within 100 ms, the exact run within 1 s of
//! rest). A Panda's exact 5 s run takes about 130 ms in the worker, longer than the answer may
//! wait, so while a control moves the worker computes the run with a coarser RK4 step
//! ([`preview_of`]), badged "preview", and the exact run follows once the controls are quiet
//! for [`QUIET_MS`]. When to send what is the pure [`Plan`]: an answer is shown only when it is
//! newer than the run on screen (a later input, or the exact run of the one previewed), so no
//! preview ever replaces a newer exact run.

use std::rc::Rc;
use std::time::Duration;

use impedance_core::arm::{ArmParams, ArmRun};
use impedance_core::params::ControllerKind;
use leptos::leptos_dom::helpers::TimeoutHandle;
use leptos::prelude::*;

use crate::browser::now_ms;
use crate::frames::{Cause, Frames};
use crate::state::{ArmShown, Lab};
use crate::worker::{self, WorkerClient};

use super::loop_of;
use super::setup::{ArmSetup, Robot, UrdfFile};

/// The preview's RK4 step under the robust (47) and adaptive (57) laws, s. Their impedance
/// filter and `gamma M^ S_q` act in acceleration, so no fast mode appears at the joints: the
/// 4 ms runs of `panda-free`, `panda-table`, `panda-adaptive` and the UR5 stay within 0.02 mm
/// and 0.2 mrad of the 1 ms runs at the presets, within 1 mm at every slider's end but `rho`
/// (13 mm at 1) and `eta` (37 mrad at 20); 10 ms diverges (docs/performance.md, "URDF arms in
/// the page", 2026-12-22 third session).
pub const PREVIEW_DT: f64 = 4e-3;

/// The preview's step under the classical law (docs/model.md §19), s: its `J^T Bd J` damping
/// acts on the wrist's small inertia, a fast mode that 4 ms steps already misplace by 15 mm
/// and 70 mrad; 2 ms steps stay within 0.01 mm of the 1 ms run at the presets.
pub const PREVIEW_DT_CLASSICAL: f64 = 2e-3;

/// The controls are at rest when no input came for this long, ms: the exact run is then asked
/// for (it waits for the preview in flight, at most one).
pub const QUIET_MS: f64 = 150.0;

/// An exact run measured at most this long in the worker goes without a preview, ms: it
/// answers as fast as a preview would (a short run, a small arm).
pub const EXACT_BUDGET_MS: f64 = 40.0;

/// The preview of a URDF arm's run: the RK4 step raised to [`PREVIEW_DT`] (classical law:
/// [`PREVIEW_DT_CLASSICAL`]); for a sampled loop, to the largest step at most that long that
/// is a whole fraction of the control period. Samples are kept as far apart as the exact
/// run's, at least one step. `None` when the step is already that coarse: the exact run is
/// its own preview.
pub fn preview_of(p: &ArmParams) -> Option<ArmParams> {
    let target = match p.controller.kind {
        ControllerKind::Classical => PREVIEW_DT_CLASSICAL,
        ControllerKind::Robust | ControllerKind::Adaptive => PREVIEW_DT,
    };
    let coarse = match p.controller.rate_hz {
        Some(rate) if rate > 0.0 => {
            let period = 1.0 / rate;
            period / libm::ceil(period / target).max(1.0)
        }
        _ => target,
    };
    if coarse <= p.sim.dt * (1.0 + 1e-9) {
        return None;
    }
    let mut c = p.clone();
    let rec = p.sim.dt * f64::from(p.sim.record_every);
    c.sim.dt = coarse;
    c.sim.record_every = (libm::round(rec / coarse) as u32).max(1);
    Some(c)
}

/// A run the [`Plan`] asks for: of the setup's generation `gen`, exact or its preview.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ask {
    /// The setup's generation.
    pub gen: u64,
    /// The exact run; `false`: the preview.
    pub exact: bool,
}

/// What the [`Plan`] wants done.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Act {
    /// Send this run to the worker.
    Send(Ask),
    /// Call [`Plan::next`] again after this many ms (the controls may be at rest then).
    Timer(f64),
}

/// When a URDF arm's runs are computed and which answers are shown (pure: times are passed in,
/// ms). Newest input wins; previews while the controls move; the exact run at rest.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// The generation of the setup in force (one more per input).
    gen: u64,
    /// The last input's time.
    last_input: f64,
    /// The run computing.
    in_flight: Option<Ask>,
    /// The newest answer (shown, or failed).
    answered: Option<Ask>,
    /// The run on screen.
    shown: Option<Ask>,
    /// Inputs not yet answered by an exact run on screen: generation, time, answered by a
    /// preview already.
    pending: Vec<(u64, f64, bool)>,
    /// The last exact run's time in the worker, ms.
    exact_ms: Option<f64>,
}

/// A run put on screen: the latencies it gives (from the earliest input it answers; for an
/// exact run also from the last one, the time from rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answered {
    /// Exact, or a preview.
    pub exact: bool,
    /// The earliest input it answers (for a preview: that no preview answered yet).
    pub first: Option<f64>,
    /// The last input it answers.
    pub last: Option<f64>,
}

impl Plan {
    /// A new input (the setup changed) at `now`; `previews`: the setup has a preview.
    pub fn input(&mut self, now: f64, previews: bool) -> Vec<Act> {
        self.gen += 1;
        self.last_input = now;
        self.pending.push((self.gen, now, false));
        self.next(now, previews)
    }

    /// The generation of the setup in force.
    pub fn gen(&self) -> u64 {
        self.gen
    }

    /// What to do next at `now`: send the newest setup's preview while the controls move, its
    /// exact run once they rest (or when previews would not be faster), nothing while a run
    /// computes or once the exact run of the setup in force is answered.
    pub fn next(&mut self, now: f64, previews: bool) -> Vec<Act> {
        if self.in_flight.is_some() || self.gen == 0 {
            return vec![];
        }
        let done = |a: Option<Ask>, exact| a.is_some_and(|a| a.gen == self.gen && a.exact >= exact);
        if done(self.answered, true) {
            return vec![];
        }
        let fits = self.exact_ms.is_some_and(|ms| ms <= EXACT_BUDGET_MS);
        let quiet = now - self.last_input >= QUIET_MS;
        let ask = if !previews || fits || quiet {
            Ask {
                gen: self.gen,
                exact: true,
            }
        } else if !done(self.answered, false) {
            Ask {
                gen: self.gen,
                exact: false,
            }
        } else {
            return vec![Act::Timer(QUIET_MS - (now - self.last_input))];
        };
        self.in_flight = Some(ask);
        vec![Act::Send(ask)]
    }

    /// The run `ask` is answered (`ok`: with rows; else with an error) at `now`, `ms` in the
    /// worker. Returns whether to show it (`None`: it is older than the run on screen, or
    /// failed) and what to do next.
    pub fn reply(
        &mut self,
        ask: Ask,
        ok: bool,
        ms: f64,
        now: f64,
        previews: bool,
    ) -> (Option<Answered>, Vec<Act>) {
        if self.in_flight == Some(ask) {
            self.in_flight = None;
        }
        if ask.exact && ok {
            self.exact_ms = Some(ms);
        }
        let newer = |a: Option<Ask>| a.is_none_or(|a| (ask.gen, ask.exact) > (a.gen, a.exact));
        if newer(self.answered) {
            self.answered = Some(ask);
        }
        let show = (ok && newer(self.shown)).then(|| {
            self.shown = Some(ask);
            let mut first = None;
            let mut last = None;
            for (g, t, previewed) in &mut self.pending {
                if *g > ask.gen || (!ask.exact && *previewed) {
                    continue;
                }
                first = Some(first.map_or(*t, |f: f64| f.min(*t)));
                last = Some(last.map_or(*t, |l: f64| l.max(*t)));
                *previewed = true;
            }
            if ask.exact {
                self.pending.retain(|(g, ..)| *g > ask.gen);
            }
            Answered {
                exact: ask.exact,
                first,
                last,
            }
        });
        if !ok && ask.exact {
            self.pending.retain(|(g, ..)| *g > ask.gen);
        }
        (show, self.next(now, previews))
    }

    /// The worker failed: nothing computes, and nothing is owed until the next input.
    pub fn fail(&mut self) {
        self.in_flight = None;
        self.answered = Some(Ask {
            gen: self.gen,
            exact: true,
        });
        self.pending.clear();
    }

    /// No run computes or is owed: the exact run of the setup in force is answered.
    pub fn idle(&self) -> bool {
        self.in_flight.is_none()
            && (self.gen == 0 || self.answered.is_some_and(|a| a.gen == self.gen && a.exact))
    }

    /// The run on screen is the exact run of the setup in force.
    pub fn exact_shown(&self) -> bool {
        self.shown
            == Some(Ask {
                gen: self.gen,
                exact: true,
            })
    }
}

struct Inner {
    /// Started on the first URDF arm's run.
    worker: Option<WorkerClient>,
    next: u64,
    /// The request computing: its id, what the plan asked, the setup it ran, the parameters
    /// it ran (the preview's step for a preview), when it was sent.
    in_flight: Option<(u64, Ask, ArmSetup, ArmParams, f64)>,
    /// When to send what.
    plan: Plan,
    /// The rest timer.
    timer: Option<TimeoutHandle>,
    /// The run put on screen, whose latencies are recorded once it is drawn.
    to_draw: Option<Answered>,
    /// From the last input an exact run answers to it drawn, ms, each exact run.
    rest_ms: Vec<f64>,
    /// Runs shown.
    runs: u64,
    /// The last run's simulation time in the worker, ms.
    last_ms: f64,
}

/// The URDF arm's runner (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct ArmRunner {
    lab: Lab,
    frames: Frames,
    inner: StoredValue<Inner, LocalStorage>,
}

/// The arm runner from the context.
pub fn use_arm_runner() -> ArmRunner {
    expect_context::<ArmRunner>()
}

/// The file of a setup's arm.
pub fn file_of(setup: &ArmSetup) -> Option<&UrdfFile> {
    match &setup.robot {
        Robot::File(f) => Some(f),
        _ => None,
    }
}

/// The sample of `run` nearest time `t`, s.
fn index_at(run: &ArmRun, t: f64) -> usize {
    let n = run.len();
    if n < 2 {
        return 0;
    }
    let step = run.row(1)[0] - run.row(0)[0];
    if step.is_finite() && step > 0.0 {
        (libm::round((t - run.row(0)[0]) / step).max(0.0) as usize).min(n - 1)
    } else {
        n - 1
    }
}

impl ArmRunner {
    /// The runner of `lab`'s URDF arm; it runs on every change of the setup.
    pub fn new(lab: Lab, frames: Frames) -> ArmRunner {
        let r = ArmRunner {
            lab,
            frames,
            inner: StoredValue::new_local(Inner {
                worker: None,
                next: 0,
                in_flight: None,
                plan: Plan::default(),
                timer: None,
                to_draw: None,
                rest_ms: Vec::new(),
                runs: 0,
                last_ms: 0.0,
            }),
        };
        Effect::new(move |_| {
            if lab.arm.setup.with(Option::is_some) {
                r.input();
            }
        });
        r
    }

    /// Gives the runner to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// No run computes or is owed (the exact run of the setup in force is answered).
    pub fn idle(self) -> bool {
        self.inner.with_value(|i| i.plan.idle())
    }

    /// The number of runs shown and the last one's time in the worker, ms.
    pub fn counts(self) -> (u64, f64) {
        self.inner.with_value(|i| (i.runs, i.last_ms))
    }

    /// Sets the URDF arm (or the planar arm with `None`).
    pub fn set(self, setup: Option<ArmSetup>) {
        let planar = setup.is_none();
        self.lab.arm.setup.set(setup);
        if planar {
            self.lab.arm.shown.set(None);
            self.lab.arm.ghost.set(None);
            self.lab.arm.error.set(None);
        }
    }

    /// Whether the setup in force has a preview.
    fn previews(self) -> bool {
        self.lab
            .arm
            .setup
            .with_untracked(|s| s.as_ref().is_some_and(|s| preview_of(&s.params).is_some()))
    }

    /// The setup changed: a new input.
    fn input(self) {
        let previews = self.previews();
        let acts = self
            .inner
            .try_update_value(|i| i.plan.input(now_ms(), previews))
            .unwrap_or_default();
        self.execute(acts);
    }

    /// The rest timer fired.
    fn on_timer(self) {
        let previews = self.previews();
        let acts = self
            .inner
            .try_update_value(|i| {
                i.timer = None;
                i.plan.next(now_ms(), previews)
            })
            .unwrap_or_default();
        self.execute(acts);
    }

    fn execute(self, acts: Vec<Act>) {
        for act in acts {
            match act {
                Act::Send(ask) => self.send(ask),
                Act::Timer(ms) => {
                    let handle = set_timeout_with_handle(
                        move || self.on_timer(),
                        Duration::from_millis(ms.clamp(0.0, 10_000.0) as u64 + 1),
                    )
                    .ok();
                    self.inner.update_value(|i| {
                        if let Some(old) = std::mem::replace(&mut i.timer, handle) {
                            old.clear();
                        }
                    });
                }
            }
        }
        let idle = self.idle();
        if self.lab.arm.busy.get_untracked() == idle {
            self.lab.arm.busy.set(!idle);
        }
    }

    /// Sends the run `ask` of the setup in force (the plan's generation is the setup's).
    fn send(self, ask: Ask) {
        let Some(setup) = self.lab.arm.setup.get_untracked() else {
            return;
        };
        let params = if ask.exact {
            setup.params.clone()
        } else {
            preview_of(&setup.params).unwrap_or_else(|| setup.params.clone())
        };
        let started = self.inner.try_update_value(|i| {
            if i.worker.is_none() {
                i.worker = WorkerClient::start(
                    move |reply| self.on_reply(reply),
                    move |e| self.on_failed(e),
                );
            }
            i.next += 1;
            let id = i.next;
            let ok = i
                .worker
                .as_ref()
                .is_some_and(|w| w.send(id, worker::Request::Arm(&params, file_of(&setup))));
            i.in_flight = Some((id, ask, setup, params, now_ms()));
            ok
        });
        if started != Some(true) {
            self.on_failed("the browser could not start the worker".into());
        }
    }

    fn on_failed(self, e: String) {
        self.inner.update_value(|i| {
            i.in_flight = None;
            i.plan.fail();
        });
        self.lab.arm.busy.set(false);
        self.lab
            .arm
            .error
            .set(Some(format!("The worker failed: {e}")));
    }

    fn on_reply(self, reply: worker::Reply) {
        let Some(Some((ask, setup, params, t0))) = self.inner.try_update_value(|i| {
            let mine = i.in_flight.as_ref().is_some_and(|(id, ..)| *id == reply.id);
            mine.then(|| i.in_flight.take().map(|(_, a, s, p, t)| (a, s, p, t)))
                .flatten()
        }) else {
            return;
        };
        let result = reply.result.and_then(|rows| {
            let lp = loop_of(&params, file_of(&setup))
                .map_err(|e| format!("{}: the simulation failed: {e}", setup.scenario))?;
            let run = ArmRun::new(&lp, rows);
            let metrics = run.metrics();
            Ok(ArmShown {
                run,
                model: lp.model().clone(),
                metrics,
                exact: ask.exact,
            })
        });
        let previews = self.previews();
        let Some((show, acts, current)) = self.inner.try_update_value(|i| {
            let (show, acts) = i
                .plan
                .reply(ask, result.is_ok(), reply.ms, now_ms(), previews);
            i.runs += 1;
            i.last_ms = reply.ms;
            if show.is_some() {
                i.to_draw = show;
            }
            (show, acts, ask.gen == i.plan.gen())
        }) else {
            return;
        };
        match result {
            Ok(shown) if show.is_some() => {
                // The 3-D view keeps its time when the new run samples it differently.
                let index = self.lab.arm.index.get_untracked();
                if index != usize::MAX {
                    let t = self.lab.arm.shown.with_untracked(|s| {
                        s.as_ref()
                            .filter(|s| !s.run.is_empty())
                            .map(|s| s.run.row(index.min(s.run.len() - 1))[0])
                    });
                    if let Some(t) = t {
                        self.lab.arm.index.set(index_at(&shown.run, t));
                    }
                }
                self.lab.arm.shown.set(Some(Rc::new(shown)));
                self.lab.arm.error.set(None);
            }
            Ok(_) => {}
            // A preview's error is not shown: the exact run follows and says.
            Err(e) if current && ask.exact => self.lab.arm.error.set(Some(e)),
            Err(_) => {}
        }
        let rest = self.inner.with_value(|i| i.rest_ms.clone());
        crate::telemetry::arm_run(
            self.counts().0,
            reply.ms,
            now_ms() - t0,
            current,
            ask.exact,
            &rest,
        );
        self.frames.request(Cause::Arm);
        self.execute(acts);
    }

    /// The arm's canvases were drawn (by [`super::draw::ArmDraw`]): the run shown last is on
    /// screen; its latencies are recorded.
    pub fn drawn(self) {
        let Some(Some(a)) = self.inner.try_update_value(|i| i.to_draw.take()) else {
            return;
        };
        let now = now_ms();
        if let Some(first) = a.first {
            crate::telemetry::latency(a.exact, now - first);
        }
        if let (true, Some(last)) = (a.exact, a.last) {
            let rest = self.inner.try_update_value(|i| {
                i.rest_ms.push(now - last);
                i.rest_ms.clone()
            });
            crate::telemetry::arm_rest(&rest.unwrap_or_default());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn send(gen: u64, exact: bool) -> Vec<Act> {
        vec![Act::Send(Ask { gen, exact })]
    }

    #[test]
    fn the_preview_is_coarser_and_valid_for_every_arm_scenario() {
        for name in impedance_core::arm::ARM_SCENARIOS {
            let p = ArmParams::preset(name).unwrap();
            let c = preview_of(&p).unwrap();
            assert_eq!(c.sim.dt, PREVIEW_DT, "{name}");
            assert_eq!(c.sim.record_every, 1, "{name}");
            assert!(c.validate().is_ok(), "{name}: {:?}", c.validate());
            let mut classical = p.clone();
            classical.controller.kind = ControllerKind::Classical;
            assert_eq!(preview_of(&classical).unwrap().sim.dt, PREVIEW_DT_CLASSICAL);
            let mut coarse = p.clone();
            coarse.sim.dt = PREVIEW_DT;
            assert!(preview_of(&coarse).is_none(), "{name}: already coarse");
        }
    }

    #[test]
    fn the_preview_of_a_sampled_loop_keeps_whole_ticks() {
        let mut p = ArmParams::preset("panda-free").unwrap();
        for (rate, dt) in [
            (1000.0, None),
            (500.0, Some(2e-3)),
            (300.0, Some(1.0 / 1200.0 * 4.0)),
            (100.0, Some(1e-2 / 3.0)),
        ] {
            p.controller.rate_hz = Some(rate);
            let c = preview_of(&p);
            match dt {
                None => assert!(c.is_none(), "{rate} Hz: ticks of 1 ms"),
                Some(dt) => {
                    let c = c.unwrap();
                    assert!((c.sim.dt - dt).abs() < 1e-15, "{rate} Hz: dt {}", c.sim.dt);
                    assert!(c.validate().is_ok(), "{rate} Hz: {:?}", c.validate());
                }
            }
        }
    }

    #[test]
    fn previews_while_moving_then_the_exact_run_at_rest() {
        let mut p = Plan::default();
        assert!(p.idle());
        assert_eq!(p.input(0.0, true), send(1, false), "first a preview");
        assert!(!p.idle());
        // Inputs while the preview computes wait; the newest goes next.
        assert_eq!(p.input(10.0, true), vec![]);
        assert_eq!(p.input(20.0, true), vec![]);
        let (shown, next) = p.reply(
            Ask {
                gen: 1,
                exact: false,
            },
            true,
            30.0,
            35.0,
            true,
        );
        let shown = shown.unwrap();
        assert!(!shown.exact);
        assert_eq!(shown.first, Some(0.0));
        assert_eq!(next, send(3, false), "the newest input's preview, not 2's");
        let (shown, next) = p.reply(
            Ask {
                gen: 3,
                exact: false,
            },
            true,
            30.0,
            70.0,
            true,
        );
        assert_eq!(
            shown.unwrap().first,
            Some(10.0),
            "from the earliest input no preview answered"
        );
        // Still moving (50 ms after the last input): wait for rest.
        assert_eq!(next, vec![Act::Timer(100.0)]);
        assert!(!p.idle(), "the exact run is owed");
        assert_eq!(p.next(170.0, true), send(3, true), "at rest: the exact run");
        let (shown, next) = p.reply(
            Ask {
                gen: 3,
                exact: true,
            },
            true,
            130.0,
            300.0,
            true,
        );
        let shown = shown.unwrap();
        assert!(shown.exact);
        assert_eq!((shown.first, shown.last), (Some(0.0), Some(20.0)));
        assert_eq!(next, vec![]);
        assert!(p.idle() && p.exact_shown());
    }

    #[test]
    fn no_stale_answer_replaces_a_newer_run() {
        let mut p = Plan::default();
        p.input(0.0, true);
        p.reply(
            Ask {
                gen: 1,
                exact: false,
            },
            true,
            30.0,
            30.0,
            true,
        );
        assert_eq!(p.next(200.0, true), send(1, true));
        let (shown, _) = p.reply(
            Ask {
                gen: 1,
                exact: true,
            },
            true,
            130.0,
            330.0,
            true,
        );
        assert!(shown.is_some());
        // A late preview of generation 1 (a duplicate answer) never replaces its exact run.
        let (shown, _) = p.reply(
            Ask {
                gen: 1,
                exact: false,
            },
            true,
            30.0,
            340.0,
            true,
        );
        assert!(shown.is_none(), "a preview after its exact run is dropped");
        assert!(p.exact_shown());
        // An exact run of an older generation never replaces a newer preview.
        p.input(400.0, true);
        p.reply(
            Ask {
                gen: 2,
                exact: false,
            },
            true,
            30.0,
            430.0,
            true,
        );
        let (shown, _) = p.reply(
            Ask {
                gen: 1,
                exact: true,
            },
            true,
            130.0,
            440.0,
            true,
        );
        assert!(shown.is_none(), "an older exact run is dropped");
    }

    #[test]
    fn a_fast_exact_run_or_no_preview_goes_exact_at_once() {
        let mut p = Plan::default();
        assert_eq!(
            p.input(0.0, false),
            send(1, true),
            "no preview: the exact run"
        );
        p.reply(
            Ask {
                gen: 1,
                exact: true,
            },
            true,
            20.0,
            20.0,
            false,
        );
        assert_eq!(
            p.input(30.0, true),
            send(2, true),
            "20 ms exact runs need no preview"
        );
        let (_, next) = p.reply(
            Ask {
                gen: 2,
                exact: true,
            },
            true,
            130.0,
            160.0,
            true,
        );
        assert_eq!(next, vec![]);
        assert_eq!(
            p.input(170.0, true),
            send(3, false),
            "130 ms: a preview first"
        );
    }

    #[test]
    fn a_failed_preview_waits_for_the_exact_run_and_a_failure_ends_the_wait() {
        let mut p = Plan::default();
        p.input(0.0, true);
        let (shown, next) = p.reply(
            Ask {
                gen: 1,
                exact: false,
            },
            false,
            5.0,
            5.0,
            true,
        );
        assert!(shown.is_none());
        assert_eq!(next, vec![Act::Timer(145.0)]);
        assert_eq!(p.next(150.0, true), send(1, true));
        let (shown, next) = p.reply(
            Ask {
                gen: 1,
                exact: true,
            },
            false,
            5.0,
            160.0,
            true,
        );
        assert!(shown.is_none() && next.is_empty());
        assert!(p.idle(), "the exact run's error answers the input");
        p.input(200.0, true);
        p.fail();
        assert!(p.idle());
    }
}
