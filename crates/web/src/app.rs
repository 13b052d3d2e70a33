//! The page: Leptos components for the controls, and the engine that runs the simulation and
//! redraws (newest input wins: a coarse preview at once, the exact run when the slider settles).

use std::cell::RefCell;
use std::time::Duration;

use impedance_core::params::ControllerKind;
use impedance_core::{paper, simulate, Metrics, Params, Run, Scenario, SimError};
use leptos::prelude::*;
use serde_json::Value;
use wasm_bindgen::{JsCast, JsValue};

use crate::controls::{
    apply, format_number, parse_number, Group, Slider, DEFAULT_TORQUE_LIMIT, SLIDERS,
};
use crate::plots::{self, PLOTS};
use crate::query;

/// The step of the coarse preview run while a slider moves, s.
pub const PREVIEW_DT: f64 = 1e-3;
/// Idle time after the last input before the exact run, ms.
pub const SETTLE_MS: u64 = 150;

/// The reactive state the controls show.
#[derive(Clone, Copy)]
struct Ui {
    params: RwSignal<Params>,
    error: RwSignal<String>,
    messages: RwSignal<Vec<String>>,
    sim_ms: RwSignal<f64>,
    draw_ms: RwSignal<f64>,
    exact: RwSignal<bool>,
    metrics: RwSignal<Option<(Metrics, Scenario)>>,
    ghost_metrics: RwSignal<Option<Metrics>>,
    index: RwSignal<usize>,
    samples: RwSignal<usize>,
    t_now: RwSignal<f64>,
    playing: RwSignal<bool>,
    speed: RwSignal<f64>,
    torque_memory: RwSignal<f64>,
}

#[derive(Default)]
struct Engine {
    params: Params,
    shown: Option<Run>,
    exact: Option<Run>,
    ghost: Option<Run>,
    pending_t0: Option<f64>,
    scheduled: bool,
    settle: bool,
    refine: Option<leptos::leptos_dom::helpers::TimeoutHandle>,
    runs: u64,
}

thread_local! {
    static ENGINE: RefCell<Engine> = RefCell::new(Engine::default());
    static UI: RefCell<Option<Ui>> = const { RefCell::new(None) };
}

fn ui() -> Option<Ui> {
    UI.with(|u| *u.borrow())
}

fn with_engine<R>(f: impl FnOnce(&mut Engine) -> R) -> R {
    ENGINE.with(|e| f(&mut e.borrow_mut()))
}

fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// The coarse preview of a run: the step raised to [`PREVIEW_DT`], samples kept 1 ms apart.
pub fn preview_of(p: &Params) -> Params {
    let mut c = p.clone();
    if p.sim.dt < PREVIEW_DT {
        let rec = p.sim.dt * f64::from(p.sim.record_every);
        c.sim.dt = PREVIEW_DT;
        c.sim.record_every = ((rec / PREVIEW_DT).round() as u32).max(1);
    }
    c
}

fn add_message(m: String) {
    if let Some(ui) = ui() {
        ui.messages.update(|v| {
            if v.last() != Some(&m) {
                v.push(m);
            }
            if v.len() > 8 {
                v.remove(0);
            }
        });
    }
}

// ---------------------------------------------------------------- scheduling

/// New parameters from the user: redraw a preview as soon as the event queue is empty (the newest
/// value wins), then the exact run at once (`settle`) or after [`SETTLE_MS`] of quiet.
fn change_params(new: Params, t0: f64, settle: bool) {
    let Some(ui) = ui() else { return };
    let same = with_engine(|e| e.params == new);
    // history.replaceState costs milliseconds: while a slider moves, the URL follows when it rests.
    if settle {
        update_url(&new);
    }
    if same && !settle {
        return;
    }
    let schedule = with_engine(|e| {
        if !same {
            e.params = new.clone();
            e.exact = None;
        }
        e.settle |= settle;
        if let Some(h) = e.refine.take() {
            h.clear();
        }
        if same {
            // Released without a change: just make sure the exact run follows.
            return None;
        }
        e.pending_t0 = Some(e.pending_t0.map_or(t0, |p| p.min(t0)));
        let first = !e.scheduled;
        e.scheduled = true;
        Some(first)
    });
    if !same {
        ui.params.set(new);
    }
    match schedule {
        Some(true) => set_timeout(process_pending, Duration::ZERO),
        Some(false) => {}
        None => schedule_refine(Duration::ZERO),
    }
}

fn schedule_refine(delay: Duration) {
    with_engine(|e| {
        if let Some(h) = e.refine.take() {
            h.clear();
        }
    });
    let handle = set_timeout_with_handle(refine, delay).ok();
    with_engine(|e| e.refine = handle);
}

fn process_pending() {
    let (params, t0, settle) = with_engine(|e| {
        e.scheduled = false;
        (
            e.params.clone(),
            e.pending_t0.take(),
            std::mem::take(&mut e.settle),
        )
    });
    let coarse = preview_of(&params);
    let is_exact = coarse == params;
    let start = now_ms();
    let result = simulate(&coarse).map_err(|e| describe(&e));
    let sim_ms = now_ms() - start;
    finish(result, is_exact, sim_ms, t0);
    if let Some(body) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.body())
    {
        if body.dataset().get("ready").is_none() {
            let _ = body.dataset().set("ready", "1");
        }
    }
    if is_exact {
        update_url(&params);
    } else {
        schedule_refine(if settle {
            Duration::ZERO
        } else {
            Duration::from_millis(SETTLE_MS)
        });
    }
}

