//! # impedance-web
//!
//! The Impedance Lab page: a Leptos (client-side rendered) page compiled to WebAssembly that
//! runs [`impedance_core`] in the browser and draws with plotters-canvas. This file holds the
//! wasm exports only.
//!
//! | module | its one job |
//! |---|---|
//! | [`state`] | the state, in one place (Leptos context): parameters, runs on screen, ghost, messages, playback, views, the page's mode |
//! | [`scheduler`] | when to compute what: a pure state machine (newest input wins; exact runs live while they fit the budget, else a preview then the exact run; stale answers dropped) |
//! | [`runner`] | carries out the scheduler's commands: every run in the worker (the main thread only draws), answers into the state |
//! | [`errors`] | the words for a failed run, shared by the runner, hands-on and the lessons |
//! | [`worker`] | the Web Worker client and its message protocol |
//! | [`frames`] | the one frame scheduler: one `requestAnimationFrame` for every cause (hands-on, playback, canvases left for later, the sweep) |
//! | [`canvas`] | the canvases, held by `NodeRef`s, and the one fit of a canvas to its box |
//! | [`render`] | what to draw when (visible and dirty sets, the others in the next frames) and the canvases' sizes |
//! | [`plot`] | the runs' plots as a table and their charts (data for `impedance_plot`), the arm's one drawing and its view |
//! | [`playback`] | the arm's animation |
//! | [`handson`], [`ring`] | the hands-on mode's loop driver, its arm scene and its scrolling window (pure) |
//! | [`live`] | the hands-on mode in the browser: its frames, the pointer's hand, the live canvases |
//! | [`lessons`] | the built-in lessons (`lessons/*.toml`) and their engine: checks measured on runs, counterfactuals, explanations filled in from the runs (pure) |
//! | [`switches`] | the switches of the terms of (47) and of the sampled loop, with their memory (pure) |
//! | [`export`] | CSV, JSON and PNG downloads |
//! | [`components`] | the panels of the page |
//! | [`telemetry`] | the test contract `window.__impedanceLab`, written with serde |
//! | [`sweep`], [`pool`] | the Sweep panel: settings, dispatch and the session's cells (pure), figures, its driver, the pool of Web Workers ([`SweepJob`] is their work) |
//! | [`robot`] | URDF arms (the Panda, the UR5, a file): the picker's setups and their URL fields, runs in the worker, their plots and the 3-D view |
//! | [`address`] | the URL's one writer: one effect over the parameters, the sweep's settings and the page's keys |
//! | [`controls`], [`query`], [`flat`] | the slider table, the URL query's text, runs as flat arrays (pure) |
//! | [`browser`] | the clock, the device pixel ratio, object properties and the address bar |
//! | [`app`] | the composition root |
//!
//! The charts themselves (axes, ticks, legends, heatmaps, envelopes) are [`impedance_plot`]'s,
//! the CLI's too. docs/architecture.md draws the flow from a slider to the canvases.

pub mod address;
pub mod app;
pub mod browser;
pub mod canvas;
pub mod components;
pub mod controls;
pub mod errors;
pub mod export;
pub mod flat;
pub mod frames;
pub mod handson;
pub mod lessons;
pub mod live;
pub mod playback;
pub mod plot;
pub mod pool;
pub mod query;
pub mod render;
pub mod ring;
pub mod robot;
pub mod runner;
pub mod scheduler;
pub mod state;
pub mod sweep;
pub mod switches;
pub mod telemetry;
pub mod worker;

use wasm_bindgen::prelude::*;

/// Mounts the page (called by `index.html` after the module is initialised). Installs the panic
/// hook first, so a panic is reported in the console instead of failing silently.
#[wasm_bindgen]
pub fn mount() {
    console_error_panic_hook::set_once();
    app::start();
}

/// Runs a simulation from a JSON parameter file and returns its CSV (for scripts and a worker).
///
/// # Errors
/// The parameter or simulation error, as text.
#[wasm_bindgen]
pub fn simulate_csv(params_json: &str) -> Result<String, JsValue> {
    let p = impedance_core::Params::from_json(params_json)
        .map_err(|e| JsValue::from_str(&e.to_string()))?;
    impedance_core::simulate(&p)
        .map(|r| r.to_csv())
        .map_err(|e| JsValue::from_str(&e.to_string()))
}

/// Runs a simulation from a JSON parameter file and returns its samples as one flat array (35
/// numbers per sample, in the order of `Column::ALL`): the worker's `run` request (see
/// [`worker`]).
///
/// # Errors
/// The parameter or simulation error, described for the page (what, and when).
#[wasm_bindgen]
pub fn simulate_flat(params_json: &str) -> Result<Vec<f64>, JsValue> {
    let p = impedance_core::Params::from_json(params_json)
        .map_err(|e| JsValue::from_str(&format!("Invalid parameters: {e}")))?;
    impedance_core::simulate(&p)
        .map(|r| flat::flatten(&r))
        .map_err(|e| JsValue::from_str(&errors::describe(&e)))
}

/// Runs a URDF arm's simulation (docs/model.md §18) and returns its rows, one after another in
/// the order of its columns: the worker's `arm` request (see [`worker`]). `urdf_name` and
/// `urdf_text` give a file opened in the browser (empty name: a shipped arm).
///
/// # Errors
/// The parameter, URDF or simulation error, in the CLI's words.
#[wasm_bindgen]
pub fn simulate_arm_flat(
    params_json: &str,
    urdf_name: &str,
    urdf_text: &str,
) -> Result<Vec<f64>, JsValue> {
    robot::run_rows(params_json, urdf_name, urdf_text).map_err(|e| JsValue::from_str(&e))
}

/// One sweep in a sweep worker (`web/sweep-worker.js`): built once from the page's spec
/// ([`sweep::job::Spec`] as JSON), then asked for one run at a time.
#[wasm_bindgen]
pub struct SweepJob(sweep::job::AnyJob);

#[wasm_bindgen]
impl SweepJob {
    /// The job of a spec.
    ///
    /// # Errors
    /// The spec's error, as text (a bad axis, draw or parameter).
    #[wasm_bindgen(constructor)]
    pub fn new(spec_json: &str) -> Result<SweepJob, JsValue> {
        sweep::job::AnyJob::from_json(spec_json)
            .map(SweepJob)
            .map_err(|e| JsValue::from_str(&e))
    }

    /// Computes run `index`: `{ line, failure, trace }` (the CSV row, why it failed or
    /// `undefined`, a `Float64Array` of its trace).
    ///
    /// # Errors
    /// An index that is not a run of the sweep.
    pub fn run(&self, index: f64) -> Result<JsValue, JsValue> {
        let out = (index >= 0.0 && index.fract() == 0.0)
            .then(|| self.0.run(index as u64))
            .flatten()
            .ok_or_else(|| JsValue::from_str(&format!("{index} is not a run of this sweep")))?;
        let o: JsValue = js_sys::Object::new().into();
        browser::set(&o, "line", &JsValue::from_str(&out.line));
        if let Some(f) = out.failure {
            browser::set(&o, "failure", &JsValue::from_str(f.name()));
        }
        let trace = js_sys::Float64Array::from(out.trace.as_slice());
        browser::set(&o, "trace", &trace);
        Ok(o)
    }
}
