//! The sampled loop, sensor noise and delay of docs/model.md §13 on a URDF arm (§18.8): the hold
//! converges to the continuous run as the period shrinks; the torque is held between ticks; the
//! same seed gives the same bits and another seed other bits; the law acts on the measurement of
//! `delay_ticks` ticks ago, with the noise the sensors' sigmas say.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use std::sync::{Arc, Mutex};

use impedance_core::arm::{base_width, simulate_arm, ArmLoop, ArmParams, ArmRun, ArmStepper};
use impedance_core::control::{
    Command, ControlError, Controller, Observation, Serial, SerialModel, SerialRobust,
};
use impedance_core::error::ParamError;
use wasm_bindgen_test::wasm_bindgen_test;

/// `panda-free` at `dt = 1e-4` s for `duration`.
fn base(duration: f64) -> ArmParams {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.sim.dt = 1e-4;
    p.sim.duration = duration;
    p
}

fn col(run: &ArmRun, name: &str) -> Vec<f64> {
    let c = run.columns.iter().position(|c| c == name).unwrap();
    (0..run.len()).map(|i| run.row(i)[c]).collect()
}

/// The largest distance of the tool from the continuous run's, m.
fn distance(a: &ArmRun, b: &ArmRun) -> f64 {
    let mut worst = 0.0f64;
    for axis in ["x1", "x2", "x3"] {
        for (x, y) in col(a, axis).iter().zip(col(b, axis)) {
            worst = worst.max((x - y).abs());
        }
    }
    worst
}

