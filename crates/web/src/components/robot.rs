//! The URDF arm's panels (docs/model.md §18): the arm picker with "Open URDF..." and drop (in
//! the controls column, above everything), the arm's controls, and its pane: the 3-D view with
//! orbit, zoom and the named views, its plots and its metrics. The planar arm's panels are
//! hidden while a URDF arm is on the page and come back unchanged.

use std::rc::Rc;

use impedance_core::arm::run_to_end;
use leptos::prelude::*;
use wasm_bindgen::JsCast;

use crate::canvas::{use_canvases, CanvasId};
use crate::export::download_text;
use crate::robot::plots::ArmPlot;
use crate::robot::runner::{file_of, use_arm_runner, ArmRunner};
use crate::robot::setup::{scenario_text, ArmSetup, Robot, UrdfFile, CHOICES};
use crate::robot::view3d::Preset;
use crate::robot::{loop_of, url};
use crate::state::{use_lab, Lab};
use impedance_core::params::ControllerKind;

/// A slider of a URDF arm: dotted path, label, unit, range, step; `axes`: one slider sets the
/// three translational axes, each one click away.
struct ArmSlider {
    path: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    step: f64,
    axes: bool,
}

const fn s(
    path: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    step: f64,
    axes: bool,
) -> ArmSlider {
    ArmSlider {
        path,
        label,
        unit,
        min,
        max,
        step,
        axes,
    }
}

/// The URDF arm's sliders.
const SLIDERS: [ArmSlider; 12] = [
    s(
        "impedance.stiffness",
        "Kd, stiffness",
        "N/m",
        0.0,
        2000.0,
        10.0,
        true,
    ),
    s(
        "impedance.damping",
        "Bd, damping",
        "N s/m",
        1.0,
        400.0,
        1.0,
        true,
    ),
    s("impedance.mass", "Md, mass", "kg", 0.1, 20.0, 0.1, true),
    s(
        "controller.null_stiffness",
        "k_null, null-space stiffness",
        "1/s",
        0.0,
        50.0,
        0.5,
        false,
    ),
    s("controller.gamma", "γ", "1/s", 1.0, 200.0, 1.0, false),
    s("controller.alpha", "α", "1/s", 1.0, 300.0, 1.0, false),
    s("controller.rho", "ρ", "", 0.0, 1.0, 0.01, false),
    s("controller.lambda", "λ", "", 1.0, 100.0, 1.0, false),
    s("controller.eta", "η", "N m", 0.0, 20.0, 0.1, false),
    s(
        "plant.payload_mass",
        "payload mass (unknown to the controller)",
        "kg",
        0.0,
        5.0,
        0.05,
        false,
    ),
    s(
        "wall.stiffness",
        "k_w, table stiffness",
        "N/m",
        100.0,
        20000.0,
        100.0,
        false,
    ),
    s("wall.point[2]", "table height", "m", 0.2, 0.7, 0.005, false),
];

/// The kinds of law a URDF arm runs: `(controller.kind, text)`, as the planar page offers them.
const KINDS: [(&str, &str); 3] = [
    ("robust", "robust (47): fixed η"),
    ("adaptive", "adaptive robust (57): η̂ estimated"),
    (
        "classical",
        "classical impedance (§19): Jᵀ(Kd e + Bd ė) + Ĉq̇ + Ĝ, no filter",
    ),
];

/// Whether the setup runs the classical law (docs/model.md §19).
fn classical(s: &ArmSetup) -> bool {
    s.params.controller.kind == ControllerKind::Classical
}

/// Sets `path` of the setup in force to `value`: the run follows, an error (the core's words)
/// goes to the messages.
fn apply(lab: Lab, runner: ArmRunner, path: &str, value: serde_json::Value) {
    let next = lab
        .arm
        .setup
        .with_untracked(|s| s.as_ref().map(|s| s.with(path, value)));
    match next {
        Some(Ok(s)) => runner.set(Some(s)),
        Some(Err(e)) => lab.say(e),
        None => {}
    }
}

