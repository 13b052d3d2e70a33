//! A URDF arm's closed loop (docs/model.md §18), on every target: `qp_ddot` is the derivative of
//! `qp_dot` along a run; the paper's arm as a URDF reproduces the planar core's paper-1 to paper-4;
//! a push with a perfect model gives back Kd; the unactuated arm conserves its energy to RK4's
//! order; the table scenario's force settles at its reference; a hand's spring pulls the tool
//! toward it.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use std::sync::Arc;

use impedance_core::arm::{
    run_to_end, simulate_arm, ArmExternal, ArmLoop, ArmParams, ArmRun, ArmStepper, Task,
    TorqueLimit, UrdfSource, PANDA_READY,
};
use impedance_core::control::{Arm, Dynamics, Serial, SerialModel, SerialPose, SerialRobust};
use impedance_core::kinematics::Links;
use impedance_core::multibody::{Data, Model, ModelOptions, SHIPPED};
use impedance_core::params::{ControllerKind, Elbow, ForceMap};
use impedance_core::{simulate, Params, Scenario};
use nalgebra::DVector;
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn qp_ddot_is_the_derivative_of_qp_dot_along_a_run() {
    // The redundant Panda (J+ and the null space) with the pose and the position task, and the
    // UR5, whose pose task is square (J^-1).
    for (scenario, task) in [
        ("panda", Task::Pose),
        ("panda", Task::Position),
        ("ur5", Task::Pose),
    ] {
        let mut p = ArmParams::preset("panda-free").unwrap();
        if scenario == "ur5" {
            p.robot.model = "ur5".into();
            p.robot.q0 = Some(vec![0.2, -1.0, 1.5, -0.5, 1.2, 0.3]);
        }
        p.robot.task = Some(task);
        p.sim.dt = 1e-4;
        let mut st = ArmStepper::new(&p, None).unwrap();
        let mut rows = Vec::new();
        let mut seen = Vec::new();
        // 0.3 s of steps, qp_dot and qp_ddot at every one.
        for _ in 0..3000 {
            st.advance(1, ArmExternal::None, &mut rows).unwrap();
            rows.clear();
            st.sample_now(ArmExternal::None, &mut rows).unwrap();
            let o = &st.closed_loop().out.control;
            seen.push((st.time(), o.qp_dot.clone(), o.qp_ddot.clone()));
        }
        let (w1, w2, scale) = common::central_difference_errors(&seen);
        eprintln!("{scenario} {task:?}: qp_ddot against central differences of qp_dot: {w1:e} (h), {w2:e} (2h) of max |qp_ddot| = {scale}");
        assert!(
            w1 < 1e-4 && w2 / w1 > 3.0,
            "{scenario} {task:?}: qp_ddot against finite differences: {w1:e} (h), {w2:e} (2h)"
        );
    }
}

