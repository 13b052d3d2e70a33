//! The regressor `W(q, qd, qd_r, qdd_r)` (n x 10n) of Property 3 for a URDF arm
//! (docs/model.md §18): `W p = M(q) qdd_r + C(q, qd) qd_r + G(q)` for every parameter vector `p`,
//! with `C` the Christoffel matrix.
//!
//! It is [`Model::christoffel`] with the body's inertia left symbolic: body `j`'s force is
//! `Y_j pi_j`, with `Y_j` (6 x 10) the regressor of `I a_j + (v_j x* I vr_j + vr_j x* I v_j) / 2`,
//! and row `i <= j` of `W`'s block `j` is `S_i . (X*_(i+1) ... X*_j Y_j)`.

use super::crba::project;
use super::crba::subspace;
use super::spatial::{Force, Motion};
use super::{Data, Model};
use crate::urdf::UrdfError;
use nalgebra::Vector3;

/// The ten columns of `I m` as functions of the parameters `[m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz,
/// Iyz, Izz]`: `I (w, v) = (Ibar w + h x v, m v - h x w)`.
#[inline(always)]
fn inertia_columns(m: &Motion) -> [Force; 10] {
    let (w, v) = (&m.w, &m.v);
    let z = Vector3::zeros();
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    let h = |k: usize| Force {
        n: e[k].cross(v),
        f: w.cross(&e[k]),
    };
    let i = |n: Vector3<f64>| Force { n, f: z };
    [
        Force { n: z, f: *v },
        h(0),
        h(1),
        h(2),
        i(Vector3::new(w.x, 0.0, 0.0)),
        i(Vector3::new(w.y, w.x, 0.0)),
        i(Vector3::new(0.0, w.y, 0.0)),
        i(Vector3::new(w.z, 0.0, w.x)),
        i(Vector3::new(0.0, w.z, w.y)),
        i(Vector3::new(0.0, 0.0, w.z)),
    ]
}

impl Model {
    /// `W(q, qd, qd_r, qdd_r)` (n x 10n, row-major) into `data.w`, after [`Model::forward`].
    pub fn regressor(
        &self,
        data: &mut Data,
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
    ) -> Result<(), UrdfError> {
        self.check_len("qd", qd.len())?;
        self.check_len("qd_r", qd_r.len())?;
        self.check_len("qdd_r", qdd_r.len())?;
        let n = self.n();
        let mut v = Motion::default();
        let mut vr = Motion::default();
        let mut a = Motion {
            w: Vector3::zeros(),
            v: -self.gravity,
        };
        for (i, j) in self.joints.iter().enumerate() {
            let x = &data.rel[i];
            let s = subspace(j.kind, &j.axis);
            v = x.motion_to_child(&v).add(&s.scale(qd[i]));
            vr = x.motion_to_child(&vr).add(&s.scale(qd_r[i]));
            let bias = v.cross(&s.scale(qd_r[i])).add(&vr.cross(&s.scale(qd[i])));
            a = x
                .motion_to_child(&a)
                .add(&s.scale(qdd_r[i]))
                .add(&bias.scale(0.5));
            let ya = inertia_columns(&a);
            let yv = inertia_columns(&v);
            let yr = inertia_columns(&vr);
            for k in 0..10 {
                let sym = v.cross_force(&yr[k]).add(&vr.cross_force(&yv[k]));
                data.yb[i][k] = ya[k].add(&sym.scale(0.5));
            }
        }
        let cols = 10 * n;
        data.w.iter_mut().for_each(|x| *x = 0.0);
        for b in 0..n {
            let mut f = data.yb[b];
            let mut i = b;
            loop {
                let j = &self.joints[i];
                for (k, fk) in f.iter().enumerate() {
                    data.w[i * cols + 10 * b + k] = project(j.kind, &j.axis, fk);
                }
                if i == 0 {
                    break;
                }
                for fk in f.iter_mut() {
                    *fk = data.rel[i].force_to_parent(fk);
                }
                i -= 1;
            }
        }
        Ok(())
    }
}

/// A number of the regressor's columns that is either a structural zero (an entry of
/// [`inertia_columns`] that is zero whatever the motion) or a value. Arithmetic on it drops the
/// structural zeros' terms: `0 + x = x`, `x - 0 = x`, `0 - x = -x`, `0 x = 0`, all exact for
/// finite `x`, so that the values are those of the dense columns' arithmetic bit for bit (a
/// zero's sign aside), at a fraction of the operations (docs/model.md §18.3).
#[derive(Clone, Copy, Debug)]
enum Z {
    Zero,
    Num(f64),
}

