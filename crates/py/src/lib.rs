//! `impedance_lab._core`: the Python face of the core, from the same Rust, so the bits are the
//! CLI's and the page's. The package `impedance_lab` (python/impedance_lab) wraps it with the
//! documented API; this module holds what must be Rust:
//!
//! | item | what |
//! |---|---|
//! | `simulate`, [`Run`] | one run, its columns, CSV and metrics (docs/model.md §§11, 12, 15) |
//! | `law.rs` | a Python callable as a [`impedance_core::control::Controller`] |
//! | [`Stepper`] | the loop advanced step by step, with an external force |
//! | `sweep`, `merge` | docs/model.md §17 on rayon threads with the GIL released |
//! | `params`, `param_specs` | the presets and the table of parameters |
//! | `arm.rs` | URDF arms (docs/model.md §18): `simulate_arm`, `ArmRun`, `ArmStepper`, `sweep_arm` |
//!
//! Every error is a Python exception: the core's messages (which name the field) as
//! `ValueError`, a failing run as `SimulationError`, a failing controller as `ControllerError`
//! (naming the time); a panic in Rust becomes a `RuntimeError`, never an abort.

mod arm;
mod law;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use impedance_core::control::Law;
use impedance_core::environment::External;
use impedance_core::params::{ControllerKind, CHOICES, SPECS};
use impedance_core::record::Column;
use impedance_core::sweep::{Axis, Draw, Plan, Shard, Sweep};
use impedance_core::{
    simulate_with_law, Metrics, ParamError, Params, ParamsBuilder, Sample, Scenario, SimError,
};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use serde_json::json;

create_exception!(
    _core,
    SimulationError,
    PyRuntimeError,
    "A run that could not start or go on: unreachable start, singular pose, divergence."
);
create_exception!(
    _core,
    ControllerError,
    PyRuntimeError,
    "Your controller failed: it raised (the cause is chained) or returned a torque of the wrong shape. The message names the time."
);

/// Runs `f`, turning a panic into a `RuntimeError` (a bug of ours, said so).
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in impedance_lab (please report it): {what}"
            )))
        }
    }
}

pub(crate) fn param_error(e: ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The Python exception of a failed run; a controller's own exception is chained as the cause.
fn sim_error(py: Python<'_>, e: SimError, cause: Option<PyErr>) -> PyErr {
    match e {
        SimError::Params(p) => param_error(p),
        e @ SimError::Controller { .. } => {
            let err = ControllerError::new_err(e.to_string());
            if let Some(c) = cause {
                err.set_cause(py, Some(c));
            }
            err
        }
        e => SimulationError::new_err(e.to_string()),
    }
}

/// Parameters from a JSON document nested as docs/model.md §11 (the Python layer writes the
/// dict or the scenario name as JSON): a scenario selects the preset, every other field
/// overrides it.
fn params_of(json: &str) -> PyResult<Params> {
    let mut b = ParamsBuilder::new();
    b.merge_json_str(json).map_err(param_error)?;
    b.build().map_err(param_error)
}

/// The law: the built-in one of `controller.kind`, or a Python callable.
fn law_of(
    py: Python<'_>,
    p: &Params,
    controller: Option<Py<PyAny>>,
) -> (Law, Option<Arc<law::PyLaw>>) {
    match controller {
        None => (Law::builtin(p), None),
        Some(f) => {
            let l = Arc::new(law::PyLaw::new(py, f));
            (Law::Custom(l.clone()), Some(l))
        }
    }
}

/// One finished run: its parameters and samples.
#[pyclass(module = "impedance_lab._core", frozen)]
pub struct Run {
    run: impedance_core::Run,
    terms: bool,
}

/// The columns of the CSV: the 21 of docs/model.md §11, and with `terms` those of the run's
/// law (docs/model.md §§15, 19).
fn columns_dict<'py>(
    py: Python<'py>,
    samples: &[Sample],
    kind: ControllerKind,
    terms: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let columns: Vec<Column> = if terms {
        Column::BASE
            .iter()
            .chain(Column::terms_of(kind))
            .copied()
            .collect()
    } else {
        Column::BASE.to_vec()
    };
    let d = PyDict::new(py);
    for c in columns {
        let values: Vec<f64> = samples.iter().map(|s| s.get(c)).collect();
        d.set_item(c.name(), PyArray1::from_vec(py, values))?;
    }
    Ok(d)
}

