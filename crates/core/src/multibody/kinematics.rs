//! Forward kinematics (docs/model.md §18): every body's frame, the tool frame, the geometric
//! Jacobian `J` (6 x n, world frame: the tool origin's linear velocity, rows 0-2, then the angular
//! velocity, rows 3-5) and its time derivative `Jdot` along `qd`.
//!
//! Column `i` of `J`, with `z_i` joint `i`'s world axis, `o_i` its body's origin and `p` the tool's
//! origin: `[z_i x (p - o_i); z_i]` (revolute), `[z_i; 0]` (prismatic). With `w_i` and `v_i` the
//! angular velocity of body `i` and the velocity of `o_i`, `zdot_i = w_(i-1) x z_i` and column `i`
//! of `Jdot` is `[zdot_i x (p - o_i) + z_i x (pdot - v_i); zdot_i]` (revolute), `[zdot_i; 0]`
//! (prismatic).

use nalgebra::Vector3;

use super::model::joint_motion;
use super::spatial::Xform;
use super::{Data, JointKind, Model};
use crate::urdf::UrdfError;

/// `P * R_z(q)` for a revolute joint about its body's `z` axis (docs/model.md §18.2), `s` and
/// `c` the sine and cosine of `q`: the dense product `placement.compose(&joint_motion(..))` with
/// the exact zeros of Rodrigues' matrix about `(0, 0, 1)` left out. Its entries are `c`, `-s`,
/// `s`, `c` and `c + (1 - c)` (each as Rodrigues' formula rounds it, `k 0 0 = 0`), the other
/// four zero, and the joint moves no origin, so every kept operation is the dense one in
/// nalgebra's order and the frame is the same bits (a zero's sign aside; a unit test compares
/// them).
#[inline(always)]
fn placement_about_z(p: &Xform, s: f64, c: f64) -> Xform {
    let m22 = c + (1.0 - c);
    let e = &p.e;
    let row = |i: usize| {
        [
            e[(i, 0)] * c + e[(i, 1)] * s,
            e[(i, 0)] * (-s) + e[(i, 1)] * c,
            e[(i, 2)] * m22,
        ]
    };
    let [r0, r1, r2] = [row(0), row(1), row(2)];
    Xform {
        e: nalgebra::Matrix3::new(
            r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2],
        ),
        r: p.r,
    }
}

impl Model {
    /// Every body's frame at `q` (rad or m), the tool's frame and the joints' world axes.
    /// Every other algorithm reads them: call this first for a new `q`.
    pub fn forward(&self, data: &mut Data, q: &[f64]) -> Result<(), UrdfError> {
        self.check_len("q", q.len())?;
        self.check_len("the workspace", data.n())?;
        let mut parent = super::spatial::Xform::IDENTITY;
        for (i, j) in self.joints.iter().enumerate() {
            let about_z = j.kind == JointKind::Revolute && j.axis == Vector3::z();
            let rel = if about_z {
                placement_about_z(&j.placement, libm::sin(q[i]), libm::cos(q[i]))
            } else {
                j.placement.compose(&joint_motion(j.kind, &j.axis, q[i]))
            };
            let world = parent.compose(&rel);
            data.rel[i] = rel;
            // `E (0, 0, 1)` is `E`'s last column: `(e_i0 0 + e_i1 0) + e_i2 1`, the same bits.
            data.axis[i] = if about_z {
                world.e.column(2).into_owned()
            } else {
                world.e * j.axis
            };
            data.world[i] = world;
            parent = world;
        }
        data.tool = parent.compose(&self.tool);
        Ok(())
    }

    /// `J` (6 x n, row-major, world frame) into `data.j`, after [`Model::forward`].
    pub fn jacobian(&self, data: &mut Data) {
        let n = self.n();
        let p = data.tool.r;
        for (i, j) in self.joints.iter().enumerate() {
            let z = data.axis[i];
            let (lin, ang) = match j.kind {
                JointKind::Revolute => (z.cross(&(p - data.world[i].r)), z),
                JointKind::Prismatic => (z, Vector3::zeros()),
            };
            for r in 0..3 {
                data.j[r * n + i] = lin[r];
                data.j[(r + 3) * n + i] = ang[r];
            }
        }
    }

    /// `dJ/dt` (6 x n, row-major) along the joint velocity `qd` into `data.jdot`, after
    /// [`Model::forward`]. Returns the tool's twist `[pdot; w]` (world frame).
    pub fn jacobian_dot(&self, data: &mut Data, qd: &[f64]) -> Result<[f64; 6], UrdfError> {
        self.check_len("qd", qd.len())?;
        let n = self.n();
        let mut w_prev = Vector3::zeros();
        let mut v_prev = Vector3::zeros();
        let mut o_prev = Vector3::zeros();
        for (i, j) in self.joints.iter().enumerate() {
            let z = data.axis[i];
            let o = data.world[i].r;
            let mut v = v_prev + w_prev.cross(&(o - o_prev));
            let w = match j.kind {
                JointKind::Revolute => w_prev + z * qd[i],
                JointKind::Prismatic => {
                    v += z * qd[i];
                    w_prev
                }
            };
            data.omega[i] = w_prev; // the parent's angular velocity, which turns z_i
            data.vel[i] = v;
            w_prev = w;
            v_prev = v;
            o_prev = o;
        }
        let p = data.tool.r;
        let pdot = v_prev + w_prev.cross(&(p - o_prev));
        for (i, j) in self.joints.iter().enumerate() {
            let z = data.axis[i];
            let zdot = data.omega[i].cross(&z);
            let (lin, ang) = match j.kind {
                JointKind::Revolute => (
                    zdot.cross(&(p - data.world[i].r)) + z.cross(&(pdot - data.vel[i])),
                    zdot,
                ),
                JointKind::Prismatic => (zdot, Vector3::zeros()),
            };
            for r in 0..3 {
                data.jdot[r * n + i] = lin[r];
                data.jdot[(r + 3) * n + i] = ang[r];
            }
        }
        Ok([pdot.x, pdot.y, pdot.z, w_prev.x, w_prev.y, w_prev.z])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::spatial::rpy;

    /// [`placement_about_z`] gives the dense product's frame exactly, at random placements and
    /// angles (zero and the quarter turns included).
    #[test]
    fn about_z_gives_the_dense_products_bits() {
        let mut x: u64 = 3;
        let mut u = |lo: f64, hi: f64| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
        };
        let quarter = std::f64::consts::FRAC_PI_2;
        for case in 0..4000 {
            let angles = [u(-3.0, 3.0), u(-3.0, 3.0), u(-3.0, 3.0)];
            let angles = if case % 4 == 0 {
                [quarter, 0.0, -quarter]
            } else {
                angles
            };
            let p = Xform {
                e: rpy(&angles),
                r: Vector3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(-0.5, 0.5)),
            };
            let q = match case % 5 {
                0 => 0.0,
                1 => quarter,
                _ => u(-4.0, 4.0),
            };
            let z = Vector3::z();
            let dense = p.compose(&joint_motion(JointKind::Revolute, &z, q));
            let fast = placement_about_z(&p, libm::sin(q), libm::cos(q));
            // `==` also equates the zeros of either sign, the one difference allowed.
            assert_eq!(fast, dense, "case {case}");
            assert_eq!(dense.e * z, dense.e.column(2).into_owned(), "case {case}");
        }
    }
}
