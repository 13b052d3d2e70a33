//! docs/model.md §16 by hand: the apparent impedance fitted to runs built in the test, whose
//! answer is known. The arm rests at `q = 0` (so `X_dot = J qd = 0`), the force is a chosen
//! impedance of the analytic desired trajectory, and the fit must give that impedance back;
//! with noise it must equal an independent least-squares solution (nalgebra's SVD). Also the
//! window (`t >= 0.2 s`, the end samples dropped), an axis without force, an ill-conditioned
//! and a constant force.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{made_run, Made, Rng};
use impedance_core::apparent::{apparent_impedance, fit, Apparent, FIT_FROM_S};
use impedance_core::trajectory::desired;
use impedance_core::{Params, Run, Scenario};
use nalgebra::{DMatrix, DVector};
use wasm_bindgen_test::wasm_bindgen_test;

/// The force of impedance `(m, b, k)` per axis against the desired trajectory, with the arm at
/// rest at `x` (so `Xdd = X_dot = 0`): `F = m Xdd_d + b Xd_dot + k (Xd - x) + F_ref`.
fn made(p: &Params, times: &[f64], imp: [[f64; 3]; 2], x: impl Fn(f64) -> [f64; 2]) -> Run {
    let f_ref = [p.impedance.force_reference, 0.0];
    made_run(p.clone(), times, |t| {
        let d = desired(&p.trajectory, t);
        let x = x(t);
        let fe = [0, 1].map(|i| {
            let [m, b, k] = imp[i];
            m * d.a[i] + b * d.v[i] + k * (d.x[i] - x[i]) + f_ref[i]
        });
        Made {
            x,
            fe,
            ..Made::default()
        }
    })
}

/// `n + 1` times `0, h, ..., n h`.
fn grid(n: usize, h: f64) -> Vec<f64> {
    (0..=n).map(|k| k as f64 * h).collect()
}

fn assert_fit(a: Option<Apparent>, want: [f64; 3], tol: f64, what: &str) {
    let a = a.unwrap_or_else(|| panic!("{what}: no fit"));
    for (got, w) in [a.mass, a.damping, a.stiffness].into_iter().zip(want) {
        assert!(
            (got - w).abs() <= tol * w.abs().max(1.0),
            "{what}: {a:?}, want {want:?}"
        );
    }
}

/// A force that is exactly an impedance gives it back, on both axes, with r2 = 1, and a force
/// reference along x is taken off first.
#[wasm_bindgen_test(unsupported = test)]
fn an_exact_impedance_is_given_back() {
    let imp = [[1.5, 40.0, 250.0], [0.5, 10.0, 50.0]];
    for f_ref in [0.0, 2.0] {
        let mut p = Params::preset(Scenario::Paper1);
        p.impedance.force_reference = f_ref;
        let fit = apparent_impedance(&made(&p, &grid(128, 1.0 / 64.0), imp, |_| [0.0, 0.0]));
        for (axis, want) in imp.into_iter().enumerate() {
            assert_fit(
                fit[axis],
                want,
                1e-9,
                &format!("axis {axis}, F_ref {f_ref}"),
            );
            assert!(
                (fit[axis].unwrap().r2 - 1.0).abs() < 1e-12,
                "{:?}",
                fit[axis]
            );
        }
    }
}

/// The fit uses the samples with t >= 0.2 s but the first and the last: with samples at
/// 0.1 .. 0.5 s that is exactly three rows (0.2, 0.3, 0.4 s), enough for the three unknowns;
/// from 0.2 s on but the last dropped it is two, too few.
#[wasm_bindgen_test(unsupported = test)]
fn the_window_starts_at_0_2_s_and_drops_the_end_samples() {
    assert_eq!(FIT_FROM_S, 0.2);
    let p = Params::preset(Scenario::Paper1);
    let imp = [[1.5, 40.0, 250.0], [0.5, 10.0, 50.0]];
    let fit = apparent_impedance(&made(&p, &[0.1, 0.2, 0.3, 0.4, 0.5], imp, |_| [0.0; 2]));
    assert_fit(fit[0], imp[0], 1e-6, "three rows");
    let fit = apparent_impedance(&made(&p, &[0.2, 0.3, 0.4, 0.5], imp, |_| [0.0; 2]));
    assert_eq!(fit, [None, None], "two rows");
    // A force before 0.2 s alone is no data.
    let only_early = made(&p, &grid(40, 0.005), imp, |_| [0.0; 2]);
    assert_eq!(apparent_impedance(&only_early), [None, None]);
}

