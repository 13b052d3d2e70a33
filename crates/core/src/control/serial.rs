//! [`Serial`]: a serial arm from a URDF (docs/model.md §18) as a control law sees it, and the
//! built-in laws (47) and (57) carried to its `n` joints ([`SerialRobust`]).
//!
//! The observation's task vectors (`X`, `X_dot`, `Xd`, `X~d` and their derivatives, `Fe`) are
//! the tool's three translational axes in the world frame; `J` and `Jdot` are the whole 6 x n
//! geometric Jacobian (linear rows, then angular ones; world frame), and the task (its rows, the
//! orientation error `e_o = sin(theta) k` and its exact derivative) is in the pose data
//! ([`SerialPose`]). The estimated model ([`SerialModel`]) holds its own workspace, so that
//! `M^`, `C^`, `G^` and `W` are computed on demand at the observed `q`.
//!
//! ```text
//! Xp_dot = alpha e + Xt_dot,  Xp_ddot = alpha e' + Xt_ddot                       (18)
//! qp_dot, qp_ddot from J^-1 or J+ with the null-space posture (arm::task)        (21), (22)
//! S_q = qp_dot - qd                                                              (23)
//! tau = W p^ + J^T Fe + gamma M^ S_q + u + u_r                                   (47)
//! ```

// Index loops mirror the equations' subscripts (and run over several arrays at once).
#![allow(clippy::needless_range_loop)]

use std::fmt;
use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{DMatrix, DVector};

use super::{Arm, Command, ControlError, Controller, Dynamics, Observation};
use crate::arm::task::reference_velocity;
use crate::arm::{ArmControllerParams, Task};
use crate::multibody::{Data, Model};
use crate::params::{ControllerKind, ForceMap};

/// A serial arm of `n` joints from a URDF: the task is the pose (6-D), the position (3-D) or
/// the planar position (2-D) of its tool (docs/model.md §18.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Serial;

/// A serial arm's pose data: the task and the orientation of the tool and of its target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerialPose {
    /// The task.
    pub task: Task,
    /// Its dimension `m`.
    pub m: usize,
    /// The rows of the 6 x n Jacobian that make the task's (the first `m`).
    pub rows: [usize; 6],
    /// The tool's rotation `R` in the world frame (row-major).
    pub rotation: [[f64; 3]; 3],
    /// The target rotation `Exp(-y_o) R_d` (`R_d` held at the start's; `y_o` the rotational
    /// filter's, zero without an external torque, docs/model.md §18.6).
    pub rotation_d: [[f64; 3]; 3],
    /// The tool's angular velocity `w`, rad/s (world frame).
    pub omega: [f64; 3],
    /// The orientation error `e_o = vee(E - E^T) / 2`, `E = R_d R^T` (`sin(theta) k`).
    pub e_o: [f64; 3],
    /// Its exact time derivative.
    pub e_o_dot: [f64; 3],
    /// The angular velocity of the modified target `R~d = Exp(-y_o) R_d`, rad/s (world frame;
    /// zero without an external torque, docs/model.md §18.6).
    pub omega_t: [f64; 3],
    /// Its exact derivative, rad/s^2.
    pub omega_t_dot: [f64; 3],
    /// The measured torque on the tool, N m (world frame): the angular part of the force
    /// feed-forward `J^T Fe`.
    pub torque: [f64; 3],
}

impl SerialPose {
    /// The task error `e` (m entries: `X~d - X` on the task's translational rows, `e_o` on the
    /// rotational ones), its derivative `e'`, and the target's `X~d_dot`, `X~d_ddot` on the
    /// task's rows (on the rotational ones the modified target's angular velocity and
    /// acceleration, zero without an external torque).
    #[inline(always)]
    fn task_vectors(&self, obs: &Observation<'_, Serial>) -> [[f64; 6]; 4] {
        let mut v = [[0.0; 6]; 4];
        for (k, &r) in self.rows.iter().enumerate().take(self.m) {
            if r < 3 {
                v[0][k] = obs.xt[r] - obs.x[r];
                v[1][k] = obs.xt_dot[r] - obs.x_dot[r];
                v[2][k] = obs.xt_dot[r];
                v[3][k] = obs.xt_ddot[r];
            } else {
                v[0][k] = self.e_o[r - 3];
                v[1][k] = self.e_o_dot[r - 3];
                v[2][k] = self.omega_t[r - 3];
                v[3][k] = self.omega_t_dot[r - 3];
            }
        }
        v
    }
}

