//! Inverse dynamics by the recursive Newton-Euler algorithm in body frames (docs/model.md §18),
//! and its Christoffel form: the symmetric bilinear `C(q, qd) qd_r` whose quadratic form is RNEA's
//! velocity product, so that `Mdot - 2C` is skew-symmetric (Property 2).
//!
//! Forward, body `i` from its parent through `X_i`: `v_i = X_i v + S_i qd_i`, `vr_i = X_i vr +
//! S_i qdr_i`, `a_i = X_i a + S_i qddr_i + (v_i x S_i qdr_i + vr_i x S_i qd_i) / 2` (the root's `a`
//! is `-g`); `f_i = I_i a_i + (v_i x* I_i vr_i + vr_i x* I_i v_i) / 2`. Backward: `tau_i = S_i . f_i`,
//! `f_parent += X_i* f_i`. With `qd_r = qd` this is RNEA itself.

use nalgebra::Vector3;

use super::crba::{project, subspace};
use super::spatial::{Inertia, Motion};
use super::{Data, JointKind, Model};
use crate::urdf::UrdfError;

/// `m + S q`, the motion `m` plus the joint's motion at the rate `q` (rad/s or m/s, docs/model.md
/// §18.3). For a revolute joint (`S = (a, 0)`) the linear part is `m.v` itself: the dense
/// `m.v + 0 q` adds a zero, so the value is the same bits (a zero's sign aside).
#[inline(always)]
pub(crate) fn add_joint(kind: JointKind, axis: &Vector3<f64>, m: &Motion, q: f64) -> Motion {
    match kind {
        JointKind::Revolute => Motion {
            w: m.w + axis * q,
            v: m.v,
        },
        JointKind::Prismatic => m.add(&subspace(kind, axis).scale(q)),
    }
}

/// `m x (S q)`, the motion cross product with the joint's motion at the rate `q` (rad/s or m/s,
/// docs/model.md §18.3). For a revolute joint it is `(w x a q, v x a q)`: the dense product's
/// `w x 0` term is a zero added, so the value is the same bits (a zero's sign aside).
#[inline(always)]
fn cross_joint(kind: JointKind, axis: &Vector3<f64>, m: &Motion, q: f64) -> Motion {
    match kind {
        JointKind::Revolute => {
            let s = axis * q;
            Motion {
                w: m.w.cross(&s),
                v: m.v.cross(&s),
            }
        }
        JointKind::Prismatic => m.cross(&subspace(kind, axis).scale(q)),
    }
}

impl Model {
    /// `M(q) qdd_r + C(q, qd) qd_r + G(q)` (with `gravity`; without, the `G` term is dropped) with
    /// the parameters `p` into `tau`, after [`Model::forward`]. `C` is the Christoffel matrix.
    #[allow(clippy::too_many_arguments)]
    pub fn christoffel(
        &self,
        data: &mut Data,
        p: &[f64],
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
        gravity: bool,
        tau: &mut [f64],
    ) -> Result<(), UrdfError> {
        self.check_len("qd", qd.len())?;
        self.check_len("qd_r", qd_r.len())?;
        self.check_len("qdd_r", qdd_r.len())?;
        self.check_len("tau", tau.len())?;
        self.reference_motions(data, qd, qd_r, qdd_r, gravity);
        self.christoffel_forces(data, p, tau);
        Ok(())
    }

    /// The forward pass of [`Model::christoffel`] into `data`: per body `(v, vr, a)`, the velocity
    /// along `qd`, along `qd_r` and the symmetric acceleration, which [`Model::christoffel`]'s
    /// forces and [`Model::regressor_products`]'s columns share. The lengths are the caller's to
    /// check.
    pub(crate) fn reference_motions(
        &self,
        data: &mut Data,
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
        gravity: bool,
    ) {
        let mut v = Motion::default();
        let mut vr = Motion::default();
        let mut a = Motion {
            w: nalgebra::Vector3::zeros(),
            v: if gravity {
                -self.gravity
            } else {
                nalgebra::Vector3::zeros()
            },
        };
        for (i, j) in self.joints.iter().enumerate() {
            let x = &data.rel[i];
            let (kind, axis) = (j.kind, &j.axis);
            v = add_joint(kind, axis, &x.motion_to_child(&v), qd[i]);
            vr = add_joint(kind, axis, &x.motion_to_child(&vr), qd_r[i]);
            let bias =
                cross_joint(kind, axis, &v, qd_r[i]).add(&cross_joint(kind, axis, &vr, qd[i]));
            a = add_joint(kind, axis, &x.motion_to_child(&a), qdd_r[i]).add(&bias.scale(0.5));
            data.motions[i] = [v, vr, a];
        }
    }

    /// The forces and the backward pass of [`Model::christoffel`] with the parameters `p`, from
    /// the motions of [`Model::reference_motions`], into `tau`.
    pub(crate) fn christoffel_forces(&self, data: &mut Data, p: &[f64], tau: &mut [f64]) {
        for i in 0..self.n() {
            let [v, vr, a] = &data.motions[i];
            let inertia = Inertia::from_params(&p[10 * i..10 * i + 10]);
            let vp = v.cross_force(&inertia.apply(vr));
            let pv = vr.cross_force(&inertia.apply(v));
            data.f[i] = inertia.apply(a).add(&vp.add(&pv).scale(0.5));
        }
        for i in (0..self.n()).rev() {
            let j = &self.joints[i];
            tau[i] = project(j.kind, &j.axis, &data.f[i]);
            if i > 0 {
                let up = data.rel[i].force_to_parent(&data.f[i]);
                data.f[i - 1] = data.f[i - 1].add(&up);
            }
        }
    }

