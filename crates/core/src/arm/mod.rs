//! A URDF arm under (47) and (57) (docs/model.md §18): n joints, a 6-D pose, 3-D position or
//! planar task, the plane wall, a 3-D push. The planar arm of the rest of the crate keeps its own
//! closed-form code; this module is its n-joint counterpart on [`crate::multibody`]. The control
//! laws are [`crate::control`]'s, for the arm [`crate::control::Serial`]: the built-in (47) and
//! (57) ([`crate::control::SerialRobust`]) or any other [`crate::control::Controller`]
//! ([`ArmLoop::set_law`]).
//!
//! | file | what |
//! |---|---|
//! | `params.rs` | [`ArmParams`]: names, presets `panda-free`, `panda-table`, `panda-adaptive`, ranges |
//! | `rotation.rs` | the rotational filter's target `Exp(-y_o) R_d`, its exact angular velocity and acceleration |
//! | `task.rs` | the pose error and its exact derivative; `qp_dot`, `qp_ddot` by `J^-1` or `J+` (21), (22) |
//! | `hand.rs` | [`HandSpring`]: a hand holding the tool in position and orientation |
//! | `ik.rs` | the start by inverse kinematics |
//! | `closed_loop.rs` | [`ArmLoop`]: the ODE, the environment, the filter (14), the law, the clamp, the plant (1) |
//! | `stepper.rs` | [`ArmStepper`]: RK4 in chunks with an external force; [`simulate_arm`] |
//! | `record.rs` | [`ArmRun`]: samples as rows, the CSV columns, [`ArmMetrics`] |
//! | `sweep.rs` | [`ArmSweep`]: grid and Monte Carlo plans over the arm's parameters, CSV rows |
//!
//! ```
//! use impedance_core::arm::{simulate_arm, ArmParams};
//! let mut p = ArmParams::preset("panda-free").unwrap();
//! p.sim.duration = 0.05;
//! let run = simulate_arm(&p, None).unwrap();
//! assert_eq!(run.columns[0], "t");
//! assert!(run.metrics().max_error_mm.iter().all(|e| *e < 5.0));
//! ```

// Index loops mirror the equations' subscripts (and run over several arrays at once).
#![allow(clippy::needless_range_loop)]

mod closed_loop;
mod hand;
mod ik;
mod params;
mod record;
pub mod rotation;
mod stepper;
mod sweep;
pub mod task;

pub use closed_loop::{ArmEvalError, ArmExternal, ArmLoop, ArmOutputs, UrdfSource};
pub use hand::*;
pub use params::*;
pub use record::{base_width, columns, columns_for, ArmMetrics, ArmRun};
pub use stepper::{run_to_end, simulate_arm, ArmStepper};
pub use sweep::{arm_envelope_columns, arm_trace, ArmSweep, ArmTracePoint};

use crate::error::ParamError;
use crate::urdf::UrdfError;

/// A URDF arm's run that cannot start or cannot go on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// The parameters are not valid.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The URDF or the model built from it.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// Parameters that do not fit the arm.
    #[error("{0}")]
    Setup(String),
    /// The start position cannot be reached.
    #[error("the start ({:.4}, {:.4}, {:.4}) m is unreachable from robot.q0: inverse kinematics stopped {distance:.3e} from it", target[0], target[1], target[2])]
    Unreachable {
        /// The start asked for, m.
        target: [f64; 3],
        /// The smallest task error reached.
        distance: f64,
    },
    /// A singular pose for the task.
    #[error("singular pose at t = {t:.4} s: the task Jacobian's smallest singular value is below robot.singular_threshold = {threshold}; q = {q:?}")]
    Singular {
        /// Time, s.
        t: f64,
        /// The joints, rad or m.
        q: Vec<f64>,
        /// The threshold.
        threshold: f64,
    },
    /// The control law failed (a law from outside: it raised, or its torque has the wrong
    /// shape or is not finite).
    #[error("the control law failed at t = {t:.4} s: {message}")]
    Controller {
        /// Time, s.
        t: f64,
        /// What it said.
        message: String,
    },
    /// The state became non-finite or exploded.
    #[error("the simulation diverged at t = {t:.4} s: {what}")]
    Diverged {
        /// Time, s.
        t: f64,
        /// What blew up.
        what: String,
    },
}