fn refine() {
    let (params, pending) = with_engine(|e| {
        e.refine = None;
        (e.params.clone(), e.pending_t0.is_some())
    });
    if !pending {
        update_url(&params);
    }
    if pending || with_engine(|e| e.exact.is_some()) {
        return;
    }
    if !post_to_worker(&params) {
        // No worker: run here (blocks for the length of one exact run).
        let start = now_ms();
        let result = simulate(&params).map_err(|e| describe(&e));
        let sim_ms = now_ms() - start;
        finish(result, true, sim_ms, None);
    }
}

/// The Web Worker that runs the exact simulations; at most one run in flight and one waiting
/// (the newest: an older waiting one is dropped).
struct WorkerState {
    worker: web_sys::Worker,
    busy: bool,
    next_id: u64,
    waiting: Option<(u64, Params)>,
    in_flight: Option<(u64, Params, f64)>,
    _on_message: wasm_bindgen::closure::Closure<dyn FnMut(web_sys::MessageEvent)>,
}

thread_local! {
    static WORKER: RefCell<Option<WorkerState>> = const { RefCell::new(None) };
}

fn start_worker() {
    let opts = web_sys::WorkerOptions::new();
    opts.set_type(web_sys::WorkerType::Module);
    let Ok(worker) = web_sys::Worker::new_with_options("./web/worker.js", &opts) else {
        web_sys::console::warn_1(&"no Web Worker: exact runs on the main thread".into());
        return;
    };
    let on_message = wasm_bindgen::closure::Closure::<dyn FnMut(web_sys::MessageEvent)>::new(
        |ev: web_sys::MessageEvent| on_worker_message(ev.data()),
    );
    worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    WORKER.with(|w| {
        *w.borrow_mut() = Some(WorkerState {
            worker,
            busy: false,
            next_id: 1,
            waiting: None,
            in_flight: None,
            _on_message: on_message,
        })
    });
}

/// Sends a run to the worker (or queues it as the newest); `false` when there is no worker.
fn post_to_worker(params: &Params) -> bool {
    WORKER.with(|w| {
        let mut w = w.borrow_mut();
        let Some(st) = w.as_mut() else { return false };
        let id = st.next_id;
        st.next_id += 1;
        if st.busy {
            st.waiting = Some((id, params.clone()));
        } else {
            send(st, id, params.clone());
        }
        true
    })
}

fn send(st: &mut WorkerState, id: u64, params: Params) {
    let msg = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&msg, &"id".into(), &JsValue::from_f64(id as f64));
    let _ = js_sys::Reflect::set(
        &msg,
        &"params".into(),
        &JsValue::from_str(&params.to_json()),
    );
    if st.worker.post_message(&msg).is_ok() {
        st.busy = true;
        st.in_flight = Some((id, params, now_ms()));
    }
}

fn on_worker_message(data: JsValue) {
    let get =
        |k: &str| js_sys::Reflect::get(&data, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED);
    let id = get("id").as_f64().unwrap_or(-1.0) as u64;
    let ms = get("ms").as_f64().unwrap_or(0.0);
    let done = WORKER.with(|w| {
        let mut w = w.borrow_mut();
        let st = w.as_mut()?;
        st.busy = false;
        let flight = st.in_flight.take();
        if let Some((next, p)) = st.waiting.take() {
            send(st, next, p);
        }
        flight.filter(|(fid, _, _)| *fid == id)
    });
    let Some((_, params, sent)) = done else {
        return;
    };
    // A newer change made this run stale: drop it.
    if with_engine(|e| e.params != params || e.pending_t0.is_some()) {
        return;
    }
    let result = match get("error").as_string() {
        Some(err) => Err(err),
        None => {
            let arr = js_sys::Float64Array::new(&get("data"));
            Ok(crate::flat::unflatten(params, &arr.to_vec()))
        }
    };
    let _ = sent;
    finish(result, true, ms, None);
}

/// What went wrong in a run, and when, for the page's error line.
pub fn describe(e: &SimError) -> String {
    let what = match e {
        SimError::Unreachable { .. } => "Unreachable start",
        SimError::Singular { .. } => "Singular pose",
        SimError::Diverged { .. } => "Divergence",
        SimError::Params(_) => "Invalid parameters",
        SimError::Cancelled { .. } => "Cancelled",
    };
    format!("{what}: {e}")
}

/// Shows a finished run (or its error, keeping the last good plots), updates the timings and the
/// counters the tests wait on.
fn finish(result: Result<Run, String>, exact: bool, sim_ms: f64, t0: Option<f64>) {
    let Some(ui) = ui() else { return };
    let mut draw_ms = 0.0;
    match result {
        Ok(run) => {
            let start = now_ms();
            with_engine(|e| {
                if exact {
                    e.exact = Some(run.clone());
                }
                e.shown = Some(run);
            });
            let n = with_engine(|e| e.shown.as_ref().map_or(0, |r| r.samples.len()));
            ui.samples.set(n);
            if !ui.playing.get_untracked() || ui.index.get_untracked() >= n {
                ui.index.set(n.saturating_sub(1));
            }
            // On screen now; the plots off screen in the following tasks (see `drain_stale`).
            draw_all_of(false);
            draw_ms = now_ms() - start;
            ui.error.set(String::new());
            ui.exact.set(exact);
            let m = with_engine(|e| {
                e.shown
                    .as_ref()
                    .map(|r| (Metrics::of(r), r.params.scenario))
            });
            ui.metrics.set(m);
        }
        Err(text) => {
            let note = if exact {
                String::new()
            } else {
                format!(
                    " (in the {} ms preview; the exact run follows)",
                    PREVIEW_DT * 1e3
                )
            };
            let has_run = with_engine(|e| e.shown.is_some());
            let tail = if has_run {
                " The plots show the last good run."
            } else {
                " There is no earlier good run to show: change a parameter or reset to the paper's values."
            };
            ui.error.set(format!("{text}{note}.{tail}"));
            if exact {
                with_engine(|e| e.exact = None);
                // Plots left stale by previews now show the last good run too.
                if DIRTY.with(|d| !d.borrow().is_empty()) {
                    let start = now_ms();
                    draw_all_of(true);
                    draw_ms = now_ms() - start;
                }
            }
        }
    }
    let latency = t0.map(|t| now_ms() - t);
    if exact && DIRTY.with(|d| !d.borrow().is_empty()) {
        // An exact run redraws every plot, but one plot per task, so that no task blocks the
        // page for long; the run counts as finished (data-runs, `exact`) when the last is drawn.
        set_timeout(
            move || drain_stale(sim_ms, draw_ms, latency),
            Duration::ZERO,
        );
        return;
    }
    done(sim_ms, draw_ms, exact, latency);
}

