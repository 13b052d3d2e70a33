//! The real robot's loop (docs/model.md §§13 and 14): the sampled controller with its
//! zero-order hold, the sensors' noise and the delay, the push, and the stepper.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use std::sync::{Arc, Mutex};

use impedance_core::control::{Command, ControlError, Controller, Law, Observation, Planar};
use impedance_core::environment::External;
use impedance_core::noise::SplitMix64;
use impedance_core::sim::{ClosedLoop, State};
use impedance_core::{simulate, Params, Run, Sample, Scenario, SimError, Stepper};
use wasm_bindgen_test::wasm_bindgen_test;

fn short(s: Scenario, duration: f64) -> Params {
    let mut p = Params::preset(s);
    p.sim.duration = duration;
    p
}

fn max_gap(a: &Run, b: &Run) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(x, y)| (x.x[0] - y.x[0]).abs().max((x.x[1] - y.x[1]).abs()))
        .fold(0.0, f64::max)
}

/// A controller ticking at every step (rate = 1/dt) differs from the continuous loop only by
/// the hold: the torque is held over the step instead of being re-evaluated at each RK4 stage,
/// a first-order error. So the gap is small and halves when dt halves.
#[wasm_bindgen_test(unsupported = test)]
fn ticking_every_step_differs_from_continuous_by_a_first_order_hold() {
    let mut gaps = Vec::new();
    for dt in [2e-4, 1e-4] {
        let mut p = short(Scenario::Paper1, 0.3);
        p.sim.dt = dt;
        p.sim.record_every = (1e-3 / dt).round() as u32;
        let continuous = simulate(&p).unwrap();
        p.controller.rate_hz = Some(1.0 / dt);
        let sampled = simulate(&p).unwrap();
        let gap = max_gap(&continuous, &sampled);
        assert!(gap > 0.0, "dt {dt}: the hold must change the run");
        assert!(gap < 1e-3, "dt {dt}: gap {gap} m");
        gaps.push(gap);
    }
    let ratio = gaps[0] / gaps[1];
    assert!(
        (1.8..2.2).contains(&ratio),
        "gap ratio {ratio} (gaps {gaps:?})"
    );
}

/// Zero noise is no noise, whatever the seed; the same seed gives the same run; another seed
/// another run.
#[wasm_bindgen_test(unsupported = test)]
fn seeds_and_zero_noise() {
    let mut p = short(Scenario::Paper3, 0.2);
    p.controller.rate_hz = Some(1000.0);
    let quiet = simulate(&p).unwrap();
    p.sensor.seed = 12345;
    assert!(
        simulate(&p).unwrap().samples == quiet.samples,
        "zero noise must not depend on the seed"
    );
    p.sensor.position_noise = 1e-4;
    p.sensor.velocity_noise = 1e-2;
    p.sensor.force_noise = 0.1;
    let noisy = simulate(&p).unwrap().samples;
    assert!(noisy != quiet.samples);
    assert!(
        simulate(&p).unwrap().samples == noisy,
        "same seed, same bits"
    );
    p.sensor.seed = 12346;
    assert!(simulate(&p).unwrap().samples != noisy);
}