#[wasm_bindgen_test(unsupported = test)]
fn the_hold_converges_to_the_continuous_run_as_the_period_shrinks() {
    let p = base(0.3);
    let continuous = simulate_arm(&p, None).unwrap();
    let mut errors = Vec::new();
    for rate in [1000.0, 2000.0, 5000.0] {
        let mut s = p.clone();
        s.controller.rate_hz = Some(rate);
        let run = simulate_arm(&s, None).unwrap();
        assert_eq!(run.len(), continuous.len());
        errors.push((rate, distance(&run, &continuous)));
    }
    eprintln!("tool distance from the continuous run: {errors:?}");
    let [(_, e1), (_, e2), (_, e5)] = [errors[0], errors[1], errors[2]];
    // A zero-order hold is a first-order error in the period: halving it about halves the
    // distance, a fifth of it about a fifth (0.034, 0.017 and 0.0067 mm when last run). The
    // 1 kHz loop stays within a tenth of a millimetre of the continuous one.
    assert!(e1 > 0.0 && e1 < 1e-4, "1 kHz: {e1:e} m");
    assert!(
        e2 < 0.55 * e1 && e2 > 0.45 * e1,
        "2 kHz: {e2:e} m against {e1:e} m"
    );
    assert!(
        e5 < 0.23 * e1 && e5 > 0.17 * e1,
        "5 kHz: {e5:e} m against {e1:e} m"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn the_torque_is_held_between_ticks_and_the_seed_decides_the_bits() {
    let mut p = base(0.1);
    p.controller.rate_hz = Some(1000.0);
    p.sensor.position_noise = 1e-5;
    p.sensor.velocity_noise = 0.01;
    p.sensor.force_noise = 0.1;
    p.sensor.seed = 7;
    let a = simulate_arm(&p, None).unwrap();
    let b = simulate_arm(&p, None).unwrap();
    assert!(
        a.data
            .iter()
            .zip(&b.data)
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        "the same seed gave other bits"
    );
    p.sensor.seed = 8;
    let c = simulate_arm(&p, None).unwrap();
    assert_ne!(a.data, c.data, "another seed gave the same run");
    // The torque changes at the ticks (every 10 steps) only.
    let n = a.n;
    let width = a.columns.len();
    let tau = a.columns.iter().position(|c| c == "tau1").unwrap();
    let (mut within, mut across) = (0, 0);
    for k in 1..a.len() - 1 {
        let (prev, now) = (&a.data[(k - 1) * width..], &a.data[k * width..]);
        let same = (0..n).all(|i| prev[tau + i] == now[tau + i]);
        if k % 10 == 0 {
            across += usize::from(!same);
        } else {
            within += usize::from(!same);
        }
    }
    assert_eq!(within, 0, "the torque changed between ticks");
    assert!(across >= 95, "the torque changed at {across} of 99 ticks");
    // Realistic noise at 1 kHz leaves the arm on its circle.
    let worst = distance(&a, &simulate_arm(&base(0.1), None).unwrap());
    assert!(
        worst < 2e-4,
        "noisy 1 kHz loop is {worst:e} m from the continuous one"
    );
    assert_eq!(a.columns.len(), base_width(n) + 5 * n);
}

/// What the law saw at one call: `t`, the measured `q`, `Fe` and `T_e`.
type Seen = (f64, Vec<f64>, Vec<f64>, [f64; 3]);

/// A law that records what it observes, then runs the built-in (47).
struct Spy {
    inner: SerialRobust,
    seen: Mutex<Vec<Seen>>,
}

impl Controller<Serial> for Spy {
    fn control(&self, obs: &Observation<'_, Serial>) -> Result<Command<Serial>, ControlError> {
        if let Ok(mut s) = self.seen.lock() {
            s.push((
                obs.t,
                obs.q.as_slice().to_vec(),
                obs.fe.as_slice().to_vec(),
                obs.pose.torque,
            ));
        }
        self.inner.control(obs)
    }
}

/// The run of `p` under the spy, and what it saw at the ticks.
fn spied(p: &ArmParams) -> (Vec<Vec<f64>>, Vec<Seen>) {
    let (rows, seen, _) = spied_states(p, &[]);
    (rows, seen)
}

/// As [`spied`], with the ODE state at each step of `at` too.
fn spied_states(p: &ArmParams, at: &[u64]) -> (Vec<Vec<f64>>, Vec<Seen>, Vec<Vec<f64>>) {
    let mut lp = ArmLoop::new(p, None).unwrap();
    let q0 = lp.initial_state()[..7].to_vec();
    let spy = Arc::new(Spy {
        inner: SerialRobust::new(&p.controller, &q0, p.robot.singular_threshold),
        seen: Mutex::new(Vec::new()),
    });
    lp.set_law(spy.clone());
    let mut st = ArmStepper::from_loop(lp).unwrap();
    // Setting up checks the start once, outside the loop's ticks.
    spy.seen.lock().unwrap().clear();
    let mut rows = Vec::new();
    let steps = (p.sim.duration / p.sim.dt).round() as u64;
    let mut states = Vec::new();
    let mut k = 0;
    for &a in at.iter().chain([&steps]) {
        st.advance(a - k, impedance_core::arm::ArmExternal::None, &mut rows)
            .unwrap();
        states.push(st.state().to_vec());
        k = a;
    }
    states.pop();
    let width = rows.len() / steps as usize;
    let rows = rows.chunks(width).map(|r| r.to_vec()).collect();
    let seen = spy.seen.lock().unwrap().clone();
    (rows, seen, states)
}

#[wasm_bindgen_test(unsupported = test)]
fn the_law_acts_on_the_measurement_of_delay_ticks_ago() {
    let mut p = base(0.05);
    p.controller.rate_hz = Some(1000.0);
    p.controller.delay_ticks = 2;
    let (rows, seen) = spied(&p);
    assert_eq!(seen.len(), 50, "one call per tick");
    let mut moved = false;
    for (j, (t, q, _, _)) in seen.iter().enumerate() {
        assert!((t - j as f64 * 1e-3).abs() < 1e-12, "tick {j} at t = {t}");
        // The true q of tick j - 2 (tick 0's for the first two): the rows' q at its step.
        let at = 10 * j.saturating_sub(2);
        assert_eq!(q.as_slice(), &rows[at][1..8], "tick {j}");
        moved |= rows[at][1..8] != rows[0][1..8];
    }
    assert!(moved, "the arm did not move: the test proves nothing");
}

#[wasm_bindgen_test(unsupported = test)]
fn the_sensors_add_noise_of_the_given_deviation() {
    let mut p = base(0.4);
    p.controller.rate_hz = Some(1000.0);
    p.sensor.position_noise = 1e-4;
    p.sensor.force_noise = 0.5;
    p.sensor.torque_noise = 0.2;
    p.sensor.seed = 3;
    // A torque on the tool all along: the wrist sensor measures it with its own noise.
    let torque = [0.3, -0.2, 0.1];
    p.push.torque = torque;
    p.push.duration = 10.0;
    let (rows, seen) = spied(&p);
    let mut dq = Vec::new();
    let mut df = Vec::new();
    let mut dt = Vec::new();
    let fe = 1 + 2 * 7 + 15;
    for (j, (_, q, f, te)) in seen.iter().enumerate() {
        let row = &rows[10 * j];
        dq.extend((0..7).map(|i| q[i] - row[1 + i]));
        df.extend((0..3).map(|i| f[i] - row[fe + i]));
        dt.extend((0..3).map(|i| te[i] - torque[i]));
    }
    // The torque channels' draws are independent of the force channels' (the same tick, the
    // next three normals).
    let n = df.len() as f64;
    let corr = df.iter().zip(&dt).map(|(a, b)| a * b).sum::<f64>() / (n * 0.5 * 0.2);
    assert!(
        corr.abs() < 4.0 / n.sqrt(),
        "force and torque noise correlate: {corr}"
    );
    for (what, d, sigma) in [("q", &dq, 1e-4), ("fe", &df, 0.5), ("te", &dt, 0.2)] {
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let sd = (d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
        eprintln!("{what}: {n} draws, mean {mean:e}, deviation {sd:e} (sigma {sigma:e})");
        assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "{what}: mean {mean:e}");
        assert!((sd / sigma - 1.0).abs() < 0.1, "{what}: deviation {sd:e}");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn noise_without_a_rate_and_a_rate_off_the_steps_are_named() {
    let mut p = base(0.1);
    p.sensor.velocity_noise = 0.01;
    match p.validate() {
        Err(ParamError::NeedsSampledLoop { field, .. }) => {
            assert_eq!(field, "sensor.velocity_noise")
        }
        other => panic!("{other:?}"),
    }
    let mut p = base(0.1);
    p.controller.rate_hz = Some(3000.0);
    let e = p.validate().unwrap_err();
    assert!(e.to_string().contains("controller.rate_hz"), "{e}");
    let mut p = base(0.1);
    p.sensor.torque_noise = 0.1;
    match p.validate() {
        Err(ParamError::NeedsSampledLoop { field, value }) => {
            assert_eq!((field.as_str(), value), ("sensor.torque_noise", 0.1))
        }
        other => panic!("{other:?}"),
    }
    p.controller.rate_hz = Some(1000.0);
    p.sensor.torque_noise = -0.1;
    match p.validate() {
        Err(ParamError::OutOfRange { field, value, .. }) => {
            assert_eq!((field.as_str(), value), ("sensor.torque_noise", -0.1))
        }
        other => panic!("{other:?}"),
    }
    let mut p = base(0.1);
    p.controller.delay_ticks = 1;
    assert!(p
        .validate()
        .unwrap_err()
        .to_string()
        .contains("delay_ticks"));
}

/// `panda-free` at 1 kHz (ticks every 10 steps of 1e-4 s) with a torque push whose edges fall
/// between ticks: on from 12.34 ms for 10.3 ms, to 22.64 ms.
fn torque_between_ticks(delay: u32) -> ArmParams {
    let mut p = base(0.035);
    p.controller.rate_hz = Some(1000.0);
    p.controller.delay_ticks = delay;
    p.push.torque = [0.3, -0.4, 0.2];
    p.push.start = 0.01234;
    p.push.duration = 0.0103;
    p
}

/// The rotational filter's `y_o` (docs/model.md §18.6) driven by the held torque `T` on
/// `[on, off)`: `T/K_o` times the difference of the step responses, per axis.
fn held_filter(p: &ArmParams, on: f64, off: f64, t: f64) -> [f64; 3] {
    let imp = &p.impedance;
    std::array::from_fn(|a| {
        let (m, b, k) = (imp.rot_mass[a], imp.rot_damping[a], imp.rot_stiffness[a]);
        let s = |x: f64| {
            if x > 0.0 {
                common::step_response(m, b, k, x)
            } else {
                0.0
            }
        };
        p.push.torque[a] / k * (s(t - on) - s(t - off))
    })
}

#[wasm_bindgen_test(unsupported = test)]
fn the_measured_torque_is_held_from_tick_to_tick() {
    // docs/model.md §18.8: the wrist sensor measures T_e at the ticks, and the law and the
    // rotational filter act on that measurement until the next tick. The push starts at 12.34
    // ms: the tick at 12 ms saw none, so until the tick at 13 ms the filter stays exactly at
    // rest; it is driven by T on [13, 23) ms, the ticks that saw the push (its end at 22.64 ms
    // is seen at 23 ms), as the closed form of the held torque says.
    let p = torque_between_ticks(0);
    let n = 7;
    let (_, seen, states) = spied_states(&p, &[125, 130, 135, 228, 350]);
    for (j, (t, _, _, te)) in seen.iter().enumerate() {
        let want = if (13..23).contains(&j) {
            p.push.torque
        } else {
            [0.0; 3]
        };
        assert_eq!(*te, want, "tick {j} at t = {t}: the law saw {te:?}");
    }
    let y_o = |s: &Vec<f64>| [s[2 * n + 8], s[2 * n + 9], s[2 * n + 10]];
    assert_eq!(
        y_o(&states[0]),
        [0.0; 3],
        "12.5 ms: no tick has seen the torque"
    );
    assert_eq!(
        y_o(&states[1]),
        [0.0; 3],
        "13 ms: the tick is due, not yet taken"
    );
    for (s, t) in states[2..].iter().zip([0.0135, 0.0228, 0.035]) {
        let want = held_filter(&p, 0.013, 0.023, t);
        let got = y_o(s);
        eprintln!("t = {t}: y_o = {got:?}, the held torque's {want:?}");
        for a in 0..3 {
            assert!(
                (got[a] - want[a]).abs() < 1e-6 * want[a].abs(),
                "t = {t} s, axis {a}: y_o = {} against the held torque's {}",
                got[a],
                want[a]
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_delayed_torque_arrives_a_tick_later() {
    // With one tick of delay the law acts on the previous tick's measurement: the torque
    // first seen at 13 ms reaches the law and the filter at 14 ms, and the last at 23 ms.
    let p = torque_between_ticks(1);
    let n = 7;
    let (_, seen, states) = spied_states(&p, &[138, 350]);
    for (j, (t, _, _, te)) in seen.iter().enumerate() {
        let want = if (14..24).contains(&j) {
            p.push.torque
        } else {
            [0.0; 3]
        };
        assert_eq!(*te, want, "tick {j} at t = {t}: the law saw {te:?}");
    }
    assert_eq!(
        &states[0][2 * n + 8..],
        &[0.0; 6],
        "13.8 ms: the delayed torque is not in yet"
    );
    let want = held_filter(&p, 0.014, 0.024, 0.035);
    for a in 0..3 {
        let got = states[1][2 * n + 8 + a];
        assert!(
            (got - want[a]).abs() < 1e-6 * want[a].abs(),
            "axis {a}: y_o = {got} against the delayed held torque's {}",
            want[a]
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_law_by_value_gives_the_bits_of_the_law_in_place() {
    // The Spy calls SerialRobust's `control` (the trait's default: a fresh command filled by
    // its `control_into`); the loop's built-in law calls `control_into` on the loop's own
    // command. The two runs are the same bits (docs/model.md §18.7).
    let mut p = base(0.05);
    p.controller.rate_hz = Some(1000.0);
    p.push.torque = [0.3, -0.2, 0.1];
    p.push.duration = 1.0;
    let (spied_rows, _) = spied(&p);
    let (mut st, mut rows) = (ArmStepper::new(&p, None).unwrap(), Vec::new());
    let steps = (p.sim.duration / p.sim.dt).round() as u64;
    st.advance(steps, impedance_core::arm::ArmExternal::None, &mut rows)
        .unwrap();
    let own: Vec<u64> = rows.iter().map(|v| v.to_bits()).collect();
    let by_value: Vec<u64> = spied_rows.concat().iter().map(|v| v.to_bits()).collect();
    assert_eq!(own.len(), by_value.len());
    assert!(own == by_value, "the law by value gave other bits");
}

/// A law that hands (47) the observation it gets, but with the estimated model `model`.
struct Swapped {
    inner: SerialRobust,
    model: SerialModel,
    /// What (47) said of each swapped observation (`Err`: its error's `Debug`).
    answers: Mutex<Vec<Result<(), String>>>,
}

impl Controller<Serial> for Swapped {
    fn control(&self, obs: &Observation<'_, Serial>) -> Result<Command<Serial>, ControlError> {
        let swapped = Observation {
            model: &self.model,
            ..obs.clone()
        };
        let r = self.inner.control(&swapped);
        if let Ok(mut a) = self.answers.lock() {
            a.push(r.map(|_| ()).map_err(|e| format!("{e:?}")));
        }
        self.inner.control(obs)
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn forty_seven_refuses_an_estimated_model_of_the_wrong_size() {
    // A law from outside may hand (47) a model of its own: one whose p^ is not 10 n long is an
    // error that names the arm's joints, not a panic.
    let p = ArmParams::preset("panda-free").unwrap();
    let mut lp = ArmLoop::new(&p, None).unwrap();
    let q0 = lp.initial_state()[..7].to_vec();
    let model = Arc::new(lp.model().clone());
    let p_hat = lp.p_hat().to_vec();
    let law = Arc::new(Swapped {
        inner: SerialRobust::new(&p.controller, &q0, p.robot.singular_threshold),
        model: SerialModel::new(model, &p_hat[..60]),
        answers: Mutex::new(Vec::new()),
    });
    lp.set_law(law.clone());
    let mut st = ArmStepper::from_loop(lp).unwrap();
    let mut rows = Vec::new();
    st.advance(3, impedance_core::arm::ArmExternal::None, &mut rows)
        .unwrap();
    let answers = law.answers.lock().unwrap().clone();
    assert!(!answers.is_empty());
    for a in answers {
        let e = a.unwrap_err();
        assert!(e.starts_with("Failed("), "{e}");
        assert!(e.contains("do not have the arm's 7 joints"), "{e}");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn without_rho_the_robust_term_is_exactly_zero() {
    // (39)'s u = rho^2 W W^T S_q / (...): with rho = 0 it is +0 at every sample, so the terms'
    // CSV shows 0, never -0.
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.controller.rho = 0.0;
    p.sim.duration = 0.5;
    let run = simulate_arm(&p, None).unwrap();
    let mut s_seen = 0.0f64;
    for i in 0..run.len() {
        let r = run.row(i);
        for j in 1..=run.n {
            let u = r[run.col(&format!("u{j}")).unwrap()];
            assert_eq!(u.to_bits(), 0, "row {i}: u{j} = {u}");
            s_seen = s_seen.max(r[run.col(&format!("s{j}")).unwrap()].abs());
        }
    }
    assert!(s_seen > 1e-6, "S_q is not zero along the run: {s_seen}");
}

#[wasm_bindgen_test(unsupported = test)]
fn forty_seven_at_rest_on_its_target_with_no_boundary_layer_is_finite() {
    // At rest on a held target with the posture at the start, S_q = 0 exactly; with lambda = 0,
    // u_r's denominator eta |S_q| + lambda e^(-beta t) is 0 and u_r must be 0, not 0 / 0.
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.trajectory.amplitude = [0.0; 3];
    p.controller.lambda = 0.0;
    p.sim.duration = 0.01;
    let run = simulate_arm(&p, None).unwrap();
    let r = run.row(0);
    for j in 1..=run.n {
        let s = r[run.col(&format!("s{j}")).unwrap()];
        assert_eq!(s, 0.0, "S_q{j} at the start");
        let ur = r[run.col(&format!("ur{j}")).unwrap()];
        assert_eq!(ur.to_bits(), 0, "u_r{j} = {ur}");
        assert!(r[run.col(&format!("tau{j}")).unwrap()].is_finite());
    }
}
