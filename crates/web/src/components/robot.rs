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
use crate::robot::sweep::{axis, use_arm_sweeper, MAX_RUNS};
use crate::robot::view3d::Preset;
use crate::robot::{loop_of, url};
use crate::state::{use_lab, Lab};
use impedance_core::arm::Task;
use impedance_core::params::ControllerKind;

/// When a slider of a URDF arm is offered.
#[derive(Clone, Copy, PartialEq, Eq)]
enum When {
    /// Always.
    Always,
    /// With the table (or wall) on.
    Wall,
    /// Under the laws with the filter and (47)'s gains: robust and adaptive.
    Filtered,
    /// With a pose task (the rotational impedance acts on the orientation rows).
    Pose,
    /// On a redundant arm (fewer task rows than joints): the null space.
    Redundant,
    /// On a redundant arm under the classical law (its null-space damping).
    RedundantClassical,
}

/// A slider of a URDF arm: dotted path, label, unit, range, step; `axes`: one slider sets the
/// three axes, each one click away.
struct ArmSlider {
    path: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    step: f64,
    axes: bool,
    when: When,
}

#[allow(clippy::too_many_arguments)]
const fn s(
    path: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    step: f64,
    axes: bool,
    when: When,
) -> ArmSlider {
    ArmSlider {
        path,
        label,
        unit,
        min,
        max,
        step,
        axes,
        when,
    }
}

/// The first sliders, each with its per-axis sliders one click away: the translational and the
/// rotational impedance (docs/model.md §18.6).
const AXES: usize = 6;

