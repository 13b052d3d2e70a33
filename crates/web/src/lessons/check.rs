//! A lesson's checks: what a check measures ([`Expr`], parsed from its `what`), its value on a
//! run ([`Outcome::value`]) and whether it holds ([`Check::judge`]).
//!
//! A check that cannot be measured is an error, never a pass: an unknown metric or column, a
//! window that is empty or reaches outside the run, a NaN. A run that has no such value (it
//! failed, or never settled, so it has no settling time) is not an error: the claim does not
//! hold on it.

use std::cell::{OnceCell, RefCell};

use impedance_core::arm::{simulate_arm, ArmError, ArmMetrics, ArmRun};
use impedance_core::record::Column;
use impedance_core::{simulate, Metrics, Params, Run, SimError};
use serde::Deserialize;
use serde_json::Value;

use super::arm::{self, ArmColumn};
use super::Setup;
use crate::errors::describe;
use crate::handson::{Driver, Hand, Hold, HAND_DAMPING, HAND_STIFFNESS};

/// A claim about a run: the value of `what` lies within `min..=max`, its ratio to the same
/// value on the setup's run lies within `ratio_min..=ratio_max`, or (`what = "fails"`) the run
/// fails with an error whose text starts with `equals` (at a time within `min..=max`, if given).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// The name the explanation's template refers to it by (`{force}`), if it quotes it.
    pub name: Option<String>,
    /// The value, parsed by [`Expr::parse`].
    pub what: String,
    /// Smallest allowed value.
    pub min: Option<f64>,
    /// Largest allowed value.
    pub max: Option<f64>,
    /// Smallest allowed ratio to the setup's run.
    pub ratio_min: Option<f64>,
    /// Largest allowed ratio to the setup's run.
    pub ratio_max: Option<f64>,
    /// For `fails`: the start of the error's text ("Divergence").
    pub equals: Option<String>,
}

/// A statistic of a column over a window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stat {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The largest absolute value.
    MaxAbs,
    /// The mean.
    Mean,
    /// The root mean square.
    Rms,
    /// The standard deviation (about the mean, over the samples).
    Std,
    /// The value at the window's last sample.
    Final,
    /// The largest fall from a running maximum: 0 for a column that never decreases.
    Drop,
}

impl Stat {
    /// The statistic of a function name.
    pub fn from_name(name: &str) -> Option<Stat> {
        Some(match name {
            "max" => Stat::Max,
            "min" => Stat::Min,
            "max_abs" => Stat::MaxAbs,
            "mean" => Stat::Mean,
            "rms" => Stat::Rms,
            "std" => Stat::Std,
            "final" => Stat::Final,
            "drop" => Stat::Drop,
            _ => return None,
        })
    }

