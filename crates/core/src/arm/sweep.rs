//! [`ArmSweep`]: a grid or Monte Carlo plan (docs/model.md §17) over a URDF arm's parameters
//! (§18), with the planar sweep's plans, run order and shards: one CSV row per run with the
//! arm's metrics (per joint where they are per joint) and the run's error, if any. The CLI's
//! `sweep` and the Python package's `sweep` run it on their own threads. A Monte Carlo sweep's
//! envelope ([`ArmSweep::envelope`], [`arm_trace`]) covers the tool's x, y, z and the force
//! along the wall's normal (`fn`, N) or, without a wall, the force's size (`fe_abs`, N).

use serde_json::Value;

use super::closed_loop::{ArmLoop, UrdfSource};
use super::params::{set_path, ArmParams};
use super::record::{ArmMetrics, ArmRun};
use super::stepper::{run_to_end, ArmStepper};
use super::ArmError;
use crate::noise::SplitMix64;
use crate::sweep::{Envelope, Plan};

/// One sample of an arm's run as its envelope reads it: `[t, x1, x2, x3, f]` (s, m, m, m, N),
/// `f` the force along the wall's unit normal `n . Fe` (positive when the tool presses on the
/// wall) when the wall is enabled, else `|Fe|`.
pub type ArmTracePoint = [f64; 5];

/// The envelope's columns of an arm with (`wall`) or without a wall: `x1 x2 x3` and `fn` or
/// `fe_abs`.
pub fn arm_envelope_columns(wall: bool) -> [&'static str; 4] {
    ["x1", "x2", "x3", if wall { "fn" } else { "fe_abs" }]
}

/// A run's samples as [`ArmTracePoint`]s, its own wall's normal (normalised as the loop does)
/// for the force.
pub fn arm_trace(run: &ArmRun) -> Vec<ArmTracePoint> {
    let wall = &run.params.wall;
    let wn = wall.normal;
    let norm = libm::sqrt(wn[0] * wn[0] + wn[1] * wn[1] + wn[2] * wn[2]);
    let unit = if norm > 0.0 {
        [wn[0] / norm, wn[1] / norm, wn[2] / norm]
    } else {
        [0.0; 3]
    };
    let c = |name: &str| run.col(name).unwrap_or(0);
    let (t, x, fe) = (c("t"), c("x1"), c("fe1"));
    (0..run.len())
        .map(|i| {
            let r = run.row(i);
            let f = [r[fe], r[fe + 1], r[fe + 2]];
            let force = if wall.enabled {
                unit[0] * f[0] + unit[1] * f[1] + unit[2] * f[2]
            } else {
                libm::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
            };
            [r[t], r[x], r[x + 1], r[x + 2], force]
        })
        .collect()
}

/// A plan on a URDF arm's base parameters (and its URDF, for a file's arm).
#[derive(Clone, Debug)]
pub struct ArmSweep {
    base: Value,
    scenario: String,
    urdf: Option<(String, String)>,
    estimate: Option<(String, String)>,
    plan: Plan,
    paths: Vec<String>,
    len: u64,
    n: usize,
}

fn source(u: &Option<(String, String)>) -> Option<UrdfSource<'_>> {
    u.as_ref().map(|(name, text)| UrdfSource { name, text })
}

fn num(out: &mut String, v: f64) {
    let mut b = ryu::Buffer::new();
    crate::record::write_number(out, &mut b, v);
}

impl ArmSweep {
    /// Checks the plan (something to vary, no path twice, every path a field of the base) and
    /// sets the base's loop up once, which names its joints' count.
    pub fn new(
        base: &ArmParams,
        urdf: Option<UrdfSource>,
        estimate: Option<UrdfSource>,
        plan: Plan,
    ) -> Result<ArmSweep, ArmError> {
        let len = plan.runs().map_err(|e| ArmError::Setup(e.to_string()))?;
        let paths: Vec<String> = plan.paths().into_iter().map(String::from).collect();
        let tree = serde_json::to_value(base).map_err(|e| ArmError::Setup(e.to_string()))?;
        let mut probe = tree.clone();
        for p in &paths {
            set_path(&mut probe, p, Value::from(0.0))?;
        }
        let n = ArmLoop::with_estimate(base, urdf, estimate)?.model().n();
        Ok(ArmSweep {
            base: tree,
            scenario: base.scenario.clone(),
            urdf: urdf.map(|u| (u.name.to_string(), u.text.to_string())),
            estimate: estimate.map(|u| (u.name.to_string(), u.text.to_string())),
            plan,
            paths,
            len,
            n,
        })
    }

