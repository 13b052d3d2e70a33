//! The runner: carries out the [`Scheduler`]'s commands in the browser. Every edit of the
//! parameters enters here ([`Runner::edit`]); it sends each run (exact, or its coarse preview)
//! to the [`WorkerClient`] (or computes it here, in a task of its own, when there is none), puts
//! each answer in the [`Lab`] and has the [`Render`]er draw it: the main thread only draws.
//!
//! One cycle, in order: [`Runner::edit`] → `run_job` (a microtask) → `send` →
//! `on_reply` (the next waiting request goes out first) → `show` → (when the redraw finishes)
//! `count_run`; the timer (`on_timer`) asks for the exact run after a preview, or draws a live
//! run on every canvas once the control rests.

use std::time::Duration;

use impedance_core::{simulate, Params, Run};
use leptos::leptos_dom::helpers::TimeoutHandle;
use leptos::prelude::*;
use serde_json::Value;

use crate::browser::now_ms;
use crate::errors::describe;
use crate::flat;
use crate::render::{Reason, Render, Target};
use crate::scheduler::{Command, DrawOn, Request, Scheduler, Verdict};
use crate::state::{preview_of, Lab, Timings};
use crate::telemetry;
use crate::worker::{self, WorkerClient};

struct Inner {
    scheduler: Scheduler,
    /// The scheduler's timer (the settle time of docs/architecture.md's flow).
    timer: Option<TimeoutHandle>,
    /// `None` when the browser could not start a worker: runs are computed here.
    worker: Option<WorkerClient>,
    /// The request being computed and the parameters it was sent with (its answer's run is
    /// theirs: newer input may have changed the parameters in force since).
    sent: Option<(Request, Params)>,
    /// Runs finished and drawn.
    runs: u64,
    /// The first preview is computed here: the worker is still loading its copy of the module
    /// then, and the main thread has its own already (docs/performance.md, "Site size").
    first_here: bool,
}

/// The runner's handle (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct Runner {
    lab: Lab,
    render: Render,
    inner: StoredValue<Inner, LocalStorage>,
}

/// The runner from the context.
pub fn use_runner() -> Runner {
    expect_context::<Runner>()
}

impl Runner {
    /// A runner of `lab`'s parameters, drawing with `render`. Nothing runs before [`Runner::begin`].
    pub fn new(lab: Lab, render: Render) -> Runner {
        Runner {
            lab,
            render,
            inner: StoredValue::new_local(Inner {
                scheduler: Scheduler::default(),
                timer: None,
                worker: None,
                sent: None,
                runs: 0,
                first_here: false,
            }),
        }
    }

    /// Gives the runner to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Starts the worker and the first run (a preview, the exact run right after).
    pub fn begin(self) {
        let worker = WorkerClient::start(
            move |reply| self.on_reply(reply),
            move |e| self.on_worker_failed(&e),
        );
        if worker.is_none() {
            web_sys::console::warn_1(
                &"no Web Worker: previews and exact runs on the main thread".into(),
            );
        }
        let (scheduler, cmds) = Scheduler::starting();
        self.inner.update_value(|i| {
            i.worker = worker;
            i.scheduler = scheduler;
            i.first_here = true;
        });
        self.execute(cmds);
    }

    /// Nothing is queued, computing or left to draw.
    pub fn idle(self) -> bool {
        let idle = self.inner.with_value(|i| i.scheduler.idle());
        idle && !self.render.busy()
    }

    /// An edit from a control: `new` parameters (validated), the input's time stamp, and whether
    /// the control came to rest (`released`).
    pub fn edit(self, new: Params, at: f64, released: bool) {
        let changed = self.lab.params.with_untracked(|p| *p != new);
        if changed {
            self.lab.params.set(new);
        }
        let cmds = self
            .inner
            .try_update_value(|i| i.scheduler.edit(changed, released, Some(at)))
            .unwrap_or_default();
        self.execute(cmds);
    }

    /// Sets one field by dotted path (see [`impedance_core::params::path::set`]) and edits; a
    /// rejected value becomes a message.
    pub fn set_path(self, path: &str, value: Value, at: f64, released: bool) {
        let next = self
            .lab
            .params
            .with_untracked(|p| impedance_core::params::path::set(p, path, value));
        match next {
            Ok(p) => self.edit(p, at, released),
            Err(e) => self.lab.say(e.to_string()),
        }
    }

    fn execute(self, cmds: Vec<Command>) {
        for cmd in cmds {
            match cmd {
                // A microtask: after the input events dispatched in this task (one job answers
                // them all), before the browser renders the frame (a task would wait for it).
                Command::QueueJob => leptos::task::spawn_local(async move { self.run_job() }),
                Command::Send(req) => self.send(req),
                Command::ArmTimer { delay_ms } => {
                    self.cancel_timer();
                    let handle = set_timeout_with_handle(
                        move || self.on_timer(),
                        Duration::from_millis(u64::from(delay_ms)),
                    )
                    .ok();
                    self.inner.update_value(|i| i.timer = handle);
                }
                Command::CancelTimer => self.cancel_timer(),
                Command::DrawAll => self.render.redraw(Reason::Run, Target::All, None),
            }
        }
    }

    fn cancel_timer(self) {
        if let Some(Some(h)) = self.inner.try_update_value(|i| i.timer.take()) {
            h.clear();
        }
    }

    /// The job: asks for the run of the parameters in force (after the input events of the
    /// same task, so one run answers them all; while a run computes, later ones wait for it).
    fn run_job(self) {
        let (coarse_is_exact, steps) = self
            .lab
            .params
            .with_untracked(|p| (preview_of(p) == *p, p.steps()));
        let cmds = self
            .inner
            .try_update_value(|i| {
                i.scheduler.set_exact_steps(steps);
                i.scheduler.take_job(coarse_is_exact)
            })
            .unwrap_or_default();
        self.execute(cmds);
    }

