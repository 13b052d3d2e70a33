//! The robust impedance controller (18)-(28), (39), (47) (docs/model.md §6).
//!
//! From the measured `q`, `qd`, `Fe` and the impedance filter's modified trajectory `Xt`:
//!
//! ```text
//! e = Xt - X,  edot = Xt_dot - J qd
//! Xp_dot = alpha e + Xt_dot,  Xp_ddot = alpha edot + Xt_ddot           (18)
//! S_x = alpha e + edot                                                (20)
//! qp_dot = J^-1 Xp_dot                                                (21)
//! qp_ddot = J^-1 (Xp_ddot - Jdot qp_dot)                              (22)
//! S_q = qp_dot - qd  (= J^-1 S_x)                                     (23), (25)
//! tau = W p^ + J^T Fe + gamma M^ S_q + u + u_r                        (47)
//! u   = rho^2 W W^T S_q / (rho |W^T S_q| + eps |S_q| e^(-beta t))     (39)
//! u_r = eta^2 S_q / (eta |S_q| + lambda e^(-beta t))
//! V   = 1/2 S_q^T M^ S_q                                              (34)
//! ```

use nalgebra::Vector2;

use super::{Command, ControlError, Controller, Observation, Planar};
use crate::dynamics::Body;
use crate::kinematics::{inverse_from_det, norm};
use crate::params::{ControllerParams, ForceMap};
use crate::record::Terms;
use crate::regressor::{inertia_from_params, param_vector, ParamVector, W};

/// The robust controller (47), with its estimated parameter vector `p^` computed once.
#[derive(Clone, Debug)]
pub struct Robust {
    /// Gains and options.
    pub params: ControllerParams,
    /// `p^` of (59) from the estimated parameters, Table 2.
    pub p_hat: ParamVector,
}

impl Robust {
    /// The controller of the given gains with the estimated body `estimate`.
    pub fn new(params: &ControllerParams, estimate: &Body) -> Robust {
        Robust {
            params: params.clone(),
            p_hat: param_vector(estimate),
        }
    }

    /// (47) with the bound on the unstructured uncertainty given by `eta_of(|S_q|)`:
    /// `(eta, phi^_dot)`, the fixed `eta` here, the estimate `eta^` of (57) in
    /// [`super::Adaptive`]. `det J` of the pose must not be zero.
    #[inline(always)]
    pub(super) fn law(
        &self,
        obs: &Observation<'_, Planar>,
        eta_of: impl FnOnce(f64) -> (f64, [f64; 2]),
    ) -> Result<Command<Planar>, ControlError> {
        let c = &self.params;
        let trig = &obs.pose.trig;
        let det = obs.pose.det;
        let j_inv = inverse_from_det(&obs.j, det).ok_or(ControlError::Singular { det })?;
        // (18), (20)
        let e = obs.xt - obs.x;
        let edot = obs.xt_dot - obs.x_dot;
        let xp_dot = e * c.alpha + obs.xt_dot;
        let xp_ddot = edot * c.alpha + obs.xt_ddot;
        // (21), (22), (23)
        let qp_dot = j_inv * xp_dot;
        let qp_ddot = j_inv * (xp_ddot - obs.jdot * qp_dot);
        let s_q = qp_dot - obs.qd;
        // Property 3 with the estimates: M^ qp_ddot + C^ qp_dot + G^ = W p^
        let w = W::new(c.regressor, trig, &obs.qd, &qp_dot, &qp_ddot);
        let m_hat = inertia_from_params(&self.p_hat, trig);
        let model = if c.model_feedforward {
            w.times(&self.p_hat)
        } else {
            Vector2::zeros()
        };
        let force = match c.force_map {
            ForceMap::Transpose => obs.j.transpose() * obs.fe,
            ForceMap::Inverse => j_inv * obs.fe,
            ForceMap::None => Vector2::zeros(),
        };
        let decay = obs.decay;
        let s_norm = norm(&s_q);
        // (39)
        let wts = w.transpose_times(&s_q);
        let den_u = c.rho * norm(&wts) + c.epsilon * s_norm * decay;
        let u = if s_norm > 0.0 && den_u > 0.0 {
            w.times(&wts) * (c.rho * c.rho / den_u)
        } else {
            Vector2::zeros()
        };
        let (eta, phi_dot) = eta_of(s_norm);
        let den_r = eta * s_norm + c.lambda * decay;
        let u_r = if den_r > 0.0 {
            s_q * (eta * eta / den_r)
        } else {
            Vector2::zeros()
        };
        let gamma_term = (m_hat * s_q) * c.gamma;
        // The order of the sum is part of the bits: the same as `Terms::sum`.
        let tau = model + force + gamma_term + u + u_r;
        let v = 0.5 * s_q.dot(&(m_hat * s_q));
        Ok(Command {
            tau,
            s_q,
            v,
            eta,
            phi_dot,
            qp_dot,
            qp_ddot,
            terms: Terms {
                model,
                force,
                gamma: gamma_term,
                u,
                u_r,
                impedance: Vector2::zeros(),
                null: Vector2::zeros(),
            },
        })
    }
}

impl Controller<Planar> for Robust {
    /// (47) with the fixed bound `eta`.
    #[inline(always)]
    fn control(&self, obs: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        self.law(obs, |_| (self.params.eta, [0.0; 2]))
    }
}