/// At every tick six normals are drawn in the order q1, q2, qd1, qd2, fe1, fe2 (all six whatever
/// the sigmas), and the controller acts on `truth + sigma z`: checked against the controller
/// evaluated by hand on those measurements, bit for bit, over the first ticks.
#[wasm_bindgen_test(unsupported = test)]
fn each_tick_measures_with_six_fresh_normals_in_order() {
    let mut p = short(Scenario::Paper1, 0.01);
    p.controller.rate_hz = Some(1000.0);
    p.sensor.position_noise = 1e-3;
    p.sensor.velocity_noise = 0.0; // drawn anyway
    p.sensor.force_noise = 0.5;
    p.sensor.seed = 99;
    p.push.force = [1.0, -2.0];
    p.push.duration = 1.0;
    let lp = ClosedLoop::new(&p);
    let mut rng = SplitMix64::new(99);
    let mut stepper = Stepper::new(&p).unwrap();
    for tick in 0..5 {
        let s = *stepper.state();
        let got = stepper.sample_now(External::None).unwrap();
        let z: Vec<f64> = (0..6).map(|_| rng.normal()).collect();
        let tt = lp.time_terms(stepper.time());
        let q_m = [s.q[0] + 1e-3 * z[0], s.q[1] + 1e-3 * z[1]];
        let qd_m = [s.qd[0] + 0.0 * z[2], s.qd[1] + 0.0 * z[3]];
        let fe_m = [got.fe[0] + 0.5 * z[4], got.fe[1] + 0.5 * z[5]];
        assert_eq!(got.fe, [1.0, -2.0], "the sensor feels the push");
        let want = lp.control_at_tick(&tt, &s, q_m, qd_m, fe_m).unwrap();
        assert_eq!(got.tau, <[f64; 2]>::from(want.out.tau), "tick {tick}");
        assert_eq!(got.s, <[f64; 2]>::from(want.out.s_q), "tick {tick}");
        stepper.advance(10, External::None, |_| {}).unwrap();
    }
}

/// With `delay_ticks = d` the controller acts on the measurement of tick `k - d` (tick 0's while
/// `k < d`), with its own exact filter state and time of tick `k`.
#[wasm_bindgen_test(unsupported = test)]
fn the_controller_acts_on_the_measurement_of_d_ticks_ago() {
    for d in [1usize, 3] {
        let mut p = short(Scenario::Paper3, 0.05);
        p.controller.rate_hz = Some(2000.0);
        p.controller.delay_ticks = d as u32;
        let lp = ClosedLoop::new(&p);
        let mut stepper = Stepper::new(&p).unwrap();
        let mut seen: Vec<(State, Sample)> = Vec::new();
        for tick in 0..12 {
            let s = *stepper.state();
            let got = stepper.sample_now(External::None).unwrap();
            seen.push((s, got));
            let (old_s, old) = seen[tick.max(d) - d];
            let tt = lp.time_terms(stepper.time());
            let want = lp
                .control_at_tick(&tt, &s, old_s.q.into(), old_s.qd.into(), old.fe)
                .unwrap();
            assert_eq!(
                got.tau,
                <[f64; 2]>::from(want.out.tau),
                "d {d}, tick {tick}"
            );
            stepper.advance(5, External::None, |_| {}).unwrap();
        }
    }
}

/// Between ticks the torque is held: every recorded torque of a tick's steps is that tick's.
#[wasm_bindgen_test(unsupported = test)]
fn torque_is_held_between_ticks() {
    let mut p = short(Scenario::Paper3, 0.1);
    p.controller.rate_hz = Some(500.0);
    p.sim.record_every = 1;
    let run = simulate(&p).unwrap();
    for chunk in run.samples.chunks(20) {
        assert!(chunk
            .iter()
            .all(|s| s.tau == chunk[0].tau && s.s == chunk[0].s));
    }
    // ... while the true position moves within a tick.
    assert_ne!(run.samples[1].x, run.samples[0].x);
    assert_ne!(run.samples[20].tau, run.samples[0].tau);
}

/// The paper's gains at lower rates: a rate too low diverges, and the error says what and when.
#[wasm_bindgen_test(unsupported = test)]
fn too_low_a_rate_diverges_with_what_and_when() {
    let mut p = short(Scenario::Paper3, 0.5);
    p.controller.rate_hz = Some(100.0);
    match simulate(&p) {
        Err(SimError::Diverged { t, what }) => {
            assert!(t > 0.0 && t < 0.5, "{t}");
            assert!(!what.is_empty());
        }
        other => panic!(
            "expected a divergence, got {:?}",
            other.map(|r| r.samples.len())
        ),
    }
}

