"""Your own control law on a URDF arm (docs/model.md §18): the Panda's (47) written in numpy
from the observation matches the built-in law; a failing law names the time; estimate.urdf as
a file's path is the CLI's."""

import pathlib

import numpy as np
import pytest

import impedance_lab as il

ROOT = pathlib.Path(__file__).resolve().parents[3]
PANDA = ROOT / "crates" / "core" / "robots" / "panda" / "panda.urdf"


def student_47(params):
    """(47) on a redundant arm, from the observation alone (docs/model.md §18.7): the task's
    rows of J, the reference velocity through J+ with the null-space posture, W p^ from the
    regressor, the force map J^T Fe, gamma M^ S_q, u of (39) and u_r."""
    c = params["controller"]
    alpha, gamma, k_null = c["alpha"], c["gamma"], c["null_stiffness"]
    rho, eps, lam, eta = c["rho"], c["epsilon"], c["lambda"], c["eta"]
    q_rest = []

    def law(obs):
        if not q_rest:
            q_rest.append(obs.q.copy())  # the start: robot.q_rest defaults to it
        rows = obs.pose["task_rows"].astype(int)
        J, Jd = obs.J[rows], obs.Jdot[rows]
        lin = rows < 3
        e = np.where(lin, (obs.xt - obs.x)[np.minimum(rows, 2)], obs.pose["e_o"][rows % 3])
        e_dot = np.where(
            lin, (obs.xt_dot - obs.x_dot)[np.minimum(rows, 2)], obs.pose["e_o_dot"][rows % 3]
        )
        xt_dot = np.where(lin, obs.xt_dot[np.minimum(rows, 2)], 0.0)
        xt_ddot = np.where(lin, obs.xt_ddot[np.minimum(rows, 2)], 0.0)
        xp_dot = alpha * e + xt_dot
        xp_ddot = alpha * e_dot + xt_ddot
        z = -k_null * (obs.q - q_rest[0])
        zd = -k_null * obs.qd
        A = J @ J.T
        lam_ = np.linalg.solve(A, xp_dot - J @ z)
        qp_dot = J.T @ lam_ + z
        lam_dot = np.linalg.solve(
            A, xp_ddot - Jd @ z - J @ zd - Jd @ (J.T @ lam_) - J @ (Jd.T @ lam_)
        )
        qp_ddot = Jd.T @ lam_ + J.T @ lam_dot + zd
        s = qp_dot - obs.qd
        W = obs.W(qp_dot, qp_ddot)
        model = W @ obs.p_hat
        force = obs.J[:3].T @ obs.fe
        m_hat = obs.M_hat
        g_term = gamma * (m_hat @ s)
        sn = np.linalg.norm(s)
        wts = W.T @ s
        den = rho * np.linalg.norm(wts) + eps * sn * obs.decay
        u = W @ wts * (rho * rho / den) if sn > 0 and den > 0 else np.zeros_like(s)
        den_r = eta * sn + lam * obs.decay
        u_r = s * (eta * eta / den_r)
        return {"tau": model + force + g_term + u + u_r, "s_q": s, "v": 0.5 * s @ (m_hat @ s),
                "eta": eta}

    return law


@pytest.mark.parametrize("task", ["pose", "position"])
def test_the_students_47_on_the_panda_matches_the_builtin(task):
    p = il.params("panda-free")
    p["robot"]["task"] = task
    p["sim"]["duration"] = 0.3
    built = il.simulate(p).columns
    mine = il.simulate(p, controller=student_47(p)).columns
    worst = max(np.max(np.abs(mine[f"x{i}"] - built[f"x{i}"])) for i in (1, 2, 3))
    assert worst < 1e-9, f"the Python (47) is {worst:.3e} m from the built-in"
    # And the law really acts: its torques are the built-in's, not zero.
    assert np.max(np.abs(mine["tau4"])) > 1.0
    assert np.allclose(mine["tau4"], built["tau4"], rtol=0, atol=1e-6)
    assert np.allclose(mine["s1"], built["s1"], rtol=0, atol=1e-9)


def test_the_observation_of_a_urdf_arm_has_its_shapes():
    seen = {}

    def law(obs):
        if not seen:
            seen.update(q=obs.q, x=obs.x, fe=obs.fe, J=obs.J, Jdot=obs.Jdot, M=obs.M_hat,
                        C=obs.C_hat, G=obs.G_hat, p=obs.p_hat, pose=obs.pose,
                        W=obs.W(np.zeros(7), np.zeros(7)))
        return obs.G_hat

    run = il.simulate({"scenario": "panda-free", "sim": {"duration": 0.01}}, controller=law)
    assert seen["q"].shape == (7,) and seen["x"].shape == (3,) and seen["fe"].shape == (3,)
    assert seen["J"].shape == (6, 7) and seen["Jdot"].shape == (6, 7)
    assert seen["M"].shape == (7, 7) and np.allclose(seen["M"], seen["M"].T)
    assert np.all(np.linalg.eigvalsh(seen["M"]) > 0)
    assert seen["C"].shape == (7, 7) and seen["G"].shape == (7,)
    assert seen["p"].shape == (70,) and seen["W"].shape == (7, 70)
    # Property 3 at rest: W(q, 0, 0, 0) p^ = G^.
    assert np.allclose(seen["W"] @ seen["p"], seen["G"], rtol=0, atol=1e-9)
    assert seen["pose"]["R"].shape == (3, 3) and list(seen["pose"]["task_rows"]) == list(range(6))
    # At the start the tool is where the run records it.
    assert np.allclose(seen["x"], [run.columns[f"x{i}"][0] for i in (1, 2, 3)], atol=1e-15)
    # Gravity compensation alone, with an unknown 1 kg payload: the arm sags.
    assert run.columns["x3"][-1] < run.columns["x3"][0]


