"""Impedance Lab in Python: the robust (47) and adaptive-robust (57) impedance controllers of
"Design and Stability Analysis of a Robust Impedance Control System for a Robot Manipulator",
simulated by the same Rust core as the ``impedance-lab`` CLI and the web page, so the numbers
are the same bits.

>>> import impedance_lab as il
>>> run = il.simulate("paper-3")
>>> run.columns["fe1"][-1]                     # the contact force at t = 5 s, N
>>> run.to_csv() == open("paper-3.csv").read()  # what `impedance-lab run --csv` wrote

Your own control law runs against the same plant, sensors, wall, push and metrics::

    def my_law(obs):                  # obs: impedance_lab.Observation
        return obs.G_hat + obs.J.T @ (100.0 * (obs.xd - obs.x))
    run = il.simulate("paper-1", controller=my_law)

Units are SI throughout. The model document is docs/model.md; this package is documented in
docs/python.md.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _core
from ._core import ControllerError, Observation, SimulationError

__all__ = [
    "simulate",
    "params",
    "param_specs",
    "sweep",
    "merge",
    "Run",
    "SweepResult",
    "Stepper",
    "Observation",
    "SimulationError",
    "ControllerError",
    "SCENARIOS",
    "ARM_SCENARIOS",
]

#: The paper's four simulations (docs/model.md §8).
SCENARIOS = ("paper-1", "paper-2", "paper-3", "paper-4")

#: The URDF arms' presets (docs/model.md §18): the Panda free, on a table, adaptive.
ARM_SCENARIOS = tuple(_core.ARM_SCENARIOS)

#: The arms shipped with the core (``robot.model`` and ``estimate.urdf`` name them).
SHIPPED_ARMS = tuple(_core.SHIPPED_ARMS)

ParamsLike = Union[str, Mapping[str, Any], None]
UrdfLike = Union[str, "os.PathLike[str]", None]


def _urdf(urdf: UrdfLike) -> Tuple[Optional[str], Optional[str]]:
    """``(name, text)`` of a URDF given as a path or as its text (text holds a ``<robot``)."""
    if urdf is None:
        return None, None
    if isinstance(urdf, os.PathLike) or (isinstance(urdf, str) and "<robot" not in urdf):
        path = os.fspath(urdf)
        try:
            with open(path, encoding="utf-8") as f:
                return path, f.read()
        except OSError as e:
            raise ValueError(f"urdf: cannot read {path}: {e.strerror}") from None
    if isinstance(urdf, str):
        return "urdf", urdf
    raise TypeError(f"urdf is a path or a URDF's text, not {type(urdf).__name__}")


def _estimate(p: ParamsLike) -> Tuple[ParamsLike, Optional[str]]:
    """``(params, text)``: a URDF arm's ``estimate.urdf`` given as a file's path (a string that
    is not a shipped arm's name, or an ``os.PathLike``) is read here, as ``impedance-lab run``
    reads it, and its text goes to the core beside the parameters (which keep the path)."""
    if not isinstance(p, Mapping):
        return p, None
    est = p.get("estimate")
    if not isinstance(est, Mapping):
        return p, None
    path = est.get("urdf")
    if path is None or (isinstance(path, str) and path in SHIPPED_ARMS):
        return p, None
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(
            f"estimate.urdf: a shipped arm ({', '.join(SHIPPED_ARMS)}) or a URDF file's path, "
            f"not {type(path).__name__}"
        )
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ValueError(
            f"estimate.urdf = `{path}`: not a shipped arm ({', '.join(SHIPPED_ARMS)}) and "
            f"cannot be read: {e.strerror}"
        ) from None
    out = dict(p)
    out["estimate"] = dict(est, urdf=path)
    return out, text


def _is_arm(p: ParamsLike, urdf: UrdfLike) -> bool:
    """Whether ``p`` (with ``urdf``) is a URDF arm's run: a file, or an arm's preset."""
    if urdf is not None:
        return True
    if isinstance(p, str):
        return p in ARM_SCENARIOS
    if isinstance(p, Mapping):
        return p.get("scenario") in ARM_SCENARIOS
    return False


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as plain Python numbers and lists, for JSON."""
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, numbers.Integral) and not isinstance(v, bool):
        return int(v)
    if isinstance(v, numbers.Real) and not isinstance(v, bool):
        return float(v)
    raise TypeError(f"{type(v).__name__} is not a parameter value (numbers, lists, strings, bools)")


