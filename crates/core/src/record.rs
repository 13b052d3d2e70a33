//! Recorded samples and their CSV form (MODEL.md Section 11).

use std::fmt::Write as _;

use crate::params::Params;

/// The CSV header, in MODEL.md's column order.
pub const CSV_HEADER: &str =
    "t,q1,q2,qd1,qd2,x1,x2,xd1,xd2,xt1,xt2,e1,e2,fe1,fe2,tau1,tau2,s1,s2,v,eta";

/// The number of CSV columns.
pub const COLUMNS: usize = 21;

/// One recorded instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Joint angles, rad.
    pub q: [f64; 2],
    /// Joint velocities, rad/s.
    pub qd: [f64; 2],
    /// Measured end-effector position `X`, m.
    pub x: [f64; 2],
    /// Desired `Xd`, m.
    pub xd: [f64; 2],
    /// Modified desired `Xt` (15), m.
    pub xt: [f64; 2],
    /// Tracking error `e = Xt - X`, m.
    pub e: [f64; 2],
    /// Contact force `Fe`, N.
    pub fe: [f64; 2],
    /// Joint torque applied (after any saturation), N m.
    pub tau: [f64; 2],
    /// `S_q`, rad/s.
    pub s: [f64; 2],
    /// `V` (34), J.
    pub v: f64,
    /// `eta` (robust) or `eta^` (adaptive), N m.
    pub eta: f64,
}

impl Sample {
    /// The sample's numbers in CSV column order.
    pub fn row(&self) -> [f64; COLUMNS] {
        [
            self.t,
            self.q[0],
            self.q[1],
            self.qd[0],
            self.qd[1],
            self.x[0],
            self.x[1],
            self.xd[0],
            self.xd[1],
            self.xt[0],
            self.xt[1],
            self.e[0],
            self.e[1],
            self.fe[0],
            self.fe[1],
            self.tau[0],
            self.tau[1],
            self.s[0],
            self.s[1],
            self.v,
            self.eta,
        ]
    }

    /// `|S_q|`, rad/s.
    pub fn s_norm(&self) -> f64 {
        libm::sqrt(self.s[0] * self.s[0] + self.s[1] * self.s[1])
    }
}

/// A finished run: its parameters and its samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The (validated) parameters the run used.
    pub params: Params,
    /// The recorded samples, `t = 0` first.
    pub samples: Vec<Sample>,
}

impl Run {
    /// The CSV text: a header line, then one row per sample, every number in Rust's shortest
    /// round-trip form, so that the text compares bit for bit.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(64 + self.samples.len() * COLUMNS * 20);
        out.push_str(CSV_HEADER);
        out.push('\n');
        for s in &self.samples {
            write_row(&mut out, &s.row());
        }
        out
    }

    /// One column (by CSV header name) over all samples, `None` for an unknown name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = CSV_HEADER.split(',').position(|c| c == name)?;
        Some(self.samples.iter().map(|s| s.row()[i]).collect())
    }
}

/// Appends one CSV row (with its newline).
pub fn write_row(out: &mut String, row: &[f64]) {
    for (i, v) in row.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        // Writing to a String cannot fail.
        let _ = write!(out, "{v}");
    }
    out.push('\n');
}