    /// The statistic of `v` (not empty).
    pub fn of(self, v: &[f64]) -> f64 {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        match self {
            Stat::Max => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Stat::Min => v.iter().copied().fold(f64::INFINITY, f64::min),
            Stat::MaxAbs => v.iter().fold(0.0, |a, x| f64::max(a, x.abs())),
            Stat::Mean => mean,
            Stat::Rms => (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
            Stat::Std => (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt(),
            Stat::Final => v[v.len() - 1],
            Stat::Drop => {
                let mut top = f64::NEG_INFINITY;
                v.iter().fold(0.0, |d: f64, &x| {
                    top = top.max(x);
                    d.max(top - x)
                })
            }
        }
    }
}

/// A check's value, parsed.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A field of the run's metrics, as a path into their JSON (`max_error_mm[0]`,
    /// `apparent_impedance[0].stiffness`).
    Metric(String),
    /// A statistic of a column over `[from, to]` s (`to`: the run's end when `None`).
    Stat {
        /// Which statistic.
        stat: Stat,
        /// The CSV column.
        column: Column,
        /// From, s.
        from: f64,
        /// To, s.
        to: Option<f64>,
    },
    /// A statistic of a URDF arm's column, or of one derived from its columns
    /// ([`ArmColumn`]), over `[from, to]` s.
    ArmStat {
        /// Which statistic.
        stat: Stat,
        /// The column.
        column: ArmColumn,
        /// From, s.
        from: f64,
        /// To, s.
        to: Option<f64>,
    },
    /// The hands-on pull's displacement, mm, for an anchor this far to the right, m.
    Pull(f64),
    /// The sampled loop's predicted spectral radius.
    Radius,
    /// A value of the setup's linear models, not of its run.
    Model(Model),
    /// The step response of a column over `[from, to]` s (docs/model.md §12).
    Step {
        /// Its overshoot (per cent) or its settling time (s).
        what: StepValue,
        /// The CSV column.
        column: Column,
        /// From, s.
        from: f64,
        /// To, s.
        to: f64,
    },
    /// The run fails; its value is the time of the failure, s.
    Fails,
}

impl Expr {
    /// Parses a check's `what`.
    pub fn parse(s: &str) -> Result<Expr, String> {
        let s = s.trim();
        if s == "fails" {
            return Ok(Expr::Fails);
        }
        if s == "predicted_radius" {
            return Ok(Expr::Radius);
        }
        if let Some(m) = Model::from_name(s) {
            return Ok(Expr::Model(m));
        }
        let Some((head, rest)) = s.split_once('(') else {
            let ok = !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_[].".contains(c));
            return if ok {
                Ok(Expr::Metric(s.to_string()))
            } else {
                Err("not a metric name".into())
            };
        };
        let args: Vec<&str> = rest
            .strip_suffix(')')
            .ok_or("no closing parenthesis")?
            .split(',')
            .map(str::trim)
            .collect();
        let num = |a: &str| -> Result<f64, String> {
            a.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("`{a}` is not a finite number"))
        };
        if head == "pull_mm" {
            return match args.as_slice() {
                [dx] => Ok(Expr::Pull(num(dx)?)),
                _ => Err("pull_mm takes one argument, the anchor's offset in m".into()),
            };
        }
        let step = match head {
            "overshoot_pct" => Some(StepValue::Overshoot),
            "step_settle_s" => Some(StepValue::Settle),
            _ => None,
        };
        if let Some(what) = step {
            let [column, from, to] = args.as_slice() else {
                return Err(format!("{head}(column, from, to)"));
            };
            let column =
                Column::from_name(column).ok_or_else(|| format!("no column `{column}`"))?;
            let (from, to) = (num(from)?, num(to)?);
            if from < 0.0 || to <= from {
                return Err(format!(
                    "the window {from}..{to} s is empty or starts before 0"
                ));
            }
            return Ok(Expr::Step {
                what,
                column,
                from,
                to,
            });
        }
        let stat = Stat::from_name(head).ok_or_else(|| format!("no function `{head}`"))?;
        if args.is_empty() || args.len() > 3 {
            return Err(format!("{head}(column[, from[, to]])"));
        }
        // A planar column (a URDF arm's run reads it by its name), else an arm's.
        let column = match Column::from_name(args[0]) {
            Some(c) => Ok(c),
            None => {
                Err(ArmColumn::parse(args[0]).ok_or_else(|| format!("no column `{}`", args[0]))?)
            }
        };
        let from = args.get(1).map_or(Ok(0.0), |a| num(a))?;
        let to = args.get(2).map(|a| num(a)).transpose()?;
        if from < 0.0 || to.is_some_and(|t| t <= from) {
            return Err(format!(
                "the window {from}..{} s is empty or starts before 0",
                to.map_or("end".into(), |t| t.to_string())
            ));
        }
        Ok(match column {
            Ok(column) => Expr::Stat {
                stat,
                column,
                from,
                to,
            },
            Err(column) => Expr::ArmStat {
                stat,
                column,
                from,
                to,
            },
        })
    }
}

