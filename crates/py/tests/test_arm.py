"""URDF arms in Python (docs/model.md §18) against the CLI, byte for byte: the Panda's presets, a
URDF given as a path or as text, parameters as a dict, metrics, sweeps, the Stepper, errors."""

import json
import pathlib

import numpy as np
import pytest

import impedance_lab as il

ROOT = pathlib.Path(__file__).resolve().parents[3]
PAPER_ARM = ROOT / "crates" / "core" / "robots" / "paper" / "paper_arm.urdf"
UR5 = ROOT / "crates" / "core" / "robots" / "ur5" / "ur5_robot.urdf"


def test_panda_free_is_the_cli_csv_byte_for_byte(cli):
    run = il.simulate("panda-free")
    assert run.to_csv() == cli("run", "-s", "panda-free", "--csv", "-")
    assert len(run) == 5001
    cols = run.columns
    assert list(cols)[:9] == ["t", "q1", "q2", "q3", "q4", "q5", "q6", "q7", "qd1"]
    assert len(cols) == 1 + 4 * 7 + 21 + 2
    assert all(a.dtype == np.float64 and a.shape == (5001,) for a in cols.values())
    last = run.to_csv().splitlines()[-1].split(",")
    assert [float(x) for x in last] == [cols[k][-1] for k in cols]


@pytest.mark.parametrize("scenario", ["panda-table", "panda-adaptive"])
def test_the_other_presets_terms_and_metrics_are_the_clis(cli, scenario):
    p = {"scenario": scenario, "sim": {"duration": 1.0}}
    run = il.simulate(p, terms=True)
    args = ("run", "-s", scenario, "--set", "sim.duration=1.0")
    assert run.to_csv() == cli(*args, "--csv", "-", "--terms")
    assert run.to_csv(terms=False) == cli(*args, "--csv", "-")
    cols = run.columns
    tau = sum(cols[f"{t}1"] for t in ("tm", "tf", "tg", "u", "ur"))
    # Joint 1's effort limit (87 N m) is not reached: tau is the sum of the five terms.
    assert np.allclose(tau, cols["tau1"], rtol=0, atol=1e-9)
    assert run.metrics == json.loads(cli(*args, "--metrics", "-"))
    assert run.params["scenario"] == scenario


def test_arm_params_as_a_dict_are_the_clis_sets(cli):
    want = cli("run", "-s", "panda-free", "--set", "controller.gamma=20", "--set",
               "impedance.stiffness=[300,200,100]", "--set", "plant.payload_mass=2.5",
               "--set", "sim.duration=0.4", "--csv", "-")
    p = {"scenario": "panda-free", "controller": {"gamma": 20},
         "impedance": {"stiffness": [300, 200, 100]}, "plant": {"payload_mass": 2.5},
         "sim": {"duration": 0.4}}
    assert il.simulate(p).to_csv() == want
    full = il.params("panda-free")
    assert full["robot"]["model"] == "panda" and len(full["robot"]["q0"]) == 7
    full["controller"]["gamma"] = np.float64(20.0)
    full["impedance"]["stiffness"] = np.array([300.0, 200.0, 100.0])
    full["plant"]["payload_mass"] = 2.5
    full["sim"]["duration"] = 0.4
    assert il.simulate(full).to_csv() == want
    # The default payload changes the run: the comparison can fail.
    p["plant"]["payload_mass"] = 1.0
    assert il.simulate(p).to_csv() != want


def test_a_urdf_as_a_path_or_as_text_is_the_clis(cli):
    sets = {"robot": {"q0": [0.5, 1.2], "task": "planar"}, "sim": {"duration": 0.3}}
    want = cli("run", "--urdf", str(PAPER_ARM), "--set", "robot.q0=[0.5,1.2]", "--set",
               "robot.task=planar", "--set", "sim.duration=0.3", "--csv", "-")
    by_path = il.simulate(sets, urdf=PAPER_ARM)
    assert by_path.to_csv() == want
    assert il.simulate(sets, urdf=str(PAPER_ARM)).to_csv() == want
    assert il.simulate(sets, urdf=PAPER_ARM.read_text()).to_csv() == want
    assert list(by_path.columns)[:5] == ["t", "q1", "q2", "qd1", "qd2"]
    assert by_path.params["robot"]["model"] == str(PAPER_ARM)
    # The UR5's file: six joints, its own pose task.
    sets = {"robot": {"q0": [0.2, -1.0, 1.5, -0.5, 1.2, 0.3]}, "sim": {"duration": 0.3}}
    run = il.simulate(sets, urdf=UR5)
    assert run.to_csv() == cli("run", "--urdf", str(UR5), "--set",
                               "robot.q0=[0.2,-1.0,1.5,-0.5,1.2,0.3]", "--set", "sim.duration=0.3",
                               "--csv", "-")
    assert "q6" in run.columns and "q7" not in run.columns


