//! The test contract: what the page publishes for the end-to-end tests (`tests/e2e`) and the
//! measuring tools (`web/tools`), in one object, `window.__impedanceLab`, and three attributes
//! of `<body>`. Nothing else in the page is read by them, apart from the DOM the user sees (ids,
//! `data-param`, `data-plot`, ...). Each part is a Rust type below, written into the object
//! with serde ([`serde_wasm_bindgen`], JSON-compatible: maps as objects, `None` as `null`);
//! docs/architecture.md lists every field with its meaning.
//!
//! | field | type | set by |
//! |---|---|---|
//! | `plots`, `lessons` | array | [`install`]: the [`PlotKind`] table, the lessons' names |
//! | `ready`, `runs`, `exact`, `live`, `lastSimMs`, `lastDrawMs`, `refineMs` | | [`ready`], [`run`] |
//! | `redraws`, `redrawsBy`, `lastRedraw`, `plotMs` | | [`redraw`] |
//! | `latencies`, `exactLatencies` | number[] | [`latency`] |
//! | `idle()`, `shownParam(path)` | functions | [`install`] |
//! | `lesson` | object or null | [`lesson`] |
//! | `handsOn` | object | [`hands_on`] (`ee_px` keeps its name) |
//! | `arm` | object | [`arm_run`]: a URDF arm's runs |
//! | `armSweep` | object | [`arm_sweep`], [`install_arm_sweep`]: a URDF arm's sweep |
//! | `sweep` | object | [`sweep`] (the Sweep panel's own report); its `csv()` and `envelope()`: [`install_sweep`] |

use std::cell::RefCell;
use std::collections::BTreeMap;

use impedance_core::params::path;
use impedance_core::Params;
use serde::Serialize;
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};

use crate::browser::{get, set};
use crate::plot::PlotKind;
use crate::state::{Lab, Timings};

/// The global object's name.
pub const NAME: &str = "__impedanceLab";

/// A value as the contract's JavaScript (maps as objects, `None` as `null`).
fn js<T: Serialize + ?Sized>(v: &T) -> JsValue {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .unwrap_or(JsValue::NULL)
}

/// The contract object (`None` outside a browser or before [`install`]).
fn contract() -> Option<JsValue> {
    let w: JsValue = web_sys::window()?.into();
    let o = get(&w, NAME);
    o.is_object().then_some(o)
}

/// Writes the fields of `part` into the contract object `o` (or into its field `field`).
fn assign<T: Serialize + ?Sized>(o: &JsValue, part: &T) {
    if let (Some(target), Some(src)) = (
        o.dyn_ref::<js_sys::Object>(),
        js(part).dyn_ref::<js_sys::Object>(),
    ) {
        js_sys::Object::assign(target, src);
    }
}

fn body_data(k: &str, v: &str) {
    if let Some(body) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.body())
    {
        let _ = body.dataset().set(k, v);
    }
}

/// One plot's entry of `plots`.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PlotEntry {
    name: &'static str,
    title: &'static str,
    y_label: &'static str,
    series: Vec<SeriesEntry>,
    views: Vec<&'static str>,
}

#[derive(Serialize)]
struct SeriesEntry {
    column: &'static str,
    label: &'static str,
}

fn plot_entries() -> Vec<PlotEntry> {
    let example = Params::default();
    PlotKind::ALL
        .iter()
        .map(|&k| PlotEntry {
            name: k.name(),
            title: k.title(),
            y_label: k.y_label(),
            series: k
                .series()
                .iter()
                .map(|s| SeriesEntry {
                    column: s.column.name(),
                    label: s.label.text(&example),
                })
                .collect(),
            views: k.views().iter().map(|v| v.name()).collect(),
        })
        .collect()
}

/// The last finished redraw.
#[derive(Clone, Serialize)]
struct LastRedraw {
    reason: &'static str,
    canvases: Vec<&'static str>,
    ms: f64,
}

/// The counters and records the page keeps for the contract.
#[derive(Clone, Default, Serialize)]
#[serde(rename_all = "camelCase")]
struct Records {
    ready: bool,
    runs: u64,
    exact: bool,
    live: bool,
    redraws: u64,
    redraws_by: BTreeMap<&'static str, u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    last_redraw: Option<LastRedraw>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plot_ms: Option<BTreeMap<&'static str, f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    last_sim_ms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    last_draw_ms: Option<f64>,
    latencies: Vec<f64>,
    exact_latencies: Vec<f64>,
    refine_ms: Vec<f64>,
}

