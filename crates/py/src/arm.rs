//! URDF arms in Python (docs/model.md §18): a `panda-*` preset or a URDF's text, parameters
//! nested as the core's `ArmParams`, runs whose CSV is `impedance-lab run --csv`'s, sweeps whose
//! rows are `impedance-lab sweep`'s, and the loop as a running object with live parameters.

use std::sync::Arc;

use impedance_core::arm::{
    self, ArmError, ArmExternal, ArmLoop, ArmParams, ArmStepper as CoreStepper, ArmSweep,
    UrdfSource,
};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use serde_json::Value;

use crate::law::PyLaw;
use crate::{
    guarded, param_error, plan_of, pool_of, pull_of, shard_of, ControllerError, Pull,
    SimulationError,
};

/// A URDF arm's error as a Python exception: parameters (out of range, not fitting the arm, a
/// URDF that does not parse) as `ValueError`, a run that cannot go on as `SimulationError`.
pub fn arm_error(e: ArmError) -> PyErr {
    match e {
        ArmError::Params(p) => param_error(p),
        e @ (ArmError::Urdf(_) | ArmError::Setup(_)) => PyValueError::new_err(e.to_string()),
        e => SimulationError::new_err(e.to_string()),
    }
}

/// As [`arm_error`], a failing Python law as `ControllerError` whose cause is its exception.
fn arm_error_of(py: Python<'_>, e: ArmError, law: Option<&PyLaw>) -> PyErr {
    match e {
        e @ ArmError::Controller { .. } => {
            let err = ControllerError::new_err(e.to_string());
            if let Some(c) = law.and_then(|l| l.take_error()) {
                err.set_cause(py, Some(c));
            }
            err
        }
        e => arm_error(e),
    }
}

/// The loop of `p`, with the arm's URDF and `estimate.urdf`'s text when given, and a Python
/// law in place of the built-in one when given.
fn loop_of(
    py: Python<'_>,
    p: &ArmParams,
    urdf: Option<UrdfSource>,
    estimate: Option<UrdfSource>,
    controller: Option<Py<PyAny>>,
) -> PyResult<(ArmLoop, Option<Arc<PyLaw>>)> {
    let mut lp = ArmLoop::with_estimate(p, urdf, estimate).map_err(arm_error)?;
    let law = controller.map(|f| Arc::new(PyLaw::new(py, f)));
    if let Some(l) = &law {
        lp.set_law(l.clone());
    }
    Ok((lp, law))
}

/// The URDF given by Python: its name (for errors and `robot.model`) and its text.
fn source<'a>(name: &'a Option<String>, text: &'a Option<String>) -> Option<UrdfSource<'a>> {
    match (name, text) {
        (Some(name), Some(text)) => Some(UrdfSource { name, text }),
        _ => None,
    }
}

/// Parameters from a JSON document nested as `ArmParams` (its `scenario`, default
/// `panda-free`, selects the preset), with a URDF file's defaults when `urdf_name` is given.
fn params_of(json: &str, urdf_name: Option<&str>) -> PyResult<ArmParams> {
    let doc: Value = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("parameters: {e}")))?;
    ArmParams::from_document("panda-free", Some(&doc), urdf_name, &[]).map_err(param_error)
}

/// One finished run of a URDF arm.
#[pyclass(module = "impedance_lab._core", frozen)]
pub struct ArmRun {
    run: arm::ArmRun,
    terms: bool,
}

#[pymethods]
impl ArmRun {
    /// The recorded columns under the CSV's names, each a float64 array (the terms of (47)
    /// only with `terms`).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let w = if self.terms {
            self.run.width()
        } else {
            arm::base_width(self.run.n)
        };
        let d = PyDict::new(py);
        for (c, name) in self.run.columns[..w].iter().enumerate() {
            let values: Vec<f64> = (0..self.run.len()).map(|i| self.run.row(i)[c]).collect();
            d.set_item(name, PyArray1::from_vec(py, values))?;
        }
        Ok(d)
    }

    /// The CSV text, byte for byte that of `impedance-lab run --csv` (`--terms` when `terms`;
    /// default: as the run was made).
    #[pyo3(signature = (terms=None))]
    fn to_csv(&self, terms: Option<bool>) -> String {
        self.run.csv(terms.unwrap_or(self.terms))
    }

    /// The arm's metrics as JSON (the CLI's).
    fn metrics_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.run.metrics())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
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
        self.run.len()
    }
}

/// One simulation of a URDF arm: with the GIL released, or with a Python law
/// `controller(obs) -> tau` (which holds it). `estimate_text` is the text of the file that
/// `estimate.urdf` names (the Python layer reads it).
#[pyfunction]
#[pyo3(signature = (params_json, urdf_name=None, urdf_text=None, terms=false, controller=None, estimate_text=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_arm(
    py: Python<'_>,
    params_json: &str,
    urdf_name: Option<String>,
    urdf_text: Option<String>,
    terms: bool,
    controller: Option<Py<PyAny>>,
    estimate_text: Option<String>,
) -> PyResult<ArmRun> {
    guarded(|| {
        let p = params_of(params_json, urdf_name.as_deref())?;
        let est_name = p.estimate.urdf.clone();
        let est = source(&est_name, &estimate_text);
        let (lp, law) = loop_of(py, &p, source(&urdf_name, &urdf_text), est, controller)?;
        let st = CoreStepper::from_loop(lp).map_err(|e| arm_error_of(py, e, law.as_deref()))?;
        let run = match &law {
            // A Python law needs the GIL at every evaluation: keep it.
            Some(_) => arm::run_to_end(st),
            None => py.detach(|| arm::run_to_end(st)),
        }
        .map_err(|e| arm_error_of(py, e, law.as_deref()))?;
        Ok(ArmRun { run, terms })
    })
}

