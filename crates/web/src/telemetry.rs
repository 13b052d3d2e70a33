//! The test contract: what the page publishes for the end-to-end tests (`tests/e2e`) and the
//! measuring tools (`web/tools`), in one object, `window.__impedanceLab`, and two attributes of
//! `<body>`. Nothing else in the page is read by them, apart from the DOM the user sees (ids,
//! `data-param`, `data-plot`, ...).
//!
//! | field | type | meaning |
//! |---|---|---|
//! | `plots` | array | every plot of [`PlotKind::ALL`], in page order: `{ name, title, yLabel, series: [{ column, label }], views: [name] }` (`column` is a CSV header name; `views` as in the plot's `select[data-plot-view]`) |
//! | `ready` | bool | the first run (or its error) is on screen; also `body[data-ready="1"]` |
//! | `runs` | number | runs finished and drawn (previews and exact runs, errors included); also `body[data-runs]` |
//! | `exact` | bool | the last finished run was the exact one (the scenario's step), not a preview |
//! | `redraws` | number | every finished redraw of the canvases, whatever its cause; also `body[data-redraws]` |
//! | `redrawsBy` | object | the same, per cause: `run`, `pin`, `unpin`, `view`, `resize`, `scroll`, `scrub`, `export` |
//! | `lastRedraw` | object | the last finished redraw: `{ reason, canvases: [name], ms }` |
//! | `lastSimMs`, `lastDrawMs` | number | the last finished run's simulation and drawing time, ms |
//! | `plotMs` | object | each canvas's last drawing time, ms, by plot name (updated with every redraw) |
//! | `latencies` | number[] | per preview: ms from the input event to the preview drawn on screen |
//! | `refineMs` | number[] | per exact run: its simulation plus drawing time, ms |
//! | `idle()` | function → bool | nothing queued, armed, computing or left to draw: the page shows the final run of its parameters |
//! | `shownParam(path)` | function → string or null | the value (JSON text) at a dotted path of the parameters of the run on screen; `null` before a run or for an unknown path |
//! | `lessons` | string[] | the names of the built-in lessons, in the list's order (`?lesson=NAME&step=N` opens one) |
//! | `lesson` | object or null | the lesson step on screen: `{ name, step, picked, answer, mode, veils, reveal }` (`step` counted from 1; `picked` and `answer` are choice numbers counted from 1, `picked` null until the pick; `mode` is `runs` or `hands-on`; `veils`: the highlighted plots are veiled until the pick; `reveal`: the dotted parameters the pick applies, path to JSON text); null without a lesson |
//! | `handsOn` | object | the hands-on loop, updated every frame: `{ running, paused, t, x: [x1, x2], fe: [f1, f2], ee_px: [px, py], grabbed, error, frames, workMs }`: `t` the loop's time (s), `x` the end effector (m), `fe` the force on it (N, Fe), `ee_px` the end effector in CSS pixels from the arm canvas's (`canvas[data-live="arm"]`) top left corner, `grabbed` whether a hand pulls, `error` the message that stopped the loop or null, `frames` the frames so far, `workMs` the last frames' work (simulation and drawing, ms, up to 600), `intervalMs` the last intervals between frames (ms); `{ running: false }` before the mode is first opened |
//!
//! A redraw counts once when its last canvas is drawn: an exact run draws the on-screen canvases
//! at once and the others one per task; pinning and unpinning redraw every canvas.

use impedance_core::params::path;
use impedance_core::Params;
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};

use crate::browser::{get, set};

use crate::plot::PlotKind;
use crate::render::Reason;
use crate::state::{Lab, Timings};

/// The global object's name.
pub const NAME: &str = "__impedanceLab";

fn window() -> Option<web_sys::Window> {
    web_sys::window()
}

/// The contract object (`None` outside a browser or before [`install`]).
fn lab_object() -> Option<JsValue> {
    let w = window()?;
    let o = get(&w, NAME);
    o.is_object().then_some(o)
}

fn push(o: &JsValue, k: &str, v: f64) {
    if let Some(arr) = get(o, k).dyn_ref::<js_sys::Array>() {
        arr.push(&JsValue::from_f64(v));
    }
}

fn body_data(k: &str, v: &str) {
    if let Some(body) = window().and_then(|w| w.document()).and_then(|d| d.body()) {
        let _ = body.dataset().set(k, v);
    }
}

