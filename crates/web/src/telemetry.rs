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
//! | `latencies` | number[] | per preview that answers input no preview answered yet: ms from the earliest such input event to its canvases on screen drawn |
//! | `exactLatencies` | number[] | per exact run that answers input: ms from the earliest input event it answers (whether a preview answered it first or not) to its canvases on screen drawn |
//! | `live` | bool | the last finished run was computed while the exact runs are live ([`crate::scheduler::Scheduler::live`]: the exact run is predicted to simulate within [`crate::scheduler::LIVE_BUDGET_MS`], from the cheapest cost per step of the last five), so a moving slider gets exact runs, not previews |
//! | `refineMs` | number[] | per exact run: its simulation plus drawing time, ms |
//! | `idle()` | function → bool | nothing queued, armed, computing or left to draw, and the URL written: the page shows the final run of its parameters on every canvas |
//! | `shownParam(path)` | function → string or null | the value (JSON text) at a dotted path of the parameters of the run on screen; `null` before a run or for an unknown path |
//! | `lessons` | string[] | the names of the built-in lessons, in the list's order (`?lesson=NAME&step=N` opens one) |
//! | `lesson` | object or null | the lesson step on screen: `{ name, step, picked, answer, mode, veils, reveal }` (`step` counted from 1; `picked` and `answer` are choice numbers counted from 1, `picked` null until the pick; `mode` is `runs` or `hands-on`; `veils`: the highlighted plots are veiled until the pick; `reveal`: the dotted parameters the pick applies, path to JSON text); null without a lesson |
//! | `handsOn` | object | the hands-on loop, updated every frame: `{ running, paused, t, x: [x1, x2], fe: [f1, f2], ee_px: [px, py], grabbed, error, frames, workMs }`: `t` the loop's time (s), `x` the end effector (m), `fe` the force on it (N, Fe), `ee_px` the end effector in CSS pixels from the arm canvas's (`canvas[data-live="arm"]`) top left corner, `grabbed` whether a hand pulls, `error` the message that stopped the loop or null, `frames` the frames so far, `workMs` the last frames' work (simulation and drawing, ms, up to 600), `intervalMs` the last intervals between frames (ms); `{ running: false }` before the mode is first opened |
//! | `sweep` | object | the Sweep panel ([`crate::sweep`]), see below |
//!
//! The `sweep` object:
//!
//! | field | type | meaning |
//! |---|---|---|
//! | `state` | string | `idle` (no sweep on screen), `running`, `done`, `cancelled`, `failed` |
//! | `mode` | string | `grid` or `montecarlo` |
//! | `done`, `total`, `failed` | number | cells arrived, cells in all, cells whose run failed |
//! | `workers` | number | the pool's running Web Workers (they stay between sweeps; a cancel terminates them: 0; 0 too when the cells are computed on the page's own thread) |
//! | `ms` | number or null | from the click on Start (its event's time stamp) to the last cell's arrival, or to the cancel; `null` while running |
//! | `drawnMs` | number or null | from the click on Start to the canvases drawn with every cell |
//! | `draws` | number | finished draws of the sweep's canvases |
//! | `drawnCells` | number[] | per draw of this sweep, how many cells it showed (the first draws come while cells arrive) |
//! | `curves` | number | Monte Carlo: the arms drawn as lines (the envelope covers every arm that ran) |
//! | `shape` | object or null | a grid's `{ nx, ny }` (cells across, up; `ny` 1 for one axis); `null` for Monte Carlo |
//! | `frame` | object or null | the map's plotting area in CSS pixels of its canvas (`canvas[data-sweep-plot="map"]`): `{ left, top, width, height }`; cell `(i, j)` spans `width / nx` from `left + i width / nx`, row `j` counted up from the bottom |
//! | `selected` | number or null | the run index of the cell loaded into the main view |
//! | `message` | string or null | why the sweep failed, or a note |
//! | `csv()` | function → string or null | the sweep's rows as `impedance-lab sweep --out` writes them, once every cell arrived |
//! | `envelope()` | function → object or null | Monte Carlo: `{ columns, tEnd, runs, x1: { min, mean, max }, fe1: { ... } }`, each an array of one number per column (`null` where a column has no sample); column `c` holds the samples with `floor(t / tEnd × columns) = c` (the last sample in the last column) |
//!
//! A redraw counts once when its last canvas is drawn: an exact run draws the on-screen canvases
//! at once and the others one per task; pinning and unpinning redraw every canvas.

use impedance_core::params::path;
use impedance_core::Params;
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};

use crate::browser::{get, set};

use crate::plot::PlotKind;
use crate::render::sets::Reason;
use crate::state::{Lab, Timings};
use crate::sweep::family::Band;
use crate::sweep::map::Frame;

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
    set(&o, "exactLatencies", &js_sys::Array::new());
    set(&o, "live", &false.into());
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
    set(&o, "sweep", &js_sys::Object::new());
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
    sweep(&SweepReport::default());
}

/// The `sweep` field's facts (see the table above).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepReport {
    /// `state`.
    pub state: &'static str,
    /// `mode`.
    pub mode: &'static str,
    /// `done`.
    pub done: u64,
    /// `total`.
    pub total: u64,
    /// `failed`.
    pub failed: u64,
    /// `workers`.
    pub workers: usize,
    /// `ms`.
    pub ms: Option<f64>,
    /// `drawnMs`.
    pub drawn_ms: Option<f64>,
    /// `draws`.
    pub draws: u64,
    /// `drawnCells`.
    pub drawn_cells: Vec<u64>,
    /// `curves`.
    pub curves: usize,
    /// `shape`: `(nx, ny)`.
    pub shape: Option<(u32, u32)>,
    /// `frame`, CSS pixels.
    pub frame: Option<Frame>,
    /// `selected`.
    pub selected: Option<u64>,
    /// `message`.
    pub message: Option<String>,
}

