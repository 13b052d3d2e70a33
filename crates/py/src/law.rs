//! A Python callable `f(obs) -> tau` as a control law ([`impedance_core::control::Controller`]),
//! for any arm: the observation's vectors and matrices reach Python as numpy arrays of their
//! own shapes, and `tau` comes back checked against the arm's joint count.

use std::sync::Mutex;

use impedance_core::control::{Arm, Command, ControlError, Controller, Dense, Dynamics};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A dense block copied out of the observation: its shape and column-major numbers.
#[derive(Clone, Debug)]
struct Block {
    shape: (usize, usize),
    values: Vec<f64>,
}

impl Block {
    fn of<D: Dense>(d: &D) -> Block {
        Block {
            shape: d.shape(),
            values: d.values().to_vec(),
        }
    }

    /// A vector (one column) as a 1-D array, a matrix as a 2-D C-ordered array.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (r, c) = self.shape;
        if c == 1 {
            return Ok(PyArray1::from_slice(py, &self.values).into_any());
        }
        let mut row_major = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                row_major.push(self.values[j * r + i]);
            }
        }
        Ok(PyArray1::from_vec(py, row_major)
            .reshape([r, c])?
            .into_any())
    }
}

/// The arm's estimated model at the observed state, kept for `M_hat`, `C_hat`, `G_hat`, `W`:
/// computed only when the law reads them.
trait Model: Send + Sync {
    fn mass(&self) -> Block;
    fn coriolis(&self) -> Block;
    fn gravity(&self) -> Block;
    fn parameters(&self) -> Block;
    fn regressor(&self, qd_r: &[f64], qdd_r: &[f64]) -> Option<Block>;
    fn joints(&self) -> usize;
}

struct Snapshot<A: Arm> {
    model: A::Model,
    pose: A::Pose,
    q: A::Joints,
    qd: A::Joints,
}

impl<A: Arm> Model for Snapshot<A> {
    fn mass(&self) -> Block {
        Block::of(&self.model.mass(&self.pose, &self.q))
    }
    fn coriolis(&self) -> Block {
        Block::of(&self.model.coriolis(&self.pose, &self.q, &self.qd))
    }
    fn gravity(&self) -> Block {
        Block::of(&self.model.gravity(&self.pose, &self.q))
    }
    fn parameters(&self) -> Block {
        Block::of(&self.model.parameters())
    }
    fn regressor(&self, qd_r: &[f64], qdd_r: &[f64]) -> Option<Block> {
        let shape = self.q.shape();
        let a = A::Joints::from_values(shape, qd_r)?;
        let b = A::Joints::from_values(shape, qdd_r)?;
        Some(Block::of(
            &self.model.regressor(&self.pose, &self.q, &self.qd, &a, &b),
        ))
    }
    fn joints(&self) -> usize {
        self.q.shape().0
    }
}

/// What your controller sees at one instant (docs/model.md §§6 and 13). Vectors are 1-D float64
/// arrays, matrices 2-D; SI units.
#[pyclass(module = "impedance_lab._core", frozen)]
pub struct Observation {
    t: f64,
    decay: f64,
    phi: [f64; 2],
    blocks: [Block; 14],
    pose: Vec<(&'static str, Block)>,
    model: Box<dyn Model>,
}

const NAMES: [&str; 14] = [
    "q", "qd", "x", "x_dot", "xd", "xd_dot", "xd_ddot", "xt", "xt_dot", "xt_ddot", "fe", "J",
    "Jdot", "_",
];

impl Observation {
    fn of<A: Arm>(o: &impedance_core::control::Observation<'_, A>) -> Observation {
        Observation {
            t: o.t,
            decay: o.decay,
            phi: o.phi,
            blocks: [
                Block::of(&o.q),
                Block::of(&o.qd),
                Block::of(&o.x),
                Block::of(&o.x_dot),
                Block::of(&o.xd),
                Block::of(&o.xd_dot),
                Block::of(&o.xd_ddot),
                Block::of(&o.xt),
                Block::of(&o.xt_dot),
                Block::of(&o.xt_ddot),
                Block::of(&o.fe),
                Block::of(&o.j),
                Block::of(&o.jdot),
                Block {
                    shape: (0, 1),
                    values: Vec::new(),
                },
            ],
            pose: A::pose_arrays(&o.pose)
                .into_iter()
                .map(|(name, shape, values)| (name, Block { shape, values }))
                .collect(),
            model: Box::new(Snapshot::<A> {
                model: o.model.clone(),
                pose: o.pose.clone(),
                q: o.q.clone(),
                qd: o.qd.clone(),
            }),
        }
    }

