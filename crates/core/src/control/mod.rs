//! Control laws behind one trait: what a law observes at one instant ([`Observation`]) and
//! what it commands ([`Command`]), for any arm ([`Arm`]: its joint and task vectors, its
//! Jacobian, its pose data and its estimated model).
//!
//! The robust controller (47) ([`Robust`], docs/model.md §6), the adaptive robust controller
//! (57) ([`Adaptive`], docs/model.md §7) and the classical torque-based impedance controller
//! ([`Classical`], docs/model.md §19) are instances of [`Controller`] for the planar arm
//! ([`Planar`]) and for a serial arm from a URDF ([`Serial`], docs/model.md §18, where the
//! n-joint (47) and (57) are [`SerialRobust`], §19's law [`SerialClassical`]); so is a law written outside the crate (a Python callable, a course's
//! exercise), given to the loop as [`Law::Custom`]. The plant, the sensors, the sampled loop,
//! the wall, the push, the recording and the metrics are the loop's and stay the same whatever
//! the law.
//!
//! The observation is dimension-agnostic: its vectors and matrices are [`Dense`] (a shape and
//! column-major numbers), so that a law written once (a Python callable) reads any arm's,
//! while each arm keeps its own fixed-size types inside (the planar arm's `Vector2` and
//! `Matrix2`). What costs more than a few operations is computed only when a law asks for it:
//! [`Observation::m_hat`], [`Observation::c_hat`], [`Observation::g_hat`].
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | [`Controller`], [`Arm`], [`Dense`], [`Dynamics`], [`Command`], [`ControlError`], [`Law`] |
//! | `observation.rs` | [`Observation`]: t, q, qd, X, X_dot, Xd, X~d and derivatives, Fe, J, Jdot, M^, C^, G^ |
//! | `planar.rs` | [`Planar`]: the two-link arm's types, its pose data and its estimated model |
//! | `serial.rs` | [`Serial`]: an n-joint arm from a URDF, its pose data and model; [`SerialRobust`]: (47), (57) |
//! | `robust.rs` | (18)-(28), (34), (39), (47): [`Robust`] |
//! | `adaptive.rs` | (48)-(57): [`Adaptive`] |
//! | `classical.rs` | docs/model.md §19: [`Classical`], `J^T (Kd e + Bd edot) + C^ qd + G^` |
//! | `serial_classical.rs` | docs/model.md §19 on a serial arm: [`SerialClassical`], with the dynamically consistent null-space term |

mod adaptive;
mod classical;
mod observation;
mod planar;
mod robust;
mod serial;
mod serial_classical;

use std::fmt;
use std::sync::Arc;

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix};

pub use adaptive::Adaptive;
pub use classical::Classical;
pub use observation::Observation;
pub use planar::{Planar, PlanarModel, PlanarPose};
pub use robust::Robust;
pub use serial::{Serial, SerialModel, SerialPose, SerialRobust};
pub use serial_classical::SerialClassical;

use crate::dynamics::Body;
use crate::params::{ControllerKind, Params};
use crate::record::Terms;

/// A dense vector or matrix of an observation or a command: its shape and its numbers in
/// column-major order. Implemented by every nalgebra matrix with owned storage, fixed-size
/// (`Vector2`, `Matrix2`) or dynamic (`DVector`, `DMatrix`).
pub trait Dense: Clone + fmt::Debug + Send + Sync + 'static {
    /// `(rows, columns)`; a vector is one column.
    fn shape(&self) -> (usize, usize);
    /// The numbers, column by column.
    fn values(&self) -> &[f64];
    /// Zeros of the same shape.
    fn zeros_like(&self) -> Self;
    /// A value of this type with `shape` and the column-major `values`; `None` when this type
    /// cannot have that shape or the count of values is not `rows * columns`.
    fn from_values(shape: (usize, usize), values: &[f64]) -> Option<Self>;
}

impl<R: Dim, C: Dim> Dense for OMatrix<f64, R, C>
where
    DefaultAllocator: Allocator<R, C>,
    OMatrix<f64, R, C>: Send + Sync,
{
    fn shape(&self) -> (usize, usize) {
        (self.nrows(), self.ncols())
    }

    fn values(&self) -> &[f64] {
        self.as_slice()
    }

    fn zeros_like(&self) -> Self {
        OMatrix::zeros_generic(R::from_usize(self.nrows()), C::from_usize(self.ncols()))
    }

    fn from_values((rows, cols): (usize, usize), values: &[f64]) -> Option<Self> {
        let fits = |want: Option<usize>, n: usize| want.is_none_or(|w| w == n);
        if !fits(R::try_to_usize(), rows)
            || !fits(C::try_to_usize(), cols)
            || rows.checked_mul(cols) != Some(values.len())
        {
            return None;
        }
        Some(OMatrix::from_column_slice_generic(
            R::from_usize(rows),
            C::from_usize(cols),
            values,
        ))
    }
}