/// A value of a setup's linear models (a property of its parameters, not of its run).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// `hold_gain`: the hold's rule `mu_max (alpha + gamma) T_c`, stable below 2
    /// (docs/model.md §13).
    HoldGain,
    /// `inertia_overestimate`: `mu_max`, how much `M^` overestimates `M` (docs/model.md §13).
    InertiaOverestimate,
    /// `zeta_free[i]`: the desired impedance's damping ratio in free space, axis `i`
    /// (docs/model.md §4).
    ZetaFree(usize),
    /// `zeta_contact`: its damping ratio along `x` against the wall, `Kd + k_w` (docs/model.md §4).
    ZetaContact,
}

impl Model {
    /// The model value of a name.
    fn from_name(name: &str) -> Option<Model> {
        Some(match name {
            "hold_gain" => Model::HoldGain,
            "inertia_overestimate" => Model::InertiaOverestimate,
            "zeta_free[0]" => Model::ZetaFree(0),
            "zeta_free[1]" => Model::ZetaFree(1),
            "zeta_contact" => Model::ZetaContact,
            _ => return None,
        })
    }

    /// Its value for `p`, if the setup has one.
    fn of(self, p: &Params) -> Option<f64> {
        use impedance_core::{response::DampingRatios, sampling};
        match self {
            Model::HoldGain => sampling::hold_gain(p),
            Model::InertiaOverestimate => sampling::inertia_overestimate(p),
            Model::ZetaFree(i) => DampingRatios::of(p).free[i],
            Model::ZetaContact => DampingRatios::of(p).contact,
        }
    }
}

/// What a check reads off a step response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepValue {
    /// `overshoot_pct(column, from, to)`: per cent of the step.
    Overshoot,
    /// `step_settle_s(column, from, to)`: s from `from`, into a 2 % band.
    Settle,
}

/// What a run gives for a check's value.
#[derive(Clone, Debug, PartialEq)]
pub enum Measured {
    /// A finite number.
    Number(f64),
    /// None, and why: the run failed, or the metric is null (a run that never settles has no
    /// settling time). A claim about it does not hold.
    Absent(String),
}

impl Measured {
    /// The number, if any.
    pub fn number(&self) -> Option<f64> {
        match self {
            Measured::Number(v) => Some(*v),
            Measured::Absent(_) => None,
        }
    }
}

/// A check judged on a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    /// Whether the claim holds.
    pub holds: bool,
    /// The value measured (for `fails`, the time of the failure), if any.
    pub value: Option<f64>,
    /// What was measured against what was claimed, for messages.
    pub why: String,
}

/// The metrics whose JSON value may be null (a run that never settles, no wall, an
/// undetermined fit): a null anywhere else is a NaN.
const NULLABLE: &[&str] = &[
    "settle_time_s[0]",
    "settle_time_s[1]",
    "settle_time_s[2]",
    "force_steady_analytic_n",
    "force_desired_n",
    "joint_limit_margin_rad",
    "apparent_impedance[0]",
    "apparent_impedance[1]",
    "apparent_impedance[2]",
];

/// A URDF arm's metric that may be null besides [`NULLABLE`]: a joint without a torque limit.
fn nullable(at: &str) -> bool {
    NULLABLE.contains(&at) || at.starts_with("torque_limit_nm[")
}

/// A run of a lesson, simulated when a check first asks for it: its parameters (the planar
/// arm's or a URDF arm's), the run and its metrics (or its error), and the hands-on pulls
/// measured on it.
pub struct Outcome {
    setup: Setup,
    run: OnceCell<Result<(Run, Metrics), SimError>>,
    arm: OnceCell<Result<(ArmRun, ArmMetrics), ArmError>>,
    metrics_json: OnceCell<Value>,
    pulls: RefCell<Vec<(f64, Measured)>>,
}

/// A run's failure: its text and its time, s, when it has one.
struct Failure {
    text: String,
    t: Option<f64>,
}