/// Draws one stale plot, then yields to the event loop; when none is left, the run is done.
fn drain_stale(sim_ms: f64, draw_ms: f64, latency: Option<f64>) {
    let next = DIRTY.with(|d| d.borrow().iter().next().cloned());
    match next {
        Some(name) => {
            let start = now_ms();
            draw_plot(&name);
            // A plot without a canvas must not keep the loop going.
            DIRTY.with(|d| d.borrow_mut().remove(&name));
            let draw_ms = draw_ms + (now_ms() - start);
            set_timeout(
                move || drain_stale(sim_ms, draw_ms, latency),
                Duration::ZERO,
            );
        }
        None => done(sim_ms, draw_ms, true, latency),
    }
}

/// Shows the timings and counts a finished redraw.
fn done(sim_ms: f64, draw_ms: f64, exact: bool, latency: Option<f64>) {
    let Some(ui) = ui() else { return };
    ui.sim_ms.set(sim_ms);
    ui.draw_ms.set(draw_ms);
    let runs = with_engine(|e| {
        e.runs += 1;
        e.runs
    });
    publish(runs, sim_ms, draw_ms, exact, latency);
}

/// `window.__impedanceLab` and `body[data-runs]`, read by the end-to-end tests.
fn publish(runs: u64, sim_ms: f64, draw_ms: f64, exact: bool, latency: Option<f64>) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let lab = js_sys::Reflect::get(&window, &JsValue::from_str("__impedanceLab"))
        .ok()
        .filter(|v| v.is_object())
        .unwrap_or_else(|| {
            let o = js_sys::Object::new();
            let _ = js_sys::Reflect::set(&o, &"latencies".into(), &js_sys::Array::new());
            let _ = js_sys::Reflect::set(&o, &"refineMs".into(), &js_sys::Array::new());
            let _ = js_sys::Reflect::set(&window, &"__impedanceLab".into(), &o);
            o.into()
        });
    let set = |k: &str, v: JsValue| {
        let _ = js_sys::Reflect::set(&lab, &JsValue::from_str(k), &v);
    };
    set("lastSimMs", sim_ms.into());
    set("lastDrawMs", draw_ms.into());
    set("exact", exact.into());
    set("runs", (runs as f64).into());
    let per_plot = js_sys::Object::new();
    PLOT_MS.with(|p| {
        for (name, ms) in p.borrow().iter() {
            let _ =
                js_sys::Reflect::set(&per_plot, &JsValue::from_str(name), &JsValue::from_f64(*ms));
        }
    });
    set("plotMs", per_plot.into());
    let key = if latency.is_some() {
        "latencies"
    } else {
        "refineMs"
    };
    if let Ok(arr) = js_sys::Reflect::get(&lab, &JsValue::from_str(key)) {
        if let Some(arr) = arr.dyn_ref::<js_sys::Array>() {
            arr.push(&JsValue::from_f64(latency.unwrap_or(sim_ms + draw_ms)));
        }
    }
    if let Some(body) = window.document().and_then(|d| d.body()) {
        let _ = body.dataset().set("runs", &runs.to_string());
    }
}

fn update_url(p: &Params) {
    if let Some(w) = web_sys::window() {
        if let Ok(h) = w.history() {
            let url = format!("?{}", query::write(p));
            let _ = h.replace_state_with_url(&JsValue::NULL, "", Some(&url));
        }
    }
}

// ---------------------------------------------------------------- drawing

fn canvas(name: &str) -> Option<web_sys::HtmlCanvasElement> {
    let doc = web_sys::window()?.document()?;
    let el = doc
        .query_selector(&format!("canvas[data-plot=\"{name}\"]"))
        .ok()??;
    el.dyn_into::<web_sys::HtmlCanvasElement>().ok()
}

fn dpr() -> f64 {
    web_sys::window()
        .map_or(1.0, |w| w.device_pixel_ratio())
        .clamp(1.0, 2.0)
}

thread_local! {
    /// Each canvas's CSS size, px, kept by a ResizeObserver: reading `clientWidth` during a
    /// redraw would force a layout of the page (milliseconds after the DOM changed).
    static SIZES: RefCell<std::collections::HashMap<String, (f64, f64)>> = RefCell::new(Default::default());
    static RESIZER: RefCell<Option<Resizer>> = const { RefCell::new(None) };
}

/// The ResizeObserver of the canvases and its callback (kept alive with it).
type Resizer = (
    web_sys::ResizeObserver,
    wasm_bindgen::closure::Closure<dyn FnMut(js_sys::Array)>,
);

/// Matches the canvas's pixel size to its CSS box (times the pixel ratio).
fn fit(c: &web_sys::HtmlCanvasElement, name: &str, scale: f64) {
    let (cw, ch) = SIZES
        .with(|m| m.borrow().get(name).copied())
        .unwrap_or_else(|| (f64::from(c.client_width()), f64::from(c.client_height())));
    let w = (cw * scale).round() as u32;
    let h = (ch * scale).round() as u32;
    if w > 0 && h > 0 && (c.width() != w || c.height() != h) {
        c.set_width(w);
        c.set_height(h);
    }
}

