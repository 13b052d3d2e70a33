//! The page's components, one file per panel. Each reads the state through context
//! ([`crate::state::use_lab`]) and acts through the runner ([`crate::runner::use_runner`]), the
//! renderer ([`crate::render::use_render`]) or the exports; none stores state of its own.
//!
//! Layout: a header (title, timings, the preview/exact badge), the error line and messages, then
//! the controls in a column beside the plots (from 1000 px wide; one column below that). X1 and
//! the force come first, so they are on screen beside the slider being moved.

mod anatomy;
mod arm;
mod handson;
mod header;
pub mod lessons;
mod metrics;
mod notices;
mod plots;
mod scenario;
mod sliders;
mod sweep;

use leptos::prelude::*;

use crate::controls::Group;
use crate::lessons::Mode;
use crate::plot::PlotKind;
use crate::state::use_lab;

/// The whole page.
#[component]
pub fn App() -> impl IntoView {
    let lab = use_lab();
    let hands_on = move || lab.mode.get() == Mode::HandsOn;
    view! {
        <div id="app" class:present=move || lab.present.get() class:hands-on=hands_on
            class:in-lesson=move || lab.lesson.with(Option::is_some)>
            <header::Header/>
            <notices::ErrorLine/>
            <notices::Messages/>
            <lessons::LessonList/>
            <div class="layout">
                <aside class="controls" aria-label="controls">
                    <lessons::LessonCard/>
                    <scenario::ScenarioPanel/>
                    <sweep::SweepPanel/>
                    {Group::ALL.into_iter().map(|g| view! {
                        <sliders::GroupPanel group=g/>
                        {(g == Group::Gains).then(|| view! { <anatomy::TermsGroup/> })}
                    }).collect_view()}
                </aside>
                <main class="plots">
                    <div class="runs-only" hidden=hands_on>
                        <sweep::SweepResults/>
                        {runs_cards(&PlotKind::ALL[..PlotKind::ALL.len() - 2])}
                    </div>
                    <div class="live-only" hidden=move || !hands_on()>
                        <handson::HandsOnPane/>
                    </div>
                    <anatomy::AssumptionsPanel/>
                    <anatomy::ImpedancePanel/>
                    <div class="runs-only" hidden=hands_on>
                        {runs_cards(&PlotKind::ALL[PlotKind::ALL.len() - 2..])}
                    </div>
                </main>
            </div>
        </div>
    }
}

/// The 5-second runs' cards of these plots (the arm with the metrics beside it).
fn runs_cards(kinds: &[PlotKind]) -> impl IntoView {
    kinds
        .iter()
        .map(|&kind| match kind {
            PlotKind::Arm => view! { <arm::ArmCard/> <metrics::MetricsPanel/> }.into_any(),
            _ => view! { <plots::PlotCard kind=kind/> }.into_any(),
        })
        .collect_view()
}
