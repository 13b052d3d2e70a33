//! The slider panels: one per [`Group`], a slider with its exact-value box per parameter. A
//! pair set for both axes at once (M, B, K) shows one slider, with the per-axis sliders one
//! click away in a disclosure.

use impedance_core::params::path;
use impedance_core::response::DampingRatios;
use leptos::prelude::*;
use serde_json::Value;

use crate::controls::{
    format_number, parse_number, rate_index, Group, Slider, RATE, RATES, SLIDERS,
};
use crate::runner::use_runner;
use crate::state::use_lab;
use crate::switches::sampled_loop;

use super::anatomy::SwitchRow;
use super::{cited, ModelLink};

const TORQUE_LIMIT: &str = "controller.torque_limit";

/// The switches some groups start with.
#[component]
fn Switch(group: Group) -> impl IntoView {
    let lab = use_lab();
    let runner = use_runner();
    match group {
        Group::Wall => Some(view! {
            <div class="row check" hidden=move || !lab.control_shown("wall-enabled")>
                <input type="checkbox" id="wall-enabled" prop:checked=move || lab.params.with(|p| p.wall.enabled)
                    on:change=move |ev| runner.set_path("wall.enabled", Value::Bool(event_target_checked(&ev)), ev.time_stamp(), true)/>
                <label for="wall-enabled">"Wall present (vertical, one-sided, at x = x_w)"</label>
            </div>
        }.into_any()),
        Group::Force => Some(view! {
            <div class="row check" hidden=move || !lab.control_shown("torque-limit-enabled")>
                <input type="checkbox" id="torque-limit-enabled"
                    prop:checked=move || lab.params.with(|p| p.controller.torque_limit.is_some())
                    on:change=move |ev| {
                        let v = if event_target_checked(&ev) {
                            serde_json::json!(lab.torque_memory.get_untracked())
                        } else {
                            Value::Null
                        };
                        runner.set_path(TORQUE_LIMIT, v, ev.time_stamp(), true);
                    }/>
                <label for="torque-limit-enabled">"Torque limit on (actuator saturation |τ_i| ≤ τ_max)"</label>
            </div>
        }.into_any()),
        Group::RealRobot => Some(view! { <SwitchRow switch=|_| sampled_loop()/> <RateRow/> }.into_any()),
        _ => None,
    }
}

/// The damping ratio of the desired impedance beside its sliders (docs/model.md §4):
/// `ζ = Bd / (2 √(Md K))`, per axis in free space (`K = Kd`) and along x in contact with the
/// wall (`K = Kd + k_w`), from the parameters in force.
#[component]
fn ZetaRow() -> impl IntoView {
    let lab = use_lab();
    let z = Memo::new(move |_| lab.params.with(DampingRatios::of));
    // While a step veils the impedance panel until the pick, the readout (the same numbers)
    // is veiled too: it would give the answer away.
    let fmt = move |v: Option<f64>| {
        if lab.veiled("impedance") {
            "?".to_string()
        } else {
            v.map_or("–".to_string(), |v| format!("{v:.2}"))
        }
    };
    let wall = move || {
        lab.params.with(|p| {
            p.wall
                .enabled
                .then(|| p.impedance.stiffness[0] + p.wall.stiffness)
        })
    };
    let shown = move || {
        ["impedance.damping", "impedance.mass", "impedance.stiffness"]
            .iter()
            .any(|p| lab.control_shown(p))
    };
    view! {
        <p class="hint zeta" id="zeta" hidden=move || !shown()>
            "ζ"<span class="zeta-why">" = Bd / (2 √(Md K))"</span>": free space"
            <span class="zeta-why">" (K = Kd)"</span>" x "
            <output id="zeta-free-x">{move || fmt(z.get().free[0])}</output>", y "
            <output id="zeta-free-y">{move || fmt(z.get().free[1])}</output>
            {move || match wall() {
                Some(k) => view! {
                    "; in contact (K = Kd + k_w = " {format_number(k)} " N/m) x "
                    <output id="zeta-contact">{fmt(z.get().contact)}</output>
                }.into_any(),
                None => view! { "; no wall" }.into_any(),
            }}
            <span class="zeta-why">
                ". No overshoot from ζ = 1 (critical damping) up; below, a step overshoots by e^(−πζ/√(1−ζ²)) "
                <ModelLink section=4/>
            </span>
        </p>
    }
}

