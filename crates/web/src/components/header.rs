//! The header: the title, one line on what to do, the last run's timings and whether the plots
//! show a preview or the exact run.

use leptos::prelude::*;

use crate::state::use_lab;

/// The page's header.
#[component]
pub fn Header() -> impl IntoView {
    let lab = use_lab();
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
                <h1>"Impedance Lab"</h1>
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
