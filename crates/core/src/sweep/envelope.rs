//! The envelope of a Monte Carlo sweep: at every sample time, the min, mean and max over the
//! runs of x1, x2 and fe1. It keeps three numbers per column and sample, however many runs.

use crate::record::{write_number, Column, Run};

/// The columns an envelope covers, in its CSV order.
pub const ENVELOPE_COLUMNS: [Column; 3] = [Column::X1, Column::X2, Column::Fe1];

/// The envelope's CSV header.
pub const ENVELOPE_HEADER: &str =
    "t,x1_min,x1_mean,x1_max,x2_min,x2_mean,x2_max,fe1_min,fe1_mean,fe1_max";

/// One sample of a run as the envelope reads it: `[t, x1, x2, fe1]` (s, m, m, N).
pub type TracePoint = [f64; 4];

/// A run's samples as [`TracePoint`]s.
pub fn trace(run: &Run) -> Vec<TracePoint> {
    run.samples
        .iter()
        .map(|s| [s.t, s.x[0], s.x[1], s.fe[0]])
        .collect()
}

/// Min, sum and max over runs at every sample time of the first run added.
///
/// The mean is the sum divided by the count, so the same runs added in the same order give the
/// same bits; the CLI adds them in run order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    t: Vec<f64>,
    min: Vec<[f64; 3]>,
    max: Vec<[f64; 3]>,
    sum: Vec<[f64; 3]>,
    runs: u64,
    skipped: u64,
}

impl Envelope {
    /// An envelope of no run.
    pub fn new() -> Envelope {
        Envelope::default()
    }

    /// Adds a finished run. See [`Envelope::add_trace`].
    pub fn add(&mut self, run: &Run) -> bool {
        self.add_trace(&trace(run))
    }

    /// Adds one run's trace. The first run fixes the sample times; a run with other times (a
    /// sweep of `sim.dt` or `sim.duration`) is not added, is counted in [`Envelope::skipped`],
    /// and gives `false`.
    pub fn add_trace(&mut self, points: &[TracePoint]) -> bool {
        if self.runs == 0 {
            self.t = points.iter().map(|p| p[0]).collect();
            self.min = points.iter().map(|p| [p[1], p[2], p[3]]).collect();
            self.max = self.min.clone();
            self.sum = self.min.clone();
            self.runs = 1;
            return true;
        }
        if points.len() != self.t.len() || points.iter().zip(&self.t).any(|(p, t)| p[0] != *t) {
            self.skipped += 1;
            return false;
        }
        for (k, p) in points.iter().enumerate() {
            for c in 0..3 {
                let v = p[c + 1];
                self.min[k][c] = self.min[k][c].min(v);
                self.max[k][c] = self.max[k][c].max(v);
                self.sum[k][c] += v;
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

    /// At sample `k`, `[min, mean, max]` of column `c` (an index into [`ENVELOPE_COLUMNS`]).
    pub fn at(&self, k: usize, c: usize) -> [f64; 3] {
        let mean = self.sum[k][c] / self.runs.max(1) as f64;
        [self.min[k][c], mean, self.max[k][c]]
    }

    /// The envelope as CSV ([`ENVELOPE_HEADER`], one row per sample time), numbers by
    /// [`write_number`].
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(32 + self.t.len() * 10 * 20);
        out.push_str(ENVELOPE_HEADER);
        out.push('\n');
        let mut buf = ryu::Buffer::new();
        for (k, &t) in self.t.iter().enumerate() {
            write_number(&mut out, &mut buf, t);
            for c in 0..3 {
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
