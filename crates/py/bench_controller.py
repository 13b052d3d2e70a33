"""The cost of a Python controller per evaluation: `python crates/py/bench_controller.py`.

Runs paper-1 for 5 s at sim.dt = 1e-3 (20,001 evaluations: four RK4 stages per step and the final
instant) with three laws, best of three each, and the built-in controller for comparison."""

import time

import numpy as np

import impedance_lab as il


def constant(o):
    return np.zeros(2)


def small(o):
    return o.G_hat + o.J.T @ (100.0 * (o.xd - o.x))


def forty_seven(c):
    a, g, rho, eps, lam, eta = (c[k] for k in ("alpha", "gamma", "rho", "epsilon", "lambda", "eta"))

    def law(o):
        j_inv = np.linalg.inv(o.J)
        qp_dot = j_inv @ (a * (o.xt - o.x) + o.xt_dot)
        qp_ddot = j_inv @ (a * (o.xt_dot - o.x_dot) + o.xt_ddot - o.Jdot @ qp_dot)
        s = qp_dot - o.qd
        w = o.W(qp_dot, qp_ddot)
        wts = w.T @ s
        u = rho**2 * (w @ wts) / (rho * np.linalg.norm(wts) + eps * np.linalg.norm(s) * o.decay)
        u_r = eta**2 * s / (eta * np.linalg.norm(s) + lam * o.decay)
        return w @ o.p_hat + o.J.T @ o.fe + g * (o.M_hat @ s) + u + u_r

    return law


def best(f, n=3):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


p = il.params("paper-1")
p["sim"]["dt"] = 1e-3
calls = 4 * 5000 + 1
builtin = best(lambda: il.simulate(p))
print(f"built-in (47): {builtin * 1e3:.1f} ms for the 5 s run")
for name, law in [("constant", constant), ("small numpy law", small), ("(47) in numpy", forty_seven(p["controller"]))]:
    t = best(lambda: il.simulate(p, controller=law))
    print(f"{name}: {t:.3f} s for the 5 s run, {(t - builtin) / calls * 1e6:.2f} us per evaluation")

# The Panda (docs/model.md §18), 1 s of panda-free at its dt = 1e-3 (4,002 calls: four stages per
# step, the final instant and the start's check): a law that returns G^, and the numpy (47) with
# J+ and the null-space posture of crates/py/tests/test_arm_controller.py.
import pathlib  # noqa: E402
import sys  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "tests"))
from test_arm_controller import student_47  # noqa: E402

a = il.params("panda-free")
a["sim"]["duration"] = 1.0
calls = 4 * 1000 + 2
builtin = best(lambda: il.simulate(a))
print(f"Panda, built-in (47): {builtin * 1e3:.1f} ms for the 1 s run")
for name, law in [("G_hat", lambda o: o.G_hat), ("(47) in numpy", student_47(a))]:
    t = best(lambda: il.simulate(a, controller=law))
    print(f"Panda, {name}: {t:.3f} s for the 1 s run, {t / calls * 1e6:.1f} us per evaluation (all of it)")