/// The controller's model of a serial arm: the arm, its estimated parameters `p^` (10 n,
/// docs/model.md §18.3) and a workspace of its own.
pub struct SerialModel {
    model: Arc<Model>,
    p_hat: Arc<[f64]>,
    data: Mutex<Workspace>,
}

/// The estimated model's workspace and the `q` its kinematics are of (`None` before the first).
struct Workspace {
    data: Data,
    q: Option<Vec<f64>>,
    /// Whether `data.m` holds `M^` at `q` (computed once per `q`, read by the law and the plant).
    mass: bool,
}

impl Workspace {
    /// `M^` at the workspace's `q` (n x n, row-major): the CRBA with `p_hat`, run once per `q`.
    fn mass(&mut self, model: &Model, p_hat: &[f64]) -> &[f64] {
        if !self.mass {
            model.crba(&mut self.data, p_hat);
            self.mass = true;
        }
        &self.data.m
    }
}

impl std::ops::Deref for Workspace {
    type Target = Data;
    fn deref(&self) -> &Data {
        &self.data
    }
}

impl std::ops::DerefMut for Workspace {
    fn deref_mut(&mut self) -> &mut Data {
        &mut self.data
    }
}

impl SerialModel {
    /// The model of `model` with the parameters `p_hat` (10 n).
    pub fn new(model: Arc<Model>, p_hat: &[f64]) -> SerialModel {
        SerialModel {
            data: Mutex::new(Workspace {
                data: Data::new(&model),
                q: None,
                mass: false,
            }),
            model,
            p_hat: p_hat.into(),
        }
    }

    /// The arm.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// `p^`.
    pub fn p_hat(&self) -> &[f64] {
        &self.p_hat
    }

    /// The workspace, its kinematics at `q` (`q` has the arm's `n` entries): computed again only
    /// when `q` is not, bit for bit, the last one's (the continuous loop observes the `q` whose
    /// kinematics the plant has just computed, and asks several times at one `q`).
    fn at(&self, q: &[f64]) -> MutexGuard<'_, Workspace> {
        let mut d = self.data.lock().unwrap_or_else(|e| e.into_inner());
        let same = d.q.as_ref().is_some_and(|last| {
            last.len() == q.len() && last.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits())
        });
        if !same {
            d.mass = false;
            // The length is the arm's by construction of the observation: this cannot fail.
            let ok = self.model.forward(&mut d.data, q).is_ok();
            match (&mut d.q, ok) {
                (Some(last), true) if last.len() == q.len() => last.copy_from_slice(q),
                (slot, true) => *slot = Some(q.to_vec()),
                (slot, false) => *slot = None,
            }
        }
        d
    }
}

impl SerialModel {
    /// Takes the kinematics of `q` from `data`, a workspace of the same arm on which
    /// [`Model::forward`] has just run at `q`, so that a law asking at `q` needs no forward pass
    /// of its own (the same numbers: the kinematics depend on `q` alone). Nothing is taken when
    /// `data` is not of this arm's size.
    pub fn share_kinematics(&self, data: &Data, q: &[f64]) {
        let n = self.model.n();
        if data.n() != n || q.len() != n {
            return;
        }
        let mut d = self.data.lock().unwrap_or_else(|e| e.into_inner());
        let same = d.q.as_ref().is_some_and(|last| {
            last.len() == n && last.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits())
        });
        if !same {
            d.mass = false;
        }
        d.data.rel.copy_from_slice(&data.rel);
        d.data.world.copy_from_slice(&data.world);
        d.data.axis.copy_from_slice(&data.axis);
        d.data.tool = data.tool;
        match &mut d.q {
            Some(last) if last.len() == n => last.copy_from_slice(q),
            slot => *slot = Some(q.to_vec()),
        }
    }
}