#[pymethods]
impl Run {
    /// The recorded columns under the CSV's names, each a float64 array.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns_dict(
            py,
            &self.run.samples,
            self.run.params.controller.kind,
            self.terms,
        )
    }

    /// The CSV text, byte for byte that of `impedance-lab run --csv` (with `--terms` when
    /// `terms`; default: as the run was made).
    #[pyo3(signature = (terms=None))]
    fn to_csv(&self, terms: Option<bool>) -> String {
        if terms.unwrap_or(self.terms) {
            self.run.to_csv_with_terms()
        } else {
            self.run.to_csv()
        }
    }

    /// The metrics of docs/model.md §12 as JSON (the CLI's `--metrics`).
    fn metrics_json(&self) -> String {
        Metrics::of(&self.run).to_json()
    }

    /// The parameters the run used, as JSON.
    fn params_json(&self) -> String {
        self.run.params.to_json()
    }

    /// Whether the terms of (47) are among the columns.
    #[getter]
    fn terms(&self) -> bool {
        self.terms
    }

    fn __len__(&self) -> usize {
        self.run.samples.len()
    }
}

/// One simulation with the built-in law or a Python callable `controller(obs) -> tau`.
#[pyfunction]
#[pyo3(signature = (params_json, controller=None, terms=false))]
fn simulate(
    py: Python<'_>,
    params_json: &str,
    controller: Option<Py<PyAny>>,
    terms: bool,
) -> PyResult<Run> {
    guarded(|| {
        let p = params_of(params_json)?;
        let (law, py_law) = law_of(py, &p, controller);
        let out = match &py_law {
            // A Python law needs the GIL at every evaluation: keep it.
            Some(_) => simulate_with_law(&p, law),
            None => py.detach(|| simulate_with_law(&p, law)),
        };
        match out {
            Ok(run) => Ok(Run { run, terms }),
            Err(e) => Err(sim_error(py, e, py_law.and_then(|l| l.take_error()))),
        }
    })
}

/// The full nested parameters of a scenario, as JSON.
#[pyfunction]
fn params(scenario: &str) -> PyResult<String> {
    let s = Scenario::from_name(scenario).map_err(param_error)?;
    Ok(Params::preset(s).to_json())
}

/// Every parameter: numeric ones with unit, range and meaning; choices with their values.
#[pyfunction]
fn param_specs() -> String {
    let p = Params::default();
    let numeric: Vec<_> = SPECS
        .iter()
        .map(|s| {
            json!({
                "path": s.path,
                "kind": "number",
                "symbol": s.symbol,
                "unit": s.unit,
                "min": s.range.min,
                "min_exclusive": s.range.min_exclusive,
                "max": s.range.max,
                "integer": s.integer,
                "pair": s.is_pair(),
                "nullable": s.path == "controller.torque_limit" || s.path == "controller.rate_hz",
                "default": impedance_core::params::path::get(&p, s.path),
                "description": s.description,
            })
        })
        .collect();
    let choices: Vec<_> = CHOICES
        .iter()
        .map(|c| {
            json!({
                "path": c.path,
                "kind": "choice",
                "values": c.values,
                "default": impedance_core::params::path::get(&p, c.path),
                "description": c.description,
            })
        })
        .collect();
    serde_json::Value::Array(choices.into_iter().chain(numeric).collect()).to_string()
}

