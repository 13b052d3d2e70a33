//! The task space of a URDF arm (docs/model.md §18): the pose error and its exact derivative,
//! and the reference joint velocity `qp_dot` of (21) with its exact derivative `qp_ddot` (22), by
//! `J^-1` when the task is square and by `J+ = J^T (J J^T)^-1` with a null-space posture when the
//! arm is redundant.

use nalgebra::{Matrix3, Vector3};

use crate::multibody::linalg::{cholesky, cholesky_solve, lu, lu_solve};

/// `vee(A - A^T) / 2` of a 3x3 matrix: the axial vector of its skew part.
#[inline(always)]
pub fn vee_skew(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (a[(2, 1)] - a[(1, 2)]),
        0.5 * (a[(0, 2)] - a[(2, 0)]),
        0.5 * (a[(1, 0)] - a[(0, 1)]),
    )
}

/// The orientation error `e_o = vee(E - E^T) / 2` with `E = R_t R^T` (the angle-axis error
/// `sin(theta) k`, world frame), and its exact time derivative
/// `e_o' = vee(E' - E'^T) / 2` with `E' = [w_t - E w]x E`, for the tool's rotation `r` turning
/// at `w` and the target `r_t` turning at `w_t` (rad/s, world frame).
pub fn orientation_error(
    r_t: &Matrix3<f64>,
    w_t: &Vector3<f64>,
    r: &Matrix3<f64>,
    w: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let e = r_t * r.transpose();
    let d = crate::multibody::spatial::skew(&(w_t - e * w)) * e;
    (vee_skew(&e), vee_skew(&d))
}

/// Why the reference velocity could not be formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TaskError {
    /// The task Jacobian's smallest singular value is below the threshold.
    Singular,
}

/// The reference joint velocity and its derivative (docs/model.md §18), in `qp_dot` and
/// `qp_ddot` (n each), from the task Jacobian `j` and `jdot` (m x n, row-major, m <= 6, m <= n),
/// `xp_dot` and `xp_ddot` (m). When `m < n`, `z = -k_null (q - q_rest)` is the null-space velocity
/// and `qp_dot = J^T (J J^T)^-1 (Xp_dot - J z) + z`; `scratch` holds `3 n` numbers.
#[allow(clippy::too_many_arguments)]
pub fn reference_velocity(
    j: &[f64],
    jdot: &[f64],
    m: usize,
    n: usize,
    xp_dot: &[f64],
    xp_ddot: &[f64],
    q: &[f64],
    qd: &[f64],
    q_rest: &[f64],
    k_null: f64,
    singular_threshold: f64,
    qp_dot: &mut [f64],
    qp_ddot: &mut [f64],
    scratch: &mut [f64],
) -> Result<(), TaskError> {
    // The Panda's pose task (m = 6, n = 7) as a copy whose loops the compiler unrolls for the
    // constant sizes: the same operations in the same order, the same bits.
    if m == 6 && n == 7 {
        return reference_velocity_of(
            j,
            jdot,
            6,
            7,
            xp_dot,
            xp_ddot,
            q,
            qd,
            q_rest,
            k_null,
            singular_threshold,
            qp_dot,
            qp_ddot,
            scratch,
        );
    }
    reference_velocity_of(
        j,
        jdot,
        m,
        n,
        xp_dot,
        xp_ddot,
        q,
        qd,
        q_rest,
        k_null,
        singular_threshold,
        qp_dot,
        qp_ddot,
        scratch,
    )
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn reference_velocity_of(
    j: &[f64],
    jdot: &[f64],
    m: usize,
    n: usize,
    xp_dot: &[f64],
    xp_ddot: &[f64],
    q: &[f64],
    qd: &[f64],
    q_rest: &[f64],
    k_null: f64,
    singular_threshold: f64,
    qp_dot: &mut [f64],
    qp_ddot: &mut [f64],
    scratch: &mut [f64],
) -> Result<(), TaskError> {
    // Row `r` of `a` (m x n) times `x`, over slices (no index checks): the same products summed
    // in the same order.
    let mat = |a: &[f64], x: &[f64], r: usize| -> f64 {
        a[r * n..r * n + n]
            .iter()
            .zip(&x[..n])
            .map(|(a, x)| a * x)
            .sum()
    };
    // Column `i` of `a^T` times `y` (m), over the rows in order.
    let mat_t = |a: &[f64], y: &[f64], i: usize| -> f64 {
        a[..m * n]
            .chunks_exact(n)
            .zip(&y[..m])
            .map(|(row, y)| row[i] * y)
            .sum()
    };
    // J J^T and the singular test: sigma_min(J)^2 < threshold^2 iff J J^T - threshold^2 1 is not
    // positive definite.
    let mut a = [0.0; 36];
    for r in 0..m {
        // Symmetric: entry (c, r) is the same products summed in the same order, the same bits.
        for c in 0..=r {
            let x = mat(j, &j[c * n..c * n + n], r);
            a[r * m + c] = x;
            a[c * m + r] = x;
        }
    }
    let mut shifted = a;
    for r in 0..m {
        shifted[r * m + r] -= singular_threshold * singular_threshold;
    }
    if !cholesky(&mut shifted[..m * m], m) {
        return Err(TaskError::Singular);
    }
    if m == n {
        let mut f = [0.0; 36];
        f[..m * m].copy_from_slice(&j[..m * m]);
        let piv = lu(&mut f[..m * m], m).ok_or(TaskError::Singular)?;
        qp_dot[..n].copy_from_slice(&xp_dot[..n]);
        lu_solve(&f[..m * m], m, &piv, qp_dot);
        for r in 0..m {
            qp_ddot[r] = xp_ddot[r] - mat(jdot, qp_dot, r);
        }
        lu_solve(&f[..m * m], m, &piv, qp_ddot);
        return Ok(());
    }
    if !cholesky(&mut a[..m * m], m) {
        return Err(TaskError::Singular);
    }
    let (z, rest) = scratch.split_at_mut(n);
    let (zd, jtl) = rest.split_at_mut(n);
    for i in 0..n {
        z[i] = -k_null * (q[i] - q_rest[i]);
        zd[i] = -k_null * qd[i];
    }
    // lambda = (J J^T)^-1 (Xp_dot - J z); qp_dot = J^T lambda + z.
    let mut lambda = [0.0; 6];
    for r in 0..m {
        lambda[r] = xp_dot[r] - mat(j, z, r);
    }
    cholesky_solve(&a[..m * m], m, &mut lambda[..m]);
    for i in 0..n {
        let jt = mat_t(j, &lambda, i);
        jtl[i] = jt;
        qp_dot[i] = jt + z[i];
    }
    // lambda' = (J J^T)^-1 (Xp_ddot - Jdot z - J z' - Jdot J^T lambda - J Jdot^T lambda).
    let mut jdtl = [0.0; 64];
    for (i, out) in jdtl.iter_mut().enumerate().take(n) {
        *out = mat_t(jdot, &lambda, i);
    }
    let mut ld = [0.0; 6];
    for r in 0..m {
        ld[r] = xp_ddot[r]
            - mat(jdot, z, r)
            - mat(j, zd, r)
            - mat(jdot, jtl, r)
            - mat(j, &jdtl[..n], r);
    }
    cholesky_solve(&a[..m * m], m, &mut ld[..m]);
    // qp_ddot = Jdot^T lambda + J^T lambda' + z'.
    for i in 0..n {
        let jt = mat_t(j, &ld, i);
        qp_ddot[i] = jdtl[i] + jt + zd[i];
    }
    Ok(())
}