/// Keeps [`SIZES`] current and redraws a canvas whose size changed.
fn observe_sizes() {
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let cb = wasm_bindgen::closure::Closure::<dyn FnMut(js_sys::Array)>::new(
        |entries: js_sys::Array| {
            let mut changed = Vec::new();
            for e in entries.iter() {
                let Ok(e) = e.dyn_into::<web_sys::ResizeObserverEntry>() else {
                    continue;
                };
                let Some(name) = e.target().get_attribute("data-plot") else {
                    continue;
                };
                let r = e.content_rect();
                let size = (r.width(), r.height());
                let old = SIZES.with(|m| m.borrow_mut().insert(name.clone(), size));
                if old.is_some_and(|o| o != size) {
                    changed.push(name);
                }
            }
            for name in changed {
                if name == "arm" {
                    draw_arm();
                } else {
                    draw_plot(&name);
                }
            }
        },
    );
    let Ok(obs) = web_sys::ResizeObserver::new(cb.as_ref().unchecked_ref()) else {
        return;
    };
    if let Ok(list) = doc.query_selector_all("canvas[data-plot]") {
        for i in 0..list.length() {
            if let Some(el) = list
                .item(i)
                .and_then(|n| n.dyn_into::<web_sys::Element>().ok())
            {
                obs.observe(&el);
            }
        }
    }
    RESIZER.with(|r| *r.borrow_mut() = Some((obs, cb)));
}

