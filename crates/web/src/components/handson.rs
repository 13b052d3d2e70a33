//! The hands-on mode's pane: the arm canvas to grab and pull (pointer or touch; a URDF arm's in
//! 3-D, orbited by dragging the background and zoomed by the wheel), its toolbar (pause, reset,
//! speed, the held point or the scenario's trajectory, the hand's spring, a demonstration pull)
//! and the plots scrolling over the last seconds: the planar arm's, or a URDF arm's (the tool
//! against its targets on each axis, the force, the joint torques against their limits), all
//! drawn by the one loop, [`crate::live`], one plot a frame in turn.

use leptos::prelude::*;

use crate::canvas::{use_canvases, CanvasId};
use crate::components::cited;
use crate::handson::{Hold, HAND_STIFFNESS, SPEEDS};
use crate::live::use_live;
use crate::plot::PlotKind;
use crate::render::{use_render, Reason, Target};
use crate::robot::plots::ArmPlot;
use crate::state::use_lab;

/// The arm card of the hands-on mode.
#[component]
fn LiveArm() -> impl IntoView {
    let lab = use_lab();
    let live = use_live();
    let status = move || {
        lab.live.with(|l| match &l.error {
            Some(e) => format!(
                "Stopped at t = {:.3} s. {e}. Change a parameter and press Reset.",
                l.t
            ),
            None if l.running => format!("Running: t = {:.1} s", l.t),
            None => format!("Paused at t = {:.1} s", l.t),
        })
    };
    let stopped = move || lab.live.with(|l| l.error.is_some());
    let paused_text = move || {
        if lab.live.with(|l| l.running || l.error.is_some()) {
            "❚❚ Pause"
        } else {
            "▶ Resume"
        }
    };
    let hand_k = RwSignal::new(HAND_STIFFNESS);
    let canvas = use_canvases().node_ref(CanvasId::LiveArm);
    view! {
        <section class="card live-arm-card" data-card="live-arm"
            class:highlight=move || lab.looking("live-arm")>
            <canvas data-live="arm" node_ref=canvas class="live-arm"
                aria-label=move || if lab.arm.on() { "The arm, live, in 3-D: drag the tool to pull it, the background to orbit" } else { "The arm, live: drag the blue end effector to pull it" }
                on:wheel=move |ev| live.wheel(&ev)
                on:pointerdown=move |ev| live.press(&ev)
                on:pointermove=move |ev| live.drag(&ev)
                on:pointerup=move |ev| live.release(&ev)
                on:pointercancel=move |ev| live.release(&ev)
                on:lostpointercapture=move |ev| live.release(&ev)></canvas>
            <div class="player live-tools">
                <button id="live-pause" disabled=stopped on:click=move |_| live.toggle_pause()>{paused_text}</button>
                <button id="live-reset" title="Start again from rest at t = 0" on:click=move |_| live.reset()>"⟲ Reset"</button>
                <label for="live-speed">"speed"</label>
                <select id="live-speed" on:change=move |ev| {
                    if let Ok(v) = event_target_value(&ev).parse::<f64>() { live.set_speed(v) }
                }>
                    {SPEEDS.iter().map(|s| view! { <option value=s.to_string()>{format!("{s}×")}</option> }).collect_view()}
                </select>
                <button id="live-demo" title="Pull the end effector 5 cm to the right (on screen) for 2 s" on:click=move |_| live.demo_pull(0.05)>"Pull 5 cm →"</button>
            </div>
            <div class="player live-tools">
                <input type="checkbox" id="live-paper" prop:checked=move || { lab.live.track(); live.hold() == Hold::Paper }
                    on:change=move |ev| live.set_hold(if event_target_checked(&ev) { Hold::Paper } else { Hold::Fixed })/>
                <label for="live-paper">{move || if lab.arm.on() { "follow the scenario's moving trajectory" } else { "follow the paper's moving trajectory" }}</label>
                <label for="live-hand">"hand spring"</label>
                <input type="range" id="live-hand" min="50" max="2000" step="10" prop:value=move || hand_k.get().to_string()
                    on:input=move |ev| {
                        if let Ok(v) = event_target_value(&ev).parse::<f64>() {
                            hand_k.set(v);
                            live.set_hand_stiffness(v);
                        }
                    }/>
                <span class="unit">{move || format!("{} N/m", hand_k.get())}</span>
            </div>
            <p class="live-status" id="live-status" class:bad=stopped role="status">{status}</p>
        </section>
    }
}

