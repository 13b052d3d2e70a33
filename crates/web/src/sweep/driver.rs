//! The sweep in the page: its state, given to the components through Leptos context
//! ([`Sweeper::provide`], [`use_sweeper`]), and its driving: [`Sweeper::start`] hands the cells
//! to the pool of workers ([`crate::pool`]) as [`super::dispatch`] says, each answer becomes a
//! cell (`Sweeper::on_answer`) and the canvases are drawn once per frame while cells arrive;
//! [`Sweeper::cancel`] terminates the workers; [`Sweeper::load`] puts a cell's setup in the main
//! view through the runner, as a slider would.
//!
//! The reactive facts (the settings, the progress, which cell is loaded) are signals; the
//! cells themselves live in a stored value, and `version` counts their changes, so that a
//! canvas redraws when it changes without the cells being cloned into a signal.

use std::rc::Rc;
use std::time::Duration;

use impedance_core::params::path;
use impedance_core::sweep::Metric;
use impedance_core::Run;
use leptos::prelude::*;
use serde_json::Value;
use wasm_bindgen::JsValue;

use super::cells::{Cell, Cells};
pub use super::current::{Current, FamilyView};
use super::dispatch::Dispatch;
use super::family::{Band, Columns, Signal};
use super::job::{Job, Spec};
use super::map::{Frame, Shape};
use super::settings::{slider, Mode, Settings};
use super::url;
use crate::browser::now_ms;
use crate::plot::{family as family_plot, heatmap};
use crate::pool::{self, Answer, Pool};
use crate::query;
use crate::runner::Runner;
use crate::state::Lab;
use crate::telemetry;

/// How many runs of a Monte Carlo family are drawn as lines (the envelope covers them all).
pub const TRACES_DRAWN: u64 = 100;

/// How many draws' cell counts the test contract keeps per sweep.
const MAX_DRAWS_KEPT: usize = 2000;

/// Where a sweep is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// No sweep yet.
    Idle,
    /// Cells are being computed.
    Running,
    /// Every cell arrived.
    Done,
    /// Cancelled before the end.
    Cancelled,
    /// It could not start (bad settings) or a worker's answer was unusable.
    Failed,
}

impl Phase {
    /// Its name in the test contract.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Idle => "idle",
            Phase::Running => "running",
            Phase::Done => "done",
            Phase::Cancelled => "cancelled",
            Phase::Failed => "failed",
        }
    }
}

/// The sweep's progress, for the panel's status line and the test contract.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Where it is.
    pub phase: Phase,
    /// Grid or Monte Carlo.
    pub mode: Mode,
    /// Cells arrived.
    pub done: u64,
    /// Cells in all.
    pub total: u64,
    /// Cells whose run failed.
    pub failed: u64,
    /// Workers computing (0 when the cells are computed on the page's own thread).
    pub workers: usize,
    /// From the click on Start to the last cell (or the cancel), ms; `None` while running.
    pub ms: Option<f64>,
    /// From the click on Start to the canvases drawn with every cell, ms.
    pub drawn_ms: Option<f64>,
    /// Why it failed, or a note (cells computed on the page's thread).
    pub message: Option<String>,
}

impl Default for Progress {
    fn default() -> Progress {
        Progress {
            phase: Phase::Idle,
            mode: Mode::Grid,
            done: 0,
            total: 0,
            failed: 0,
            workers: 0,
            ms: None,
            drawn_ms: None,
            message: None,
        }
    }
}

#[derive(Default)]
struct Inner {
    pool: Option<Pool>,
    dispatch: Dispatch,
    spec: Rc<str>,
    current: Option<Current>,
    next_id: u64,
    /// The map's plotting area as last drawn, device pixels, with the pixel ratio.
    frame: Option<(Frame, f64)>,
    draw_queued: bool,
    draws: u64,
    /// Per draw of the sweep on screen, the cells it showed (at most [`MAX_DRAWS_KEPT`]).
    drawn_cells: Vec<u64>,
    /// Cells computed on the page's thread (no worker could run): the job and what is left.
    local: Option<(Rc<Job>, Vec<u64>)>,
}