/// Opens a URDF file's text as the arm: parsed here by the core's parser; its error (the CLI's
/// words) goes to the error line and the arm in force stays.
pub fn open_file(lab: Lab, runner: ArmRunner, name: String, text: String) {
    let checked = UrdfFile::open(name, text).and_then(|f| {
        let file = Rc::new(f);
        let s = ArmSetup::default_of(Robot::File(file.clone()))?;
        loop_of(&s.params, Some(&file))
            .map(|_| s)
            .map_err(|e| format!("{}: {e}", file.name))
    });
    match checked {
        Ok(s) => {
            lab.arm.error.set(None);
            lab.arm.camera.set(Default::default());
            runner.set(Some(s));
        }
        Err(e) => lab.arm.error.set(Some(e)),
    }
}

/// Reads the first file of a file list and opens it.
fn read_files(lab: Lab, runner: ArmRunner, files: Option<web_sys::FileList>) {
    let Some(f) = files.and_then(|l| l.get(0)) else {
        return;
    };
    let name = f.name();
    if f.size() > impedance_core::urdf::MAX_BYTES as f64 {
        lab.arm.error.set(Some(format!(
            "{name}: the file is larger than the {} bytes accepted for a URDF",
            impedance_core::urdf::MAX_BYTES
        )));
        return;
    }
    let promise = f.text();
    leptos::task::spawn_local(async move {
        match wasm_bindgen_futures::JsFuture::from(promise).await {
            Ok(t) => open_file(lab, runner, name, t.as_string().unwrap_or_default()),
            Err(_) => lab
                .arm
                .error
                .set(Some(format!("{name}: the browser could not read the file"))),
        }
    });
}

/// The arm picker, "Open URDF..." and the drop target.
#[component]
pub fn RobotPicker() -> impl IntoView {
    let lab = use_lab();
    let runner = use_arm_runner();
    let input = NodeRef::<leptos::html::Input>::new();
    let current = move || {
        lab.arm.setup.with(|s| {
            s.as_ref().map_or("planar".to_string(), |s| match &s.robot {
                Robot::File(_) => "file".into(),
                r => r.name(),
            })
        })
    };
    let file_name = move || {
        lab.arm.setup.with(|s| {
            s.as_ref().and_then(|s| match &s.robot {
                Robot::File(f) => Some(f.name.clone()),
                _ => None,
            })
        })
    };
    let pick = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        match Robot::from_name(&v) {
            Some(Robot::Planar) => runner.set(None),
            Some(r) => match ArmSetup::default_of(r) {
                Ok(s) => {
                    lab.arm.camera.set(Default::default());
                    runner.set(Some(s));
                }
                Err(e) => lab.arm.error.set(Some(e)),
            },
            None => {}
        }
    };
    let on_drop = move |ev: leptos::ev::DragEvent| {
        ev.prevent_default();
        read_files(lab, runner, ev.data_transfer().and_then(|d| d.files()));
    };
    view! {
        <section class="group robot-group" id="robot-group"
            on:dragover=move |ev: leptos::ev::DragEvent| ev.prevent_default() on:drop=on_drop>
            <h2>"Arm"</h2>
            <div class="row">
                <label for="robot-model">"Arm"</label>
                <select id="robot-model" data-param="robot.model" prop:value=current on:change=pick>
                    {CHOICES.iter().map(|&(v, t)| view! { <option value=v>{t}</option> }).collect_view()}
                    {move || file_name().map(|n| view! { <option value="file">{format!("file: {n}")}</option> })}
                </select>
            </div>
            <div class="buttons">
                <button id="open-urdf" title="Parsed here, in the browser: nothing is uploaded"
                    on:click=move |_| { if let Some(i) = input.get_untracked() { i.click(); } }>"Open URDF..."</button>
                <input type="file" id="urdf-file" accept=".urdf,.xml,text/xml" hidden node_ref=input
                    on:change=move |ev| {
                        let el = ev.target().and_then(|t| t.dyn_into::<web_sys::HtmlInputElement>().ok());
                        read_files(lab, runner, el.as_ref().and_then(|e| e.files()));
                        if let Some(e) = el { e.set_value(""); }
                    }/>
            </div>
            <p class="hint">"Or drop a .urdf file here. It is read by the page's own parser; nothing is uploaded."</p>
            <p class="notice" id="robot-url-note" hidden=move || file_name().is_none()>
                "A file opened here cannot go into the URL: the address keeps no arm, and a reload shows the planar arm. Share the file with the link."
            </p>
            <p class="error" id="arm-error" role="alert" hidden=move || lab.arm.error.with(Option::is_none)>
                {move || lab.arm.error.get().unwrap_or_default()}
            </p>
        </section>
    }
}