/// One kind of arm as a control law sees it: the types of its joint vectors, its task vectors
/// (positions, velocities, forces), its Jacobian and its joint-space matrices, the pose data its
/// kinematics computed once per evaluation, and its estimated model.
pub trait Arm: 'static {
    /// A joint-space vector (n): q, qd, tau, S_q.
    type Joints: Dense;
    /// A task-space vector (the task's dimension): X, X_dot, Xd, Fe.
    type Task: Dense;
    /// A task-by-joints matrix: J, Jdot.
    type Jacobian: Dense;
    /// A joints-by-joints matrix: M^, C^.
    type Inertia: Dense;
    /// The regressor `W` of Property 3: joints by parameters.
    type Regressor: Dense;
    /// The parameter vector `p` of Property 3 ((59) for the planar arm).
    type Parameters: Dense;
    /// What the kinematics computed once for the pose and the laws reuse (the planar arm's
    /// sines, cosines and det J).
    type Pose: Clone + fmt::Debug + Send + Sync + 'static;
    /// The controller's model of the arm, its estimate p^ (Table 2 for the planar arm).
    type Model: Dynamics<Self> + Clone + fmt::Debug + Send + Sync + 'static;

    /// The pose data as named arrays, `(name, (rows, columns), column-major values)`, for a law
    /// written outside Rust (a Python callable's `obs.pose`). None by default.
    fn pose_arrays(_pose: &Self::Pose) -> Vec<(&'static str, (usize, usize), Vec<f64>)> {
        Vec::new()
    }
}

/// The estimated dynamics `M^(q)`, `C^(q, qd)`, `G^(q)` of an arm (docs/model.md §2 with the
/// estimated parameters), computed on demand.
pub trait Dynamics<A: Arm + ?Sized> {
    /// `M^(q)`, kg m^2.
    fn mass(&self, pose: &A::Pose, q: &A::Joints) -> A::Inertia;
    /// `C^(q, qd)` in Christoffel form (Property 2), N m s.
    fn coriolis(&self, pose: &A::Pose, q: &A::Joints, qd: &A::Joints) -> A::Inertia;
    /// `G^(q)`, N m.
    fn gravity(&self, pose: &A::Pose, q: &A::Joints) -> A::Joints;
    /// The regressor `W(q, qd, qd_r, qdd_r)` of Property 3 (Christoffel form), with
    /// `W p^ = M^ qdd_r + C^ qd_r + G^`.
    fn regressor(
        &self,
        pose: &A::Pose,
        q: &A::Joints,
        qd: &A::Joints,
        qd_r: &A::Joints,
        qdd_r: &A::Joints,
    ) -> A::Regressor;
    /// The estimated parameters `p^`.
    fn parameters(&self) -> A::Parameters;
}

/// A control law: the joint torque from one observation. Evaluated at every RK4 stage of the
/// continuous-time loop and at every tick of the sampled loop (docs/model.md §§8 and 13), so
/// a law keeps no state of its own between calls: state that evolves belongs to the ODE (as
/// `phi^` of (57) does).
///
/// A law implements one of [`Controller::control`] and [`Controller::control_into`] (each
/// one's default calls the other; a law that implements neither recurses without end): a law
/// that builds its command by value (the planar arm's) implements `control`, one that writes
/// into a command it is handed, allocating nothing (a serial arm's), `control_into`.
pub trait Controller<A: Arm + ?Sized>: Send + Sync {
    /// The command for this instant, or why there is none. By default a fresh command of the
    /// arm's shape (zeros like `obs.q`) filled by [`Controller::control_into`].
    fn control(&self, obs: &Observation<'_, A>) -> Result<Command<A>, ControlError> {
        let mut out = Command::torque(obs.q.zeros_like());
        self.control_into(obs, &mut out)?;
        Ok(out)
    }

    /// The command for this instant into `out` (a command of the arm's shape from an earlier
    /// call), so that a law whose vectors live on the heap (a serial arm's) need allocate
    /// nothing. By default `out` becomes [`Controller::control`]'s command.
    fn control_into(
        &self,
        obs: &Observation<'_, A>,
        out: &mut Command<A>,
    ) -> Result<(), ControlError> {
        *out = self.control(obs)?;
        Ok(())
    }