def test_a_sweep_of_an_arm_is_the_clis(cli):
    base = {"scenario": "panda-free", "sim": {"duration": 0.2}}
    grid = il.sweep(base, grid={"controller.gamma": (10, 40, 3), "impedance.stiffness[2]": "50:150:2"})
    want = cli("sweep", "-s", "panda-free", "--set", "sim.duration=0.2", "--grid",
               "controller.gamma=10:40:3", "--grid", "impedance.stiffness[2]=50:150:2")
    assert grid.to_csv() == want
    assert len(grid) == 6 and grid.header[:3] == ["index", "controller.gamma", "impedance.stiffness[2]"]
    assert "torque_peak_nm_7" in grid.header
    assert all(r["error"] is None for r in grid.rows)
    # Monte Carlo on the table, in two shards merged back.
    mc = dict(base, scenario="panda-table")
    samples = {"plant.payload_mass": ("uniform", 0.0, 3.0), "controller.gamma": "uniform:-5:40"}
    want = cli("sweep", "-s", "panda-table", "--set", "sim.duration=0.2", "--runs", "4", "--seed", "7",
               "--sample", "plant.payload_mass=uniform:0:3", "--sample", "controller.gamma=uniform:-5:40")
    shards = [il.sweep(mc, samples=samples, runs=4, seed=7, shard=(i, 2), threads=1) for i in (1, 0)]
    assert il.merge(shards).to_csv() == want
    rows = il.sweep(mc, samples=samples, runs=4, seed=7).rows
    # A negative gamma is out of range: that run is a row with its error, naming the field.
    bad = [r for r in rows if r["controller.gamma"] < 0]
    assert bad and all("controller.gamma" in r["error"] for r in bad)
    with pytest.raises(ValueError, match="controller.nope"):
        il.sweep(base, grid={"controller.nope": "1:2:2"})


def test_an_arm_stepper_runs_as_simulate_and_changes_params_live():
    p = {"scenario": "panda-free", "sim": {"duration": 0.2}}
    s = il.Stepper(p)
    assert s.advance(200) == 200
    whole = il.simulate(p).to_csv().splitlines()
    assert s.samples().to_csv().splitlines() == whole[:-1]
    st = s.state
    assert st["q"].shape == (7,) and st["y"].shape == (3,) and st["t"] == pytest.approx(0.2)
    # A live change keeps the state and acts at once.
    before = s.state["q"].copy()
    s.set_params({"controller": {"gamma": 10.0}, "plant": {"payload_mass": 3.0}})
    assert np.array_equal(s.state["q"], before)
    assert s.params["plant"]["payload_mass"] == 3.0
    s.advance(100, external_force=(0.0, 0.0, -5.0))
    t2 = il.Stepper(p)
    t2.advance(300)
    assert not np.array_equal(s.state["q"], t2.state["q"])
    with pytest.raises(ValueError, match="robot.q0"):
        s.set_params({"robot": {"q0": [0.0] * 7}})
    with pytest.raises(ValueError, match="controller.gamma"):
        s.set_params({"controller": {"gamma": -1.0}})
    with pytest.raises(ValueError, match="fx, fy, fz"):
        s.advance(1, external_force=(1.0, 2.0))
    s.advance(1, external_force={"anchor": (0.3, 0.0, 0.5), "stiffness": 100.0})


def test_arm_errors_are_value_errors_naming_the_field():
    with pytest.raises(ValueError, match="controller.gamma"):
        il.simulate({"scenario": "panda-free", "controller": {"gamma": -1}})
    with pytest.raises(ValueError, match="controller.nope"):
        il.simulate({"scenario": "panda-free", "controller": {"nope": 1}})
    with pytest.raises(ValueError):
        il.simulate({}, urdf="<robot name='broken'><link name='a'/>")
    with pytest.raises(ValueError, match="cannot read"):
        il.simulate({}, urdf="/nonexistent/arm.urdf")
    with pytest.raises(ValueError, match="robot.task"):
        il.simulate({"sim": {"duration": 0.1}}, urdf=PAPER_ARM)
    with pytest.raises(il.SimulationError, match="singular"):
        il.simulate({"robot": {"task": "planar"}, "sim": {"duration": 0.1}}, urdf=PAPER_ARM)


def test_an_arm_stepper_spring_pulls_the_tool_towards_its_anchor():
    # docs/model.md §14: the hand's spring adds k (X - A) to Fe, the force the tool exerts, so
    # the tool yields towards the anchor A in series with Kd: against the unpulled loop it moves
    # k / (k + Kd) of the way to A (500 / 600 with the hand's 500 N/m and panda-free's 100 N/m),
    # not away from it, as a reversed sign gives. Checked along x, the pull's direction.
    p = {"scenario": "panda-free", "sim": {"duration": 2.0}}
    pulled, free = il.Stepper(p), il.Stepper(p)
    pulled.advance(100)
    free.advance(100)

    def tool(s):
        c = s.samples().columns
        return np.array([c["x1"][-1], c["x2"][-1], c["x3"][-1]])

    anchor = tool(pulled) + np.array([0.05, 0.0, 0.0])
    spring = {"anchor": tuple(anchor), "stiffness": 500.0, "damping": 0.0}
    for _ in range(10):  # 0.5 s, the anchor held still
        pulled.advance(50, external_force=spring)
        free.advance(50)
    moved = tool(pulled)[0] - tool(free)[0]
    series = 500.0 / 600.0 * (anchor[0] - tool(free)[0])
    assert series > 0.03, series
    assert abs(moved / series - 1.0) < 0.03, (moved, series)