thread_local! {
    static RECORDS: RefCell<Records> = RefCell::new(Records::default());
}

/// Updates the records and publishes the fields `part` picks of them.
fn record<P: Serialize>(f: impl FnOnce(&mut Records) -> P) {
    let part = RECORDS.with(|r| f(&mut r.borrow_mut()));
    if let Some(o) = contract() {
        assign(&o, &part);
    }
}

/// The fields [`install`] writes.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Static<'a> {
    plots: Vec<PlotEntry>,
    lessons: Vec<&'a str>,
    lesson: Option<()>,
    hands_on: Idle,
    #[serde(flatten)]
    records: Records,
}

/// `handsOn` before the mode is first opened.
#[derive(Serialize)]
struct Idle {
    running: bool,
}

/// Creates `window.__impedanceLab` with its static fields and its functions. `idle` tells
/// whether the page has nothing left to do; `reasons` are the names of the redraws' causes
/// (each counted from 0 in `redrawsBy`).
pub fn install(lab: Lab, idle: impl Fn() -> bool + 'static, reasons: &[&'static str]) {
    let Some(w) = web_sys::window() else { return };
    let o: JsValue = js_sys::Object::new().into();
    let records = RECORDS.with(|r| {
        let mut r = r.borrow_mut();
        r.redraws_by = reasons.iter().map(|n| (*n, 0)).collect();
        r.clone()
    });
    assign(
        &o,
        &Static {
            plots: plot_entries(),
            lessons: crate::lessons::list()
                .iter()
                .map(|l| l.name.as_str())
                .collect(),
            lesson: None,
            hands_on: Idle { running: false },
            records,
        },
    );
    let idle = Closure::<dyn Fn() -> bool>::new(idle);
    set(&o, "idle", &idle.into_js_value());
    let shown = Closure::<dyn Fn(JsValue) -> JsValue>::new(move |p: JsValue| {
        let Some(p) = p.as_string() else {
            return JsValue::NULL;
        };
        if let Some(a) = leptos::prelude::GetUntracked::get_untracked(&lab.arm.shown) {
            let tree = serde_json::to_value(&a.run.params).unwrap_or_default();
            return impedance_core::arm::get_path(&tree, &p).map_or(JsValue::NULL, |v| {
                JsValue::from_str(&crate::robot::setup::text(v))
            });
        }
        if p == "robot.model" {
            return JsValue::from_str("planar");
        }
        lab.shown_now()
            .and_then(|s| path::get(&s.run.params, &p))
            .map_or(JsValue::NULL, |v| JsValue::from_str(&path::value_text(&v)))
    });
    set(&o, "shownParam", &shown.into_js_value());
    set(&o, "sweep", &js_sys::Object::new());
    set(&w, NAME, &o);
}

/// The first run (or its error) is on screen.
pub fn ready() {
    let first = RECORDS.with(|r| !std::mem::replace(&mut r.borrow_mut().ready, true));
    if first {
        record(|r| Ready { ready: r.ready });
        body_data("ready", "1");
    }
}

#[derive(Serialize)]
struct Ready {
    ready: bool,
}

/// A redraw finished: `canvases` were drawn for the cause named `reason` in `ms` (drawing time
/// only); `plot_ms`: each canvas's last drawing time.
pub fn redraw(reason: &'static str, ms: f64, canvases: &[PlotKind], plot_ms: &[(PlotKind, f64)]) {
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Part {
        redraws: u64,
        redraws_by: BTreeMap<&'static str, u64>,
        last_redraw: Option<LastRedraw>,
        plot_ms: Option<BTreeMap<&'static str, f64>>,
    }
    let mut n = 0;
    record(|r| {
        r.redraws += 1;
        n = r.redraws;
        *r.redraws_by.entry(reason).or_default() += 1;
        r.last_redraw = Some(LastRedraw {
            reason,
            canvases: canvases.iter().map(|k| k.name()).collect(),
            ms,
        });
        r.plot_ms = Some(plot_ms.iter().map(|(k, ms)| (k.name(), *ms)).collect());
        Part {
            redraws: r.redraws,
            redraws_by: r.redraws_by.clone(),
            last_redraw: r.last_redraw.clone(),
            plot_ms: r.plot_ms.clone(),
        }
    });
    body_data("redraws", &n.to_string());
}