/// An axis without force is not determined; the other one still is.
#[wasm_bindgen_test(unsupported = test)]
fn an_axis_without_force_is_not_determined() {
    let p = Params::preset(Scenario::Paper1);
    let fit = apparent_impedance(&made(
        &p,
        &grid(64, 1.0 / 32.0),
        [[1.0, 60.0, 100.0], [0.0, 0.0, 0.0]],
        |_| [0.0; 2],
    ));
    assert_fit(fit[0], [1.0, 60.0, 100.0], 1e-9, "x");
    assert_eq!(fit[1], None, "no force along y");
}

/// A desired motion of 10 nm makes the mass and damping columns of the normal matrix some
/// 1e-14 of the stiffness column: invertible, but its reciprocal condition number is below
/// 1e-12, so not determined; 1 mm of motion determines it.
#[wasm_bindgen_test(unsupported = test)]
fn an_ill_conditioned_fit_is_not_determined() {
    let imp = [[1.0, 60.0, 100.0], [1.0, 60.0, 100.0]];
    let mut p = Params::preset(Scenario::Paper1);
    p.trajectory.amplitude = [1e-8, 1e-8];
    let fit = apparent_impedance(&made(&p, &grid(64, 1.0 / 32.0), imp, |_| [0.0; 2]));
    assert_eq!(fit, [None, None]);
    p.trajectory.amplitude = [1e-3, 1e-3];
    let fit = apparent_impedance(&made(&p, &grid(64, 1.0 / 32.0), imp, |_| [0.0; 2]));
    assert_fit(fit[0], imp[0], 1e-6, "1 mm");
}

/// A constant force (the arm held 1 cm off a moving target, a pure stiffness) is fitted
/// exactly, and its r2, 1 - SS_res / SS_tot with SS_tot = 0, is reported as 0: not determined.
#[wasm_bindgen_test(unsupported = test)]
fn a_constant_force_has_r2_zero() {
    let p = Params::preset(Scenario::Paper1);
    let tr = p.trajectory.clone();
    let run = made(
        &p,
        &grid(64, 1.0 / 32.0),
        [[0.0, 0.0, 250.0]; 2],
        move |t| {
            let d = desired(&tr, t);
            [d.x[0] - 0.01, d.x[1] - 0.01]
        },
    );
    assert!(run.samples.iter().all(|s| s.fe[0] == run.samples[0].fe[0]));
    let a = apparent_impedance(&run)[0].expect("a fit");
    assert!((a.stiffness - 250.0).abs() < 1e-6, "{a:?}");
    assert_eq!(a.r2, 0.0, "{a:?}");
    assert!(!a.is_determined());
}

/// With noise on the force the fit is the least-squares solution: nalgebra's SVD of the same
/// regressors gives the same impedance and r2, computed here from its residuals.
#[wasm_bindgen_test(unsupported = test)]
fn a_noisy_force_is_fitted_by_least_squares() {
    let p = Params::preset(Scenario::Paper1);
    let times = grid(256, 1.0 / 64.0);
    let mut rng = Rng::new(16);
    let noise: Vec<f64> = times.iter().map(|_| rng.range(-0.5, 0.5)).collect();
    let clean = made(&p, &times, [[1.0, 60.0, 100.0]; 2], |t| [0.01 * t, 0.0]);
    let mut run = clean.clone();
    for (s, n) in run.samples.iter_mut().zip(&noise) {
        s.fe[0] += n;
    }
    let a = apparent_impedance(&run)[0].expect("a fit");
    // The same rows by hand: interior samples from 0.2 s, regressors (Xdd_d, Xd_dot, Xd - x).
    let rows: Vec<usize> = (1..times.len() - 1)
        .filter(|&i| times[i] >= FIT_FROM_S)
        .collect();
    let phi = DMatrix::from_fn(rows.len(), 3, |r, c| {
        let s = &run.samples[rows[r]];
        let d = desired(&p.trajectory, s.t);
        [d.a[0], d.v[0], d.x[0] - s.x[0]][c]
    });
    let y = DVector::from_fn(rows.len(), |r, _| run.samples[rows[r]].fe[0]);
    let theta = phi.clone().svd(true, true).solve(&y, 1e-14).unwrap();
    for (got, want) in [a.mass, a.damping, a.stiffness].iter().zip(theta.iter()) {
        assert!(
            (got - want).abs() < 1e-8 * want.abs().max(1.0),
            "{a:?} against {theta}"
        );
    }
    let res = &y - &phi * &theta;
    let mean = y.mean();
    let ss_tot: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    let r2 = 1.0 - res.norm_squared() / ss_tot;
    assert!((a.r2 - r2).abs() < 1e-10, "r2 {} against {r2}", a.r2);
    assert!(r2 > 0.5 && r2 < 0.999, "the noise shows in r2: {r2}");
}

