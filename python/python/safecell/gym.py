"""Gymnasium environments on safecell's cells.

``SafeCellEnv`` (registered as ``safecell/PickPlace-v0`` on Test 3's
pick-and-place cell and ``safecell/Hold-v0`` on Test 1's hold task) and
``SafeCellVectorEnv``, n of them stepped together on a :class:`CellBatch`.

**Action**: one value per joint in [-1, 1] (clipped), times the joint's
speed limit: the joint velocities (rad/s or m/s) commanded for the next
``frame_skip`` control steps. safecell's drive lag and joint limits
(position, speed, acceleration) apply after it, as after any controller.

**Observation** (float64, ``2n + 8``): q (n, rad), q̇ (n, rad/s), the TCP's
error to the task's goal (3, m, world frame), the vector from the robot's
closest point P_r to the co-worker's P_o (3, m), d_min (m) and the ISO/TS
15066 separation margin d_min − S_p (m).

**Reward**, per environment step, with every weight a parameter::

    r = - w_error   * |e|                 # e: TCP error to the task's goal (m)
        - w_ssm     * max(0, -margin)     # how far inside S_p the co-worker is (m)
        - w_contact * contact             # 1 when the robot touches the co-worker
        + w_cycle   * new_cycles          # pick-and-place cycles completed this step

``terminated``: contact (d_min ≤ 0 at any control step of the environment
step). ``truncated``: the scenario's ``sim.duration`` reached.
"""

from __future__ import annotations

import pathlib

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._safecell import Cell, CellBatch, builtin_scenario

#: The reward's weights; override any of them with ``weights={...}``.
DEFAULT_WEIGHTS = {"error": 1.0, "ssm": 10.0, "contact": 100.0, "cycle": 10.0}


def _scenario(scenario):
    """(path, text) of a bundled scenario name or a scenario file."""
    if scenario in ("test1", "test2", "test3"):
        return f"scenarios/{scenario}.toml (built in)", builtin_scenario(scenario)
    path = pathlib.Path(scenario)
    if not path.is_file():
        raise ValueError(f"{scenario}: no such scenario file (or bundled scenario: test1, test2, test3)")
    return str(path), None


def _weights(weights):
    w = dict(DEFAULT_WEIGHTS)
    for k, v in (weights or {}).items():
        if k not in w:
            raise ValueError(f"weights: unknown term {k!r} (terms: {', '.join(w)})")
        w[k] = float(v)
    return w


def _action(action, n):
    a = np.asarray(action)
    if a.dtype.kind != "f":
        raise TypeError(f"action must be a float array of shape ({n},) with values in [-1, 1], not {a.dtype} {a.shape}")
    if a.shape != (n,):
        raise ValueError(f"action must have shape ({n},), not {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, not {a.tolist()}")
    return np.clip(a.astype(np.float64), -1.0, 1.0)