fn sweep_error(e: impedance_core::sweep::SweepError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A sweep's plan from Python's specs: a grid, or Monte Carlo draws with `runs` and `seed`.
/// With `planar`, the paths are checked against the planar arm's parameters; a URDF arm's
/// sweep checks them against its own.
pub(crate) fn plan_of(
    grid: &[String],
    samples: &[String],
    runs: Option<u64>,
    seed: u64,
    planar: bool,
) -> PyResult<Plan> {
    let axes = grid
        .iter()
        .map(|g| {
            if planar {
                Axis::parse(g)
            } else {
                Axis::parse_unchecked(g)
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(sweep_error)?;
    let draws = samples
        .iter()
        .map(|s| {
            if planar {
                Draw::parse(s)
            } else {
                Draw::parse_unchecked(s)
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(sweep_error)?;
    match (axes.is_empty(), draws.is_empty(), runs) {
        (false, false, _) => Err(PyValueError::new_err(
            "a sweep is a grid (grid=) or a Monte Carlo run (runs= with samples=), not both",
        )),
        (false, true, Some(_)) => Err(PyValueError::new_err(
            "runs= is for Monte Carlo: give samples= too",
        )),
        (false, true, None) => Ok(Plan::Grid(axes)),
        (true, false, None) => Err(PyValueError::new_err(
            "a Monte Carlo sweep needs runs= (the number of runs) with its samples=",
        )),
        (true, false, Some(runs)) => Ok(Plan::MonteCarlo { runs, seed, draws }),
        (true, true, _) => Err(PyValueError::new_err(
            "nothing to sweep: give grid={path: 'START:STOP:COUNT'} or runs=N with samples={path: 'uniform:LO:HI'}",
        )),
    }
}

/// `shard=(i, n)`, or every run.
pub(crate) fn shard_of(shard: Option<(u64, u64)>) -> PyResult<Shard> {
    match shard {
        None => Ok(Shard::ALL),
        Some((i, n)) => Shard::parse(&format!("{i}/{n}")).map_err(sweep_error),
    }
}

/// The rayon pool of `threads` threads (default: every core).
pub(crate) fn pool_of(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(PyValueError::new_err("threads=0: give 1 or more threads"));
        }
        pool = pool.num_threads(n);
    }
    pool.build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the threads: {e}")))
}

/// A sweep's rows as the CSV of `impedance-lab sweep` (header, then one row per run of the
/// shard, in run order), computed on `threads` rayon threads (default: every core) with the
/// GIL released.
#[pyfunction]
#[pyo3(signature = (base_json, grid, samples, runs=None, seed=1, shard=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    base_json: &str,
    grid: Vec<String>,
    samples: Vec<String>,
    runs: Option<u64>,
    seed: u64,
    shard: Option<(u64, u64)>,
    threads: Option<usize>,
) -> PyResult<String> {
    guarded(|| {
        let plan = plan_of(&grid, &samples, runs, seed, true)?;
        let shard = shard_of(shard)?;
        let sw = Sweep::new(params_of(base_json)?, plan).map_err(sweep_error)?;
        let pool = pool_of(threads)?;
        let text = py.detach(|| {
            let indices: Vec<u64> = shard.indices(sw.len()).collect();
            let rows: Vec<_> = pool.install(|| indices.par_iter().map(|&i| sw.run(i)).collect());
            let mut out = sw.header();
            out.push('\n');
            let mut buf = ryu::Buffer::new();
            for r in &rows {
                r.write_csv(&mut out, &mut buf);
            }
            out
        });
        Ok(text)
    })
}

/// Merges the CSV texts of a sweep's shards (any order) into the unsharded CSV, byte for byte.
#[pyfunction]
fn merge(shards: Vec<String>) -> PyResult<String> {
    guarded(|| {
        let inputs = shards
            .iter()
            .enumerate()
            .map(|(i, text)| {
                let lines = text.lines().map(|l| Ok(l.to_string())).collect::<Vec<_>>();
                (format!("shard {i}"), lines.into_iter())
            })
            .collect();
        let mut out = String::new();
        impedance_core::sweep::merge(inputs, |line| {
            out.push_str(line);
            out.push('\n');
            Ok(())
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(out)
    })
}

/// An external force from Python on `N` axes (2 for the planar arm, 3 for a URDF arm's tool):
/// `None`, a constant force in N, or a spring `{"anchor": ..., "stiffness": k, "damping": b}`
/// (N/m, N s/m; damping 0 when left out). Every number must be finite.
pub(crate) enum Pull<const N: usize> {
    None,
    Force([f64; N]),
    Spring {
        anchor: [f64; N],
        stiffness: f64,
        damping: f64,
    },
}

/// Reads `external_force` as a [`Pull`] on `N` axes; a wrong shape or a non-finite number is a
/// `ValueError` that says what was expected.
pub(crate) fn pull_of<const N: usize>(f: Option<&Bound<'_, PyAny>>) -> PyResult<Pull<N>> {
    let Some(f) = f.filter(|f| !f.is_none()) else {
        return Ok(Pull::None);
    };
    let axes = ["x", "y", "z"][..N].join(", ");
    let finite = |v: &[f64], what: &str| -> PyResult<()> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "external_force: `{what}` must be finite, got {v:?}"
            )))
        }
    };
    if let Ok(d) = f.cast::<PyDict>() {
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            d.get_item(k)?.ok_or_else(|| {
                PyValueError::new_err(format!(
                    "external_force: a spring is {{'anchor': ({axes}), 'stiffness': k, 'damping': b}}; `{k}` is missing"
                ))
            })
        };
        let anchor: [f64; N] = get("anchor")?.extract()?;
        let stiffness: f64 = get("stiffness")?.extract()?;
        let damping: f64 = match d.get_item("damping")? {
            Some(v) => v.extract()?,
            None => 0.0,
        };
        finite(&anchor, "anchor")?;
        finite(&[stiffness, damping], "stiffness, damping")?;
        return Ok(Pull::Spring {
            anchor,
            stiffness,
            damping,
        });
    }
    let forces = ["fx", "fy", "fz"][..N].join(", ");
    let v: Vec<f64> = f.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "external_force: give None, ({forces}) in N, or a spring dict"
        ))
    })?;
    match <[f64; N]>::try_from(v.as_slice()) {
        Ok(force) if force.iter().all(|x| x.is_finite()) => Ok(Pull::Force(force)),
        _ => Err(PyValueError::new_err(format!(
            "external_force: expected {N} finite numbers ({forces}) in N, got {v:?}"
        ))),
    }
}