impl Z {
    #[inline(always)]
    fn add(self, b: Z) -> Z {
        match (self, b) {
            (Z::Zero, x) | (x, Z::Zero) => x,
            (Z::Num(a), Z::Num(b)) => Z::Num(a + b),
        }
    }

    #[inline(always)]
    fn sub(self, b: Z) -> Z {
        match (self, b) {
            (x, Z::Zero) => x,
            (Z::Zero, Z::Num(b)) => Z::Num(-b),
            (Z::Num(a), Z::Num(b)) => Z::Num(a - b),
        }
    }

    #[inline(always)]
    fn mul(self, b: Z) -> Z {
        match (self, b) {
            (Z::Num(a), Z::Num(b)) => Z::Num(a * b),
            _ => Z::Zero,
        }
    }

    #[inline(always)]
    fn value(self) -> f64 {
        match self {
            Z::Zero => 0.0,
            Z::Num(x) => x,
        }
    }
}

/// A 3-vector of [`Z`]: nalgebra's `cross`, `dot`, `+` and `* s` in the same order of
/// operations.
#[derive(Clone, Copy, Debug)]
struct Z3([Z; 3]);

impl Z3 {
    const ZERO: Z3 = Z3([Z::Zero; 3]);

    #[inline(always)]
    fn of(v: &Vector3<f64>) -> Z3 {
        Z3([Z::Num(v.x), Z::Num(v.y), Z::Num(v.z)])
    }

    /// The unit vector `e_k`.
    #[inline(always)]
    fn unit(k: usize) -> Z3 {
        let mut e = Z3::ZERO;
        e.0[k] = Z::Num(1.0);
        e
    }

    #[inline(always)]
    fn cross(&self, b: &Z3) -> Z3 {
        let [ax, ay, az] = self.0;
        let [bx, by, bz] = b.0;
        Z3([
            ay.mul(bz).sub(az.mul(by)),
            az.mul(bx).sub(ax.mul(bz)),
            ax.mul(by).sub(ay.mul(bx)),
        ])
    }

    #[inline(always)]
    fn dot(&self, b: &Z3) -> Z {
        let [ax, ay, az] = self.0;
        let [bx, by, bz] = b.0;
        ax.mul(bx).add(ay.mul(by)).add(az.mul(bz))
    }

    #[inline(always)]
    fn add(&self, b: &Z3) -> Z3 {
        Z3(std::array::from_fn(|i| self.0[i].add(b.0[i])))
    }

    #[inline(always)]
    fn scale(&self, s: Z) -> Z3 {
        Z3(std::array::from_fn(|i| self.0[i].mul(s)))
    }
}

/// A force of [`Z3`]s: one column of a body's regressor `Y`.
#[derive(Clone, Copy, Debug)]
struct ZForce {
    n: Z3,
    f: Z3,
}

impl ZForce {
    #[inline(always)]
    fn add(&self, b: &ZForce) -> ZForce {
        ZForce {
            n: self.n.add(&b.n),
            f: self.f.add(&b.f),
        }
    }

    #[inline(always)]
    fn scale(&self, s: Z) -> ZForce {
        ZForce {
            n: self.n.scale(s),
            f: self.f.scale(s),
        }
    }
}

/// A motion of [`Z3`]s.
#[derive(Clone, Copy, Debug)]
struct ZMotion {
    w: Z3,
    v: Z3,
}

impl ZMotion {
    #[inline(always)]
    fn of(m: &Motion) -> ZMotion {
        ZMotion {
            w: Z3::of(&m.w),
            v: Z3::of(&m.v),
        }
    }

    /// [`Motion::cross_force`].
    #[inline(always)]
    fn cross_force(&self, f: &ZForce) -> ZForce {
        ZForce {
            n: self.w.cross(&f.n).add(&self.v.cross(&f.f)),
            f: self.w.cross(&f.f),
        }
    }
}