/// One slider of the URDF arm.
#[component]
fn ArmSliderRow(index: usize, #[prop(optional)] axis: Option<usize>) -> impl IntoView {
    let lab = use_lab();
    let runner = use_arm_runner();
    let sl = &SLIDERS[index];
    let path: String = match axis {
        Some(a) => format!("{}[{a}]", sl.path),
        None => sl.path.to_string(),
    };
    let shown_path = match (sl.axes, axis) {
        (true, None) => format!("{}[0]", sl.path),
        _ => path.clone(),
    };
    let label = match axis {
        Some(a) => format!("{} {}", sl.label, ["x", "y", "z"][a]),
        None if sl.axes => format!("{} (x, y, z)", sl.label),
        None => sl.label.to_string(),
    };
    let value = move || {
        lab.arm.setup.with(|s| {
            s.as_ref()
                .and_then(|s| s.value(&shown_path))
                .and_then(|v| v.as_f64())
                .unwrap_or(0.0)
        })
    };
    let value2 = value.clone();
    let all_axes = sl.axes && axis.is_none();
    let p2 = path.clone();
    let set = move |ev: leptos::ev::Event| {
        let Ok(v) = event_target_value(&ev).parse::<f64>() else {
            return;
        };
        let value = if all_axes {
            serde_json::json!([v, v, v])
        } else {
            serde_json::json!(v)
        };
        apply(lab, runner, &p2, value);
    };
    let wall = sl.path.starts_with("wall.");
    // The gains of (47) do not act under the classical law (docs/model.md §19).
    let gain = matches!(
        sl.path,
        "controller.gamma"
            | "controller.alpha"
            | "controller.rho"
            | "controller.lambda"
            | "controller.eta"
    );
    let torque = sl.path == "controller.null_stiffness";
    let unit = move || {
        if torque && lab.arm.setup.with(|s| s.as_ref().is_some_and(classical)) {
            "N m/rad"
        } else {
            sl.unit
        }
    };
    let hidden = move || {
        lab.arm.setup.with(|s| {
            s.as_ref()
                .is_none_or(|s| (wall && !s.params.wall.enabled) || (gain && classical(s)))
        })
    };
    let id = format!("arm-{}", path.replace(['.', '[', ']'], "-"));
    view! {
        <div class="row slider" hidden=hidden>
            <label for=id.clone()>{label}</label>
            <input type="range" id=id data-arm-param=path min=sl.min max=sl.max step=sl.step
                prop:value=move || value().to_string() on:input=set/>
            <output>{move || format!("{} {}", impedance_plot::axis::short(value2()), unit())}</output>
        </div>
    }
}

