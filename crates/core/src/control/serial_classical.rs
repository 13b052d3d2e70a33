//! The classical torque-based impedance controller (docs/model.md §19) on a serial arm from a
//! URDF ([`Serial`], docs/model.md §18), the n-joint form:
//!
//! ```text
//! F    = Kd e + Bd edot + F_ref           per task row (e_p, w_d - w on rotation)    N, N m
//! tau  = J^T F                                                the impedance term (tk)
//!      + C^(q, qd) qd + G^(q)                                 the model term (tm)
//!      + (I - J^T J#^T) (-k_null (q - q_rest) - d_null qd)    the null-space term (tn)
//! J#   = M^-1 J^T Lambda,  Lambda = (J M^-1 J^T)^-1           (M^ from p^)
//! ```
//!
//! Translational rows use `impedance.stiffness`, `damping` (N/m, N s/m) and `force_reference`
//! (N) on `Xd - X`, `Xd_dot - X_dot`; rotational rows use `impedance.rot_stiffness` (N m/rad) on
//! `e_o = sin(theta) k` and `impedance.rot_damping` (N m s/rad) on `w_d - w`. No force sensor and
//! no impedance filter ([`Controller::uses_filter`] is false). When the task is square the
//! null-space projector is zero and the term is not computed.

// Index loops mirror the equations' subscripts (and run over several arrays at once).
#![allow(clippy::needless_range_loop)]

use std::fmt;
use std::sync::Mutex;

use super::{Command, ControlError, Controller, Observation, Serial};
use crate::arm::{ArmControllerParams, ArmImpedanceParams};
use crate::multibody::linalg::{cholesky, cholesky_solve};
use crate::multibody::Data;

/// The workspace of one evaluation, sized at the first.
#[derive(Debug, Default)]
struct Scratch {
    data: Option<Data>,
    /// The task rows of J, m x n row-major.
    jt: Vec<f64>,
    /// `M^` and its Cholesky factor.
    mchol: Vec<f64>,
    /// `M^-1 J^T`, m columns of n, one after the other.
    minv_jt: Vec<f64>,
    /// The posture torque, then `M^-1` of it.
    tau0: Vec<f64>,
    x: Vec<f64>,
    zeros: Vec<f64>,
}

/// docs/model.md §19's law on a serial arm. Its torque is before the actuator's clamp (the
/// loop's).
pub struct SerialClassical {
    imp: ArmImpedanceParams,
    model_feedforward: bool,
    k_null: f64,
    d_null: f64,
    q_rest: Vec<f64>,
    singular_threshold: f64,
    /// On the heap: the workspace holds a whole `Data`.
    scratch: Mutex<Box<Scratch>>,
}

impl SerialClassical {
    /// The law of the impedance `imp` and the options of `c` (`model_feedforward`,
    /// `null_stiffness` in N m/rad, `null_damping` in N m s/rad), with the posture `q_rest` and
    /// the singular threshold of `robot.singular_threshold`.
    pub fn new(
        imp: &ArmImpedanceParams,
        c: &ArmControllerParams,
        q_rest: &[f64],
        singular_threshold: f64,
    ) -> SerialClassical {
        SerialClassical {
            imp: imp.clone(),
            model_feedforward: c.model_feedforward,
            k_null: c.null_stiffness,
            d_null: c.null_damping,
            q_rest: q_rest.to_vec(),
            singular_threshold,
            scratch: Mutex::new(Box::default()),
        }
    }
}

impl Clone for SerialClassical {
    fn clone(&self) -> SerialClassical {
        SerialClassical {
            imp: self.imp.clone(),
            model_feedforward: self.model_feedforward,
            k_null: self.k_null,
            d_null: self.d_null,
            q_rest: self.q_rest.clone(),
            singular_threshold: self.singular_threshold,
            scratch: Mutex::new(Box::default()),
        }
    }
}

impl fmt::Debug for SerialClassical {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SerialClassical")
            .field("impedance", &self.imp)
            .field("k_null", &self.k_null)
            .field("d_null", &self.d_null)
            .finish()
    }
}