thread_local! {
    /// The plots inside (or near) the viewport; `None` when there is no IntersectionObserver
    /// (every plot counts as visible).
    static VISIBLE: RefCell<Option<std::collections::HashSet<String>>> = const { RefCell::new(None) };
    /// Plots skipped by a partial redraw: drawn when they scroll in (or by the next full one).
    static DIRTY: RefCell<std::collections::HashSet<String>> = RefCell::new(Default::default());
    /// How long the last redraw of each plot took, ms (published as `__impedanceLab.plotMs`).
    static PLOT_MS: RefCell<Vec<(&'static str, f64)>> = const { RefCell::new(Vec::new()) };
    static OBSERVER: RefCell<Option<Observer>> = const { RefCell::new(None) };
}

/// The IntersectionObserver of the plots and its callback (kept alive with it).
type Observer = (
    web_sys::IntersectionObserver,
    wasm_bindgen::closure::Closure<dyn FnMut(js_sys::Array)>,
);

fn is_visible(name: &str) -> bool {
    VISIBLE.with(|v| v.borrow().as_ref().is_none_or(|v| v.contains(name)))
}

/// Watches which plots are on screen (with a margin of half a screen): a preview redraws only
/// those, and a plot left stale draws itself when it scrolls in.
fn observe_plots() {
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let cb = wasm_bindgen::closure::Closure::<dyn FnMut(js_sys::Array)>::new(
        |entries: js_sys::Array| {
            let mut stale = Vec::new();
            VISIBLE.with(|v| {
                let mut v = v.borrow_mut();
                let set = v.get_or_insert_with(Default::default);
                for e in entries.iter() {
                    let Ok(e) = e.dyn_into::<web_sys::IntersectionObserverEntry>() else {
                        continue;
                    };
                    let Some(name) = e.target().get_attribute("data-plot") else {
                        continue;
                    };
                    if e.is_intersecting() {
                        if DIRTY.with(|d| d.borrow().contains(&name)) {
                            stale.push(name.clone());
                        }
                        set.insert(name);
                    } else {
                        set.remove(&name);
                    }
                }
            });
            for name in stale {
                draw_plot(&name);
            }
        },
    );
    let opts = web_sys::IntersectionObserverInit::new();
    opts.set_root_margin("50% 0px 50% 0px");
    let Ok(obs) =
        web_sys::IntersectionObserver::new_with_options(cb.as_ref().unchecked_ref(), &opts)
    else {
        return;
    };
    VISIBLE.with(|v| *v.borrow_mut() = Some(Default::default()));
    for name in PLOTS {
        if let Ok(Some(el)) = doc.query_selector(&format!("canvas[data-plot=\"{name}\"]")) {
            obs.observe(&el);
        }
    }
    OBSERVER.with(|o| *o.borrow_mut() = Some((obs, cb)));
}

/// Redraws one plot of the shown run (if it has a canvas).
fn draw_plot(name: &str) {
    let scale = dpr();
    let Some(name) = PLOTS.into_iter().find(|n| *n == name) else {
        return;
    };
    with_engine(|e| {
        let Some(run) = e.shown.as_ref() else { return };
        let Some(c) = canvas(name) else { return };
        let start = now_ms();
        fit(&c, name, scale);
        let columns = (c.width() as usize).max(50);
        let spec = plots::chart(name, run, e.ghost.as_ref(), columns);
        if let Err(err) = plots::draw(c, &spec, scale) {
            web_sys::console::warn_1(&format!("plot {name}: {err}").into());
        }
        DIRTY.with(|d| d.borrow_mut().remove(name));
        let ms = now_ms() - start;
        PLOT_MS.with(|p| {
            let mut p = p.borrow_mut();
            match p.iter_mut().find(|(n, _)| *n == name) {
                Some(slot) => slot.1 = ms,
                None => p.push((name, ms)),
            }
        });
    });
}

/// Redraws the arm and the plots: every plot when `full`, else only those on screen (the others
/// are marked stale and drawn when they scroll in).
fn draw_all_of(full: bool) {
    for name in PLOTS {
        if full || is_visible(name) {
            draw_plot(name);
        } else {
            DIRTY.with(|d| d.borrow_mut().insert(name.to_string()));
        }
    }
    let start = now_ms();
    draw_arm();
    let ms = now_ms() - start;
    PLOT_MS.with(|p| {
        let mut p = p.borrow_mut();
        match p.iter_mut().find(|(n, _)| *n == "arm") {
            Some(slot) => slot.1 = ms,
            None => p.push(("arm", ms)),
        }
    });
}

fn draw_all() {
    draw_all_of(true);
}

fn draw_arm() {
    let Some(ui) = ui() else { return };
    let scale = dpr();
    let index = ui.index.get_untracked();
    let t = with_engine(|e| {
        let run = e.shown.as_ref()?;
        let c = canvas("arm")?;
        fit(&c, "arm", scale);
        if let Err(err) = plots::draw_arm(c, run, e.ghost.as_ref(), index, scale) {
            web_sys::console::warn_1(&format!("arm: {err}").into());
        }
        run.samples.get(index).map(|s| s.t)
    });
    if let Some(t) = t {
        ui.t_now.set(t);
    }
}

fn play_step(last: f64) {
    let Some(ui) = ui() else { return };
    if !ui.playing.get_untracked() {
        return;
    }
    let now = now_ms();
    let dt_sample = with_engine(|e| {
        e.shown
            .as_ref()
            .and_then(|r| (r.samples.len() > 1).then(|| r.samples[1].t - r.samples[0].t))
    })
    .unwrap_or(1e-3);
    let n = ui.samples.get_untracked();
    let advance = ((now - last) * 1e-3 * ui.speed.get_untracked() / dt_sample).round() as usize;
    let next = ui.index.get_untracked() + advance.max(1);
    if next >= n {
        ui.index.set(n.saturating_sub(1));
        ui.playing.set(false);
    } else {
        ui.index.set(next);
    }
    draw_arm();
    request_animation_frame(move || play_step(now));
}

// ---------------------------------------------------------------- export

fn download(name: &str, href: &str) {
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    if let Ok(a) = doc.create_element("a") {
        if let Ok(a) = a.dyn_into::<web_sys::HtmlAnchorElement>() {
            a.set_href(href);
            a.set_download(name);
            if let Some(body) = doc.body() {
                let _ = body.append_child(&a);
                a.click();
                let _ = body.remove_child(&a);
            }
        }
    }
}

fn download_text(name: &str, text: &str, mime: &str) {
    let parts = js_sys::Array::of1(&JsValue::from_str(text));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let Ok(blob) = web_sys::Blob::new_with_str_sequence_and_options(&parts, &opts) else {
        return;
    };
    if let Ok(url) = web_sys::Url::create_object_url_with_blob(&blob) {
        download(name, &url);
        set_timeout(
            move || {
                let _ = web_sys::Url::revoke_object_url(&url);
            },
            Duration::from_secs(5),
        );
    }
}

fn export_csv() {
    let (params, cached) = with_engine(|e| (e.params.clone(), e.exact.clone()));
    let run = match cached {
        Some(r) => Ok(r),
        None => simulate(&params),
    };
    match run {
        Ok(r) => download_text("impedance-lab.csv", &r.to_csv(), "text/csv"),
        Err(e) => add_message(format!("CSV export: no run to export: {e}")),
    }
}

fn export_png(name: &str) {
    if DIRTY.with(|d| d.borrow().contains(name)) {
        draw_plot(name);
    }
    if let Some(c) = canvas(name) {
        match c.to_data_url() {
            Ok(url) => download(&format!("impedance-lab-{name}.png"), &url),
            Err(_) => add_message(format!("PNG export of {name} failed")),
        }
    }
}

// ---------------------------------------------------------------- mount

/// Mounts the page into `<body>`, reads the URL query and draws the first (exact) run.
pub fn start() {
    let search = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    let (params, messages) = query::read(&query::pairs(&search));
    let ui = Ui {
        params: RwSignal::new(params.clone()),
        error: RwSignal::new(String::new()),
        messages: RwSignal::new(messages),
        sim_ms: RwSignal::new(0.0),
        draw_ms: RwSignal::new(0.0),
        exact: RwSignal::new(false),
        metrics: RwSignal::new(None),
        ghost_metrics: RwSignal::new(None),
        index: RwSignal::new(0),
        samples: RwSignal::new(0),
        t_now: RwSignal::new(0.0),
        playing: RwSignal::new(false),
        speed: RwSignal::new(0.5),
        torque_memory: RwSignal::new(
            params
                .controller
                .torque_limit
                .unwrap_or(DEFAULT_TORQUE_LIMIT),
        ),
    };
    UI.with(|u| *u.borrow_mut() = Some(ui));
    with_engine(|e| e.params = params.clone());
    publish_init();
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("loading"))
    {
        el.remove();
    }
    leptos::mount::mount_to_body(move || view! { <App ui=ui/> });
    update_url(&params);
    observe_plots();
    observe_sizes();
    start_worker();
    // The first run: a preview at once, the exact run from the worker right after.
    with_engine(|e| {
        e.scheduled = true;
        e.settle = true;
    });
    set_timeout(process_pending, Duration::ZERO);
    if let Some(w) = web_sys::window() {
        let cb = wasm_bindgen::closure::Closure::<dyn Fn()>::new(draw_all);
        let _ = w.add_event_listener_with_callback("resize", cb.as_ref().unchecked_ref());
        cb.forget();
    }
}

fn publish_init() {
    if let Some(w) = web_sys::window() {
        let o = js_sys::Object::new();
        let _ = js_sys::Reflect::set(&o, &"latencies".into(), &js_sys::Array::new());
        let _ = js_sys::Reflect::set(&o, &"refineMs".into(), &js_sys::Array::new());
        let _ = js_sys::Reflect::set(&o, &"exact".into(), &false.into());
        let _ = js_sys::Reflect::set(&w, &"__impedanceLab".into(), &o);
    }
}