/// The sweep's handle (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct Sweeper {
    lab: Lab,
    runner: Runner,
    /// What the panel asks for.
    pub settings: RwSignal<Settings>,
    /// The sweep's fields are in the URL (once the panel was used or the URL had them).
    pub in_url: RwSignal<bool>,
    /// The progress of the sweep on screen.
    pub progress: RwSignal<Progress>,
    /// Counts changes of the cells (what the canvases follow).
    pub version: RwSignal<u64>,
    /// The cell loaded into the main view.
    pub selected: RwSignal<Option<u64>>,
    /// The cell under the pointer.
    pub hover: RwSignal<Option<u64>>,
    /// Each Monte Carlo chart's view, in [`Signal::ALL`] order.
    pub family_view: RwSignal<[FamilyView; 2]>,
    inner: StoredValue<Inner, LocalStorage>,
}

/// The sweep from the context.
pub fn use_sweeper() -> Sweeper {
    expect_context::<Sweeper>()
}

/// The page's device pixel ratio, kept between 1 and 2 (as the plots').
fn dpr() -> f64 {
    web_sys::window()
        .map_or(1.0, |w| w.device_pixel_ratio())
        .clamp(1.0, 2.0)
}

impl Sweeper {
    /// The sweep state of a page whose URL gave `settings` (`None`: the defaults, not in the URL).
    pub fn new(lab: Lab, runner: Runner, settings: Option<Settings>) -> Sweeper {
        let in_url = settings.is_some();
        let s = Sweeper {
            lab,
            runner,
            settings: RwSignal::new(settings.unwrap_or_default()),
            in_url: RwSignal::new(in_url),
            progress: RwSignal::new(Progress::default()),
            version: RwSignal::new(0),
            selected: RwSignal::new(None),
            hover: RwSignal::new(None),
            // X1 after the transient (the arms differ by far less than it), Fe1 whole (its peak).
            family_view: RwSignal::new([FamilyView::After, FamilyView::Full]),
            inner: StoredValue::new_local(Inner::default()),
        };
        s.sync_url_section();
        s
    }

    /// Gives the sweep to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Reads the sweep on screen (`None` before the first).
    pub fn with_current<R>(self, f: impl FnOnce(Option<&Current>) -> R) -> R {
        self.inner.with_value(|i| f(i.current.as_ref()))
    }

    /// Changes the settings (from the panel): they go into the URL.
    pub fn edit(self, f: impl FnOnce(&mut Settings)) {
        self.settings.update(f);
        self.in_url.set(true);
        self.write_url();
    }

    /// Hands the sweep's URL text to the query writer (see [`query::set_section`]).
    fn sync_url_section(self) {
        let text = if self.in_url.get_untracked() {
            self.settings.with_untracked(url::write)
        } else {
            String::new()
        };
        query::set_section(url::PREFIX, text);
    }

    /// Writes the page's URL now (parameters and sweep), without a new history entry.
    fn write_url(self) {
        self.sync_url_section();
        let q = self.lab.params.with_untracked(query::write);
        if let Some(h) = web_sys::window().and_then(|w| w.history().ok()) {
            let _ = h.replace_state_with_url(&JsValue::NULL, "", Some(&format!("?{q}")));
        }
    }