impl SerialModel {
    /// Copies `M^(q)` into `out` (n x n, row-major) when the workspace holds it at this `q`, bit
    /// for bit (the law computed it at this evaluation): the plant, whose `M` is the URDF's plus
    /// the payload, then needs no CRBA of its own when `p^` is the URDF's `p`. `false`, and
    /// nothing copied, otherwise.
    pub fn mass_at(&self, q: &[f64], out: &mut [f64]) -> bool {
        let d = self.data.lock().unwrap_or_else(|e| e.into_inner());
        let at_q = d.mass
            && d.q.as_ref().is_some_and(|last| {
                last.len() == q.len() && last.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits())
            });
        if at_q && out.len() == d.data.m.len() {
            out.copy_from_slice(&d.data.m);
            true
        } else {
            false
        }
    }
}

impl Clone for SerialModel {
    fn clone(&self) -> SerialModel {
        SerialModel::new(self.model.clone(), &self.p_hat)
    }
}

impl fmt::Debug for SerialModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SerialModel")
            .field("robot", &self.model.name)
            .field("n", &self.model.n())
            .finish()
    }
}

impl Arm for Serial {
    type Joints = DVector<f64>;
    type Task = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    type Inertia = DMatrix<f64>;
    type Regressor = DMatrix<f64>;
    type Parameters = DVector<f64>;
    type Pose = SerialPose;
    type Model = SerialModel;

    /// `R`, `R_d` (3 x 3; the modified target `Exp(-y_o) R_d`), `omega`, `e_o`, `e_o_dot`,
    /// `omega_t`, `omega_t_dot` (the target's angular velocity and acceleration), `torque` (3)
    /// and `task_rows` (m: the rows of the 6 x n `J` that make the task, 0-2 linear, 3-5
    /// angular).
    fn pose_arrays(p: &SerialPose) -> Vec<(&'static str, (usize, usize), Vec<f64>)> {
        let col_major = |r: &[[f64; 3]; 3]| (0..9).map(|k| r[k % 3][k / 3]).collect();
        vec![
            ("R", (3, 3), col_major(&p.rotation)),
            ("R_d", (3, 3), col_major(&p.rotation_d)),
            ("omega", (3, 1), p.omega.to_vec()),
            ("e_o", (3, 1), p.e_o.to_vec()),
            ("e_o_dot", (3, 1), p.e_o_dot.to_vec()),
            ("omega_t", (3, 1), p.omega_t.to_vec()),
            ("omega_t_dot", (3, 1), p.omega_t_dot.to_vec()),
            ("torque", (3, 1), p.torque.to_vec()),
            (
                "task_rows",
                (p.m, 1),
                p.rows[..p.m].iter().map(|&r| r as f64).collect(),
            ),
        ]
    }
}

impl Dynamics<Serial> for SerialModel {
    /// `M^(q)` by CRBA with `p^`.
    fn mass(&self, _: &SerialPose, q: &DVector<f64>) -> DMatrix<f64> {
        let n = self.model.n();
        let mut d = self.at(q.as_slice());
        DMatrix::from_row_slice(n, n, d.mass(&self.model, &self.p_hat))
    }

    /// The Christoffel `C^(q, qd)`, column by column (n passes).
    fn coriolis(&self, _: &SerialPose, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let n = self.model.n();
        let mut c = vec![0.0; n * n];
        let mut d = self.at(q.as_slice());
        let _ = self
            .model
            .coriolis_matrix(&mut d, &self.p_hat, qd.as_slice(), &mut c);
        DMatrix::from_row_slice(n, n, &c)
    }

    /// `G^(q)`.
    fn gravity(&self, _: &SerialPose, q: &DVector<f64>) -> DVector<f64> {
        let mut g = DVector::zeros(self.model.n());
        let mut d = self.at(q.as_slice());
        let _ = self
            .model
            .gravity_torque(&mut d, &self.p_hat, g.as_mut_slice());
        g
    }

    /// `W(q, qd, qd_r, qdd_r)` (n x 10 n) of docs/model.md §18.3.
    fn regressor(
        &self,
        _: &SerialPose,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qd_r: &DVector<f64>,
        qdd_r: &DVector<f64>,
    ) -> DMatrix<f64> {
        let n = self.model.n();
        let mut d = self.at(q.as_slice());
        let _ = self
            .model
            .regressor(&mut d, qd.as_slice(), qd_r.as_slice(), qdd_r.as_slice());
        DMatrix::from_row_slice(n, 10 * n, &d.w)
    }

