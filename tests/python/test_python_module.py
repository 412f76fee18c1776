"""The in-process module (`pip install ./python`): cells, batches and the
Gymnasium environments, tested as their users run them."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, run_safecell

if os.environ.get("SAFECELL_PYTHON_REQUIRED"):  # .ci/run: a module that did not install fails here
    import gymnasium
    import safecell
else:
    safecell = pytest.importorskip("safecell", reason="the module is not installed: pip install ./python")
    gymnasium = pytest.importorskip("gymnasium")


@pytest.fixture(autouse=True)
def repository_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def test_check_env_passes_on_both_environments():
    from gymnasium.utils.env_checker import check_env

    for env_id in ("safecell/PickPlace-v0", "safecell/Hold-v0"):
        env = gymnasium.make(env_id, render_mode="rgb_array")
        check_env(env.unwrapped)
        env.close()


def readme_python_blocks():
    """The ```python blocks of the README's "safecell from Python" section."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## safecell from Python", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_the_readmes_python_runs_as_written(tmp_path):
    blocks = readme_python_blocks()
    assert len(blocks) == 2, "the plot of Test 1 and the check_env proof"
    pytest.importorskip("matplotlib")
    plot = tmp_path / "d_min.png"
    for code in blocks:
        # Run from the repository root, as a reader would, but write the plot here.
        code = code.replace('"out/d_min.png"', repr(str(plot)))
        done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                              env=dict(os.environ, MPLBACKEND="Agg"), timeout=300)
        assert done.returncode == 0, done.stderr
    assert plot.stat().st_size > 10_000
    # The README's claim, min(d) = 0.738 m, checked against the cell.
    cell = safecell.Cell.from_scenario("scenarios/test1.toml")
    d = [cell.step() for _ in range(cell.duration_steps)]
    assert round(min(d), 3) == 0.738


def test_run_gives_the_summary_of_safecell_run_to_the_bit(tmp_path):
    cell = safecell.Cell.from_scenario("scenarios/test1.toml")
    cell.run(60)
    mine = cell.summary()
    out = run_safecell("run", "scenarios/test1.toml", "--no-render", "--no-plots", "-q", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    theirs = json.loads((tmp_path / "summary.json").read_text())
    for summary in (mine, theirs):
        summary.pop("wall_time_s")
    assert mine == theirs


def dls(j, v, damping):
    return j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(j.shape[0]), v)


def test_the_papers_controller_in_numpy_through_step_qdot_matches_the_rust_one():
    """eq. 1-8 with DLS, saturation and anti-windup, as
    src/control/potential_field.rs has them, position only (kp_rot = 0),
    commanding the joints through step(qdot): Test 1's minimum distance
    within 1 mm of safecell's own controller on the same scenario."""
    setting = {"controller.kp_rot": 0}
    rust = safecell.Cell.from_scenario("scenarios/test1.toml", set=setting)
    rust.run(60)
    cell = safecell.Cell.from_scenario("scenarios/test1.toml", set=setting)
    kp, ki, damping, k_rep, d0, f_max, i_lim, v_max = 1.5, 0.3, 0.1, 0.8, 1.0, 2.0, 0.2, 1.0
    dt = cell.dt
    goal = cell.state["tcp"].copy()
    integral = np.zeros(3)
    for _ in range(cell.duration_steps):
        s = cell.state
        e = s["tcp"] - goal
        v_att = -kp * e - ki * integral
        speed = np.linalg.norm(v_att)
        saturated = speed > v_max
        if saturated:
            v_att *= v_max / speed
        qd = dls(cell.jacobian()[:3], v_att, damping)
        d = s["d_min"]
        f_rep = 0.0
        if d < d0:
            f_rep = f_max if d <= 0 else min(k_rep * (d0 / d - 1.0), f_max)
            qd = qd + dls(cell.point_jacobian(s["link"], s["p_r"]), f_rep * s["direction"], damping)
        if f_rep == 0.0 and not saturated:
            integral = np.clip(integral + e * dt, -i_lim, i_lim)
        cell.step(qd)
    ours, theirs = cell.summary()["min_distance_m"], rust.summary()["min_distance_m"]
    assert abs(ours - theirs) < 1e-3, (ours, theirs)
    assert 0.70 <= ours <= 0.80


def test_a_batch_steps_each_cell_as_a_cell_alone():
    seeds = [3, 11, 42]
    batch = safecell.CellBatch("scenarios/test3.toml", 3, seeds=seeds, threads=2)
    cells = [safecell.Cell.from_scenario("scenarios/test3.toml") for _ in seeds]
    for c, s in zip(cells, seeds):
        c.reset(s)
    rng = np.random.default_rng(0)
    for k in range(3000):
        qdot = None if k < 1500 else np.ascontiguousarray(rng.uniform(-0.2, 0.2, (3, batch.dof)))
        batch.step(qdot)
        for i, c in enumerate(cells):
            c.step(None if qdot is None else qdot[i].copy())
    assert np.array_equal(batch.q(), np.stack([c.state["q"] for c in cells]))
    assert np.array_equal(batch.observe(), np.stack([c.observe() for c in cells]))
    # The co-workers differ from cell to cell.
    positions = [tuple(c.state["coworker_position"]) for c in cells]
    assert len(set(positions)) == 3


def test_the_vector_environment_steps_and_resets_its_cells():
    from safecell.gym import SafeCellVectorEnv

    env = SafeCellVectorEnv(4, scenario="test1", frame_skip=5)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (4, env.single_observation_space.shape[0])
    again, _ = SafeCellVectorEnv(4, scenario="test1", frame_skip=5).reset(seed=1)
    assert np.array_equal(obs, again)
    for _ in range(20):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        assert obs.shape[0] == reward.shape[0] == terminated.shape[0] == truncated.shape[0] == 4
        assert np.all(np.isfinite(reward))


def test_bad_input_is_explained():
    cell = safecell.Cell.from_scenario("scenarios/test1.toml")
    with pytest.raises(TypeError, match=r"qdot must be a float64 NumPy array of shape \(6,\).*not an array of int64"):
        cell.step(np.zeros(6, dtype=np.int64))
    with pytest.raises(TypeError, match=r"not a list"):
        cell.step([0.0] * 6)
    with pytest.raises(ValueError, match=r"qdot: the command has 3 joint velocities, the robot has 6 actuated joints"):
        cell.step(np.zeros(3))
    nan = np.zeros(6)
    nan[2] = np.nan
    with pytest.raises(ValueError, match=r"the command for joint \"joint_3\" is NaN: joint velocities must be finite"):
        cell.step(nan)
    assert cell.steps == 0, "nothing was stepped"
    with pytest.raises(ValueError, match=r"unknown camera \"drone\" \(known: iso, front, side, top\)"):
        cell.render("drone")
    with pytest.raises(safecell.ScenarioError, match=r"controller\.d0 = -1: must be > 0 \(set by the set argument\)") as e:
        safecell.Cell.from_scenario("scenarios/test1.toml", set={"controller.d0": -1})
    assert e.value.issues[0][0] == "controller.d0"
    assert isinstance(e.value, ValueError)
    with pytest.raises(safecell.ScenarioError, match=r"^set: controller\.\.d0=1: "):
        safecell.Cell.from_scenario("scenarios/test1.toml", set={"controller..d0": 1})
    with pytest.raises(safecell.ScenarioError, match=r"cannot read scenario"):
        safecell.Cell.from_scenario("scenarios/none.toml")
    with pytest.raises(ValueError, match=r"unknown link 'wrist'"):
        cell.point_jacobian("wrist", [0.0, 0.0, 0.0])

    from safecell.gym import SafeCellEnv

    env = SafeCellEnv("test1", frame_skip=1)
    with pytest.raises(RuntimeError, match=r"step\(\) after the episode ended"):
        env.step(env.action_space.sample())
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(6,\), not \(5,\)"):
        env.step(np.zeros(5, dtype=np.float32))
    with pytest.raises(TypeError, match=r"action must be a float array"):
        env.step(np.zeros(6, dtype=np.int32))
    with pytest.raises(ValueError, match=r"action must be finite"):
        env.step(np.full(6, np.nan, dtype=np.float32))
    # Ended by truncation, then stepped again.
    short = SafeCellEnv("test1", set={"sim.duration": 0.005}, frame_skip=10)
    short.reset(seed=0)
    assert short.step(np.zeros(6, dtype=np.float32))[3] is True
    with pytest.raises(RuntimeError, match=r"call reset\(\) first"):
        short.step(np.zeros(6, dtype=np.float32))


def test_render_draws_the_cell():
    cell = safecell.Cell.from_scenario("scenarios/test1.toml")
    cell.run(1.0)
    image = cell.render("iso", 320, 180)
    assert image.shape == (180, 320, 3) and image.dtype == np.uint8
    yellow = (image[..., 0] > 200) & (image[..., 1] > 150) & (image[..., 2] < 80)
    assert yellow.sum() > 200, "the robot is in the picture"


def test_a_cell_of_two_co_workers_reports_each():
    cell = safecell.Cell.from_scenario("scenarios/cobot_bench.toml")
    assert len(cell.joint_names) == 7
    for _ in range(9500):
        cell.step(None)
    s = cell.state
    assert s["coworker_positions"].shape == (2, 2)
    assert s["coworker_distances"].shape == (2,)
    assert s["d_min"] == min(s["coworker_distances"])
    nearest = int(np.argmin(s["coworker_distances"]))
    assert s["coworker"] == nearest == 1
    assert np.array_equal(s["coworker_position"], s["coworker_positions"][nearest])
    cell.run(50.5)
    summary = cell.summary()
    assert len(summary["coworkers"]) == 2 and summary["collision_steps"] == 0
