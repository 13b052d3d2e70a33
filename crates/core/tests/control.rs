//! The control-law trait (docs/model.md §§6, 7): the built-in laws through a trait object give
//! the same bits as the loop's own dispatch; (47) written from the observation alone (M^, C^,
//! G^, W, the trajectories) tracks as the built-in does; a law from outside gets the loop's
//! actuator clamp, and its failure names the time.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use std::sync::Arc;

use impedance_core::control::{
    Adaptive, Arm, Classical, Command, ControlError, Controller, Dense, Dynamics, Law, Observation,
    Planar, Robust,
};
use impedance_core::dynamics::Body;
use impedance_core::params::ControllerKind;
use impedance_core::{simulate, simulate_with_law, Params, Scenario, SimError};
use nalgebra::Vector2;
use wasm_bindgen_test::wasm_bindgen_test;

fn short(s: Scenario, duration: f64) -> Params {
    let mut p = Params::preset(s);
    p.sim.duration = duration;
    p
}

/// The built-in law of `p` as a law from outside (a trait object).
fn as_custom(p: &Params) -> Law {
    let est = Body::from(&p.estimate);
    match p.controller.kind {
        ControllerKind::Robust => Law::Custom(Arc::new(Robust::new(&p.controller, &est))),
        ControllerKind::Adaptive => Law::Custom(Arc::new(Adaptive::new(&p.controller, &est))),
        ControllerKind::Classical => Law::Custom(Arc::new(Classical::new(p))),
    }
}

/// (47), (57) and the classical controller called through `dyn Controller` give the CSV of the
/// built-in loop, byte for byte, in the continuous loop and in the sampled, noisy, delayed one
/// (the classical one without its filter either way).
#[wasm_bindgen_test(unsupported = test)]
fn builtin_laws_as_trait_objects_give_the_same_bits() {
    let mut runs: Vec<Params> = Scenario::ALL.map(|s| short(s, 1.0)).to_vec();
    let mut sampled = short(Scenario::Paper4, 0.5);
    sampled.controller.rate_hz = Some(2000.0);
    sampled.controller.delay_ticks = 1;
    sampled.sensor.position_noise = 1e-5;
    sampled.sensor.force_noise = 0.1;
    runs.push(sampled.clone());
    for base in [short(Scenario::Paper3, 1.0), sampled] {
        let mut p = base;
        p.controller.kind = ControllerKind::Classical;
        runs.push(p);
    }
    for p in &runs {
        let a = simulate(p).unwrap();
        let b = simulate_with_law(p, as_custom(p)).unwrap();
        assert_eq!(
            a.to_csv_with_terms(),
            b.to_csv_with_terms(),
            "{}",
            p.scenario.name()
        );
    }
}

/// (47) from the observation alone: `W p^` as `M^ qp_ddot + C^ qp_dot + G^` (Property 3),
/// `u` from the observation's regressor, `J^T Fe`, `gamma M^ S_q`, `u_r`.
struct Written {
    gamma: f64,
    alpha: f64,
    rho: f64,
    epsilon: f64,
    lambda: f64,
    eta: f64,
}

impl Controller<Planar> for Written {
    fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        let j_inv =
            o.j.try_inverse()
                .ok_or(ControlError::Singular { det: 0.0 })?;
        let e = o.xt - o.x;
        let edot = o.xt_dot - o.x_dot;
        let qp_dot = j_inv * (self.alpha * e + o.xt_dot);
        let qp_ddot = j_inv * (self.alpha * edot + o.xt_ddot - o.jdot * qp_dot);
        let s = qp_dot - o.qd;
        let m = o.m_hat();
        let model = m * qp_ddot + o.c_hat() * qp_dot + o.g_hat();
        let w = o.regressor(&qp_dot, &qp_ddot);
        let wts = w.transpose() * s;
        let den = self.rho * wts.norm() + self.epsilon * s.norm() * o.decay;
        let u = if den > 0.0 {
            w * wts * (self.rho * self.rho / den)
        } else {
            Vector2::zeros()
        };
        let u_r = s * (self.eta * self.eta / (self.eta * s.norm() + self.lambda * o.decay));
        let tau = model + o.j.transpose() * o.fe + self.gamma * (m * s) + u + u_r;
        Ok(Command::torque(tau))
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn forty_seven_written_from_the_observation_tracks_as_the_builtin() {
    for s in [Scenario::Paper1, Scenario::Paper3] {
        let p = short(s, 2.0);
        let c = &p.controller;
        let law = Written {
            gamma: c.gamma,
            alpha: c.alpha,
            rho: c.rho,
            epsilon: c.epsilon,
            lambda: c.lambda,
            eta: c.eta,
        };
        let a = simulate(&p).unwrap();
        let b = simulate_with_law(&p, Law::Custom(Arc::new(law))).unwrap();
        let worst = a
            .samples
            .iter()
            .zip(&b.samples)
            .map(|(x, y)| (x.x[0] - y.x[0]).abs().max((x.x[1] - y.x[1]).abs()))
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-9,
            "{}: |X - X_builtin| up to {worst:e} m",
            s.name()
        );
        // What the law does not report is recorded as zero.
        assert!(b.samples.iter().all(|x| x.v == 0.0 && x.s == [0.0; 2]));
        assert!(b.samples.iter().any(|x| x.tau != [0.0; 2]));
    }
}

