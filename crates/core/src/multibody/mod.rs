//! Rigid-body dynamics of a serial arm from a URDF (docs/model.md §18): a [`Model`] built once from
//! a [`crate::urdf::Description`] (the chain from the root to the tool, fixed joints merged, locked
//! joints merged at their value), and a [`Data`] workspace the algorithms write into, so that no
//! evaluation allocates. The dynamics take the parameter vector `p` (10 per body, Pinocchio's
//! order, [`spatial::Inertia`]) as an argument: the plant (with its payload) and the controller's
//! estimate are the same code with different `p`.
//!
//! | file | what |
//! |---|---|
//! | `spatial.rs` | motion and force vectors, transforms, the ten inertial parameters |
//! | `model.rs` | [`Model::from_description`]: chain, merges, locks, checks |
//! | `kinematics.rs` | poses, the tool pose, `J` (6 x n, world frame), `Jdot`, `Jdot qd` |
//! | `crba.rs` | `M(q)` by the composite-rigid-body algorithm |
//! | `rnea.rs` | inverse dynamics, `C(q, qd) qd_r` in the Christoffel form, the matrix `C`, `G` |
//! | `regressor.rs` | `W(q, qd, qd_r, qdd_r)` (n x 10n) with `W p = M qdd_r + C qd_r + G` |
//! | `linalg.rs` | in-place Cholesky and LU solves on slices (no allocation) |
//!
//! ```
//! use impedance_core::multibody::{Data, Model, ModelOptions};
//! let model = Model::shipped("panda", &ModelOptions::default()).unwrap();
//! assert_eq!(model.n(), 7);
//! let mut data = Data::new(&model);
//! let q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
//! model.forward(&mut data, &q).unwrap();
//! model.crba(&mut data, &model.p);
//! assert!(data.m[0] > 0.0);
//! ```

// Index loops mirror the equations' subscripts (and run over several arrays at once).
#![allow(clippy::needless_range_loop)]

pub mod crba;
pub mod kinematics;
pub mod linalg;
mod model;
pub mod regressor;
pub mod rnea;
pub mod spatial;
#[cfg(test)]
mod test_support;

use nalgebra::Vector3;

pub use model::{Joint, JointKind, ModelOptions, SHIPPED};
use spatial::{Force, Inertia, Xform};

use crate::urdf::{UrdfError, UrdfErrorKind};

/// The most moving joints a model may have.
pub const MAX_JOINTS: usize = 64;

/// A serial arm: `n` moving joints from the fixed root to the tool (docs/model.md §18).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The URDF's file name (for errors).
    pub file: String,
    /// The robot's name.
    pub name: String,
    /// The root link's name.
    pub root: String,
    /// The tool link's name.
    pub tool_link: String,
    /// The moving joints, root first.
    pub joints: Vec<Joint>,
    /// The tool frame in the last body's frame.
    pub tool: Xform,
    /// Gravity in the world (= root link) frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// The bodies' parameters, 10 per body in Pinocchio's order (docs/model.md §18).
    pub p: Vec<f64>,
}

/// The workspace of a [`Model`]'s algorithms: every buffer sized once, so that evaluations
/// allocate nothing. Row-major matrices in flat vectors.
#[derive(Clone, Debug)]
pub struct Data {
    n: usize,
    /// Body `i` in its parent's frame at the current `q`.
    pub rel: Vec<Xform>,
    /// Body `i` in the world frame.
    pub world: Vec<Xform>,
    /// The tool frame in the world frame.
    pub tool: Xform,
    /// Joint `i`'s axis in the world frame.
    pub axis: Vec<Vector3<f64>>,
    /// `M` (n x n), from [`Model::crba`].
    pub m: Vec<f64>,
    /// `J` (6 x n): linear rows 0-2, angular rows 3-5, world frame, from [`Model::jacobian`].
    pub j: Vec<f64>,
    /// `dJ/dt` (6 x n) along `qd`, from [`Model::jacobian_dot`].
    pub jdot: Vec<f64>,
    /// `W` (n x 10n), from [`Model::regressor`].
    pub w: Vec<f64>,
    pub(crate) f: Vec<Force>,
    pub(crate) ic: Vec<Inertia>,
    pub(crate) yb: Vec<[Force; 10]>,
    pub(crate) omega: Vec<Vector3<f64>>,
    pub(crate) vel: Vec<Vector3<f64>>,
    /// Per body `(v, vr, a)` of [`Model::reference_motions`].
    pub(crate) motions: Vec<[spatial::Motion; 3]>,
}

impl Data {
    /// The workspace for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.n();
        Data {
            n,
            rel: vec![Xform::IDENTITY; n],
            world: vec![Xform::IDENTITY; n],
            tool: Xform::IDENTITY,
            axis: vec![Vector3::zeros(); n],
            m: vec![0.0; n * n],
            j: vec![0.0; 6 * n],
            jdot: vec![0.0; 6 * n],
            w: vec![0.0; n * 10 * n],
            f: vec![Force::default(); n],
            ic: vec![Inertia::default(); n],
            yb: vec![[Force::default(); 10]; n],
            omega: vec![Vector3::zeros(); n],
            vel: vec![Vector3::zeros(); n],
            motions: vec![[spatial::Motion::default(); 3]; n],
        }
    }

    /// The number of joints it was made for.
    pub fn n(&self) -> usize {
        self.n
    }
}

impl Model {
    /// The number of moving joints.
    pub fn n(&self) -> usize {
        self.joints.len()
    }

    /// The joints' names, root first.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// An error that a joint-space vector `what` has `len` entries instead of `n`.
    pub fn check_len(&self, what: &str, len: usize) -> Result<(), UrdfError> {
        if len == self.n() {
            Ok(())
        } else {
            Err(UrdfError::new(
                UrdfErrorKind::BadState,
                &self.file,
                format!(
                    "{what} has {len} entries; the arm has {} joints ({})",
                    self.n(),
                    self.joint_names().join(", ")
                ),
            ))
        }
    }

    /// The parameters of the body of joint `i` (0-based).
    pub fn body(&self, i: usize) -> Inertia {
        Inertia::from_params(&self.p[10 * i..10 * i + 10])
    }

    /// The ten parameters of a point mass `mass` (kg) at `offset` (m, tool frame), in the last
    /// body's frame (docs/model.md §18's payload).
    pub fn payload(&self, mass: f64, offset: &[f64; 3]) -> [f64; 10] {
        let c = self
            .tool
            .apply_point(&Vector3::new(offset[0], offset[1], offset[2]));
        Inertia::from_com(mass, &c, &nalgebra::Matrix3::zeros()).to_params()
    }
}