/// The URDF arm's controls: scenario, sliders, reset, pin, exports.
#[component]
pub fn ArmControls() -> impl IntoView {
    let lab = use_lab();
    let runner = use_arm_runner();
    let scenarios = move || {
        lab.arm
            .setup
            .with(|s| s.as_ref().map_or(&[][..], |s| s.robot.scenarios()))
    };
    let scenario = move || {
        lab.arm
            .setup
            .with(|s| s.as_ref().map(|s| s.scenario.clone()).unwrap_or_default())
    };
    let pick = move |ev: leptos::ev::Event| {
        let name = event_target_value(&ev);
        let next = lab.arm.setup.with_untracked(|s| {
            s.as_ref()
                .map(|s| ArmSetup::new(s.robot.clone(), &name, Vec::new()))
        });
        match next {
            Some(Ok(s)) => runner.set(Some(s)),
            Some(Err(e)) => lab.say(e),
            None => {}
        }
    };
    let kind = move || {
        lab.arm.setup.with(|s| {
            s.as_ref()
                .and_then(|s| s.value("controller.kind"))
                .map(|v| crate::robot::setup::text(&v))
                .unwrap_or_default()
        })
    };
    let reset = move |_| {
        let next = lab.arm.setup.with_untracked(|s| {
            s.as_ref()
                .map(|s| ArmSetup::new(s.robot.clone(), &s.scenario, Vec::new()))
        });
        if let Some(Ok(s)) = next {
            runner.set(Some(s));
        }
    };
    view! {
        <section class="group arm-group" id="arm-controls">
            <h2>"Scenario and impedance"</h2>
            <div class="row">
                <label for="arm-scenario">"Scenario"</label>
                <select id="arm-scenario" prop:value=scenario on:change=pick>
                    {move || scenarios().iter().map(|&n| view! { <option value=n>{format!("{n}: {}", scenario_text(n))}</option> }).collect_view()}
                </select>
            </div>
            <div class="row">
                <label for="arm-controller-kind">"Controller"</label>
                <select id="arm-controller-kind" data-arm-choice="controller.kind" prop:value=kind
                    on:change=move |ev| apply(lab, runner, "controller.kind", serde_json::Value::String(event_target_value(&ev)))>
                    {KINDS.iter().map(|&(v, t)| view! { <option value=v>{t}</option> }).collect_view()}
                </select>
            </div>
            <p class="hint" id="arm-classical-note" hidden=move || !lab.arm.setup.with(|s| s.as_ref().is_some_and(classical))>
                "Classical (§19): no filter, so Md and the gains of (47) do not act; the arm shows its own mass."
            </p>
            {(0..3).map(|i| view! {
                <ArmSliderRow index=i/>
                <details class="axes"><summary>"per axis"</summary>
                    <ArmSliderRow index=i axis=0/> <ArmSliderRow index=i axis=1/> <ArmSliderRow index=i axis=2/>
                </details>
            }).collect_view()}
            {(3..SLIDERS.len()).map(|i| view! { <ArmSliderRow index=i/> }).collect_view()}
            <div class="buttons">
                <button id="arm-reset" on:click=reset>"Reset to the scenario"</button>
                <button id="arm-pin" on:click=move |_| lab.arm.ghost.set(lab.arm.shown.get_untracked())>"Pin as ghost"</button>
                <button id="arm-unpin" on:click=move |_| lab.arm.ghost.set(None)>"Unpin"</button>
            </div>
            <div class="buttons">
                <button id="arm-export-csv" title="Byte for byte impedance-lab run --csv" on:click=move |_| export_csv(lab, false)>"Export CSV"</button>
                <button id="arm-export-csv-terms" on:click=move |_| export_csv(lab, true)>
                    {move || if lab.arm.setup.with(|s| s.as_ref().is_some_and(classical)) { "CSV with the terms of §19" } else { "CSV with the terms of (47)" }}
                </button>
                <button id="arm-export-json" on:click=move |_| {
                    let text = lab.arm.setup.with_untracked(|s| s.as_ref().map(|s| s.params.to_json()));
                    if let Some(t) = text {
                        if let Err(e) = download_text("impedance-lab-arm.json", &t, "application/json") {
                            lab.say(e);
                        }
                    }
                }>"Parameters (JSON)"</button>
            </div>
            <p class="hint" id="arm-cli">{move || lab.arm.setup.with(|s| s.as_ref().map(|s| format!("impedance-lab run {}", s.cli_args().join(" "))))}</p>
        </section>
    }
}