/// A law that pushes hard: the actuator clamp of `controller.torque_limit` applies to it too.
struct Hard;

impl Controller<Planar> for Hard {
    fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        Ok(Command::torque(Vector2::new(1e3, -1e3) + o.g_hat()))
    }
}

/// A law that fails at t >= 0.05 s.
struct Failing;

impl Controller<Planar> for Failing {
    fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        if o.t >= 0.05 {
            return Err(ControlError::Failed("the student's law gave up".into()));
        }
        Ok(Command::torque(o.g_hat()))
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_law_from_outside_gets_the_clamp_and_its_failure_names_the_time() {
    let mut p = short(Scenario::Paper1, 0.01);
    p.controller.torque_limit = Some(5.0);
    let run = simulate_with_law(&p, Law::Custom(Arc::new(Hard))).unwrap();
    assert!(run
        .samples
        .iter()
        .all(|x| x.tau[0] == 5.0 && x.tau[1] == -5.0));
    let err = simulate_with_law(
        &short(Scenario::Paper1, 0.2),
        Law::Custom(Arc::new(Failing)),
    )
    .unwrap_err();
    match &err {
        SimError::Controller { t, message } => {
            assert!((0.05..0.0501).contains(t), "t = {t}");
            assert_eq!(message, "the student's law gave up");
        }
        other => panic!("expected a controller failure, got {other:?}"),
    }
    assert!(err
        .to_string()
        .starts_with("the controller failed at t = 0.05"));
}

/// The observation's vectors read as shapes and column-major numbers, and read back.
#[wasm_bindgen_test(unsupported = test)]
fn dense_values_round_trip() {
    let m = nalgebra::Matrix2::new(1.0, 2.0, 3.0, 4.0);
    // The trait's own `shape` (nalgebra's inherent one would hide it), as a law from outside
    // and the Python package read it.
    assert_eq!(Dense::shape(&m), (2, 2));
    assert_eq!(Dense::shape(&nalgebra::Matrix2x3::<f64>::zeros()), (2, 3));
    assert_eq!(Dense::shape(&Vector2::new(1.0, 2.0)), (2, 1));
    assert_eq!(Dense::values(&m), &[1.0, 3.0, 2.0, 4.0]);
    assert_eq!(
        <nalgebra::Matrix2<f64>>::from_values((2, 2), m.values()),
        Some(m)
    );
    assert_eq!(<Vector2<f64>>::from_values((3, 1), &[1.0, 2.0, 3.0]), None);
    assert_eq!(<Vector2<f64>>::from_values((2, 1), &[1.0]), None);
    let d = <nalgebra::DVector<f64>>::from_values((3, 1), &[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(Dense::shape(&d.zeros_like()), (3, 1));
}

/// New parameters for a running loop keep a law from outside (docs/model.md §7): `set_params`
/// changes gains and the plant, not who computes the torque.
#[wasm_bindgen_test(unsupported = test)]
fn set_params_keeps_a_law_from_outside() {
    let mut p = short(Scenario::Paper1, 0.01);
    p.controller.torque_limit = Some(5.0);
    p.sim.record_every = 1;
    let mut st = impedance_core::Stepper::with_law(&p, Law::Custom(Arc::new(Hard))).unwrap();
    st.advance(3, impedance_core::environment::External::None, |_| {})
        .unwrap();
    p.controller.gamma *= 2.0;
    st.set_params(&p).unwrap();
    let mut taus = Vec::new();
    st.advance(5, impedance_core::environment::External::None, |s| {
        taus.push(s.tau)
    })
    .unwrap();
    assert_eq!(taus.len(), 5, "one sample per step");
    assert!(
        taus.iter().all(|t| *t == [5.0, -5.0]),
        "the built-in law took over: {taus:?}"
    );
}

/// A law from outside that checks, at every call, Property 3 with the model it is handed:
/// `W(q, qd, qd_r, qdd_r) p^ = M^ qdd_r + C^ qd_r + G^` with `p^` from
/// [`Dynamics::parameters`] (docs/model.md §2), and records the worst residual, N m.
struct Property3 {
    worst: std::sync::Mutex<f64>,
}

impl Controller<Planar> for Property3 {
    fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        let qd_r = Vector2::new(0.3 - o.qd[1], 0.7 + 0.5 * o.qd[0]);
        let qdd_r = Vector2::new(-1.1 + o.q[0], 2.3 * o.q[1]);
        let p_hat = o.model.parameters();
        let lhs = o.regressor(&qd_r, &qdd_r) * p_hat;
        let rhs = o.m_hat() * qdd_r + o.c_hat() * qd_r + o.g_hat();
        let r = (lhs - rhs).norm() / rhs.norm().max(1.0);
        if let Ok(mut w) = self.worst.lock() {
            *w = w.max(r);
        }
        Ok(Command::torque(o.g_hat()))
    }
}

/// The estimated parameters a law is handed are the ones `M^`, `C^` and `G^` are computed
/// from: Property 3 holds with them along a run, to rounding.
#[wasm_bindgen_test(unsupported = test)]
fn the_parameters_a_law_is_handed_satisfy_property_3() {
    for s in [Scenario::Paper1, Scenario::Paper3] {
        let p = short(s, 0.5);
        let law = Arc::new(Property3 {
            worst: std::sync::Mutex::new(0.0),
        });
        simulate_with_law(&p, Law::Custom(law.clone())).unwrap();
        let worst = *law.worst.lock().unwrap();
        assert!(
            worst < 1e-12,
            "{}: |W p^ - (M^ qdd_r + C^ qd_r + G^)| / |..| up to {worst:e}",
            s.name()
        );
    }
}

/// (47) at `S_q = 0` with `lambda = 0` (a valid setting, docs/model.md §6): both terms that
/// divide by a boundary layer (`u` of (39) and `u_r`) are zero, not 0/0: the torque is the
/// model's alone, and finite.
#[wasm_bindgen_test(unsupported = test)]
fn forty_seven_at_zero_sliding_with_no_boundary_layer_is_finite() {
    struct AtRest(Robust);
    impl Controller<Planar> for AtRest {
        fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
            // On the modified trajectory at rest: e = 0, xt_dot = xt_ddot = 0, qd = 0, so
            // qp_dot = 0 and S_q = 0 exactly.
            let mut at = o.clone();
            at.xt = at.x;
            at.xt_dot = Vector2::zeros();
            at.xt_ddot = Vector2::zeros();
            at.x_dot = Vector2::zeros();
            at.qd = Vector2::zeros();
            let c = self.0.control(&at)?;
            assert_eq!(c.s_q, Vector2::zeros());
            assert!(
                c.tau.iter().all(|t| t.is_finite()),
                "tau = {:?} at S_q = 0, lambda = 0",
                c.tau
            );
            assert_eq!(c.terms.u, Vector2::zeros(), "u of (39)");
            assert_eq!(c.terms.u_r, Vector2::zeros(), "u_r");
            Ok(c)
        }
    }
    let mut p = short(Scenario::Paper1, 0.05);
    p.controller.lambda = 0.0;
    let est = Body::from(&p.estimate);
    let law = AtRest(Robust::new(&p.controller, &est));
    simulate_with_law(&p, Law::Custom(Arc::new(law))).unwrap();
}

/// A planar law written outside Rust is handed no pose arrays (its pose data are the sines,
/// cosines and `det J` it can compute from `q`): `Arm::pose_arrays` is empty for the planar arm
/// at every call of a run.
#[wasm_bindgen_test(unsupported = test)]
fn a_planar_law_from_outside_is_handed_no_pose_arrays() {
    struct Pose(std::sync::Mutex<Vec<usize>>);
    impl Controller<Planar> for Pose {
        fn control(&self, o: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
            if let Ok(mut seen) = self.0.lock() {
                seen.push(Planar::pose_arrays(&o.pose).len());
            }
            Ok(Command::torque(o.g_hat()))
        }
    }
    let law = Arc::new(Pose(std::sync::Mutex::new(Vec::new())));
    simulate_with_law(&short(Scenario::Paper1, 0.05), Law::Custom(law.clone())).unwrap();
    let seen = law.0.lock().unwrap();
    assert!(!seen.is_empty(), "the law was never called");
    assert!(
        seen.iter().all(|&n| n == 0),
        "pose arrays of lengths {seen:?}"
    );
}

/// A law's `Debug` names its kind (and a built-in one's gains), as an error or a log shows it;
/// a law from outside is opaque.
#[wasm_bindgen_test(unsupported = test)]
fn a_law_debugs_as_its_kind() {
    for (s, kind) in [
        (Scenario::Paper1, "Robust("),
        (Scenario::Paper4, "Adaptive("),
    ] {
        let shown = format!("{:?}", Law::builtin(&Params::preset(s)));
        assert!(shown.starts_with(kind), "{}: {shown}", s.name());
        assert!(shown.contains("gamma"), "{}: {shown}", s.name());
    }
    let mut p = Params::preset(Scenario::Paper1);
    p.controller.kind = ControllerKind::Classical;
    assert!(format!("{:?}", Law::builtin(&p)).starts_with("Classical("));
    assert_eq!(format!("{:?}", as_custom(&p)), "Custom(..)");
}
