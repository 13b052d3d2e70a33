//! Second-order responses (docs/model.md §§4, 12, 13): the step response of a column on samples
//! with known answers (an exponential, a damped oscillation of known overshoot, a ramp, no
//! step); the damping ratio; the desired impedance's response to a push, which is the filter's
//! `X~d` of the paper's scheme, and whose overshoot is the textbook `exp(-pi zeta / sqrt(1 -
//! zeta^2))`; the hold's rule `mu_max (alpha + gamma) T` against the runs.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use impedance_core::record::Column;
use impedance_core::response::{
    damping_ratio, force_response, push_response, step_response, DampingRatios,
};
use impedance_core::sampling::{hold_gain, inertia_overestimate};
use impedance_core::{simulate, Params, Run, Sample, Scenario};
use wasm_bindgen_test::wasm_bindgen_test;

/// A run whose `x1` is `f(t)` at every millisecond of `[0, T]`.
fn synthetic(duration: f64, f: impl Fn(f64) -> f64) -> Run {
    let samples = (0..=(duration * 1000.0).round() as usize)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let mut s = Sample::from_row(&[0.0; 21]).unwrap();
            s.t = t;
            s.x[0] = f(t);
            s
        })
        .collect();
    Run {
        params: Params::default(),
        samples,
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn step_responses_with_known_answers() {
    // A first-order step 1 - exp(-t / 0.1) from 0 to 2: no overshoot, within 2 % after
    // -0.1 ln(0.02) = 0.391 s (the final value is the window's last, 1 - e^-20).
    let exp = step_response(
        &synthetic(2.0, |t| 2.0 * (1.0 - (-t / 0.1).exp())),
        Column::X1,
        0.0,
        2.0,
        0.02,
    )
    .unwrap();
    assert_eq!(exp.overshoot_pct, 0.0);
    assert!((exp.settle_s - 0.392).abs() <= 1e-3, "{exp:?}");
    // A damped oscillation of zeta = 0.3, w_n = 10: overshoot exp(-pi zeta / sqrt(1 - zeta^2)).
    let (z, w) = (0.3f64, 10.0f64);
    let wd = w * (1.0 - z * z).sqrt();
    let x = |t: f64| 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
    let osc = step_response(&synthetic(5.0, x), Column::X1, 0.0, 5.0, 0.02).unwrap();
    let want = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    assert!(
        (osc.overshoot_pct - want).abs() < 0.05,
        "{} against {want}",
        osc.overshoot_pct
    );
    // The 2 % envelope exp(-zeta w t) < 0.02 / ... bounds the settling time from above.
    assert!(
        osc.settle_s > 0.8 && osc.settle_s < -(0.02f64).ln() / (z * w) + 0.01,
        "{osc:?}"
    );
    // A step down has the same overshoot as a step up.
    let down = step_response(&synthetic(5.0, |t| -x(t)), Column::X1, 0.0, 5.0, 0.02).unwrap();
    assert_eq!(down.overshoot_pct, osc.overshoot_pct);
    // A window that starts later, a ramp that settles only at its last sample, no step.
    let late = step_response(&synthetic(5.0, x), Column::X1, 1.0, 5.0, 0.02).unwrap();
    assert_eq!(late.initial, x(1.0));
    let ramp = step_response(&synthetic(1.0, |t| t), Column::X1, 0.0, 1.0, 0.02).unwrap();
    assert!((ramp.settle_s - 0.981).abs() < 1e-9, "{ramp:?}");
    assert_eq!(
        step_response(&synthetic(1.0, |_| 3.0), Column::X1, 0.0, 1.0, 0.02),
        None
    );
    assert_eq!(
        step_response(&synthetic(1.0, |t| t), Column::X1, 2.0, 3.0, 0.02),
        None
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn damping_ratios() {
    assert_eq!(damping_ratio(1.0, 60.0, 100.0), Some(3.0));
    assert_eq!(damping_ratio(1.0, 20.0, 100.0), Some(1.0));
    assert_eq!(damping_ratio(1.0, 60.0, 0.0), None);
    let z = DampingRatios::of(&Params::preset(Scenario::Paper3));
    assert_eq!(z.free, [Some(3.0), Some(3.0)]);
    assert!((z.contact.unwrap() - 60.0 / (2.0 * 1100f64.sqrt())).abs() < 1e-15);
    assert_eq!(
        DampingRatios::of(&Params::preset(Scenario::Paper1)).contact,
        None
    );
}

fn held_push(damping: f64) -> Params {
    let mut p = Params::preset(Scenario::Paper1);
    p.trajectory.amplitude = [0.0; 2];
    p.trajectory.start = p.trajectory.center;
    p.push.force = [3.0, 0.0];
    p.push.start = 0.5;
    p.push.duration = 2.5;
    p.sim.duration = 3.0;
    p.impedance.damping = [damping; 2];
    p
}

/// In free space the paper's filter is driven by the push alone, so the desired impedance's
/// response is its `X~d`; the achieved `X` follows it; its overshoot is the textbook one.
#[wasm_bindgen_test(unsupported = test)]
fn the_desired_response_to_a_push() {
    for bd in [60.0, 6.0] {
        let run = simulate(&held_push(bd)).unwrap();
        let ideal = push_response(&run);
        assert_eq!(ideal.len(), run.samples.len());
        for (s, x) in run.samples.iter().zip(&ideal) {
            assert!(
                (s.xt[0] - x[0]).abs() < 1e-12 && (s.xt[1] - x[1]).abs() < 1e-12,
                "t = {}",
                s.t
            );
            assert!(
                (s.x[0] - x[0]).abs() < 2e-4,
                "t = {}: X1 {} against {}",
                s.t,
                s.x[0],
                x[0]
            );
        }
        let step = step_response(&run, Column::Xt1, 0.5, 3.0, 0.02).unwrap();
        // 3 N against Kd = 100 N/m: 30 mm (the slow mode of zeta = 3 has 1.5 % left at 3 s).
        assert!(
            (step.final_value - (0.284 - 3.0 / 100.0)).abs() < 6e-4,
            "{step:?}"
        );
        let zeta = bd / 20.0;
        let want = if zeta < 1.0 {
            100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
        } else {
            0.0
        };
        assert!(
            (step.overshoot_pct - want).abs() < 0.5,
            "Bd = {bd}: {step:?} against {want} %"
        );
    }
    // The classical controller has no filter: X~d = Xd, but the desired response still moves.
    let mut p = held_push(60.0);
    p.controller.kind = impedance_core::params::ControllerKind::Classical;
    let run = simulate(&p).unwrap();
    let ideal = push_response(&run);
    assert!(run.samples.iter().all(|s| s.xt == s.xd));
    assert!(ideal.iter().any(|x| x[0] < 0.27));
}

/// The closed-form step response of `M y'' + B y' + K y = F` from rest, m, `tau` s after the
/// step (docs/model.md §4), for an underdamped, a critically damped and an overdamped axis.
fn step_closed_form(m: f64, b: f64, k: f64, f: f64, tau: f64) -> f64 {
    let w = (k / m).sqrt();
    let z = b / (2.0 * (m * k).sqrt());
    let shape = if (z - 1.0).abs() < 1e-12 {
        (1.0 + w * tau) * (-w * tau).exp()
    } else if z < 1.0 {
        let wd = w * (1.0 - z * z).sqrt();
        (-z * w * tau).exp() * ((wd * tau).cos() + z * w / wd * (wd * tau).sin())
    } else {
        let r = w * (z * z - 1.0).sqrt();
        let (p1, p2) = (-z * w + r, -z * w - r);
        (p2 * (p1 * tau).exp() - p1 * (p2 * tau).exp()) / (p2 - p1)
    };
    f / k * (1.0 - shape)
}

/// The desired impedance's response to the run's own recorded force: under a held 3 N push in
/// free space the recorded Fe is the step, and the response is the closed-form step response
/// of Md, Bd, Kd (here ζ = 0.3, 1 and 3); it is the paper's filter's X~d; the classical
/// controller (no filter: X~d = Xd) gets it too.
#[wasm_bindgen_test(unsupported = test)]
fn the_desired_response_to_the_recorded_force_is_the_closed_form_step() {
    for bd in [6.0, 20.0, 60.0] {
        let run = simulate(&held_push(bd)).unwrap();
        let ideal = force_response(&run);
        assert_eq!(ideal.len(), run.samples.len());
        let mut worst = 0.0f64;
        for (s, x) in run.samples.iter().zip(&ideal) {
            let y = if s.t < 0.5 {
                0.0
            } else {
                step_closed_form(1.0, bd, 100.0, 3.0, s.t - 0.5)
            };
            worst = worst.max((x[0] - (0.284 - y)).abs());
            assert_eq!(x[1], s.xd[1], "no force along y: t = {}", s.t);
        }
        // Fe is known at the samples only: the step's edge, 1 ms wide, costs some 0.1 mm of
        // the 30 mm step at most.
        assert!(worst < 1.5e-4, "Bd = {bd}: {worst} m off the closed form");
        let off_xt = run
            .samples
            .iter()
            .zip(&ideal)
            .map(|(s, x)| (s.xt[0] - x[0]).abs())
            .fold(0.0, f64::max);
        assert!(
            off_xt < 1.5e-4,
            "Bd = {bd}: {off_xt} m off the filter's X~d"
        );
    }
    let mut p = held_push(20.0);
    p.controller.kind = impedance_core::params::ControllerKind::Classical;
    let run = simulate(&p).unwrap();
    let ideal = force_response(&run);
    let end = ideal[ideal.len() - 1][0];
    assert!(
        (end - (0.284 - 0.03)).abs() < 1e-4,
        "settles 30 mm back: {end}"
    );
    assert!(run.samples.iter().all(|s| s.xt == s.xd), "no filter");
}

/// The hold's rule: `mu_max (alpha + gamma) T` is about 3 at 250 Hz, where the run diverges, and
/// lowering gamma to 20 leaves it above 2, where the run still diverges; alpha = 50 brings it
/// below 2 and the run holds; a perfect model (`mu_max = 1`) halves it.
#[wasm_bindgen_test(unsupported = test)]
fn the_holds_rule_against_the_runs() {
    let at = |rate: f64, alpha: f64, gamma: f64| {
        let mut p = Params::preset(Scenario::Paper3);
        p.controller.rate_hz = Some(rate);
        p.controller.alpha = alpha;
        p.controller.gamma = gamma;
        p.sim.duration = 1.0;
        p
    };
    let mu = inertia_overestimate(&at(250.0, 250.0, 100.0)).unwrap();
    assert!(mu > 2.0 && mu < 2.3, "{mu}");
    for (p, stable) in [
        (at(1000.0, 250.0, 100.0), true),
        (at(250.0, 250.0, 100.0), false),
        (at(250.0, 250.0, 20.0), false),
        (at(250.0, 50.0, 100.0), true),
    ] {
        let g = hold_gain(&p).unwrap();
        assert_eq!(g < 2.0, stable, "gain {g}");
        assert_eq!(simulate(&p).is_ok(), stable, "gain {g}");
    }
    let mut perfect = at(250.0, 250.0, 100.0);
    perfect.estimate.l1 = perfect.plant.l1;
    perfect.estimate.l2 = perfect.plant.l2;
    perfect.estimate.m1 = perfect.plant.m1;
    perfect.estimate.m2 = perfect.plant.m2;
    perfect.estimate.g = perfect.plant.g;
    assert!((inertia_overestimate(&perfect).unwrap() - 1.0).abs() < 1e-12);
    assert!((hold_gain(&perfect).unwrap() - 1.4).abs() < 1e-12);
    assert_eq!(hold_gain(&Params::preset(Scenario::Paper3)), None);
}
