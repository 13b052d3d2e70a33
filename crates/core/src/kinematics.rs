//! Kinematics of the planar two-link arm: forward kinematics (5), the Jacobian (6), its time
//! derivative (8), and the inverse kinematics of the initial pose (docs/model.md §1).
//!
//! Always evaluated with the true lengths: position and force are measured, not estimated.

use nalgebra::{Matrix2, Vector2};

use crate::error::SimError;
use crate::fastmath;
use crate::params::Elbow;

/// `|det J|` below this (m^2) is a singular pose.
pub const SINGULAR_DET: f64 = 1e-6;

/// Whether `det J` (m^2) marks a singular pose: `|det J| < 1e-6`, or not a number.
pub fn is_singular(det: f64) -> bool {
    !det.is_finite() || libm::fabs(det) < SINGULAR_DET
}

/// The sines and cosines of a pose, computed once (through [`fastmath`]) and shared by the
/// kinematics, the plant, the regressor and the controller.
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
    /// identities (two `sincos` calls instead of three); they agree with a direct evaluation
    /// to within a few ulps, and are the same bits on every target.
    #[inline(always)]
    pub fn new(q: &Vector2<f64>) -> Trig {
        let (s1, c1) = fastmath::sincos(q[0]);
        let (s2, c2) = fastmath::sincos(q[1]);
        Trig::of(s1, c1, s2, c2)
    }

    #[inline(always)]
    fn of(s1: f64, c1: f64, s2: f64, c2: f64) -> Trig {
        Trig {
            c1,
            s1,
            c2,
            s2,
            c12: c1 * c2 - s1 * s2,
            s12: s1 * c2 + c1 * s2,
        }
    }

    /// The trigonometry of `q + dq` from that of `q` (`self`), for the RK4 stages of one step:
    /// `sin(q + d) = sin q cos d + cos q sin d`, `cos(q + d) = cos q cos d - sin q sin d`, with
    /// the sine and cosine of the small `d` by their series (to `d^9` and `d^10`: truncation
    /// below 2^-64 relative for `|d| <= 1/16`). Within 2 ulp of [`Trig::new`] of `q + dq` (the
    /// tests check it on every target); a `|dq_i|` above 1/16 rad falls back to [`Trig::new`].
    #[inline(always)]
    pub fn shifted(&self, dq: &Vector2<f64>, q_new: &Vector2<f64>) -> Trig {
        if !(libm::fabs(dq[0]) <= SHIFT_MAX && libm::fabs(dq[1]) <= SHIFT_MAX) {
            return Trig::new(q_new);
        }
        let (sd1, cd1) = small_sincos(dq[0]);
        let (sd2, cd2) = small_sincos(dq[1]);
        Trig::of(
            self.s1 * cd1 + self.c1 * sd1,
            self.c1 * cd1 - self.s1 * sd1,
            self.s2 * cd2 + self.c2 * sd2,
            self.c2 * cd2 - self.s2 * sd2,
        )
    }
}

/// The largest angle step (rad) that [`Trig::shifted`] takes by the series.
pub const SHIFT_MAX: f64 = 0.0625;

/// `(sin d, cos d)` for `|d| <= 1/16` by their Taylor series (odd to `d^9`, even to `d^10`).
#[inline(always)]
fn small_sincos(d: f64) -> (f64, f64) {
    let z = d * d;
    let s =
        d + d * z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (1.0 / 362_880.0))));
    let c = 1.0
        + z * (-0.5
            + z * (1.0 / 24.0
                + z * (-1.0 / 720.0 + z * (1.0 / 40_320.0 + z * (-1.0 / 3_628_800.0)))));
    (s, c)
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
    #[inline(always)]
    pub fn forward(&self, t: &Trig) -> Vector2<f64> {
        Vector2::new(
            self.l1 * t.c1 + self.l2 * t.c12,
            self.l1 * t.s1 + self.l2 * t.s12,
        )
    }

    /// Jacobian `J = dX/dq`, m/rad. Eq. (6).
    #[inline(always)]
    pub fn jacobian(&self, t: &Trig) -> Matrix2<f64> {
        // The first column is (-X2, X1): the same bits as -l1 s1 - l2 s12 and l1 c1 + l2 c12.
        let x = self.forward(t);
        Matrix2::new(-x[1], -self.l2 * t.s12, x[0], self.l2 * t.c12)
    }

    /// `det J = l1 l2 sin q2`, m^2.
    pub fn det_jacobian(&self, t: &Trig) -> f64 {
        self.l1 * self.l2 * t.s2
    }

    /// Time derivative of the Jacobian along the motion `qd` (rad/s), m/(rad s). Eq. (8).
    #[inline(always)]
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
    inverse_from_det(m, m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)])
}

/// The inverse of a 2 x 2 matrix whose determinant `det` is known (`J`, with
/// `det J = l1 l2 sin q2`), `None` when `det` is zero or not finite.
#[inline(always)]
pub fn inverse_from_det(m: &Matrix2<f64>, det: f64) -> Option<Matrix2<f64>> {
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

/// Euclidean norm, the sum of squares in index order and its square root.
///
/// The root is `f64::sqrt`, IEEE 754's correctly rounded square root on every target (x86's
/// `sqrtsd`, wasm's `f64.sqrt`), so the same bits as `libm::sqrt`, which on x86 is an inline-asm
/// `sqrtsd` that the compiler cannot schedule and that, legacy-encoded inside AVX code, cost a
/// five-fold slowdown of the whole loop.
#[inline(always)]
pub fn norm<const N: usize>(v: &nalgebra::SVector<f64, N>) -> f64 {
    let mut s = 0.0;
    for x in v.iter() {
        s += x * x;
    }
    s.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series agrees with libm's sine and cosine to 2 epsilon of their own size over the
    /// whole range it serves, its largest step included, where the sine's last term, d^9 / 9!,
    /// is about 3 epsilon of sin d: the bound needs that term.
    #[test]
    fn small_sincos_agrees_with_libm_over_its_range() {
        let eps = |a: f64, b: f64| (a - b).abs() / (f64::EPSILON * b.abs());
        let (mut ws, mut wc) = (0.0f64, 0.0f64);
        for i in 1..=1000 {
            for sign in [1.0, -1.0] {
                let d = sign * SHIFT_MAX * f64::from(i) / 1000.0;
                let (s, c) = small_sincos(d);
                ws = ws.max(eps(s, libm::sin(d)));
                wc = wc.max(eps(c, libm::cos(d)));
            }
        }
        assert!(ws <= 2.0 && wc <= 2.0, "worst sin {ws}, cos {wc} epsilon");
    }
}