    /// Starts the sweep of the settings on the parameters in force; `at` is the click's time
    /// stamp (the sweep's time counts from it). A running sweep is left alone.
    pub fn start(self, at: f64) {
        if self.progress.with_untracked(|p| p.phase == Phase::Running) {
            return;
        }
        self.in_url.set(true);
        self.write_url();
        let base = self.lab.params.get_untracked();
        let settings = self.settings.get_untracked();
        let sweep = match settings.sweep(&base) {
            Ok(s) => s,
            Err(e) => {
                self.progress.set(Progress {
                    phase: Phase::Failed,
                    mode: settings.mode,
                    message: Some(format!("The sweep cannot start: {e}")),
                    ..Progress::default()
                });
                self.report();
                return;
            }
        };
        let columns = match settings.mode {
            Mode::Grid => 0,
            Mode::MonteCarlo => trace_columns(&base),
        };
        let spec = Spec {
            base: base.clone(),
            plan: sweep.plan().clone(),
            columns,
        };
        let spec_json: Rc<str> = spec.to_json().into();
        // The base setup's own run: the one on screen, when it is the exact run of the base.
        let base_shown = self.lab.exact_run().and_then(|_| self.lab.shown_now());
        let base_metrics = base_shown.as_ref().map(|s| {
            let m = s.metrics();
            Metric::ALL.iter().map(|x| x.value(m)).collect()
        });
        let base_trace = base_shown
            .filter(|_| settings.mode == Mode::MonteCarlo)
            .map(|s| reduce(&s.run, base.sim.duration, columns));
        let len = sweep.len();
        let shape = Shape::of(&sweep);
        let mut workers = 0;
        let first = self.inner.try_update_value(|i| {
            i.next_id += 1;
            i.current = Some(Current {
                id: i.next_id,
                sweep: Rc::new(sweep),
                mode: settings.mode,
                settings: settings.clone(),
                base_metrics,
                shape,
                cells: Cells::new(len as usize),
                columns,
                bands: [Band::new(columns), Band::new(columns)],
                traces: Vec::new(),
                base: base_trace,
                started: at,
                finished: None,
            });
            i.spec = spec_json.clone();
            i.local = None;
            i.frame = None;
            i.drawn_cells.clear();
            // A pool that lost a worker is replaced by a whole new one.
            if i.pool
                .as_ref()
                .is_none_or(|p| p.live() < p.len() || p.is_empty())
            {
                let old = i.pool.take();
                set_timeout(move || drop(old), Duration::ZERO);
                i.pool = Some(self.new_pool());
            }
            let live: Vec<bool> = i
                .pool
                .as_ref()
                .map_or(Vec::new(), |p| (0..p.len()).map(|w| p.is_live(w)).collect());
            let mut d = Dispatch::new(len, live);
            workers = d.live();
            let first = d.top_up();
            i.dispatch = d;
            (i.next_id, workers, first)
        });
        let Some((id, live, first)) = first else {
            return;
        };
        self.selected.set(None);
        self.progress.set(Progress {
            phase: Phase::Running,
            mode: settings.mode,
            total: len,
            workers,
            ..Progress::default()
        });
        self.version.update(|v| *v += 1);
        if live == 0 {
            self.run_locally(id, "no Web Worker could start".into());
        } else {
            self.send_batches(id, first);
        }
        self.report();
    }

    fn new_pool(self) -> Pool {
        let on_answer: Rc<dyn Fn(Answer)> = Rc::new(move |a| self.on_answer(a));
        let on_lost: Rc<dyn Fn(usize, String)> = Rc::new(move |w, e| self.on_lost(w, &e));
        Pool::start(pool::size(), on_answer, on_lost)
    }

    /// Sends batches `(worker, indices)` of sweep `id`; a batch the browser refuses makes its
    /// worker lost.
    fn send_batches(self, id: u64, batches: Vec<(usize, Vec<u64>)>) {
        let mut refused = Vec::new();
        self.inner.with_value(|i| {
            let Some(pool) = i.pool.as_ref() else {
                return;
            };
            for (w, b) in &batches {
                if !pool.send(*w, id, &i.spec, b) {
                    refused.push(*w);
                }
            }
        });
        for w in refused {
            self.on_lost(w, "the worker refused the request");
        }
    }

    /// A worker's answer: a cell of the sweep on screen (others are dropped).
    fn on_answer(self, a: Answer) {
        let current = self.with_current(|c| c.map(|c| c.id));
        if current != Some(a.sweep) || !self.running() {
            return;
        }
        let Some(index) = a.index else {
            let e = a.result.err().unwrap_or_default();
            self.fail(&format!("a sweep worker refused the sweep: {e}"));
            return;
        };
        let Some((new, more)) = self
            .inner
            .try_update_value(|i| i.dispatch.answered(a.worker, index))
        else {
            return;
        };
        if !new {
            return;
        }
        if let Some(b) = more {
            self.send_batches(a.sweep, vec![(a.worker, b)]);
        }
        match a.result {
            Ok(c) => self.take_cell(index, &c.line, c.failure.as_deref(), &c.trace),
            Err(e) => self.fail(&format!(
                "a sweep worker could not compute cell {index}: {e}"
            )),
        }
    }

