//! Spatial algebra in a body's frame (docs/model.md §18): motion vectors `(w, v)` (angular
//! velocity, velocity of the frame's origin), force vectors `(n, f)` (moment about the origin,
//! force), rigid transforms from a parent frame to a child frame, and the ten inertial parameters
//! of a body about its frame's origin in Pinocchio's order.

use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector: angular velocity `w` (rad/s) and the velocity `v` of the frame's
/// origin (m/s), both in the frame's coordinates; likewise for accelerations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part.
    pub w: Vector3<f64>,
    /// Linear part (at the frame's origin).
    pub v: Vector3<f64>,
}

/// A spatial force vector: moment `n` about the frame's origin (N m) and force `f` (N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the origin.
    pub n: Vector3<f64>,
    /// Force.
    pub f: Vector3<f64>,
}

impl Motion {
    /// `self x m` (the motion cross product).
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// `self x* f` (the force cross product).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// `a + b`.
    #[inline(always)]
    pub fn add(&self, b: &Motion) -> Motion {
        Motion {
            w: self.w + b.w,
            v: self.v + b.v,
        }
    }

    /// `self * s`.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }
}

impl Force {
    /// `a + b`.
    #[inline(always)]
    pub fn add(&self, b: &Force) -> Force {
        Force {
            n: self.n + b.n,
            f: self.f + b.f,
        }
    }

    /// `self * s`.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Force {
        Force {
            n: self.n * s,
            f: self.f * s,
        }
    }
}

/// A child frame in its parent frame: rotation `e` (the child's axes as columns, in the parent's
/// coordinates) and the child's origin `r` (m, parent coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    /// Rotation child to parent.
    pub e: Matrix3<f64>,
    /// The child's origin in the parent frame, m.
    pub r: Vector3<f64>,
}

impl Default for Xform {
    fn default() -> Xform {
        Xform::IDENTITY
    }
}

impl Xform {
    /// The identity.
    pub const IDENTITY: Xform = Xform {
        e: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        r: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self * other`: `other`'s frame expressed through `self`'s parent.
    #[inline(always)]
    pub fn compose(&self, other: &Xform) -> Xform {
        Xform {
            e: self.e * other.e,
            r: self.r + self.e * other.r,
        }
    }

    /// A point of the child frame in the parent frame.
    #[inline(always)]
    pub fn apply_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.r + self.e * p
    }

    /// A motion vector of the parent frame in the child frame.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        let et = self.e.transpose();
        Motion {
            w: et * m.w,
            v: et * (m.v + m.w.cross(&self.r)),
        }
    }

    /// A force vector of the child frame in the parent frame.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let ff = self.e * f.f;
        Force {
            n: self.e * f.n + self.r.cross(&ff),
            f: ff,
        }
    }
}

/// `[ixx, ixy, iyy, ixz, iyz, izz]` (Pinocchio's order) as a symmetric matrix.
#[inline(always)]
pub fn sym(i: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], i[1], i[3], i[1], i[2], i[4], i[3], i[4], i[5])
}

/// The ten inertial parameters of one body about its frame's origin, in Pinocchio's order:
/// `[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]` (kg, kg m, kg m^2), docs/model.md §18.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub m: f64,
    /// First moment `m c`, kg m.
    pub h: Vector3<f64>,
    /// Rotational inertia about the origin `[Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, kg m^2.
    pub i: [f64; 6],
}

impl Inertia {
    /// From ten parameters in Pinocchio's order.
    #[inline(always)]
    pub fn from_params(p: &[f64]) -> Inertia {
        Inertia {
            m: p[0],
            h: Vector3::new(p[1], p[2], p[3]),
            i: [p[4], p[5], p[6], p[7], p[8], p[9]],
        }
    }

    /// The ten parameters in Pinocchio's order.
    pub fn to_params(&self) -> [f64; 10] {
        let [a, b, c, d, e, f] = self.i;
        [self.m, self.h.x, self.h.y, self.h.z, a, b, c, d, e, f]
    }

    /// A mass `m` at its centre of mass `c` (m) with rotational inertia `ic` about the centre of
    /// mass (`[Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`), all in the body frame.
    pub fn from_com(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        // Parallel axes: I_o = I_c + m (|c|^2 1 - c c^T).
        let cc = c.dot(c);
        let io = ic + (Matrix3::identity() * cc - c * c.transpose()) * m;
        Inertia {
            m,
            h: c * m,
            i: [
                io[(0, 0)],
                io[(0, 1)],
                io[(1, 1)],
                io[(0, 2)],
                io[(1, 2)],
                io[(2, 2)],
            ],
        }
    }

    /// `self + o`.
    pub fn add(&self, o: &Inertia) -> Inertia {
        let mut i = self.i;
        for (a, b) in i.iter_mut().zip(o.i.iter()) {
            *a += b;
        }
        Inertia {
            m: self.m + o.m,
            h: self.h + o.h,
            i,
        }
    }

    /// `I (w, v) = (Ibar w + h x v, m v - h x w)`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        let i = &self.i;
        let w = &m.w;
        let iw = Vector3::new(
            i[0] * w.x + i[1] * w.y + i[3] * w.z,
            i[1] * w.x + i[2] * w.y + i[4] * w.z,
            i[3] * w.x + i[4] * w.y + i[5] * w.z,
        );
        Force {
            n: iw + self.h.cross(&m.v),
            f: m.v * self.m - self.h.cross(w),
        }
    }

    /// The same body about the parent frame's origin, in the parent's coordinates, for the child
    /// frame `x` (docs/model.md §18.3): `h' = E h + m r` (kg m) and
    /// `I' = E I E^T - [h']x [r]x - [r]x [h']x - m [r]x^2` (kg m^2) with `h` rotated first.
    ///
    /// Only the six entries of the symmetric `I'` that are kept are computed, and the skew
    /// matrices' structural zeros are left out of the products: every other operation is the
    /// one nalgebra's dense 3 x 3 products perform, in its order (entry `(i, j)` of `A B` is
    /// `(a_i0 b_0j + a_i1 b_1j) + a_i2 b_2j`), so the values are the dense formula's bit for bit
    /// (a zero's sign aside; a unit test compares them).
    #[inline(always)]
    pub fn to_parent(&self, x: &Xform) -> Inertia {
        let e = &x.e;
        let (rx, ry, rz) = (x.r.x, x.r.y, x.r.z);
        let m = self.m;
        let hc = &self.h;
        // h rotated: E h.
        let he = |i: usize| (e[(i, 0)] * hc.x + e[(i, 1)] * hc.y) + e[(i, 2)] * hc.z;
        let (a, b, c) = (he(0), he(1), he(2));
        // T = E S (S the symmetric inertia), then E S E^T's kept entries.
        let s = sym(&self.i);
        let t = e * s;
        let ib = |i: usize, j: usize| {
            (t[(i, 0)] * e[(j, 0)] + t[(i, 1)] * e[(j, 1)]) + t[(i, 2)] * e[(j, 2)]
        };
        // [h]x [r]x, [r]x [h]x and [r]x [r]x without their structural zeros, h = (a, b, c),
        // r = (rx, ry, rz).
        let hr = [
            (-c) * rz + b * (-ry),
            b * rx,
            c * (-rz) + (-a) * rx,
            (-c) * (-rx),
            c * ry,
            (-b) * ry + a * (-rx),
        ];
        let rh = [
            (-rz) * c + ry * (-b),
            ry * a,
            rz * (-c) + (-rx) * a,
            (-rz) * (-a),
            rz * b,
            (-ry) * b + rx * (-a),
        ];
        let rr = [
            (-rz) * rz + ry * (-ry),
            ry * rx,
            rz * (-rz) + (-rx) * rx,
            (-rz) * (-rx),
            rz * ry,
            (-ry) * ry + rx * (-rx),
        ];
        // The kept entries (0,0), (0,1), (1,1), (0,2), (1,2), (2,2): Pinocchio's order.
        let ij = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)];
        let mut io = [0.0; 6];
        for k in 0..6 {
            let (i, j) = ij[k];
            io[k] = ((ib(i, j) - hr[k]) - rh[k]) - rr[k] * m;
        }
        Inertia {
            m,
            h: Vector3::new(a + rx * m, b + ry * m, c + rz * m),
            i: io,
        }
    }

    /// [`Inertia::to_parent`] by nalgebra's dense 3 x 3 products: the reference its bits are
    /// tested against.
    #[cfg(test)]
    pub(crate) fn dense_to_parent(&self, x: &Xform) -> Inertia {
        let e = &x.e;
        let r = &x.r;
        let he = e * self.h;
        let ibar = e * sym(&self.i) * e.transpose();
        let rx = skew(r);
        let hx = skew(&he);
        let io = ibar - hx * rx - rx * hx - rx * rx * self.m;
        Inertia {
            m: self.m,
            h: he + r * self.m,
            i: [
                io[(0, 0)],
                io[(0, 1)],
                io[(1, 1)],
                io[(0, 2)],
                io[(1, 2)],
                io[(2, 2)],
            ],
        }
    }
}