/// The `plots` field: each plot's table entry.
fn plot_specs() -> js_sys::Array {
    let example = Params::default();
    PlotKind::ALL
        .iter()
        .map(|&k| {
            let o: JsValue = js_sys::Object::new().into();
            set(&o, "name", &k.name().into());
            set(&o, "title", &k.title().into());
            set(&o, "yLabel", &k.y_label().into());
            let series: js_sys::Array = k
                .series()
                .iter()
                .map(|s| {
                    let e: JsValue = js_sys::Object::new().into();
                    set(&e, "column", &s.column.name().into());
                    set(&e, "label", &s.label.text(&example).into());
                    e
                })
                .collect();
            set(&o, "series", &series);
            let views: js_sys::Array = k
                .views()
                .iter()
                .map(|v| JsValue::from_str(v.name()))
                .collect();
            set(&o, "views", &views);
            o
        })
        .collect()
}

/// Creates `window.__impedanceLab` with its static fields and its functions. `idle` tells
/// whether the page has nothing left to do.
pub fn install(lab: Lab, idle: impl Fn() -> bool + 'static) {
    let Some(w) = window() else { return };
    let o: JsValue = js_sys::Object::new().into();
    set(&o, "plots", &plot_specs());
    set(&o, "ready", &false.into());
    set(&o, "exact", &false.into());
    set(&o, "runs", &0.into());
    set(&o, "redraws", &0.into());
    let by: JsValue = js_sys::Object::new().into();
    for r in Reason::ALL {
        set(&by, r.name(), &0.into());
    }
    set(&o, "redrawsBy", &by);
    set(&o, "latencies", &js_sys::Array::new());
    set(&o, "refineMs", &js_sys::Array::new());
    let idle = Closure::<dyn Fn() -> bool>::new(idle);
    set(&o, "idle", &idle.into_js_value());
    let shown = Closure::<dyn Fn(JsValue) -> JsValue>::new(move |p: JsValue| {
        let Some(p) = p.as_string() else {
            return JsValue::NULL;
        };
        lab.shown_now()
            .and_then(|s| path::get(&s.run.params, &p))
            .map_or(JsValue::NULL, |v| JsValue::from_str(&path::value_text(&v)))
    });
    set(&o, "shownParam", &shown.into_js_value());
    let names: js_sys::Array = crate::lessons::list()
        .iter()
        .map(|l| JsValue::from_str(&l.name))
        .collect();
    set(&o, "lessons", &names);
    set(&o, "lesson", &JsValue::NULL);
    let live: JsValue = js_sys::Object::new().into();
    set(&live, "running", &false.into());
    set(&o, "handsOn", &live);
    set(&w, NAME, &o);
}

/// The lesson step on screen, for [`lesson`].
pub struct LessonStep<'a> {
    /// The lesson's name.
    pub name: &'a str,
    /// The step, counted from 1.
    pub step: usize,
    /// The choice picked, counted from 1.
    pub picked: Option<usize>,
    /// The right choice, counted from 1.
    pub answer: usize,
    /// `runs` or `hands-on`.
    pub mode: &'a str,
    /// Whether the highlighted plots are veiled until the pick.
    pub veils: bool,
    /// The reveal's dotted parameters and their values (JSON text).
    pub reveal: Vec<(&'a str, String)>,
}

/// Publishes the lesson step on screen (`lesson`), or none.
pub fn lesson(at: Option<LessonStep<'_>>) {
    let Some(o) = lab_object() else { return };
    let v = match at {
        None => JsValue::NULL,
        Some(l) => {
            let v: JsValue = js_sys::Object::new().into();
            set(&v, "name", &l.name.into());
            set(&v, "step", &(l.step as f64).into());
            set(
                &v,
                "picked",
                &l.picked.map_or(JsValue::NULL, |p| (p as f64).into()),
            );
            set(&v, "answer", &(l.answer as f64).into());
            set(&v, "mode", &l.mode.into());
            set(&v, "veils", &l.veils.into());
            let reveal: JsValue = js_sys::Object::new().into();
            for (k, text) in &l.reveal {
                set(&reveal, k, &JsValue::from_str(text));
            }
            set(&v, "reveal", &reveal);
            v
        }
    };
    set(&o, "lesson", &v);
}