// ---------------------------------------------------------------- components

fn set_path(path: &str, value: Value, t0: f64, settle: bool) {
    let current = with_engine(|e| e.params.clone());
    match apply(&current, path, value) {
        Ok(p) => change_params(p, t0, settle),
        Err(m) => add_message(m),
    }
}

#[component]
fn App(ui: Ui) -> impl IntoView {
    view! {
        <header class="top">
            <div>
                <h1>"Impedance Lab"</h1>
                <p class="lede">
                    "A two-link arm under the robust (47) and adaptive robust (57) impedance controllers. "
                    "Move a slider: a quick preview (1 ms step) is drawn while you drag, the exact run "
                    "(the scenario's step) when you let go. Break the controller, pin a run to compare, share the URL."
                </p>
            </div>
            <div class="status" aria-live="polite">
                <span>"simulation "<b id="sim-ms">{move || format!("{:.1}", ui.sim_ms.get())}</b>" ms"</span>
                <span>"redraw "<b id="draw-ms">{move || format!("{:.1}", ui.draw_ms.get())}</b>" ms"</span>
                <span class=move || if ui.exact.get() { "badge exact" } else { "badge preview" }>
                    {move || if ui.exact.get() { "exact run" } else { "preview" }}
                </span>
            </div>
        </header>
        <div id="error" role="alert" class="error" hidden=move || ui.error.with(String::is_empty)>
            {move || ui.error.get()}
        </div>
        <div id="messages" class="messages" aria-live="polite">
            {move || ui.messages.get().into_iter().map(|m| view! { <div class="message">{m}</div> }).collect_view()}
        </div>
        <div class="layout">
            <aside class="controls">
                <Scenario ui=ui/>
                {Group::ALL.into_iter().map(|g| view! { <GroupPanel ui=ui group=g/> }).collect_view()}
            </aside>
            <main class="plots">
                <section class="card arm-card">
                    <canvas data-plot="arm" class="arm" aria-label="The arm drawn to scale against the wall"></canvas>
                    <div class="player">
                        <button id="play" on:click=move |_| {
                            let n = ui.samples.get_untracked();
                            if ui.playing.get_untracked() {
                                ui.playing.set(false);
                            } else {
                                if ui.index.get_untracked() + 1 >= n {
                                    ui.index.set(0);
                                }
                                ui.playing.set(true);
                                let t = now_ms();
                                request_animation_frame(move || play_step(t));
                            }
                        }>{move || if ui.playing.get() { "❚❚ pause" } else { "▶ play" }}</button>
                        <label for="scrubber" class="sr">"time"</label>
                        <input type="range" id="scrubber" min="0" aria-label="time scrubber"
                            prop:max=move || ui.samples.get().saturating_sub(1).to_string()
                            prop:value=move || ui.index.get().to_string()
                            on:input=move |ev| {
                                if let Ok(i) = event_target_value(&ev).parse::<usize>() {
                                    ui.index.set(i);
                                    draw_arm();
                                }
                            }/>
                        <span class="time">{move || format!("t = {:.3} s", ui.t_now.get())}</span>
                        <label for="speed">"speed"</label>
                        <select id="speed" on:change=move |ev| {
                            if let Ok(v) = event_target_value(&ev).parse::<f64>() { ui.speed.set(v) }
                        }>
                            <option value="0.1">"0.1×"</option>
                            <option value="0.25">"0.25×"</option>
                            <option value="0.5" selected>"0.5×"</option>
                            <option value="1">"1×"</option>
                        </select>
                        <button data-export-png="arm" on:click=move |_| export_png("arm")>"PNG"</button>
                    </div>
                </section>
                <MetricsPanel ui=ui/>
                {PLOTS.into_iter().map(|name| view! {
                    <section class="card">
                        <canvas data-plot=name aria-label=format!("plot {name}")></canvas>
                        <div class="plot-foot">
                            <p class="hint">{hint(name)}</p>
                            <button data-export-png=name on:click=move |_| export_png(name)>"PNG"</button>
                        </div>
                    </section>
                }).collect_view()}
            </main>
        </div>
    }
}

fn hint(name: &str) -> &'static str {
    match name {
        "x1" => "X1 follows Xt1 = Xd1 − y: in contact the impedance filter moves the target back so the force stays bounded.",
        "x2" => "Free axis: X2 should lock onto Xd2 within about half a second.",
        "error" => "e = Xt − X in millimetres: the start error, then convergence. Raise α or γ to shrink it; push them too far and it breaks.",
        "force" => "Against the wall the force settles at Kd·k_w·(cx − x_w)/(Kd + k_w) (MODEL.md §4), not at the paper's 5 N; F_ref adds force tracking.",
        "torque" => "Torques at the joints after any saturation: the paper's gains ask for large torques at the start.",
        "sliding" => "The sliding variable S_q and the Lyapunov function V (34) should fall by orders of magnitude.",
        _ => "η bounds the unstructured uncertainty: fixed for the robust controller, estimated online by the adaptive one.",
    }
}