    /// Inverse dynamics `M(q) qdd + C(q, qd) qd + G(q)` with the parameters `p` into `tau`, after
    /// [`Model::forward`] (RNEA).
    pub fn rnea(
        &self,
        data: &mut Data,
        p: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<(), UrdfError> {
        self.check_len("qd", qd.len())?;
        self.check_len("qdd", qdd.len())?;
        self.check_len("tau", tau.len())?;
        let mut v = Motion::default();
        let mut a = Motion {
            w: nalgebra::Vector3::zeros(),
            v: -self.gravity,
        };
        for (i, j) in self.joints.iter().enumerate() {
            let x = &data.rel[i];
            let (kind, axis) = (j.kind, &j.axis);
            v = add_joint(kind, axis, &x.motion_to_child(&v), qd[i]);
            a = add_joint(kind, axis, &x.motion_to_child(&a), qdd[i])
                .add(&cross_joint(kind, axis, &v, qd[i]));
            let inertia = Inertia::from_params(&p[10 * i..10 * i + 10]);
            data.f[i] = inertia.apply(&a).add(&v.cross_force(&inertia.apply(&v)));
        }
        for i in (0..self.n()).rev() {
            let j = &self.joints[i];
            tau[i] = project(j.kind, &j.axis, &data.f[i]);
            if i > 0 {
                let up = data.rel[i].force_to_parent(&data.f[i]);
                data.f[i - 1] = data.f[i - 1].add(&up);
            }
        }
        Ok(())
    }

    /// `G(q)` with the parameters `p` into `g`, after [`Model::forward`].
    pub fn gravity_torque(
        &self,
        data: &mut Data,
        p: &[f64],
        g: &mut [f64],
    ) -> Result<(), UrdfError> {
        self.check_len("G", g.len())?;
        let mut a = Motion {
            w: nalgebra::Vector3::zeros(),
            v: -self.gravity,
        };
        for i in 0..self.n() {
            a = data.rel[i].motion_to_child(&a);
            data.f[i] = Inertia::from_params(&p[10 * i..10 * i + 10]).apply(&a);
        }
        for i in (0..self.n()).rev() {
            let j = &self.joints[i];
            g[i] = project(j.kind, &j.axis, &data.f[i]);
            if i > 0 {
                let up = data.rel[i].force_to_parent(&data.f[i]);
                data.f[i - 1] = data.f[i - 1].add(&up);
            }
        }
        Ok(())
    }

    /// The Christoffel matrix `C(q, qd)` (n x n, row-major) into `c`, after [`Model::forward`]:
    /// column `k` is `C(q, qd) e_k`: `n` passes of [`Model::christoffel`] (for inspection and
    /// tests: it allocates its scratch vectors).
    pub fn coriolis_matrix(
        &self,
        data: &mut Data,
        p: &[f64],
        qd: &[f64],
        c: &mut [f64],
    ) -> Result<(), UrdfError> {
        let n = self.n();
        self.check_len("qd", qd.len())?;
        if c.len() != n * n {
            return self.check_len("C", c.len() / n.max(1));
        }
        let mut e = vec![0.0; n];
        let zero = vec![0.0; n];
        let mut col = vec![0.0; n];
        for k in 0..n {
            e.iter_mut().for_each(|x| *x = 0.0);
            e[k] = 1.0;
            self.christoffel(data, p, qd, &e, &zero, false, &mut col)?;
            for i in 0..n {
                c[i * n + k] = col[i];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::test_support::{backward, dense_sq, dense_step, Lcg};
    use crate::multibody::ModelOptions;

    /// [`Model::rnea`]'s forward pass with the dense `S q` (its zero linear part included): the
    /// arithmetic the revolute joints' shortcut must reproduce.
    fn dense_rnea(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        let mut v = Motion::default();
        let mut a = Motion {
            w: Vector3::zeros(),
            v: -model.gravity,
        };
        for (i, j) in model.joints.iter().enumerate() {
            let x = &data.rel[i];
            v = dense_step(x, j, &v, qd[i]);
            a = dense_step(x, j, &a, qdd[i]).add(&v.cross(&dense_sq(j, qd[i])));
            let inertia = Inertia::from_params(&model.p[10 * i..10 * i + 10]);
            data.f[i] = inertia.apply(&a).add(&v.cross_force(&inertia.apply(&v)));
        }
        backward(model, data, tau);
    }

    /// The revolute joints' `m + S q` and `m x S q` give the dense pass's torques exactly, at
    /// random states of the Panda, the UR5 and the paper's arm, at rest and moving.
    #[test]
    fn revolute_shortcut_gives_the_dense_passs_bits() {
        let mut rng = Lcg::new(13);
        for name in ["panda", "ur5", "paper-arm"] {
            let model = Model::shipped(name, &ModelOptions::default()).unwrap();
            let n = model.n();
            let mut data = Data::new(&model);
            for case in 0..300 {
                let q = rng.vector(n, -3.0, 3.0);
                let mut qd = rng.vector(n, -2.0, 2.0);
                let qdd = rng.vector(n, -5.0, 5.0);
                if case % 4 == 0 {
                    qd.iter_mut().for_each(|x| *x = 0.0);
                }
                model.forward(&mut data, &q).unwrap();
                let (mut t0, mut t1) = (vec![0.0; n], vec![0.0; n]);
                dense_rnea(&model, &mut data, &qd, &qdd, &mut t0);
                model.rnea(&mut data, &model.p, &qd, &qdd, &mut t1).unwrap();
                // `==` also equates the zeros of either sign, the one difference allowed.
                assert_eq!(t0, t1, "{name}, case {case}");
            }
        }
    }
}