/// The full nested parameters of a URDF arm's preset, as JSON.
#[pyfunction]
pub fn arm_params(scenario: &str) -> PyResult<String> {
    guarded(|| {
        ArmParams::build(scenario, &[])
            .map(|p| p.to_json())
            .map_err(param_error)
    })
}

/// A sweep of a URDF arm as the CSV of `impedance-lab sweep`, on rayon threads with the GIL
/// released.
#[pyfunction]
#[pyo3(signature = (base_json, urdf_name, urdf_text, grid, samples, runs=None, seed=1, shard=None, threads=None, estimate_text=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_arm(
    py: Python<'_>,
    base_json: &str,
    urdf_name: Option<String>,
    urdf_text: Option<String>,
    grid: Vec<String>,
    samples: Vec<String>,
    runs: Option<u64>,
    seed: u64,
    shard: Option<(u64, u64)>,
    threads: Option<usize>,
    estimate_text: Option<String>,
) -> PyResult<String> {
    guarded(|| {
        let plan = plan_of(&grid, &samples, runs, seed, false)?;
        let shard = shard_of(shard)?;
        let base = params_of(base_json, urdf_name.as_deref())?;
        let est_name = base.estimate.urdf.clone();
        let est = source(&est_name, &estimate_text);
        let sw =
            ArmSweep::new(&base, source(&urdf_name, &urdf_text), est, plan).map_err(arm_error)?;
        let pool = pool_of(threads)?;
        Ok(py.detach(|| {
            let indices: Vec<u64> = shard.indices(sw.len()).collect();
            let rows: Vec<String> =
                pool.install(|| indices.par_iter().map(|&k| sw.row(k)).collect());
            let mut out = sw.header();
            for r in rows {
                out.push_str(&r);
            }
            out
        }))
    })
}

/// An external force on the tool of a URDF arm ([`crate::pull_of`] on three axes).
fn external_of(f: Option<&Bound<'_, PyAny>>) -> PyResult<ArmExternal> {
    Ok(match pull_of::<3>(f)? {
        Pull::None => ArmExternal::None,
        Pull::Force(force) => ArmExternal::Force(force),
        Pull::Spring {
            anchor,
            stiffness,
            damping,
        } => ArmExternal::Spring {
            anchor,
            stiffness,
            damping,
        },
    })
}

/// A URDF arm's loop as a running object (docs/model.md §18).
#[pyclass(module = "impedance_lab._core")]
pub struct ArmStepper {
    stepper: CoreStepper,
    law: Option<Arc<PyLaw>>,
    rows: Vec<f64>,
}

#[pymethods]
impl ArmStepper {
    #[new]
    #[pyo3(signature = (params_json, urdf_name=None, urdf_text=None, controller=None, estimate_text=None))]
    fn new(
        py: Python<'_>,
        params_json: &str,
        urdf_name: Option<String>,
        urdf_text: Option<String>,
        controller: Option<Py<PyAny>>,
        estimate_text: Option<String>,
    ) -> PyResult<ArmStepper> {
        guarded(|| {
            let p = params_of(params_json, urdf_name.as_deref())?;
            let est_name = p.estimate.urdf.clone();
            let est = source(&est_name, &estimate_text);
            let (lp, law) = loop_of(py, &p, source(&urdf_name, &urdf_text), est, controller)?;
            let stepper =
                CoreStepper::from_loop(lp).map_err(|e| arm_error_of(py, e, law.as_deref()))?;
            Ok(ArmStepper {
                stepper,
                law,
                rows: Vec::new(),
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
            let before = self.rows.len();
            let (stepper, rows) = (&mut self.stepper, &mut self.rows);
            match &self.law {
                Some(_) => stepper.advance(steps, ext, rows),
                None => py.detach(|| stepper.advance(steps, ext, rows)),
            }
            .map_err(|e| arm_error_of(py, e, self.law.as_deref()))?;
            let w = self.stepper.closed_loop().columns().len();
            Ok((self.rows.len() - before) / w)
        })
    }

    /// The state now: t, q, qd, y, ydot, phi, y_o, y_o_dot (the rotational filter).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.stepper.state();
        let n = self.stepper.closed_loop().model().n();
        let d = PyDict::new(py);
        d.set_item("t", self.stepper.time())?;
        for (k, r) in [
            ("q", 0..n),
            ("qd", n..2 * n),
            ("y", 2 * n..2 * n + 3),
            ("ydot", 2 * n + 3..2 * n + 6),
            ("phi", 2 * n + 6..2 * n + 8),
            ("y_o", 2 * n + 8..2 * n + 11),
            ("y_o_dot", 2 * n + 11..2 * n + 14),
        ] {
            d.set_item(k, PyArray1::from_slice(py, &s[r]))?;
        }
        Ok(d)
    }

    /// The time now, s.
    #[getter]
    fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// New parameters (the full JSON of the merged dict): gains, impedance, wall, push, plant
    /// and payload change; the state and the time carry on.
    fn set_params(&mut self, params_json: &str) -> PyResult<()> {
        guarded(|| {
            let p = params_of(params_json, None)?;
            self.stepper.set_params(&p).map_err(arm_error)
        })
    }

    /// The parameters in use, as JSON.
    fn params_json(&self) -> String {
        self.stepper.closed_loop().params().to_json()
    }

    /// The samples recorded so far, as a run.
    #[pyo3(signature = (terms=false))]
    fn samples(&self, terms: bool) -> ArmRun {
        ArmRun {
            run: arm::ArmRun::new(self.stepper.closed_loop(), self.rows.clone()),
            terms,
        }
    }
}
