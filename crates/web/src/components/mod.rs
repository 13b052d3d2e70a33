//! The page's components, one file per panel. Each reads the state through context
//! ([`crate::state::use_lab`]) and acts through the runner ([`crate::runner::use_runner`]), the
//! renderer ([`crate::render::use_render`]) or the exports; none stores state of its own.
//!
//! Layout: a header (title, timings, the preview/exact badge), the error line and messages, then
//! the controls in a column beside the plots (from 1000 px wide; one column below that). X1 and
//! the force come first, so they are on screen beside the slider being moved.

mod arm;
mod header;
mod metrics;
mod notices;
mod plots;
mod scenario;
mod sliders;
mod sweep;

use leptos::prelude::*;

use crate::controls::Group;
use crate::plot::PlotKind;

/// The whole page.
#[component]
pub fn App() -> impl IntoView {
    view! {
        <header::Header/>
        <notices::ErrorLine/>
        <notices::Messages/>
        <div class="layout">
            <aside class="controls" aria-label="controls">
                <scenario::ScenarioPanel/>
                <sweep::SweepPanel/>
                {Group::ALL.into_iter().map(|g| view! { <sliders::GroupPanel group=g/> }).collect_view()}
            </aside>
            <main class="plots">
                <sweep::SweepResults/>
                {PlotKind::ALL.into_iter().map(|kind| match kind {
                    PlotKind::Arm => view! { <arm::ArmCard/> <metrics::MetricsPanel/> }.into_any(),
                    _ => view! { <plots::PlotCard kind=kind/> }.into_any(),
                }).collect_view()}
            </main>
        </div>
    }
}
