//! The envelope of a Monte Carlo sweep: at every sample time, the min, mean and max over the
//! runs of a few columns: x1, x2 and fe1 for the planar arm (docs/model.md §17), the tool's x,
//! y, z and the contact force for a URDF arm (§18, [`crate::arm::ArmSweep`]). It keeps three
//! numbers per column and sample, however many runs.

use crate::record::{write_number, Column, Run};

/// The columns a planar arm's envelope covers, in its CSV order.
pub const ENVELOPE_COLUMNS: [Column; 3] = [Column::X1, Column::X2, Column::Fe1];

/// The planar arm's envelope CSV header.
pub const ENVELOPE_HEADER: &str =
    "t,x1_min,x1_mean,x1_max,x2_min,x2_mean,x2_max,fe1_min,fe1_mean,fe1_max";

/// One sample of a planar run as the envelope reads it: `[t, x1, x2, fe1]` (s, m, m, N).
pub type TracePoint = [f64; 4];

/// A run's samples as [`TracePoint`]s.
pub fn trace(run: &Run) -> Vec<TracePoint> {
    run.samples
        .iter()
        .map(|s| [s.t, s.x[0], s.x[1], s.fe[0]])
        .collect()
}

/// Min, sum and max over runs at every sample time of the first run added, per column.
///
/// The mean is the sum divided by the count, so the same runs added in the same order give the
/// same bits; the CLI adds them in run order.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    names: Vec<String>,
    t: Vec<f64>,
    /// Per sample `k` and column `c`, at `k * width + c`.
    min: Vec<f64>,
    max: Vec<f64>,
    sum: Vec<f64>,
    runs: u64,
    skipped: u64,
}

impl Default for Envelope {
    fn default() -> Envelope {
        Envelope::of_columns(&["x1", "x2", "fe1"])
    }
}

impl Envelope {
    /// A planar arm's envelope of no run: x1, x2 and fe1 ([`ENVELOPE_COLUMNS`]).
    pub fn new() -> Envelope {
        Envelope::default()
    }

    /// An envelope of no run over the columns `names` (the CSV's `NAME_min`, `NAME_mean`,
    /// `NAME_max`, in this order).
    pub fn of_columns(names: &[&str]) -> Envelope {
        Envelope {
            names: names.iter().map(|s| s.to_string()).collect(),
            t: Vec::new(),
            min: Vec::new(),
            max: Vec::new(),
            sum: Vec::new(),
            runs: 0,
            skipped: 0,
        }
    }

    /// The columns' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Adds a finished planar run. See [`Envelope::add_trace`].
    pub fn add(&mut self, run: &Run) -> bool {
        self.add_trace(&trace(run))
    }

    /// Adds one planar run's trace. See [`Envelope::add_rows`].
    pub fn add_trace(&mut self, points: &[TracePoint]) -> bool {
        self.add_rows(points)
    }

    /// Adds one run's samples, each `[t, one value per column]`. The first run fixes the sample
    /// times; a run with other times (a sweep of `sim.dt` or `sim.duration`) or rows of another
    /// width is not added, is counted in [`Envelope::skipped`], and gives `false`.
    pub fn add_rows<R: AsRef<[f64]>>(&mut self, rows: &[R]) -> bool {
        let w = self.names.len();
        if rows.iter().any(|r| r.as_ref().len() != w + 1) {
            self.skipped += 1;
            return false;
        }
        if self.runs == 0 {
            self.t = rows.iter().map(|r| r.as_ref()[0]).collect();
            self.min = rows.iter().flat_map(|r| r.as_ref()[1..].to_vec()).collect();
            self.max = self.min.clone();
            self.sum = self.min.clone();
            self.runs = 1;
            return true;
        }
        if rows.len() != self.t.len() || rows.iter().zip(&self.t).any(|(r, t)| r.as_ref()[0] != *t)
        {
            self.skipped += 1;
            return false;
        }
        for (k, r) in rows.iter().enumerate() {
            for (c, &v) in r.as_ref()[1..].iter().enumerate() {
                let i = k * w + c;
                self.min[i] = self.min[i].min(v);
                self.max[i] = self.max[i].max(v);
                self.sum[i] += v;
            }
        }
        self.runs += 1;
        true
    }

    /// The number of runs in the envelope.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The number of runs not added because their sample times differ.
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// The sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// At sample `k`, `[min, mean, max]` of column `c` (an index into [`Envelope::names`]).
    pub fn at(&self, k: usize, c: usize) -> [f64; 3] {
        let i = k * self.names.len() + c;
        let mean = self.sum[i] / self.runs.max(1) as f64;
        [self.min[i], mean, self.max[i]]
    }

    /// The CSV header: `t`, then `NAME_min,NAME_mean,NAME_max` per column (no newline).
    pub fn header(&self) -> String {
        let mut h = String::from("t");
        for n in &self.names {
            h.push_str(&format!(",{n}_min,{n}_mean,{n}_max"));
        }
        h
    }

    /// The envelope as CSV ([`Envelope::header`], one row per sample time), numbers by
    /// [`write_number`]; the planar arm's header is [`ENVELOPE_HEADER`].
    pub fn to_csv(&self) -> String {
        let w = self.names.len();
        let mut out = String::with_capacity(32 + self.t.len() * (1 + 3 * w) * 20);
        out.push_str(&self.header());
        out.push('\n');
        let mut buf = ryu::Buffer::new();
        for (k, &t) in self.t.iter().enumerate() {
            write_number(&mut out, &mut buf, t);
            for c in 0..w {
                for v in self.at(k, c) {
                    out.push(',');
                    write_number(&mut out, &mut buf, v);
                }
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_planar_header_is_the_columns_and_a_run_of_other_width_is_skipped() {
        let mut e = Envelope::new();
        assert_eq!(e.header(), ENVELOPE_HEADER);
        assert!(e.add_rows(&[[0.0, 1.0, 2.0, 3.0], [0.1, 2.0, 4.0, 6.0]]));
        assert!(e.add_rows(&[[0.0, 3.0, 0.0, 3.0], [0.1, 0.0, 5.0, 6.0]]));
        assert!(!e.add_rows(&[[0.0, 1.0, 2.0], [0.1, 1.0, 2.0]]));
        assert!(!e.add_rows(&[[0.0, 1.0, 2.0, 3.0]]));
        assert_eq!((e.runs(), e.skipped()), (2, 2));
        assert_eq!(e.at(0, 0), [1.0, 2.0, 3.0]);
        assert_eq!(e.at(1, 1), [4.0, 4.5, 5.0]);
        assert_eq!(e.at(1, 2), [6.0, 6.0, 6.0]);
        let mut arm = Envelope::of_columns(&["x1", "fn"]);
        assert!(arm.add_rows(&[vec![0.5, 1.0, -2.0]]));
        assert_eq!(
            arm.to_csv(),
            "t,x1_min,x1_mean,x1_max,fn_min,fn_mean,fn_max\n0.5,1,1,1,-2,-2,-2\n"
        );
    }
}