/// The planar core's scenario as the paper's arm written as a URDF (docs/model.md §18's check):
/// rho = 0, the estimate's lengths and g the true ones.
fn planar_pair(s: Scenario) -> (Params, ArmParams, Vec<f64>) {
    let mut pl = Params::preset(s);
    pl.controller.rho = 0.0;
    pl.estimate.l1 = pl.plant.l1;
    pl.estimate.l2 = pl.plant.l2;
    pl.estimate.g = pl.plant.g;
    let mut a = ArmParams::preset("panda-free").unwrap();
    a.scenario = s.name().into();
    a.robot.model = "paper-arm".into();
    a.robot.task = Some(Task::Planar);
    let links = Links {
        l1: pl.plant.l1,
        l2: pl.plant.l2,
    };
    let q = links.inverse(pl.trajectory.start, Elbow::Up).unwrap();
    a.robot.q0 = Some(vec![q[0], q[1]]);
    a.robot.q_rest = None;
    a.plant.viscous = pl.plant.viscous.to_vec();
    a.plant.coulomb = pl.plant.coulomb.to_vec();
    a.plant.coulomb_smoothing = pl.plant.coulomb_smoothing;
    a.plant.disturbance = pl.plant.disturbance.to_vec();
    a.plant.payload_mass = 0.0;
    a.impedance.mass = [pl.impedance.mass[0], pl.impedance.mass[1], 1.0];
    a.impedance.damping = [pl.impedance.damping[0], pl.impedance.damping[1], 60.0];
    a.impedance.stiffness = [pl.impedance.stiffness[0], pl.impedance.stiffness[1], 100.0];
    a.impedance.force_reference = [pl.impedance.force_reference, 0.0, 0.0];
    let c = &pl.controller;
    a.controller.kind = c.kind;
    a.controller.gamma = c.gamma;
    a.controller.alpha = c.alpha;
    a.controller.rho = 0.0;
    a.controller.epsilon = c.epsilon;
    a.controller.lambda = c.lambda;
    a.controller.beta = c.beta;
    a.controller.eta = c.eta;
    a.controller.adaptation_gain = c.adaptation_gain;
    a.controller.phi0 = c.phi0;
    a.controller.force_map = ForceMap::Transpose;
    a.controller.torque_limit = None;
    a.wall.enabled = pl.wall.enabled;
    a.wall.normal = [1.0, 0.0, 0.0];
    a.wall.point = [pl.wall.position, 0.0, 0.0];
    a.wall.stiffness = pl.wall.stiffness;
    a.wall.damping = pl.wall.damping;
    let tr = &pl.trajectory;
    a.trajectory.center = Some([tr.center[0], tr.center[1], 0.0]);
    a.trajectory.amplitude = [tr.amplitude[0], tr.amplitude[1], 0.0];
    a.trajectory.phase = [0.0, core::f64::consts::FRAC_PI_2, 0.0];
    a.trajectory.frequency = tr.frequency;
    a.sim.duration = pl.sim.duration;
    a.sim.dt = pl.sim.dt;
    a.sim.record_every = pl.sim.record_every;
    // The estimate: the paper's arm with Table 2's masses (a second URDF of the same chain).
    let text = SHIPPED[2]
        .text
        .replace(
            "<mass value=\"1.4\"/>",
            &format!("<mass value=\"{}\"/>", pl.estimate.m1),
        )
        .replace(
            "<mass value=\"0.8\"/>",
            &format!("<mass value=\"{}\"/>", pl.estimate.m2),
        );
    let est = Model::from_urdf(&text, "paper-estimate.urdf", &ModelOptions::default()).unwrap();
    (pl, a, est.p)
}