/// A run finished and is drawn: the `runs`-th, `exact` or a preview, computed while exact runs
/// are `live`.
pub fn run(runs: u64, t: Timings, exact: bool, live: bool) {
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Part {
        last_sim_ms: f64,
        last_draw_ms: f64,
        exact: bool,
        live: bool,
        runs: u64,
        refine_ms: Vec<f64>,
    }
    record(|r| {
        r.runs = runs;
        r.exact = exact;
        r.live = live;
        r.last_sim_ms = Some(t.sim_ms);
        r.last_draw_ms = Some(t.draw_ms);
        if exact {
            r.refine_ms.push(t.sim_ms + t.draw_ms);
        }
        Part {
            last_sim_ms: t.sim_ms,
            last_draw_ms: t.draw_ms,
            exact,
            live,
            runs,
            refine_ms: r.refine_ms.clone(),
        }
    });
    body_data("runs", &runs.to_string());
}

/// A URDF arm's run is answered: `arm.runs` so far, its simulation in the worker (`simMs`),
/// from its request to its answer (`ms`), whether it is a run of the setup in force
/// (`current`), and the exact run or its preview (`exact`); `restMs`: per exact run drawn, the
/// time from the last input it answers (the controls' rest) to it on screen.
pub fn arm_run(runs: u64, sim_ms: f64, ms: f64, current: bool, exact: bool, rest_ms: &[f64]) {
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Arm<'a> {
        runs: u64,
        sim_ms: f64,
        ms: f64,
        current: bool,
        exact: bool,
        rest_ms: &'a [f64],
    }
    let Some(o) = contract() else { return };
    set(
        &o,
        "arm",
        &js(&Arm {
            runs,
            sim_ms,
            ms,
            current,
            exact,
            rest_ms,
        }),
    );
}

/// A URDF arm's exact run is drawn: `arm.restMs`, as in [`arm_run`].
pub fn arm_rest(rest_ms: &[f64]) {
    let Some(o) = contract() else { return };
    let arm = get(&o, "arm");
    if arm.is_object() {
        set(&arm, "restMs", &js(&rest_ms));
    }
}

/// A run (`exact`, or a preview) that answers input is drawn on the canvases on screen, `ms`
/// after the earliest input it answers.
pub fn latency(exact: bool, ms: f64) {
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Part {
        #[serde(skip_serializing_if = "Option::is_none")]
        latencies: Option<Vec<f64>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        exact_latencies: Option<Vec<f64>>,
    }
    record(|r| {
        let list = if exact {
            &mut r.exact_latencies
        } else {
            &mut r.latencies
        };
        list.push(ms);
        let all = Some(list.clone());
        if exact {
            Part {
                latencies: None,
                exact_latencies: all,
            }
        } else {
            Part {
                latencies: all,
                exact_latencies: None,
            }
        }
    });
}

/// The lesson step on screen (`lesson`), see [`lesson`].
#[derive(Serialize)]
pub struct LessonStep<'a> {
    /// The lesson's name.
    pub name: &'a str,
    /// The step, counted from 1.
    pub step: usize,
    /// The choice picked, counted from 1.
    pub picked: Option<usize>,
    /// The right choice, counted from 1 (0 for a numeric prediction or a task).
    pub answer: usize,
    /// The variant's seed, if any.
    pub seed: Option<u64>,
    /// `choice`, `numeric` or `task`.
    pub kind: &'a str,
    /// The number typed, for a numeric prediction.
    pub typed: Option<f64>,
    /// `runs` or `hands-on`.
    pub mode: &'a str,
    /// Whether the highlighted plots are veiled until the pick.
    pub veils: bool,
    /// The reveal's dotted parameters and their values (JSON text).
    pub reveal: BTreeMap<&'a str, String>,
}

/// Publishes the lesson step on screen (`lesson`), or none (`null`).
pub fn lesson(at: Option<LessonStep<'_>>) {
    #[derive(Serialize)]
    struct Part<'a> {
        lesson: Option<LessonStep<'a>>,
    }
    if let Some(o) = contract() {
        assign(&o, &Part { lesson: at });
    }
}

