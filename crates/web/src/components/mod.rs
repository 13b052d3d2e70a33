//! The page's components, one file per panel. Each reads the state through context
//! ([`crate::state::use_lab`]) and acts through the runner ([`crate::runner::use_runner`]), the
//! renderer ([`crate::render::use_render`]) or the exports; none stores state of its own.
//!
//! Layout: a header (title, the modes, the preview/exact badge), the error line and messages,
//! then the controls in a column beside the plots (from 1000 px wide; below that the plots come
//! first, the arm and X1 on a phone's first screen). X1 and the force (in free space X2) come
//! first, so they are on screen beside the slider being moved.
//!
//! Text that cites the model document (`docs/model.md §N`) is shown with a link to the page's
//! copy of it, `model.html#sN` ([`cited`]).

mod anatomy;
mod arm;
mod handson;
mod header;
pub mod lessons;
mod metrics;
mod notices;
mod plots;
pub mod robot;
mod scenario;
mod sliders;
mod sweep;

use leptos::prelude::*;

use crate::controls::Group;
use crate::plot::PlotKind;
use crate::state::{use_lab, PageMode};

/// The whole page.
#[component]
pub fn App() -> impl IntoView {
    let lab = use_lab();
    let hands_on = move || lab.mode.get() == PageMode::HandsOn;
    view! {
        <div id="app" class:present=move || lab.present.get() class:hands-on=hands_on
            class:in-lesson=move || lab.lesson.with(Option::is_some)
            class:free-space=move || lab.params.with(|p| !p.wall.enabled)
            class:urdf-arm=move || lab.arm.on()>
            <header::Header/>
            <notices::ErrorLine/>
            <notices::Messages/>
            <lessons::LessonList/>
            <div class="layout">
                <aside class="controls" aria-label="controls">
                    <lessons::LessonCard/>
                    <robot::RobotPicker/>
                    <div class="urdf-only">{move || lab.arm.on().then(|| view! { <robot::ArmControls/> <robot::ArmSweepPanel/> })}</div>
                    <div class="planar-only">
                    <scenario::ScenarioPanel/>
                    <sweep::SweepPanel/>
                    {Group::ALL.into_iter().map(|g| view! {
                        <sliders::GroupPanel group=g/>
                        {(g == Group::Gains).then(|| view! { <anatomy::TermsGroup/> })}
                    }).collect_view()}
                    </div>
                </aside>
                <main class="plots">
                    <div class="urdf-only runs-only" hidden=hands_on>{move || lab.arm.on().then(|| view! { <robot::ArmPane/> })}</div>
                    <div class="live-only" hidden=move || !hands_on()>
                        <handson::HandsOnArm/>
                        <div class="urdf-only">{move || lab.arm.on().then(|| view! { <handson::HandsOnArmPlots/> })}</div>
                    </div>
                    <div class="planar-only">
                    <div class="runs-only" hidden=hands_on>
                        <sweep::SweepResults/>
                        {runs_cards(&PlotKind::ALL[..PlotKind::ALL.len() - 2])}
                    </div>
                    <div class="live-only" hidden=move || !hands_on()>
                        <handson::HandsOnPlots/>
                    </div>
                    <anatomy::AssumptionsPanel/>
                    <anatomy::ImpedancePanel/>
                    <div class="runs-only" hidden=hands_on>
                        {runs_cards(&PlotKind::ALL[PlotKind::ALL.len() - 2..])}
                    </div>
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

/// A piece of a text that may cite the model document.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Piece<'a> {
    /// Plain text.
    Text(&'a str),
    /// A citation of section N, `docs/model.md §N`.
    Section(u32),
}

/// The text split at its citations `docs/model.md §N`.
pub fn citations(text: &str) -> Vec<Piece<'_>> {
    const CITE: &str = "docs/model.md §";
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(CITE) {
        let after = &rest[at + CITE.len()..];
        let digits = after.bytes().take_while(u8::is_ascii_digit).count();
        match after[..digits].parse::<u32>() {
            Ok(n) => {
                if at > 0 {
                    out.push(Piece::Text(&rest[..at]));
                }
                out.push(Piece::Section(n));
                rest = &after[digits..];
            }
            Err(_) => {
                out.push(Piece::Text(&rest[..at + CITE.len()]));
                rest = after;
            }
        }
    }
    if !rest.is_empty() {
        out.push(Piece::Text(rest));
    }
    out
}

/// A link to section `section` of the model document, as the page ships it (`model.html`).
#[component]
pub fn ModelLink(section: u32) -> impl IntoView {
    view! {
        <a class="model-link" href=format!("model.html#s{section}") target="_blank" rel="noopener"
            title="The project's model document: the physics, the controllers and the errata it fixes">
            {format!("model §{section}")}
        </a>
    }
}

/// `text` with each citation `docs/model.md §N` shown as a [`ModelLink`].
pub fn cited(text: &str) -> impl IntoView {
    citations(text)
        .into_iter()
        .map(|p| match p {
            Piece::Text(t) => t.to_string().into_any(),
            Piece::Section(n) => view! { <ModelLink section=n/> }.into_any(),
        })
        .collect_view()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn citations_become_sections() {
        assert_eq!(
            citations("settles at k (docs/model.md §4), not 5 N"),
            vec![
                Piece::Text("settles at k ("),
                Piece::Section(4),
                Piece::Text("), not 5 N")
            ]
        );
        assert_eq!(citations("docs/model.md §13"), vec![Piece::Section(13)]);
        assert_eq!(citations("no citation"), vec![Piece::Text("no citation")]);
        assert_eq!(
            citations("docs/model.md §x"),
            vec![Piece::Text("docs/model.md §"), Piece::Text("x")]
        );
    }
}