class SafeCellEnv(gym.Env):
    """One safecell cell as a Gymnasium environment (see the module)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, scenario="test3", set=None, frame_skip=10, weights=None, render_mode=None,
                 camera="iso", width=640, height=360):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        if int(frame_skip) < 1:
            raise ValueError(f"frame_skip must be at least 1, not {frame_skip}")
        path, text = _scenario(scenario)
        self.cell = Cell.from_toml(text, set=set, name=path) if text else Cell.from_scenario(path, set=set)
        self.frame_skip = int(frame_skip)
        self.weights = _weights(weights)
        self.render_mode = render_mode
        self.camera, self.width, self.height = camera, width, height
        self.n = len(self.cell.joint_names)
        self._limits = self.cell.velocity_limits
        self.action_space = spaces.Box(-1.0, 1.0, (self.n,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (2 * self.n + 8,), np.float64)
        self.metadata = dict(self.metadata, render_fps=max(1, round(1.0 / (self.cell.dt * self.frame_skip))))
        self._done = True
        self._cycles = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # The co-worker's random walk: from the seed given, else drawn from
        # the environment's own generator (seeded by the first seed).
        walk = seed if seed is not None else int(self.np_random.integers(0, 2**63))
        self.cell.reset(walk)
        self._done = False
        self._cycles = 0
        obs = self.cell.observe()
        return obs, self._info(obs)

    def step(self, action):
        if self._done:
            raise RuntimeError("step() after the episode ended (terminated or truncated): call reset() first")
        qdot = _action(action, self.n) * self._limits
        contact = False
        for _ in range(self.frame_skip):
            contact |= self.cell.step(qdot) <= 0.0
            if contact or self.cell.steps >= self.cell.duration_steps:
                break
        obs = self.cell.observe()
        n = self.n
        d, margin = obs[2 * n + 6], obs[2 * n + 7]
        contact |= d <= 0.0
        cycles = self.cell.cycles
        w = self.weights
        reward = (-w["error"] * float(np.linalg.norm(obs[2 * n:2 * n + 3]))
                  - w["ssm"] * max(0.0, -float(margin))
                  - w["contact"] * float(contact)
                  + w["cycle"] * (cycles - self._cycles))
        self._cycles = cycles
        terminated = bool(contact)
        truncated = bool(not terminated and self.cell.steps >= self.cell.duration_steps)
        self._done = terminated or truncated
        return obs, float(reward), terminated, truncated, self._info(obs)

    def _info(self, obs):
        n = self.n
        return {"time": self.cell.time, "d_min": float(obs[2 * n + 6]), "ssm_margin": float(obs[2 * n + 7]),
                "cycles": self._cycles}

    def render(self):
        if self.render_mode == "rgb_array":
            return self.cell.render(self.camera, self.width, self.height)
        return None


class SafeCellVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` cells of one scenario as a Gymnasium vector environment,
    stepped together on a :class:`CellBatch` (rayon, without the GIL).
    Sub-environments that end are reset on their next step (Gymnasium's
    next-step autoreset); the action of that step is ignored."""

    metadata = {"render_modes": [], "autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs, scenario="test3", set=None, frame_skip=10, weights=None, threads=0):
        path, text = _scenario(scenario)
        self.batch = CellBatch(path, int(num_envs), set=set, text=text, threads=threads)
        self.num_envs = self.batch.n
        self.frame_skip = int(frame_skip)
        self.weights = _weights(weights)
        self.n = self.batch.dof
        self._limits = self.batch.velocity_limits
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.n,), np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (2 * self.n + 8,), np.float64)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self._pending = np.zeros(self.num_envs, dtype=bool)
        self._cycles = np.zeros(self.num_envs, dtype=np.int64)
        self._rng = np.random.default_rng()

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self.batch.reset(i, int(self._rng.integers(0, 2**63)))
        self._pending[:] = False
        self._cycles[:] = 0
        return self.batch.observe(), {}

    def step(self, actions):
        a = np.asarray(actions)
        if a.dtype.kind != "f" or a.shape != (self.num_envs, self.n):
            raise ValueError(f"actions must be a float array of shape ({self.num_envs}, {self.n}), not {a.dtype} {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions must be finite")
        qdot = np.ascontiguousarray(np.clip(a.astype(np.float64), -1.0, 1.0) * self._limits)
        contact = np.zeros(self.num_envs, dtype=bool)
        for _ in range(self.frame_skip):
            contact |= self.batch.step(qdot) <= 0.0
        obs = self.batch.observe()
        n = self.n
        d, margin = obs[:, 2 * n + 6], obs[:, 2 * n + 7]
        contact |= d <= 0.0
        cycles = self.batch.cycles().astype(np.int64)
        w = self.weights
        reward = (-w["error"] * np.linalg.norm(obs[:, 2 * n:2 * n + 3], axis=1)
                  - w["ssm"] * np.maximum(0.0, -margin)
                  - w["contact"] * contact
                  + w["cycle"] * (cycles - self._cycles))
        self._cycles = cycles
        terminated = contact.copy()
        truncated = ~terminated & self.batch.truncated()
        # Next-step autoreset: the ones that ended last step start over now.
        for i in np.flatnonzero(self._pending):
            self.batch.reset(int(i), int(self._rng.integers(0, 2**63)))
            self._cycles[i] = 0
        if self._pending.any():
            fresh = self.batch.observe()
            obs[self._pending] = fresh[self._pending]
            reward[self._pending] = 0.0
            terminated[self._pending] = False
            truncated[self._pending] = False
        self._pending = terminated | truncated
        return obs, reward.astype(np.float64), terminated, truncated, {}
