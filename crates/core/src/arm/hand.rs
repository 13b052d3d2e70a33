//! [`HandSpring`]: a hand holding the tool through a spring-damper in position and in
//! orientation (docs/model.md §18.8), validated once when it is made. What the tool exerts on
//! the hand, world frame:
//!
//! ```text
//! F = k (p - A) + b p_dot                          N     (k N/m, b N s/m)
//! T = k_o e_h + b_o w,   e_h = vee(E - E^T) / 2    N m   (k_o N m/rad, b_o N m s/rad)
//! E = R R_A^T                                      the tool's rotation from the hand's
//! ```
//!
//! `e_h = sin(theta) k` is the angle-axis error of §18.6 (the tool turned by `theta` about
//! `k` from the hand's orientation `R_A`), so the hand turns the tool back with `-T` as the
//! spring pulls it back with `-F`; `w` is the tool's angular velocity, rad/s.

use nalgebra::{Matrix3, Vector3};

use crate::error::{ParamError, Range};

/// A hand holding the tool: the spring-damper of the module's formulas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandSpring {
    anchor: [f64; 3],
    stiffness: f64,
    damping: f64,
    rotation: [[f64; 3]; 3],
    rot_stiffness: f64,
    rot_damping: f64,
}

const fn closed(min: f64, max: f64) -> Range {
    Range {
        min,
        max,
        min_exclusive: false,
    }
}

/// The anchor's coordinates, m.
pub const HAND_ANCHOR: Range = closed(-10.0, 10.0);
/// The spring's stiffness, N/m.
pub const HAND_STIFFNESS: Range = closed(0.0, 1e5);
/// Its damping, N s/m.
pub const HAND_DAMPING: Range = closed(0.0, 1e4);
/// The rotational spring's stiffness, N m/rad.
pub const HAND_ROT_STIFFNESS: Range = closed(0.0, 1e4);
/// Its damping, N m s/rad.
pub const HAND_ROT_DAMPING: Range = closed(0.0, 1e3);
/// How far `R_A^T R_A` may be from the identity (largest entry), and `det R_A` from 1.
pub const HAND_ROTATION_TOLERANCE: Range = closed(0.0, 1e-9);

fn check(field: &str, v: f64, range: Range) -> Result<(), ParamError> {
    if !v.is_finite() {
        return Err(ParamError::NotFinite {
            field: field.into(),
            value: v,
        });
    }
    if !range.contains(v) {
        return Err(ParamError::OutOfRange {
            field: field.into(),
            value: v,
            range,
        });
    }
    Ok(())
}

