//! Events in a run (docs/model.md §8): a change of one parameter at the first step boundary at
//! or after `t`, the state carrying on. Before the event the run is the run without it, bit
//! for bit; an event that sets what is already set changes nothing, in the continuous and in
//! the sampled loop (whose tick clock carries on); it acts at the step that `t` names; a payload
//! picked up, a wall moved and a gain changed act as physics says; bad events are errors that
//! name them; the metrics list them with the time they acted at.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use impedance_core::dynamics::Body;
use impedance_core::environment::External;
use impedance_core::kinematics::{Links, Trig};
use impedance_core::params::{path, Event};
use impedance_core::{
    simulate, simulate_with_progress, Metrics, ParamError, Params, Scenario, SimError, Stepper,
};
use nalgebra::Vector2;
use serde_json::json;
use wasm_bindgen_test::wasm_bindgen_test;

fn short(s: Scenario, duration: f64) -> Params {
    let mut p = Params::preset(s);
    p.sim.duration = duration;
    p
}

fn event(t: f64, path: &str, value: serde_json::Value) -> Event {
    Event {
        t,
        path: path.into(),
        value,
    }
}

fn with(p: &Params, events: Vec<Event>) -> Params {
    Params {
        events,
        ..p.clone()
    }
}

fn bits(run: &impedance_core::Run) -> Vec<[u64; 35]> {
    run.samples
        .iter()
        .map(|s| s.row().map(f64::to_bits))
        .collect()
}

/// An event that sets a parameter to the value it has leaves the run's bits unchanged, in the
/// continuous loop and in the sampled one (an event between two ticks keeps the clock and the
/// held torque).
#[wasm_bindgen_test(unsupported = test)]
fn an_event_that_changes_nothing_changes_no_bit() {
    let mut sampled = short(Scenario::Paper3, 0.3);
    sampled.controller.rate_hz = Some(1000.0);
    sampled.sensor.position_noise = 1e-5;
    sampled.sensor.force_noise = 0.1;
    for p in [short(Scenario::Paper4, 0.3), sampled] {
        let plain = simulate(&p).unwrap();
        // 0.10005 s: half a step past a boundary, and mid-tick in the sampled loop.
        let same = with(&p, vec![event(0.10005, "plant.m2", json!(p.plant.m2))]);
        assert_eq!(bits(&simulate(&same).unwrap()), bits(&plain));
    }
}

/// Before the event's step the run is the run without it; from that step on it is the run of
/// a stepper whose parameters were changed by hand at that step.
#[wasm_bindgen_test(unsupported = test)]
fn it_acts_at_the_first_step_boundary_at_or_after_t() {
    let p = short(Scenario::Paper1, 0.2);
    let heavier = with(&p, vec![event(0.10003, "plant.m2", json!(1.6))]);
    assert_eq!(heavier.step_at(0.10003), 1001);
    assert_eq!(
        heavier.step_at(0.1),
        1000,
        "t / dt = 999.9999999999999 is step 1000"
    );
    assert_eq!(heavier.step_at(0.0), 0);
    assert_eq!(heavier.step_at(0.2), 2000);
    let plain = simulate(&p).unwrap();
    let run = simulate(&heavier).unwrap();
    // Samples every 10 steps: 0..=100 are at or before step 1000, the same bits.
    assert_eq!(bits(&run)[..=100], bits(&plain)[..=100]);
    assert_ne!(bits(&run)[101..], bits(&plain)[101..]);
    // By hand: advance 1001 steps, change m2, advance the rest.
    let mut by_hand = Stepper::new(&p).unwrap();
    let mut samples = Vec::new();
    by_hand
        .advance(1001, External::None, |s| samples.push(s))
        .unwrap();
    let mut later = p.clone();
    later.plant.m2 = 1.6;
    by_hand.change_params(&later).unwrap();
    by_hand
        .advance(999, External::None, |s| samples.push(s))
        .unwrap();
    samples.push(by_hand.sample_now(External::None).unwrap());
    assert_eq!(samples, run.samples);
}