fn number_or_null(v: Option<f64>) -> JsValue {
    v.filter(|x| x.is_finite())
        .map_or(JsValue::NULL, JsValue::from_f64)
}

/// Publishes the sweep's facts in `window.__impedanceLab.sweep`.
pub fn sweep(r: &SweepReport) {
    let Some(o) = lab_object() else { return };
    let s = get(&o, "sweep");
    if !s.is_object() {
        return;
    }
    set(
        &s,
        "state",
        &(if r.state.is_empty() { "idle" } else { r.state }).into(),
    );
    set(
        &s,
        "mode",
        &(if r.mode.is_empty() { "grid" } else { r.mode }).into(),
    );
    set(&s, "done", &(r.done as f64).into());
    set(&s, "total", &(r.total as f64).into());
    set(&s, "failed", &(r.failed as f64).into());
    set(&s, "workers", &(r.workers as f64).into());
    set(&s, "ms", &number_or_null(r.ms));
    set(&s, "drawnMs", &number_or_null(r.drawn_ms));
    set(&s, "draws", &(r.draws as f64).into());
    let cells: js_sys::Array = r
        .drawn_cells
        .iter()
        .map(|&n| JsValue::from_f64(n as f64))
        .collect();
    set(&s, "drawnCells", &cells);
    set(&s, "curves", &(r.curves as f64).into());
    let shape = r.shape.map_or(JsValue::NULL, |(nx, ny)| {
        let v: JsValue = js_sys::Object::new().into();
        set(&v, "nx", &nx.into());
        set(&v, "ny", &ny.into());
        v
    });
    set(&s, "shape", &shape);
    let frame = r.frame.map_or(JsValue::NULL, |f| {
        let v: JsValue = js_sys::Object::new().into();
        set(&v, "left", &f.left.into());
        set(&v, "top", &f.top.into());
        set(&v, "width", &f.width.into());
        set(&v, "height", &f.height.into());
        v
    });
    set(&s, "frame", &frame);
    set(
        &s,
        "selected",
        &number_or_null(r.selected.map(|k| k as f64)),
    );
    let message = r
        .message
        .as_deref()
        .map_or(JsValue::NULL, JsValue::from_str);
    set(&s, "message", &message);
}

/// A Monte Carlo envelope for the test contract: columns, end time (s), and each signal's band
/// by name.
pub type EnvelopeView = (usize, f64, Vec<(&'static str, Band)>);

/// Installs the sweep's functions: `csv()` (the rows once complete) and `envelope()` (the
/// Monte Carlo envelope: columns, end time, runs, and a band per signal name).
pub fn install_sweep(
    csv: impl Fn() -> Option<String> + 'static,
    envelope: impl Fn() -> Option<EnvelopeView> + 'static,
) {
    let Some(o) = lab_object() else { return };
    let s = get(&o, "sweep");
    if !s.is_object() {
        return;
    }
    let csv = Closure::<dyn Fn() -> JsValue>::new(move || {
        csv().map_or(JsValue::NULL, |t| JsValue::from_str(&t))
    });
    set(&s, "csv", &csv.into_js_value());
    let envelope = Closure::<dyn Fn() -> JsValue>::new(move || {
        let Some((columns, t_end, bands)) = envelope() else {
            return JsValue::NULL;
        };
        let v: JsValue = js_sys::Object::new().into();
        set(&v, "columns", &(columns as f64).into());
        set(&v, "tEnd", &t_end.into());
        set(
            &v,
            "runs",
            &(bands.first().map_or(0, |(_, b)| b.runs) as f64).into(),
        );
        let array =
            |xs: &[f64]| -> js_sys::Array { xs.iter().map(|&x| number_or_null(Some(x))).collect() };
        for (name, band) in &bands {
            let b: JsValue = js_sys::Object::new().into();
            set(&b, "min", &array(&band.min));
            set(&b, "mean", &array(&band.mean()));
            set(&b, "max", &array(&band.max));
            set(&v, name, &b);
        }
        v
    });
    set(&s, "envelope", &envelope.into_js_value());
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

/// A run finished and is drawn: the `runs`-th, `exact` or a preview, computed while exact runs
/// are `live`.
pub fn run(runs: u64, t: Timings, exact: bool, live: bool) {
    let Some(o) = lab_object() else { return };
    set(&o, "lastSimMs", &t.sim_ms.into());
    set(&o, "lastDrawMs", &t.draw_ms.into());
    set(&o, "exact", &exact.into());
    set(&o, "live", &live.into());
    set(&o, "runs", &(runs as f64).into());
    if exact {
        push(&o, "refineMs", t.sim_ms + t.draw_ms);
    }
    body_data("runs", &runs.to_string());
}

/// A run (`exact`, or a preview) that answers input is drawn on the canvases on screen, `ms`
/// after the earliest input it answers.
pub fn latency(exact: bool, ms: f64) {
    let Some(o) = lab_object() else { return };
    push(&o, if exact { "exactLatencies" } else { "latencies" }, ms);
}