    fn on_timer(self) {
        let cmds = self
            .inner
            .try_update_value(|i| {
                i.timer = None;
                i.scheduler.timer_fired()
            })
            .unwrap_or_default();
        self.execute(cmds);
    }

    /// Sends a run of the parameters in force (the exact run or its preview) to the worker, or
    /// computes it here when there is none.
    fn send(self, req: Request) {
        let params =
            self.lab
                .params
                .with_untracked(|p| if req.exact { p.clone() } else { preview_of(p) });
        let sent = self.inner.try_update_value(|i| {
            let here = std::mem::take(&mut i.first_here) && !req.exact;
            let ok = i
                .worker
                .as_ref()
                .filter(|_| !here)
                .map(|w| w.send(req.id, worker::Request::Run(&params)));
            i.sent = Some((req, params));
            ok
        });
        match sent {
            Some(Some(true)) => {}
            Some(Some(false)) => {
                self.answer(req.id, 0.0, Err("the worker refused the request".into()))
            }
            Some(None) => self.compute_here(req.id),
            None => {}
        }
    }

    /// Computes the sent request here, in a task of its own (it blocks for the length of one
    /// run, so not inside the handler that asked for it).
    fn compute_here(self, id: u64) {
        set_timeout(
            move || {
                let Some(Some(params)) = self.inner.try_with_value(|i| {
                    i.sent
                        .as_ref()
                        .filter(|(r, _)| r.id == id)
                        .map(|(_, p)| p.clone())
                }) else {
                    return;
                };
                let start = now_ms();
                let result = simulate(&params).map_err(|e| describe(&e));
                self.answer(id, now_ms() - start, result);
            },
            Duration::ZERO,
        );
    }

    /// The worker failed (its script did not load): from now on runs are computed here, the one
    /// it was computing first.
    fn on_worker_failed(self, error: &str) {
        web_sys::console::warn_1(
            &format!("Web Worker: {error}; previews and exact runs on the main thread").into(),
        );
        let Some((worker, running)) = self
            .inner
            .try_update_value(|i| (i.worker.take(), i.scheduler.running()))
        else {
            return;
        };
        // Dropped in a task of its own: this very call runs in one of its callbacks.
        set_timeout(move || drop(worker), Duration::ZERO);
        if let Some(req) = running {
            self.compute_here(req.id);
        }
    }

    /// An answer of the worker: the run of the parameters it was sent with.
    fn on_reply(self, reply: worker::Reply) {
        let params = self.inner.try_with_value(|i| {
            i.sent
                .as_ref()
                .filter(|(r, _)| r.id == reply.id)
                .map(|(_, p)| p.clone())
        });
        let Some(Some(params)) = params else {
            return; // not the request in flight
        };
        let result = reply.result.map(|data| flat::unflatten(params, &data));
        self.answer(reply.id, reply.ms, result);
    }

    /// The answer to request `id`: the next waiting request goes out first (the worker
    /// computes it while this one is drawn), then this one is shown unless it is stale.
    fn answer(self, id: u64, sim_ms: f64, result: Result<Run, String>) {
        let Some((verdict, cmds, exact, live)) = self.inner.try_update_value(|i| {
            let exact = i
                .sent
                .take_if(|(r, _)| r.id == id)
                .is_some_and(|(r, _)| r.exact);
            let (verdict, cmds) = i.scheduler.answered(id, result.is_ok(), sim_ms);
            (verdict, cmds, exact, i.scheduler.live())
        }) else {
            return;
        };
        self.execute(cmds);
        if let Verdict::Show { on, since } = verdict {
            self.show(result, exact, sim_ms, on, since, live);
        }
    }

    /// Shows an answer (a run, or its error with the last good run kept) and has it drawn; the
    /// run counts when its redraw finishes. `since`: the time stamp of the earliest input it
    /// answers; its latency is taken when the canvases on screen are drawn.
    fn show(
        self,
        result: Result<Run, String>,
        exact: bool,
        sim_ms: f64,
        on: DrawOn,
        since: Option<f64>,
        live: bool,
    ) {
        let has_run = self.lab.shown.with_untracked(Option::is_some);
        let every = match on {
            DrawOn::Every => Target::All,
            DrawOn::Screen => Target::OnScreen,
        };
        let draw = match (&result, exact) {
            (Ok(_), _) => Some(every),
            // No good run yet: the canvases say so.
            (Err(_), _) if !has_run => Some(every),
            // The plots left stale by previews show the last good run.
            (Err(_), true) => Some(Target::Dirty),
            (Err(_), false) => None,
        };
        match result {
            Ok(run) => self.lab.show_run(run, exact),
            Err(text) => self.lab.show_error(&text, exact),
        }
        let then = Box::new(move |draw_ms: f64, screen_ms: f64| {
            let t = Timings {
                sim_ms,
                draw_ms,
                screen_ms,
            };
            self.count_run(exact, t, live)
        });
        match draw {
            Some(target) => self.render.redraw(Reason::Run, target, Some(then)),
            None => then(0.0, 0.0),
        }
        // The canvases on screen are drawn (the others follow one per task).
        if let Some(t0) = since {
            telemetry::latency(exact, now_ms() - t0);
        }
        telemetry::ready();
    }

    /// A run's redraw finished: shows its timings and counts it in the test contract.
    fn count_run(self, exact: bool, t: Timings, live: bool) {
        self.lab.timings.set(t);
        let runs = self
            .inner
            .try_update_value(|i| {
                i.runs += 1;
                i.runs
            })
            .unwrap_or(0);
        telemetry::run(runs, t, exact, live);
    }
}