impl HandSpring {
    /// The hand at `anchor` (m, world frame) with the orientation `rotation` (row-major, a
    /// rotation matrix: `R^T R = I` and `det R = 1` within 1e-9), springs `stiffness` (N/m)
    /// and `rot_stiffness` (N m/rad), dampers `damping` (N s/m) and `rot_damping` (N m s/rad).
    /// An error names the field (`hand.anchor[1]`, `hand.rotation`, ...), its value and range.
    pub fn new(
        anchor: [f64; 3],
        stiffness: f64,
        damping: f64,
        rotation: [[f64; 3]; 3],
        rot_stiffness: f64,
        rot_damping: f64,
    ) -> Result<HandSpring, ParamError> {
        for (i, a) in anchor.iter().enumerate() {
            check(&format!("hand.anchor[{i}]"), *a, HAND_ANCHOR)?;
        }
        check("hand.stiffness", stiffness, HAND_STIFFNESS)?;
        check("hand.damping", damping, HAND_DAMPING)?;
        check("hand.rot_stiffness", rot_stiffness, HAND_ROT_STIFFNESS)?;
        check("hand.rot_damping", rot_damping, HAND_ROT_DAMPING)?;
        for (i, row) in rotation.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                check(&format!("hand.rotation[{i}][{k}]"), *v, closed(-1.0, 1.0))?;
            }
        }
        let r = Matrix3::from_fn(|i, k| rotation[i][k]);
        let gap = (r.transpose() * r - Matrix3::identity()).abs().max();
        let det = r.determinant();
        let off = gap.max((det - 1.0).abs());
        check("hand.rotation", off, HAND_ROTATION_TOLERANCE)?;
        Ok(HandSpring {
            anchor,
            stiffness,
            damping,
            rotation,
            rot_stiffness,
            rot_damping,
        })
    }

    /// The force the tool at `p` moving at `pdot` exerts on the hand, N.
    pub fn force(&self, p: &Vector3<f64>, pdot: &Vector3<f64>) -> Vector3<f64> {
        let a = Vector3::new(self.anchor[0], self.anchor[1], self.anchor[2]);
        (p - a) * self.stiffness + pdot * self.damping
    }

    /// The torque the tool of rotation `r` turning at `w` exerts on the hand, N m.
    pub fn torque(&self, r: &Matrix3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
        let ra = Matrix3::from_fn(|i, k| self.rotation[i][k]);
        let e = r * ra.transpose();
        let e_h = Vector3::new(
            0.5 * (e[(2, 1)] - e[(1, 2)]),
            0.5 * (e[(0, 2)] - e[(2, 0)]),
            0.5 * (e[(1, 0)] - e[(0, 1)]),
        );
        e_h * self.rot_stiffness + w * self.rot_damping
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn the_hand_spring_is_worked_out_by_hand() {
        // The hand at (0.4, 0.1, 0.35) m holding the identity; the tool at (0.5, 0.1, 0.3) m
        // moving at (0.01, 0, 0) m/s, turned by 0.1 rad about z, turning at (0.2, 0, -0.5)
        // rad/s. F = 100 (0.1, 0, -0.05) + 5 (0.01, 0, 0) = (10.05, 0, -5) N;
        // e_h = (0, 0, sin 0.1), T = 3 e_h + 0.4 w = (0.08, 0, 3 sin 0.1 - 0.2) N m.
        let h = HandSpring::new([0.4, 0.1, 0.35], 100.0, 5.0, I3, 3.0, 0.4).unwrap();
        let f = h.force(&Vector3::new(0.5, 0.1, 0.3), &Vector3::new(0.01, 0.0, 0.0));
        let want = [10.05, 0.0, -5.0];
        for a in 0..3 {
            assert!((f[a] - want[a]).abs() < 1e-12, "F = {f:?}");
        }
        let (s, c) = (0.1f64.sin(), 0.1f64.cos());
        let r = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let t = h.torque(&r, &Vector3::new(0.2, 0.0, -0.5));
        let want = [0.08, 0.0, 3.0 * 0.099_833_416_646_828_15 - 0.2];
        for a in 0..3 {
            assert!((t[a] - want[a]).abs() < 1e-15, "T = {t:?} against {want:?}");
        }
        // Held away from the identity: the hand at R_z(0.1) holding a tool at R_z(0.1) exerts
        // no torque; a tool turned back to the identity is turned by -0.1 about z.
        let ra = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let h = HandSpring::new([0.0; 3], 0.0, 0.0, ra, 3.0, 0.0).unwrap();
        assert!(h.torque(&r, &Vector3::zeros()).norm() < 1e-16);
        let t = h.torque(&Matrix3::identity(), &Vector3::zeros());
        assert!(
            (t[2] + 3.0 * s).abs() < 1e-15 && t[0] == 0.0 && t[1] == 0.0,
            "{t:?}"
        );
    }

    #[test]
    fn bad_hand_parameters_name_the_field_the_value_and_the_range() {
        let ok = |a, k, b, r, ko, bo| HandSpring::new(a, k, b, r, ko, bo);
        let named = |e: ParamError| match e {
            ParamError::OutOfRange { field, value, .. } => (field, value),
            ParamError::NotFinite { field, value } => (field, value),
            other => panic!("{other:?}"),
        };
        let cases: [(Result<HandSpring, ParamError>, &str, f64); 6] = [
            (
                ok([0.0, 11.0, 0.0], 1.0, 1.0, I3, 1.0, 1.0),
                "hand.anchor[1]",
                11.0,
            ),
            (
                ok([0.0; 3], -1.0, 1.0, I3, 1.0, 1.0),
                "hand.stiffness",
                -1.0,
            ),
            (
                ok([0.0; 3], 1.0, 1.0, I3, 2e4, 1.0),
                "hand.rot_stiffness",
                2e4,
            ),
            (
                ok([0.0; 3], 1.0, 1.0, I3, 1.0, -0.5),
                "hand.rot_damping",
                -0.5,
            ),
            (
                ok([0.0; 3], 1.0, f64::NAN, I3, 1.0, 1.0),
                "hand.damping",
                f64::NAN,
            ),
            (
                ok(
                    [0.0; 3],
                    1.0,
                    1.0,
                    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
                    1.0,
                    1.0,
                ),
                "hand.rotation",
                2.0,
            ),
        ];
        for (r, field, value) in cases {
            let (f, v) = named(r.unwrap_err());
            assert_eq!(f, field);
            assert!(v == value || (v.is_nan() && value.is_nan()), "{field}: {v}");
        }
        // A matrix that is not a rotation (a shear) is refused too, with its distance.
        let shear = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let (f, v) = named(ok([0.0; 3], 1.0, 1.0, shear, 1.0, 1.0).unwrap_err());
        assert_eq!(f, "hand.rotation");
        assert!((v - 0.1).abs() < 1e-12, "{v}");
    }
}