/// An external end-effector force on the planar arm ([`pull_of`] on two axes).
fn external_of(f: Option<&Bound<'_, PyAny>>) -> PyResult<External> {
    Ok(match pull_of::<2>(f)? {
        Pull::None => External::None,
        Pull::Force(force) => External::Force(force),
        Pull::Spring {
            anchor,
            stiffness,
            damping,
        } => External::Spring {
            anchor,
            stiffness,
            damping,
        },
    })
}

/// The loop as a running object (docs/model.md §§8, 13, 14).
#[pyclass(module = "impedance_lab._core")]
pub struct Stepper {
    stepper: impedance_core::Stepper,
    py_law: Option<Arc<law::PyLaw>>,
    samples: Vec<Sample>,
}

#[pymethods]
impl Stepper {
    #[new]
    #[pyo3(signature = (params_json, controller=None))]
    fn new(py: Python<'_>, params_json: &str, controller: Option<Py<PyAny>>) -> PyResult<Stepper> {
        guarded(|| {
            let p = params_of(params_json)?;
            let (law, py_law) = law_of(py, &p, controller);
            let stepper =
                impedance_core::Stepper::with_law(&p, law).map_err(|e| sim_error(py, e, None))?;
            Ok(Stepper {
                stepper,
                py_law,
                samples: Vec::new(),
            })
        })
    }

    /// Advances `steps` RK4 steps; returns how many samples they recorded.
    #[pyo3(signature = (steps, external_force=None))]
    fn advance(
        &mut self,
        py: Python<'_>,
        steps: u64,
        external_force: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        guarded(|| {
            let ext = external_of(external_force)?;
            let before = self.samples.len();
            let samples = &mut self.samples;
            let out = self.stepper.advance(steps, ext, |s| samples.push(s));
            out.map_err(|e| {
                let cause = self.py_law.as_ref().and_then(|l| l.take_error());
                sim_error(py, e, cause)
            })?;
            Ok(self.samples.len() - before)
        })
    }

    /// The state now: t, q, qd, y, ydot, phi.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.stepper.state();
        let d = PyDict::new(py);
        d.set_item("t", self.stepper.time())?;
        for (k, v) in [
            ("q", s.q),
            ("qd", s.qd),
            ("y", s.y),
            ("ydot", s.ydot),
            ("phi", s.phi),
        ] {
            d.set_item(k, PyArray1::from_slice(py, v.as_slice()))?;
        }
        Ok(d)
    }

    /// The time now, s.
    #[getter]
    fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// New parameters (the full JSON of the merged dict): the state and time carry on.
    fn set_params(&mut self, py: Python<'_>, params_json: &str) -> PyResult<()> {
        guarded(|| {
            let p = params_of(params_json)?;
            self.stepper
                .set_params(&p)
                .map_err(|e| sim_error(py, e, None))
        })
    }

    /// The parameters in use, as JSON.
    fn params_json(&self) -> String {
        self.stepper.params().to_json()
    }

    /// The samples recorded so far, as a run (with the sample of the current instant last when
    /// `now`).
    #[pyo3(signature = (terms=false))]
    fn samples(&self, terms: bool) -> Run {
        Run {
            run: impedance_core::Run {
                params: self.stepper.params().clone(),
                samples: self.samples.clone(),
            },
            terms,
        }
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(param_specs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(arm::simulate_arm, m)?)?;
    m.add_function(wrap_pyfunction!(arm::arm_params, m)?)?;
    m.add_function(wrap_pyfunction!(arm::sweep_arm, m)?)?;
    m.add_class::<arm::ArmRun>()?;
    m.add_class::<arm::ArmStepper>()?;
    m.add("ARM_SCENARIOS", impedance_core::arm::ARM_SCENARIOS.to_vec())?;
    m.add(
        "SHIPPED_ARMS",
        impedance_core::multibody::SHIPPED
            .iter()
            .map(|s| s.name)
            .collect::<Vec<_>>(),
    )?;
    m.add_class::<Run>()?;
    m.add_class::<Stepper>()?;
    m.add_class::<law::Observation>()?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("ControllerError", m.py().get_type::<ControllerError>())?;
    Ok(())
}