    /// The number of runs.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the sweep has no run (never, for a sweep that [`ArmSweep::new`] accepted).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The varied paths, in column order.
    pub fn paths(&self) -> &[String] {
        &self.paths
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The base's value of each varied path (`a.b[i]` for one element), where it is a number.
    pub fn base_values(&self) -> Vec<Option<f64>> {
        self.paths
            .iter()
            .map(|p| {
                let (name, index) = match p.split_once('[') {
                    Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
                    None => (p.as_str(), None),
                };
                let v = super::params::get_path(&self.base, name)?;
                match index {
                    Some(i) => v.get(i)?.as_f64(),
                    None => v.as_f64(),
                }
            })
            .collect()
    }

    /// The varied values of run `index`: the grid's (the last axis fastest) or the draws of
    /// SplitMix64 seeded with `seed + index`.
    pub fn values(&self, index: u64) -> Vec<f64> {
        match &self.plan {
            Plan::Grid(axes) => {
                let mut rest = index;
                let mut v = vec![0.0; axes.len()];
                for (slot, a) in v.iter_mut().zip(axes).rev() {
                    let c = u64::from(a.count);
                    *slot = a.value((rest % c) as u32);
                    rest /= c;
                }
                v
            }
            Plan::MonteCarlo { seed, draws, .. } => {
                let mut rng = SplitMix64::new(seed.wrapping_add(index));
                draws.iter().map(|d| d.sample(&mut rng)).collect()
            }
        }
    }

    /// The parameters of run `index`, validated; an error is that run's.
    pub fn params(&self, index: u64) -> Result<ArmParams, String> {
        let mut tree = self.base.clone();
        for (p, v) in self.paths.iter().zip(self.values(index)) {
            set_path(&mut tree, p, Value::from(v)).map_err(|e| e.to_string())?;
        }
        let p: ArmParams = serde_json::from_value(tree).map_err(|e| e.to_string())?;
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// Runs run `index`: its metrics, or the error that stopped it.
    pub fn run(&self, index: u64) -> Result<ArmMetrics, String> {
        self.run_keeping(index, |_| {})
    }

    /// As [`ArmSweep::run`], and hands the finished run (when there is one) to `keep` before it
    /// is dropped: a trace for the envelope.
    fn run_keeping(&self, index: u64, keep: impl FnOnce(&ArmRun)) -> Result<ArmMetrics, String> {
        let p = self.params(index)?;
        ArmLoop::with_estimate(&p, source(&self.urdf), source(&self.estimate))
            .and_then(ArmStepper::from_loop)
            .and_then(run_to_end)
            .map(|r| {
                keep(&r);
                r.metrics()
            })
            .map_err(|e| format!("{}: the simulation failed: {e}", self.scenario))
    }

    /// Runs run `index` and writes its CSV row (with its newline).
    pub fn row(&self, index: u64) -> String {
        self.row_with(index, |_| {})
    }

    /// As [`ArmSweep::row`], and hands the finished run (when there is one) to `keep`.
    pub fn row_with(&self, index: u64, keep: impl FnOnce(&ArmRun)) -> String {
        row(
            index,
            &self.values(index),
            self.n,
            &self.run_keeping(index, keep),
        )
    }

    /// An envelope of no run over this sweep's columns ([`arm_envelope_columns`]: with `fn`
    /// when the base's wall is enabled).
    pub fn envelope(&self) -> Envelope {
        let wall = super::params::get_path(&self.base, "wall.enabled")
            .and_then(Value::as_bool)
            .unwrap_or(false);
        Envelope::of_columns(&arm_envelope_columns(wall))
    }

    /// The base setup's own run (the nominal arm of a Monte Carlo sweep), or its error.
    pub fn nominal(&self) -> Result<ArmRun, String> {
        let p: ArmParams = serde_json::from_value(self.base.clone()).map_err(|e| e.to_string())?;
        ArmLoop::with_estimate(&p, source(&self.urdf), source(&self.estimate))
            .and_then(ArmStepper::from_loop)
            .and_then(run_to_end)
            .map_err(|e| e.to_string())
    }

    /// The CSV header: `index`, the varied paths, the metrics, `error`; with its newline.
    pub fn header(&self) -> String {
        let n = self.n;
        let mut h = vec!["index".to_string()];
        h.extend(self.paths.iter().cloned());
        for k in 1..=3 {
            h.push(format!("max_error_mm_{k}"));
        }
        h.push("max_error_after_50ms_mm".into());
        h.push("max_orientation_error_after_50ms_mrad".into());
        for k in 1..=3 {
            h.push(format!("settle_time_s_{k}"));
        }
        h.extend(["force_peak_n", "force_steady_n"].map(String::from));
        for k in 1..=n {
            h.push(format!("torque_peak_nm_{k}"));
        }
        for k in 1..=n {
            h.push(format!("torque_peak_after_50ms_nm_{k}"));
        }
        h.extend(
            [
                "joint_limit_margin_rad",
                "eta_final",
                "param_error_norm",
                "error",
            ]
            .map(String::from),
        );
        h.join(",") + "\n"
    }
}

/// One run's CSV row: its index, its values, its metrics or empty cells and its error.
fn row(index: u64, values: &[f64], n: usize, outcome: &Result<ArmMetrics, String>) -> String {
    let mut s = index.to_string();
    for v in values {
        s.push(',');
        num(&mut s, *v);
    }
    let width = 3 + 2 + 3 + 2 + 2 * n + 3;
    match outcome {
        Ok(m) => {
            let mut cells: Vec<Option<f64>> = m.max_error_mm.iter().map(|v| Some(*v)).collect();
            cells.push(Some(m.max_error_after_50ms_mm));
            cells.push(Some(m.max_orientation_error_after_50ms_mrad));
            cells.extend(m.settle_time_s);
            cells.push(Some(m.force_peak_n));
            cells.push(Some(m.force_steady_n));
            cells.extend(m.torque_peak_nm.iter().map(|v| Some(*v)));
            cells.extend(m.torque_peak_after_50ms_nm.iter().map(|v| Some(*v)));
            cells.push(m.joint_limit_margin_rad);
            cells.push(Some(m.eta_final));
            cells.push(Some(m.param_error_norm));
            for c in cells {
                s.push(',');
                if let Some(v) = c {
                    num(&mut s, v);
                }
            }
            s.push_str(",\n");
        }
        Err(e) => {
            s.push_str(&",".repeat(width));
            s.push_str(&format!(",\"{}\"\n", e.replace('"', "'")));
        }
    }
    s
}
