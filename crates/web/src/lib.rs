//! # impedance-web
//!
//! The Impedance Lab dashboard: a Leptos (client-side rendered) page compiled to WebAssembly that
//! runs [`impedance_core`] in the browser and draws with plotters-canvas.
//!
//! The UI lives in [`app`]; the pure logic it relies on is in plain modules with native tests:
//! [`controls`] (the slider table, editing parameters by dotted path), [`query`] (the URL query),
//! [`downsample`] (min/max per pixel column) and [`plots`] (what each plot shows).

pub mod app;
pub mod controls;
pub mod downsample;
pub mod fastcanvas;
pub mod flat;
pub mod plots;
pub mod query;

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
/// numbers per sample, CSV column order): what the page's Web Worker calls.
///
/// # Errors
/// The parameter or simulation error, described for the page (what, and when).
#[wasm_bindgen]
pub fn simulate_flat(params_json: &str) -> Result<Vec<f64>, JsValue> {
    let p = impedance_core::Params::from_json(params_json)
        .map_err(|e| JsValue::from_str(&format!("Invalid parameters: {e}")))?;
    impedance_core::simulate(&p)
        .map(|r| flat::flatten(&r))
        .map_err(|e| JsValue::from_str(&app::describe(&e)))
}