/// A payload picked up while holding a point: the arm sags along -y by the unmodelled weight
/// over the loop's stiffness, `Lambda^-1 (0, dm g) / (alpha gamma)` with the estimated
/// task-space inertia (the linear model of docs/model.md §13 at rest), and the model error it
/// faces is larger.
#[wasm_bindgen_test(unsupported = test)]
fn a_payload_picked_up_mid_run() {
    let mut p = short(Scenario::Paper1, 2.0);
    p.trajectory.amplitude = [0.0; 2];
    p.trajectory.start = p.trajectory.center;
    let loaded = with(&p, vec![event(1.0, "plant.m2", json!(2.0))]);
    let plain = simulate(&p).unwrap();
    let run = simulate(&loaded).unwrap();
    let at_end = |r: &impedance_core::Run| r.samples.last().unwrap().e[1];
    let sag = at_end(&run) - at_end(&plain);
    let last = run.samples.last().unwrap();
    let trig = Trig::new(&Vector2::new(last.q[0], last.q[1]));
    let j = Links {
        l1: p.plant.l1,
        l2: p.plant.l2,
    }
    .jacobian(&trig);
    let m_hat = Body::from(&p.estimate).inertia(&trig);
    let compliance = j * m_hat.try_inverse().unwrap() * j.transpose();
    let gains = p.controller.alpha * p.controller.gamma;
    let want = (compliance * Vector2::new(0.0, 1.2 * p.plant.g))[1] / gains;
    assert!(
        sag > 0.0,
        "the payload pulls the arm down: e2 = X~d2 - X2 grows ({sag})"
    );
    assert!(
        (sag / want - 1.0).abs() < 0.25,
        "sag {sag} m against {want} m"
    );
    let m_plain = Metrics::of(&plain);
    let m = Metrics::of(&run);
    assert!(m.param_error_norm > m_plain.param_error_norm + 0.5);
    assert_eq!(m.events.len(), 1);
    assert_eq!(m.events[0].t_applied, 1.0);
    assert!(!m_plain.to_json().contains("events"));
    assert!(m.to_json().contains("\"t_applied\": 1.0"));
}

/// The wall moved mid-run: the force settles at §4's steady state of the new wall, the metric's
/// analytic value follows the parameters in force at the end.
#[wasm_bindgen_test(unsupported = test)]
fn the_wall_moved_mid_run() {
    let p = short(Scenario::Paper3, 4.0);
    let moved = with(&p, vec![event(2.0, "wall.position", json!(0.255))]);
    let m = Metrics::of(&simulate(&moved).unwrap());
    let want = 1000.0 * 100.0 * (0.26 - 0.255) / 1100.0;
    assert_eq!(m.force_steady_analytic_n, Some(want));
    assert!(
        (m.force_steady_n - want).abs() < 0.02 * want,
        "{}",
        m.force_steady_n
    );
}

/// Several events, one of them a pair's element, two at the same step: applied in order.
#[wasm_bindgen_test(unsupported = test)]
fn events_apply_in_order() {
    let p = short(Scenario::Paper3, 0.5);
    let two = with(
        &p,
        vec![
            event(0.1, "impedance.stiffness[0]", json!(300.0)),
            event(0.2, "controller.gamma", json!(50.0)),
            event(0.2, "controller.gamma", json!(80.0)),
        ],
    );
    let schedule = two.event_schedule().unwrap();
    assert_eq!(schedule.len(), 2);
    assert_eq!(schedule[0].params.impedance.stiffness, [300.0, 100.0]);
    assert_eq!(schedule[1].params.controller.gamma, 80.0);
    assert!(schedule[1].params.events.is_empty());
    let mut by_hand = with(&p, vec![event(0.1, "impedance.stiffness[0]", json!(300.0))]);
    by_hand
        .events
        .push(event(0.2, "controller.gamma", json!(80.0)));
    assert_eq!(
        simulate(&two).unwrap().samples,
        simulate(&by_hand).unwrap().samples
    );
    assert_eq!(two.after_events().controller.gamma, 80.0);
}

fn error_of(p: &Params) -> String {
    match p.validate() {
        Err(e @ ParamError::Event { .. }) => {
            assert_eq!(e.field(), Some("events"));
            e.to_string()
        }
        other => panic!("expected an event error, got {other:?}"),
    }
}