    fn parameters(&self) -> DVector<f64> {
        DVector::from_row_slice(&self.p_hat)
    }
}

/// The scratch of one evaluation of [`SerialRobust`], sized once.
#[derive(Clone, Debug)]
struct Scratch {
    jt: Vec<f64>,
    jdt: Vec<f64>,
    scratch: Vec<f64>,
    m_hat: Vec<f64>,
    wts: Vec<f64>,
}

/// (47), or (57) for the adaptive kind, on a serial arm, with the reference velocity of
/// docs/model.md §18.7. Its torque is before the actuator's clamp (the loop's).
pub struct SerialRobust {
    c: ArmControllerParams,
    q_rest: Vec<f64>,
    singular_threshold: f64,
    scratch: Mutex<Scratch>,
}

impl Clone for SerialRobust {
    fn clone(&self) -> SerialRobust {
        SerialRobust::new(&self.c, &self.q_rest, self.singular_threshold)
    }
}

impl fmt::Debug for SerialRobust {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SerialRobust")
            .field("controller", &self.c)
            .field("q_rest", &self.q_rest)
            .finish()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl SerialRobust {
    /// The law of `c` (its kind: robust or adaptive) for `q_rest.len()` joints, with the posture
    /// `q_rest` and the singular threshold.
    pub fn new(c: &ArmControllerParams, q_rest: &[f64], singular_threshold: f64) -> SerialRobust {
        let n = q_rest.len();
        SerialRobust {
            c: c.clone(),
            q_rest: q_rest.to_vec(),
            singular_threshold,
            scratch: Mutex::new(Scratch {
                jt: vec![0.0; 6 * n],
                jdt: vec![0.0; 6 * n],
                scratch: vec![0.0; 3 * n],
                m_hat: vec![0.0; n * n],
                wts: vec![0.0; 10 * n],
            }),
        }
    }
}

impl Controller<Serial> for SerialRobust {
    fn control_into(
        &self,
        o: &Observation<'_, Serial>,
        out: &mut Command<Serial>,
    ) -> Result<(), ControlError> {
        // The Panda's n = 7 as a copy whose short loops the compiler unrolls for the constant:
        // the same operations in the same order, the same bits.
        match o.q.len() {
            7 => self.control_of(o, out, 7),
            n => self.control_of(o, out, n),
        }
    }
}

impl SerialRobust {
    /// [`Controller::control_into`] for `n = o.q.len()` joints.
    #[inline(always)]
    fn control_of(
        &self,
        o: &Observation<'_, Serial>,
        out: &mut Command<Serial>,
        n: usize,
    ) -> Result<(), ControlError> {
        let c = &self.c;
        let pose = &o.pose;
        let m = pose.m;
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let sc = &mut *guard;
        // The task's rows of J and Jdot, row-major.
        for (k, &r) in pose.rows.iter().enumerate().take(m) {
            for i in 0..n {
                sc.jt[k * n + i] = o.j[(r, i)];
                sc.jdt[k * n + i] = o.jdot[(r, i)];
            }
        }
        let [e, e_dot, xt_dot, xt_ddot] = pose.task_vectors(o);
        // (18)
        let mut xp_dot = [0.0; 6];
        let mut xp_ddot = [0.0; 6];
        for r in 0..m {
            xp_dot[r] = c.alpha * e[r] + xt_dot[r];
            xp_ddot[r] = c.alpha * e_dot[r] + xt_ddot[r];
        }
        let q = o.q.as_slice();
        let qd = o.qd.as_slice();
        // (21), (22), (23)
        reference_velocity(
            &sc.jt[..m * n],
            &sc.jdt[..m * n],
            m,
            n,
            &xp_dot,
            &xp_ddot,
            q,
            qd,
            &self.q_rest,
            c.null_stiffness,
            self.singular_threshold,
            out.qp_dot.as_mut_slice(),
            out.qp_ddot.as_mut_slice(),
            &mut sc.scratch,
        )
        .map_err(|_| ControlError::SingularTask)?;
        for i in 0..n {
            out.s_q[i] = out.qp_dot[i] - qd[i];
        }
        let s_q = out.s_q.as_slice();
        let s_norm = norm(s_q);
        let model = o.model.model();
        let p_hat = o.model.p_hat();
        let mut data = o.model.at(q);
        let t = &mut out.terms;
        let lens = [
            qd.len(),
            out.qp_dot.len(),
            out.qp_ddot.len(),
            t.model.len(),
            t.u.len(),
        ];
        let sized = sc.wts.len() == 10 * n && p_hat.len() == 10 * n;
        if model.n() != n || !sized || lens.iter().any(|&l| l != n) {
            return Err(ControlError::Failed(format!(
                "the observation's vectors ({lens:?}) do not have the arm's {} joints",
                model.n()
            )));
        }
        let products = c.rho > 0.0 && s_norm > 0.0;
        // The Christoffel pass's motions along qd, qp_dot and qp_ddot, which W p^ and the
        // products with W share.
        if c.model_feedforward || products {
            model.reference_motions(
                &mut data,
                qd,
                out.qp_dot.as_slice(),
                out.qp_ddot.as_slice(),
                true,
            );
        }
        // W p^ = M^ qp_ddot + C^ qp_dot + G^ (Property 3), by the Christoffel RNEA with p^.
        if c.model_feedforward {
            model.christoffel_forces(&mut data, p_hat, t.model.as_mut_slice());
        } else {
            t.model.fill(0.0);
        }
        // The force feed-forward J^T Fe.
        match c.force_map {
            ForceMap::Transpose => {
                for i in 0..n {
                    t.force[i] = (0..3).map(|r| o.j[(r, i)] * o.fe[r]).sum();
                }
                // J_w^T of an external torque (none in most runs: their bits stay).
                let torque = &pose.torque;
                if torque.iter().any(|v| *v != 0.0) {
                    for i in 0..n {
                        let jt: f64 = (0..3).map(|r| o.j[(r + 3, i)] * torque[r]).sum();
                        t.force[i] += jt;
                    }
                }
            }
            ForceMap::Inverse | ForceMap::None => t.force.fill(0.0),
        }
        // gamma M^ S_q, and V.
        sc.m_hat.copy_from_slice(data.mass(model, p_hat));
        let mut v = 0.0;
        for i in 0..n {
            let ms: f64 = (0..n).map(|k| sc.m_hat[i * n + k] * s_q[k]).sum();
            t.gamma[i] = c.gamma * ms;
            v += 0.5 * s_q[i] * ms;
        }
        // (39): u = rho^2 W W^T S_q / (rho |W^T S_q| + eps |S_q| e^(-beta t)).
        t.u.fill(0.0);
        if products {
            // W^T S_q and W W^T S_q without forming W (Model::regressor_products).
            model.products_of_motions(&mut data, s_q, &mut sc.wts, t.u.as_mut_slice());
            let den = c.rho * norm(&sc.wts) + c.epsilon * s_norm * o.decay;
            let scale = if den > 0.0 { c.rho * c.rho / den } else { 0.0 };
            t.u.iter_mut().for_each(|x| *x *= scale);
        }
        drop(data);
        // eta, or eta^ = phi1 + phi2 |qd| with phi^_dot = Gamma [1, |qd|] |S_q|.
        let (eta, phi_dot) = match c.kind {
            ControllerKind::Robust | ControllerKind::Classical => (c.eta, [0.0, 0.0]),
            ControllerKind::Adaptive => {
                let qn = norm(qd);
                (
                    o.phi[0] + o.phi[1] * qn,
                    [c.adaptation_gain * s_norm, c.adaptation_gain * qn * s_norm],
                )
            }
        };
        let den_r = eta * s_norm + c.lambda * o.decay;
        for i in 0..n {
            t.u_r[i] = if den_r > 0.0 {
                out.s_q[i] * (eta * eta / den_r)
            } else {
                0.0
            };
        }
        t.impedance.fill(0.0);
        t.null.fill(0.0);
        for i in 0..n {
            out.tau[i] = t.model[i] + t.force[i] + t.gamma[i] + t.u[i] + t.u_r[i];
        }
        out.v = v;
        out.eta = eta;
        out.phi_dot = phi_dot;
        Ok(())
    }
}
