//! One sweep as its workers receive it, and the work of one cell (pure, tested natively; the
//! Web Workers run it through [`crate::SweepJob`]).
//!
//! The page sends each worker the same [`Spec`]: the base parameters as JSON (as `impedance-lab
//! run --params` reads them) and the plan in the CLI's own words (`--grid` axes, `--sample`
//! draws, `--runs`, `--seed`). A worker rebuilds the core's [`Sweep`] from it, so the page, each
//! worker and `impedance-lab sweep` compute the same rows from the same code.

use impedance_core::arm::{ArmParams, ArmSweep, UrdfSource};
use impedance_core::sweep::{Axis, Draw, Plan, Sweep};
use impedance_core::Params;
use serde_json::{json, Value};

use super::cells::FailureKind;
use super::family;

/// The most columns of a Monte Carlo trace (the widest canvas, in device pixels).
pub const MAX_COLUMNS: usize = 4096;

/// A sweep and what each worker sends back per run.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The base setup.
    pub base: Params,
    /// The plan.
    pub plan: Plan,
    /// Monte Carlo: the columns of each run's trace ([`family::trace`]); 0 for none.
    pub columns: usize,
}

fn texts(v: &Value, key: &str) -> Result<Vec<String>, String> {
    match v.get(key) {
        None => Ok(Vec::new()),
        Some(Value::Array(a)) => a
            .iter()
            .map(|s| {
                s.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| format!("`{key}`: a list of texts"))
            })
            .collect(),
        Some(_) => Err(format!("`{key}`: a list of texts")),
    }
}

impl Spec {
    /// The spec as JSON text: `{"params": {...}, "grid": ["path=start:stop:count", ...]}` or
    /// `{"params": {...}, "runs": N, "seed": S, "sample": ["path=uniform:lo:hi", ...]}`, with
    /// `"columns"`.
    pub fn to_json(&self) -> String {
        let params: Value = serde_json::from_str(&self.base.to_json()).unwrap_or(Value::Null);
        let mut v = json!({ "params": params, "columns": self.columns });
        match &self.plan {
            Plan::Grid(axes) => {
                v["grid"] = axes.iter().map(Axis::to_string).collect();
            }
            Plan::MonteCarlo { runs, seed, draws } => {
                v["runs"] = json!(runs);
                v["seed"] = json!(seed);
                v["sample"] = draws.iter().map(Draw::to_string).collect();
            }
        }
        v.to_string()
    }

    /// Reads [`Spec::to_json`]'s text; every part is checked as the CLI checks it.
    pub fn from_json(text: &str) -> Result<Spec, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("sweep spec: {e}"))?;
        let params = v.get("params").ok_or("sweep spec: no `params`")?;
        let base = Params::from_json(&params.to_string()).map_err(|e| e.to_string())?;
        let grid = texts(&v, "grid")?;
        let sample = texts(&v, "sample")?;
        let plan = if sample.is_empty() {
            let axes = grid
                .iter()
                .map(|g| Axis::parse(g))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| e.to_string())?;
            Plan::Grid(axes)
        } else {
            let draws = sample
                .iter()
                .map(|s| Draw::parse(s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| e.to_string())?;
            let runs = v
                .get("runs")
                .and_then(Value::as_u64)
                .ok_or("sweep spec: `runs`")?;
            let seed = v
                .get("seed")
                .and_then(Value::as_u64)
                .ok_or("sweep spec: `seed`")?;
            Plan::MonteCarlo { runs, seed, draws }
        };
        let columns = v.get("columns").and_then(Value::as_u64).unwrap_or(0);
        let columns = usize::try_from(columns)
            .unwrap_or(MAX_COLUMNS)
            .min(MAX_COLUMNS);
        Ok(Spec {
            base,
            plan,
            columns,
        })
    }
}

/// What a worker sends back for one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// The run's CSV row ([`impedance_core::sweep::Row::to_csv`]), without the newline.
    pub line: String,
    /// Why it failed, if it did.
    pub failure: Option<FailureKind>,
    /// Its trace ([`family::trace`]), empty when the spec asks for none or the run failed.
    pub trace: Vec<f64>,
}

/// One sweep, ready to compute any of its runs.
#[derive(Clone, Debug)]
pub struct Job {
    sweep: Sweep,
    columns: usize,
}