/// The push adds to Fe: the sensor and the plant feel it exactly in [start, start + duration).
#[wasm_bindgen_test(unsupported = test)]
fn the_push_adds_to_the_environment_force() {
    let mut p = short(Scenario::Paper1, 3.0);
    p.trajectory.amplitude = [0.0, 0.0];
    p.trajectory.start = p.trajectory.center;
    p.push.force = [4.0, 0.0];
    p.push.start = 0.3;
    p.push.duration = 2.0;
    let run = simulate(&p).unwrap();
    for s in &run.samples {
        let on = s.t >= 0.3 && s.t < 2.3;
        assert_eq!(
            s.fe,
            if on { [4.0, 0.0] } else { [0.0, 0.0] },
            "t = {}",
            s.t
        );
    }
    // Fe is the force the arm exerts: +4 N along x presses the arm towards -x, by F / Kd = 4 cm
    // at rest under the desired Kd = 100 N/m; with Bd = 60 N s/m the slow pole is at
    // -1.72 rad/s, so 2 s of push reach 97 % of it.
    let at = |t: f64| run.samples.iter().find(|s| s.t >= t).unwrap();
    let cx = p.trajectory.center[0];
    let dx = at(2.29).x[0] - cx;
    assert!(dx < -0.036 && dx > -0.041, "{dx}");
    let back = at(2.99).x[0] - cx;
    assert!(
        back.abs() < (dx / 2.0).abs(),
        "springs back: {back} after {dx}"
    );
    // Against the wall the push and the wall add; the wall's part stays one-sided.
    let mut w = short(Scenario::Paper3, 0.6);
    w.push.force = [0.0, 3.0];
    w.push.start = 0.2;
    w.push.duration = 1.0;
    let run = simulate(&w).unwrap();
    let late = run.samples.last().unwrap();
    assert_eq!(late.fe[1], 3.0);
    assert!(late.fe[0] > 0.5, "{:?}", late.fe);
}

/// Without a push the stepper, advanced in chunks of any size, gives `simulate`'s bits, in both
/// loops; a constant external force equals the same push.
#[wasm_bindgen_test(unsupported = test)]
fn the_stepper_gives_simulates_bits() {
    let mut noisy = short(Scenario::Paper4, 0.3);
    noisy.controller.rate_hz = Some(1000.0);
    noisy.controller.delay_ticks = 1;
    noisy.sensor.position_noise = 1e-4;
    noisy.sensor.force_noise = 0.1;
    for p in [short(Scenario::Paper3, 0.3), noisy] {
        let want = simulate(&p).unwrap();
        let mut st = Stepper::new(&p).unwrap();
        let mut got = Vec::new();
        let mut left = p.steps();
        for chunk in [1u64, 7, 333, 10, 1].into_iter().cycle() {
            let n = chunk.min(left);
            st.advance(n, External::None, |s| got.push(s)).unwrap();
            left -= n;
            if left == 0 {
                break;
            }
        }
        got.push(st.sample_now(External::None).unwrap());
        assert_eq!(got, want.samples);
    }
    let mut p = short(Scenario::Paper1, 0.2);
    p.push.force = [2.0, -1.0];
    p.push.duration = 10.0;
    let want = simulate(&p).unwrap();
    p.push = Default::default();
    let mut st = Stepper::new(&p).unwrap();
    let mut got = Vec::new();
    st.advance(p.steps(), External::Force([2.0, -1.0]), |s| got.push(s))
        .unwrap();
    assert_eq!(got[..], want.samples[..want.samples.len() - 1]);
}

