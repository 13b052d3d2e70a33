//! The composition root: reads the URL, creates the state, the renderer, the runner and the
//! sweep, gives them to the components through context, installs the test contract and mounts
//! the page.

use std::time::Duration;

use leptos::prelude::*;

use crate::components::lessons::{open_named, set_mode};
use crate::components::App;
use crate::lessons::Mode;
use crate::live::Live;
use crate::query;
use crate::render::Render;
use crate::runner::Runner;
use crate::state::Lab;
use crate::sweep::{self, Sweeper};
use crate::telemetry;

/// Mounts the page into `<body>` and starts the first run.
pub fn start() {
    let search = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    let pairs = query::pairs(&search);
    let (params, mut messages) = query::read(&pairs);
    let (sweep_settings, sweep_messages) = sweep::url::read(&pairs);
    messages.extend(sweep_messages);
    let page = query::page(&pairs);
    if let Err(e) = crate::lessons::all() {
        messages.push(e.clone());
    }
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
        let live = Live::new(lab);
        lab.provide();
        render.provide();
        runner.provide();
        live.provide();
        lab.present.set(page.present);
        telemetry::install(lab, move || runner.idle());
        let sweeper = Sweeper::new(lab, runner, sweep_settings);
        sweeper.provide();
        sweeper.install_telemetry();
        // Once the page is built: watch the canvases, then run.
        set_timeout(
            move || {
                render.observe();
                runner.begin();
                // A lesson step from the URL sets its own parameters and mode.
                match &page.lesson {
                    Some(name) => open_named(lab, runner, live, name, page.step),
                    None if page.hands_on => set_mode(lab, live, Mode::HandsOn),
                    None => {}
                }
            },
            Duration::ZERO,
        );
        view! { <App/> }
    });
}