impl Job {
    /// The job of a spec.
    pub fn new(spec: Spec) -> Result<Job, String> {
        let sweep = Sweep::new(spec.base, spec.plan).map_err(|e| e.to_string())?;
        Ok(Job {
            sweep,
            columns: spec.columns,
        })
    }

    /// The sweep.
    pub fn sweep(&self) -> &Sweep {
        &self.sweep
    }

    /// Computes run `index` (`None` past the sweep's end).
    pub fn run(&self, index: u64) -> Option<Output> {
        if index >= self.sweep.len() {
            return None;
        }
        let mut trace = Vec::new();
        let t_end = self.sweep.base().sim.duration;
        let row = self.sweep.run_with(index, |run| {
            if self.columns > 0 {
                trace = family::trace(run, t_end, self.columns);
            }
        });
        let mut line = row.to_csv();
        line.truncate(line.trim_end_matches('\n').len());
        Some(Output {
            line,
            failure: row.outcome.as_ref().err().map(FailureKind::of),
            trace,
        })
    }
}

/// A URDF arm's grid sweep as its workers receive it (docs/model.md §§17, 18): the arm's
/// parameters (as `impedance-lab run --params` reads them), the text of a file's URDF, and the
/// grid in the CLI's words. A worker rebuilds the core's [`ArmSweep`] from it, so its rows are
/// `impedance-lab sweep --scenario panda-...`'s.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSpec {
    /// The base setup.
    pub base: ArmParams,
    /// A file's arm: its name and text (`None`: a shipped arm).
    pub urdf: Option<(String, String)>,
    /// The grid's axes.
    pub axes: Vec<Axis>,
}

impl ArmSpec {
    /// The spec as JSON text: `{"arm": {...}, "grid": ["path=start:stop:count", ...]}`, with
    /// `"urdf": {"name", "text"}` for a file's arm.
    pub fn to_json(&self) -> String {
        let params = serde_json::to_value(&self.base).unwrap_or(Value::Null);
        let grid: Vec<String> = self.axes.iter().map(Axis::to_string).collect();
        let mut v = json!({ "arm": params, "grid": grid });
        if let Some((name, text)) = &self.urdf {
            v["urdf"] = json!({ "name": name, "text": text });
        }
        v.to_string()
    }

    /// Reads [`ArmSpec::to_json`]'s text; the axes are read as the CLI's `--grid`.
    pub fn from_json(text: &str) -> Result<ArmSpec, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("sweep spec: {e}"))?;
        let arm = v.get("arm").ok_or("sweep spec: no `arm`")?;
        let base: ArmParams =
            serde_json::from_value(arm.clone()).map_err(|e| format!("sweep spec: {e}"))?;
        let axes = texts(&v, "grid")?
            .iter()
            .map(|g| Axis::parse_unchecked(g))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let urdf = match v.get("urdf") {
            None | Some(Value::Null) => None,
            Some(u) => {
                let field = |k: &str| {
                    u.get(k)
                        .and_then(Value::as_str)
                        .map(str::to_string)
                        .ok_or_else(|| format!("sweep spec: `urdf.{k}`"))
                };
                Some((field("name")?, field("text")?))
            }
        };
        Ok(ArmSpec { base, urdf, axes })
    }

    /// The core's sweep of the spec; the error is the CLI's `the sweep` error.
    pub fn sweep(&self) -> Result<ArmSweep, String> {
        let src = self
            .urdf
            .as_ref()
            .map(|(name, text)| UrdfSource { name, text });
        ArmSweep::new(&self.base, src, None, Plan::Grid(self.axes.clone()))
            .map_err(|e| e.to_string())
    }
}

/// The work of a sweep worker: the planar arm's [`Job`] or a URDF arm's [`ArmSweep`].
#[derive(Clone, Debug)]
pub enum AnyJob {
    /// The planar arm's sweep.
    Planar(Box<Job>),
    /// A URDF arm's grid.
    Arm(Box<ArmSweep>),
}

impl AnyJob {
    /// The job of a spec's JSON: an [`ArmSpec`]'s when it has `"arm"`, else a [`Spec`]'s.
    pub fn from_json(text: &str) -> Result<AnyJob, String> {
        let arm = serde_json::from_str::<Value>(text)
            .ok()
            .is_some_and(|v| v.get("arm").is_some());
        if arm {
            ArmSpec::from_json(text)?
                .sweep()
                .map(|s| AnyJob::Arm(Box::new(s)))
        } else {
            Spec::from_json(text)
                .and_then(Job::new)
                .map(|j| AnyJob::Planar(Box::new(j)))
        }
    }