/// Where a line of a scrolling plot ended when it was last drawn (`handsOn.plots`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LineEnd {
    /// The line's legend label.
    pub label: String,
    /// Its last point: t (s) and y in the plot's unit (a URDF arm's positions in mm).
    pub last: [f64; 2],
}

/// What the hands-on loop publishes every frame (`handsOn`).
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
pub struct HandsOn<'a> {
    /// Advancing.
    pub running: bool,
    /// Paused by the user.
    pub paused: bool,
    /// The loop's time, s.
    pub t: f64,
    /// The end effector, m (two entries for the planar arm, three for a URDF arm).
    pub x: &'a [f64],
    /// The force on it, N (as many entries).
    pub fe: &'a [f64],
    /// The end effector on the arm canvas, CSS px from its top left corner.
    #[serde(rename = "ee_px")]
    pub ee_px: [f64; 2],
    /// The tool, m (the planar arm's `z` is 0).
    pub tool: [f64; 3],
    /// The tool on the arm canvas (`canvas[data-live="arm"]`, for every arm), CSS px from its
    /// top left corner: `ee_px`.
    #[serde(rename = "tool_px")]
    pub tool_px: [f64; 2],
    /// The arm: `planar`, or the URDF arm's `robot.model`.
    pub robot: &'a str,
    /// The scrolling plots drawn so far, by canvas name (`canvas[data-live="NAME"]`): where each
    /// labelled line ended when the plot was last drawn.
    pub plots: BTreeMap<&'a str, &'a [LineEnd]>,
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

/// Publishes the hands-on loop's state (`handsOn`).
pub fn hands_on(h: &HandsOn<'_>) {
    let Some(o) = contract() else { return };
    let l = get(&o, "handsOn");
    if l.is_object() {
        assign(&l, h);
    }
}

/// Publishes the Sweep panel's facts in `window.__impedanceLab.sweep` (its fields:
/// docs/architecture.md).
pub fn sweep<T: Serialize>(facts: &T) {
    let Some(o) = contract() else { return };
    let s = get(&o, "sweep");
    if s.is_object() {
        assign(&s, facts);
    }
}

/// Installs the sweep's functions: `csv()` (the rows once complete) and `envelope()` (the
/// Monte Carlo envelope), `null` when there is none.
pub fn install_sweep<E: Serialize>(
    csv: impl Fn() -> Option<String> + 'static,
    envelope: impl Fn() -> Option<E> + 'static,
) {
    let Some(o) = contract() else { return };
    let s = get(&o, "sweep");
    if !s.is_object() {
        return;
    }
    let csv = Closure::<dyn Fn() -> JsValue>::new(move || js(&csv()));
    set(&s, "csv", &csv.into_js_value());
    let envelope = Closure::<dyn Fn() -> JsValue>::new(move || js(&envelope()));
    set(&s, "envelope", &envelope.into_js_value());
}

/// A URDF arm's sweep: `armSweep.state` (`idle`, `running`, `done`, `cancelled`, `failed`),
/// cells `done` of `total`, `message`.
pub fn arm_sweep(state: &str, done: u64, total: u64, message: &str) {
    #[derive(Serialize)]
    struct ArmSweep<'a> {
        state: &'a str,
        done: u64,
        total: u64,
        message: &'a str,
    }
    let Some(o) = contract() else { return };
    let s = get(&o, "armSweep");
    if !s.is_object() {
        set(&o, "armSweep", &js_sys::Object::new());
    }
    assign(
        &get(&o, "armSweep"),
        &ArmSweep {
            state,
            done,
            total,
            message,
        },
    );
}

/// `armSweep.csv()`: the arm's sweep as `impedance-lab sweep --out` writes it, `null` until done.
pub fn install_arm_sweep(csv: impl Fn() -> Option<String> + 'static) {
    let Some(o) = contract() else { return };
    if !get(&o, "armSweep").is_object() {
        set(&o, "armSweep", &js_sys::Object::new());
    }
    let csv = Closure::<dyn Fn() -> JsValue>::new(move || js(&csv()));
    set(&get(&o, "armSweep"), "csv", &csv.into_js_value());
}
