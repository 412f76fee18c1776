"""safecell on public arm descriptions it was not tuned for.

The URDFs and meshes come from PyPI's `example-robot-data` (installed by
tests/python/requirements.txt): the Franka Panda, the UR5, the xArm7, the
Unitree Z1 and a Kinova Jaco 2 (6 joints), each on a 0.75 m pedestal with
its home pose given as a TCP position and a co-worker walking up to it. Each
must load (mesh paths through `package://`), solve its home posture, and
keep every joint within its speed and acceleration limits while avoiding,
with no collision and its tool's acceleration below 10 m/s².
"""

import csv
import json
import os
import pathlib
import sysconfig

import pytest

from conftest import BINARY, run_safecell

ACCEL = 8.0  # rad/s^2: robot.max_joint_accel below
ARMS = [
    # (name, URDF under the package, tip link, joints)
    ("panda", "robots/panda_description/urdf/panda.urdf", "panda_hand_tcp", 7),
    ("ur5", "robots/ur_description/urdf/ur5_joint_limited_robot.urdf", "tool0", 6),
    ("xarm7", "robots/xarm_description/urdf/xarm7.urdf", None, 7),
    ("z1", "robots/z1_description/urdf/z1.urdf", None, 7),
    ("kinova", "robots/kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", 6),
]


def robot_data():
    """example-robot-data's share folder, or skip (fail when required)."""
    root = pathlib.Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data"
    if not (root / "robots").is_dir():
        message = f"example-robot-data is not installed (no {root}): pip install -r tests/python/requirements.txt"
        if os.environ.get("SAFECELL_PYTHON_REQUIRED") == "1":
            pytest.fail(message)
        pytest.skip(message)
    return root


def scenario(tmp_path, name, urdf, tip):
    root = robot_data()
    tip_line = f'tip_link = "{tip}"\n' if tip else ""
    text = f"""name = "{name}, a co-worker walking up to it"
[sim]
duration = 20.0
[robot]
model = "{root / urdf}"
{tip_line}package_paths = {{ example-robot-data = "{root}" }}
base = {{ position = [0.0, 0.0, 0.75] }}
pedestal = {{ radius = 0.12 }}
max_joint_accel = {ACCEL}
[controller]
d0 = 0.7
k_rep = 1.0
f_rep_max = 1.5
[human]
motion = "approach"
from = [2.5, 0.3]
to = [0.7, 0.1]
speed = 0.8
pause = 4.0
[task]
mode = "hold"
home_tcp = {{ position = [0.4, 0.0, 1.2] }}
"""
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name,urdf,tip,joints", ARMS, ids=[a[0] for a in ARMS])
def test_a_public_arm_avoids_within_its_limits(tmp_path, name, urdf, tip, joints):
    if not BINARY.exists():
        pytest.fail(f"{BINARY} does not exist: build it with `cargo build --release`")
    path = scenario(tmp_path, name, urdf, tip)
    check = run_safecell("check", str(path))
    assert check.returncode == 0, check.stderr
    assert f"with {joints} joints" in check.stdout
    assert "home posture solved from task.home_tcp" in check.stdout
    out = tmp_path / "out"
    run = run_safecell("run", str(path), "--no-render", "--out", str(out))
    assert run.returncode == 0, run.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["collision_steps"] == 0
    assert summary["min_distance_m"] > 0.02
    assert summary["max_tcp_accel_mps2"] < 10.0
    assert summary["max_joint_speed_ratio"] <= 1.0 + 1e-9
    with open(out / "trace.csv") as f:
        rows = list(csv.DictReader(f))
    previous = [0.0] * joints
    for row in rows:
        qd = [float(row[f"qd{i}"]) for i in range(1, joints + 1)]
        change = max(abs(a - b) for a, b in zip(qd, previous))
        assert change <= ACCEL * 0.001 * (1 + 1e-9), f"t = {row['t']}: a joint changed speed by {change} rad/s"
        previous = qd
    # The co-worker came within d0, so the arm avoided.
    assert summary["avoidance_time_s"] > 0.5


def test_an_arm_with_several_tools_asks_which(tmp_path):
    path = scenario(tmp_path, "panda", ARMS[0][1], None)
    check = run_safecell("check", str(path))
    assert check.returncode == 1
    assert 'has several leaf links ("panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"): choose the tool with robot.tip_link' in check.stderr
