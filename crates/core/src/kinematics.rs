//! Kinematics of the planar two-link arm: forward kinematics (5), the Jacobian (6), its time
//! derivative (8), and the inverse kinematics of the initial pose (MODEL.md Section 1).
//!
//! Always evaluated with the true lengths: position and force are measured, not estimated.

use nalgebra::{Matrix2, Vector2};

use crate::error::SimError;
use crate::params::Elbow;

/// `|det J|` below this (m^2) is a singular pose.
pub const SINGULAR_DET: f64 = 1e-6;

/// Whether `det J` (m^2) marks a singular pose: `|det J| < 1e-6`, or not a number.
pub fn is_singular(det: f64) -> bool {
    !det.is_finite() || libm::fabs(det) < SINGULAR_DET
}

/// The sines and cosines of a pose, computed once (through `libm`) and shared by the kinematics,
/// the plant, the regressor and the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    /// cos q1
    pub c1: f64,
    /// sin q1
    pub s1: f64,
    /// cos q2
    pub c2: f64,
    /// sin q2
    pub s2: f64,
    /// cos(q1 + q2)
    pub c12: f64,
    /// sin(q1 + q2)
    pub s12: f64,
}

impl Trig {
    /// The trigonometry of `q` (rad). `cos(q1 + q2)` and `sin(q1 + q2)` come from the angle-sum
    /// identities (two `libm::sincos` calls instead of three); they agree with a direct evaluation
    /// to within a few ulps, and are the same bits on every target.
    pub fn new(q: &Vector2<f64>) -> Trig {
        let (s1, c1) = libm::sincos(q[0]);
        let (s2, c2) = libm::sincos(q[1]);
        let c12 = c1 * c2 - s1 * s2;
        let s12 = s1 * c2 + c1 * s2;
        Trig {
            c1,
            s1,
            c2,
            s2,
            c12,
            s12,
        }
    }
}

/// Link lengths, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Links {
    /// Link 1, m.
    pub l1: f64,
    /// Link 2, m.
    pub l2: f64,
}

impl Links {
    /// End-effector position `X = [l1 c1 + l2 c12, l1 s1 + l2 s12]`, m. Eq. (5).
    pub fn forward(&self, t: &Trig) -> Vector2<f64> {
        Vector2::new(
            self.l1 * t.c1 + self.l2 * t.c12,
            self.l1 * t.s1 + self.l2 * t.s12,
        )
    }

    /// Jacobian `J = dX/dq`, m/rad. Eq. (6).
    pub fn jacobian(&self, t: &Trig) -> Matrix2<f64> {
        Matrix2::new(
            -self.l1 * t.s1 - self.l2 * t.s12,
            -self.l2 * t.s12,
            self.l1 * t.c1 + self.l2 * t.c12,
            self.l2 * t.c12,
        )
    }

    /// `det J = l1 l2 sin q2`, m^2.
    pub fn det_jacobian(&self, t: &Trig) -> f64 {
        self.l1 * self.l2 * t.s2
    }

    /// Time derivative of the Jacobian along the motion `qd` (rad/s), m/(rad s). Eq. (8).
    pub fn jacobian_dot(&self, t: &Trig, qd: &Vector2<f64>) -> Matrix2<f64> {
        let w12 = qd[0] + qd[1];
        Matrix2::new(
            -self.l1 * t.c1 * qd[0] - self.l2 * t.c12 * w12,
            -self.l2 * t.c12 * w12,
            -self.l1 * t.s1 * qd[0] - self.l2 * t.s12 * w12,
            -self.l2 * t.s12 * w12,
        )
    }

    /// Joint angles (rad) that put the end effector at `x` (m), with the chosen elbow.
    ///
    /// `D = (x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2)`; `|D| > 1` is unreachable (an error, never a
    /// NaN). Elbow up: `q2 = -acos D`; down: `q2 = +acos D`; then
    /// `q1 = atan2(y, x) - atan2(l2 sin q2, l1 + l2 cos q2)`.
    pub fn inverse(&self, x: [f64; 2], elbow: Elbow) -> Result<Vector2<f64>, SimError> {
        let (l1, l2) = (self.l1, self.l2);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let d = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&d) {
            return Err(SimError::Unreachable {
                x: x[0],
                y: x[1],
                distance: libm::sqrt(r2),
                reach_min: libm::fabs(l1 - l2),
                reach_max: l1 + l2,
            });
        }
        let a = libm::acos(d);
        let q2 = match elbow {
            Elbow::Up => -a,
            Elbow::Down => a,
        };
        let q1 = libm::atan2(x[1], x[0]) - libm::atan2(l2 * libm::sin(q2), l1 + l2 * libm::cos(q2));
        Ok(Vector2::new(q1, q2))
    }
}

/// The inverse of a 2 x 2 matrix by its closed form, `None` when the determinant is zero or not
/// finite. Written out so that the operations (and so the bits) are fixed on every target.
pub fn inverse2(m: &Matrix2<f64>) -> Option<Matrix2<f64>> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    Some(Matrix2::new(
        m[(1, 1)] * inv,
        -m[(0, 1)] * inv,
        -m[(1, 0)] * inv,
        m[(0, 0)] * inv,
    ))
}

/// Euclidean norm through `libm::sqrt`.
pub fn norm<const N: usize>(v: &nalgebra::SVector<f64, N>) -> f64 {
    let mut s = 0.0;
    for x in v.iter() {
        s += x * x;
    }
    libm::sqrt(s)
}
