//! The rigid-body model of URDF arms (docs/model.md §18), checked against itself by finite
//! differences and against the planar closed form, on every target (Pinocchio is the reference
//! in `scripts/pinocchio_check.py`): Property 3 for `W` with random parameters, Property 2, `J` as
//! the derivative of the tool pose, `Jdot` as the derivative of `J`, and the paper's arm as a URDF
//! giving the planar arm's `M`, `C qd` and `G`.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::Rng;
use impedance_core::dynamics::Body;
use impedance_core::kinematics::Trig;
use impedance_core::multibody::{Data, Model, ModelOptions};
use impedance_core::regressor::{
    coriolis_times, gravity_from_params, inertia_from_params, param_vector,
};
use nalgebra::Vector2;
use wasm_bindgen_test::wasm_bindgen_test;

const CASES: usize = 60;

fn arms() -> Vec<Model> {
    ["panda", "ur5"]
        .iter()
        .map(|n| Model::shipped(n, &ModelOptions::default()).unwrap())
        .collect()
}

fn random(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n).map(|_| rng.range(lo, hi)).collect()
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// `M(q) a + C(q, v) b + G(q)` from the model's own algorithms with parameters `p`.
fn mcg(
    model: &Model,
    data: &mut Data,
    p: &[f64],
    q: &[f64],
    v: &[f64],
    b: &[f64],
    a: &[f64],
) -> Vec<f64> {
    let n = model.n();
    model.forward(data, q).unwrap();
    let mut out = vec![0.0; n];
    model.christoffel(data, p, v, b, a, true, &mut out).unwrap();
    out
}