impl Outcome {
    /// The run of `params`, not simulated yet.
    pub fn new(params: Params) -> Outcome {
        Outcome::of(Setup::Planar(params))
    }

    /// The run of a step's setup (the planar arm or a URDF arm), not simulated yet.
    pub fn of(setup: Setup) -> Outcome {
        Outcome {
            setup,
            run: OnceCell::new(),
            arm: OnceCell::new(),
            metrics_json: OnceCell::new(),
            pulls: RefCell::new(Vec::new()),
        }
    }

    /// The outcome of a run already simulated (the one on screen, or a test's own samples).
    pub fn from_run(run: Run) -> Outcome {
        let o = Outcome::new(run.params.clone());
        let m = Metrics::of(&run);
        let _ = o.run.set(Ok((run, m)));
        o
    }

    /// The planar arm's parameters (`None` for a URDF arm's run).
    pub fn params(&self) -> Option<&Params> {
        match &self.setup {
            Setup::Planar(p) => Some(p),
            Setup::Arm(_) => None,
        }
    }

    /// Its parameters as a JSON tree (the planar arm's or the URDF arm's).
    pub fn params_tree(&self) -> Value {
        match &self.setup {
            Setup::Planar(p) => serde_json::to_value(p),
            Setup::Arm(a) => serde_json::to_value(&a.params),
        }
        .unwrap_or(Value::Null)
    }

    /// The run and its metrics, or its error (simulated on the first call). A URDF arm's run
    /// has none: see [`Outcome::arm_result`].
    pub fn result(&self) -> &Result<(Run, Metrics), SimError> {
        self.run.get_or_init(|| match &self.setup {
            Setup::Planar(p) => simulate(p).map(|r| {
                let m = Metrics::of(&r);
                (r, m)
            }),
            Setup::Arm(_) => Err(SimError::Params(impedance_core::ParamError::WrongType {
                path: "robot.model".into(),
                message: "a URDF arm's run is not a planar run".into(),
            })),
        })
    }

    /// A URDF arm's run and its metrics, or its error (simulated on the first call); `None` for
    /// the planar arm.
    pub fn arm_result(&self) -> Option<&Result<(ArmRun, ArmMetrics), ArmError>> {
        let Setup::Arm(a) = &self.setup else {
            return None;
        };
        Some(self.arm.get_or_init(|| {
            simulate_arm(
                &a.params,
                crate::robot::runner::file_of(a).map(|f| impedance_core::arm::UrdfSource {
                    name: &f.name,
                    text: &f.text,
                }),
            )
            .map(|r| {
                let m = r.metrics();
                (r, m)
            })
        }))
    }

    /// The run's failure, `None` when it ran to the end.
    fn failure(&self) -> Option<Failure> {
        if let Some(r) = self.arm_result() {
            let e = r.as_ref().err()?;
            let t = match e {
                ArmError::Singular { t, .. }
                | ArmError::Controller { t, .. }
                | ArmError::Diverged { t, .. } => Some(*t),
                _ => None,
            };
            return Some(Failure {
                text: e.to_string(),
                t,
            });
        }
        let e = self.result().as_ref().err()?;
        Some(Failure {
            text: describe(e),
            t: failure_time(e),
        })
    }