/// The URDF arm's sliders: the [`AXES`] impedance sliders first, then the rest.
const SLIDERS: [ArmSlider; 16] = [
    s(
        "impedance.stiffness",
        "Kd, stiffness",
        "N/m",
        0.0,
        2000.0,
        10.0,
        true,
        When::Always,
    ),
    s(
        "impedance.damping",
        "Bd, damping",
        "N s/m",
        1.0,
        400.0,
        1.0,
        true,
        When::Always,
    ),
    s(
        "impedance.mass",
        "Md, mass",
        "kg",
        0.1,
        20.0,
        0.1,
        true,
        When::Filtered,
    ),
    s(
        "impedance.rot_stiffness",
        "Kd rotational, stiffness",
        "N m/rad",
        0.0,
        300.0,
        1.0,
        true,
        When::Pose,
    ),
    s(
        "impedance.rot_damping",
        "Bd rotational, damping",
        "N m s/rad",
        0.0,
        60.0,
        0.5,
        true,
        When::Pose,
    ),
    s(
        "impedance.rot_mass",
        "Md rotational, inertia",
        "kg m²",
        0.01,
        2.0,
        0.01,
        true,
        When::Pose,
    ),
    s(
        "controller.null_stiffness",
        "k_null, null-space stiffness",
        "1/s",
        0.0,
        50.0,
        0.5,
        false,
        When::Redundant,
    ),
    s(
        "controller.null_damping",
        "d_null, null-space damping",
        "N m s/rad",
        0.0,
        50.0,
        0.5,
        false,
        When::RedundantClassical,
    ),
    s(
        "controller.gamma",
        "γ",
        "1/s",
        1.0,
        200.0,
        1.0,
        false,
        When::Filtered,
    ),
    s(
        "controller.alpha",
        "α",
        "1/s",
        1.0,
        300.0,
        1.0,
        false,
        When::Filtered,
    ),
    s(
        "controller.rho",
        "ρ",
        "",
        0.0,
        1.0,
        0.01,
        false,
        When::Filtered,
    ),
    s(
        "controller.lambda",
        "λ",
        "",
        1.0,
        100.0,
        1.0,
        false,
        When::Filtered,
    ),
    s(
        "controller.eta",
        "η",
        "N m",
        0.0,
        20.0,
        0.1,
        false,
        When::Filtered,
    ),
    s(
        "plant.payload_mass",
        "payload mass (unknown to the controller)",
        "kg",
        0.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
    s(
        "wall.stiffness",
        "k_w, table stiffness",
        "N/m",
        100.0,
        20000.0,
        100.0,
        false,
        When::Wall,
    ),
    s(
        "wall.point[2]",
        "table height",
        "m",
        0.2,
        0.7,
        0.005,
        false,
        When::Wall,
    ),
];

/// The push on the tool (docs/model.md §§14, 18.5): its force and torque per world axis, then
/// its start and duration.
const PUSH: [ArmSlider; 8] = [
    s(
        "push.force[0]",
        "force x",
        "N",
        -50.0,
        50.0,
        0.5,
        false,
        When::Always,
    ),
    s(
        "push.force[1]",
        "force y",
        "N",
        -50.0,
        50.0,
        0.5,
        false,
        When::Always,
    ),
    s(
        "push.force[2]",
        "force z",
        "N",
        -50.0,
        50.0,
        0.5,
        false,
        When::Always,
    ),
    s(
        "push.torque[0]",
        "torque x",
        "N m",
        -5.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
    s(
        "push.torque[1]",
        "torque y",
        "N m",
        -5.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
    s(
        "push.torque[2]",
        "torque z",
        "N m",
        -5.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
    s(
        "push.start",
        "from",
        "s",
        0.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
    s(
        "push.duration",
        "for",
        "s",
        0.0,
        5.0,
        0.05,
        false,
        When::Always,
    ),
];

/// The kinds of law a URDF arm runs: `(controller.kind, text)`, as the planar page offers them.
const KINDS: [(&str, &str); 3] = [
    ("robust", "robust (47)"),
    ("adaptive", "adaptive robust (57)"),
    ("classical", "classical (§19), no filter"),
];

/// The rotational damping slider's end under the classical law (docs/model.md §19), N m s/rad.
/// That law applies `J^T Bd_o J qd` straight to the joints, and the Panda's last joint has a
/// small inertia: with RK4 at the presets' 1 ms step its torque chatters from 19 N m s/rad on
/// (panda-free: tau7 peaks at 3.7 N m where the 0.5 ms run's stays at 0.01, and the tool's
/// orientation differs by 13 mrad; 18 matches the 0.5 ms run). The bound scales with 1/dt;
/// 15 keeps a margin. The robust and adaptive laws act through the filter and keep 60.
const CLASSICAL_ROT_DAMPING_MAX: f64 = 15.0;

/// Whether the setup runs the classical law (docs/model.md §19).
fn classical(s: &ArmSetup) -> bool {
    s.params.controller.kind == ControllerKind::Classical
}

/// Whether a slider is offered for the setup in force; `n`: the joints of the run on screen
/// (`None` before the first: everything the setup allows is offered).
fn offered(when: When, s: &ArmSetup, n: Option<usize>) -> bool {
    let task = |n: usize| {
        s.params
            .robot
            .task
            .unwrap_or(if n >= 6 { Task::Pose } else { Task::Position })
    };
    let redundant = n.is_none_or(|n| task(n).dim() < n);
    match when {
        When::Always => true,
        When::Wall => s.params.wall.enabled,
        When::Filtered => !classical(s),
        When::Pose => n.is_none_or(|n| task(n) == Task::Pose),
        When::Redundant => redundant,
        When::RedundantClassical => redundant && classical(s),
    }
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

/// One slider of the URDF arm: `sl` one of [`SLIDERS`] or [`PUSH`], on `axis` (one of three)
/// of an `axes` slider.
#[component]
fn ArmSliderRow(sl: &'static ArmSlider, #[prop(optional)] axis: Option<usize>) -> impl IntoView {
    let lab = use_lab();
    let runner = use_arm_runner();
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
    // The null-space stiffness keeps its name under every law, in its law's unit (§18.11).
    let unit = move || {
        let torque = sl.path == "controller.null_stiffness"
            && lab.arm.setup.with(|s| s.as_ref().is_some_and(classical));
        if torque {
            "N m/rad"
        } else {
            sl.unit
        }
    };
    let hidden = move || {
        let n = lab.arm.shown.with(|s| s.as_ref().map(|s| s.model.n()));
        !lab.arm
            .setup
            .with(|s| s.as_ref().is_some_and(|s| offered(sl.when, s, n)))
    };
    let id = format!("arm-{}", path.replace(['.', '[', ']'], "-"));
    let max = move || {
        let rot_damping = sl.path == "impedance.rot_damping";
        if rot_damping && lab.arm.setup.with(|s| s.as_ref().is_some_and(classical)) {
            CLASSICAL_ROT_DAMPING_MAX
        } else {
            sl.max
        }
    };
    view! {
        <div class="row slider" hidden=hidden>
            <label for=id.clone()>{label}</label>
            <input type="range" id=id data-arm-param=path min=sl.min prop:max=max step=sl.step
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
            // Stacked, the label above: beside an 8.5rem label the law's name was cut at 1024x768.
            <div class="row stacked">
                <label for="arm-controller-kind">"Controller"</label>
                <select id="arm-controller-kind" data-arm-choice="controller.kind" prop:value=kind
                    on:change=move |ev| apply(lab, runner, "controller.kind", serde_json::Value::String(event_target_value(&ev)))>
                    {KINDS.iter().map(|&(v, t)| view! { <option value=v>{t}</option> }).collect_view()}
                </select>
            </div>
            <p class="hint" id="arm-classical-note" hidden=move || !lab.arm.setup.with(|s| s.as_ref().is_some_and(classical))>
                "Classical (§19): no filter, so Md and the gains of (47) do not act; the arm shows its own mass. "
                {format!("Its rotational damping stops at {CLASSICAL_ROT_DAMPING_MAX} N m s/rad: the law puts it straight on the wrist's small inertia, which chatters above about 18 at the 1 ms step.")}
            </p>
            {SLIDERS[..AXES].iter().map(|sl| {
                let hidden = move || {
                    let n = lab.arm.shown.with(|s| s.as_ref().map(|s| s.model.n()));
                    !lab.arm.setup.with(|s| s.as_ref().is_some_and(|s| offered(sl.when, s, n)))
                };
                view! {
                    <ArmSliderRow sl=sl/>
                    <details class="axes" hidden=hidden><summary>"per axis"</summary>
                        <ArmSliderRow sl=sl axis=0/> <ArmSliderRow sl=sl axis=1/> <ArmSliderRow sl=sl axis=2/>
                    </details>
                }
            }).collect_view()}
            {SLIDERS[AXES..].iter().map(|sl| view! { <ArmSliderRow sl=sl/> }).collect_view()}
            <details class="axes arm-push" id="arm-push"><summary>"Push on the tool: force and torque"</summary>
                {PUSH.iter().map(|sl| view! { <ArmSliderRow sl=sl/> }).collect_view()}
            </details>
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

/// The numeric paths an arm's sweep offers: every slider's, per axis for the three-axis ones.
fn sweep_paths() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for sl in SLIDERS.iter().chain(&PUSH) {
        if sl.axes {
            for (a, n) in ["x", "y", "z"].iter().enumerate() {
                out.push((format!("{}[{a}]", sl.path), format!("{} {n}", sl.label)));
            }
        } else {
            out.push((sl.path.to_string(), sl.label.to_string()));
        }
    }
    out
}

/// A CSV cell as the table shows it: a number to 6 significant digits without trailing zeros
/// (as the page's other numbers, [`impedance_plot::axis::short`], print `0.5`, not `0.500000`),
/// anything else as it is (the CSV keeps every digit).
fn short(cell: &str) -> String {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 => {
            let digits = (5 - libm::floor(libm::log10(v.abs())) as i32).clamp(0, 12) as usize;
            let s = format!("{v:.digits$}");
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            }
        }
        _ => cell.to_string(),
    }
}

/// The Sweep panel of a URDF arm: a grid over one of its parameters on the pool of workers,
/// the metric chosen per run in a table, the CSV `impedance-lab sweep` writes.
#[component]
pub fn ArmSweepPanel() -> impl IntoView {
    let lab = use_lab();
    let sweeper = use_arm_sweeper();
    let paths = sweep_paths();
    let path = RwSignal::new("impedance.stiffness[2]".to_string());
    let start = RwSignal::new(100.0);
    let stop = RwSignal::new(400.0);
    let count = RwSignal::new(3u32);
    let metric = RwSignal::new("max_error_after_50ms_mm".to_string());
    // A new parameter: its range around the value in force.
    let pick = move |ev: leptos::ev::Event| {
        let p = event_target_value(&ev);
        let v = lab
            .arm
            .setup
            .with_untracked(|s| {
                s.as_ref()
                    .and_then(|s| s.value(&p))
                    .and_then(|v| v.as_f64())
            })
            .unwrap_or(0.0);
        let (a, b) = if v > 0.0 {
            (v * 0.5, v * 2.0)
        } else {
            (0.0, 1.0)
        };
        start.set(a);
        stop.set(b);
        path.set(p);
    };
    let run = move |_| {
        let Some(setup) = lab.arm.setup.get_untracked() else {
            return;
        };
        let axis = axis(
            &path.get_untracked(),
            start.get_untracked(),
            stop.get_untracked(),
            count.get_untracked(),
        );
        match axis {
            Ok(a) => sweeper.start(&setup, a),
            Err(e) => lab.say(format!("Sweep: {e}")),
        }
    };
    let number = |sig: RwSignal<f64>| {
        move |ev: leptos::ev::Event| match crate::controls::parse_number(&event_target_value(&ev)) {
            Ok(v) => sig.set(v),
            Err(e) => lab.say(format!("Sweep: {e}")),
        }
    };
    let set_count = move |ev: leptos::ev::Event| match event_target_value(&ev).trim().parse::<u32>()
    {
        Ok(n) => count.set(n),
        Err(_) => lab.say("Sweep: the number of runs is a whole number".to_string()),
    };
    let columns = move || {
        sweeper.view.with(|v| {
            v.header
                .trim_end()
                .split(',')
                .map(str::to_string)
                .collect::<Vec<_>>()
        })
    };
    let metrics = move || {
        columns()
            .into_iter()
            .skip_while(|c| !c.starts_with("max_error_mm"))
            .filter(|c| c != "error")
            .collect::<Vec<_>>()
    };
    let progress = move || {
        sweeper.view.with(|v| match v.state {
            "idle" => String::new(),
            "failed" => v.message.clone(),
            s => format!("{s}: {} of {} runs", v.done, v.total),
        })
    };
    // The rows' varied value, the chosen metric and the error.
    let table = move || {
        let cols = columns();
        let m = metric.get();
        let at = cols.iter().position(|c| *c == m);
        sweeper.view.with(|v| {
            v.rows
                .iter()
                .map(|r| {
                    let cells: Vec<&str> = r.split(',').collect();
                    let cell = |i: Option<usize>| {
                        i.and_then(|i| cells.get(i))
                            .copied()
                            .unwrap_or("")
                            .to_string()
                    };
                    let error = cells
                        .get(cols.len().saturating_sub(1)..)
                        .map(|e| e.join(","))
                        .unwrap_or_default();
                    (short(&cell(Some(1))), short(&cell(at)), error)
                })
                .collect::<Vec<_>>()
        })
    };
    view! {
        <section class="group arm-sweep-group" id="arm-sweep">
            <h2>"Sweep"</h2>
            <div class="row">
                <label for="arm-sweep-path">"Parameter"</label>
                <select id="arm-sweep-path" prop:value=move || path.get() on:change=pick>
                    {paths.into_iter().map(|(p, t)| view! { <option value=p.clone()>{format!("{t} ({p})")}</option> }).collect_view()}
                </select>
            </div>
            <div class="row sweep-range">
                <label class="sweep-num"><span>"from"</span>
                    <input type="number" id="arm-sweep-start" step="any" prop:value=move || crate::controls::format_number(start.get()) on:change=number(start)/></label>
                <label class="sweep-num"><span>"to"</span>
                    <input type="number" id="arm-sweep-stop" step="any" prop:value=move || crate::controls::format_number(stop.get()) on:change=number(stop)/></label>
                <label class="sweep-num"><span>"runs"</span>
                    <input type="number" id="arm-sweep-count" step="1" min="1" max=MAX_RUNS prop:value=move || count.get().to_string()
                        on:change=set_count/></label>
            </div>
            <div class="buttons">
                <button id="arm-sweep-run" title="A grid of runs on the pool of workers, as impedance-lab sweep --grid" on:click=run>"Run the sweep"</button>
                <button id="arm-sweep-cancel" disabled=move || sweeper.view.with(|v| v.state != "running") on:click=move |_| sweeper.cancel()>"Cancel"</button>
                <button id="arm-sweep-csv" disabled=move || sweeper.view.with(|v| v.csv().is_none()) on:click=move |_| {
                    if let Some(t) = sweeper.view.with_untracked(|v| v.csv()) {
                        if let Err(e) = download_text("impedance-lab-sweep.csv", &t, "text/csv") {
                            lab.say(e);
                        }
                    }
                }>"Export CSV"</button>
            </div>
            <p class="hint" id="arm-sweep-progress" role="status">{progress}</p>
            <div class="row" hidden=move || sweeper.view.with(|v| v.header.is_empty())>
                <label for="arm-sweep-metric">"Metric"</label>
                <select id="arm-sweep-metric" prop:value=move || metric.get() on:change=move |ev| metric.set(event_target_value(&ev))>
                    {move || metrics().into_iter().map(|m| view! { <option value=m.clone() selected=m == metric.get_untracked()>{m.clone()}</option> }).collect_view()}
                </select>
            </div>
            <table class="arm-sweep-table" id="arm-sweep-table" style="display: block; max-width: 100%; overflow-x: auto"
                hidden=move || sweeper.view.with(|v| v.rows.is_empty())>
                <thead><tr><th>{move || path.get()}</th><th>{move || metric.get()}</th><th>"error"</th></tr></thead>
                <tbody>
                    {move || table().into_iter().map(|(v, m, e)| view! { <tr><td>{v}</td><td>{m}</td><td>{e}</td></tr> }).collect_view()}
                </tbody>
            </table>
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
        <section class="card arm-view-card" data-card="arm-view"
            class:highlight=move || lab.looking("arm-view") class:veiled=move || lab.veiled("arm-view")>
            <h3>{move || lab.arm.setup.with(|s| s.as_ref().map(|s| format!("{} in 3-D", s.params.robot.model)).unwrap_or_default())}</h3>
            <canvas data-arm-view="" node_ref=canvas class="arm-view"
                aria-label="the arm in 3-D: drag to orbit, wheel or pinch to zoom"
                on:pointerdown=down on:pointermove=moved on:pointerup=up on:pointercancel=up on:wheel=wheel></canvas>
            <div class="veil-note">"Predict first: pick an answer"</div>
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

/// One plot's card. |S_q|, V and eta belong to (47) and (57): under the classical law
/// (docs/model.md §19) the card says so in place of a flat line (its hidden canvas is not drawn).
#[component]
fn ArmPlotCard(kind: ArmPlot) -> impl IntoView {
    let lab = use_lab();
    let canvas = use_canvases().node_ref(CanvasId::ArmPlot(kind));
    let unused = move || {
        matches!(kind, ArmPlot::Lyapunov | ArmPlot::Eta)
            && lab.arm.setup.with(|s| s.as_ref().is_some_and(classical))
    };
    // A lesson step's plots to look at (`arm-x`, ...), veiled until the pick as the planar ones.
    let name = format!("arm-{}", kind.name());
    let (n1, n2) = (name.clone(), name.clone());
    view! {
        <section class="card plot-card arm-plot-card" data-card=name
            class:highlight=move || lab.looking(&n1) class:veiled=move || lab.veiled(&n2)>
            <canvas data-arm-plot=kind.name() node_ref=canvas aria-label=format!("plot: {}", kind.title()) hidden=unused></canvas>
            <p class="hint arm-plot-unused" data-arm-plot-unused=kind.name() hidden=move || !unused()>
                {format!("{}: not used by the classical law (§19), which has no S_q, V or η; pick robust (47) or adaptive (57) to see it.", kind.title())}
            </p>
            <div class="veil-note">"Predict first: pick an answer"</div>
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
        <section class="card metrics-card" id="arm-metrics" data-card="arm-metrics"
            class:highlight=move || lab.looking("arm-metrics") class:veiled=move || lab.veiled("arm-metrics")>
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sweep_table_shows_six_digits() {
        assert_eq!(short("0.6002080034899648"), "0.600208");
        assert_eq!(short("1234.5678"), "1234.57");
        assert_eq!(short("0"), "0");
        assert_eq!(short("0.5"), "0.5", "no trailing zeros");
        assert_eq!(short("250"), "250");
        assert_eq!(short("2.000001"), "2");
        assert_eq!(short(""), "");
        assert_eq!(short("failed"), "failed");
    }

    #[test]
    fn the_sliders_follow_the_law_the_task_and_the_redundancy() {
        let panda = ArmSetup::default_of(Robot::Panda).unwrap();
        let classical = panda
            .with("controller.kind", serde_json::json!("classical"))
            .unwrap();
        let ur5 = ArmSetup::default_of(Robot::Ur5).unwrap();
        let position = panda
            .with("robot.task", serde_json::json!("position"))
            .unwrap();
        let table = ArmSetup::new(Robot::Panda, "panda-table", Vec::new()).unwrap();
        // (setup, joints on screen, [Filtered, Pose, Redundant, RedundantClassical, Wall])
        let cases = [
            (&panda, Some(7), [true, true, true, false, false]),
            (&classical, Some(7), [false, true, true, true, false]),
            (&ur5, Some(6), [true, true, false, false, false]),
            (&position, Some(7), [true, false, true, false, false]),
            (&table, Some(7), [true, true, true, false, true]),
            (&classical, None, [false, true, true, true, false]),
        ];
        for (s, n, want) in cases {
            let got = [
                When::Filtered,
                When::Pose,
                When::Redundant,
                When::RedundantClassical,
                When::Wall,
            ]
            .map(|w| offered(w, s, n));
            assert_eq!(got, want, "{:?} {n:?}", s.sets);
            assert!(offered(When::Always, s, n));
        }
        // Every slider's path is a parameter of the arm, and each range lies within the core's.
        for sl in SLIDERS.iter().chain(&PUSH) {
            let path = if sl.axes {
                format!("{}[0]", sl.path)
            } else {
                sl.path.to_string()
            };
            assert!(panda.value(&path).is_some(), "{path}");
            for v in [sl.min, sl.max] {
                let value = if sl.axes {
                    serde_json::json!([v, v, v])
                } else {
                    serde_json::json!(v)
                };
                assert!(panda.with(sl.path, value).is_ok(), "{} = {v}", sl.path);
            }
        }
        assert_eq!(SLIDERS[..AXES].iter().filter(|s| s.axes).count(), AXES);
    }
}
