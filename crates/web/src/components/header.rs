//! The header: the title, one line on what to do, the last run's timings and whether the plots
//! show a preview or the exact run.

use leptos::prelude::*;

use crate::components::lessons::{set_mode, write_page_keys};
use crate::lessons::Mode;
use crate::live::use_live;
use crate::render::{use_render, Reason, Scope};
use crate::state::use_lab;

/// The page's header.
#[component]
pub fn Header() -> impl IntoView {
    let lab = use_lab();
    let live = use_live();
    let render = use_render();
    // What the plots show: nothing yet, a preview or the exact run.
    let badge = move || {
        lab.shown.with(|s| match s {
            None => ("badge preview", "no run"),
            Some(s) if s.exact => ("badge exact", "exact run"),
            Some(_) => ("badge preview", "preview"),
        })
    };
    view! {
        <header class="top">
            <div class="brand">
                <div class="title-row">
                    <h1>"Impedance Lab"</h1>
                <nav class="modes" aria-label="mode">
                    <button id="mode-runs" class="tab" aria-pressed=move || (lab.mode.get() == Mode::Runs).to_string()
                        on:click=move |_| set_mode(lab, live, Mode::Runs)>"5-second runs"</button>
                    <button id="mode-hands-on" class="tab" aria-pressed=move || (lab.mode.get() == Mode::HandsOn).to_string()
                        on:click=move |_| set_mode(lab, live, Mode::HandsOn)>"Hands-on"</button>
                    <button id="lessons" class="tab" aria-expanded=move || lab.lessons_open.get().to_string()
                        on:click=move |_| lab.lessons_open.update(|o| *o = !*o)>"Lessons"</button>
                    <button id="presenter" class="tab" aria-pressed=move || lab.present.get().to_string()
                        on:click=move |_| {
                            lab.present.update(|p| *p = !*p);
                            write_page_keys(lab);
                            render.redraw(Reason::View, Scope::All, None);
                        }>"Presenter"</button>
                </nav>
                </div>
                <p class="lede">
                    "A two-link arm under the robust (47) and adaptive robust (57) impedance controllers. "
                    "Move a slider: the plots follow it with the exact run when one is computed within two frames, "
                    "else with a quick preview (1 ms step) and the exact run when you let go."
                </p>
            </div>
            <div class="status" aria-live="polite">
                <span>"simulation "<b id="sim-ms">{move || format!("{:.1}", lab.timings.get().sim_ms)}</b>" ms"</span>
                <span>"redraw "<b id="draw-ms">{move || format!("{:.1}", lab.timings.get().draw_ms)}</b>" ms"</span>
                <span class=move || badge().0>{move || badge().1}</span>
            </div>
        </header>
    }
}
