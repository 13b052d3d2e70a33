//! The runner: carries out the [`Scheduler`]'s commands in the browser. Every edit of the
//! parameters enters here ([`Runner::edit`]); it computes previews on the main thread, sends
//! exact runs to the [`WorkerClient`] (or computes them here when there is none), puts each
//! answer in the [`Lab`] and has the [`Render`]er draw it.
//!
//! One cycle, in order: [`Runner::edit`] → `run_preview` (a task of its own) →
//! `on_exact_timer` → `send_exact` → `on_reply` → `show` → (when the redraw finishes)
//! `count_run`.

use std::time::Duration;

use impedance_core::{simulate, Params, Run};
use leptos::leptos_dom::helpers::TimeoutHandle;
use leptos::prelude::*;

use crate::browser::now_ms;
use serde_json::Value;
use wasm_bindgen::JsValue;

use crate::flat;
use crate::query;
use crate::render::{Reason, Render, Scope};
use crate::scheduler::{Command, Generation, Scheduler, Verdict};
use crate::state::{describe, preview_of, Lab, Timings};
use crate::telemetry;
use crate::worker::{Reply, Request, WorkerClient};

struct Inner {
    scheduler: Scheduler,
    /// The exact-run timer.
    timer: Option<TimeoutHandle>,
    /// `None` when the browser could not start a worker: exact runs are computed here.
    worker: Option<WorkerClient>,
    /// Runs finished and drawn.
    runs: u64,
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

/// Writes the parameters into the URL (`history.replaceState`: no new history entry).
fn write_url(p: &Params) {
    if let Some(h) = web_sys::window().and_then(|w| w.history().ok()) {
        let url = format!(
            "?{}",
            query::with_page_keys(&query::write(p), &crate::browser::search(), &[])
        );
        let _ = h.replace_state_with_url(&JsValue::NULL, "", Some(&url));
    }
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
                runs: 0,
            }),
        }
    }

    /// Gives the runner to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Starts the worker and the first run (a preview at once, the exact run right after).
    pub fn begin(self) {
        let worker = WorkerClient::start(
            move |reply| self.on_reply(reply),
            move |e| self.on_worker_failed(&e),
        );
        if worker.is_none() {
            web_sys::console::warn_1(&"no Web Worker: exact runs on the main thread".into());
        }
        let (scheduler, cmds) = Scheduler::starting();
        self.inner.update_value(|i| {
            i.worker = worker;
            i.scheduler = scheduler;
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
                Command::QueuePreview => set_timeout(move || self.run_preview(), Duration::ZERO),
                Command::ArmExactTimer { delay_ms } => {
                    self.cancel_timer();
                    let handle = set_timeout_with_handle(
                        move || self.on_exact_timer(),
                        Duration::from_millis(u64::from(delay_ms)),
                    )
                    .ok();
                    self.inner.update_value(|i| i.timer = handle);
                }
                Command::CancelExactTimer => self.cancel_timer(),
                Command::SendExact { id } => self.send_exact(id),
                Command::WriteUrl => self.lab.params.with_untracked(write_url),
            }
        }
    }

    fn cancel_timer(self) {
        if let Some(Some(h)) = self.inner.try_update_value(|i| i.timer.take()) {
            h.clear();
        }
    }

    /// The preview task: simulates the coarse run of the parameters in force and shows it.
    fn run_preview(self) {
        let Some(Some(job)) = self.inner.try_update_value(|i| i.scheduler.take_preview()) else {
            return;
        };
        let params = self.lab.params.get_untracked();
        let coarse = preview_of(&params);
        let was_exact = coarse == params;
        let start = now_ms();
        let result = simulate(&coarse).map_err(|e| describe(&e));
        let sim_ms = now_ms() - start;
        self.show(result, was_exact, sim_ms, job.since);
        telemetry::ready();
        let cmds = self
            .inner
            .try_update_value(|i| i.scheduler.preview_drawn(was_exact))
            .unwrap_or_default();
        self.execute(cmds);
    }

    fn on_exact_timer(self) {
        let cmds = self
            .inner
            .try_update_value(|i| {
                i.timer = None;
                i.scheduler.exact_timer_fired()
            })
            .unwrap_or_default();
        self.execute(cmds);
    }

    /// Sends the exact run of the parameters in force (generation `id`) to the worker, or
    /// computes it here when there is no worker.
    fn send_exact(self, id: Generation) {
        let sent = self.inner.with_value(|i| {
            i.worker.as_ref().map(|w| {
                self.lab
                    .params
                    .with_untracked(|p| w.send(id, Request::Run(p)))
            })
        });
        match sent {
            Some(true) => {}
            Some(false) => self.on_reply(Reply {
                id,
                kind: "run".into(),
                ms: 0.0,
                result: Err("the worker refused the request".into()),
            }),
            None => {
                // No worker: run here (blocks for the length of one exact run).
                let params = self.lab.params.get_untracked();
                let start = now_ms();
                let result = simulate(&params)
                    .map(|r| flat::flatten(&r))
                    .map_err(|e| describe(&e));
                self.on_reply(Reply {
                    id,
                    kind: "run".into(),
                    ms: now_ms() - start,
                    result,
                });
            }
        }
    }

    /// The worker failed (its script did not load): from now on exact runs are computed here,
    /// the one it was computing first.
    fn on_worker_failed(self, error: &str) {
        web_sys::console::warn_1(
            &format!("Web Worker: {error}; exact runs on the main thread").into(),
        );
        let Some((worker, running)) = self
            .inner
            .try_update_value(|i| (i.worker.take(), i.scheduler.running()))
        else {
            return;
        };
        // Dropped in a task of its own: this very call runs in one of its callbacks.
        set_timeout(move || drop(worker), Duration::ZERO);
        if let Some(id) = running {
            self.send_exact(id);
        }
    }

    /// An answer of the worker: shown when it is for the newest parameters, else dropped.
    fn on_reply(self, reply: Reply) {
        let Some((verdict, cmds)) = self
            .inner
            .try_update_value(|i| i.scheduler.exact_answered(reply.id))
        else {
            return;
        };
        if verdict == Verdict::Show {
            // The newest generation: its parameters are the ones in force.
            let params = self.lab.params.get_untracked();
            let result = reply.result.map(|data| flat::unflatten(params, &data));
            self.show(result, true, reply.ms, None);
        }
        self.execute(cmds);
    }

    /// Shows a finished run (or its error, keeping the last good run) and has it drawn; the run
    /// counts when its redraw finishes. `since`: the input time stamp a preview answers.
    fn show(self, result: Result<Run, String>, exact: bool, sim_ms: f64, since: Option<f64>) {
        let has_run = self.lab.shown.with_untracked(Option::is_some);
        let scope = match (&result, exact) {
            (Ok(_), true) => Some(Scope::All),
            (Ok(_), false) => Some(Scope::OnScreen),
            // No good run yet: the canvases say so.
            (Err(_), true) if !has_run => Some(Scope::All),
            (Err(_), false) if !has_run => Some(Scope::OnScreen),
            // The plots left stale by previews show the last good run.
            (Err(_), true) => Some(Scope::Dirty),
            (Err(_), false) => None,
        };
        match result {
            Ok(run) => self.lab.show_run(run, exact),
            Err(text) => self.lab.show_error(&text, exact),
        }
        let then = Box::new(move |draw_ms: f64| self.count_run(exact, sim_ms, draw_ms, since));
        match scope {
            Some(scope) => self.render.redraw(Reason::Run, scope, Some(then)),
            None => then(0.0),
        }
    }

    /// A run's redraw finished: shows its timings and counts it in the test contract.
    fn count_run(self, exact: bool, sim_ms: f64, draw_ms: f64, since: Option<f64>) {
        let t = Timings { sim_ms, draw_ms };
        self.lab.timings.set(t);
        let runs = self
            .inner
            .try_update_value(|i| {
                i.runs += 1;
                i.runs
            })
            .unwrap_or(0);
        let latency = since.map(|t0| now_ms() - t0);
        telemetry::run(runs, t, exact, latency);
    }
}