    /// Whether the loop runs the impedance filter (14)-(15) for this law, so that the
    /// observation's `X~d` moves with the force (docs/model.md §4). `false` for a law without
    /// one (the classical controller, §19): `y` stays zero and `X~d = Xd`.
    fn uses_filter(&self) -> bool {
        true
    }
}

/// What a law commands, and what it reports for recording (docs/model.md §§11 and 15).
#[derive(Clone, Debug, PartialEq)]
pub struct Command<A: Arm + ?Sized> {
    /// Joint torque, N m, before the actuator's clamp (`controller.torque_limit`).
    pub tau: A::Joints,
    /// `S_q`, rad/s (zero for a law that has none).
    pub s_q: A::Joints,
    /// `V` of (34), J (zero for a law that has none).
    pub v: f64,
    /// `eta`, or `eta^` of (57), N m (zero for a law that has none).
    pub eta: f64,
    /// `phi^_dot` of (57), integrated by the loop (zero for every other law).
    pub phi_dot: [f64; 2],
    /// The reference joint velocity `qp_dot` of (21), rad/s (zero for a law that has none).
    pub qp_dot: A::Joints,
    /// Its exact time derivative `qp_ddot` of (22), rad/s^2 (zero for a law that has none).
    pub qp_ddot: A::Joints,
    /// The terms of the torque, before any clamp: (47)'s or the classical controller's, zero
    /// where a law has none ([`Terms`]).
    pub terms: Terms<A::Joints>,
}

impl<A: Arm + ?Sized> Command<A> {
    /// A command of a torque alone: everything else it reports is zero.
    pub fn torque(tau: A::Joints) -> Command<A> {
        let zero = tau.zeros_like();
        Command {
            s_q: zero.clone(),
            v: 0.0,
            eta: 0.0,
            phi_dot: [0.0; 2],
            qp_dot: zero.clone(),
            qp_ddot: zero.clone(),
            terms: Terms {
                model: zero.clone(),
                force: zero.clone(),
                gamma: zero.clone(),
                u: zero.clone(),
                u_r: zero.clone(),
                impedance: zero.clone(),
                null: zero,
            },
            tau,
        }
    }
}

/// Why a law gave no command.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// `J` cannot be inverted (`det J`, m^2, for the planar arm).
    Singular {
        /// `det J`, m^2.
        det: f64,
    },
    /// The task Jacobian's smallest singular value is below `robot.singular_threshold` (a
    /// serial arm, docs/model.md §18.7).
    SingularTask,
    /// The law failed: what it said (a Python exception, a torque of the wrong shape, ...).
    Failed(String),
}

/// The law a planar loop runs: a built-in one of `controller.kind`, or one from outside.
#[derive(Clone)]
pub enum Law {
    /// (47).
    Robust(Robust),
    /// (57).
    Adaptive(Adaptive),
    /// The classical torque-based impedance controller (docs/model.md §19).
    Classical(Classical),
    /// Any other [`Controller`] of the planar arm.
    Custom(Arc<dyn Controller<Planar>>),
}

impl Law {
    /// The built-in law of `controller.kind`, with the gains of `p` and its estimated body.
    pub fn builtin(p: &Params) -> Law {
        let estimate = Body::from(&p.estimate);
        match p.controller.kind {
            ControllerKind::Robust => Law::Robust(Robust::new(&p.controller, &estimate)),
            ControllerKind::Adaptive => Law::Adaptive(Adaptive::new(&p.controller, &estimate)),
            ControllerKind::Classical => Law::Classical(Classical::new(p)),
        }
    }
}

/// The law of the variant. The loop itself matches on the variant once per chunk of steps and
/// runs a copy of its step for each law ([`crate::stepper`]), so that (47) and (57) are
/// inlined into it.
impl Controller<Planar> for Law {
    fn control(&self, obs: &Observation<'_, Planar>) -> Result<Command<Planar>, ControlError> {
        match self {
            Law::Robust(c) => c.control(obs),
            Law::Adaptive(c) => c.control(obs),
            Law::Classical(c) => c.control(obs),
            Law::Custom(c) => c.control(obs),
        }
    }

    fn uses_filter(&self) -> bool {
        match self {
            Law::Robust(c) => c.uses_filter(),
            Law::Adaptive(c) => c.uses_filter(),
            Law::Classical(c) => c.uses_filter(),
            Law::Custom(c) => c.uses_filter(),
        }
    }
}

impl fmt::Debug for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Law::Robust(c) => f.debug_tuple("Robust").field(c).finish(),
            Law::Adaptive(c) => f.debug_tuple("Adaptive").field(c).finish(),
            Law::Classical(c) => f.debug_tuple("Classical").field(c).finish(),
            Law::Custom(_) => f.write_str("Custom(..)"),
        }
    }
}