/// Downloads the exact run of the setup in force as CSV (computed here when the run on screen
/// is an older one).
fn export_csv(lab: Lab, terms: bool) {
    let Some(setup) = lab.arm.setup.get_untracked() else {
        return;
    };
    let shown = lab
        .arm
        .shown
        .get_untracked()
        .filter(|s| s.run.params == setup.params);
    let text = match shown {
        Some(s) => Ok(s.run.csv(terms)),
        None => loop_of(&setup.params, file_of(&setup))
            .and_then(impedance_core::arm::ArmStepper::from_loop)
            .and_then(run_to_end)
            .map(|r| r.csv(terms))
            .map_err(|e| e.to_string()),
    };
    let name = if terms {
        "impedance-lab-terms.csv"
    } else {
        "impedance-lab.csv"
    };
    if let Err(e) = text.and_then(|t| download_text(name, &t, "text/csv")) {
        lab.say(format!("CSV export: {e}"));
    }
}

/// The 3-D view's card: the canvas (drag to orbit, wheel or pinch to zoom), the named views,
/// the time scrubber.
#[component]
fn ViewCard() -> impl IntoView {
    let lab = use_lab();
    let canvas = use_canvases().node_ref(CanvasId::Arm3d);
    // Pointers down on the canvas: id and last position.
    let pointers = StoredValue::new(Vec::<(i32, f64, f64)>::new());
    let down = move |ev: leptos::ev::PointerEvent| {
        if let Some(c) = canvas.get_untracked() {
            let _ = c.set_pointer_capture(ev.pointer_id());
        }
        pointers.update_value(|p| {
            p.retain(|q| q.0 != ev.pointer_id());
            p.push((
                ev.pointer_id(),
                f64::from(ev.offset_x()),
                f64::from(ev.offset_y()),
            ));
        });
    };
    let moved = move |ev: leptos::ev::PointerEvent| {
        let (x, y) = (f64::from(ev.offset_x()), f64::from(ev.offset_y()));
        let Some((before, two)) = pointers.try_update_value(|p| {
            let before = p.clone();
            if let Some(q) = p.iter_mut().find(|q| q.0 == ev.pointer_id()) {
                q.1 = x;
                q.2 = y;
            }
            (before, p.clone())
        }) else {
            return;
        };
        let Some(old) = before.iter().find(|q| q.0 == ev.pointer_id()) else {
            return;
        };
        if two.len() >= 2 {
            let dist = |v: &[(i32, f64, f64)]| {
                ((v[0].1 - v[1].1).powi(2) + (v[0].2 - v[1].2).powi(2)).sqrt()
            };
            let (a, b) = (dist(&before), dist(&two));
            if a > 1.0 {
                lab.arm.camera.update(|c| *c = c.zoomed(b / a));
            }
        } else {
            lab.arm
                .camera
                .update(|c| *c = c.orbit(x - old.1, y - old.2));
        }
    };
    let up = move |ev: leptos::ev::PointerEvent| {
        pointers.update_value(|p| p.retain(|q| q.0 != ev.pointer_id()))
    };
    let wheel = move |ev: leptos::ev::WheelEvent| {
        ev.prevent_default();
        let k = libm::exp(-ev.delta_y() * 0.0015);
        lab.arm.camera.update(|c| *c = c.zoomed(k));
    };
    let preset = move |p: Preset| lab.arm.camera.update(|c| *c = c.preset(p));
    let last = move || {
        lab.arm
            .shown
            .with(|s| s.as_ref().map_or(0, |s| s.run.len().saturating_sub(1)))
    };
    let index = move || lab.arm.index.get().min(last());
    view! {
        <section class="card arm-view-card" data-card="arm-view">
            <h3>{move || lab.arm.setup.with(|s| s.as_ref().map(|s| format!("{} in 3-D", s.params.robot.model)).unwrap_or_default())}</h3>
            <canvas data-arm-view="" node_ref=canvas class="arm-view"
                aria-label="the arm in 3-D: drag to orbit, wheel or pinch to zoom"
                on:pointerdown=down on:pointermove=moved on:pointerup=up on:pointercancel=up on:wheel=wheel></canvas>
            <div class="buttons view-buttons">
                <button id="view-front" on:click=move |_| preset(Preset::Front)>"Front"</button>
                <button id="view-side" on:click=move |_| preset(Preset::Side)>"Side"</button>
                <button id="view-top" on:click=move |_| preset(Preset::Top)>"Top"</button>
                <input type="range" id="arm-time" aria-label="time" min="0" prop:max=move || last().to_string()
                    prop:value=move || index().to_string()
                    on:input=move |ev| { if let Ok(i) = event_target_value(&ev).parse::<usize>() { lab.arm.index.set(i); } }/>
            </div>
        </section>
    }
}

