#!/usr/bin/env python3
"""The paper's collision-avoidance controller, in Python with NumPy, driving
safecell over CoppeliaSim's ZeroMQ remote API -- as Safeea & Neto drove V-REP
from MATLAB.

    safecell serve scenarios/test1.toml            # in one terminal
    python examples/paper_controller.py            # in another

The controller is eq. 1-8 of the paper, position only:

    e       = p_tcp - p_goal                          (goal: the resting TCP)
    v_att   = -Kp e - Ki * integral(e dt)             (saturated at max_tcp_speed)
    qd_att  = J^T (J J^T + lambda^2 I)^-1 v_att       (DLS on the tool's 3xn Jacobian)
    f_rep   = k_rep (d0 / d_min - 1)  if d_min < d0   (saturated at f_rep_max)
    v_rep   = f_rep S                                 (S: unit, from the co-worker to the robot)
    qd_rep  = DLS(J_Pr, v_rep)                        (the 3xn Jacobian of P_r)
    qd      = qd_att + qd_rep

with the gains of scenarios/test1.toml. It uses the unchanged PyPI client
(pip install coppeliasim-zmqremoteapi-client numpy): `sim` for the
simulation and the joints, and safecell's own module for what CoppeliaSim
would need a script for (the closest points and the Jacobians, as
`safecell run` computes them). With --batched each control cycle is one
round trip (safecell.stepWith) instead of eight.

It prints the minimum distance it saw and the run's summary file; the paper
reports 0.75 m and no collision for Test 1.
"""

import argparse
import json
import sys
import time

import numpy as np
from coppeliasim_zmqremoteapi_client import RemoteAPIClient


def dls(jacobian, v, damping):
    """Damped least squares: J^T (J J^T + lambda^2 I)^-1 v."""
    j = np.asarray(jacobian)
    return j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(j.shape[0]), v)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--host", default="localhost")
    p.add_argument("--port", type=int, default=23000)
    p.add_argument("--seconds", type=float, default=None, help="simulated time [default: the scenario's]")
    p.add_argument("--batched", action="store_true", help="one round trip per control cycle (safecell.stepWith)")
    p.add_argument("--kp", type=float, default=1.5)
    p.add_argument("--ki", type=float, default=0.3)
    p.add_argument("--damping", type=float, default=0.1)
    p.add_argument("--k-rep", type=float, default=0.8)
    p.add_argument("--d0", type=float, default=1.0)
    p.add_argument("--f-rep-max", type=float, default=2.0)
    p.add_argument("--integral-limit", type=float, default=0.2)
    p.add_argument("--max-tcp-speed", type=float, default=1.0)
    args = p.parse_args()

    client = RemoteAPIClient(host=args.host, port=args.port)
    sim = client.require("sim")
    safecell = client.require("safecell")
    info = safecell.getInfo()
    joints = info["jointHandles"]
    dt = sim.getSimulationTimeStep()

    sim.setStepping(True)
    sim.startSimulation()
    state = safecell.getState()
    goal = np.array(state["tcp"])  # hold the resting pose
    integral = np.zeros(3)
    d_min = float("inf")
    seconds = args.seconds if args.seconds is not None else 60.0
    steps = int(round(seconds / dt))
    start = time.perf_counter()
    for _ in range(steps):
        tcp = np.array(state["tcp"])
        closest = state["closest"]
        d = closest["distance"]
        d_min = min(d_min, d)
        # Attraction (eq. 1-3).
        e = tcp - goal
        v_att = -args.kp * e - args.ki * integral
        speed = np.linalg.norm(v_att)
        saturated = speed > args.max_tcp_speed
        if saturated:
            v_att *= args.max_tcp_speed / speed
        qd = dls(np.array(state["toolJacobian"])[:3], v_att, args.damping)
        # Repulsion at P_r (eq. 4-7), summed (eq. 8).
        f_rep = 0.0
        if d < args.d0:
            f_rep = args.f_rep_max if d <= 0 else min(args.k_rep * (args.d0 / d - 1.0), args.f_rep_max)
            v_rep = f_rep * np.array(closest["direction"])
            qd = qd + dls(state["pointJacobian"], v_rep, args.damping)
        # Anti-windup: integrate only while nothing else acts.
        if f_rep == 0.0 and not saturated:
            integral = np.clip(integral + e * dt, -args.integral_limit, args.integral_limit)
        if args.batched:
            state = safecell.stepWith(qd.tolist())
        else:
            for handle, v in zip(joints, qd):
                sim.setJointTargetVelocity(handle, float(v))
            sim.step()
            state = safecell.getState()
    wall = time.perf_counter() - start
    sim.stopSimulation()
    print(f"minimum robot-co-worker distance {d_min:.3f} m over {seconds:g} s "
          f"({steps} steps in {wall:.1f} s, {wall / seconds:.2f} s per simulated second)")
    print(json.dumps({"min_distance_m": d_min, "steps": steps, "wall_s": wall}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
