//! Bad input: every error of the parameter layer and of the run's start gives the right variant,
//! names what was wrong, and never panics.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use impedance_core::arm::ArmParams;
use impedance_core::kinematics::{Links, Trig};
use impedance_core::params::{MAX_SAMPLES, MAX_STEPS, SPECS};
use impedance_core::{simulate, ParamError, Params, ParamsBuilder, Scenario, SimError};
use nalgebra::Vector2;
use wasm_bindgen_test::wasm_bindgen_test;

fn build_with(sets: &[(&str, &str)]) -> Result<Params, ParamError> {
    let mut b = ParamsBuilder::new();
    for (k, v) in sets {
        b.set(k, v)?;
    }
    b.build()
}

#[wasm_bindgen_test(unsupported = test)]
fn presets_are_valid_and_round_trip_through_json() {
    for s in Scenario::ALL {
        let p = Params::preset(s);
        p.validate().unwrap();
        assert_eq!(Params::from_json(&p.to_json()).unwrap(), p, "{}", s.name());
        let mut b = ParamsBuilder::new();
        b.set("scenario", s.name()).unwrap();
        assert_eq!(b.build().unwrap(), p);
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn unknown_field_is_named() {
    let cases: &[(&str, &str)] = &[
        (r#"{"controller": {"gamma2": 1}}"#, "controller.gamma2"),
        (r#"{"bogus": 1}"#, "bogus"),
        (r#"{"plant": {"l1": 0.4, "l3": 0.1}}"#, "plant.l3"),
    ];
    for (text, path) in cases {
        let err = Params::from_json(text).unwrap_err();
        assert_eq!(
            err,
            ParamError::UnknownField {
                path: path.to_string()
            },
            "{text}"
        );
        assert_eq!(err.field(), Some(*path));
        assert!(err.to_string().contains(path), "{err}");
    }
    for path in [
        "plant.foo",
        "controllers.gamma",
        "sim",
        "a..b",
        "controller.phi0[2]",
    ] {
        match ParamsBuilder::new().set(path, "1") {
            Err(ParamError::UnknownField { path: p }) => assert_eq!(p, path),
            other => panic!("{path}: expected UnknownField, got {other:?}"),
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn wrong_type_names_the_field() {
    let cases: &[(&str, &str, &str)] = &[
        ("controller.gamma", r#""abc""#, "controller.gamma"),
        ("controller.gamma", "abc", "controller.gamma"),
        ("controller.gamma", "NaN", "controller.gamma"),
        ("wall.enabled", "3", "wall.enabled"),
        ("controller.kind", "fast", "controller.kind"),
        ("impedance.stiffness", "[1, 2, 3]", "impedance.stiffness"),
        ("impedance.stiffness", "5", "impedance.stiffness"),
    ];
    // An object where a number belongs.
    match Params::from_json(r#"{"sim": {"dt": {"x": 1}}}"#) {
        Err(e @ ParamError::WrongType { .. }) => assert_eq!(e.field(), Some("sim.dt")),
        other => panic!("expected WrongType for an object value, got {other:?}"),
    }
    for (path, raw, field) in cases {
        match build_with(&[(path, raw)]) {
            Err(e @ ParamError::WrongType { .. }) => {
                assert_eq!(e.field(), Some(*field), "{path}={raw}: {e}");
            }
            other => panic!("{path}={raw}: expected WrongType, got {other:?}"),
        }
    }
    match Params::from_json("[1, 2]") {
        Err(ParamError::WrongType { .. }) => {}
        other => panic!("expected WrongType for a non-object, got {other:?}"),
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn unknown_scenario() {
    assert_eq!(
        build_with(&[("scenario", "paper-5")]),
        Err(ParamError::UnknownScenario {
            name: "paper-5".into()
        })
    );
    match Params::from_json(r#"{"scenario": 3}"#) {
        Err(ParamError::UnknownScenario { name }) => assert_eq!(name, "3"),
        other => panic!("{other:?}"),
    }
}

type Setter = Box<dyn Fn(&mut Params)>;

#[wasm_bindgen_test(unsupported = test)]
fn non_finite_values_in_code_are_not_finite() {
    // NaN and infinity cannot be written in JSON; Params built in code can hold them.
    let cases: Vec<(Setter, &str)> = vec![
        (
            Box::new(|p| p.controller.gamma = f64::NAN),
            "controller.gamma",
        ),
        (Box::new(|p| p.plant.l1 = f64::INFINITY), "plant.l1"),
        (
            Box::new(|p| p.impedance.stiffness[1] = f64::NEG_INFINITY),
            "impedance.stiffness[1]",
        ),
        (Box::new(|p| p.sim.dt = f64::NAN), "sim.dt"),
        (
            Box::new(|p| p.controller.torque_limit = Some(f64::NAN)),
            "controller.torque_limit",
        ),
        (
            Box::new(|p| p.trajectory.start[0] = f64::NAN),
            "trajectory.start[0]",
        ),
    ];
    for (set, field) in cases {
        let mut p = Params::preset(Scenario::Paper3);
        set(&mut p);
        match p.validate() {
            Err(ParamError::NotFinite { field: f, value }) => {
                assert_eq!(f, field);
                assert!(!value.is_finite());
            }
            other => panic!("{field}: expected NotFinite, got {other:?}"),
        }
        // simulate validates first, and says the same.
        match simulate(&p) {
            Err(SimError::Params(ParamError::NotFinite { field: f, .. })) => assert_eq!(f, field),
            other => panic!("{field}: simulate gave {other:?}"),
        }
    }
    // In JSON text, NaN is not a number: a JSON error; 1e999 does not parse either.
    assert!(matches!(
        Params::from_json(r#"{"controller": {"gamma": NaN}}"#),
        Err(ParamError::Json { line: 1, .. })
    ));
    assert!(Params::from_json(r#"{"controller": {"gamma": 1e999}}"#).is_err());
}

fn expect_out_of_range(sets: &[(&str, &str)], field: &str) {
    match build_with(sets) {
        Err(ParamError::OutOfRange {
            field: f,
            value,
            range,
        }) => {
            assert_eq!(f, field, "{sets:?}");
            assert!(!range.contains(value), "{sets:?}: {value} in {range}");
        }
        other => panic!("{sets:?}: expected OutOfRange on {field}, got {other:?}"),
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn out_of_range_for_each_kind_of_field() {
    expect_out_of_range(&[("sim.dt", "0")], "sim.dt");
    expect_out_of_range(&[("sim.dt", "-1e-4")], "sim.dt");
    expect_out_of_range(&[("sim.duration", "0")], "sim.duration");
    expect_out_of_range(&[("sim.duration", "-5")], "sim.duration");
    expect_out_of_range(&[("impedance.mass", "[0, 1]")], "impedance.mass[0]");
    expect_out_of_range(&[("impedance.mass[1]", "0")], "impedance.mass[1]");
    expect_out_of_range(&[("sim.record_every", "0")], "sim.record_every");
    expect_out_of_range(&[("plant.l1", "0")], "plant.l1");
    expect_out_of_range(&[("plant.l2", "-0.29")], "plant.l2");
    expect_out_of_range(&[("estimate.l1", "0")], "estimate.l1");
    expect_out_of_range(
        &[("controller.torque_limit", "0")],
        "controller.torque_limit",
    );
    expect_out_of_range(&[("controller.gamma", "-1")], "controller.gamma");
    // null is "no limit": valid.
    assert!(build_with(&[("controller.torque_limit", "null")]).is_ok());
}

fn json_number(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:e}")
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn every_numeric_spec_rejects_values_outside_its_range() {
    for spec in SPECS {
        let r = spec.range;
        let below = if r.min_exclusive {
            r.min
        } else {
            r.min - 1.0 - r.min.abs()
        };
        let above = r.max * 2.0 + 1.0;
        let pair = (spec.get)(&Params::default()).1 == 2;
        let (path, field) = if pair {
            (format!("{}[1]", spec.path), format!("{}[1]", spec.path))
        } else {
            (spec.path.to_string(), spec.path.to_string())
        };
        for v in [below, above] {
            let raw = json_number(v);
            expect_out_of_range(&[(&path, &raw)], &field);
        }
        // The bounds themselves are accepted: a closed lower bound always (but sim.dt's, whose
        // 5 s of steps pass the cap), the upper bound unless it needs another field (a sampled
        // loop for noise and delay, a rate of whole steps) or passes the run's caps.
        if !r.min_exclusive && spec.path != "sim.dt" {
            let raw = json_number(r.min);
            if let Err(e) = build_with(&[(&path, &raw)]) {
                panic!("{path} = {raw}, its lower bound: {e}");
            }
        }
        let raw = json_number(r.max);
        match (spec.path, build_with(&[(&path, &raw)])) {
            (_, Ok(_)) => {}
            ("controller.rate_hz", Err(ParamError::RateNotWholeSteps { .. })) => {}
            ("sim.duration", Err(ParamError::TooManySamples { .. })) => {}
            (
                "controller.delay_ticks"
                | "sensor.position_noise"
                | "sensor.velocity_noise"
                | "sensor.force_noise",
                Err(ParamError::NeedsSampledLoop { field, .. }),
            ) if field == spec.path => {}
            (_, Err(e)) => panic!("{path} = {raw}, its upper bound: {e}"),
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn too_many_steps_and_samples() {
    match build_with(&[("sim.duration", "600"), ("sim.dt", "1e-6")]) {
        Err(ParamError::TooManySteps { steps, max }) => {
            assert_eq!(max, MAX_STEPS);
            assert!((steps - 6e8).abs() < 1.0, "{steps}");
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    match build_with(&[
        ("sim.duration", "600"),
        ("sim.dt", "1e-4"),
        ("sim.record_every", "1"),
    ]) {
        Err(ParamError::TooManySamples { samples, max }) => {
            assert_eq!(max, MAX_SAMPLES);
            assert_eq!(samples, 6_000_001);
        }
        other => panic!("expected TooManySamples, got {other:?}"),
    }
    // Just under both caps is accepted.
    let ok = build_with(&[
        ("sim.duration", "20"),
        ("sim.dt", "1e-6"),
        ("sim.record_every", "1000"),
    ])
    .unwrap();
    assert_eq!(ok.steps(), MAX_STEPS);
    assert_eq!(ok.samples(), MAX_STEPS / 1000 + 1);
    // One sample over the cap.
    assert!(matches!(
        build_with(&[
            ("sim.duration", "20"),
            ("sim.dt", "1e-6"),
            ("sim.record_every", "100"),
        ]),
        Err(ParamError::TooManySamples {
            samples: 200_001,
            ..
        })
    ));
}

#[wasm_bindgen_test(unsupported = test)]
fn printed_table4_start_is_unreachable() {
    let p = build_with(&[
        ("trajectory.center", "[0.0284, 0.0403]"),
        ("trajectory.amplitude", "[0.005, 0.005]"),
        ("trajectory.start", "[0.0255, 0.048]"),
    ])
    .expect("the printed values are valid numbers");
    match simulate(&p) {
        Err(e @ SimError::Unreachable { .. }) => {
            let SimError::Unreachable {
                x,
                y,
                distance,
                reach_min,
                reach_max,
            } = e.clone()
            else {
                unreachable!()
            };
            assert_eq!((x, y), (0.0255, 0.048));
            assert!((distance - (0.0255f64.powi(2) + 0.048f64.powi(2)).sqrt()).abs() < 1e-15);
            assert!((distance - 0.0544).abs() < 1e-3, "{distance}");
            assert!((reach_min - 0.09).abs() < 1e-12 && (reach_max - 0.67).abs() < 1e-12);
            assert!(e.to_string().contains("unreachable"), "{e}");
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn singular_starts_are_clear_errors() {
    // At full stretch (distance = l1 + l2) or fully folded (|l1 - l2|): rounding decides between
    // Unreachable (|D| a hair above 1) and Singular (det J = 0): either is a clear error.
    for r in [0.67, 0.09] {
        for a in [0.0f64, 0.4, 1.0, 2.5, -1.2] {
            let mut p = Params::preset(Scenario::Paper1);
            p.trajectory.start = [r * a.cos(), r * a.sin()];
            match simulate(&p) {
                Err(SimError::Singular { t, det, .. }) => {
                    assert_eq!(t, 0.0);
                    assert!(det.abs() < 1e-6);
                }
                Err(SimError::Unreachable { distance, .. }) => {
                    assert!((distance - r).abs() < 1e-12);
                }
                other => panic!("start at r = {r}, a = {a}: {other:?}"),
            }
        }
    }
    // Just inside the reach, but |det J| = l1 l2 |sin q2| < 1e-6: Singular, at t = 0.
    let l = Links { l1: 0.38, l2: 0.29 };
    let x = l.forward(&Trig::new(&Vector2::new(0.7, -5e-6)));
    let mut p = Params::preset(Scenario::Paper1);
    p.trajectory.start = [x[0], x[1]];
    match simulate(&p) {
        Err(e @ SimError::Singular { .. }) => {
            let SimError::Singular { t, q1, q2, det } = e else {
                unreachable!()
            };
            assert_eq!(t, 0.0);
            assert!(det.abs() < 1e-6, "{det}");
            assert!((q2 + 5e-6).abs() < 1e-7, "{q2}");
            assert!((q1 - 0.7).abs() < 1e-5, "{q1}");
        }
        other => panic!("expected Singular, got {other:?}"),
    }
}

fn expect_diverged(sets: &[(&str, &str)]) {
    let p = build_with(sets).expect("valid parameters");
    match simulate(&p) {
        Err(SimError::Diverged { t, what }) => {
            assert!(t > 0.0 && t <= p.sim.duration, "{sets:?}: t = {t}");
            assert!(!what.is_empty());
        }
        other => panic!("{sets:?}: expected Diverged, got {other:?}"),
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn tiny_impedance_mass_diverges() {
    expect_diverged(&[
        ("impedance.mass", "[1e-6, 1e-6]"),
        ("impedance.force_reference", "1"),
        ("sim.duration", "0.5"),
    ]);
}

#[wasm_bindgen_test(unsupported = test)]
fn huge_gains_diverge() {
    expect_diverged(&[
        ("scenario", "paper-3"),
        ("controller.gamma", "1e5"),
        ("controller.alpha", "1e5"),
        ("sim.duration", "0.5"),
    ]);
}

#[wasm_bindgen_test(unsupported = test)]
fn bad_json_text_gives_line_and_column() {
    let text = "{\n  \"controller\": {\n    \"gamma\": 1,,\n  }\n}\n";
    match Params::from_json(text) {
        Err(e @ ParamError::Json { .. }) => {
            let ParamError::Json { line, column, .. } = e.clone() else {
                unreachable!()
            };
            assert_eq!((line, column), (3, 16), "{e}");
            assert!(e.to_string().contains("line 3"), "{e}");
            assert_eq!(e.field(), None);
        }
        other => panic!("expected Json, got {other:?}"),
    }
    match Params::from_json("{\"sim\": {\"dt\": 1e-4}") {
        Err(ParamError::Json {
            line: 1, column, ..
        }) => assert!(column >= 20, "{column}"),
        other => panic!("expected Json for a truncated file, got {other:?}"),
    }
    assert!(matches!(
        Params::from_json(""),
        Err(ParamError::Json { .. })
    ));
}

#[wasm_bindgen_test(unsupported = test)]
fn whole_number_fields_name_the_field_value_and_range() {
    for path in ["sim.record_every", "controller.delay_ticks", "sensor.seed"] {
        let sets_rate = [("controller.rate_hz", "1000")];
        let with = |raw: &str| {
            let mut sets: Vec<(&str, &str)> = sets_rate.to_vec();
            sets.push((path, raw));
            build_with(&sets.iter().map(|(a, b)| (*a, *b)).collect::<Vec<_>>())
        };
        match with("1.5") {
            Err(ParamError::NotInteger {
                field,
                value,
                range,
            }) => {
                assert_eq!(field, path);
                assert_eq!(value, 1.5);
                assert!(range.contains(value), "{range}");
            }
            other => panic!("{path} = 1.5: expected NotInteger, got {other:?}"),
        }
        match with("-1") {
            Err(ParamError::OutOfRange { field, value, .. }) => {
                assert_eq!(field, path);
                assert_eq!(value, -1.0);
            }
            other => panic!("{path} = -1: expected OutOfRange, got {other:?}"),
        }
        // A whole number written as a float is that number.
        let p = with("2.0").unwrap_or_else(|e| panic!("{path} = 2.0: {e}"));
        assert_eq!(p.number(path), Some(2.0), "{path}");
    }
    let e = build_with(&[
        ("controller.rate_hz", "1000"),
        ("controller.delay_ticks", "0.5"),
    ])
    .unwrap_err();
    assert!(e.to_string().contains("controller.delay_ticks"), "{e}");
    assert!(e.to_string().contains("0.5"), "{e}");
}

/// docs/model.md §13: the control period must be a whole number (>= 1) of steps.
#[wasm_bindgen_test(unsupported = test)]
fn a_rate_whose_period_is_not_whole_steps_is_named() {
    for (rate, dt) in [("3000", "1e-4"), ("20000", "1e-4"), ("1000", "3e-4")] {
        match build_with(&[("controller.rate_hz", rate), ("sim.dt", dt)]) {
            Err(e @ ParamError::RateNotWholeSteps { .. }) => {
                let text = e.to_string();
                assert!(text.contains("controller.rate_hz"), "{text}");
                assert!(text.contains(rate) && text.contains("sim.dt"), "{text}");
                assert_eq!(e.field(), Some("controller.rate_hz"));
            }
            other => panic!("rate {rate} at dt {dt}: {other:?}"),
        }
    }
    for (rate, dt) in [
        ("10000", "1e-4"),
        ("1000", "1e-4"),
        ("250", "1e-4"),
        ("500", "2e-4"),
    ] {
        let p = build_with(&[("controller.rate_hz", rate), ("sim.dt", dt)])
            .unwrap_or_else(|e| panic!("rate {rate} at dt {dt}: {e}"));
        let want = (1.0 / (rate.parse::<f64>().unwrap() * dt.parse::<f64>().unwrap())).round();
        assert_eq!(p.steps_per_tick(), Some(want as u64));
    }
    expect_out_of_range(&[("controller.rate_hz", "0")], "controller.rate_hz");
    expect_out_of_range(&[("controller.rate_hz", "-1000")], "controller.rate_hz");
    assert_eq!(
        build_with(&[("controller.rate_hz", "null")])
            .unwrap()
            .steps_per_tick(),
        None
    );
}

/// Noise or a delay asked of the continuous-time loop is an error naming the field.
#[wasm_bindgen_test(unsupported = test)]
fn noise_and_delay_need_a_sampled_loop() {
    for (path, v) in [
        ("sensor.position_noise", "1e-4"),
        ("sensor.velocity_noise", "0.01"),
        ("sensor.force_noise", "0.1"),
        ("controller.delay_ticks", "1"),
    ] {
        match build_with(&[(path, v)]) {
            Err(ParamError::NeedsSampledLoop { field, value }) => {
                assert_eq!(field, path);
                assert_eq!(value, v.parse::<f64>().unwrap());
            }
            other => panic!("{path}: {other:?}"),
        }
        assert!(build_with(&[(path, v), ("controller.rate_hz", "1000")]).is_ok());
    }
    // The seed alone is harmless.
    assert!(build_with(&[("sensor.seed", "5")]).is_ok());
}

#[wasm_bindgen_test(unsupported = test)]
fn negative_noise_and_unknown_force_map_are_named() {
    for path in [
        "sensor.position_noise",
        "sensor.velocity_noise",
        "sensor.force_noise",
    ] {
        expect_out_of_range(&[("controller.rate_hz", "1000"), (path, "-0.1")], path);
    }
    expect_out_of_range(&[("push.duration", "-1")], "push.duration");
    match build_with(&[("controller.force_map", "sideways")]) {
        Err(e @ ParamError::WrongType { .. }) => {
            assert_eq!(e.field(), Some("controller.force_map"));
            let text = e.to_string();
            assert!(text.contains("sideways") && text.contains("none"), "{text}");
        }
        other => panic!("{other:?}"),
    }
    let p = build_with(&[
        ("controller.force_map", "none"),
        ("controller.model_feedforward", "false"),
    ])
    .unwrap();
    assert_eq!(
        p.controller.force_map,
        impedance_core::params::ForceMap::None
    );
    assert!(!p.controller.model_feedforward);
}

/// A mismatch deep in the tree is named to the element: in a list of events, in a pair, in an
/// optional list that is off in the preset (the URDF arm's `robot.gravity`), a map's entry; an
/// untagged choice (`controller.torque_limit`: a name, a number or a list) by its own name. The
/// paths `serde_path_to_error` gave, now found by the walk of `params/typed.rs`.
#[wasm_bindgen_test(unsupported = test)]
fn wrong_type_deep_in_the_tree_names_the_element() {
    let planar: &[(&str, &str)] = &[
        (
            r#"{"events": [{"t": 1, "path": "plant.m2", "value": 1}, {"t": "y", "path": "plant.m2", "value": 1}]}"#,
            "events[1].t",
        ),
        (
            r#"{"events": [{"t": 1, "path": "plant.m2", "value": 1, "x": 2}]}"#,
            "events[0].x",
        ),
        (r#"{"events": [1]}"#, "events[0]"),
        (
            r#"{"impedance": {"stiffness": [1, "a"]}}"#,
            "impedance.stiffness[1]",
        ),
        (
            r#"{"impedance": {"stiffness": [1, 2, 3]}}"#,
            "impedance.stiffness",
        ),
        (
            r#"{"controller": {"gamma": "a"}, "wall": {"enabled": 2}}"#,
            "controller.gamma",
        ),
    ];
    for (text, path) in planar {
        match Params::from_json(text) {
            Err(e @ ParamError::WrongType { .. }) => assert_eq!(e.field(), Some(*path), "{text}"),
            other => panic!("{text}: expected WrongType, got {other:?}"),
        }
    }
    let arm: &[(&str, serde_json::Value, &str)] = &[
        (
            "robot.gravity",
            serde_json::json!([0, 0, "a"]),
            "robot.gravity[2]",
        ),
        ("robot.gravity", serde_json::json!([0, 0]), "robot.gravity"),
        (
            "robot.lock",
            serde_json::json!({"panda_joint1": 1, "x": [2]}),
            "robot.lock.x",
        ),
        ("robot.q0", serde_json::json!([1, "a"]), "robot.q0[1]"),
        (
            "controller.torque_limit",
            serde_json::json!([1, "a"]),
            "controller.torque_limit",
        ),
    ];
    for (path, v, field) in arm {
        match ArmParams::build("panda-free", &[(path.to_string(), v.clone())]) {
            Err(e @ ParamError::WrongType { .. }) => assert_eq!(e.field(), Some(*field), "{path}"),
            other => panic!("{path} = {v}: expected WrongType, got {other:?}"),
        }
    }
    match ArmParams::build("panda-free", &[("robot.foo".into(), serde_json::json!(1))]) {
        Err(ParamError::UnknownField { path }) => assert_eq!(path, "robot.foo"),
        other => panic!("robot.foo: expected UnknownField, got {other:?}"),
    }
}