/// One plot's card.
#[component]
fn ArmPlotCard(kind: ArmPlot) -> impl IntoView {
    let canvas = use_canvases().node_ref(CanvasId::ArmPlot(kind));
    view! {
        <section class="card plot-card arm-plot-card" data-card=format!("arm-{}", kind.name())>
            <canvas data-arm-plot=kind.name() node_ref=canvas aria-label=format!("plot: {}", kind.title())></canvas>
        </section>
    }
}

fn mm(v: f64) -> String {
    format!("{v:.2}")
}

/// The metrics of the run on screen.
#[component]
fn ArmMetricsPanel() -> impl IntoView {
    let lab = use_lab();
    let rows = move || {
        let Some(s) = lab.arm.shown.get() else {
            return Vec::new();
        };
        let m = &s.metrics;
        let mut r = vec![
            (
                "max |e| x, y, z (mm)".to_string(),
                m.max_error_mm
                    .iter()
                    .map(|v| mm(*v))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            (
                "max |e_p| after 50 ms (mm)".into(),
                mm(m.max_error_after_50ms_mm),
            ),
            ("max |e_o| (mrad)".into(), mm(m.max_orientation_error_mrad)),
            (
                "settling to 1 mm x, y, z (s)".into(),
                m.settle_time_s
                    .iter()
                    .map(|v| v.map_or("never".into(), |t| format!("{t:.3}")))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            ("peak |Fe| (N)".into(), mm(m.force_peak_n)),
            (
                "mean |Fe| over the last second (N)".into(),
                mm(m.force_steady_n),
            ),
            (
                "peak |τ| per joint (N m)".into(),
                m.torque_peak_nm
                    .iter()
                    .map(|v| format!("{v:.1}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            ("η at the end (N m)".into(), format!("{:.3}", m.eta_final)),
            ("|p − p̂|".into(), format!("{:.3}", m.param_error_norm)),
        ];
        if let Some(f) = m.force_desired_n {
            r.insert(6, ("|F_ref| (N)".into(), mm(f)));
        }
        if let Some(j) = m.joint_limit_margin_rad {
            r.push(("closest joint limit (rad)".into(), format!("{j:.3}")));
        }
        for (k, a) in m.apparent_impedance.iter().enumerate() {
            if let Some(a) = a.filter(|a| a.is_determined()) {
                r.push((
                    format!("achieved M, B, K along {}", ["x", "y", "z"][k]),
                    format!(
                        "{:.2} kg, {:.1} N s/m, {:.1} N/m",
                        a.mass, a.damping, a.stiffness
                    ),
                ));
            }
        }
        r
    };
    view! {
        <section class="card metrics-card" id="arm-metrics">
            <h3>"Metrics"</h3>
            <table><tbody>
                {move || rows().into_iter().map(|(k, v)| view! { <tr><th>{k}</th><td>{v}</td></tr> }).collect_view()}
            </tbody></table>
            <p class="hint">{move || if lab.arm.busy.get() { "computing in the worker…" } else { "" }}</p>
        </section>
    }
}

/// The URDF arm's pane: the 3-D view, the metrics and the plots.
#[component]
pub fn ArmPane() -> impl IntoView {
    view! {
        <div class="arm-pane" id="arm-pane">
            <ViewCard/>
            <ArmMetricsPanel/>
            {ArmPlot::ALL.into_iter().map(|k| view! { <ArmPlotCard kind=k/> }).collect_view()}
        </div>
    }
}

/// The URL fields of the arm (for the one URL writer).
pub fn url_text(lab: Lab) -> Option<String> {
    lab.arm.setup.with(|s| s.as_ref().map(url::write))
}