    fn block<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        self.blocks[i].to_numpy(py)
    }
}

#[pymethods]
impl Observation {
    /// Time t, s.
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }
    /// exp(-beta t), the decay of the boundary layers of (39) and u_r.
    #[getter]
    fn decay(&self) -> f64 {
        self.decay
    }
    /// The adaptive estimate phi^ of (57) (constant for your law).
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        PyArray1::from_slice(py, &self.phi).into_any()
    }
    /// Joint angles q (measured), rad.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 0)
    }
    /// Joint velocities qd (measured), rad/s.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 1)
    }
    /// End-effector position X, m (a URDF arm's: the tool's 3 translational axes, world frame).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 2)
    }
    /// End-effector velocity X_dot = J qd, m/s.
    #[getter]
    fn x_dot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 3)
    }
    /// Desired Xd, m.
    #[getter]
    fn xd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 4)
    }
    /// Desired velocity Xd_dot, m/s.
    #[getter]
    fn xd_dot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 5)
    }
    /// Desired acceleration Xd_ddot, m/s^2.
    #[getter]
    fn xd_ddot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 6)
    }
    /// Modified desired X~d = Xd - y of (15), m.
    #[getter]
    fn xt<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 7)
    }
    /// X~d_dot, m/s.
    #[getter]
    fn xt_dot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 8)
    }
    /// X~d_ddot, m/s^2.
    #[getter]
    fn xt_ddot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 9)
    }
    /// The environment force Fe as measured, N.
    #[getter]
    fn fe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 10)
    }
    /// The Jacobian J: 2 x 2 for the planar arm; 6 x n for a URDF arm (linear rows, then
    /// angular, world frame).
    #[getter(J)]
    fn jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 11)
    }
    /// Jdot along qd, of J's shape.
    #[getter(Jdot)]
    fn jacobian_dot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.block(py, 12)
    }
    /// The estimated inertia M^(q), kg m^2 (computed when read).
    #[getter(M_hat)]
    fn m_hat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.model.mass().to_numpy(py)
    }
    /// The estimated Coriolis matrix C^(q, qd), Christoffel form (computed when read).
    #[getter(C_hat)]
    fn c_hat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.model.coriolis().to_numpy(py)
    }
    /// The estimated gravity torque G^(q), N m (computed when read).
    #[getter(G_hat)]
    fn g_hat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.model.gravity().to_numpy(py)
    }
    /// The estimated parameters p^ of Property 3 ((59) for the planar arm).
    #[getter]
    fn p_hat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.model.parameters().to_numpy(py)
    }
    /// The regressor W(q, qd, qd_r, qdd_r) of Property 3 (Christoffel form):
    /// W @ p_hat == M_hat @ qdd_r + C_hat @ qd_r + G_hat.
    #[allow(non_snake_case)]
    fn W<'py>(
        &self,
        py: Python<'py>,
        qd_r: Vec<f64>,
        qdd_r: Vec<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.model.joints();
        match self.model.regressor(&qd_r, &qdd_r) {
            Some(b) => b.to_numpy(py),
            None => Err(PyValueError::new_err(format!(
                "W(qd_r, qdd_r): both need {n} numbers, got {} and {}",
                qd_r.len(),
                qdd_r.len()
            ))),
        }
    }
    /// The arm's pose data, a dict of arrays: for a URDF arm `R` and `R_d` (the tool's rotation
    /// and the desired one, 3 x 3, world frame), `omega` (the tool's angular velocity, rad/s),
    /// `e_o` and `e_o_dot` (the orientation error sin(theta) k of docs/model.md §18.6 and its
    /// exact derivative) and `task_rows` (the rows of J that make the task); empty for the
    /// planar arm.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, b) in &self.pose {
            d.set_item(*name, b.to_numpy(py)?)?;
        }
        Ok(d)
    }
    /// The names of the fields.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        let mut v: Vec<&str> = vec!["t", "decay", "phi"];
        v.extend(NAMES[..13].iter());
        v.extend(["M_hat", "C_hat", "G_hat", "p_hat", "pose"]);
        v
    }
    fn __repr__(&self) -> String {
        let q = &self.blocks[0].values;
        format!("Observation(t={}, q={:?}, ...)", self.t, q)
    }
}