#[wasm_bindgen_test(unsupported = test)]
fn property_3_holds_for_any_parameters() {
    let mut rng = Rng::new(31);
    for model in arms() {
        let n = model.n();
        let mut data = Data::new(&model);
        for _ in 0..CASES {
            let q = random(&mut rng, n, -3.0, 3.0);
            let (v, b, a) = (
                random(&mut rng, n, -2.0, 2.0),
                random(&mut rng, n, -2.0, 2.0),
                random(&mut rng, n, -5.0, 5.0),
            );
            let p = random(&mut rng, 10 * n, -1.0, 1.0);
            let expect = mcg(&model, &mut data, &p, &q, &v, &b, &a);
            model.regressor(&mut data, &v, &b, &a).unwrap();
            let wp: Vec<f64> = (0..n)
                .map(|i| (0..10 * n).map(|k| data.w[i * 10 * n + k] * p[k]).sum())
                .collect();
            let err: Vec<f64> = wp.iter().zip(&expect).map(|(x, y)| x - y).collect();
            assert!(
                max_abs(&err) <= 1e-12 * max_abs(&expect).max(1.0),
                "{}: {err:?}",
                model.name
            );
            // With qd_r = qd the Christoffel form is RNEA.
            let mut tau = vec![0.0; n];
            model.rnea(&mut data, &p, &v, &a, &mut tau).unwrap();
            let same = mcg(&model, &mut data, &p, &q, &v, &v, &a);
            let d: Vec<f64> = tau.iter().zip(&same).map(|(x, y)| x - y).collect();
            assert!(max_abs(&d) <= 1e-12 * max_abs(&tau).max(1.0));
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn property_2_and_c_is_christoffel() {
    let mut rng = Rng::new(32);
    for model in arms() {
        let n = model.n();
        let mut data = Data::new(&model);
        for _ in 0..CASES {
            let q = random(&mut rng, n, -3.0, 3.0);
            let v = random(&mut rng, n, -2.0, 2.0);
            let h = 1e-6;
            let m_at = |data: &mut Data, s: f64| {
                let qs: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + s * b).collect();
                model.forward(data, &qs).unwrap();
                model.crba(data, &model.p);
                data.m.clone()
            };
            let mp = m_at(&mut data, h);
            let mm = m_at(&mut data, -h);
            model.forward(&mut data, &q).unwrap();
            let mut c = vec![0.0; n * n];
            model
                .coriolis_matrix(&mut data, &model.p, &v, &mut c)
                .unwrap();
            let mdot: Vec<f64> = mp
                .iter()
                .zip(&mm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            let scale = max_abs(&mdot);
            for i in 0..n {
                for j in 0..n {
                    let s =
                        mdot[i * n + j] - 2.0 * c[i * n + j] + mdot[j * n + i] - 2.0 * c[j * n + i];
                    assert!(
                        s.abs() <= 1e-7 * scale,
                        "{}: (Mdot - 2C) not skew at {i},{j}: {s}",
                        model.name
                    );
                }
            }
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn j_and_jdot_are_derivatives() {
    let mut rng = Rng::new(33);
    for model in arms() {
        let n = model.n();
        let mut data = Data::new(&model);
        for _ in 0..CASES {
            let q = random(&mut rng, n, -3.0, 3.0);
            let v = random(&mut rng, n, -2.0, 2.0);
            let h = 1e-6;
            let at = |data: &mut Data, s: f64| {
                let qs: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + s * b).collect();
                model.forward(data, &qs).unwrap();
                model.jacobian(data);
                (data.tool, data.j.clone())
            };
            let (tp, jp) = at(&mut data, h);
            let (tm, jm) = at(&mut data, -h);
            let (_, j) = at(&mut data, 0.0);
            model.jacobian_dot(&mut data, &v).unwrap();
            for r in 0..3 {
                let jv: f64 = (0..n).map(|i| j[r * n + i] * v[i]).sum();
                let fd = (tp.r[r] - tm.r[r]) / (2.0 * h);
                assert!(
                    (jv - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "{}: linear row {r}",
                    model.name
                );
            }
            // The angular velocity: [w]x = Rdot R^T.
            let rdot = (tp.e - tm.e) / (2.0 * h);
            let wx = rdot * data.tool.e.transpose();
            let w_fd = [wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]];
            for r in 0..3 {
                let jw: f64 = (0..n).map(|i| j[(r + 3) * n + i] * v[i]).sum();
                assert!(
                    (jw - w_fd[r]).abs() <= 1e-7 * (1.0 + jw.abs()),
                    "{}: angular row {r}",
                    model.name
                );
            }
            for k in 0..6 * n {
                let fd = (jp[k] - jm[k]) / (2.0 * h);
                assert!(
                    (data.jdot[k] - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "{}: Jdot[{k}]",
                    model.name
                );
            }
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_paper_arm_as_a_urdf_is_the_planar_arm() {
    let model = Model::shipped("paper-arm", &ModelOptions::default()).unwrap();
    assert_eq!(model.n(), 2);
    let body = Body {
        l1: 0.38,
        l2: 0.29,
        m1: 1.4,
        m2: 0.8,
        g: 9.8,
    };
    let pv = param_vector(&body);
    let mut data = Data::new(&model);
    let mut rng = Rng::new(34);
    for _ in 0..200 {
        let q = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let qd = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let qr = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let trig = Trig::new(&q);
        model.forward(&mut data, q.as_slice()).unwrap();
        model.crba(&mut data, &model.p);
        let m = inertia_from_params(&pv, &trig);
        for i in 0..2 {
            for j in 0..2 {
                assert!((data.m[i * 2 + j] - m[(i, j)]).abs() < 1e-14, "M");
            }
        }
        let mut tau = [0.0; 2];
        model
            .christoffel(
                &mut data,
                &model.p,
                qd.as_slice(),
                qr.as_slice(),
                &[0.0, 0.0],
                true,
                &mut tau,
            )
            .unwrap();
        let planar = coriolis_times(&pv, &trig, &qd, &qr) + gravity_from_params(&pv, &trig);
        for i in 0..2 {
            assert!(
                (tau[i] - planar[i]).abs() < 1e-13,
                "C qd_r + G: {tau:?} against {planar:?}"
            );
        }
        model.jacobian(&mut data);
        let x = [
            body.l1 * trig.c1 + body.l2 * trig.c12,
            body.l1 * trig.s1 + body.l2 * trig.s12,
        ];
        assert!((data.tool.r.x - x[0]).abs() < 1e-15 && (data.tool.r.y - x[1]).abs() < 1e-15);
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn regressor_products_equal_those_of_the_formed_w() {
    let mut rng = Rng::new(35);
    for model in arms() {
        let n = model.n();
        let mut data = Data::new(&model);
        for _ in 0..CASES {
            let q = random(&mut rng, n, -3.0, 3.0);
            let (v, b, a, s) = (
                random(&mut rng, n, -2.0, 2.0),
                random(&mut rng, n, -2.0, 2.0),
                random(&mut rng, n, -5.0, 5.0),
                random(&mut rng, n, -1.0, 1.0),
            );
            model.forward(&mut data, &q).unwrap();
            model.regressor(&mut data, &v, &b, &a).unwrap();
            let w = data.w.clone();
            let wts: Vec<f64> = (0..10 * n)
                .map(|k| (0..n).map(|i| w[i * 10 * n + k] * s[i]).sum())
                .collect();
            let wwts: Vec<f64> = (0..n)
                .map(|i| (0..10 * n).map(|k| w[i * 10 * n + k] * wts[k]).sum())
                .collect();
            let (mut got_t, mut got) = (vec![0.0; 10 * n], vec![0.0; n]);
            model
                .regressor_products(&mut data, &v, &b, &a, &s, &mut got_t, &mut got)
                .unwrap();
            for k in 0..10 * n {
                assert!(
                    (got_t[k] - wts[k]).abs() <= 1e-12 * max_abs(&wts).max(1.0),
                    "{}: W^T s[{k}]",
                    model.name
                );
            }
            for i in 0..n {
                assert!(
                    (got[i] - wwts[i]).abs() <= 1e-12 * max_abs(&wwts).max(1.0),
                    "{}: W W^T s[{i}]",
                    model.name
                );
            }
        }
    }
}

/// The plant's `M` (docs/model.md §18's payload): a CRBA of the parameters with a point mass
/// added to the last body equals the URDF's `M` plus `Model::add_point_mass`, for masses and
/// offsets (tool frame) of either sign, to rounding.
#[wasm_bindgen_test(unsupported = test)]
fn a_point_mass_adds_m_jc_transpose_jc() {
    let mut rng = Rng::new(47);
    for model in arms() {
        let n = model.n();
        let mut data = Data::new(&model);
        for case in 0..CASES {
            let q = random(&mut rng, n, -3.0, 3.0);
            let mass = rng.range(0.1, 5.0);
            let offset = if case % 3 == 0 {
                [0.0; 3]
            } else {
                [
                    rng.range(-0.2, 0.2),
                    rng.range(-0.2, 0.2),
                    rng.range(-0.2, 0.2),
                ]
            };
            let mut p = model.p.clone();
            let payload = model.payload(mass, &offset);
            for (k, v) in payload.iter().enumerate() {
                p[10 * (n - 1) + k] += v;
            }
            model.forward(&mut data, &q).unwrap();
            model.jacobian(&mut data);
            model.crba(&mut data, &p);
            let want = data.m.clone();
            model.crba(&mut data, &model.p);
            let base = data.m.clone();
            let mut got = base.clone();
            model.add_point_mass(&data, mass, &offset, &mut got);
            let diff: Vec<f64> = got.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                max_abs(&diff) <= 1e-13 * max_abs(&want),
                "{} case {case}: |M(p + payload) - (M(p) + m Jc^T Jc)| = {:e}",
                model.name,
                max_abs(&diff)
            );
            // The payload's share is far above the difference: the term is what closes it.
            let share: Vec<f64> = want.iter().zip(&base).map(|(a, b)| a - b).collect();
            assert!(
                max_abs(&share) > 1e6 * max_abs(&diff),
                "{} case {case}",
                model.name
            );
            for i in 0..n {
                for k in 0..n {
                    assert_eq!(got[i * n + k].to_bits(), got[k * n + i].to_bits());
                }
            }
        }
    }
}