/// Column `k` of [`inertia_columns`] with its structural zeros.
#[inline(always)]
fn inertia_column(k: usize, m: &ZMotion) -> ZForce {
    let (w, v) = (&m.w, &m.v);
    let z = Z::Zero;
    let [wx, wy, wz] = w.0;
    let i = |n: [Z; 3]| ZForce {
        n: Z3(n),
        f: Z3::ZERO,
    };
    match k {
        0 => ZForce { n: Z3::ZERO, f: *v },
        1..=3 => {
            let e = Z3::unit(k - 1);
            ZForce {
                n: e.cross(v),
                f: w.cross(&e),
            }
        }
        4 => i([wx, z, z]),
        5 => i([wy, wx, z]),
        6 => i([z, wy, z]),
        7 => i([wz, z, wx]),
        8 => i([z, wz, wy]),
        _ => i([z, z, wz]),
    }
}

/// Column `K` of a body's `Y = I a + (v x* I vr + vr x* I v) / 2` for the motions `[a, v, vr,
/// w]`: `(W^T s)_K = Y_K . w` into `wts[K]`, and `Y_K (W^T s)_K` added to the body's force `f`.
#[inline(always)]
fn column<const K: usize>(m: [&ZMotion; 4], wts: &mut [f64], f: &mut ZForce) {
    let [a, v, vr, w] = m;
    let sym = v
        .cross_force(&inertia_column(K, vr))
        .add(&vr.cross_force(&inertia_column(K, v)));
    let y = inertia_column(K, a).add(&sym.scale(Z::Num(0.5)));
    let t = y.n.dot(&w.w).add(y.f.dot(&w.v));
    wts[K] = t.value();
    *f = f.add(&y.scale(t));
}

impl Model {
    /// `W^T s` (10 n) into `wts` and `W (W^T s)` (n) into `wwts`, with `W = W(q, qd, qd_r,
    /// qdd_r)`, without forming `W`, after [`Model::forward`]: by duality block `j` of `W^T s` is
    /// `Y_j^T w_j` with `w_j = X_j w_(j-1) + S_j s_j` (the velocity recursion driven by `s`), and
    /// `W x` is the backward pass of the body forces `Y_j x_j`. O(n) where forming `W` is O(n^2).
    /// The columns of `Y_j` keep their structural zeros out of the arithmetic (`Z`): the same
    /// numbers as [`Model::regressor`]'s dense columns, in a third of the operations.
    #[allow(clippy::too_many_arguments)]
    pub fn regressor_products(
        &self,
        data: &mut Data,
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
        s: &[f64],
        wts: &mut [f64],
        wwts: &mut [f64],
    ) -> Result<(), UrdfError> {
        self.check_len("qd", qd.len())?;
        self.check_len("qd_r", qd_r.len())?;
        self.check_len("qdd_r", qdd_r.len())?;
        self.check_len("s", s.len())?;
        self.check_len("W s", wwts.len())?;
        if wts.len() != 10 * self.n() {
            return self.check_len("W^T s", wts.len() / 10);
        }
        self.reference_motions(data, qd, qd_r, qdd_r, true);
        self.products_of_motions(data, s, wts, wwts);
        Ok(())
    }