#[component]
fn Scenario(ui: Ui) -> impl IntoView {
    let kind = move || match ui.params.with(|p| p.controller.kind) {
        ControllerKind::Robust => "robust",
        ControllerKind::Adaptive => "adaptive",
    };
    view! {
        <section class="group">
            <h2>"Scenario and controller"</h2>
            <div class="row">
                <label for="scenario">"Paper scenario"</label>
                <select id="scenario" prop:value=move || ui.params.with(|p| p.scenario.name())
                    on:change=move |ev| {
                        match Scenario::from_name(&event_target_value(&ev)) {
                            Ok(s) => change_params(Params::preset(s), ev.time_stamp(), true),
                            Err(e) => add_message(e.to_string()),
                        }
                    }>
                    {Scenario::ALL.into_iter().map(|s| view! { <option value=s.name()>{s.name()}": "{s.title()}</option> }).collect_view()}
                </select>
            </div>
            <div class="row">
                <label for="controller-kind">"Controller"</label>
                <select id="controller-kind" prop:value=kind
                    on:change=move |ev| set_path("controller.kind", Value::String(event_target_value(&ev)), ev.time_stamp(), true)>
                    <option value="robust">"robust (47): fixed η"</option>
                    <option value="adaptive">"adaptive robust (57): η̂ estimated"</option>
                </select>
            </div>
            <div class="row">
                <label for="force-map">"Force feed-forward"</label>
                <select id="force-map"
                    prop:value=move || ui.params.with(|p| if p.controller.force_map == impedance_core::params::ForceMap::Transpose { "transpose" } else { "inverse" })
                    on:change=move |ev| set_path("controller.force_map", Value::String(event_target_value(&ev)), ev.time_stamp(), true)>
                    <option value="transpose">"Jᵀ Fe (physical)"</option>
                    <option value="inverse">"J⁻¹ Fe (as printed)"</option>
                </select>
            </div>
            <div class="row">
                <label for="regressor">"Regressor W"</label>
                <select id="regressor"
                    prop:value=move || ui.params.with(|p| if p.controller.regressor == impedance_core::params::RegressorForm::Christoffel { "christoffel" } else { "table3" })
                    on:change=move |ev| set_path("controller.regressor", Value::String(event_target_value(&ev)), ev.time_stamp(), true)>
                    <option value="christoffel">"Christoffel (Property 2 holds)"</option>
                    <option value="table3">"Table 3 as printed"</option>
                </select>
            </div>
            <div class="buttons">
                <button id="reset" title="Every parameter back to the paper's values for this scenario"
                    on:click=move |ev| {
                        let s = ui.params.with_untracked(|p| p.scenario);
                        change_params(Params::preset(s), ev.time_stamp(), true);
                    }>"Reset to the paper's values"</button>
                <button id="pin" title="Keep the current run as a grey ghost on every plot"
                    on:click=move |_| {
                        let g = with_engine(|e| { e.ghost = e.exact.clone().or_else(|| e.shown.clone()); e.ghost.as_ref().map(Metrics::of) });
                        ui.ghost_metrics.set(g);
                        draw_all();
                    }>"Pin as ghost"</button>
                <button id="unpin" on:click=move |_| {
                    with_engine(|e| e.ghost = None);
                    ui.ghost_metrics.set(None);
                    draw_all();
                }>"Unpin"</button>
            </div>
            <div class="buttons">
                <button id="export-csv" on:click=move |_| export_csv()>"Export CSV"</button>
                <button id="export-json" on:click=move |_| {
                    let p = with_engine(|e| e.params.clone());
                    download_text("impedance-lab-params.json", &(p.to_json() + "\n"), "application/json");
                }>"Export parameters (JSON)"</button>
                <button id="clear-messages" on:click=move |_| ui.messages.set(Vec::new())>"Clear messages"</button>
            </div>
        </section>
    }
}

#[component]
fn GroupPanel(ui: Ui, group: Group) -> impl IntoView {
    let extra = match group {
        Group::Wall => Some(view! {
            <div class="row check">
                <input type="checkbox" id="wall-enabled" prop:checked=move || ui.params.with(|p| p.wall.enabled)
                    on:change=move |ev| set_path("wall.enabled", Value::Bool(event_target_checked(&ev)), ev.time_stamp(), true)/>
                <label for="wall-enabled">"Wall present (vertical, one-sided, at x = x_w)"</label>
            </div>
        }.into_any()),
        Group::Force => Some(view! {
            <div class="row check">
                <input type="checkbox" id="torque-limit-enabled"
                    prop:checked=move || ui.params.with(|p| p.controller.torque_limit.is_some())
                    on:change=move |ev| {
                        let v = if event_target_checked(&ev) {
                            serde_json::json!(ui.torque_memory.get_untracked())
                        } else {
                            Value::Null
                        };
                        set_path("controller.torque_limit", v, ev.time_stamp(), true);
                    }/>
                <label for="torque-limit-enabled">"Torque limit on (actuator saturation |τ_i| ≤ τ_max)"</label>
            </div>
        }.into_any()),
        _ => None,
    };
    view! {
        <section class="group">
            <h2>{group.title()}</h2>
            {extra}
            {SLIDERS.iter().filter(move |s| s.group == group).map(|s| view! { <SliderRow ui=ui s=s/> }).collect_view()}
        </section>
    }
}

