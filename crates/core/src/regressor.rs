//! The linear parameterisation of Property 3 and Table 3:
//! `M(q) qdd_r + C(q, qd) qd_r + G(q) = W(q, qd, qd_r, qdd_r) p`, with the parameter vector (59)
//! `p = [m2 l2^2, m2 l1 l2, (m1 + m2) l1^2, m2 l2 g, (m1 + m2) l1 g]`.
//!
//! Two forms (MODEL.md Section 3): the Christoffel regressor (default, consistent with the
//! skew-symmetric `C` that the stability proof needs) and the regressor printed in Table 3 (the
//! factorisation `C'`, which equals `C` only when `qd_r = qd`).

use nalgebra::{SMatrix, SVector, Vector2};

use crate::dynamics::Body;
use crate::kinematics::Trig;
use crate::params::RegressorForm;

/// The regressor `W`, 2 x 5.
pub type Regressor = SMatrix<f64, 2, 5>;
/// The parameter vector `p` of (59), 5 x 1.
pub type ParamVector = SVector<f64, 5>;

/// `p` of (59): `[m2 l2^2, m2 l1 l2, (m1 + m2) l1^2, m2 l2 g, (m1 + m2) l1 g]`.
pub fn param_vector(b: &Body) -> ParamVector {
    ParamVector::from([
        b.m2 * b.l2 * b.l2,
        b.m2 * b.l1 * b.l2,
        (b.m1 + b.m2) * b.l1 * b.l1,
        b.m2 * b.l2 * b.g,
        (b.m1 + b.m2) * b.l1 * b.g,
    ])
}

/// `W(q, qd, qd_r, qdd_r)` of Property 3 in the chosen form.
pub fn regressor(
    form: RegressorForm,
    t: &Trig,
    qd: &Vector2<f64>,
    qd_r: &Vector2<f64>,
    qdd_r: &Vector2<f64>,
) -> Regressor {
    let (c2, s2) = (t.c2, t.s2);
    let w11 = qdd_r[0] + qdd_r[1];
    let w12 = match form {
        RegressorForm::Christoffel => {
            c2 * (2.0 * qdd_r[0] + qdd_r[1]) - s2 * (qd[1] * qd_r[0] + (qd[0] + qd[1]) * qd_r[1])
        }
        RegressorForm::Table3 => {
            2.0 * c2 * qdd_r[0] + c2 * qdd_r[1] - s2 * qd[1] * qd_r[1] - 2.0 * s2 * qd[0] * qd_r[1]
        }
    };
    let w22 = c2 * qdd_r[0] + s2 * qd[0] * qd_r[0];
    Regressor::from_row_slice(&[
        w11, w12, qdd_r[0], t.c12, t.c1, //
        w11, w22, 0.0, t.c12, 0.0,
    ])
}

/// The inertia matrix built from a parameter vector: `M11 = p3 + p1 + 2 p2 c2`,
/// `M12 = p1 + p2 c2`, `M22 = p1`, kg m^2. This is the `M^` of (47) and (34).
pub fn inertia_from_params(p: &ParamVector, t: &Trig) -> nalgebra::Matrix2<f64> {
    let m12 = p[0] + p[1] * t.c2;
    nalgebra::Matrix2::new(p[2] + p[0] + 2.0 * p[1] * t.c2, m12, m12, p[0])
}
