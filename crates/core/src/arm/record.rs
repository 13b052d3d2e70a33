//! A URDF arm's recorded run (docs/model.md §18): one row of numbers per sample in the order of
//! [`columns`], its CSV (the same number format as the planar CSV), and [`ArmMetrics`].
//!
//! Columns: `t`, `q1..qn`, `qd1..qdn`, `x1 x2 x3` (tool position), `xd1..3` (desired), `xt1..3`
//! (modified target, (15)), `e1..3` (position error), `eo1..3` (orientation error `sin(theta) k`,
//! zero unless the task is the pose), `fe1..3` (force on the tool), `xdot1..3` (tool velocity),
//! `tau1..n` (applied torque), `s1..n` (`S_q`), `v` ((34)), `eta`; then the terms of (47) per joint,
//! written to CSV only when asked: `tm`, `tf`, `tg`, `u`, `ur` (1..n each), or under the classical
//! law (docs/model.md §19) `tm` (`C^ qd + G^`), `tk` (`J^T F`), `tn` (the null-space term).

use serde::Serialize;

use super::closed_loop::ArmLoop;
use super::params::ArmParams;
use crate::apparent::{fit, Apparent, FIT_FROM_S};
use crate::multibody::Model;
use crate::params::ControllerKind;

/// The column names for `model`'s joints under (47) or (57) ([`columns_for`] of any kind).
pub fn columns(model: &Model) -> Vec<String> {
    columns_for(model, ControllerKind::Robust)
}

/// The terms recorded for `kind`, in order: (47)'s `tm tf tg u ur`, or the classical law's
/// `tm tk tn` (docs/model.md §19: `C^ qd + G^`, `J^T F`, the null-space term).
fn term_names(kind: ControllerKind) -> &'static [&'static str] {
    match kind {
        ControllerKind::Classical => &["tm", "tk", "tn"],
        ControllerKind::Robust | ControllerKind::Adaptive => &["tm", "tf", "tg", "u", "ur"],
    }
}

/// The column names for `model`'s joints under the law of `kind`: the same base columns for
/// every kind, then its terms (`term_names`).
pub fn columns_for(model: &Model, kind: ControllerKind) -> Vec<String> {
    let n = model.n();
    let mut c = vec!["t".to_string()];
    let joints = |c: &mut Vec<String>, p: &str| c.extend((1..=n).map(|i| format!("{p}{i}")));
    let axes = |c: &mut Vec<String>, p: &str| c.extend((1..=3).map(|i| format!("{p}{i}")));
    joints(&mut c, "q");
    joints(&mut c, "qd");
    for p in ["x", "xd", "xt", "e", "eo", "fe", "xdot"] {
        axes(&mut c, p);
    }
    joints(&mut c, "tau");
    joints(&mut c, "s");
    c.push("v".into());
    c.push("eta".into());
    for p in term_names(kind) {
        joints(&mut c, p);
    }
    c
}

/// The number of columns of the default CSV (without the terms).
pub fn base_width(n: usize) -> usize {
    1 + 4 * n + 21 + 2
}

/// Appends the sample of state `s` at `t` (the loop's outputs of that state) to `rows`.
pub(crate) fn push_row(rows: &mut Vec<f64>, t: f64, s: &[f64], lp: &ArmLoop) {
    let n = lp.model().n();
    let o = &lp.out;
    rows.push(t);
    rows.extend_from_slice(&s[..2 * n]);
    for v in [o.x, o.xd, o.xt, o.e, o.e_o, o.fe, o.xdot] {
        rows.extend_from_slice(&v);
    }
    let c = &o.control;
    rows.extend_from_slice(c.tau.as_slice());
    rows.extend_from_slice(c.s_q.as_slice());
    rows.push(c.v);
    rows.push(c.eta);
    let t = &c.terms;
    if lp.params().controller.kind == ControllerKind::Classical {
        for term in [&t.model, &t.impedance, &t.null] {
            rows.extend_from_slice(term.as_slice());
        }
    } else {
        for term in [&t.model, &t.force, &t.gamma, &t.u, &t.u_r] {
            rows.extend_from_slice(term.as_slice());
        }
    }
}