    /// The value of `e` on this run; `Err` when the check cannot be measured (see the module).
    pub fn value(&self, e: &Expr) -> Result<Measured, String> {
        if let Some(arm) = self.arm_result() {
            return finite(self.arm_value(arm, e)?);
        }
        let Setup::Planar(params) = &self.setup else {
            return Err("no planar run".into());
        };
        let measured = match e {
            Expr::Pull(dx) => self.pull(*dx),
            Expr::Radius => match impedance_core::sampling::predicted_radius(params) {
                Some(r) => Measured::Number(r),
                None => Measured::Absent("no sampled loop to predict".into()),
            },
            Expr::Model(m) => match m.of(params) {
                Some(v) => Measured::Number(v),
                None => Measured::Absent("the setup has no such value".into()),
            },
            Expr::Step {
                what,
                column,
                from,
                to,
            } => match self.result() {
                Err(e) => Measured::Absent(describe(e)),
                Ok((r, _)) => {
                    // The window must lie in the run, as for a statistic.
                    stat_of(r, Stat::Final, *column, *from, Some(*to))?;
                    match impedance_core::response::step_response(r, *column, *from, *to, 0.02) {
                        Some(s) => Measured::Number(match what {
                            StepValue::Overshoot => s.overshoot_pct,
                            StepValue::Settle => s.settle_s,
                        }),
                        None => Measured::Absent(format!(
                            "no step in {} over {from}..{to} s",
                            column.name()
                        )),
                    }
                }
            },
            Expr::Fails => match self.failure() {
                Some(Failure { t: Some(t), .. }) => Measured::Number(t),
                Some(f) => Measured::Absent(f.text),
                None => Measured::Absent("the run does not fail".into()),
            },
            Expr::Metric(path) => match self.result() {
                Err(e) => Measured::Absent(describe(e)),
                Ok((_, m)) => self.metric(m, path)?,
            },
            Expr::Stat {
                stat,
                column,
                from,
                to,
            } => match self.result() {
                Err(e) => Measured::Absent(describe(e)),
                Ok((r, _)) => Measured::Number(stat_of(r, *stat, *column, *from, *to)?),
            },
            Expr::ArmStat { column, .. } => {
                return Err(format!(
                    "`{}` is a URDF arm's column: this run is the planar arm's",
                    column.name()
                ))
            }
        };
        finite(measured)
    }

    /// The value of `e` on a URDF arm's run (docs/model.md §18): its metrics and its columns;
    /// the planar arm's models, pulls and step responses are errors here.
    fn arm_value(
        &self,
        arm: &Result<(ArmRun, ArmMetrics), ArmError>,
        e: &Expr,
    ) -> Result<Measured, String> {
        let run = match (e, arm) {
            (Expr::Fails, _) => {
                return Ok(match self.failure() {
                    Some(Failure { t: Some(t), .. }) => Measured::Number(t),
                    Some(f) => Measured::Absent(f.text),
                    None => Measured::Absent("the run does not fail".into()),
                })
            }
            (Expr::Pull(_) | Expr::Radius | Expr::Model(_) | Expr::Step { .. }, _) => {
                return Err(format!(
                    "{e:?} is measured on the planar arm only, not on a URDF arm's run"
                ))
            }
            (_, Err(err)) => return Ok(Measured::Absent(err.to_string())),
            (_, Ok(r)) => r,
        };
        let (r, m) = run;
        Ok(match e {
            Expr::Metric(path) => {
                let tree = self
                    .metrics_json
                    .get_or_init(|| serde_json::to_value(m).unwrap_or(Value::Null));
                metric_at(tree, path)?
            }
            Expr::Stat {
                stat,
                column,
                from,
                to,
            } => Measured::Number(arm::stat_of(
                r,
                *stat,
                &ArmColumn::Col(column.name().to_string()),
                *from,
                *to,
            )?),
            Expr::ArmStat {
                stat,
                column,
                from,
                to,
            } => Measured::Number(arm::stat_of(r, *stat, column, *from, *to)?),
            _ => return Err(format!("{e:?} on a URDF arm's run")),
        })
    }

    fn metric(&self, m: &Metrics, path: &str) -> Result<Measured, String> {
        let tree = self
            .metrics_json
            .get_or_init(|| serde_json::to_value(m).unwrap_or(Value::Null));
        metric_at(tree, path)
    }