    /// Stores one computed cell, and finishes the sweep with the last.
    fn take_cell(self, index: u64, line: &str, failure: Option<&str>, trace: &[f64]) {
        let stored = self.inner.try_update_value(|i| {
            let c = i.current.as_mut()?;
            let paths = c.sweep.paths().len();
            let cell = match Cell::parse(line, paths, failure) {
                Ok(cell) => cell,
                Err(e) => return Some(Err(e)),
            };
            if c.mode == Mode::MonteCarlo && cell.failure.is_none() {
                if let Some(cols) = super::family::untrace(trace, c.columns) {
                    for (b, col) in c.bands.iter_mut().zip(&cols) {
                        b.add(col);
                    }
                    if index < TRACES_DRAWN {
                        c.traces.push((index, cols));
                    }
                }
            }
            c.cells.put(index, cell);
            let complete = c.cells.complete();
            if complete {
                c.finished = Some(now_ms());
            }
            Some(Ok((
                c.cells.done(),
                c.cells.failed(),
                complete,
                c.started,
                c.finished,
            )))
        });
        match stored.flatten() {
            Some(Ok((done, failed, complete, started, finished))) => {
                self.progress.update(|p| {
                    p.done = done;
                    p.failed = failed;
                    if complete {
                        p.phase = Phase::Done;
                        p.ms = finished.map(|f| f - started);
                    }
                });
                self.version.update(|v| *v += 1);
                if complete {
                    self.inner.update_value(|i| i.local = None);
                }
                self.report();
            }
            Some(Err(e)) => self.fail(&format!("a sweep worker's row is unreadable: {e}")),
            None => {}
        }
    }

    fn running(self) -> bool {
        self.progress.with_untracked(|p| p.phase == Phase::Running)
    }

    /// Stops the sweep with an error.
    fn fail(self, message: &str) {
        self.halt(Phase::Failed, now_ms(), Some(message.to_string()));
    }

    /// A worker failed: its cells go to the others; with none left, the page computes them.
    fn on_lost(self, w: usize, error: &str) {
        web_sys::console::warn_1(&format!("sweep worker {w}: {error}").into());
        let Some((id, resend, live)) = self.inner.try_update_value(|i| {
            if let Some(p) = i.pool.as_mut() {
                p.stop(w);
            }
            let resend = i.dispatch.lost(w);
            (
                i.current.as_ref().map_or(0, |c| c.id),
                resend,
                i.dispatch.live(),
            )
        }) else {
            return;
        };
        if !self.running() {
            return;
        }
        self.progress.update(|p| p.workers = live);
        if live == 0 {
            self.run_locally(id, format!("the sweep workers failed ({error})"));
        } else {
            self.send_batches(id, resend);
        }
        self.report();
    }

    /// Computes the cells left on the page's own thread, one per task (the page stays
    /// responsive between cells).
    fn run_locally(self, id: u64, why: String) {
        let job = self
            .inner
            .with_value(|i| Spec::from_json(&i.spec).and_then(Job::new));
        let job = match job {
            Ok(j) => Rc::new(j),
            Err(e) => {
                self.fail(&format!("the sweep cannot run here: {e}"));
                return;
            }
        };
        self.inner.update_value(|i| {
            let left = i.dispatch.take_all();
            i.local = Some((job, left));
        });
        self.progress.update(|p| {
            p.workers = 0;
            p.message = Some(format!(
                "{why}: the cells are computed on the page's thread, one at a time"
            ));
        });
        set_timeout(move || self.local_step(id), Duration::ZERO);
    }

    fn local_step(self, id: u64) {
        let current = self.with_current(|c| c.map(|c| c.id));
        if current != Some(id) || !self.running() {
            return;
        }
        let next = self.inner.try_update_value(|i| {
            let (job, left) = i.local.as_mut()?;
            let index = (!left.is_empty()).then(|| left.remove(0))?;
            Some((job.clone(), index))
        });
        let Some(Some((job, index))) = next else {
            return;
        };
        if let Some(out) = job.run(index) {
            self.take_cell(index, &out.line, out.failure.map(|f| f.name()), &out.trace);
        }
        set_timeout(move || self.local_step(id), Duration::ZERO);
    }