/// The hands-on mode's pull: a spring from a hand to the end effector moves the arm toward the
/// hand, less so under a stiffer desired impedance set mid-run, and the arm springs back.
#[wasm_bindgen_test(unsupported = test)]
fn a_spring_pull_yields_like_the_impedance_and_springs_back() {
    let mut p = short(Scenario::Paper1, 10.0);
    p.trajectory.amplitude = [0.0, 0.0];
    p.trajectory.start = p.trajectory.center;
    let c = p.trajectory.center;
    let hand = External::Spring {
        anchor: [c[0] + 0.1, c[1]],
        stiffness: 100.0,
        damping: 2.0,
    };
    let displacement = |stiffness: f64| {
        let mut q = p.clone();
        let mut st = Stepper::new(&q).unwrap();
        st.advance(2000, External::None, |_| {}).unwrap();
        q.impedance.stiffness = [stiffness; 2];
        st.set_params(&q).unwrap();
        st.advance(15_000, hand, |_| {}).unwrap();
        let pulled = st.sample_now(hand).unwrap().x[0] - c[0];
        st.advance(30_000, External::None, |_| {}).unwrap();
        let back = st.sample_now(External::None).unwrap().x[0] - c[0];
        (pulled, back)
    };
    let (soft, soft_back) = displacement(100.0);
    let (stiff, stiff_back) = displacement(400.0);
    // In equilibrium the hand's spring and the desired stiffness share the 10 cm:
    // x = 0.1 k_h / (k_h + Kd). After 1.5 s the transient of Md s^2 + (Bd + b_h) s + Kd + k_h
    // is left with its slow pole: e^(-3.4 t) for Kd = 100 (0.6 % of x), e^(-9.5 t) for 400.
    assert!((soft - 0.05).abs() < 0.015 * 0.05, "soft {soft}");
    assert!((stiff - 0.02).abs() < 0.002 * 0.02, "stiff {stiff}");
    // Back without the hand, 3 s later: Md s^2 + Bd s + Kd's slow pole, e^(-1.7 t) for
    // Kd = 100 (a fraction 0.006 of the pull left), e^(-7.6 t) for 400.
    assert!(soft_back.abs() < 0.01 * soft, "back {soft_back}");
    assert!(stiff_back.abs() < 0.001 * stiff, "back {stiff_back}");
}

/// New parameters at a tick boundary with nothing changed leave the run as it was.
#[wasm_bindgen_test(unsupported = test)]
fn set_params_with_the_same_parameters_changes_nothing() {
    let mut p = short(Scenario::Paper2, 0.2);
    for rate in [None, Some(1000.0)] {
        p.controller.rate_hz = rate;
        let want = simulate(&p).unwrap();
        let mut st = Stepper::new(&p).unwrap();
        let mut got = Vec::new();
        st.advance(700, External::None, |s| got.push(s)).unwrap();
        st.set_params(&p).unwrap();
        st.advance(p.steps() - 700, External::None, |s| got.push(s))
            .unwrap();
        got.push(st.sample_now(External::None).unwrap());
        assert_eq!(got, want.samples, "rate {rate:?}");
    }
    // A bad change is refused and the loop goes on with the old parameters.
    let mut st = Stepper::new(&p).unwrap();
    let mut bad = p.clone();
    bad.controller.gamma = -1.0;
    assert!(st.set_params(&bad).is_err());
    assert_eq!(st.params(), &p);
    st.advance(10, External::None, |_| {}).unwrap();
}

/// A diverged stepper stays stopped with its error.
#[wasm_bindgen_test(unsupported = test)]
fn a_diverged_stepper_stays_stopped() {
    let mut p = short(Scenario::Paper3, 1.0);
    p.controller.rate_hz = Some(250.0);
    let mut st = Stepper::new(&p).unwrap();
    let e = st.advance(10_000, External::None, |_| {}).unwrap_err();
    assert!(matches!(e, SimError::Diverged { .. }), "{e}");
    assert_eq!(st.failure(), Some(&e));
    assert_eq!(st.advance(1, External::None, |_| {}).unwrap_err(), e);
    assert_eq!(st.sample_now(External::None).unwrap_err(), e);
}