    /// The hands-on pull of [`Expr::Pull`] (measured once per offset).
    fn pull(&self, dx: f64) -> Measured {
        if let Some((_, m)) = self.pulls.borrow().iter().find(|(d, _)| *d == dx) {
            return m.clone();
        }
        let Some(params) = self.params() else {
            return Measured::Absent("no hands-on pull of a URDF arm".into());
        };
        let m = match pull_mm(params, dx) {
            Ok(v) => Measured::Number(v),
            Err(e) => Measured::Absent(e),
        };
        self.pulls.borrow_mut().push((dx, m.clone()));
        m
    }
}

/// A finite number, or an error.
fn finite(m: Measured) -> Result<Measured, String> {
    match m {
        Measured::Number(v) if !v.is_finite() => Err(format!("the value is {v}")),
        m => Ok(m),
    }
}

/// A metric of the metrics' JSON `tree` at `path`.
fn metric_at(tree: &Value, path: &str) -> Result<Measured, String> {
    match json_at(tree, path) {
        At::Missing => Err(format!("no metric `{path}`")),
        At::Null(at) if nullable(at) => {
            Ok(Measured::Absent(format!("`{at}` is null for this run")))
        }
        At::Null(at) => Err(format!("`{at}` is NaN")),
        At::Found(v) => v
            .as_f64()
            .map(Measured::Number)
            .ok_or_else(|| format!("`{path}` is not a number: {v}")),
    }
}

/// The time a run failed at, s, when its error has one.
fn failure_time(e: &SimError) -> Option<f64> {
    match e {
        SimError::Diverged { t, .. }
        | SimError::Singular { t, .. }
        | SimError::Controller { t, .. }
        | SimError::Cancelled { t } => Some(*t),
        SimError::Params(_) | SimError::Unreachable { .. } => None,
    }
}

/// A statistic of a column over the samples with `from <= t <= to`.
fn stat_of(r: &Run, stat: Stat, column: Column, from: f64, to: Option<f64>) -> Result<f64, String> {
    let samples = r.samples.iter().map(|s| (s.t, s.get(column)));
    window_stat(
        stat,
        column.name(),
        r.params.sim.duration,
        from,
        to,
        samples,
    )
}

/// `stat` over the `(t, value)` samples with `from <= t <= to` (`to = None`: the run's end
/// `end`, s) of the column `name`, for the planar and the URDF arms alike: the window must lie in
/// the run and hold a sample, and every value in it be finite.
pub(super) fn window_stat(
    stat: Stat,
    name: impl std::fmt::Display,
    end: f64,
    from: f64,
    to: Option<f64>,
    samples: impl Iterator<Item = (f64, f64)>,
) -> Result<f64, String> {
    let to_s = to.unwrap_or(end);
    if from >= end || to_s > end * (1.0 + 1e-12) {
        return Err(format!(
            "the window {from}..{to_s} s reaches outside the run of {end} s"
        ));
    }
    let v: Vec<f64> = samples
        .filter(|(t, _)| *t >= from && to.is_none_or(|to| *t <= to))
        .map(|(_, x)| x)
        .collect();
    if v.is_empty() {
        return Err(format!("no sample in the window {from}..{to_s} s"));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{name} holds {x} in the window"));
    }
    Ok(stat.of(&v))
}

/// The hands-on pull through the page's own loop driver: rest 0.5 s at the hold, then the
/// hand's anchor `dx` m to the right of the rest position for 2 s; the end effector's
/// displacement along x, mm.
pub fn pull_mm(p: &Params, dx: f64) -> Result<f64, String> {
    let mut d = Driver::new(p, Hold::Fixed);
    let frames = |d: &mut Driver, n: usize, hand: Option<Hand>| {
        for _ in 0..n {
            d.frame(1.0 / 60.0, hand);
        }
    };
    frames(&mut d, 30, None);
    let rest = d.last().ok_or("no sample")?.x;
    let hand = Hand {
        anchor: [rest[0] + dx, rest[1]],
        stiffness: HAND_STIFFNESS,
        damping: HAND_DAMPING,
    };
    frames(&mut d, 120, Some(hand));
    if let Some(e) = d.error() {
        return Err(e.to_string());
    }
    Ok((d.last().ok_or("no sample")?.x[0] - rest[0]) * 1e3)
}

