"""`safecell serve` through CoppeliaSim's own Python client."""

import csv
import json
import subprocess
import sys

import pytest

from conftest import ROOT, run_safecell


def test_the_papers_controller_in_python_reproduces_test_1(serve):
    """examples/paper_controller.py (eq. 1-8 and DLS in NumPy) against Test 1:
    the paper's minimum distance of 0.75 m (0.70-0.80) and no collision."""
    server = serve("scenarios/test1.toml")
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_controller.py"), "--port", str(server.port), "--batched"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert 0.70 <= seen["min_distance_m"] <= 0.80, result.stdout
    assert server.stop() == 0
    summary = json.loads((server.out / "summary.json").read_text())
    assert summary["collision_steps"] == 0
    # What the client saw is what the server recorded, every step.
    assert summary["min_distance_m"] == pytest.approx(seen["min_distance_m"], abs=1e-12)
    assert summary["steps"] == seen["steps"]


def test_the_unbatched_controller_talks_plain_sim(serve):
    """The same controller with sim.setJointTargetVelocity and sim.step."""
    server = serve("scenarios/test1.toml")
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_controller.py"), "--port", str(server.port), "--seconds", "1"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["steps"] == 1000


def read_trace(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_distances_and_poses_are_runs_own(serve, tmp_path):
    """With safecell's controller on, checkDistance(robot, coworker) is
    `run`'s d_min and the tool's position its tcp_x/y/z, step by step."""
    run = run_safecell("run", "scenarios/test1.toml", "--no-render", "--no-plots", "-q",
                       "--set", "sim.duration=4", "--out", str(tmp_path / "run"))
    assert run.returncode == 0, run.stderr
    rows = read_trace(tmp_path / "run" / "trace.csv")
    server = serve("scenarios/test1.toml", "--controller", "builtin", "--set", "sim.duration=4")
    sim = server.client().require("sim")
    robot, coworker = sim.getObject("robot"), sim.getObject("coworker")
    tcp = sim.getObject("/fanuc_m710ic50/tcp")
    sim.setStepping(True)
    sim.startSimulation()
    checked = 0
    for k in range(4000):
        if k % 250 == 0:
            row = rows[k]
            assert sim.getSimulationTime() == pytest.approx(float(row["t"]), abs=1e-9)
            result, data, handles = sim.checkDistance(robot, coworker, 0)
            assert result == 1
            assert data[6] == pytest.approx(float(row["d_min"]), abs=1e-9), k
            assert data[0:3] == pytest.approx([float(row[c]) for c in ("pr_x", "pr_y", "pr_z")], abs=1e-9)
            assert data[3:6] == pytest.approx([float(row[c]) for c in ("po_x", "po_y", "po_z")], abs=1e-9)
            assert sim.getObjectAlias(handles[1]) == row["part"]
            position = sim.getObjectPosition(tcp, sim.handle_world)
            assert position == pytest.approx([float(row[c]) for c in ("tcp_x", "tcp_y", "tcp_z")], abs=1e-9)
            checked += 1
        sim.step()
    sim.stopSimulation()
    assert checked == 16
    # The served run wrote the same trace as `run`.
    assert server.stop() == 0
    assert (server.out / "trace.csv").read_bytes() == (tmp_path / "run" / "trace.csv").read_bytes()


def test_bad_calls_get_coppeliasims_errors_and_the_server_goes_on(serve):
    server = serve("scenarios/test1.toml")
    client = server.client()
    sim = client.require("sim")
    with pytest.raises(Exception, match=r"Object does not exist\. \(in function 'sim\.getObject'\)"):
        sim.getObject("/nope")
    assert sim.getObject("/nope", {"noError": True}) == -1
    with pytest.raises(Exception, match=r"Object does not exist\. \(in function 'sim\.getJointPosition'\)"):
        sim.getJointPosition(999)
    with pytest.raises(Exception, match=r"argument #1 \(handle\) must be an integer, not a string"):
        sim.getJointPosition("joint_1")
    tcp = sim.getObject("/fanuc_m710ic50/tcp")
    with pytest.raises(Exception, match=r"Object is not a joint\."):
        sim.setJointTargetVelocity(tcp, 1.0)
    with pytest.raises(Exception, match=r"No such function: sim\.fly"):
        client.call("sim.fly", [])
    with pytest.raises(Exception, match=r"module 'simIK' not found"):
        client.require("simIK")
    j1 = sim.getObject("/fanuc_m710ic50/joint_1")
    with pytest.raises(Exception, match=r"must be finite"):
        sim.setJointTargetVelocity(j1, float("nan"))
    # Still serving.
    assert sim.getSimulationState() == sim.simulation_stopped
    assert server.stop() == 0


def test_observing_clients_cannot_command(serve):
    server = serve("scenarios/test1.toml", "--controller", "builtin")
    sim = server.client().require("sim")
    j1 = sim.getObject("/fanuc_m710ic50/joint_1")
    with pytest.raises(Exception, match=r"joint commands are refused"):
        sim.setJointTargetVelocity(j1, 0.1)
    assert server.stop() == 0


def test_without_stepping_the_cell_runs_in_real_time(serve):
    import time

    server = serve("scenarios/test1.toml")
    sim = server.client().require("sim")
    sim.startSimulation()
    assert sim.getSimulationState() == sim.simulation_advancing_running
    start = time.perf_counter()
    time.sleep(0.5)
    t = sim.getSimulationTime()
    wall = time.perf_counter() - start
    # About as far as the wall clock went (the server catches up at most
    # 0.25 s at a time, and never runs ahead).
    assert 0.3 <= t <= wall + 0.05, (t, wall)
    sim.pauseSimulation()
    paused = sim.getSimulationTime()
    time.sleep(0.2)
    assert sim.getSimulationTime() == paused
    assert sim.getSimulationState() == sim.simulation_paused
    sim.stopSimulation()
    assert sim.getSimulationTime() == 0.0
    assert server.stop() == 0
    rows = (server.out / "trace.csv").read_text().count("\n") - 1
    assert rows == round(paused / 0.001)