impl Controller<Serial> for SerialClassical {
    fn control_into(
        &self,
        o: &Observation<'_, Serial>,
        out: &mut Command<Serial>,
    ) -> Result<(), ControlError> {
        let n = o.q.len();
        let pose = &o.pose;
        let m = pose.m;
        let model = o.model.model();
        let p_hat = o.model.p_hat();
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let sc = &mut **guard;
        if sc.zeros.len() != n {
            sc.data = Some(Data::new(model));
            sc.jt = vec![0.0; 6 * n];
            sc.mchol = vec![0.0; n * n];
            sc.minv_jt = vec![0.0; 6 * n];
            sc.tau0 = vec![0.0; n];
            sc.x = vec![0.0; n];
            sc.zeros = vec![0.0; n];
        }
        let Some(data) = sc.data.as_mut() else {
            return Err(ControlError::Failed("no workspace".into()));
        };
        for (k, &r) in pose.rows.iter().enumerate().take(m) {
            for i in 0..n {
                sc.jt[k * n + i] = o.j[(r, i)];
            }
        }
        let jt = &sc.jt[..m * n];
        // The singular test of docs/model.md §18.7: J J^T - sigma^2 I positive definite.
        let mut a = [0.0; 36];
        for r in 0..m {
            for c in 0..m {
                a[r * m + c] = (0..n).map(|k| jt[r * n + k] * jt[c * n + k]).sum();
            }
            a[r * m + r] -= self.singular_threshold * self.singular_threshold;
        }
        if !cholesky(&mut a[..m * m], m) {
            return Err(ControlError::SingularTask);
        }
        // The task force per row: Kd e + Bd edot + F_ref (translation), K_o e_o + B_o (w_d - w).
        let imp = &self.imp;
        let mut f = [0.0; 6];
        for (k, &r) in pose.rows.iter().enumerate().take(m) {
            f[k] = if r < 3 {
                imp.stiffness[r] * (o.xd[r] - o.x[r])
                    + imp.damping[r] * (o.xd_dot[r] - o.x_dot[r])
                    + imp.force_reference[r]
            } else {
                let a = r - 3;
                imp.rot_stiffness[a] * pose.e_o[a] + imp.rot_damping[a] * (0.0 - pose.omega[a])
            };
        }
        let q = o.q.as_slice();
        let qd = o.qd.as_slice();
        let t = &mut out.terms;
        for i in 0..n {
            t.impedance[i] = (0..m).map(|k| jt[k * n + i] * f[k]).sum();
        }
        // C^ qd + G^: the Christoffel pass with qd_r = qd and no acceleration (Property 3).
        // The lengths are the arm's by construction of the observation: no error can come.
        let _ = model.forward(data, q);
        if self.model_feedforward {
            let _ = model.christoffel(data, p_hat, qd, qd, &sc.zeros, true, t.model.as_mut_slice());
        } else {
            t.model.fill(0.0);
        }
        // (I - J^T J#^T) tau0 = tau0 - J^T Lambda J M^-1 tau0, for a redundant task.
        t.null.fill(0.0);
        if m < n {
            model.crba(data, p_hat);
            sc.mchol.copy_from_slice(&data.m);
            if !cholesky(&mut sc.mchol, n) {
                return Err(ControlError::Failed(
                    "the estimated M^ is not positive definite".into(),
                ));
            }
            for i in 0..n {
                sc.tau0[i] = -self.k_null * (q[i] - self.q_rest[i]) - self.d_null * qd[i];
            }
            sc.x.copy_from_slice(&sc.tau0);
            cholesky_solve(&sc.mchol, n, &mut sc.x);
            for k in 0..m {
                let col = &mut sc.minv_jt[k * n..(k + 1) * n];
                col.copy_from_slice(&jt[k * n..(k + 1) * n]);
                cholesky_solve(&sc.mchol, n, col);
            }
            // J M^-1 J^T = Lambda^-1.
            let mut li = [0.0; 36];
            for r in 0..m {
                for c in 0..m {
                    li[r * m + c] = (0..n).map(|i| jt[r * n + i] * sc.minv_jt[c * n + i]).sum();
                }
            }
            if !cholesky(&mut li[..m * m], m) {
                return Err(ControlError::SingularTask);
            }
            let mut s = [0.0; 6];
            for r in 0..m {
                s[r] = (0..n).map(|i| jt[r * n + i] * sc.x[i]).sum();
            }
            cholesky_solve(&li[..m * m], m, &mut s[..m]);
            for i in 0..n {
                let jts: f64 = (0..m).map(|r| jt[r * n + i] * s[r]).sum();
                t.null[i] = sc.tau0[i] - jts;
            }
        }
        t.force.fill(0.0);
        t.gamma.fill(0.0);
        t.u.fill(0.0);
        t.u_r.fill(0.0);
        for i in 0..n {
            out.tau[i] = t.model[i] + t.impedance[i] + t.null[i];
        }
        out.s_q.fill(0.0);
        out.qp_dot.fill(0.0);
        out.qp_ddot.fill(0.0);
        out.v = 0.0;
        out.eta = 0.0;
        out.phi_dot = [0.0; 2];
        Ok(())
    }

    /// No impedance filter: the law shapes the impedance itself, with no force sensor.
    fn uses_filter(&self) -> bool {
        false
    }
}
