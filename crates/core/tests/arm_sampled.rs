//! The sampled loop, sensor noise and delay of docs/model.md §13 on a URDF arm (§18.8): the hold
//! converges to the continuous run as the period shrinks; the torque is held between ticks; the
//! same seed gives the same bits and another seed other bits; the law acts on the measurement of
//! `delay_ticks` ticks ago, with the noise the sensors' sigmas say.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use std::sync::{Arc, Mutex};

use impedance_core::arm::{base_width, simulate_arm, ArmLoop, ArmParams, ArmRun, ArmStepper};
use impedance_core::control::{
    Command, ControlError, Controller, Observation, Serial, SerialRobust,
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

/// What the law saw at one call: `t`, the measured `q` and `Fe`.
type Seen = (f64, Vec<f64>, Vec<f64>);

/// A law that records what it observes, then runs the built-in (47).
struct Spy {
    inner: SerialRobust,
    seen: Mutex<Vec<Seen>>,
}

impl Controller<Serial> for Spy {
    fn control(&self, obs: &Observation<'_, Serial>) -> Result<Command<Serial>, ControlError> {
        if let Ok(mut s) = self.seen.lock() {
            s.push((obs.t, obs.q.as_slice().to_vec(), obs.fe.as_slice().to_vec()));
        }
        self.inner.control(obs)
    }
}

/// The run of `p` under the spy, and what it saw at the ticks.
fn spied(p: &ArmParams) -> (Vec<Vec<f64>>, Vec<Seen>) {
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
    st.advance(steps, impedance_core::arm::ArmExternal::None, &mut rows)
        .unwrap();
    let width = rows.len() / steps as usize;
    let rows = rows.chunks(width).map(|r| r.to_vec()).collect();
    let seen = spy.seen.lock().unwrap().clone();
    (rows, seen)
}

#[wasm_bindgen_test(unsupported = test)]
fn the_law_acts_on_the_measurement_of_delay_ticks_ago() {
    let mut p = base(0.05);
    p.controller.rate_hz = Some(1000.0);
    p.controller.delay_ticks = 2;
    let (rows, seen) = spied(&p);
    assert_eq!(seen.len(), 50, "one call per tick");
    let mut moved = false;
    for (j, (t, q, _)) in seen.iter().enumerate() {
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
    p.sensor.seed = 3;
    let (rows, seen) = spied(&p);
    let mut dq = Vec::new();
    let mut df = Vec::new();
    let fe = 1 + 2 * 7 + 15;
    for (j, (_, q, f)) in seen.iter().enumerate() {
        let row = &rows[10 * j];
        dq.extend((0..7).map(|i| q[i] - row[1 + i]));
        df.extend((0..3).map(|i| f[i] - row[fe + i]));
    }
    for (what, d, sigma) in [("q", &dq, 1e-4), ("fe", &df, 0.5)] {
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
    p.controller.delay_ticks = 1;
    assert!(p
        .validate()
        .unwrap_err()
        .to_string()
        .contains("delay_ticks"));
}