/// Bad events are errors that name the event, its time and what is wrong.
#[wasm_bindgen_test(unsupported = test)]
fn bad_events_are_named() {
    let p = short(Scenario::Paper1, 1.0);
    let one = |t: f64, path: &str, v: serde_json::Value| with(&p, vec![event(t, path, v)]);
    let cases = [
        (
            one(0.5, "plant.nope", json!(1)),
            "events[0] (t = 0.5 s): unknown parameter `plant.nope`",
        ),
        (
            one(0.5, "plant.m2", json!(-1)),
            "`plant.m2` = -1 is out of range",
        ),
        (one(0.5, "plant.m2", json!("heavy")), "`plant.m2`"),
        (
            one(1.5, "plant.m2", json!(1)),
            "t = 1.5 s is outside the run: allowed [0, 1] s",
        ),
        (one(-0.1, "plant.m2", json!(1)), "outside the run"),
        (one(f64::NAN, "plant.m2", json!(1)), "outside the run"),
        (
            one(0.5, "sim.dt", json!(1e-3)),
            "`sim.dt` cannot change during a run",
        ),
        (
            one(0.5, "controller.kind", json!("classical")),
            "cannot change during a run",
        ),
        (
            one(0.5, "trajectory.start[0]", json!(0.3)),
            "cannot change during a run",
        ),
        (one(0.5, "plant", json!(1)), "a group of parameters"),
        (
            one(0.5, "controller.delay_ticks", json!(1)),
            "needs a sampled controller",
        ),
    ];
    for (params, want) in &cases {
        let got = error_of(params);
        assert!(got.contains(want), "{got}\n  should say: {want}");
    }
    let unsorted = with(
        &p,
        vec![
            event(0.6, "plant.m2", json!(1)),
            event(0.4, "plant.m2", json!(1)),
        ],
    );
    assert!(
        error_of(&unsorted).starts_with("events[1] (t = 0.4 s): events are listed in time order")
    );
    let many = with(
        &p,
        (0..1001)
            .map(|_| event(0.5, "plant.m2", json!(1)))
            .collect(),
    );
    assert!(matches!(
        many.validate(),
        Err(ParamError::TooManyEvents {
            count: 1001,
            max: 1000
        })
    ));
    // simulate refuses them too, and a file's event that lacks a field names it.
    assert!(matches!(simulate(&unsorted), Err(SimError::Params(_))));
    let e = Params::from_json(r#"{"events": [{"t": 1, "value": 2}]}"#).unwrap_err();
    assert!(e.to_string().contains("events[0]"), "{e}");
}

/// Events travel with the parameters: the JSON file, `--set events=[...]` and the dotted
/// paths read them back unchanged.
#[wasm_bindgen_test(unsupported = test)]
fn events_round_trip_through_json_and_paths() {
    let p = with(
        &short(Scenario::Paper2, 2.0),
        vec![
            event(0.5, "plant.m2", json!(1.8)),
            event(1.0, "wall.enabled", json!(true)),
        ],
    );
    assert_eq!(Params::from_json(&p.to_json()).unwrap(), p);
    let mut b = impedance_core::ParamsBuilder::new();
    b.set("scenario", "paper-2").unwrap();
    b.set("sim.duration", "2").unwrap();
    b.set(
        "events",
        r#"[{"t": 0.5, "path": "plant.m2", "value": 1.8}, {"t": 1, "path": "wall.enabled", "value": true}]"#,
    )
    .unwrap();
    assert_eq!(b.build().unwrap(), p);
    assert_eq!(
        path::get(&p, "events"),
        Some(serde_json::to_value(&p.events).unwrap())
    );
    assert_eq!(path::set(&p, "events", json!([])).unwrap().events, vec![]);
}

/// A run reports its progress every 4096 steps, counted from the start, whatever events split
/// its chunks (events at steps 500 and 9000 here), then 1 at the end and only then (a run of
/// exactly 3 x 4096 steps too); its bits are those of the run without progress.
#[wasm_bindgen_test(unsupported = test)]
fn progress_is_reported_every_4096_steps_across_events() {
    let base = short(Scenario::Paper1, 2.0);
    let dt = base.sim.dt;
    let split = with(
        &base,
        vec![
            event(500.0 * dt, "controller.gamma", json!(base.controller.gamma)),
            event(
                9000.0 * dt,
                "controller.gamma",
                json!(base.controller.gamma),
            ),
        ],
    );
    let whole = short(Scenario::Paper1, 3.0 * 4096.0 * dt);
    assert_eq!(whole.steps(), 3 * 4096);
    for p in [split, whole] {
        let n = p.steps();
        assert!(n > 2 * 4096, "{n} steps");
        let mut seen = Vec::new();
        let run = simulate_with_progress(&p, |f| {
            seen.push(f);
            true
        })
        .unwrap();
        let mut want: Vec<f64> = (1..)
            .map(|k| k * 4096)
            .take_while(|&k| k < n)
            .map(|k| k as f64 / n as f64)
            .collect();
        want.push(1.0);
        assert_eq!(seen, want, "{n} steps");
        assert_eq!(bits(&run), bits(&simulate(&p).unwrap()));
    }
}