def _check_finite(v: Any, path: str) -> None:
    """A NaN or an infinity named by its dotted path, as the core names it (JSON has none)."""
    if isinstance(v, Mapping):
        for k, x in v.items():
            _check_finite(x, f"{path}.{k}" if path else str(k))
    elif isinstance(v, (list, tuple)) or hasattr(v, "tolist"):
        items = v.tolist() if hasattr(v, "tolist") else v
        if isinstance(items, list):
            for i, x in enumerate(items):
                _check_finite(x, f"{path}[{i}]")
        else:
            _check_finite(items, path)
    elif isinstance(v, numbers.Real) and not isinstance(v, bool) and not math.isfinite(v):
        raise ValueError(f"`{path}` = {v} is not a finite number")


def _to_json(p: ParamsLike) -> str:
    if p is None:
        return "{}"
    if isinstance(p, str):
        return json.dumps({"scenario": p})
    if isinstance(p, Mapping):
        _check_finite(p, "")
        try:
            return json.dumps(p, default=_plain, allow_nan=False)
        except TypeError as e:
            raise ValueError(f"parameters: {e}") from None
    raise TypeError(
        f"parameters are a scenario name or a dict nested as docs/model.md §11, not {type(p).__name__}"
    )


class Run:
    """One finished run (what :func:`simulate` returns).

    ``columns`` holds the recorded samples under the CSV's column names (``t``, ``q1``, ...,
    ``eta``, and with ``terms=True`` the terms of the run's law: ``tm1`` ... ``ur2`` for (47) and
    (57), ``tm1 tm2 tk1 tk2 tn1 tn2`` for the classical controller), each a float64 numpy array;
    ``metrics`` is the dict of docs/model.md §12 (the CLI's ``--metrics``); ``to_csv()`` is
    byte for byte ``impedance-lab run --csv``.
    """

    __slots__ = ("_run", "_columns", "_metrics")

    def __init__(self, run: "_core.Run") -> None:
        self._run = run
        self._columns: Optional[Dict[str, Any]] = None
        self._metrics: Optional[Dict[str, Any]] = None

    @property
    def columns(self) -> Dict[str, Any]:
        """The recorded columns: name -> float64 array, in CSV order."""
        if self._columns is None:
            self._columns = self._run.columns()
        return self._columns

    @property
    def metrics(self) -> Dict[str, Any]:
        """The metrics of the run (docs/model.md §§12, 15, 16); ``None`` where undefined."""
        if self._metrics is None:
            self._metrics = json.loads(self._run.metrics_json())
        return self._metrics

    @property
    def params(self) -> Dict[str, Any]:
        """Every parameter the run used, nested as docs/model.md §11."""
        return json.loads(self._run.params_json())

    @property
    def terms(self) -> bool:
        """Whether the five terms of (47) are among the columns."""
        return self._run.terms

    def to_csv(self, terms: Optional[bool] = None) -> str:
        """The CSV text of ``impedance-lab run --csv`` (``--terms`` when ``terms``; by default
        as the run was made), byte for byte."""
        return self._run.to_csv(terms)

    def to_pandas(self):
        """The columns as a pandas DataFrame (needs pandas, which is never required)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Run.to_pandas() needs pandas: pip install pandas") from None
        return pd.DataFrame(self.columns)

    def __len__(self) -> int:
        return len(self._run)

    def __repr__(self) -> str:
        p = self.params
        return f"<Run {p['scenario']} ({p['controller']['kind']}), {len(self)} samples>"


def simulate(
    params: ParamsLike = "paper-1",
    *,
    controller: Optional[Callable[[Observation], Any]] = None,
    terms: bool = False,
    urdf: UrdfLike = None,
) -> Run:
    """Runs one simulation and returns its :class:`Run`.

    ``params`` is a scenario name (``"paper-1"`` ... ``"paper-4"``) or a dict nested as
    docs/model.md §11: its ``scenario`` selects the preset and every other field overrides it,
    e.g. ``{"scenario": "paper-3", "controller": {"gamma": 40}}``. Unknown names and values out
    of range raise ``ValueError`` with the CLI's message, naming the field.

    ``controller``, when given, replaces the built-in law: ``controller(obs)`` is called at
    every RK4 stage (every tick in the sampled loop) with an :class:`Observation` and returns
    the joint torques (an array of 2 numbers for the planar arm), or a dict with ``"tau"`` and
    optionally ``"s_q"``, ``"v"``, ``"eta"`` to record. Everything else (plant, sensors,
    sampled loop, wall, push, torque limit, recording, metrics) is the core's. If it raises or
    returns the wrong shape, :class:`ControllerError` names the time and the problem (the
    original exception is its ``__cause__``). A Python law costs a few microseconds per call:
    docs/python.md has the figures.

    ``terms=True`` adds the five terms of (47) to the columns and the CSV.

    URDF arms (docs/model.md §18): ``simulate("panda-free")`` (or ``"panda-table"``,
    ``"panda-adaptive"``), or ``simulate({...}, urdf="arm.urdf")`` with a URDF file's path or its
    text. Their parameters nest as :func:`params` ``("panda-free")`` shows (``robot``,
    ``plant``, ``estimate``, ``impedance``, ``controller``, ``wall``, ``push``, ``trajectory``,
    ``sim``); with a URDF the arm starts from its own defaults (zeros, its own task) and the
    scenario, when not an arm's, is ``panda-free``, as ``impedance-lab run --urdf`` does. The
    columns are those of ``impedance-lab run --scenario panda-... --csv`` (n joints, 3 task
    axes); the metrics are the arm's. ``estimate.urdf`` names a shipped arm
    (:data:`SHIPPED_ARMS`) or a URDF file's path, whose masses the controller believes
    (docs/model.md §18.5).

    A Python ``controller`` runs a URDF arm too, with the same :class:`Observation`: ``q``,
    ``qd`` and the returned torque have n entries; ``x``, ``x_dot``, ``xd``, ``xt`` and their
    derivatives and ``fe`` are the tool's three translational axes (world frame); ``J`` and
    ``Jdot`` are the whole 6 x n Jacobian (linear rows, then angular); ``M_hat``, ``C_hat``
    (Christoffel), ``G_hat`` and ``W(qd_r, qdd_r)`` (n x 10n) are the estimate's; ``pose``
    holds the rotations, the orientation error and the task's rows. The torque is clamped to
    ``controller.torque_limit`` (the URDF's effort limits by default) as the built-in law's is.
    """
    if _is_arm(params, urdf):
        name, text = _urdf(urdf)
        params, est = _estimate(params)
        return Run(_core.simulate_arm(_to_json(params), name, text, terms, controller, est))
    return Run(_core.simulate(_to_json(params), controller, terms))


def params(scenario: str = "paper-1") -> Dict[str, Any]:
    """The full nested parameters of a scenario (docs/model.md §11; a URDF arm's preset,
    ``"panda-free"`` ..., nests as §18), to edit and pass to :func:`simulate`."""
    if scenario in ARM_SCENARIOS:
        return json.loads(_core.arm_params(scenario))
    return json.loads(_core.params(scenario))


def param_specs() -> List[Dict[str, Any]]:
    """Every parameter: ``path``, ``kind`` (``"number"`` or ``"choice"``), and for numbers
    ``symbol``, ``unit``, ``min``, ``max``, ``min_exclusive``, ``integer``, ``pair``,
    ``nullable``; for choices ``values``; with ``default`` (paper-1's) and ``description``."""
    return json.loads(_core.param_specs())


def _num(x: Any) -> str:
    if isinstance(x, str):
        return x
    return repr(float(x)) if not isinstance(x, numbers.Integral) else str(int(x))


def _axis(path: str, spec: Any) -> str:
    """``path=START:STOP:COUNT`` from ``"0:1:5"``, ``(0, 1, 5)`` or ``("log", 1, 100, 3)``."""
    if isinstance(spec, str):
        return f"{path}={spec}"
    parts = list(spec)
    if parts and parts[0] == "log":
        return f"{path}=log:" + ":".join(_num(x) for x in parts[1:])
    return f"{path}=" + ":".join(_num(x) for x in parts)


def _draw(path: str, spec: Any) -> str:
    """``path=uniform:LO:HI`` from ``"uniform:0:1"`` or ``("uniform", 0, 1)``."""
    if isinstance(spec, str):
        return f"{path}={spec}"
    parts = list(spec)
    return f"{path}={parts[0]}:" + ":".join(_num(x) for x in parts[1:])


def _specs(given: Any, one: Callable[[str, Any], str]) -> List[str]:
    if given is None:
        return []
    if isinstance(given, Mapping):
        return [one(str(k), v) for k, v in given.items()]
    if isinstance(given, str):
        return [given]
    return [str(g) for g in given]


class SweepResult:
    """The rows of a sweep (what :func:`sweep` and :func:`merge` return): the CSV of
    ``impedance-lab sweep`` byte for byte (:meth:`to_csv`), its columns as numpy arrays, and its
    rows as dicts. Picklable, so Dask workers can return it."""

    __slots__ = ("_csv", "_parsed")

    def __init__(self, csv: str) -> None:
        self._csv = csv
        self._parsed: Optional[Tuple[List[str], List[List[str]]]] = None

    def __getstate__(self):
        return self._csv

    def __setstate__(self, csv):
        self._csv = csv
        self._parsed = None

    def _table(self) -> Tuple[List[str], List[List[str]]]:
        if self._parsed is None:
            import csv as _csv
            import io

            rows = list(_csv.reader(io.StringIO(self._csv)))
            self._parsed = (rows[0], rows[1:]) if rows else ([], [])
        return self._parsed

    def to_csv(self) -> str:
        """The CSV text: a header, then one row per run in run order."""
        return self._csv

    @property
    def header(self) -> List[str]:
        """The column names: ``index``, the varied paths, the metrics, ``error``."""
        return list(self._table()[0])

    @property
    def rows(self) -> List[Dict[str, Any]]:
        """One dict per run: numbers as floats (``index`` an int), an empty field as ``None``,
        ``error`` the message of a failed run or ``None``."""
        header, rows = self._table()
        out = []
        for r in rows:
            d: Dict[str, Any] = {}
            for k, v in zip(header, r):
                if k == "error":
                    d[k] = v or None
                elif k == "index":
                    d[k] = int(v)
                else:
                    d[k] = float(v) if v != "" else None
            out.append(d)
        return out

    @property
    def columns(self) -> Dict[str, Any]:
        """Each column as a numpy array: float64 with NaN for empty fields; ``index`` as int64;
        ``error`` as a list of str (empty when the run succeeded)."""
        import numpy as np

        header, rows = self._table()
        cols: Dict[str, Any] = {}
        for j, k in enumerate(header):
            vals = [r[j] for r in rows]
            if k == "error":
                cols[k] = vals
            elif k == "index":
                cols[k] = np.array([int(v) for v in vals], dtype=np.int64)
            else:
                cols[k] = np.array([float(v) if v != "" else np.nan for v in vals])
        return cols

    def to_pandas(self):
        """The rows as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("SweepResult.to_pandas() needs pandas: pip install pandas") from None
        return pd.DataFrame(self.columns)

    def __len__(self) -> int:
        return len(self._table()[1])

    def __repr__(self) -> str:
        return f"<SweepResult {len(self)} runs, columns {self.header[:3]}...>"


def sweep(
    base: ParamsLike = "paper-1",
    *,
    grid: Union[Mapping[str, Any], Sequence[str], None] = None,
    samples: Union[Mapping[str, Any], Sequence[str], None] = None,
    runs: Optional[int] = None,
    seed: int = 1,
    shard: Optional[Tuple[int, int]] = None,
    threads: Optional[int] = None,
    urdf: UrdfLike = None,
) -> SweepResult:
    """Runs a grid or a Monte Carlo sweep of ``base`` (docs/model.md §17) and returns its rows,
    those of ``impedance-lab sweep`` byte for byte.

    ``grid={"controller.alpha": ("log", 10, 1000, 5), "controller.gamma": "50:150:3"}`` varies
    every combination, the last axis fastest (a pair path without an index, such as
    ``impedance.stiffness``, sets both elements). ``samples={"plant.m2":
    ("uniform", 0.5, 1.2)}`` with ``runs=N`` and ``seed`` is Monte Carlo (run k draws from
    SplitMix64 seeded with seed + k). ``shard=(i, n)`` runs the runs with index mod n == i;
    :func:`merge` joins the shards. The runs go on ``threads`` rayon threads (default: every
    core) with the GIL released. Bad specs raise ``ValueError`` naming the spec; a run that
    fails is a row with its error, never the end of the sweep.

    A URDF arm's base (``"panda-free"``, or a dict with ``urdf=``) sweeps the arm's parameters
    (``controller.gamma``, ``impedance.stiffness[2]``, ``plant.payload_mass``, ...): the rows
    are those of ``impedance-lab sweep --scenario panda-...``, with the arm's metrics.
    """
    if _is_arm(base, urdf):
        name, text = _urdf(urdf)
        base, est = _estimate(base)
        return SweepResult(
            _core.sweep_arm(
                _to_json(base),
                name,
                text,
                _specs(grid, _axis),
                _specs(samples, _draw),
                runs,
                seed,
                tuple(shard) if shard is not None else None,
                threads,
                est,
            )
        )
    return SweepResult(
        _core.sweep(
            _to_json(base),
            _specs(grid, _axis),
            _specs(samples, _draw),
            runs,
            seed,
            tuple(shard) if shard is not None else None,
            threads,
        )
    )


def merge(shards: Iterable[Union[SweepResult, str]]) -> SweepResult:
    """Merges the shards of one sweep (in any order; :class:`SweepResult` or CSV text) into the
    unsharded result, byte for byte; raises ``ValueError`` naming a shard that is missing,
    doubled or from another sweep."""
    texts = [s.to_csv() if isinstance(s, SweepResult) else str(s) for s in shards]
    return SweepResult(_core.merge(texts))


def _deep_merge(base: Dict[str, Any], over: Mapping[str, Any]) -> Dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = v
    return out


class Stepper:
    """The closed loop as a running object, for real-time or step-by-step use.

    >>> s = Stepper("paper-1")
    >>> s.advance(1000, external_force=(2.0, 0.0))   # 0.1 s with a 2 N push; samples recorded
    >>> s.state["q"], s.time
    >>> s.set_params({"impedance": {"stiffness": [300, 300]}})   # the state carries on
    >>> s.samples().columns["x1"]

    ``controller`` is a Python law as in :func:`simulate`, for the planar arm and URDF arms.

    A URDF arm (``Stepper("panda-free")``, or ``urdf=`` as in :func:`simulate`) runs the same
    way: ``external_force`` is ``(fx, fy, fz)`` or a spring with a 3-D ``anchor``; the state's
    ``q`` and ``qd`` have n entries, ``y`` and ``ydot`` three; ``set_params`` changes the gains,
    the impedance, the wall, the push and the plant (friction, payload), and refuses a change of
    the arm, its start, the estimate, the trajectory or the step by name.
    """

    __slots__ = ("_s",)

    def __init__(
        self, params: ParamsLike = "paper-1", *, controller=None, urdf: UrdfLike = None
    ) -> None:
        if _is_arm(params, urdf):
            name, text = _urdf(urdf)
            params, est = _estimate(params)
            self._s = _core.ArmStepper(_to_json(params), name, text, controller, est)
        else:
            self._s = _core.Stepper(_to_json(params), controller)

    def advance(self, steps: int, external_force: Any = None) -> int:
        """Takes ``steps`` RK4 steps and returns the number of samples they recorded.

        ``external_force``: ``None``; a constant ``(fx, fy)`` in N on the end effector (it adds
        to Fe: the sensor measures it); or a spring ``{"anchor": (x, y), "stiffness": k,
        "damping": b}`` pulling the end effector towards ``anchor``.
        """
        return self._s.advance(int(steps), external_force)

    @property
    def state(self) -> Dict[str, Any]:
        """The state now: ``t`` and the arrays ``q``, ``qd``, ``y``, ``ydot``, ``phi``."""
        return self._s.state

    @property
    def time(self) -> float:
        """The time now, s."""
        return self._s.time

    @property
    def params(self) -> Dict[str, Any]:
        """The parameters in use."""
        return json.loads(self._s.params_json())

    def set_params(self, changes: Mapping[str, Any]) -> None:
        """Changes parameters of the running loop (nested as docs/model.md §11, merged into the
        current ones): gains, impedance, wall, ... take effect at once; the state and the time
        carry on. Bad values raise ``ValueError`` naming the field and change nothing."""
        merged = _deep_merge(self.params, changes)
        self._s.set_params(_to_json(merged))

    def samples(self, terms: bool = False) -> Run:
        """The samples recorded so far, as a :class:`Run`."""
        return Run(self._s.samples(terms))

    def __repr__(self) -> str:
        return f"<Stepper t={self.time:.4f} s>"