impl Check {
    /// What it measures.
    pub fn expr(&self) -> Result<Expr, String> {
        Expr::parse(&self.what)
    }

    /// Judges the claim on `run`, with ratios to `setup`; `Err` when it cannot be measured.
    pub fn judge(&self, run: &Outcome, setup: &Outcome) -> Result<Judged, String> {
        let bounds = [self.min, self.max, self.ratio_min, self.ratio_max];
        if let Some(b) = bounds.iter().flatten().find(|b| !b.is_finite()) {
            return Err(format!("a bound of {b}"));
        }
        let within = |x: f64, lo: Option<f64>, hi: Option<f64>| {
            lo.is_none_or(|m| x >= m) && hi.is_none_or(|m| x <= m)
        };
        let e = self.expr()?;
        if e == Expr::Fails {
            let want = self.equals.as_deref().unwrap_or_default();
            let value = run.value(&e)?.number();
            return Ok(match run.failure() {
                Some(Failure { text, .. }) => {
                    // `min` and `max` bound the time of the failure.
                    let timed = (self.min.is_none() && self.max.is_none())
                        || value.is_some_and(|t| within(t, self.min, self.max));
                    Judged {
                        holds: text.starts_with(want) && timed,
                        value,
                        why: format!(
                            "the run fails: {text} (time within {:?}..{:?})",
                            self.min, self.max
                        ),
                    }
                }
                None => Judged {
                    holds: false,
                    value,
                    why: "the run does not fail".into(),
                },
            });
        }
        let v = match run.value(&e)? {
            Measured::Number(v) => v,
            Measured::Absent(why) => {
                return Ok(Judged {
                    holds: false,
                    value: None,
                    why,
                })
            }
        };
        let mut holds = within(v, self.min, self.max);
        let mut why = format!("{v} within {:?}..{:?}", self.min, self.max);
        if self.ratio_min.is_some() || self.ratio_max.is_some() {
            match setup.value(&e)? {
                Measured::Number(b) if b != 0.0 => {
                    let r = v / b;
                    holds &= within(r, self.ratio_min, self.ratio_max);
                    why = format!(
                        "{why}, ratio {r} ({v} / {b}) within {:?}..{:?}",
                        self.ratio_min, self.ratio_max
                    );
                }
                Measured::Number(_) => return Err("a ratio to a setup value of 0".into()),
                Measured::Absent(w) => {
                    holds = false;
                    why = format!("{why}; no setup value for the ratio: {w}");
                }
            }
        }
        Ok(Judged {
            holds,
            value: Some(v),
            why,
        })
    }
}

/// Where a path (`a[0].b`) leads in a JSON tree.
#[derive(Debug, PartialEq)]
pub enum At<'a, 'p> {
    /// A value.
    Found(&'a Value),
    /// A null at this prefix of the path (the rest of the path lies under it).
    Null(&'p str),
    /// No such field or element.
    Missing,
}

/// The value of a path (`a[0].b`) in a JSON tree.
pub fn json_at<'a, 'p>(v: &'a Value, path: &'p str) -> At<'a, 'p> {
    let mut node = v;
    let mut end = 0;
    for part in path.split('.') {
        end += part.len();
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => match i.strip_suffix(']').and_then(|i| i.parse::<usize>().ok()) {
                Some(i) => (k, Some(i)),
                None => return At::Missing,
            },
            None => (part, None),
        };
        let Some(child) = node.as_object().and_then(|o| o.get(key)) else {
            return At::Missing;
        };
        node = child;
        if let Some(i) = index {
            let Some(child) = node.as_array().and_then(|a| a.get(i)) else {
                return At::Missing;
            };
            node = child;
        }
        if node.is_null() {
            return At::Null(&path[..end]);
        }
        end += 1; // the dot
    }
    At::Found(node)
}