/// `[a]x`, the matrix of `a x .`.
#[inline(always)]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`, URDF's fixed-axis roll-pitch-yaw.
pub fn rpy(r: &[f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = (libm::sin(r[0]), libm::cos(r[0]));
    let (sp, cp) = (libm::sin(r[1]), libm::cos(r[1]));
    let (sy, cy) = (libm::sin(r[2]), libm::cos(r[2]));
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The rotation by the angle whose sine and cosine are `(s, c)` about the unit axis `a`
/// (Rodrigues: `1 + s [a]x + (1 - c) [a]x^2`).
#[inline(always)]
pub fn axis_rotation(a: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        c + k * x * x,
        k * x * y - s * z,
        k * x * z + s * y,
        k * x * y + s * z,
        c + k * y * y,
        k * y * z - s * x,
        k * x * z - s * y,
        k * y * z + s * x,
        c + k * z * z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`Inertia::to_parent`] gives the dense products' numbers exactly, at random bodies and
    /// transforms (rotations by random angles about random axes, and the exact zeros of
    /// axis-aligned ones).
    #[test]
    fn to_parent_gives_the_dense_products_bits() {
        let mut x: u64 = 5;
        let mut u = |lo: f64, hi: f64| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
        };
        for case in 0..4000 {
            let axis = Vector3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)).normalize();
            let axis = if case % 3 == 0 { Vector3::z() } else { axis };
            let q = u(-3.0, 3.0);
            let e =
                axis_rotation(&axis, libm::sin(q), libm::cos(q)) * rpy(&[u(-3.0, 3.0), 0.0, 0.0]);
            let mut r = Vector3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(-0.5, 0.5));
            if case % 5 == 0 {
                r.x = 0.0;
                r.y = 0.0;
            }
            let c = Vector3::new(u(-0.2, 0.2), u(-0.2, 0.2), u(-0.2, 0.2));
            let a = Matrix3::new(
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
            );
            let body = Inertia::from_com(u(0.1, 5.0), &c, &(a * a.transpose() * 0.1));
            let x = Xform { e, r };
            let (fast, dense) = (body.to_parent(&x), body.dense_to_parent(&x));
            // `==` also equates the zeros of either sign, the one difference allowed.
            assert_eq!(fast, dense, "case {case}");
        }
    }
}