#[component]
fn SliderRow(ui: Ui, s: &'static Slider) -> impl IntoView {
    let label = s.label();
    let id = s.id();
    let number_id = format!("{id}-n");
    let shown = move || {
        ui.params.with(|p| {
            s.value(p)
                .or_else(|| (s.path == "controller.torque_limit").then(|| ui.torque_memory.get()))
        })
    };
    let number_ref = NodeRef::<leptos::html::Input>::new();
    Effect::new(move |_| {
        let v = shown();
        if let Some(el) = number_ref.get() {
            if parse_number(&el.value()).ok() != v {
                el.set_value(&v.map(format_number).unwrap_or_default());
            }
        }
    });
    let commit = move |v: f64, t0: f64, settle: bool| {
        if s.path == "controller.torque_limit" {
            ui.torque_memory.set(v);
        }
        set_path(s.path, s.json_value(v), t0, settle);
    };
    let off = move || {
        s.path == "controller.torque_limit"
            && ui.params.with(|p| p.controller.torque_limit.is_none())
    };
    view! {
        <div class="slider" class:off=off>
            <label for=id.clone()>{label.clone()}</label>
            <div class="inputs">
                <input type="range" id=id data-param=s.path aria-label=label.clone()
                    min=s.min.to_string() max=s.max.to_string() step=s.step.to_string()
                    prop:value=move || shown().map(format_number).unwrap_or_default()
                    on:input=move |ev| {
                        if let Ok(v) = parse_number(&event_target_value(&ev)) { commit(v, ev.time_stamp(), false) }
                    }
                    on:change=move |ev| {
                        if let Ok(v) = parse_number(&event_target_value(&ev)) { commit(v, ev.time_stamp(), true) }
                    }/>
                <input type="number" id=number_id data-param-number=s.path node_ref=number_ref
                    aria-label=format!("{label} (exact value)") step="any"
                    on:input=move |ev| {
                        if let Ok(v) = parse_number(&event_target_value(&ev)) {
                            let current = with_engine(|e| e.params.clone());
                            if apply(&current, s.path, s.json_value(v)).is_ok() { commit(v, ev.time_stamp(), false) }
                        }
                    }
                    on:change=move |ev| {
                        match parse_number(&event_target_value(&ev)) {
                            Ok(v) => commit(v, ev.time_stamp(), true),
                            Err(m) => add_message(format!("{}: {m}", s.path)),
                        }
                        // Show the value in force (a rejected one is replaced by it).
                        let v = shown();
                        if let Some(el) = number_ref.get() { el.set_value(&v.map(format_number).unwrap_or_default()); }
                    }/>
                <span class="unit">{s.unit()}</span>
            </div>
        </div>
    }
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.digits$}"))
}

#[component]
fn MetricsPanel(ui: Ui) -> impl IntoView {
    let rows = move || {
        let Some((m, scenario)) = ui.metrics.get() else {
            return Vec::new();
        };
        let g = ui.ghost_metrics.get();
        let r = paper::reported(scenario);
        let settle = |v: Option<f64>| v.map_or_else(|| "not settled".into(), |t| format!("{t:.3}"));
        vec![
            (
                "max |e1| (mm)",
                format!("{:.2}", m.max_error_mm[0]),
                fmt_opt(r.max_error_mm[0], 0),
                g.as_ref().map(|g| format!("{:.2}", g.max_error_mm[0])),
            ),
            (
                "max |e2| (mm)",
                format!("{:.2}", m.max_error_mm[1]),
                fmt_opt(r.max_error_mm[1], 0),
                g.as_ref().map(|g| format!("{:.2}", g.max_error_mm[1])),
            ),
            (
                "settle e1 ≤ 1 mm (s)",
                settle(m.settle_time_s[0]),
                fmt_opt(r.converge_s, 1),
                g.as_ref().map(|g| settle(g.settle_time_s[0])),
            ),
            (
                "settle e2 ≤ 1 mm (s)",
                settle(m.settle_time_s[1]),
                fmt_opt(r.converge_s, 1),
                g.as_ref().map(|g| settle(g.settle_time_s[1])),
            ),
            (
                "peak Fe1 (N)",
                format!("{:.3}", m.force_peak_n),
                "—".into(),
                g.as_ref().map(|g| format!("{:.3}", g.force_peak_n)),
            ),
            (
                "steady Fe1, last 1 s (N)",
                format!("{:.3}", m.force_steady_n),
                fmt_opt(r.desired_force_n, 1),
                g.as_ref().map(|g| format!("{:.3}", g.force_steady_n)),
            ),
            (
                "analytic steady Fe1 §4 (N)",
                fmt_opt(m.force_steady_analytic_n, 3),
                "—".into(),
                g.as_ref().map(|g| fmt_opt(g.force_steady_analytic_n, 3)),
            ),
            (
                "peak |τ1|, |τ2| (N m)",
                format!("{:.1}, {:.1}", m.torque_peak_nm[0], m.torque_peak_nm[1]),
                "—".into(),
                g.as_ref()
                    .map(|g| format!("{:.1}, {:.1}", g.torque_peak_nm[0], g.torque_peak_nm[1])),
            ),
            (
                "rms τ1, τ2 (N m)",
                format!("{:.2}, {:.2}", m.torque_rms_nm[0], m.torque_rms_nm[1]),
                "—".into(),
                g.as_ref()
                    .map(|g| format!("{:.2}, {:.2}", g.torque_rms_nm[0], g.torque_rms_nm[1])),
            ),
            (
                "final η (N m)",
                format!("{:.3}", m.eta_final),
                fmt_opt(r.eta_final, 1),
                g.as_ref().map(|g| format!("{:.3}", g.eta_final)),
            ),
        ]
    };
    let summary = move || {
        ui.metrics.with(|m| {
            m.as_ref()
                .map(|(_, s)| paper::reported(*s).summary)
                .unwrap_or_default()
        })
    };
    view! {
        <section class="card metrics" id="metrics">
            <h2>"Metrics of this run beside the paper's figures"</h2>
            <table>
                <thead><tr><th>"metric"</th><th>"this run"</th><th>"paper reports"</th>
                    {move || ui.ghost_metrics.with(Option::is_some).then(|| view! { <th>"pinned"</th> })}</tr></thead>
                <tbody>
                    {move || rows().into_iter().map(|(k, v, p, g)| view! {
                        <tr><th scope="row">{k}</th><td>{v}</td><td>{p}</td>{g.map(|g| view! { <td class="ghost">{g}</td> })}</tr>
                    }).collect_view()}
                </tbody>
            </table>
            <p class="hint">"Paper: "{summary}". The paper's 5 N is its desired force; its own equations settle at the analytic value (MODEL.md §4)."</p>
        </section>
    }
}