/// Rows `(phi, y)` of the orthogonal design `+-s e_k` whose least-squares answer is `theta`
/// exactly, with the residual `r[i]` added to row i's force.
fn orthogonal_rows(s: f64, theta: [f64; 3], r: [f64; 6]) -> Vec<([f64; 3], f64)> {
    (0..6)
        .map(|i| {
            let mut phi = [0.0; 3];
            phi[i / 2] = if i % 2 == 0 { s } else { -s };
            (phi, phi[i / 2] * theta[i / 2] + r[i])
        })
        .collect()
}

/// The reciprocal condition number does not depend on the regressors' units: the same exact
/// impedance with regressors in micro-units, units or mega-units is determined and given back.
#[wasm_bindgen_test(unsupported = test)]
fn the_fit_does_not_depend_on_the_regressors_units() {
    let theta = [1.5, 40.0, 250.0];
    for s in [1e-6, 1.0, 1e6] {
        let a = fit(&orthogonal_rows(s, theta, [0.0; 6]));
        assert_fit(a, theta, 1e-12, &format!("regressors of {s}"));
    }
}

/// With residuals orthogonal to the regressors the fit keeps theta, and r2 is the textbook
/// 1 - SS_res / SS_tot of those residuals.
#[wasm_bindgen_test(unsupported = test)]
fn r2_is_one_minus_the_residuals_share() {
    let r = [0.1, 0.1, -0.1, -0.1, 0.2, 0.2];
    let rows = orthogonal_rows(1.0, [2.0, 3.0, 5.0], r);
    let a = fit(&rows).expect("a fit");
    assert_fit(Some(a), [2.0, 3.0, 5.0], 1e-12, "orthogonal residuals");
    let ys: Vec<f64> = rows.iter().map(|(_, y)| *y).collect();
    let mean = ys.iter().sum::<f64>() / 6.0;
    let ss_tot: f64 = ys.iter().map(|y| (y - mean) * (y - mean)).sum();
    let ss_res: f64 = r.iter().map(|e| e * e).sum();
    assert!((a.r2 - (1.0 - ss_res / ss_tot)).abs() < 1e-12, "{a:?}");
}

/// A force with nothing to explain has r2 = 0, never NaN or infinite: a zero force, a negative
/// constant force, and a force whose variance is below `f64::EPSILON` times its mean square
/// (1000 N varying by 1e-7 N).
#[wasm_bindgen_test(unsupported = test)]
fn a_force_without_variance_has_r2_zero_whatever_its_sign() {
    let zero = orthogonal_rows(1.0, [0.0; 3], [0.0; 6]);
    let negative = orthogonal_rows(1.0, [0.0; 3], [-3.0; 6]);
    let flat: Vec<([f64; 3], f64)> = (0..40)
        .map(|i| {
            let t = i as f64 / 40.0;
            let wiggle = if i % 2 == 0 { 1e-7 } else { -1e-7 };
            ([1.0 + t, t * t, 1.0 - t * t * t], 1000.0 + wiggle)
        })
        .collect();
    for (what, rows) in [("zero", zero), ("-3 N", negative), ("1000 N +- 1e-7", flat)] {
        let a = fit(&rows).unwrap_or_else(|| panic!("{what}: no fit"));
        assert_eq!(a.r2, 0.0, "{what}: {a:?}");
    }
}
