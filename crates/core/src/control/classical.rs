//! The classical torque-based impedance controller (docs/model.md §19), for comparison with the
//! paper's position-based scheme:
//!
//! ```text
//! tau = J^T ( Kd (Xd - X) + Bd (Xd_dot - X_dot) + F_ref )      the impedance term (tk)
//!     + C^(q, qd) qd + G^(q)                                  the model term (tm)
//!     + (I - J^T J#^T) (...)                                  the null-space term (tn)
//! ```
//!
//! No force sensor and no impedance filter: the law reads `X`, `X_dot` and `J` of the measured
//! joints, the desired `Xd` and `Xd_dot`, and its estimated model; `Md` is unused, and the arm
//! shows its own task-space inertia `Lambda = (J M^-1 J^T)^-1` instead. The planar arm has as many
//! joints as task axes, so `J` is square, `J^T J#^T = I` and the null-space term is zero.

use nalgebra::Vector2;

use super::{Command, ControlError, Controller, Observation, Planar};
use crate::dynamics::Body;
use crate::params::Params;
use crate::record::Terms;
use crate::regressor::{coriolis_times, gravity_from_params, param_vector, ParamVector};

/// The classical impedance controller of docs/model.md §19, with its estimated `p^` computed once.
#[derive(Clone, Debug)]
pub struct Classical {
    /// `Kd` per task axis, N/m.
    pub stiffness: [f64; 2],
    /// `Bd` per task axis, N s/m.
    pub damping: [f64; 2],
    /// `F_ref`, applied open loop along `x`, N (docs/model.md §19: no sensor closes it).
    pub force_reference: f64,
    /// Whether the law includes `C^ qd + G^` (`controller.model_feedforward`).
    pub model_feedforward: bool,
    /// `p^` of (59) from the estimated parameters.
    pub p_hat: ParamVector,
}

impl Classical {
    /// The controller of the impedance and options of `p`, with its estimated body.
    pub fn new(p: &Params) -> Classical {
        Classical {
            stiffness: p.impedance.stiffness,
            damping: p.impedance.damping,
            force_reference: p.impedance.force_reference,
            model_feedforward: p.controller.model_feedforward,
            p_hat: param_vector(&Body::from(&p.estimate)),
        }
    }
}

impl Controller<Planar> for Classical {
    #[inline(always)]
    fn control(&self, obs: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        let trig = &obs.pose.trig;
        let e = obs.xd - obs.x;
        let edot = obs.xd_dot - obs.x_dot;
        let f = |i: usize| {
            let f_ref = if i == 0 { self.force_reference } else { 0.0 };
            self.stiffness[i] * e[i] + self.damping[i] * edot[i] + f_ref
        };
        let impedance = obs.j.transpose() * Vector2::new(f(0), f(1));
        let model = if self.model_feedforward {
            coriolis_times(&self.p_hat, trig, &obs.qd, &obs.qd)
                + gravity_from_params(&self.p_hat, trig)
        } else {
            Vector2::zeros()
        };
        let zero = Vector2::zeros();
        let terms = Terms {
            model,
            force: zero,
            gamma: zero,
            u: zero,
            u_r: zero,
            impedance,
            null: zero,
        };
        // The order of the sum is part of the bits: that of `Terms::sum`.
        let tau = terms.model
            + terms.force
            + terms.gamma
            + terms.u
            + terms.u_r
            + terms.impedance
            + terms.null;
        Ok(Command {
            tau,
            s_q: zero,
            v: 0.0,
            eta: 0.0,
            phi_dot: [0.0; 2],
            qp_dot: zero,
            qp_ddot: zero,
            terms,
        })
    }

    /// No impedance filter: the law shapes the impedance itself, with no force sensor.
    fn uses_filter(&self) -> bool {
        false
    }
}