/// The linear model of the sampled loop: its 2 x 2 case against the closed form, a perfect model
/// has inertia ratio 1, and its verdict agrees with the simulation on the paper's Sim 3.
#[wasm_bindgen_test(unsupported = test)]
fn the_linear_model_of_the_sampled_loop() {
    use impedance_core::sampling::{inertia_ratio, predicted_radius, spectral_radius};
    let (lambda, alpha, gamma, h): (f64, f64, f64, f64) = (1.7, 250.0, 100.0, 2e-3);
    let (kp, kd) = (lambda * alpha * gamma, lambda * (alpha + gamma));
    let (a, b, c, d) = (
        1.0 - 0.5 * h * h * kp,
        h - 0.5 * h * h * kd,
        -h * kp,
        1.0 - h * kd,
    );
    let (tr, det) = (a + d, a * d - b * c);
    let disc = tr * tr - 4.0 * det;
    let want = if disc < 0.0 {
        det.sqrt()
    } else {
        ((tr.abs() + disc.sqrt()) / 2.0).abs()
    };
    let got = spectral_radius(lambda, alpha, gamma, h, 0);
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    let mut p = Params::preset(Scenario::Paper3);
    let mut same = p.clone();
    same.estimate.l1 = p.plant.l1;
    same.estimate.l2 = p.plant.l2;
    same.estimate.m1 = p.plant.m1;
    same.estimate.m2 = p.plant.m2;
    for l in inertia_ratio(&same, [1.0, -1.2]) {
        assert!((l - 1.0).abs() < 1e-12, "{l}");
    }
    assert_eq!(predicted_radius(&p), None, "continuous");
    p.sim.duration = 0.6;
    for (rate, delay) in [
        (1000.0, 0),
        (500.0, 0),
        (250.0, 0),
        (1000.0, 1),
        (1000.0, 2),
    ] {
        p.controller.rate_hz = Some(rate);
        p.controller.delay_ticks = delay;
        let radius = predicted_radius(&p).unwrap();
        let diverged = matches!(simulate(&p), Err(SimError::Diverged { .. }));
        assert_eq!(
            radius > 1.0,
            diverged,
            "{rate} Hz, {delay} ticks: radius {radius}, diverged {diverged}"
        );
    }
}

/// A sampled loop switched on mid-run ticks at once and then every `steps_per_tick` steps
/// counted from that step (docs/model.md §13), not from the start of the run: the torque is
/// held between ticks and changes only at them.
#[wasm_bindgen_test(unsupported = test)]
fn a_clock_restarted_mid_run_ticks_from_the_restart() {
    let mut p = short(Scenario::Paper1, 0.1);
    p.sim.record_every = 1;
    let mut st = Stepper::new(&p).unwrap();
    st.advance(3, External::None, |_| {}).unwrap();
    p.controller.rate_hz = Some(1.0 / (10.0 * p.sim.dt));
    assert_eq!(p.steps_per_tick(), Some(10));
    st.set_params(&p).unwrap();
    let mut taus = Vec::new();
    st.advance(30, External::None, |s| taus.push(s.tau))
        .unwrap();
    assert_eq!(taus.len(), 30, "one sample per step");
    // taus[i] is the torque at step 3 + i; the ticks are at steps 3, 13, 23.
    let changes: Vec<u64> = (1..taus.len())
        .filter(|&i| taus[i] != taus[i - 1])
        .map(|i| 3 + i as u64)
        .collect();
    assert_eq!(
        changes,
        vec![13, 23],
        "the held torque changes only at the ticks"
    );
}

/// `set_params` restarts the tick clock even when the rate is unchanged: the new controller acts
/// at once, then every `steps_per_tick` steps from there (docs/model.md §13).
#[wasm_bindgen_test(unsupported = test)]
fn set_params_at_the_same_rate_ticks_at_once() {
    let mut p = short(Scenario::Paper1, 0.1);
    p.sim.record_every = 1;
    p.controller.rate_hz = Some(1.0 / (10.0 * p.sim.dt));
    let mut st = Stepper::new(&p).unwrap();
    st.advance(3, External::None, |_| {}).unwrap();
    p.controller.gamma *= 2.0;
    st.set_params(&p).unwrap();
    let mut taus = Vec::new();
    st.advance(30, External::None, |s| taus.push(s.tau))
        .unwrap();
    // taus[i] is the torque at step 3 + i: the ticks are at 3 (the restart), 13 and 23, not at
    // the old clock's 10, 20 and 30.
    let changes: Vec<u64> = (1..taus.len())
        .filter(|&i| taus[i] != taus[i - 1])
        .map(|i| 3 + i as u64)
        .collect();
    assert_eq!(changes, vec![13, 23], "the restarted clock's ticks");
}