def test_a_failing_law_on_an_arm_names_the_time_and_the_problem():
    def raises(obs):
        if obs.t > 0.005:
            raise RuntimeError("the student gave up")
        return obs.G_hat

    with pytest.raises(il.ControllerError, match=r"t = 0\.00[56]") as e:
        il.simulate({"scenario": "panda-free", "sim": {"duration": 0.02}}, controller=raises)
    assert isinstance(e.value.__cause__, RuntimeError)
    with pytest.raises(il.ControllerError, match="expected 7"):
        il.simulate("panda-free", controller=lambda obs: np.zeros(2))
    # A Stepper checks its start with the law: a NaN torque stops it there, at t = 0.
    with pytest.raises(il.ControllerError, match=r"t = 0\.0000 s.*finite"):
        il.Stepper("panda-free", controller=lambda obs: [float("nan")] * 7)
    s = il.Stepper("panda-free", controller=lambda obs: obs.G_hat if obs.t < 0.003 else [1e400] * 7)
    with pytest.raises(il.ControllerError, match=r"t = 0\.00[34]"):
        s.advance(10)


def test_a_law_on_an_arm_stepper_is_simulates():
    p = {"scenario": "panda-free", "sim": {"duration": 0.05}}
    law = lambda obs: obs.G_hat + 5.0 * (obs.J[:3].T @ (obs.xd - obs.x))  # noqa: E731
    s = il.Stepper(p, controller=law)
    s.advance(50)
    whole = il.simulate(p, controller=law).to_csv().splitlines()
    assert s.samples().to_csv().splitlines() == whole[:-1]


def test_estimate_urdf_as_a_path_is_the_clis(cli, tmp_path):
    text = PANDA.read_text().replace('<mass value="0.735522"/>', '<mass value="1.5"/>')
    f = tmp_path / "heavier.urdf"
    f.write_text(text)
    p = {"scenario": "panda-free", "sim": {"duration": 0.2}, "estimate": {"urdf": str(f)}}
    run = il.simulate(p)
    want = cli("run", "-s", "panda-free", "--set", "sim.duration=0.2", "--set",
               f"estimate.urdf={f}", "--csv", "-")
    assert run.to_csv() == want
    assert run.to_csv() != il.simulate({"scenario": "panda-free", "sim": {"duration": 0.2}}).to_csv()
    assert run.params["estimate"]["urdf"] == str(f)
    # A pathlib.Path works, and a Stepper and a sweep read it too.
    p2 = dict(p, estimate={"urdf": f})
    assert il.simulate(p2).to_csv() == want
    s = il.Stepper(p)
    s.advance(200)
    assert s.samples().to_csv().splitlines() == want.splitlines()[:-1]
    sw = il.sweep(p, grid={"controller.gamma": "30:30:1"})
    assert len(sw) == 1 and not sw.rows[0].get("error")
    # A missing file is named.
    with pytest.raises(ValueError, match="estimate.urdf"):
        il.simulate(dict(p, estimate={"urdf": str(tmp_path / "missing.urdf")}))
    # A shipped name stays a name.
    assert il.simulate({"scenario": "panda-free", "sim": {"duration": 0.05},
                        "estimate": {"urdf": "panda"}}).to_csv()


def test_the_sampled_loop_of_an_arm_is_the_clis(cli):
    p = {"scenario": "panda-free", "sim": {"duration": 0.2}, "controller": {"rate_hz": 500},
         "sensor": {"position_noise": 1e-5, "seed": 4}}
    want = cli("run", "-s", "panda-free", "--set", "sim.duration=0.2", "--set",
               "controller.rate_hz=500", "--set", "sensor.position_noise=1e-5", "--set",
               "sensor.seed=4", "--csv", "-")
    assert il.simulate(p).to_csv() == want
    assert il.simulate(p).to_csv() != il.simulate(dict(p, sensor={"seed": 4})).to_csv()
    # A Python law runs at the ticks only: 500 Hz at dt = 1e-3 is a tick every 2 steps, 101 in
    # 0.2 s with the last sample's, and one more call when the loop checks its start.
    calls = []

    def law(obs):
        calls.append(obs.t)
        return obs.G_hat

    il.simulate(p, controller=law)
    assert len(calls) == 102
    assert calls[1:] == pytest.approx([0.002 * k for k in range(101)], abs=1e-12)
    with pytest.raises(ValueError, match="sensor.position_noise"):
        il.simulate({"scenario": "panda-free", "sensor": {"position_noise": 1e-5}})
