//! The rotational impedance and the classical law of a URDF arm (docs/model.md §§18.6, 18.7,
//! 19): the new parameters are validated at the edge, naming field, value and range.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use impedance_core::apparent::{fit, Apparent, FIT_FROM_S};
use impedance_core::arm::{
    base_width, simulate_arm, ArmError, ArmExternal, ArmLoop, ArmParams, ArmStepper, Task,
    ARM_SPECS, PANDA_READY,
};
use impedance_core::control::SerialClassical;
use impedance_core::error::ParamError;
use impedance_core::multibody::{Data, Model};
use impedance_core::params::ControllerKind;
use nalgebra::{DMatrix, DVector};
use serde_json::json;
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn the_rotational_and_null_space_parameters_are_validated_at_the_edge() {
    let p = ArmParams::build("panda-free", &[]).unwrap();
    assert_eq!(p.impedance.rot_stiffness, [10.0; 3]);
    assert_eq!(p.impedance.rot_damping, [6.0; 3]);
    assert_eq!(p.impedance.rot_mass, [0.1; 3]);
    assert_eq!(p.controller.null_damping, 6.0);
    let set =
        |path: &str, v: serde_json::Value| ArmParams::build("panda-free", &[(path.into(), v)]);
    let p = set("impedance.rot_stiffness", json!([1.0, 2.0, 3.0])).unwrap();
    assert_eq!(p.impedance.rot_stiffness, [1.0, 2.0, 3.0]);
    for (path, value, field, bad) in [
        (
            "impedance.rot_stiffness",
            json!([1.0, -2.0, 3.0]),
            "impedance.rot_stiffness[1]",
            -2.0,
        ),
        (
            "impedance.rot_damping",
            json!([1.0, 2.0, 1e9]),
            "impedance.rot_damping[2]",
            1e9,
        ),
        (
            "impedance.rot_mass",
            json!([0.0, 1.0, 1.0]),
            "impedance.rot_mass[0]",
            0.0,
        ),
        (
            "controller.null_damping",
            json!(-1.0),
            "controller.null_damping",
            -1.0,
        ),
    ] {
        match set(path, value) {
            Err(ParamError::OutOfRange {
                field: f,
                value: v,
                range,
            }) => {
                assert_eq!(f, field);
                assert_eq!(v, bad);
                let spec = ARM_SPECS.iter().find(|s| s.path == path).unwrap();
                assert_eq!(range, spec.range, "{path}");
            }
            other => panic!("{path}: {other:?}"),
        }
    }
    // A wrong type or length names the field too.
    let e = set("impedance.rot_mass", json!([1.0, 1.0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("impedance.rot_mass"), "{e}");
    // Every new name has its unit for `impedance-lab params`.
    for (path, unit) in [
        ("impedance.rot_mass", "kg m^2"),
        ("impedance.rot_damping", "N m s/rad"),
        ("impedance.rot_stiffness", "N m/rad"),
        ("controller.null_damping", "N m s/rad"),
    ] {
        let spec = ARM_SPECS.iter().find(|s| s.path == path).unwrap();
        assert_eq!(spec.unit, unit);
    }
    // A document written before these names existed still reads, with the presets' values.
    let mut doc = serde_json::to_value(ArmParams::preset("panda-free").unwrap()).unwrap();
    let imp = doc["impedance"].as_object_mut().unwrap();
    imp.remove("rot_mass");
    imp.remove("rot_damping");
    imp.remove("rot_stiffness");
    doc["controller"]
        .as_object_mut()
        .unwrap()
        .remove("null_damping");
    let old: ArmParams = serde_json::from_value(doc).unwrap();
    assert_eq!(old, ArmParams::preset("panda-free").unwrap());
}

/// The arm at `q` with the parameters `p`: the task-space inertia
/// `Lambda = (J M^-1 J^T)^-1` of the first `rows` rows of `J` (`rows` x `rows`), `J` (all six rows)
/// and `M`.
fn task_inertia(
    model: &Model,
    p: &[f64],
    q: &[f64],
    rows: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = model.n();
    let mut d = Data::new(model);
    model.forward(&mut d, q).unwrap();
    model.jacobian(&mut d);
    model.crba(&mut d, p);
    let m = DMatrix::from_row_slice(n, n, &d.m);
    let j = DMatrix::from_row_slice(6, n, &d.j);
    let jt = j.rows(0, rows).into_owned();
    let minv = m.clone().try_inverse().unwrap();
    let lambda = (&jt * &minv * jt.transpose()).try_inverse().unwrap();
    (lambda, j, m)
}

fn classical_panda() -> ArmParams {
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.controller.kind = ControllerKind::Classical;
    p
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_law_runs_on_the_panda_with_its_own_terms() {
    let mut p = ArmParams::build(
        "panda-free",
        &[("controller.kind".into(), json!("classical"))],
    )
    .unwrap();
    p.sim.duration = 0.2;
    p.controller.torque_limit = None;
    // A posture away from the rest, so that the null-space term works.
    let mut rest = PANDA_READY.to_vec();
    rest[2] += 0.3;
    p.robot.q_rest = Some(rest);
    let run = simulate_arm(&p, None).unwrap();
    let n = run.n;
    for name in ["tm1", "tk1", "tn1", "tm7", "tk7", "tn7"] {
        assert!(run.col(name).is_some(), "{name} in {:?}", run.columns);
    }
    for name in ["tf1", "tg1", "u1", "ur1"] {
        assert!(run.col(name).is_none(), "{name}");
    }
    assert_eq!(run.width(), base_width(n) + 3 * n);
    let c = |s: &str| run.col(s).unwrap();
    let mut null_seen = 0.0f64;
    for i in 0..run.len() {
        let r = run.row(i);
        // No filter: the target is the desired position.
        for a in 0..3 {
            assert_eq!(r[c(&format!("xt{}", a + 1))], r[c(&format!("xd{}", a + 1))]);
        }
        for j in 1..=n {
            let (tm, tk, tn) = (
                r[c(&format!("tm{j}"))],
                r[c(&format!("tk{j}"))],
                r[c(&format!("tn{j}"))],
            );
            let tau = r[c(&format!("tau{j}"))];
            assert!(
                (tm + tk + tn - tau).abs() <= 1e-12 * (1.0 + tau.abs()),
                "row {i} joint {j}: {tm} + {tk} + {tn} != {tau}"
            );
            null_seen = null_seen.max(tn.abs());
        }
        assert_eq!(r[c("s1")], 0.0);
        assert_eq!(r[c("v")], 0.0);
    }
    assert!(null_seen > 1e-3, "the null-space term works: {null_seen}");
    // The CSV with its terms has the classical columns after eta.
    let csv = run.csv(true);
    let header = csv.lines().next().unwrap();
    assert!(header.contains("eta,tm1,"), "{header}");
    assert!(header.ends_with(",tn7"), "{header}");
    // The kind cannot switch to or from classical in a running loop (its columns).
    let mut st = ArmStepper::new(&p, None).unwrap();
    let mut robust = p.clone();
    robust.controller.kind = ControllerKind::Robust;
    let e = st.set_params(&robust).unwrap_err().to_string();
    assert!(e.contains("controller.kind"), "{e}");
}

#[wasm_bindgen_test(unsupported = test)]
fn the_null_space_term_leaves_the_task_force_alone() {
    // J#^T tau_null = Lambda J M^-1 tau_null = 0 (docs/model.md §19): the posture torque does
    // not reach the task space. Along a run of the circle, with the rest posture away.
    let mut p = classical_panda();
    p.plant.payload_mass = 0.0;
    p.controller.torque_limit = None;
    p.controller.null_stiffness = 50.0;
    let mut rest = PANDA_READY.to_vec();
    rest[0] += 0.4;
    rest[2] -= 0.3;
    p.robot.q_rest = Some(rest);
    let mut st = ArmStepper::new(&p, None).unwrap();
    let model = st.closed_loop().model().clone();
    let p_hat = st.closed_loop().p_hat().to_vec();
    let n = model.n();
    let mut rows = Vec::new();
    let mut checked = 0;
    for _ in 0..20 {
        st.advance(10, ArmExternal::None, &mut rows).unwrap();
        rows.clear();
        st.sample_now(ArmExternal::None, &mut rows).unwrap();
        let q = st.state()[..n].to_vec();
        let tn = st.closed_loop().out.control.terms.null.clone();
        let (lambda, j, m) = task_inertia(&model, &p_hat, &q, 6);
        let minv = m.try_inverse().unwrap();
        let back = &lambda * &j * &minv * &tn;
        let scale = tn.norm() * (&lambda * &j * &minv).norm();
        assert!(tn.norm() > 0.1, "a posture torque to check: {}", tn.norm());
        assert!(
            back.norm() < 1e-10 * scale,
            "J#^T tau_null = {back} against {scale}"
        );
        checked += 1;
    }
    assert_eq!(checked, 20);
}

/// Section 16's fit per axis of the linear system `Lambda xdd + Bd xdot + Kd x = -F_push(t)`
/// (the arm's own constant mass, the asked-for damping and stiffness), integrated and sampled
/// as the arm's run is: what the fit reads of a mass that is `Lambda`, coupling included.
fn fit_of_the_linear_system(p: &ArmParams, lambda: &DMatrix<f64>) -> [Apparent; 3] {
    let (dt, every) = (p.sim.dt, p.sim.record_every as usize);
    let steps = (p.sim.duration / dt).round() as usize;
    let inv = lambda.clone().try_inverse().unwrap();
    let push = |t: f64| {
        let on = t >= p.push.start && t < p.push.start + p.push.duration;
        if on {
            p.push.force
        } else {
            [0.0; 3]
        }
    };
    // State [x (offset from the held point), v]; the arm's offset is x.
    let f = |t: f64, s: &[f64; 6]| -> [f64; 6] {
        let fp = push(t);
        let rhs = DVector::from_fn(3, |a, _| {
            -fp[a] - p.impedance.damping[a] * s[3 + a] - p.impedance.stiffness[a] * s[a]
        });
        let acc = &inv * rhs;
        [s[3], s[4], s[5], acc[0], acc[1], acc[2]]
    };
    let mut s = [0.0; 6];
    let mut samples = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * dt;
        if k % every == 0 || k == steps {
            samples.push((t, s, push(t)));
        }
        let add = |s: &[f64; 6], d: &[f64; 6], h: f64| std::array::from_fn(|i| s[i] + h * d[i]);
        let k1 = f(t, &s);
        let k2 = f(t + dt / 2.0, &add(&s, &k1, dt / 2.0));
        let k3 = f(t + dt / 2.0, &add(&s, &k2, dt / 2.0));
        let k4 = f(t + dt, &add(&s, &k3, dt));
        s = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    std::array::from_fn(|a| {
        let rows: Vec<([f64; 3], f64)> = (1..samples.len() - 1)
            .filter(|&i| samples[i].0 >= FIT_FROM_S)
            .map(|i| {
                let (tp, sp, _) = samples[i - 1];
                let (tn, sn, _) = samples[i + 1];
                let (_, s, fp) = samples[i];
                let xdd = (sn[3 + a] - sp[3 + a]) / (tn - tp);
                ([-xdd, -s[3 + a], -s[a]], fp[a])
            })
            .collect();
        fit(&rows).unwrap()
    })
}

#[wasm_bindgen_test(unsupported = test)]
fn a_push_under_the_classical_law_gives_back_kd_and_the_arms_own_mass() {
    // docs/model.md §19's data point on the Panda: a perfect model, no friction, the tool held
    // (position task; the redundant joints held by the null-space term), a push. Section 16's
    // fit per axis gives back Kd and Bd, and the mass the fit reads of the arm's own task-space
    // inertia Lambda = (J M^-1 J^T)^-1, not Md. Within 10 % of the linear system's: Lambda
    // moves with the pose and Jdot qd is left out there (7 % along z, under 1 % along x and y
    // when last run).
    let mut p = classical_panda();
    p.robot.task = Some(Task::Position);
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    p.impedance.mass = [10.0; 3];
    p.impedance.stiffness = [150.0, 200.0, 250.0];
    p.impedance.damping = [40.0; 3];
    p.push.force = [3.0, -2.0, 2.5];
    p.push.start = 0.5;
    p.push.duration = 1.5;
    p.sim.duration = 3.0;
    p.sim.dt = 2.5e-4;
    p.sim.record_every = 4;
    let m = simulate_arm(&p, None).unwrap().metrics();
    let lp = ArmLoop::new(&p, None).unwrap();
    let (lambda, _, _) = task_inertia(lp.model(), lp.p_hat(), &PANDA_READY, 3);
    let linear = fit_of_the_linear_system(&p, &lambda);
    for (a, fit) in m.apparent_impedance.iter().enumerate() {
        let fit = fit.expect("the push determines the fit");
        let (kd, bd) = (p.impedance.stiffness[a], p.impedance.damping[a]);
        let want = linear[a];
        eprintln!(
            "axis {a}: {fit:?}; Lambda_aa = {}; the linear system's fit {want:?}",
            lambda[(a, a)]
        );
        assert!(fit.r2 > 0.99, "axis {a}: {fit:?}");
        assert!(
            (fit.stiffness - kd).abs() < 0.03 * kd,
            "axis {a}: {fit:?} against Kd = {kd}"
        );
        assert!(
            (fit.damping - bd).abs() < 0.06 * bd,
            "axis {a}: {fit:?} against Bd = {bd}"
        );
        assert!(
            (fit.mass - want.mass).abs() < 0.1 * want.mass,
            "axis {a}: {fit:?} against Lambda's {want:?}"
        );
        assert!(
            (fit.mass - p.impedance.mass[a]).abs() > 5.0,
            "not Md: {fit:?}"
        );
    }
}

/// The rotation vector of a rotation matrix near the identity (`log`, small angles exact to
/// third order: `vee(R - R^T) / 2 = sin(theta) k`, corrected by `theta / sin(theta)`).
fn log_small(r: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let v = [
        0.5 * (r[(2, 1)] - r[(1, 2)]),
        0.5 * (r[(0, 2)] - r[(2, 0)]),
        0.5 * (r[(1, 0)] - r[(0, 1)]),
    ];
    let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let k = if s > 0.0 { s.asin() / s } else { 1.0 };
    v.map(|x| x * k)
}

#[wasm_bindgen_test(unsupported = test)]
fn qp_ddot_is_the_derivative_of_qp_dot_under_a_torque() {
    // The rotational filter moves the target Exp(-y_o) R_d: its angular velocity and
    // acceleration enter Xp_dot and Xp_ddot (docs/model.md §18.6), so qp_ddot stays the exact
    // derivative of qp_dot (the redundant Panda and the square UR5, a torque and a force).
    for scenario in ["panda", "ur5"] {
        let mut p = ArmParams::preset("panda-free").unwrap();
        if scenario == "ur5" {
            p.robot.model = "ur5".into();
            p.robot.q0 = Some(vec![0.2, -1.0, 1.5, -0.5, 1.2, 0.3]);
        }
        p.robot.task = Some(Task::Pose);
        p.push.torque = [1.5, -1.0, 2.0];
        p.push.force = [2.0, 1.0, -1.0];
        p.push.duration = 10.0;
        p.sim.dt = 1e-4;
        let mut st = ArmStepper::new(&p, None).unwrap();
        let n = st.closed_loop().model().n();
        let mut rows = Vec::new();
        let mut seen = Vec::new();
        for _ in 0..3000 {
            st.advance(1, ArmExternal::None, &mut rows).unwrap();
            rows.clear();
            st.sample_now(ArmExternal::None, &mut rows).unwrap();
            let o = &st.closed_loop().out.control;
            seen.push((st.time(), o.qp_dot.clone(), o.qp_ddot.clone()));
        }
        let y_o = &st.state()[2 * n + 8..2 * n + 11];
        assert!(
            y_o.iter().all(|v| v.abs() > 1e-3),
            "the torque turns the target: {y_o:?}"
        );
        let (w1, w2, scale) = common::central_difference_errors(&seen);
        eprintln!(
            "{scenario}: qp_ddot against central differences: {w1:e} (h), {w2:e} (2h) of {scale}"
        );
        // An exact qp_ddot leaves an O(h^2) error that shrinks about 4 times from 2h to h (a
        // wrong one does not shrink); the torque's fast filter makes it larger than without
        // (1.5e-4 on the Panda when last run, against tests/arm.rs's 1e-4 bound).
        assert!(
            w1 < 5e-4 && w2 / w1 > 3.0,
            "{scenario}: qp_ddot against finite differences: {w1:e} (h), {w2:e} (2h)"
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_torque_push_gives_back_the_rotational_stiffness() {
    // (47) with a perfect model tracks Exp(-y_o) R_d, and the filter rests at
    // y_o = T / K_o: the tool turns by -T / K_o per world axis (small angles).
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    let k = [10.0, 20.0, 15.0];
    p.impedance.rot_stiffness = k;
    // Critically damped: 2 sqrt(K M).
    p.impedance.rot_damping =
        std::array::from_fn(|i| 2.0 * (k[i] * p.impedance.rot_mass[i]).sqrt());
    let torque = [0.3, -0.4, 0.2];
    p.push.torque = torque;
    p.push.start = 0.2;
    p.push.duration = 10.0;
    p.sim.duration = 2.5;
    let mut st = ArmStepper::new(&p, None).unwrap();
    let steps = (p.sim.duration / p.sim.dt).round() as u64;
    let mut rows = Vec::new();
    st.advance(steps, ArmExternal::None, &mut rows).unwrap();
    let lp = st.closed_loop();
    let model = lp.model();
    let n = model.n();
    let mut d = Data::new(model);
    model.forward(&mut d, &st.state()[..n]).unwrap();
    let r = d.tool.e;
    model.forward(&mut d, &PANDA_READY).unwrap();
    let r_d = d.tool.e;
    let angle = log_small(&(r * r_d.transpose()));
    for a in 0..3 {
        let want = -torque[a] / k[a];
        eprintln!("axis {a}: the tool turned {} rad, -T/K = {want}", angle[a]);
        assert!(
            (angle[a] - want).abs() < 0.03 * want.abs(),
            "axis {a}: {} rad against -T/K = {want}",
            angle[a]
        );
    }
    // The tool's position stays where it was held (no force).
    let x = lp.out.x;
    let xd = lp.out.xd;
    for a in 0..3 {
        assert!(
            (x[a] - xd[a]).abs() < 1e-3,
            "axis {a}: {x:?} against {xd:?}"
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn without_a_torque_the_rotational_filter_stays_exactly_at_rest() {
    // A force push, a wall: no torque enters, so y_o and y_o_dot stay exactly 0 and the
    // rotational target is R_d itself (the golden files keep their bits, tests/golden_arm.rs).
    for scenario in ["panda-free", "panda-table"] {
        let mut p = ArmParams::preset(scenario).unwrap();
        p.push.force = [3.0, -2.0, 1.0];
        p.push.start = 0.1;
        p.push.duration = 0.2;
        p.sim.duration = 0.5;
        let mut st = ArmStepper::new(&p, None).unwrap();
        let n = st.closed_loop().model().n();
        let mut rows = Vec::new();
        st.advance(500, ArmExternal::None, &mut rows).unwrap();
        let s = st.state();
        assert_eq!(s.len(), 2 * n + 14);
        assert!(
            s[2 * n + 8..].iter().all(|v| *v == 0.0),
            "{scenario}: {:?}",
            &s[2 * n + 8..]
        );
        assert!(
            s[2 * n..2 * n + 3].iter().any(|v| *v != 0.0),
            "the force filter moved"
        );
    }
}

/// Runs `p` and reads, at each of `times` (s, on the step grid), the joints `q`.
fn joints_at(p: &ArmParams, times: &[f64]) -> Vec<Vec<f64>> {
    let mut st = ArmStepper::new(p, None).unwrap();
    let n = st.closed_loop().model().n();
    let mut rows = Vec::new();
    let mut k = 0u64;
    times
        .iter()
        .map(|t| {
            let at = (t / p.sim.dt).round() as u64;
            st.advance(at - k, ArmExternal::None, &mut rows).unwrap();
            rows.clear();
            k = at;
            st.state()[..n].to_vec()
        })
        .collect()
}

/// The tool's rotation from the held `R_d` (rad, world frame) at each of `times`.
fn tool_turn_at(p: &ArmParams, times: &[f64]) -> Vec<[f64; 3]> {
    let lp = ArmLoop::new(p, None).unwrap();
    let model = lp.model();
    let mut d = Data::new(model);
    model.forward(&mut d, &PANDA_READY).unwrap();
    let r_d = d.tool.e;
    joints_at(p, times)
        .iter()
        .map(|q| {
            model.forward(&mut d, q).unwrap();
            log_small(&(d.tool.e * r_d.transpose()))
        })
        .collect()
}

#[wasm_bindgen_test(unsupported = test)]
fn a_torque_step_turns_the_tool_as_the_rotational_filter_does() {
    // (47) with a perfect model tracks Exp(-y_o) R_d, and y_o is the filter
    // M_o y'' + B_o y' + K_o y = T per world axis (docs/model.md §18.6): after a torque step the
    // tool's rotation vector is -T/K_o times the filter's step response, the closed form of
    // M_o, B_o and K_o (two axes underdamped, one overdamped). Ignoring rot_mass or
    // rot_damping changes the response by far more than the 1 % allowed.
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    p.impedance.rot_mass = [0.05, 0.1, 0.08];
    p.impedance.rot_damping = [0.8, 1.5, 3.0];
    p.impedance.rot_stiffness = [10.0, 20.0, 15.0];
    let torque = [0.3, -0.4, 0.3];
    p.push.torque = torque;
    p.push.start = 0.1;
    p.push.duration = 10.0;
    p.sim.duration = 1.0;
    let after = [0.02, 0.05, 0.1, 0.15, 0.25, 0.4, 0.8];
    let times: Vec<f64> = after.iter().map(|a| p.push.start + a).collect();
    let seen = tool_turn_at(&p, &times);
    let imp = &p.impedance;
    for (i, a) in after.iter().enumerate() {
        for ax in 0..3 {
            let fin = -torque[ax] / imp.rot_stiffness[ax];
            let want = fin
                * common::step_response(
                    imp.rot_mass[ax],
                    imp.rot_damping[ax],
                    imp.rot_stiffness[ax],
                    *a,
                );
            eprintln!(
                "{a} s after, axis {ax}: {} rad, the filter's {want}",
                seen[i][ax]
            );
            assert!(
                (seen[i][ax] - want).abs() < 0.01 * fin.abs(),
                "{a} s after the step, axis {ax}: the tool turned {} rad, the filter's closed form {want}",
                seen[i][ax]
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_rotational_damping_sets_the_decay_of_a_turn() {
    // The classical law with a perfect model closes Lambda (Xdd - Jdot qd) = F (docs/model.md
    // §19): strongly overdamped (B_o^2 >> K_o Lambda), the slow mode per rotational axis is
    // B_o y' + K_o y = 0 whatever the arm's coupled inertia, so a turn released decays as
    // exp(-K_o t / B_o) (within K_o Lambda / B_o^2: 1.4 % at most
    // when last run). Doubling B_o halves the rate.
    let mut p = classical_panda();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    // The translational axes overdamped too, so that their slow modes do not mix in.
    p.impedance.damping = [400.0; 3];
    let k = [10.0, 20.0, 15.0];
    p.impedance.rot_stiffness = k;
    p.push.torque = [1.0, -1.5, 1.2];
    p.push.start = 0.1;
    p.push.duration = 1.0;
    p.sim.duration = 2.5;
    // The hand's own inertia about its axis is a few 1e-3 kg m^2: B_o = 60 puts a pole near
    // -B_o / I = -3e4 1/s, inside RK4's stability region only for dt below about 9e-5 s (at
    // the preset's 1e-3 the wrist chatters against its effort limit).
    p.sim.dt = 5e-5;
    p.sim.record_every = 20;
    let release = p.push.start + p.push.duration;
    let (t1, t2) = (release + 0.2, release + 1.2);
    let mut rates = Vec::new();
    for b in [30.0, 60.0] {
        p.impedance.rot_damping = [b; 3];
        let seen = tool_turn_at(&p, &[t1, t2]);
        let rate: [f64; 3] = std::array::from_fn(|a| (seen[0][a] / seen[1][a]).ln() / (t2 - t1));
        for a in 0..3 {
            let want = k[a] / b;
            eprintln!(
                "B_o = {b}, axis {a}: decay rate {} 1/s, K_o/B_o = {want}",
                rate[a]
            );
            assert!(
                seen[0][a].abs() > 1e-3 && seen[0][a].signum() == seen[1][a].signum(),
                "B_o = {b}, axis {a}: a turn that decays without oscillating: {seen:?}"
            );
            assert!(
                (rate[a] - want).abs() < 0.03 * want,
                "B_o = {b}, axis {a}: the turn decays at {} 1/s, K_o/B_o = {want}",
                rate[a]
            );
        }
        rates.push(rate);
    }
    for (a, (b_once, b_twice)) in rates[0].iter().zip(&rates[1]).enumerate() {
        let ratio = b_once / b_twice;
        assert!(
            (ratio - 2.0).abs() < 0.04,
            "axis {a}: doubling B_o divides the rate by {ratio}, not 2"
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_null_damping_sets_the_null_space_response() {
    // On the redundant Panda (pose task, n = 7, one null direction N with J N = 0) the
    // classical law's posture torque acts alone along N: N^T (I - J^T J#^T) = N^T, so with the
    // task held s = N^T (q - q0) obeys m_N s'' + d_null s' + k_null s = k_null delta, with
    // m_N = N^T M N (docs/model.md §19). With the rest posture delta along N, s follows that
    // closed form for d_null and for 2 d_null (within 2 % of delta: N and M move with q).
    let mut p = classical_panda();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    p.controller.null_stiffness = 10.0;
    let lp = ArmLoop::new(&p, None).unwrap();
    let (_, j, m) = task_inertia(lp.model(), lp.p_hat(), &PANDA_READY, 6);
    // The null direction: (I - J+ J) e_k for the e_k it keeps most of, normalised.
    let jp = j.transpose() * (&j * j.transpose()).try_inverse().unwrap();
    let proj = DMatrix::<f64>::identity(7, 7) - &jp * &j;
    let col = (0..7)
        .max_by(|a, b| proj[(*a, *a)].total_cmp(&proj[(*b, *b)]))
        .unwrap();
    let nv = proj.column(col).normalize();
    assert!((&j * &nv).norm() < 1e-12, "J N = {}", (&j * &nv).norm());
    let m_n = (nv.transpose() * &m * &nv)[(0, 0)];
    let delta = 0.05;
    p.robot.q_rest = Some(
        PANDA_READY
            .iter()
            .enumerate()
            .map(|(i, q)| q + delta * nv[i])
            .collect(),
    );
    p.sim.duration = 2.0;
    let times = [0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5];
    for d in [6.0, 12.0] {
        p.controller.null_damping = d;
        let qs = joints_at(&p, &times);
        for (t, q) in times.iter().zip(&qs) {
            let s: f64 = (0..7).map(|i| nv[i] * (q[i] - PANDA_READY[i])).sum();
            let want = delta * common::step_response(m_n, d, p.controller.null_stiffness, *t);
            eprintln!("d_null = {d}, t = {t}: s = {s}, closed form {want} (m_N = {m_n})");
            assert!(
                (s - want).abs() < 0.02 * delta,
                "d_null = {d}, t = {t} s: s = {s} rad, the closed form of m_N = {m_n}: {want}"
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_hand_turned_away_turns_the_tool_as_springs_in_series() {
    // The hand holds the tool at R_A = Exp(phi_A) R_d with a rotational spring k_h (and a
    // damper): it exerts -k_h e_h on the tool, which drives the rotational filter as a torque
    // push does (docs/model.md §18.8). At rest the tool's turn theta from R_d satisfies
    // theta = -T/K_o with T = k_h (theta - phi_A): theta = k_h phi_A / (K_o + k_h) per axis
    // (small angles), springs in series.
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.plant.payload_mass = 0.0;
    p.trajectory.amplitude = [0.0; 3];
    let k = [10.0, 20.0, 15.0];
    p.impedance.rot_stiffness = k;
    p.sim.duration = 4.0;
    let lp = ArmLoop::new(&p, None).unwrap();
    let model = lp.model().clone();
    let mut d = Data::new(&model);
    model.forward(&mut d, &PANDA_READY).unwrap();
    let r_d = d.tool.e;
    let phi_a = nalgebra::Vector3::new(0.02, -0.03, 0.01);
    let r_a = impedance_core::arm::rotation::exp_so3(&phi_a) * r_d;
    let k_h = 5.0;
    let rows: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r_a[(i, j)]));
    let x0 = d.tool.r;
    let hand =
        impedance_core::arm::HandSpring::new([x0[0], x0[1], x0[2]], 0.0, 0.0, rows, k_h, 0.5)
            .unwrap();
    let mut st = ArmStepper::new(&p, None).unwrap();
    let steps = (p.sim.duration / p.sim.dt).round() as u64;
    let mut out = Vec::new();
    st.advance(steps, ArmExternal::Hand(hand), &mut out)
        .unwrap();
    model.forward(&mut d, &st.state()[..7]).unwrap();
    let turn = log_small(&(d.tool.e * r_d.transpose()));
    for a in 0..3 {
        let want = k_h * phi_a[a] / (k[a] + k_h);
        eprintln!(
            "axis {a}: the tool turned {} rad, springs in series {want}",
            turn[a]
        );
        assert!(
            (turn[a] - want).abs() < 0.02 * want.abs(),
            "axis {a}: {} rad against k_h phi_A / (K_o + k_h) = {want}",
            turn[a]
        );
    }
}

/// The smallest singular value of the first `rows` rows of `J` at the stepper's start.
fn sigma_min_at_start(p: &ArmParams, rows: usize) -> f64 {
    let st = ArmStepper::new(p, None).unwrap();
    let model = st.closed_loop().model().clone();
    let n = model.n();
    let q = st.state()[..n].to_vec();
    let mut d = Data::new(&model);
    model.forward(&mut d, &q).unwrap();
    model.jacobian(&mut d);
    let j = DMatrix::from_row_slice(6, n, &d.j)
        .rows(0, rows)
        .into_owned();
    let jjt = &j * j.transpose();
    jjt.symmetric_eigenvalues().min().sqrt()
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_law_stops_just_below_its_singular_threshold() {
    // docs/model.md §18.7: the task is singular when J J^T - sigma^2 I is not positive
    // definite, i.e. when J's smallest singular value is below robot.singular_threshold.
    for (task, rows) in [(Task::Position, 3), (Task::Pose, 6)] {
        let mut p = classical_panda();
        p.robot.task = Some(task);
        let s = sigma_min_at_start(&p, rows);
        assert!(s > 1e-3, "{task:?}: a regular start, sigma_min = {s}");
        let first_step = |threshold: f64| {
            let mut p = p.clone();
            p.robot.singular_threshold = threshold;
            let mut rows = Vec::new();
            ArmStepper::new(&p, None).and_then(|mut st| st.advance(1, ArmExternal::None, &mut rows))
        };
        assert!(
            first_step(0.999 * s).is_ok(),
            "{task:?}: {:?}",
            first_step(0.999 * s)
        );
        match first_step(1.001 * s) {
            Err(ArmError::Singular { t, threshold, .. }) => {
                assert_eq!(t, 0.0);
                assert_eq!(threshold, 1.001 * s);
            }
            other => panic!("{task:?}: singular at sigma_min = {s}, got {other:?}"),
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_law_balances_its_force_reference_with_the_stiffness() {
    // At rest with the exact model, J^T (Kd e + F_ref) + null = 0 with J of full row rank gives
    // Kd (x_d - x) + F_ref = 0 (docs/model.md §19): the tool settles at x_d + F_ref / Kd.
    let mut p = classical_panda();
    p.plant.payload_mass = 0.0;
    p.controller.torque_limit = None;
    p.robot.task = Some(Task::Position);
    p.trajectory.amplitude = [0.0; 3];
    p.impedance.force_reference = [3.0, -2.0, 5.0];
    p.sim.duration = 4.0;
    let run = simulate_arm(&p, None).unwrap();
    let last = run.row(run.len() - 1);
    for a in 0..3 {
        let x = last[run.col(&format!("x{}", a + 1)).unwrap()];
        let xd = last[run.col(&format!("xd{}", a + 1)).unwrap()];
        let want = p.impedance.force_reference[a] / p.impedance.stiffness[a];
        assert!(
            (x - xd - want).abs() < 0.02 * want.abs(),
            "axis {a}: x - x_d = {} against F_ref / Kd = {want}",
            x - xd
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_law_has_no_null_space_torque_on_a_square_task() {
    // With as many task rows as joints (the UR5's pose), I - J^T J#^T = 0: the law computes no
    // posture torque, even with a rest posture away from the start.
    let mut p = classical_panda();
    p.robot.model = "ur5".into();
    p.robot.q0 = Some(vec![0.2, -1.0, 1.5, -0.5, 1.2, 0.3]);
    p.robot.q_rest = Some(vec![0.6, -1.0, 1.5, -0.5, 1.2, 0.3]);
    p.robot.task = Some(Task::Pose);
    p.controller.null_stiffness = 50.0;
    p.sim.duration = 0.2;
    let run = simulate_arm(&p, None).unwrap();
    assert_eq!(run.n, 6);
    for i in 0..run.len() {
        for j in 1..=6 {
            assert_eq!(
                run.row(i)[run.col(&format!("tn{j}")).unwrap()],
                0.0,
                "row {i}"
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_classical_law_debugs_with_its_gains() {
    let p = classical_panda();
    let law = SerialClassical::new(&p.impedance, &p.controller, &PANDA_READY, 1e-3);
    let shown = format!("{law:?}");
    assert!(shown.starts_with("SerialClassical"), "{shown}");
    assert!(shown.contains("k_null"), "{shown}");
    assert!(shown.contains("stiffness"), "{shown}");
}