/// The control rate: a slider over the offered rates ([`RATES`]), greyed when the loop is
/// continuous; with the linear model's verdict on the sampled loop.
#[component]
fn RateRow() -> impl IntoView {
    let lab = use_lab();
    let runner = use_runner();
    let rate = move || lab.params.with(|p| p.controller.rate_hz);
    let index = move || rate_index(rate().unwrap_or(1000.0));
    let verdict = move || {
        lab.params.with(|p| match impedance_core::sampling::predicted_radius(p) {
            None => "Continuous-time control (the paper's): switch the sampled control on to set a rate.".to_string(),
            Some(r) => {
                let verdict = if r < 1.0 { "< 1, stable" } else { "≥ 1, unstable: expect a divergence" };
                let rule = match (impedance_core::sampling::inertia_overestimate(p), impedance_core::sampling::hold_gain(p)) {
                    (Some(mu), Some(g)) => format!(
                        " The hold's rule: μ_max (α + γ) T = {g:.2} {} 2, with μ_max = {mu:.2} (how much M̂ overestimates M).",
                        if g < 2.0 { "<" } else { "≥" }
                    ),
                    _ => String::new(),
                };
                format!("A linear model of the sampled loop: spectral radius {r:.3} {verdict}.{rule}")
            }
        })
    };
    view! {
        <div class="slider" class:off=move || rate().is_none() hidden=move || !lab.control_shown(RATE)>
            <label for="p-rate">"f_c: control rate of the sampled loop, zero-order hold between ticks [Hz]"</label>
            <div class="inputs">
                <input type="range" id="p-rate" data-rate="" min="0" max=(RATES.len() - 1).to_string() step="1"
                    aria-label="control rate f_c (Hz), fastest on the left" disabled=move || rate().is_none()
                    prop:value=move || index().to_string()
                    on:input=move |ev| {
                        if let Some(r) = event_target_value(&ev).parse::<usize>().ok().and_then(|i| RATES.get(i)) {
                            runner.set_path(RATE, serde_json::json!(r), ev.time_stamp(), false);
                        }
                    }
                    on:change=move |ev| {
                        if let Some(r) = event_target_value(&ev).parse::<usize>().ok().and_then(|i| RATES.get(i)) {
                            runner.set_path(RATE, serde_json::json!(r), ev.time_stamp(), true);
                        }
                    }/>
                <output id="p-rate-value" data-param-number=RATE>{move || rate().map_or("off".to_string(), format_number)}</output>
                <span class="unit">"Hz"</span>
            </div>
            <p class="hint" id="rate-verdict">{verdict}</p>
        </div>
    }
}

/// One group's panel.
#[component]
pub fn GroupPanel(group: Group) -> impl IntoView {
    let lab = use_lab();
    let rows = SLIDERS
        .iter()
        .filter(move |s| s.group == group && !s.is_axis_of_pair())
        .map(|s| {
            let axes: Vec<&'static Slider> = s.per_axis().collect();
            let disclosure = (!axes.is_empty()).then(|| {
                // The both-axes slider shows x: say so when y differs, and open at first then.
                let values = move || {
                    lab.params
                        .with(|p| s.per_axis().map(|a| a.value(p)).collect::<Vec<_>>())
                };
                let differ = move || values().windows(2).any(|w| w[0] != w[1]);
                let summary = move || {
                    let v = values();
                    match (v.first().copied().flatten(), v.get(1).copied().flatten()) {
                        (Some(x), Some(y)) if x != y => format!(
                            "x and y separately (now x {}, y {})",
                            format_number(x),
                            format_number(y)
                        ),
                        _ => "x and y separately".to_string(),
                    }
                };
                let open = untrack(differ);
                view! {
                    <details class="axes" data-axes=s.path open=open>
                        <summary>{summary}</summary>
                        {axes.iter().map(|&a| view! { <SliderRow s=a/> }).collect_view()}
                    </details>
                }
            });
            view! { <SliderRow s=s/> {disclosure} }
        })
        .collect_view();
    let paths: Vec<&'static str> = SLIDERS
        .iter()
        .filter(|s| s.group == group)
        .map(|s| s.path)
        .chain(match group {
            Group::Wall => vec!["wall-enabled"],
            Group::Force => vec!["torque-limit-enabled"],
            Group::RealRobot => vec!["sampled-loop", RATE],
            _ => vec![],
        })
        .collect();
    let any = move || paths.iter().any(|p| lab.control_shown(p));
    view! {
        <section class="group" hidden=move || !any()>
            <h2>{cited(group.title())}</h2>
            <Switch group=group/>
            {rows}
            {(group == Group::Impedance).then(|| view! { <ZetaRow/> })}
        </section>
    }
}

