//! The composition root: reads the URL, creates the state, the renderer and the runner, gives
//! them to the components through context, installs the test contract and mounts the page.

use std::time::Duration;

use leptos::prelude::*;

use crate::components::App;
use crate::query;
use crate::render::Render;
use crate::runner::Runner;
use crate::state::Lab;
use crate::telemetry;

/// Mounts the page into `<body>` and starts the first run.
pub fn start() {
    let search = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    let (params, messages) = query::read(&query::pairs(&search));
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("loading"))
    {
        el.remove();
    }
    leptos::mount::mount_to_body(move || {
        let lab = Lab::new(params, messages);
        let render = Render::new(lab);
        let runner = Runner::new(lab, render);
        lab.provide();
        render.provide();
        runner.provide();
        telemetry::install(lab, move || runner.idle());
        // Once the page is built: watch the canvases, then run.
        set_timeout(
            move || {
                render.observe();
                runner.begin();
            },
            Duration::ZERO,
        );
        view! { <App/> }
    });
}
