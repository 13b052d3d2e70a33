//! The header: the title, the mode tabs, one line on what the page is, and whether the plots
//! show a preview or the exact run (in the 5-second runs' mode).

use impedance_core::params::ControllerKind;
use leptos::prelude::*;

use crate::components::lessons::set_mode;
use crate::live::use_live;
use crate::render::{use_render, Reason, Target};
use crate::robot::runner::{PREVIEW_DT as ARM_PREVIEW_DT, PREVIEW_DT_CLASSICAL};
use crate::state::{use_lab, PageMode, PREVIEW_DT};

/// The page's header.
#[component]
pub fn Header() -> impl IntoView {
    let lab = use_lab();
    let live = use_live();
    let render = use_render();
    // What the plots show: nothing yet, a preview or the exact run (of the URDF arm, when one
    // is on the page).
    let badge = move || {
        let exact = if lab.arm.on() {
            lab.arm.shown.with(|s| s.as_ref().map(|s| s.exact))
        } else {
            lab.shown.with(|s| s.as_ref().map(|s| s.exact))
        };
        match exact {
            None => ("badge preview", "no run"),
            Some(true) => ("badge exact", "exact run"),
            Some(false) => ("badge preview", "preview"),
        }
    };
    let badge_title = move || {
        let preview = if lab.arm.on() {
            format!(
                "{} ms step ({} ms under the classical law)",
                ARM_PREVIEW_DT * 1e3,
                PREVIEW_DT_CLASSICAL * 1e3
            )
        } else {
            format!("{} ms step", PREVIEW_DT * 1e3)
        };
        format!("What the plots show: the exact run of the parameters in force (the scenario's step), or a quick preview with a {preview} while a slider moves")
    };
    let runs = move || lab.mode.get() == PageMode::Runs;
    // What the page simulates: the paper's two-link arm, or the URDF arm on screen.
    // A URDF arm runs one law at a time: the lede names the one in force.
    let lede = move || {
        let arm = lab.arm.setup.with(|s| {
            s.as_ref().map(|s| {
                let law = match s.params.controller.kind {
                    ControllerKind::Robust => "the robust impedance controller (47)",
                    ControllerKind::Adaptive => "the adaptive robust impedance controller (57)",
                    ControllerKind::Classical => "the classical impedance controller (§19)",
                };
                format!("The URDF arm {} under {law}", s.params.robot.model)
            })
        });
        format!(
            "{}: move a slider and the plots follow.",
            arm.as_deref().unwrap_or(
                "A two-link arm under the robust (47) and adaptive robust (57) impedance controllers"
            )
        )
    };
    view! {
        <header class="top">
            <div class="brand">
                <div class="title-row">
                    <h1>"Impedance Lab"</h1>
                    <nav class="modes" aria-label="mode">
                        <button id="mode-runs" class="tab" aria-pressed=move || runs().to_string()
                            on:click=move |_| set_mode(lab, live, PageMode::Runs)>"5-second runs"</button>
                        <button id="mode-hands-on" class="tab" aria-pressed=move || (!runs()).to_string()
                            on:click=move |_| set_mode(lab, live, PageMode::HandsOn)>"Hands-on"</button>
                        <button id="lessons" class="tab" aria-expanded=move || lab.lessons_open.get().to_string()
                            on:click=move |_| lab.lessons_open.update(|o| *o = !*o)>"Lessons"</button>
                        <button id="presenter" class="tab" aria-pressed=move || lab.present.get().to_string()
                            on:click=move |_| {
                                lab.present.update(|p| *p = !*p);
                                render.redraw(Reason::View, Target::All, None);
                            }>"Presenter"</button>
                    </nav>
                </div>
                <p class="lede" id="lede">{lede}</p>
            </div>
            <div class="status" aria-live="polite" hidden=move || !runs()>
                <span class=move || badge().0 title=badge_title>
                    {move || badge().1}
                </span>
            </div>
        </header>
    }
}