/// One slider with its exact-value box and unit.
#[component]
fn SliderRow(s: &'static Slider) -> impl IntoView {
    let lab = use_lab();
    let runner = use_runner();
    let label = s.label();
    let id = s.id();
    let number_id = format!("{id}-n");
    let is_torque = s.path == TORQUE_LIMIT;
    // A memo: an edit of another parameter leaves this row alone (no DOM write per slider
    // per input event while a slider moves).
    let value = Memo::new(move |_| {
        lab.params.with(|p| {
            s.value(p)
                .or_else(|| is_torque.then(|| lab.torque_memory.get()))
        })
    });
    let shown = move || value.get();
    let number_ref = NodeRef::<leptos::html::Input>::new();
    // Keeps the box in step with the parameters, unless it already says the same number (so
    // typing "1." is not rewritten to "1").
    Effect::new(move |_| {
        let v = shown();
        if let Some(el) = number_ref.get() {
            if parse_number(&el.value()).ok() != v {
                el.set_value(&v.map(format_number).unwrap_or_default());
            }
        }
    });
    let commit = move |v: f64, at: f64, released: bool| {
        if is_torque {
            lab.torque_memory.set(v);
        }
        runner.set_path(s.path, s.json_value(v), at, released);
    };
    let needs_rate = s.group == Group::RealRobot;
    // Memos: an edit of another parameter leaves this row alone.
    let no_rate =
        Memo::new(move |_| needs_rate && lab.params.with(|p| p.controller.rate_hz.is_none()));
    let off = Memo::new(move |_| {
        (is_torque && lab.params.with(|p| p.controller.torque_limit.is_none())) || no_rate.get()
    });
    // A per-axis slider shows with its pair's slider in presenter mode.
    let name = if s.is_axis_of_pair() {
        impedance_core::params::path::split_index(s.path).0
    } else {
        s.path
    };
    view! {
        <div class="slider" class:off=off hidden=move || !lab.control_shown(name)>
            <label for=id.clone()>{label.clone()}</label>
            <div class="inputs">
                <input type="range" id=id data-param=s.path aria-label=label.clone() disabled=no_rate
                    min=s.min.to_string() max=s.max.to_string() step=s.step.to_string()
                    prop:value=move || shown().map(format_number).unwrap_or_default()
                    on:input=move |ev| {
                        if let Ok(v) = parse_number(&event_target_value(&ev)) { commit(v, ev.time_stamp(), false) }
                    }
                    on:change=move |ev| {
                        if let Ok(v) = parse_number(&event_target_value(&ev)) { commit(v, ev.time_stamp(), true) }
                    }/>
                <input type="number" id=number_id data-param-number=s.path node_ref=number_ref
                    aria-label=format!("{label} (exact value)") step="any" disabled=no_rate
                    on:input=move |ev| {
                        // While typing, only a value the parameters accept is applied (silently).
                        if let Ok(v) = parse_number(&event_target_value(&ev)) {
                            let ok = lab.params.with_untracked(|p| path::set(p, s.path, s.json_value(v)).is_ok());
                            if ok { commit(v, ev.time_stamp(), false) }
                        }
                    }
                    on:change=move |ev| {
                        match parse_number(&event_target_value(&ev)) {
                            Ok(v) => commit(v, ev.time_stamp(), true),
                            Err(m) => lab.say(format!("{}: {m}", s.path)),
                        }
                        // Show the value in force (a rejected one is replaced by it).
                        let v = shown();
                        if let Some(el) = number_ref.get() { el.set_value(&v.map(format_number).unwrap_or_default()); }
                    }/>
                <span class="unit">{s.unit()}</span>
            </div>
        </div>
    }
}
