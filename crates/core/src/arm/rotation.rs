//! The rotational impedance filter's target (docs/model.md §18.6): `R~d = Exp(-y_o) R_d` with
//! its exact angular velocity and acceleration (world frame), from the filter state `y_o`
//! (rad), `y_o_dot` (rad/s) and `y_o_ddot` (rad/s^2).
//!
//! With `phi = -y_o` and `theta = |phi|`, `d/dt Exp(phi) = [J_l(phi) phi_dot]x Exp(phi)` with the
//! left Jacobian of SO(3)
//!
//! ```text
//! J_l(phi) = I + a(theta) [phi]x + b(theta) [phi]x^2,
//! a = (1 - cos theta) / theta^2,  b = (theta - sin theta) / theta^3
//! w   = J_l(phi) phi_dot
//!     = phi_dot + a phi x phi_dot + b phi x (phi x phi_dot)
//! w'  = J_l(phi) phi_ddot + (d/dt J_l) phi_dot
//! (d/dt J_l) phi_dot = (phi . phi_dot) (a~ phi x phi_dot + b~ phi x (phi x phi_dot))
//!                      + b phi_dot x (phi x phi_dot)
//! a~ = a'(theta) / theta = sin theta / theta^3 - 2 (1 - cos theta) / theta^4
//! b~ = b'(theta) / theta = (1 - cos theta) / theta^4 - 3 (theta - sin theta) / theta^5
//! ```
//!
//! (`d/dt a(theta) = a'(theta) (phi . phi_dot) / theta`, and the two terms with
//! `phi_dot x phi_dot` vanish.) Below `theta = 0.2` the coefficients are their Taylor series
//! (the first term left out below 1e-12 relative), so that nothing divides by a small angle;
//! above, `1 - cos theta = 2 sin^2(theta / 2)` avoids one cancellation, and the closed forms
//! meet the series to about 1e-11 relative.

use nalgebra::{Matrix3, Vector3};

use crate::multibody::spatial::skew;

/// Below this angle (rad) the coefficients are Taylor series.
const SMALL: f64 = 0.2;

/// `(sin t / t, a, b, a~, b~)` of the module's formulas at `t = theta`.
fn coefficients(t: f64) -> (f64, f64, f64, f64, f64) {
    if t < SMALL {
        let t2 = t * t;
        let t4 = t2 * t2;
        let t6 = t4 * t2;
        (
            1.0 - t2 / 6.0 + t4 / 120.0 - t6 / 5040.0,
            0.5 - t2 / 24.0 + t4 / 720.0 - t6 / 40320.0,
            1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t6 / 362880.0,
            -1.0 / 12.0 + t2 / 180.0 - t4 / 6720.0 + t6 / 453600.0,
            -1.0 / 60.0 + t2 / 1260.0 - t4 / 60480.0 + t6 / 4989600.0,
        )
    } else {
        let s = libm::sin(t);
        let h = libm::sin(0.5 * t);
        let one_c = 2.0 * h * h;
        let t2 = t * t;
        let t3 = t2 * t;
        let t4 = t2 * t2;
        let t5 = t4 * t;
        (
            s / t,
            one_c / t2,
            (t - s) / t3,
            s / t3 - 2.0 * one_c / t4,
            one_c / t4 - 3.0 * (t - s) / t5,
        )
    }
}

/// `Exp(phi) = I + sin(theta)/theta [phi]x + a [phi]x^2` (Rodrigues).
pub fn exp_so3(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (sinc, a, _, _, _) = coefficients(libm::sqrt(phi.dot(phi)));
    let k = skew(phi);
    Matrix3::identity() + k * sinc + k * k * a
}

