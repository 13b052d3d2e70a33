//! # impedance-web
//!
//! The Impedance Lab page: a Leptos (client-side rendered) page compiled to WebAssembly that
//! runs [`impedance_core`] in the browser and draws with plotters-canvas. This file holds the
//! wasm exports only.
//!
//! | module | its one job |
//! |---|---|
//! | [`state`] | the state, in one place (Leptos context): parameters, runs on screen, ghost, messages, playback, views |
//! | [`scheduler`] | when to compute what: a pure state machine (newest input wins, preview then exact, stale answers dropped) |
//! | [`runner`] | carries out the scheduler's commands: previews here, exact runs in the worker, answers into the state |
//! | [`worker`] | the Web Worker client and its message protocol |
//! | [`render`] | what to draw when (visible and dirty sets, one canvas per task) and the canvases' sizes |
//! | [`plot`] | the plots as an enum and their drawing (charts, legend, axis grid, the arm) |
//! | [`playback`] | the arm's animation |
//! | [`handson`], [`ring`] | the hands-on mode's loop driver and its scrolling window (pure) |
//! | [`live`] | the hands-on mode in the browser: animation frames, the pointer's hand, the live canvases |
//! | [`lessons`] | the built-in lessons (`lessons/*.toml`), their validation (pure) |
//! | [`switches`] | the switches of the terms of (47) and of the sampled loop, with their memory (pure) |
//! | [`export`] | CSV, JSON and PNG downloads |
//! | [`components`] | the panels of the page |
//! | [`telemetry`] | the test contract `window.__impedanceLab` |
//! | [`controls`], [`query`], [`flat`] | the slider table, the URL query, runs as flat arrays (pure) |
//! | [`browser`] | the clock and object properties, shared by the modules above |
//! | [`app`] | the composition root |

pub mod app;
pub mod browser;
pub mod components;
pub mod controls;
pub mod export;
pub mod flat;
pub mod handson;
pub mod lessons;
pub mod live;
pub mod playback;
pub mod plot;
pub mod query;
pub mod render;
pub mod ring;
pub mod runner;
pub mod scheduler;
pub mod state;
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

/// Runs a simulation from a JSON parameter file and returns its samples as one flat array (31
/// numbers per sample, CSV column order): the worker's `run` request (see [`worker`]).
///
/// # Errors
/// The parameter or simulation error, described for the page (what, and when).
#[wasm_bindgen]
pub fn simulate_flat(params_json: &str) -> Result<Vec<f64>, JsValue> {
    let p = impedance_core::Params::from_json(params_json)
        .map_err(|e| JsValue::from_str(&format!("Invalid parameters: {e}")))?;
    impedance_core::simulate(&p)
        .map(|r| flat::flatten(&r))
        .map_err(|e| JsValue::from_str(&state::describe(&e)))
}