#[wasm_bindgen_test(unsupported = test)]
fn the_paper_arm_as_a_urdf_reproduces_the_planar_core() {
    for s in Scenario::ALL {
        let (pl, a, p_hat) = planar_pair(s);
        let planar = simulate(&pl).unwrap();
        let mut lp = ArmLoop::new(&a, None).unwrap();
        lp.set_p_hat(&p_hat).unwrap();
        let arm = run_to_end(ArmStepper::from_loop(lp).unwrap()).unwrap();
        assert_eq!(arm.len(), planar.samples.len(), "{}", s.name());
        let (cx, cy) = (arm.col("x1").unwrap(), arm.col("x2").unwrap());
        let mut worst = 0.0f64;
        for (i, smp) in planar.samples.iter().enumerate() {
            let r = arm.row(i);
            worst = worst
                .max((r[cx] - smp.x[0]).abs())
                .max((r[cy] - smp.x[1]).abs());
        }
        assert!(
            worst < 1e-9,
            "{}: the URDF arm strays {worst:e} m from the planar core",
            s.name()
        );
        if pl.wall.enabled {
            let f = arm.series("fe1");
            let last = planar.samples.last().unwrap().fe[0];
            assert!(
                (f[f.len() - 1] - last).abs() < 1e-6,
                "{}: contact force",
                s.name()
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_push_with_a_perfect_model_gives_back_kd() {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    p.impedance.stiffness = [100.0, 150.0, 200.0];
    p.push.force = [4.0, -3.0, 5.0];
    p.push.start = 0.5;
    p.push.duration = 1.5;
    p.sim.duration = 3.0;
    // The push's edges fall inside RK4 steps, an O(dt) error in the fit: at dt = 1e-3 the y axis
    // reads 3.1 % stiff, at 5e-4 1.5 %, at 2.5e-4 0.75 %.
    p.sim.dt = 2.5e-4;
    p.sim.record_every = 4;
    let m = simulate_arm(&p, None).unwrap().metrics();
    for (a, fit) in m.apparent_impedance.iter().enumerate() {
        let fit = fit.expect("the push determines the fit");
        let kd = p.impedance.stiffness[a];
        assert!(
            (fit.stiffness - kd).abs() < 0.02 * kd,
            "axis {a}: {fit:?} against Kd = {kd}"
        );
        assert!(
            (fit.damping - 60.0).abs() < 0.05 * 60.0,
            "axis {a}: {fit:?}"
        );
    }
}

/// A hand's spring on the tool pulls it toward the hand (docs/model.md §14: `Fe` gains
/// `k (p - anchor)`), in series with Kd, and the arm springs back when it lets go.
#[wasm_bindgen_test(unsupported = test)]
fn a_spring_pull_moves_the_tool_toward_the_hand_in_series_with_kd() {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    let mut st = ArmStepper::new(&p, None).unwrap();
    let mut rows = Vec::new();
    st.sample_now(ArmExternal::None, &mut rows).unwrap();
    let run = ArmRun::new(st.closed_loop(), rows.clone());
    let (x2, fe2) = (run.col("x2").unwrap(), run.col("fe2").unwrap());
    let rest = rows[x2];
    let hand = ArmExternal::Spring {
        anchor: [rows[x2 - 1], rest + 0.05, rows[x2 + 1]],
        stiffness: 500.0,
        damping: 5.0,
    };
    let last = |st: &mut ArmStepper| {
        let mut r = Vec::new();
        st.sample_now(hand, &mut r).unwrap();
        (r[x2], r[fe2])
    };
    st.advance(1500, hand, &mut rows).unwrap();
    let (y, fe) = last(&mut st);
    // 500 N/m in series with Kd = 100 N/m: the tool follows 500 / 600 of the 5 cm.
    let want = 0.05 * 500.0 / 600.0;
    assert!(
        (y - rest - want).abs() < 0.02 * want,
        "pulled {} against {want}",
        y - rest
    );
    assert!(
        (fe + 500.0 * (0.05 - (y - rest))).abs() < 0.1,
        "Fe2 = {fe}: the tool pulls back"
    );
    // Md = 1 kg, Bd = 60 N s/m, Kd = 100 N/m: overdamped, the slow pole at 1.72 1/s.
    st.advance(3000, ArmExternal::None, &mut rows).unwrap();
    let (back, _) = last(&mut st);
    assert!((back - rest).abs() < 1e-3, "springs back: {}", back - rest);
}

/// Kinetic plus potential energy of the plant at state `s`.
fn energy(model: &Model, data: &mut Data, p: &[f64], s: &[f64]) -> f64 {
    let n = model.n();
    model.forward(data, &s[..n]).unwrap();
    model.crba(data, p);
    let qd = &s[n..2 * n];
    let mut e = 0.0;
    for i in 0..n {
        for j in 0..n {
            e += 0.5 * qd[i] * data.m[i * n + j] * qd[j];
        }
        // -m g . (o + R c) with h = m c in the body frame.
        let w = &data.world[i];
        let h = nalgebra::Vector3::new(p[10 * i + 1], p[10 * i + 2], p[10 * i + 3]);
        let mc = w.r * p[10 * i] + w.e * h;
        e -= model.gravity.dot(&mc);
    }
    e
}

#[wasm_bindgen_test(unsupported = test)]
fn the_unactuated_arm_conserves_energy_to_rk4_order() {
    let drift = |dt: f64| {
        let mut p = ArmParams::preset("panda-free").unwrap();
        p.plant.payload_mass = 0.0;
        p.controller.kind = ControllerKind::Robust;
        p.controller.gamma = 0.0;
        p.controller.alpha = 0.0;
        p.controller.rho = 0.0;
        p.controller.eta = 0.0;
        p.controller.model_feedforward = false;
        p.controller.force_map = ForceMap::None;
        p.controller.torque_limit = Some(TorqueLimit::All(1e-300));
        p.robot.singular_threshold = 0.0;
        p.robot.task = Some(Task::Position);
        p.sim.dt = dt;
        let mut st = ArmStepper::new(&p, None).unwrap();
        let model = st.closed_loop().model().clone();
        let pp = st.closed_loop().p_plant().to_vec();
        let mut data = Data::new(&model);
        let e0 = energy(&model, &mut data, &pp, st.state());
        let mut rows = Vec::new();
        st.advance((0.5 / dt) as u64, ArmExternal::None, &mut rows)
            .unwrap();
        (energy(&model, &mut data, &pp, st.state()) - e0).abs()
    };
    let (a, b) = (drift(1e-3), drift(5e-4));
    assert!(a < 1e-5, "energy drift {a:e} J at dt = 1e-3");
    assert!(
        a / b > 12.0,
        "RK4 drift should shrink like dt^4: {a:e} against {b:e}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn the_table_force_settles_at_its_reference() {
    let p = ArmParams::preset("panda-table").unwrap();
    let m = simulate_arm(&p, None).unwrap().metrics();
    let want = m.force_desired_n.unwrap();
    assert!((m.force_steady_n - want).abs() < 0.01 * want, "{m:?}");
}

/// A change of every live field of `p`: gains, kind, limits, impedance, a wall 2 mm under the
/// tool, a push, friction and the payload.
fn live_change(p: &ArmParams) -> ArmParams {
    let mut q = p.clone();
    q.controller.kind = ControllerKind::Adaptive;
    q.controller.gamma = 20.0;
    q.controller.alpha = 40.0;
    q.controller.eta = 3.0;
    q.controller.torque_limit = Some(TorqueLimit::All(50.0));
    q.impedance.stiffness = [300.0, 200.0, 50.0];
    q.impedance.damping = [40.0; 3];
    q.wall.enabled = true;
    q.wall.point = [0.0, 0.0, impedance_core::arm::PANDA_READY_TCP_Z - 0.002];
    q.push.force = [5.0, 0.0, 0.0];
    q.push.start = 0.05;
    q.push.duration = 0.05;
    q.plant.viscous = vec![0.1; 7];
    q.plant.payload_mass = 2.5;
    q.plant.payload_offset = [0.0, 0.0, 0.05];
    q
}

/// `steps` steps of `st`, then its last sample: the rows as bits.
fn rows_of(st: &mut ArmStepper, steps: u64) -> Vec<u64> {
    let mut rows = Vec::new();
    st.advance(steps, ArmExternal::None, &mut rows).unwrap();
    st.sample_now(ArmExternal::None, &mut rows).unwrap();
    rows.iter().map(|v| v.to_bits()).collect()
}

#[wasm_bindgen_test(unsupported = test)]
fn set_params_with_the_same_values_changes_no_bit() {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.sim.duration = 0.2;
    let whole = rows_of(&mut ArmStepper::new(&p, None).unwrap(), 200);
    let mut st = ArmStepper::new(&p, None).unwrap();
    let mut rows = Vec::new();
    st.advance(100, ArmExternal::None, &mut rows).unwrap();
    // sim.duration does not apply to a running loop.
    p.sim.duration = 9.0;
    st.set_params(&p).unwrap();
    let mut rest = rows_of(&mut st, 100);
    let mut split: Vec<u64> = rows.iter().map(|v| v.to_bits()).collect();
    split.append(&mut rest);
    assert!(split == whole, "a run with a no-op set_params differs");
}

#[wasm_bindgen_test(unsupported = test)]
fn set_params_at_the_start_equals_a_loop_set_up_with_them() {
    // Every live field reaches the loop: a change at t = 0 is a run of the new parameters.
    let p = ArmParams::preset("panda-free").unwrap();
    let q = live_change(&p);
    let mut st = ArmStepper::new(&p, None).unwrap();
    st.set_params(&q).unwrap();
    let changed = rows_of(&mut st, 200);
    let fresh = rows_of(&mut ArmStepper::new(&q, None).unwrap(), 200);
    assert!(changed == fresh, "set_params(q) at t = 0 is not a run of q");
    let unchanged = rows_of(&mut ArmStepper::new(&p, None).unwrap(), 200);
    assert!(changed != unchanged, "the change changed nothing");
    // Each field on its own changes a run with the push (which moves the impedance filter).
    let mut base = p.clone();
    base.push = q.push.clone();
    let unchanged = rows_of(&mut ArmStepper::new(&base, None).unwrap(), 200);
    let p = base;
    let mut one = Vec::new();
    one.push(("gain", {
        let mut r = p.clone();
        r.controller.gamma = q.controller.gamma;
        r
    }));
    one.push(("impedance", {
        let mut r = p.clone();
        r.impedance = q.impedance.clone();
        r
    }));
    one.push(("wall", {
        let mut r = p.clone();
        r.wall = q.wall.clone();
        r
    }));
    one.push(("payload", {
        let mut r = p.clone();
        r.plant.payload_mass = q.plant.payload_mass;
        r
    }));
    for (name, r) in one {
        let mut st = ArmStepper::new(&p, None).unwrap();
        st.set_params(&r).unwrap();
        assert!(rows_of(&mut st, 200) != unchanged, "{name} changed nothing");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_live_change_keeps_the_state_and_the_past() {
    let p = ArmParams::preset("panda-free").unwrap();
    let q = live_change(&p);
    let mut a = ArmStepper::new(&p, None).unwrap();
    let mut b = ArmStepper::new(&p, None).unwrap();
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    a.advance(100, ArmExternal::None, &mut ra).unwrap();
    b.advance(100, ArmExternal::None, &mut rb).unwrap();
    let before = b.state().to_vec();
    b.set_params(&q).unwrap();
    assert_eq!(b.state(), &before[..], "set_params moved the state");
    assert_eq!(b.time(), a.time());
    assert_eq!(b.closed_loop().params(), &q);
    let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert!(bits(&ra) == bits(&rb), "the run before the change differs");
    let (after_a, after_b) = (rows_of(&mut a, 100), rows_of(&mut b, 100));
    // The first row after the change shares the state; its outputs follow the new law.
    let width = ra.len() / 100;
    assert!(
        after_a[..width] != after_b[..width],
        "the new parameters act at once"
    );
    assert!(after_a != after_b);
}

#[wasm_bindgen_test(unsupported = test)]
fn set_params_refuses_bad_values_and_fixed_fields_and_changes_nothing() {
    let p = ArmParams::preset("panda-free").unwrap();
    let mut st = ArmStepper::new(&p, None).unwrap();
    let mut rows = Vec::new();
    st.advance(50, ArmExternal::None, &mut rows).unwrap();
    let mut bad = p.clone();
    bad.controller.gamma = -1.0;
    let e = st.set_params(&bad).unwrap_err().to_string();
    assert!(e.contains("controller.gamma") && e.contains("-1"), "{e}");
    let mut bad = p.clone();
    bad.impedance.mass[2] = 0.0;
    let e = st.set_params(&bad).unwrap_err().to_string();
    assert!(e.contains("impedance.mass[2]"), "{e}");
    let mut bad = p.clone();
    bad.controller.torque_limit = Some(TorqueLimit::PerJoint(vec![10.0; 3]));
    let e = st.set_params(&bad).unwrap_err().to_string();
    assert!(e.contains("controller.torque_limit"), "{e}");
    for (field, r) in [
        ("robot.q0", {
            let mut r = p.clone();
            r.robot.q0 = Some(vec![0.1; 7]);
            r
        }),
        ("robot.model", {
            let mut r = p.clone();
            r.robot.model = "ur5".into();
            r
        }),
        ("estimate", {
            let mut r = p.clone();
            r.estimate.mass_scale = 0.5;
            r
        }),
        ("trajectory", {
            let mut r = p.clone();
            r.trajectory.frequency = 1.0;
            r
        }),
        ("sim.dt", {
            let mut r = p.clone();
            r.sim.dt = 5e-4;
            r
        }),
    ] {
        let e = st.set_params(&r).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // The refused changes left the loop as it was.
    let mut clean = ArmStepper::new(&p, None).unwrap();
    let mut r2 = Vec::new();
    clean.advance(50, ArmExternal::None, &mut r2).unwrap();
    assert!(rows_of(&mut st, 50) == rows_of(&mut clean, 50));
}

/// The Panda's URDF with link 7 and the hand 50 % heavier: a second model of the same chain.
fn heavier_panda() -> String {
    let text = SHIPPED
        .iter()
        .find(|s| s.name == "panda")
        .unwrap()
        .text
        .to_string();
    let text = text.replace("<mass value=\"0.735522\"/>", "<mass value=\"1.103283\"/>");
    text.replace("<mass value=\"0.73\"/>", "<mass value=\"1.095\"/>")
}

#[wasm_bindgen_test(unsupported = test)]
fn estimate_urdf_gives_the_controller_a_second_urdfs_model() {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.sim.duration = 0.2;
    p.estimate.mass_scale = 0.9;
    let own = simulate_arm(&p, None).unwrap();
    // A shipped name: the arm's own URDF again, bit for bit.
    let mut q = p.clone();
    q.estimate.urdf = Some("panda".into());
    assert!(simulate_arm(&q, None).unwrap().data == own.data);
    // A second file: p^ is its parameters times mass_scale, as set_p_hat would set them.
    let text = heavier_panda();
    q.estimate.urdf = Some("heavier.urdf".into());
    let src = UrdfSource {
        name: "heavier.urdf",
        text: &text,
    };
    let lp = ArmLoop::with_estimate(&q, None, Some(src)).unwrap();
    let opts = ModelOptions {
        tool: Some("panda_hand_tcp".into()),
        lock: Some(vec![
            ("panda_finger_joint1".into(), 0.0),
            ("panda_finger_joint2".into(), 0.0),
        ]),
        gravity: None,
    };
    let other = Model::from_urdf(&text, "heavier.urdf", &opts).unwrap();
    let want: Vec<f64> = other.p.iter().map(|v| v * 0.9).collect();
    assert_eq!(lp.p_hat(), &want[..]);
    assert_ne!(lp.p_hat(), ArmLoop::new(&p, None).unwrap().p_hat());
    let with = run_to_end(ArmStepper::from_loop(lp).unwrap()).unwrap();
    let mut by_hand = ArmLoop::new(&p, None).unwrap();
    by_hand.set_p_hat(&want).unwrap();
    let by_hand = run_to_end(ArmStepper::from_loop(by_hand).unwrap()).unwrap();
    assert!(with.data == by_hand.data, "estimate.urdf is not set_p_hat");
    assert!(with.data != own.data, "the second model changed nothing");
    assert!(with.param_error_norm != own.param_error_norm);
}

#[wasm_bindgen_test(unsupported = test)]
fn estimate_urdf_refuses_another_chain_and_a_file_without_text() {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.estimate.urdf = Some("ur5".into());
    let e = ArmLoop::new(&p, None).err().unwrap().to_string();
    assert!(e.contains("estimate.urdf") && e.contains("ur5"), "{e}");
    // A chain whose joints are named otherwise.
    let renamed = heavier_panda().replace("name=\"panda_joint7\"", "name=\"joint_seven\"");
    p.estimate.urdf = Some("renamed.urdf".into());
    let src = UrdfSource {
        name: "renamed.urdf",
        text: &renamed,
    };
    let e = ArmLoop::with_estimate(&p, None, Some(src))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("joint_seven") && e.contains("estimate.urdf"),
        "{e}"
    );
    p.estimate.urdf = Some("my_arm.urdf".into());
    let e = ArmLoop::new(&p, None).err().unwrap().to_string();
    assert!(
        e.contains("estimate.urdf") && e.contains("my_arm.urdf"),
        "{e}"
    );
    // A live change of the estimate is refused by name.
    let mut st = ArmStepper::new(&ArmParams::preset("panda-free").unwrap(), None).unwrap();
    p.estimate.urdf = Some("panda".into());
    let q = {
        let mut q = ArmParams::preset("panda-free").unwrap();
        q.estimate.urdf = Some("panda".into());
        q
    };
    let e = st.set_params(&q).unwrap_err().to_string();
    assert!(e.contains("estimate"), "{e}");
}

/// A pose for `SerialModel`'s dynamics, which do not read it.
fn any_pose() -> SerialPose {
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    SerialPose {
        task: Task::Pose,
        m: 6,
        rows: [0, 1, 2, 3, 4, 5],
        rotation: eye,
        rotation_d: eye,
        omega: [0.0; 3],
        e_o: [0.0; 3],
        e_o_dot: [0.0; 3],
        omega_t: [0.0; 3],
        omega_t_dot: [0.0; 3],
        torque: [0.0; 3],
    }
}

/// The Panda of `panda-free` and its estimated parameters `p^`, for a [`SerialModel`].
fn panda_estimate() -> (Arc<Model>, Vec<f64>) {
    let st = ArmStepper::new(&ArmParams::preset("panda-free").unwrap(), None).unwrap();
    let lp = st.closed_loop();
    (Arc::new(lp.model().clone()), lp.p_hat().to_vec())
}

#[wasm_bindgen_test(unsupported = test)]
fn the_estimated_model_follows_q_and_takes_shared_kinematics_as_they_are() {
    // SerialModel keeps one workspace: its kinematics are computed again for every new q (never
    // stale), a share at the same q keeps the M^ computed there (the plant's CRBA saved), and a
    // share takes the given kinematics as they are, with no forward pass of its own.
    let (model, p_hat) = panda_estimate();
    let pose = any_pose();
    let q1 = DVector::from_column_slice(&PANDA_READY);
    let q2 = q1.map(|v| v + 0.3);
    let fresh = || SerialModel::new(model.clone(), &p_hat);
    let sm = fresh();
    assert_eq!(sm.mass(&pose, &q1), fresh().mass(&pose, &q1));
    assert_eq!(sm.mass(&pose, &q2), fresh().mass(&pose, &q2));
    assert_eq!(sm.gravity(&pose, &q2), fresh().gravity(&pose, &q2));
    let n = model.n();
    let mut out = vec![0.0; n * n];
    assert!(sm.mass_at(q2.as_slice(), &mut out));
    assert_eq!(out, fresh().mass(&pose, &q2).transpose().as_slice());
    assert!(!sm.mass_at(q1.as_slice(), &mut out));
    // A share at the same q keeps M^.
    let mut d = Data::new(&model);
    model.forward(&mut d, q2.as_slice()).unwrap();
    sm.share_kinematics(&d, q2.as_slice());
    assert!(sm.mass_at(q2.as_slice(), &mut out));
    // Another arm's workspace is ignored.
    let ur5 = Model::shipped("ur5", &ModelOptions::default()).unwrap();
    let mut other = Data::new(&ur5);
    ur5.forward(&mut other, &[0.1; 6]).unwrap();
    sm.share_kinematics(&other, q1.as_slice());
    sm.share_kinematics(&d, &q1.as_slice()[..6]);
    assert_eq!(sm.gravity(&pose, &q2), fresh().gravity(&pose, &q2));
    // The kinematics of q1 shared under q2's name are used as given.
    model.forward(&mut d, q1.as_slice()).unwrap();
    sm.share_kinematics(&d, q2.as_slice());
    let g = sm.gravity(&pose, &q2);
    assert_eq!(g, fresh().gravity(&pose, &q1));
    assert_ne!(g, fresh().gravity(&pose, &q2));
}

#[wasm_bindgen_test(unsupported = test)]
fn a_serial_law_from_outside_is_handed_the_pose_by_name() {
    // What the Python package hands a law of its own (crates/py): each array by name, its
    // shape, and 3 x 3 matrices in column-major order.
    let mut p = any_pose();
    p.rotation = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]];
    p.rotation_d = [[-1.0, -2.0, -3.0], [-4.0, -5.0, -6.0], [-7.0, -8.0, -9.0]];
    p.omega = [0.1, 0.2, 0.3];
    p.e_o = [1.1, 1.2, 1.3];
    p.e_o_dot = [2.1, 2.2, 2.3];
    p.omega_t = [3.1, 3.2, 3.3];
    p.omega_t_dot = [4.1, 4.2, 4.3];
    p.torque = [5.1, 5.2, 5.3];
    p.m = 4;
    p.rows = [0, 1, 2, 5, 9, 9];
    let got = Serial::pose_arrays(&p);
    let want: Vec<(&str, (usize, usize), Vec<f64>)> = vec![
        (
            "R",
            (3, 3),
            vec![1.0, 4.0, 7.0, 2.0, 5.0, 8.0, 3.0, 6.0, 9.0],
        ),
        (
            "R_d",
            (3, 3),
            vec![-1.0, -4.0, -7.0, -2.0, -5.0, -8.0, -3.0, -6.0, -9.0],
        ),
        ("omega", (3, 1), vec![0.1, 0.2, 0.3]),
        ("e_o", (3, 1), vec![1.1, 1.2, 1.3]),
        ("e_o_dot", (3, 1), vec![2.1, 2.2, 2.3]),
        ("omega_t", (3, 1), vec![3.1, 3.2, 3.3]),
        ("omega_t_dot", (3, 1), vec![4.1, 4.2, 4.3]),
        ("torque", (3, 1), vec![5.1, 5.2, 5.3]),
        ("task_rows", (4, 1), vec![0.0, 1.0, 2.0, 5.0]),
    ];
    assert_eq!(got, want);
}

#[wasm_bindgen_test(unsupported = test)]
fn the_estimated_model_and_47_debug_with_their_arm_and_gains() {
    let (model, p_hat) = panda_estimate();
    let shown = format!("{:?}", SerialModel::new(model, &p_hat));
    assert!(shown.starts_with("SerialModel"), "{shown}");
    assert!(shown.contains("n: 7"), "{shown}");
    let p = ArmParams::preset("panda-free").unwrap();
    let law = SerialRobust::new(&p.controller, &PANDA_READY, 1e-3);
    let shown = format!("{law:?}");
    assert!(shown.starts_with("SerialRobust"), "{shown}");
    assert!(shown.contains("gamma"), "{shown}");
    assert!(shown.contains("q_rest"), "{shown}");
}

#[wasm_bindgen_test(unsupported = test)]
fn the_estimated_models_regressor_satisfies_property_3() {
    // W(q, qd, qd_r, qdd_r) p^ = M^ qdd_r + C^(q, qd) qd_r + G^ (docs/model.md §18.3), through
    // the Dynamics a law from outside is handed.
    let (model, p_hat) = panda_estimate();
    let sm = SerialModel::new(model, &p_hat);
    let pose = any_pose();
    let q = DVector::from_column_slice(&PANDA_READY).map(|v| v + 0.1);
    let qd = DVector::from_fn(7, |i, _| 0.3 - 0.1 * i as f64);
    let qd_r = DVector::from_fn(7, |i, _| 0.05 * i as f64 - 0.2);
    let qdd_r = DVector::from_fn(7, |i, _| 1.0 - 0.25 * i as f64);
    let w = sm.regressor(&pose, &q, &qd, &qd_r, &qdd_r);
    assert_eq!(w.shape(), (7, 70));
    let lhs = &w * sm.parameters();
    let rhs =
        sm.mass(&pose, &q) * &qdd_r + sm.coriolis(&pose, &q, &qd) * &qd_r + sm.gravity(&pose, &q);
    assert!(
        (&lhs - &rhs).norm() < 1e-10 * (1.0 + rhs.norm()),
        "W p^ = {lhs} against M^ qdd_r + C^ qd_r + G^ = {rhs}"
    );
}