/// A recorded run of a URDF arm.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmRun {
    /// The parameters.
    pub params: ArmParams,
    /// The number of joints.
    pub n: usize,
    /// The joints' names.
    pub joint_names: Vec<String>,
    /// The column names.
    pub columns: Vec<String>,
    /// The samples, row after row.
    pub data: Vec<f64>,
    /// The torque limits in force per joint, N m.
    pub limits: Vec<Option<f64>>,
    /// The joints' position limits, where the URDF gives them.
    pub joint_limits: Vec<Option<(f64, f64)>>,
    /// `|p - p^|` over the 10 n entries.
    pub param_error_norm: f64,
    /// The desired position's centre, m.
    pub center: [f64; 3],
}

/// The metrics of a URDF arm's run (docs/model.md §§12, 18).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmMetrics {
    /// max |e_i| per translational axis, mm.
    pub max_error_mm: [f64; 3],
    /// max |e_p| after the first 50 ms, mm.
    pub max_error_after_50ms_mm: f64,
    /// max |e_o| (`sin` of the angle), mrad.
    pub max_orientation_error_mrad: f64,
    /// max |e_o| after the first 50 ms, mrad.
    pub max_orientation_error_after_50ms_mrad: f64,
    /// The earliest time from which |e_i| <= 1 mm holds for good, per axis, s.
    pub settle_time_s: [Option<f64>; 3],
    /// max |Fe|, N.
    pub force_peak_n: f64,
    /// mean |Fe| over the last second, N.
    pub force_steady_n: f64,
    /// |F_ref| when the wall is on (the force it should settle at), N.
    pub force_desired_n: Option<f64>,
    /// max |tau_i|, N m.
    pub torque_peak_nm: Vec<f64>,
    /// max |tau_i| after the first 50 ms, N m.
    pub torque_peak_after_50ms_nm: Vec<f64>,
    /// RMS of tau_i, N m.
    pub torque_rms_nm: Vec<f64>,
    /// The torque limits in force, N m.
    pub torque_limit_nm: Vec<Option<f64>>,
    /// The smallest distance to a joint limit over the run, negative when exceeded.
    pub joint_limit_margin_rad: Option<f64>,
    /// eta (or eta^) at the last sample.
    pub eta_final: f64,
    /// |p - p^|.
    pub param_error_norm: f64,
    /// Section 16's fit per translational axis.
    pub apparent_impedance: [Option<Apparent>; 3],
}

impl ArmRun {
    /// The run of `lp`'s arm from rows recorded by a stepper of the same parameters (the page
    /// computes the rows in a worker and builds the run beside its own loop).
    pub fn new(lp: &ArmLoop, data: Vec<f64>) -> ArmRun {
        let model = lp.model();
        let pe = lp
            .p_plant()
            .iter()
            .zip(lp.p_hat())
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        ArmRun {
            params: lp.params().clone(),
            n: model.n(),
            joint_names: model.joints.iter().map(|j| j.name.clone()).collect(),
            columns: lp.columns(),
            data,
            limits: lp.limits().to_vec(),
            joint_limits: model
                .joints
                .iter()
                .map(|j| {
                    j.limit
                        .filter(|l| l.upper > l.lower)
                        .map(|l| (l.lower, l.upper))
                })
                .collect(),
            param_error_norm: pe,
            center: lp.center(),
        }
    }

    /// The number of columns.
    pub fn width(&self) -> usize {
        self.columns.len()
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.data.len() / self.width()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Sample `i`'s row.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.width()..(i + 1) * self.width()]
    }

    /// The index of a column.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// One column's values.
    pub fn series(&self, name: &str) -> Vec<f64> {
        match self.col(name) {
            Some(c) => (0..self.len()).map(|i| self.row(i)[c]).collect(),
            None => Vec::new(),
        }
    }

    /// The CSV text: a header line and one row per sample (Rust's shortest round-trip form), the
    /// terms of (47) only with `terms`.
    pub fn csv(&self, terms: bool) -> String {
        let w = if terms {
            self.width()
        } else {
            base_width(self.n)
        };
        let mut out = self.columns[..w].join(",");
        out.push('\n');
        for i in 0..self.len() {
            crate::record::write_row(&mut out, &self.row(i)[..w]);
        }
        out
    }