/// The modified rotational target `R~d = Exp(-y) R_d` and its angular velocity and
/// acceleration in the world frame (rad/s, rad/s^2), from the filter's `y`, `y_dot`, `y_ddot`.
/// With all three zero, exactly `(R_d, 0, 0)`: a run without an external torque keeps its bits.
pub fn rotational_target(
    r_d: &Matrix3<f64>,
    y: &[f64; 3],
    y_dot: &[f64; 3],
    y_ddot: &[f64; 3],
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    if y.iter().chain(y_dot).chain(y_ddot).all(|v| *v == 0.0) {
        return (*r_d, Vector3::zeros(), Vector3::zeros());
    }
    let phi = -Vector3::new(y[0], y[1], y[2]);
    let pd = -Vector3::new(y_dot[0], y_dot[1], y_dot[2]);
    let pdd = -Vector3::new(y_ddot[0], y_ddot[1], y_ddot[2]);
    let (sinc, a, b, at, bt) = coefficients(libm::sqrt(phi.dot(&phi)));
    let k = skew(&phi);
    let rot = (Matrix3::identity() + k * sinc + k * k * a) * r_d;
    let jl = |v: &Vector3<f64>| v + phi.cross(v) * a + phi.cross(&phi.cross(v)) * b;
    let w = jl(&pd);
    let pxpd = phi.cross(&pd);
    let w_dot = jl(&pdd) + (pxpd * at + phi.cross(&pxpd) * bt) * phi.dot(&pd) + pd.cross(&pxpd) * b;
    (rot, w, w_dot)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth path of the filter state and its two derivatives at `t`.
    fn path(t: f64, scale: f64) -> [[f64; 3]; 3] {
        let f = |w: f64, p: f64| {
            let (s, c) = libm::sincos(w * t + p);
            [s, w * c, -w * w * s]
        };
        let (x, y, z) = (f(1.3, 0.2), f(2.1, 1.0), f(0.7, -0.5));
        let c = |d: usize, v: f64| if d == 0 { v } else { 0.0 };
        std::array::from_fn(|d| {
            [
                scale * (c(d, 0.4) + x[d]),
                scale * (0.3 * y[d] - c(d, 0.2)),
                scale * 0.8 * z[d],
            ]
        })
    }

    #[test]
    fn the_target_velocity_and_acceleration_are_the_derivatives_of_the_target() {
        // Large angles (closed forms), small ones (series), and angles that cross theta = 0.2.
        let r_d = exp_so3(&Vector3::new(0.3, -0.2, 0.5));
        for scale in [1.0, 0.01, 0.2] {
            let h = 1e-5;
            for k in 0..50 {
                let t = 0.1 * k as f64;
                let at = |t: f64| {
                    let [y, yd, ydd] = path(t, scale);
                    rotational_target(&r_d, &y, &yd, &ydd)
                };
                let (r, w, w_dot) = at(t);
                let (rp, wp, _) = at(t + h);
                let (rm, wm, _) = at(t - h);
                // [w]x = R' R^T.
                let rd = (rp - rm) / (2.0 * h);
                let wx = rd * r.transpose();
                let fd_w = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
                let fd_wd = (wp - wm) / (2.0 * h);
                assert!(
                    (fd_w - w).norm() < 1e-8 * (1.0 + w.norm()),
                    "{scale} {t}: {w} {fd_w}"
                );
                assert!(
                    (fd_wd - w_dot).norm() < 1e-7 * (1.0 + w_dot.norm()),
                    "{scale} {t}: {w_dot} {fd_wd}"
                );
                // R~d is a rotation.
                assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn the_series_and_the_closed_forms_meet_at_the_switch() {
        let below = coefficients(SMALL * (1.0 - 1e-12));
        let above = coefficients(SMALL);
        let pairs = [
            (below.0, above.0),
            (below.1, above.1),
            (below.2, above.2),
            (below.3, above.3),
            (below.4, above.4),
        ];
        for (i, (s, c)) in pairs.iter().enumerate() {
            assert!(
                (s - c).abs() < 1e-10 * c.abs(),
                "coefficient {i}: {s} against {c}"
            );
        }
    }

    #[test]
    fn no_rotation_is_exactly_the_held_target() {
        let r_d = exp_so3(&Vector3::new(0.3, -0.2, 0.5));
        let (r, w, wd) = rotational_target(&r_d, &[0.0; 3], &[0.0; 3], &[0.0; 3]);
        assert_eq!(r, r_d);
        assert_eq!(w, Vector3::zeros());
        assert_eq!(wd, Vector3::zeros());
    }
}