    /// Cancels the running sweep: its workers are terminated now (a run half done stops
    /// mid-run); `at` is the click's time stamp.
    pub fn cancel(self, at: f64) {
        if self.running() {
            self.halt(Phase::Cancelled, at, None);
        }
    }

    fn halt(self, phase: Phase, at: f64, message: Option<String>) {
        let pool = self.inner.try_update_value(|i| {
            i.local = None;
            i.dispatch = Dispatch::default();
            let mut pool = i.pool.take();
            if let Some(p) = pool.as_mut() {
                p.stop_all();
            }
            (pool, i.current.as_ref().map(|c| c.started))
        });
        let Some((pool, started)) = pool else {
            return;
        };
        // Dropped in a task of its own: this may run in one of the pool's callbacks.
        set_timeout(move || drop(pool), Duration::ZERO);
        self.progress.update(|p| {
            p.phase = phase;
            p.workers = 0;
            p.ms = started.map(|s| at - s);
            if message.is_some() {
                p.message = message;
            }
        });
        self.version.update(|v| *v += 1);
        self.report();
    }

    /// Closes the results (cancelling a running sweep first); the cells are dropped.
    pub fn close(self, at: f64) {
        self.cancel(at);
        self.inner.update_value(|i| {
            i.current = None;
            i.frame = None;
        });
        self.selected.set(None);
        self.hover.set(None);
        self.progress.set(Progress::default());
        self.version.update(|v| *v += 1);
        self.report();
    }

    /// Loads cell `index` of the map into the main view: the parameters in force with the
    /// cell's values set at their paths (a pair path sets both elements, as its slider), as one
    /// edit through the runner. `at` is the click's time stamp.
    pub fn load(self, index: u64, at: f64) {
        let Some((sweep, in_grid)) = self.with_current(|c| {
            c.map(|c| {
                (
                    c.sweep.clone(),
                    c.mode == Mode::Grid && index < c.sweep.len(),
                )
            })
        }) else {
            return;
        };
        if !in_grid {
            return;
        }
        let values = sweep.values(index);
        let paths = sweep.paths();
        let changes: Vec<(&str, Value)> = paths
            .iter()
            .zip(&values)
            .map(|(p, &v)| {
                let json = slider(p).map_or_else(|| serde_json::json!(v), |s| s.json_value(v));
                (*p, json)
            })
            .collect();
        let next = self
            .lab
            .params
            .with_untracked(|p| path::set_many(p, changes));
        match next {
            Ok(p) => {
                if sweep.params(index).as_ref() != Ok(&p) {
                    self.lab.say(
                        "Sweep: the setup changed since the map was computed; the cell's values are set on the setup in force, so its run may differ from the map".into(),
                    );
                }
                self.selected.set(Some(index));
                self.runner.edit(p, at, true);
                self.version.update(|v| *v += 1);
                self.report();
            }
            Err(e) => self
                .lab
                .say(format!("Sweep: this cell cannot be loaded: {e}")),
        }
    }

    /// The cell of the map under a point of its canvas, in CSS pixels from its top left.
    pub fn cell_at(self, x: f64, y: f64) -> Option<u64> {
        self.inner.with_value(|i| {
            let (frame, scale) = i.frame?;
            let shape = i.current.as_ref()?.shape?;
            let (ci, cj) = frame.hit(shape, x * scale, y * scale)?;
            Some(shape.index(ci, cj))
        })
    }

    /// Asks for the sweep's canvases to be drawn at the next frame (once however often asked).
    pub fn request_draw(self) {
        let queue = self.inner.try_update_value(|i| {
            let q = !i.draw_queued;
            i.draw_queued = true;
            q
        });
        if queue == Some(true) {
            request_animation_frame(move || self.draw());
        }
    }

