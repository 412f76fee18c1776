#!/usr/bin/env python3
"""The remote API's speed, side by side in one run (BENCHMARKS.md, issue 19).

    cargo build --release
    python benches/remote_api.py            # needs tests/python/requirements.txt

The same Python client (CoppeliaSim's `coppeliasim-zmqremoteapi-client`)
measures, against

1. a plain pyzmq REQ/REP echo server in its own process, answering every
   CBOR request with a CBOR reply of one number: the floor, Python on both
   ends;
2. `safecell serve scenarios/test1.toml`: a `sim.getJointPosition` round
   trip; the control cycle of a client (`sim.step`, 6 x getJointPosition,
   6 x setJointTargetVelocity, `sim.checkDistance`) per simulated second at
   the scenario's 1 ms step; and the same cycle in one batched call
   (`safecell.stepWith`).

Each figure is the median over blocks of calls; the blocks alternate
between the servers, so that the machine's noise falls on both alike.
"""

import pathlib
import re
import statistics
import subprocess
import sys
import time

from coppeliasim_zmqremoteapi_client import RemoteAPIClient

ROOT = pathlib.Path(__file__).resolve().parents[1]
ECHO = r"""
import sys, zmq, cbor2
ctx = zmq.Context(); s = ctx.socket(zmq.REP); port = s.bind_to_random_port("tcp://127.0.0.1")
print(port, flush=True)
reply = cbor2.dumps({"ret": [0.0]})
while True:
    req = cbor2.loads(s.recv())
    if req.get("func") == "quit":
        s.send(reply); break
    s.send(reply)
"""


def start_safecell():
    p = subprocess.Popen([str(ROOT / "target/release/safecell"), "serve", "scenarios/test1.toml", "--port", "0",
                          "-q", "--out", "/tmp/safecell-remote-bench"], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    port = int(re.search(r":(\d+)\s*$", p.stdout.readline()).group(1))
    return p, port


def block(f, n):
    t = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - t) / n


def main():
    echo = subprocess.Popen([sys.executable, "-c", ECHO], stdout=subprocess.PIPE, text=True)
    echo_client = RemoteAPIClient(port=int(echo.stdout.readline()))
    server, port = start_safecell()
    client = RemoteAPIClient(port=port)
    sim = client.require("sim")
    safecell = client.require("safecell")
    joints = safecell.getInfo()["jointHandles"]
    robot, coworker = sim.getObject("robot"), sim.getObject("coworker")
    sim.setStepping(True)
    sim.startSimulation()

    def cycle():
        for j in joints:
            sim.getJointPosition(j)
        for j in joints:
            sim.setJointTargetVelocity(j, 0.0)
        sim.checkDistance(robot, coworker, 0)
        sim.step()

    zeros = [0.0] * len(joints)
    echo_t, get_t, cycle_t, batched_t = [], [], [], []
    for _ in range(3):  # warm-up
        block(lambda: echo_client.call("sim.getJointPosition", [joints[0]]), 200)
        block(lambda: sim.getJointPosition(joints[0]), 200)
    for _ in range(15):
        echo_t.append(block(lambda: echo_client.call("sim.getJointPosition", [joints[0]]), 300))
        get_t.append(block(lambda: sim.getJointPosition(joints[0]), 300))
        cycle_t.append(block(cycle, 30))
        batched_t.append(block(lambda: safecell.stepWith(zeros), 100))
    sim.stopSimulation()
    sim.quitSimulator()
    server.wait(timeout=30)
    echo_client.call("quit", [])
    echo.wait(timeout=30)

    dt = 0.001
    med = statistics.median
    print("median of 15 blocks, alternating servers, Python client on both")
    print(f"pyzmq echo round trip (CBOR in, CBOR out)     {med(echo_t) * 1e6:8.1f} us")
    print(f"safecell serve, sim.getJointPosition          {med(get_t) * 1e6:8.1f} us")
    print(f"control cycle (14 calls) per simulated second {med(cycle_t) / dt:8.2f} s  ({med(cycle_t) * 1e3:.2f} ms a cycle)")
    print(f"batched cycle (safecell.stepWith) per sim. s  {med(batched_t) / dt:8.2f} s  ({med(batched_t) * 1e6:.0f} us a cycle)")


if __name__ == "__main__":
    main()