    /// The metrics.
    pub fn metrics(&self) -> ArmMetrics {
        let n = self.n;
        let c = |name: &str| self.col(name).unwrap_or(0);
        let (ct, ce, ceo, cfe, ctau, cq, cxd) = (
            c("t"),
            c("e1"),
            c("eo1"),
            c("fe1"),
            c("tau1"),
            c("q1"),
            c("xdot1"),
        );
        let len = self.len();
        let duration = self.params.sim.duration;
        let mut m = ArmMetrics {
            max_error_mm: [0.0; 3],
            max_error_after_50ms_mm: 0.0,
            max_orientation_error_mrad: 0.0,
            max_orientation_error_after_50ms_mrad: 0.0,
            settle_time_s: [None; 3],
            force_peak_n: 0.0,
            force_steady_n: 0.0,
            force_desired_n: None,
            torque_peak_nm: vec![0.0; n],
            torque_peak_after_50ms_nm: vec![0.0; n],
            torque_rms_nm: vec![0.0; n],
            torque_limit_nm: self.limits.clone(),
            joint_limit_margin_rad: None,
            eta_final: 0.0,
            param_error_norm: self.param_error_norm,
            apparent_impedance: [None; 3],
        };
        let norm3 =
            |r: &[f64], k: usize| (r[k] * r[k] + r[k + 1] * r[k + 1] + r[k + 2] * r[k + 2]).sqrt();
        let (mut steady, mut steady_count) = (0.0, 0usize);
        let mut margin = f64::INFINITY;
        for i in 0..len {
            let r = self.row(i);
            let t = r[ct];
            for a in 0..3 {
                m.max_error_mm[a] = m.max_error_mm[a].max(r[ce + a].abs() * 1e3);
            }
            let ep = norm3(r, ce) * 1e3;
            let eo = norm3(r, ceo) * 1e3;
            m.max_orientation_error_mrad = m.max_orientation_error_mrad.max(eo);
            if t >= 0.05 {
                m.max_error_after_50ms_mm = m.max_error_after_50ms_mm.max(ep);
                m.max_orientation_error_after_50ms_mrad =
                    m.max_orientation_error_after_50ms_mrad.max(eo);
            }
            let f = norm3(r, cfe);
            m.force_peak_n = m.force_peak_n.max(f);
            if t >= duration - 1.0 {
                steady += f;
                steady_count += 1;
            }
            for j in 0..n {
                let tau = r[ctau + j].abs();
                m.torque_peak_nm[j] = m.torque_peak_nm[j].max(tau);
                if t >= 0.05 {
                    m.torque_peak_after_50ms_nm[j] = m.torque_peak_after_50ms_nm[j].max(tau);
                }
                m.torque_rms_nm[j] += tau * tau;
                if let Some((lo, hi)) = self.joint_limits[j] {
                    let q = r[cq + j];
                    margin = margin.min((q - lo).min(hi - q));
                }
            }
        }
        for v in &mut m.torque_rms_nm {
            *v = (*v / len.max(1) as f64).sqrt();
        }
        if margin.is_finite() {
            m.joint_limit_margin_rad = Some(margin);
        }
        if steady_count > 0 {
            m.force_steady_n = steady / steady_count as f64;
        }
        if self.params.wall.enabled {
            let f = self.params.impedance.force_reference;
            m.force_desired_n = Some((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt());
        }
        for a in 0..3 {
            let mut settle = None;
            for i in (0..len).rev() {
                let r = self.row(i);
                if r[ce + a].abs() > 1e-3 {
                    break;
                }
                settle = Some(r[ct]);
            }
            m.settle_time_s[a] = settle;
        }
        if len > 0 {
            m.eta_final = self.row(len - 1)[c("eta")];
        }
        // Section 16 per axis: Fe - F_ref = M_a (a_d - xdd) + B_a (v_d - xdot) + K_a (x_d - x).
        let tr = &self.params.trajectory;
        let f_ref = self.params.impedance.force_reference;
        let cx = c("x1");
        for (a, slot) in m.apparent_impedance.iter_mut().enumerate() {
            let mut rows = Vec::new();
            let mut any = false;
            for i in 1..len.saturating_sub(1) {
                let (rp, r, rn) = (self.row(i - 1), self.row(i), self.row(i + 1));
                let t = r[ct];
                if t < FIT_FROM_S {
                    continue;
                }
                let dt = rn[ct] - rp[ct];
                if dt <= 0.0 {
                    continue;
                }
                let xdd = (rn[cxd + a] - rp[cxd + a]) / dt;
                let (s, co) = libm::sincos(tr.frequency * t + tr.phase[a]);
                let w = tr.frequency;
                let amp = tr.amplitude[a];
                let d = [self.center[a] + amp * s, amp * w * co, -amp * w * w * s];
                rows.push((
                    [d[2] - xdd, d[1] - r[cxd + a], d[0] - r[cx + a]],
                    r[cfe + a] - f_ref[a],
                ));
                any |= r[cfe + a] != 0.0;
            }
            if any {
                *slot = fit(&rows);
            }
        }
        m
    }
}