    /// [`Model::regressor_products`] from the motions of [`Model::reference_motions`] (with
    /// gravity) already in `data`. The lengths are the caller's to check.
    pub(crate) fn products_of_motions(
        &self,
        data: &mut Data,
        s: &[f64],
        wts: &mut [f64],
        wwts: &mut [f64],
    ) {
        let mut w = Motion::default();
        for (i, j) in self.joints.iter().enumerate() {
            let x = &data.rel[i];
            w = super::rnea::add_joint(j.kind, &j.axis, &x.motion_to_child(&w), s[i]);
            let [v, vr, a] = data.motions[i];
            let (za, zv, zr, zw) = (
                ZMotion::of(&a),
                ZMotion::of(&v),
                ZMotion::of(&vr),
                ZMotion::of(&w),
            );
            // Y_k = I_k a + (v x* I_k vr + vr x* I_k v) / 2; (W^T s)_k = Y_k . w; the body's
            // force Y (W^T s) summed over k in order.
            let mut f = ZForce {
                n: Z3::ZERO,
                f: Z3::ZERO,
            };
            let m = [&za, &zv, &zr, &zw];
            let t = &mut wts[10 * i..10 * i + 10];
            column::<0>(m, t, &mut f);
            column::<1>(m, t, &mut f);
            column::<2>(m, t, &mut f);
            column::<3>(m, t, &mut f);
            column::<4>(m, t, &mut f);
            column::<5>(m, t, &mut f);
            column::<6>(m, t, &mut f);
            column::<7>(m, t, &mut f);
            column::<8>(m, t, &mut f);
            column::<9>(m, t, &mut f);
            let val = |z: &Z3| Vector3::new(z.0[0].value(), z.0[1].value(), z.0[2].value());
            data.f[i] = Force {
                n: val(&f.n),
                f: val(&f.f),
            };
        }
        for i in (0..self.n()).rev() {
            let j = &self.joints[i];
            wwts[i] = project(j.kind, &j.axis, &data.f[i]);
            if i > 0 {
                let up = data.rel[i].force_to_parent(&data.f[i]);
                data.f[i - 1] = data.f[i - 1].add(&up);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::test_support::{backward, dense_sq, dense_step, Lcg};
    use crate::multibody::ModelOptions;

    /// [`Model::regressor_products`] with the dense columns of [`inertia_columns`]: the
    /// arithmetic the sparse columns must reproduce.
    fn dense_products(
        model: &Model,
        data: &mut Data,
        [qd, qd_r, qdd_r, s]: [&[f64]; 4],
        wts: &mut [f64],
        wwts: &mut [f64],
    ) {
        let mut v = Motion::default();
        let mut vr = Motion::default();
        let mut w = Motion::default();
        let mut a = Motion {
            w: Vector3::zeros(),
            v: -model.gravity,
        };
        for (i, j) in model.joints.iter().enumerate() {
            let x = &data.rel[i];
            v = dense_step(x, j, &v, qd[i]);
            vr = dense_step(x, j, &vr, qd_r[i]);
            w = dense_step(x, j, &w, s[i]);
            let bias = v
                .cross(&dense_sq(j, qd_r[i]))
                .add(&vr.cross(&dense_sq(j, qd[i])));
            a = dense_step(x, j, &a, qdd_r[i]).add(&bias.scale(0.5));
            let ya = inertia_columns(&a);
            let yv = inertia_columns(&v);
            let yr = inertia_columns(&vr);
            for k in 0..10 {
                let sym = v.cross_force(&yr[k]).add(&vr.cross_force(&yv[k]));
                let y = ya[k].add(&sym.scale(0.5));
                wts[10 * i + k] = y.n.dot(&w.w) + y.f.dot(&w.v);
                data.yb[i][k] = y;
            }
        }
        for i in 0..model.n() {
            let mut f = Force::default();
            for k in 0..10 {
                f = f.add(&data.yb[i][k].scale(wts[10 * i + k]));
            }
            data.f[i] = f;
        }
        backward(model, data, wwts);
    }

    /// The sparse columns give the dense columns' numbers exactly, at random states of the
    /// Panda, the UR5 and the paper's arm, at rest (exact zeros in the motions) and moving.
    #[test]
    fn sparse_columns_give_the_dense_columns_bits() {
        let mut rng = Lcg::new(11);
        for name in ["panda", "ur5", "paper-arm"] {
            let model = Model::shipped(name, &ModelOptions::default()).unwrap();
            let n = model.n();
            let mut data = Data::new(&model);
            for case in 0..200 {
                let q = rng.vector(n, -3.0, 3.0);
                let mut vs: Vec<Vec<f64>> = (0..4).map(|_| rng.vector(n, -2.0, 2.0)).collect();
                if case % 4 == 0 {
                    vs[0].iter_mut().for_each(|x| *x = 0.0);
                }
                model.forward(&mut data, &q).unwrap();
                let (mut t0, mut w0) = (vec![0.0; 10 * n], vec![0.0; n]);
                let (mut t1, mut w1) = (vec![0.0; 10 * n], vec![0.0; n]);
                let r = [&vs[0][..], &vs[1][..], &vs[2][..], &vs[3][..]];
                dense_products(&model, &mut data, r, &mut t0, &mut w0);
                model
                    .regressor_products(&mut data, r[0], r[1], r[2], r[3], &mut t1, &mut w1)
                    .unwrap();
                // `==` also equates the zeros of either sign, the one difference allowed.
                assert_eq!(t0, t1, "{name}: W^T s");
                assert_eq!(w0, w1, "{name}: W W^T s");
                assert!(w1.iter().all(|x| *x != 0.0), "{name}: a product is 0");
            }
        }
    }
}