/// A Python callable as a control law. It keeps the exception of a failed call, so that the
/// error raised to the caller chains it.
pub struct PyLaw {
    f: Py<PyAny>,
    error: Mutex<Option<PyErr>>,
}

impl PyLaw {
    pub fn new(_py: Python<'_>, f: Py<PyAny>) -> PyLaw {
        PyLaw {
            f,
            error: Mutex::new(None),
        }
    }

    /// The Python exception of the last failed call, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    fn keep(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            *slot = Some(e);
        }
    }
}

/// The torque from what the callable returned: an array-like of n numbers, or a dict with
/// `"tau"` (and optionally `"s_q"`, `"v"`, `"eta"` to record).
fn command_of<A: Arm>(out: &Bound<'_, PyAny>, n: usize) -> Result<Command<A>, String> {
    let vector = |v: &Bound<'_, PyAny>, what: &str| -> Result<A::Joints, String> {
        let values: Vec<f64> = if let Ok(a) = v.extract::<PyReadonlyArrayDyn<'_, f64>>() {
            let shape = a.shape().to_vec();
            if shape != [n] {
                return Err(format!(
                    "{what} has shape {shape:?}; expected {n} joint torques, shape [{n}]"
                ));
            }
            a.as_array().iter().copied().collect()
        } else {
            v.extract::<Vec<f64>>().map_err(|_| {
                let t = v
                    .get_type()
                    .name()
                    .map(|s| s.to_string())
                    .unwrap_or_default();
                format!("{what} is a {t}; expected {n} numbers (a numpy array or a list)")
            })?
        };
        if values.len() != n {
            return Err(format!(
                "{what} has {} numbers; expected {n} joint torques",
                values.len()
            ));
        }
        if let Some(bad) = values.iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "{what} holds {bad}, not a finite torque: {values:?}"
            ));
        }
        A::Joints::from_values((n, 1), &values)
            .ok_or_else(|| format!("{what}: this arm has no {n}-joint vector"))
    };
    if let Ok(d) = out.cast::<PyDict>() {
        let tau = d
            .get_item("tau")
            .map_err(|e| e.to_string())?
            .ok_or("the returned dict has no \"tau\"")?;
        let mut cmd = Command::torque(vector(&tau, "tau")?);
        if let Some(s) = d.get_item("s_q").map_err(|e| e.to_string())? {
            cmd.s_q = vector(&s, "s_q")?;
        }
        for (key, slot) in [("v", &mut cmd.v), ("eta", &mut cmd.eta)] {
            if let Some(x) = d.get_item(key).map_err(|e| e.to_string())? {
                *slot = x
                    .extract::<f64>()
                    .map_err(|_| format!("\"{key}\" is not a number"))?;
            }
        }
        return Ok(cmd);
    }
    Ok(Command::torque(vector(out, "the returned torque")?))
}

impl<A: Arm> Controller<A> for PyLaw {
    fn control(
        &self,
        obs: &impedance_core::control::Observation<'_, A>,
    ) -> Result<Command<A>, ControlError> {
        let n = obs.q.shape().0;
        Python::attach(|py| {
            let o = Py::new(py, Observation::of(obs)).map_err(|e| {
                let m = e.to_string();
                self.keep(e);
                ControlError::Failed(m)
            })?;
            let out = match self.f.call1(py, (o,)) {
                Ok(v) => v,
                Err(e) => {
                    let m = format!("it raised {}", describe(py, &e));
                    self.keep(e);
                    return Err(ControlError::Failed(m));
                }
            };
            command_of::<A>(out.bind(py), n).map_err(ControlError::Failed)
        })
    }
}

/// `TypeName: message` of a Python exception.
fn describe(py: Python<'_>, e: &PyErr) -> String {
    let name = e
        .get_type(py)
        .name()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "Exception".into());
    format!("{name}: {}", e.value(py))
}