/// A scrolling plot of the hands-on mode.
#[component]
fn LiveCard(kind: PlotKind) -> impl IntoView {
    let lab = use_lab();
    let render = use_render();
    let canvas = use_canvases().node_ref(CanvasId::Live(kind));
    let name = kind.name();
    let views = kind.views();
    let chooser = (views.len() > 1).then(|| {
        let pick = move |ev: leptos::ev::Event| {
            if let Some(view) = kind.view_named(&event_target_value(&ev)) {
                lab.views.update(|v| v.set(kind, view));
                render.redraw(Reason::View, Target::One(kind), None);
            }
        };
        view! {
            <select class="view" aria-label=format!("{}: view", kind.live_title())
                prop:value=move || lab.views.with(|v| v.of(kind).name()) on:change=pick>
                {views.iter().map(|v| view! { <option value=v.name()>{v.label()}</option> }).collect_view()}
            </select>
        }
    });
    view! {
        <section class="card plot-card" data-card=name class:highlight=move || lab.looking(name)>
            <canvas data-live=name node_ref=canvas aria-label=format!("live plot {name}: {}", kind.live_title())></canvas>
            <div class="plot-foot"><p class="hint">{cited(kind.live_hint())}</p><div class="tools">{chooser}</div></div>
        </section>
    }
}

/// A URDF arm's scrolling plot of the hands-on mode.
#[component]
fn LiveArmPlotCard(kind: ArmPlot) -> impl IntoView {
    let lab = use_lab();
    let canvas = use_canvases().node_ref(CanvasId::LiveArmPlot(kind));
    let name = format!("live-arm-{}", kind.name());
    let card = name.clone();
    view! {
        <section class="card plot-card live-arm-plot" data-card=name class:highlight=move || lab.looking(&card)>
            <canvas data-live=format!("arm-{}", kind.name()) node_ref=canvas
                aria-label=format!("live plot: {}, the last 5 s", kind.title())></canvas>
            <div class="plot-foot"><p class="hint">{cited(live_arm_hint(kind))}</p></div>
        </section>
    }
}

/// The text under a URDF arm's scrolling plot.
fn live_arm_hint(kind: ArmPlot) -> &'static str {
    match kind {
        ArmPlot::Force => "Fe is the force the arm exerts on your hand (docs/model.md §14): it points back along your pull.",
        ArmPlot::Torques => "The joints' torques against their effort limits (dashed): a hard pull on a stiff Kd nears them.",
        _ => "The last 5 s: the tool X follows X~d = Xd − y, and the filter (14) moves X~d as you pull (docs/model.md §18).",
    }
}

/// The hands-on pane's scrolling plots of a URDF arm (the page mounts them while one is on it).
#[component]
pub fn HandsOnArmPlots() -> impl IntoView {
    ArmPlot::LIVE
        .into_iter()
        .map(|k| view! { <LiveArmPlotCard kind=k/> })
        .collect_view()
}

/// The hands-on pane's arm, for every arm (the planar arm in 2-D, a URDF arm in 3-D).
#[component]
pub fn HandsOnArm() -> impl IntoView {
    view! { <LiveArm/> }
}

/// The hands-on pane's scrolling plots (the planar arm's). They come after the 5-second runs'
/// cards of the same names in the page, so `[data-card=NAME]` finds the runs' card first.
#[component]
pub fn HandsOnPlots() -> impl IntoView {
    PlotKind::LIVE
        .into_iter()
        .map(|k| view! { <LiveCard kind=k/> })
        .collect_view()
}
