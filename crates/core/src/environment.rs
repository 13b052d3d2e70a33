//! The environment: a vertical, frictionless, one-sided wall at `x = x_w` (MODEL.md Section 5).
//!
//! `Fe1 = max(0, k_w (X1 - x_w) + b_w X1dot)` if `X1 > x_w`, else 0; `Fe2 = 0`, N.
//! `Fe` is the force the arm exerts on the wall; the force sensor reads it exactly.

use nalgebra::Vector2;

use crate::params::WallParams;

/// Contact force `Fe` (N) for the end-effector position `x` (m) and velocity `xdot` (m/s).
pub fn contact_force(w: &WallParams, x: &Vector2<f64>, xdot: &Vector2<f64>) -> Vector2<f64> {
    if !w.enabled || x[0] <= w.position {
        return Vector2::zeros();
    }
    let f = w.stiffness * (x[0] - w.position) + w.damping * xdot[0];
    Vector2::new(if f > 0.0 { f } else { 0.0 }, 0.0)
}