    /// Draws the sweep's canvases with the cells as they are now.
    fn draw(self) {
        self.inner.update_value(|i| i.draw_queued = false);
        let scale = dpr();
        let measure = self.settings.with_untracked(|s| s.measure);
        let selected = self.selected.get_untracked();
        let views = self.family_view.get_untracked();
        let result = self.inner.with_value(|i| {
            let c = i.current.as_ref()?;
            Some(match c.mode {
                Mode::Grid => heatmap::draw_current(c, measure, selected, scale).map(Some),
                Mode::MonteCarlo => {
                    let mut r = Ok(None);
                    for (signal, view) in Signal::ALL.into_iter().zip(views) {
                        if let Err(e) = family_plot::draw_current(c, signal, view, scale) {
                            r = Err(e);
                        }
                    }
                    r
                }
            })
        });
        match result {
            Some(Ok(frame)) => {
                let complete = self.with_current(|c| c.is_some_and(|c| c.cells.complete()));
                let cells = self.with_current(|c| c.map_or(0, |c| c.cells.done()));
                self.inner.update_value(|i| {
                    i.frame = frame.map(|f| (f, scale));
                    i.draws += 1;
                    if i.drawn_cells.len() < MAX_DRAWS_KEPT {
                        i.drawn_cells.push(cells);
                    }
                });
                if complete && self.progress.with_untracked(|p| p.drawn_ms.is_none()) {
                    let started = self.with_current(|c| c.map(|c| c.started));
                    if let Some(s) = started {
                        self.progress.update(|p| p.drawn_ms = Some(now_ms() - s));
                    }
                }
                self.report();
            }
            Some(Err(e)) => web_sys::console::warn_1(&format!("sweep canvas: {e}").into()),
            None => {}
        }
    }

    /// The sweep's CSV when every cell arrived (as `impedance-lab sweep --out` writes it).
    pub fn csv(self) -> Option<String> {
        self.with_current(|c| c.and_then(|c| c.cells.csv(&c.sweep.header())))
    }

    /// The Monte Carlo envelope on screen: columns, end time, and the band of each signal.
    pub fn envelope(self) -> Option<telemetry::EnvelopeView> {
        self.with_current(|c| {
            let c = c.filter(|c| c.mode == Mode::MonteCarlo)?;
            let bands = Signal::ALL
                .iter()
                .zip(&c.bands)
                .map(|(s, b)| (s.name(), b.clone()))
                .collect();
            Some((c.columns, c.sweep.base().sim.duration, bands))
        })
    }

    /// Installs the sweep's functions in the test contract (after [`telemetry::install`]).
    pub fn install_telemetry(self) {
        telemetry::install_sweep(move || self.csv(), move || self.envelope());
        self.report();
    }

    /// Publishes the progress in the test contract.
    fn report(self) {
        let p = self.progress.get_untracked();
        let (draws, frame, drawn_cells) = self
            .inner
            .with_value(|i| (i.draws, i.frame, i.drawn_cells.clone()));
        let (shape, curves) =
            self.with_current(|c| c.map_or((None, 0), |c| (c.shape, c.traces.len())));
        telemetry::sweep(&telemetry::SweepReport {
            state: p.phase.name(),
            mode: p.mode.name(),
            done: p.done,
            total: p.total,
            failed: p.failed,
            workers: p.workers,
            ms: p.ms,
            drawn_ms: p.drawn_ms,
            draws,
            drawn_cells,
            curves,
            shape: shape.map(|s| (s.nx, s.ny)),
            frame: frame.map(|(f, scale)| f.scaled(1.0 / scale)),
            selected: self.selected.get_untracked(),
            message: p.message,
        });
    }
}

/// The columns of a Monte Carlo trace for runs of `base`: about the width of the widest canvas
/// the window can hold (device pixels), and no more than the run has samples.
fn trace_columns(base: &impedance_core::Params) -> usize {
    let width = web_sys::window()
        .and_then(|w| w.inner_width().ok())
        .and_then(|v| v.as_f64())
        .unwrap_or(1200.0);
    let px = (width * dpr()).round() as usize;
    let rec = base.sim.dt * f64::from(base.sim.record_every);
    let samples = (base.sim.duration / rec).floor() as usize + 1;
    px.clamp(200, super::job::MAX_COLUMNS).min(samples.max(2))
}

/// A run reduced to the family's columns, per signal.
fn reduce(run: &Run, t_end: f64, columns: usize) -> [Columns; 2] {
    Signal::ALL.map(|s| Columns::of(run, s, t_end, columns))
}
