//! The environment force `Fe`: what the arm exerts on its environment, felt by the plant as
//! `J^T Fe` in (1) and read by the force sensor. Three parts add up:
//!
//! - the wall (docs/model.md §5): vertical, frictionless, one-sided, at `x = x_w`:
//!   `Fe1 = max(0, k_w (X1 - x_w) + b_w X1dot)` if `X1 > x_w`, else 0; `Fe2 = 0`, N;
//! - a push (Section 14): `F_push(t) = force` for `start <= t < start + duration`, else 0;
//! - an external force from the caller of a [`crate::stepper::Stepper`] ([`External`]): the
//!   page's hands-on mode pulls the end effector through a spring and damper to the pointer.
//!
//! The wall's one-sidedness applies to the wall's part alone.

use nalgebra::Vector2;

use crate::params::{PushParams, WallParams};

/// Contact force of the wall `Fe` (N) for the end-effector position `x` (m) and velocity `xdot`
/// (m/s).
pub fn contact_force(w: &WallParams, x: &Vector2<f64>, xdot: &Vector2<f64>) -> Vector2<f64> {
    if !w.enabled || x[0] <= w.position {
        return Vector2::zeros();
    }
    let f = w.stiffness * (x[0] - w.position) + w.damping * xdot[0];
    Vector2::new(if f > 0.0 { f } else { 0.0 }, 0.0)
}

/// The push at time `t` (s), N; `None` outside `[start, start + duration)` (and always for a
/// zero duration).
pub fn push_force(p: &PushParams, t: f64) -> Option<Vector2<f64>> {
    (t >= p.start && t < p.start + p.duration).then(|| Vector2::new(p.force[0], p.force[1]))
}

/// A force on the end effector supplied by the caller of a stepper, evaluated at every RK4 stage
/// from the true state. It adds to `Fe` like a push (docs/model.md §14).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum External {
    /// None.
    #[default]
    None,
    /// A constant `Fe` contribution, N (the force the arm exerts: `(5, 0)` presses it towards -x).
    Force([f64; 2]),
    /// A spring and damper from `anchor` (m) to the end effector: the hand at `anchor` pulls the
    /// arm with `stiffness (anchor - X) - damping Xdot`, so `Fe` gains
    /// `stiffness (X - anchor) + damping Xdot`.
    Spring {
        /// Where the hand is, m.
        anchor: [f64; 2],
        /// Spring constant, N/m.
        stiffness: f64,
        /// Damper, N s/m.
        damping: f64,
    },
}

/// Something that adds to `Fe` at every RK4 stage: an [`External`] force, or [`NoForce`] (for
/// which the loop is compiled without the extra work).
pub trait ExternalForce {
    /// Its `Fe` contribution (N) at the end-effector position `x` (m) and velocity `xdot` (m/s),
    /// `None` when there is none.
    fn force(&self, x: &Vector2<f64>, xdot: &Vector2<f64>) -> Option<Vector2<f64>>;
}

/// No external force at all.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoForce;

impl ExternalForce for NoForce {
    #[inline(always)]
    fn force(&self, _: &Vector2<f64>, _: &Vector2<f64>) -> Option<Vector2<f64>> {
        None
    }
}

impl ExternalForce for External {
    #[inline]
    fn force(&self, x: &Vector2<f64>, xdot: &Vector2<f64>) -> Option<Vector2<f64>> {
        match *self {
            External::None => None,
            External::Force(f) => Some(Vector2::new(f[0], f[1])),
            External::Spring {
                anchor,
                stiffness,
                damping,
            } => Some(Vector2::new(
                stiffness * (x[0] - anchor[0]) + damping * xdot[0],
                stiffness * (x[1] - anchor[1]) + damping * xdot[1],
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand's spring and damper, per axis, with numbers worked by hand (docs/model.md §14):
    /// the arm exerts `k (X - anchor) + b Xdot` on the hand, so a hand at +x of the end
    /// effector (the pull towards +x) gives a negative `Fe1`, and a velocity towards the hand
    /// lessens it.
    #[test]
    fn the_hand_spring_is_the_force_the_arm_exerts_per_axis() {
        let hand = External::Spring {
            anchor: [0.5, -0.25],
            stiffness: 200.0,
            damping: 4.0,
        };
        let x = Vector2::new(0.375, 0.0);
        let xdot = Vector2::new(0.5, -2.0);
        let f = hand.force(&x, &xdot).unwrap_or_else(Vector2::zeros);
        // x: 200 (0.375 - 0.5) + 4 (0.5) = -25 + 2 = -23; y: 200 (0 + 0.25) + 4 (-2) = 50 - 8 = 42.
        assert_eq!(f, Vector2::new(-23.0, 42.0));
        assert_eq!(External::None.force(&x, &xdot), None);
        assert_eq!(
            External::Force([3.0, -1.5]).force(&x, &xdot),
            Some(Vector2::new(3.0, -1.5))
        );
    }
}