/// The loop's clock across a new step size (docs/model.md §8): after `set_params` changes `dt`
/// from `h1` to `h2` at time `t_c`, the step count goes on, `time()` is `t_c + j h2`, and the law
/// is evaluated only at RK4's stage times from there: `t_c + m h2 / 2` for `m = 0..=2j`, each
/// of them.
#[wasm_bindgen_test(unsupported = test)]
fn a_new_dt_mid_run_moves_the_clock_on_from_the_change() {
    struct Times(Mutex<Vec<f64>>);
    impl Controller<Planar> for Times {
        fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
            if let Ok(mut t) = self.0.lock() {
                t.push(o.t);
            }
            Ok(Command::torque(o.g_hat()))
        }
    }
    let (h1, h2) = (1e-3, 4e-4);
    let mut p = short(Scenario::Paper1, 1.0);
    p.sim.dt = h1;
    let law = Arc::new(Times(Mutex::new(Vec::new())));
    let mut st = Stepper::with_law(&p, Law::Custom(law.clone())).unwrap();
    st.advance(10, External::None, |_| {}).unwrap();
    assert_eq!(st.steps(), 10);
    let t_c = st.time();
    assert!((t_c - 10.0 * h1).abs() < 1e-15, "t_c = {t_c}");
    p.sim.dt = h2;
    st.set_params(&p).unwrap();
    law.0.lock().unwrap().clear();
    st.advance(5, External::None, |_| {}).unwrap();
    assert_eq!(st.steps(), 15);
    assert!(
        (st.time() - (t_c + 5.0 * h2)).abs() < 1e-15,
        "t = {}",
        st.time()
    );
    let times = law.0.lock().unwrap().clone();
    let mut seen = [false; 11];
    for t in &times {
        let m = (t - t_c) / (h2 / 2.0);
        let k = m.round();
        assert!(
            (m - k).abs() < 1e-9 && (0.0..=10.0).contains(&k),
            "a law evaluated at t = {t}: {m} half steps after the change"
        );
        seen[k as usize] = true;
    }
    assert!(seen.iter().all(|&s| s), "stage times seen: {seen:?}");
}

/// The loop's initial state (docs/model.md §8): the start's inverse kinematics at rest, the
/// filter's offset zero, and `phi^ = phi0` as set (the adaptive law's initial estimate).
#[wasm_bindgen_test(unsupported = test)]
fn the_initial_state_is_the_start_at_rest_with_phi0() {
    let mut p = Params::preset(Scenario::Paper4);
    p.controller.phi0 = [2.5, 0.75];
    let lp = ClosedLoop::new(&p);
    let s0 = lp.initial_state().unwrap();
    assert_eq!(s0.phi, nalgebra::Vector2::new(2.5, 0.75));
    assert_eq!(s0.qd, nalgebra::Vector2::zeros());
    assert_eq!(s0.y, nalgebra::Vector2::zeros());
    assert_eq!(s0.ydot, nalgebra::Vector2::zeros());
    let links = impedance_core::kinematics::Links {
        l1: p.plant.l1,
        l2: p.plant.l2,
    };
    let x0 = links.forward(&impedance_core::kinematics::Trig::new(&s0.q));
    let start = p.trajectory.start;
    assert!(
        (x0[0] - start[0]).abs() < 1e-12 && (x0[1] - start[1]).abs() < 1e-12,
        "X(q0) = {x0:?}, start {start:?}"
    );
}
