#!/usr/bin/env python3
"""The Python module's speed, side by side in one run (BENCHMARKS.md, issue 20).

    pip install ./python gymnasium mujoco
    python benches/python_module.py

All on Test 1 (the FANUC holding its pose while the co-worker walks into
d0, 1 ms steps), in one process:

* the Rust step itself: `Cell.run` (the built-in controller, no Python
  between steps);
* `Cell.step()` (the built-in controller) and `Cell.step(qdot)` (joint
  velocities from NumPy) called from Python, one step per call;
* `CellBatch.step(qdot)` for n = 1, 8 and 64 cells on the two cores;
* the Gymnasium environment (`SafeCellEnv`, one control step per env step);
* for scale, MuJoCo's `mj_step` on a 6-DOF arm (mujoco from PyPI).

Each figure is the median of 7 blocks; the blocks of the different
measurements alternate, so that the machine's noise falls on all alike.
"""

import os
import statistics
import time

import numpy as np

import safecell

os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

ARM = """
<mujoco model="arm6">
  <option timestep="0.001"/>
  <worldbody>
    <geom type="plane" size="2 2 0.1"/>
    <body pos="0 0 0.4">
      <joint name="j1" type="hinge" axis="0 0 1" range="-3 3"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.08"/>
      <body pos="0 0 0.3">
        <joint name="j2" type="hinge" axis="0 1 0" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0.6 0 0" size="0.07"/>
        <body pos="0.6 0 0">
          <joint name="j3" type="hinge" axis="0 1 0" range="-2 2"/>
          <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.06"/>
          <body pos="0.5 0 0">
            <joint name="j4" type="hinge" axis="1 0 0" range="-3 3"/>
            <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.05"/>
            <body pos="0.1 0 0">
              <joint name="j5" type="hinge" axis="0 1 0" range="-2 2"/>
              <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.05"/>
              <body pos="0.1 0 0">
                <joint name="j6" type="hinge" axis="1 0 0" range="-3 3"/>
                <geom type="box" size="0.04 0.04 0.04"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <velocity joint="j1" kv="50"/><velocity joint="j2" kv="50"/><velocity joint="j3" kv="50"/>
    <velocity joint="j4" kv="50"/><velocity joint="j5" kv="50"/><velocity joint="j6" kv="50"/>
  </actuator>
</mujoco>
"""


def rate(f, calls):
    """Steps per second of `calls` calls of `f`, which returns its steps."""
    t = time.perf_counter()
    steps = 0
    for _ in range(calls):
        steps += f()
    return steps / (time.perf_counter() - t)


def main():
    cell = safecell.Cell.from_scenario("scenarios/test1.toml")
    qdot = np.zeros(6)
    m = {
        "Rust step (Cell.run, no Python between steps)": (lambda: (cell.run(1.0), 1000)[1], 4),
        "Cell.step() from Python (built-in controller)": (lambda: (cell.step(), 1)[1], 10000),
        "Cell.step(qdot) from Python": (lambda: (cell.step(qdot), 1)[1], 10000),
    }
    batches = []
    for n in (1, 8, 64):
        b = safecell.CellBatch("scenarios/test1.toml", n)
        batches.append(b)
        q = np.zeros((n, b.dof))
        # About 20 000 cell steps (20 simulated seconds) a block.
        m[f"CellBatch.step(qdot), n = {n}"] = (lambda b=b, q=q, n=n: (b.step(q), n)[1], 20000 // n)
    from safecell.gym import SafeCellEnv

    env = SafeCellEnv("test1", frame_skip=1)
    env.reset(seed=0)
    action = np.zeros(6, dtype=np.float32)

    def env_step():
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
        return 1

    m["SafeCellEnv.step (one control step)"] = (env_step, 5000)
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string(ARM)
        data = mujoco.MjData(model)
        m["MuJoCo mj_step, 6-DOF arm (for scale)"] = (lambda: (mujoco.mj_step(model, data), 1)[1], 10000)
    except ImportError:
        print("(mujoco is not installed: pip install mujoco)")
    results = {k: [] for k in m}
    for block in range(8):
        # Every block from the start of Test 1, so that each measures the
        # same stretch of the co-worker's walk.
        cell.reset()
        for b in batches:
            b.reset()
        for name, (f, calls) in m.items():
            r = rate(f, calls)
            if block > 0:  # the first block warms up
                results[name].append(r)
    print("median of 7 blocks, measurements interleaved")
    for name, rs in results.items():
        steps = statistics.median(rs)
        print(f"{name:48s} {steps:12,.0f} steps/s  ({1e6 / steps:6.2f} us a step)")


if __name__ == "__main__":
    main()