/// What the hands-on loop publishes every frame.
pub struct HandsOn<'a> {
    /// Advancing.
    pub running: bool,
    /// Paused by the user.
    pub paused: bool,
    /// The loop's time, s.
    pub t: f64,
    /// The end effector, m.
    pub x: [f64; 2],
    /// The force on it, N.
    pub fe: [f64; 2],
    /// The end effector on the arm canvas, CSS px.
    pub ee_px: [f64; 2],
    /// A hand pulls.
    pub grabbed: bool,
    /// The error that stopped the loop.
    pub error: Option<&'a str>,
    /// Frames drawn.
    pub frames: u64,
    /// The last frames' work, ms.
    pub work_ms: &'a [f64],
    /// The last intervals between frames, ms.
    pub interval_ms: &'a [f64],
}

fn pair(v: [f64; 2]) -> JsValue {
    js_sys::Array::of2(&v[0].into(), &v[1].into()).into()
}

/// Publishes the hands-on loop's state (`handsOn`).
pub fn hands_on(h: &HandsOn<'_>) {
    let Some(o) = lab_object() else { return };
    let l = get(&o, "handsOn");
    if !l.is_object() {
        return;
    }
    set(&l, "running", &h.running.into());
    set(&l, "paused", &h.paused.into());
    set(&l, "t", &h.t.into());
    set(&l, "x", &pair(h.x));
    set(&l, "fe", &pair(h.fe));
    set(&l, "ee_px", &pair(h.ee_px));
    set(&l, "grabbed", &h.grabbed.into());
    set(
        &l,
        "error",
        &h.error.map_or(JsValue::NULL, JsValue::from_str),
    );
    set(&l, "frames", &(h.frames as f64).into());
    let work: js_sys::Array = h.work_ms.iter().map(|&m| JsValue::from_f64(m)).collect();
    set(&l, "workMs", &work);
    let gaps: js_sys::Array = h
        .interval_ms
        .iter()
        .map(|&m| JsValue::from_f64(m))
        .collect();
    set(&l, "intervalMs", &gaps);
}

/// The first run (or its error) is on screen.
pub fn ready() {
    let Some(o) = lab_object() else { return };
    if get(&o, "ready").as_bool() != Some(true) {
        set(&o, "ready", &true.into());
        body_data("ready", "1");
    }
}

/// A redraw finished: `canvases` were drawn for `reason` in `ms` (drawing time only);
/// `plot_ms`: each canvas's last drawing time.
pub fn redraw(reason: Reason, ms: f64, canvases: &[PlotKind], plot_ms: &[(PlotKind, f64)]) {
    let Some(o) = lab_object() else { return };
    let n = get(&o, "redraws").as_f64().unwrap_or(0.0) + 1.0;
    set(&o, "redraws", &n.into());
    let by = get(&o, "redrawsBy");
    if by.is_object() {
        let k = get(&by, reason.name()).as_f64().unwrap_or(0.0) + 1.0;
        set(&by, reason.name(), &k.into());
    }
    let last: JsValue = js_sys::Object::new().into();
    set(&last, "reason", &reason.name().into());
    let names: js_sys::Array = canvases
        .iter()
        .map(|k| JsValue::from_str(k.name()))
        .collect();
    set(&last, "canvases", &names);
    set(&last, "ms", &ms.into());
    set(&o, "lastRedraw", &last);
    let per: JsValue = js_sys::Object::new().into();
    for (k, ms) in plot_ms {
        set(&per, k.name(), &(*ms).into());
    }
    set(&o, "plotMs", &per);
    body_data("redraws", &n.to_string());
}

/// A run finished and is drawn: the `runs`-th, `exact` or a preview; `latency` from the input
/// to the drawn preview (`None` for an exact run).
pub fn run(runs: u64, t: Timings, exact: bool, latency: Option<f64>) {
    let Some(o) = lab_object() else { return };
    set(&o, "lastSimMs", &t.sim_ms.into());
    set(&o, "lastDrawMs", &t.draw_ms.into());
    set(&o, "exact", &exact.into());
    set(&o, "runs", &(runs as f64).into());
    match latency {
        Some(l) => push(&o, "latencies", l),
        None => push(&o, "refineMs", t.sim_ms + t.draw_ms),
    }
    body_data("runs", &runs.to_string());
}
