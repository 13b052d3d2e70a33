//! What the multibody unit tests share (`#[cfg(test)]` only): a small deterministic generator of
//! random states, and the pieces of the dense reference passes (`S q` with its zero part, the
//! backward pass of the body forces) that the structural shortcuts must reproduce bit for bit.

use super::crba::{project, subspace};
use super::spatial::{Motion, Xform};
use super::{Data, Joint, Model};

/// A linear congruential generator (Knuth's MMIX constants): the same states on every target.
pub(crate) struct Lcg(u64);

impl Lcg {
    /// A generator from `seed`.
    pub(crate) fn new(seed: u64) -> Lcg {
        Lcg(seed)
    }

    /// A number in `[lo, hi)`.
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// `n` numbers in `[lo, hi)`.
    pub(crate) fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(lo, hi)).collect()
    }
}

/// `X m + S q` with the dense `S` of joint `j` (its zero part included).
pub(crate) fn dense_step(x: &Xform, j: &Joint, m: &Motion, q: f64) -> Motion {
    x.motion_to_child(m)
        .add(&subspace(j.kind, &j.axis).scale(q))
}

/// The dense `S q` of joint `j`.
pub(crate) fn dense_sq(j: &Joint, q: f64) -> Motion {
    subspace(j.kind, &j.axis).scale(q)
}

/// The backward pass from the body forces in `data.f`: `tau_i = S_i . f_i`, `f_parent += X_i* f_i`.
pub(crate) fn backward(model: &Model, data: &mut Data, tau: &mut [f64]) {
    for i in (0..model.n()).rev() {
        let j = &model.joints[i];
        tau[i] = project(j.kind, &j.axis, &data.f[i]);
        if i > 0 {
            let up = data.rel[i].force_to_parent(&data.f[i]);
            data.f[i - 1] = data.f[i - 1].add(&up);
        }
    }
}