    /// Computes run `index` (`None` past the sweep's end). A URDF arm's row carries its error in
    /// its own `error` column (no failure kind, no trace).
    pub fn run(&self, index: u64) -> Option<Output> {
        match self {
            AnyJob::Planar(j) => j.run(index),
            AnyJob::Arm(s) => (index < s.len()).then(|| {
                let mut line = s.row(index);
                line.truncate(line.trim_end_matches('\n').len());
                Output {
                    line,
                    failure: None,
                    trace: Vec::new(),
                }
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::settings::{Kind, Settings};
    use impedance_core::Scenario;

    #[test]
    fn a_spec_round_trips_through_its_json() {
        let base = Params::preset(Scenario::Paper3);
        for kind in Kind::ALL {
            let s = Settings {
                kind,
                ..Settings::default()
            };
            let spec = Spec {
                base: base.clone(),
                plan: s.plan(&base).unwrap(),
                columns: 321,
            };
            let back = Spec::from_json(&spec.to_json()).unwrap();
            assert_eq!(back, spec, "{kind:?}");
        }
        assert!(Spec::from_json("{}").is_err());
        assert!(Spec::from_json("nope").is_err());
        let bad = r#"{"params": {}, "grid": ["controller.gamma=1:2"]}"#;
        assert!(Spec::from_json(bad).unwrap_err().contains("grid axis"));
        let bad = r#"{"params": {}, "grid": "x"}"#;
        assert!(Spec::from_json(bad).is_err());
        let huge = r#"{"params": {}, "grid": ["controller.gamma=1:2:2"], "columns": 99999999}"#;
        assert_eq!(Spec::from_json(huge).unwrap().columns, MAX_COLUMNS);
    }

    #[test]
    fn an_arm_s_cell_is_the_core_s_row() {
        let mut base = ArmParams::preset("panda-free").unwrap();
        base.sim.duration = 0.05;
        let spec = ArmSpec {
            base: base.clone(),
            urdf: None,
            axes: vec![Axis::parse_unchecked("impedance.stiffness[2]=100:300:3").unwrap()],
        };
        let back = ArmSpec::from_json(&spec.to_json()).unwrap();
        assert_eq!(back, spec);
        let job = AnyJob::from_json(&spec.to_json()).unwrap();
        let sweep = spec.sweep().unwrap();
        assert_eq!(sweep.len(), 3);
        for i in 0..3 {
            assert_eq!(format!("{}\n", job.run(i).unwrap().line), sweep.row(i));
        }
        assert!(job.run(3).is_none());
        // The planar spec still makes the planar job.
        let planar = Params::preset(Scenario::Paper1);
        let p = Spec {
            base: planar.clone(),
            plan: Settings::default().plan(&planar).unwrap(),
            columns: 0,
        };
        assert!(matches!(
            AnyJob::from_json(&p.to_json()),
            Ok(AnyJob::Planar(_))
        ));
        let bad = r#"{"arm": {}, "grid": ["impedance.stiffness[2]=1:2:2"]}"#;
        assert!(AnyJob::from_json(bad).is_err());
        let nowhere = ArmSpec {
            axes: vec![Axis::parse_unchecked("impedance.nowhere=1:2:2").unwrap()],
            ..spec
        };
        assert!(nowhere.sweep().is_err());
    }

    #[test]
    fn a_cell_is_the_cores_row() {
        let mut base = Params::preset(Scenario::Paper3);
        base.sim.duration = 0.3;
        base.sim.dt = 1e-3;
        let s = Settings {
            kind: Kind::MonteCarlo,
            ..Settings::default()
        };
        let spec = Spec {
            base: base.clone(),
            plan: s.plan(&base).unwrap(),
            columns: 50,
        };
        let job = Job::new(Spec::from_json(&spec.to_json()).unwrap()).unwrap();
        let out = job.run(3).unwrap();
        let row = job.sweep().run(3);
        assert_eq!(format!("{}\n", out.line), row.to_csv());
        assert_eq!(out.trace.len(), 300);
        assert!(job.run(job.sweep().len()).is_none());
        let grid = Job::new(Spec {
            base: base.clone(),
            plan: Settings::default().plan(&base).unwrap(),
            columns: 0,
        })
        .unwrap();
        assert!(grid.run(0).unwrap().trace.is_empty());
    }
}
