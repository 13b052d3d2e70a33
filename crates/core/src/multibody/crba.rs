//! The joint-space inertia `M(q)` by the composite-rigid-body algorithm (docs/model.md §18):
//! composite inertias from the tool to the root, then `M_ji = S_j . (X* ... I^c_i S_i)`.

use super::spatial::{Force, Inertia, Motion};
use super::{Data, JointKind, Model};
use nalgebra::Vector3;

/// The motion subspace of a joint: `(axis, 0)` (revolute) or `(0, axis)` (prismatic).
#[inline(always)]
pub(crate) fn subspace(kind: JointKind, axis: &nalgebra::Vector3<f64>) -> Motion {
    match kind {
        JointKind::Revolute => Motion {
            w: *axis,
            v: nalgebra::Vector3::zeros(),
        },
        JointKind::Prismatic => Motion {
            w: nalgebra::Vector3::zeros(),
            v: *axis,
        },
    }
}

/// `S . f`: the joint's share of a force.
#[inline(always)]
pub(crate) fn project(kind: JointKind, axis: &nalgebra::Vector3<f64>, f: &Force) -> f64 {
    match kind {
        JointKind::Revolute => axis.dot(&f.n),
        JointKind::Prismatic => axis.dot(&f.f),
    }
}

impl Model {
    /// `M(q)` (n x n, row-major, symmetric) with the parameters `p` (10 n) into `data.m`, after
    /// [`Model::forward`].
    pub fn crba(&self, data: &mut Data, p: &[f64]) {
        let n = self.n();
        for i in 0..n {
            data.ic[i] = Inertia::from_params(&p[10 * i..10 * i + 10]);
        }
        for i in (1..n).rev() {
            let up = data.ic[i].to_parent(&data.rel[i]);
            data.ic[i - 1] = data.ic[i - 1].add(&up);
        }
        for i in 0..n {
            let ji = &self.joints[i];
            let mut f = data.ic[i].apply(&subspace(ji.kind, &ji.axis));
            data.m[i * n + i] = project(ji.kind, &ji.axis, &f);
            let mut k = i;
            while k > 0 {
                f = data.rel[k].force_to_parent(&f);
                k -= 1;
                let jk = &self.joints[k];
                let v = project(jk.kind, &jk.axis, &f);
                data.m[k * n + i] = v;
                data.m[i * n + k] = v;
            }
        }
    }
}

impl Model {
    /// Adds a point mass's share of `M(q)`, `mass J_c^T J_c`, to `m` (n x n, row-major), after
    /// [`Model::forward`] and [`Model::jacobian`]: `J_c` is the linear Jacobian of the point at
    /// `offset` (m, tool frame), column `i` `J_v,i + J_w,i x (R offset)` with `R` the tool's
    /// rotation. A point mass has no rotational inertia about itself, so its kinetic energy is
    /// `mass |v_c|^2 / 2` and this is all it adds to `M` (docs/model.md §18's payload): the
    /// plant's `M` is the URDF's `M` plus this, one CRBA fewer than a CRBA of the plant's `p`,
    /// and the same matrix up to rounding.
    pub fn add_point_mass(&self, data: &Data, mass: f64, offset: &[f64; 3], m: &mut [f64]) {
        // The Panda's n = 7 as a copy with its loops unrolled: the same operations, the same bits.
        match self.n() {
            7 => self.add_point_mass_of(data, mass, offset, m, 7),
            n => self.add_point_mass_of(data, mass, offset, m, n),
        }
    }

    #[inline(always)]
    fn add_point_mass_of(
        &self,
        data: &Data,
        mass: f64,
        offset: &[f64; 3],
        m: &mut [f64],
        n: usize,
    ) {
        let j = &data.j[..6 * n];
        let m = &mut m[..n * n];
        let (lin, ang) = j.split_at(3 * n);
        let (r0, rest) = lin.split_at(n);
        let (r1, r2) = rest.split_at(n);
        let mut put = |i: usize, k: usize, v: f64| {
            m[i * n + k] += v;
            if k != i {
                m[k * n + i] += v;
            }
        };
        if offset.iter().all(|x| *x == 0.0) {
            // The point is the tool's origin: J_c is J's linear rows.
            for i in 0..n {
                for k in 0..=i {
                    put(i, k, mass * (r0[i] * r0[k] + r1[i] * r1[k] + r2[i] * r2[k]));
                }
            }
            return;
        }
        let r = data.tool.e * Vector3::new(offset[0], offset[1], offset[2]);
        let col = |i: usize| {
            Vector3::new(r0[i], r1[i], r2[i])
                + Vector3::new(ang[i], ang[n + i], ang[2 * n + i]).cross(&r)
        };
        for i in 0..n {
            let ci = col(i);
            for k in 0..=i {
                let ck = col(k);
                put(i, k, mass * (ci.x * ck.x + ci.y * ck.y + ci.z * ck.z));
            }
        }
    }
}
