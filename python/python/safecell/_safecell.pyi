"""Type stubs of safecell's native module. Frames and units: world frame =
the robot base's, Z up; m, s, rad (m for prismatic joints)."""

from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class ScenarioError(ValueError):
    """A scenario that does not load; the message lists every problem as
    `safecell check` does, and ``issues`` holds (key, value, reason, line)."""

    issues: list[tuple[str, str | None, str, int | None]]

def builtin_scenario(name: str) -> str:
    """The TOML text of a bundled scenario: ``test1``, ``test2``, ``test3``."""

class Cell:
    """One simulated cell (see the module's documentation)."""

    @staticmethod
    def from_scenario(path: str, set: Mapping[str, Any] | None = None) -> Cell:
        """The cell of a scenario file, with ``set`` overrides
        (``{"controller.d0": 1.2}``); raises ScenarioError."""
    @staticmethod
    def from_toml(text: str, set: Mapping[str, Any] | None = None, name: str = "scenario.toml") -> Cell:
        """The cell of a scenario's TOML text."""
    def reset(self, seed: int | None = None) -> None:
        """Back to t = 0; with ``seed``, the co-worker's random walk drawn from it."""
    def step(self, qdot: npt.NDArray[np.float64] | None = None) -> float:
        """One control step with safecell's controller, or with the joint
        velocities ``qdot`` (rad/s or m/s, float64, shape (n,)); the limits
        apply after it. Returns d_min (m) at the step's start."""
    def run(self, seconds: float) -> None:
        """``seconds`` of simulated time with safecell's controller, without the GIL."""
    @property
    def time(self) -> float:
        """Simulated time (s) of the next step."""
    @property
    def steps(self) -> int: ...
    @property
    def cycles(self) -> int: ...
    @property
    def dt(self) -> float:
        """Control period (s)."""
    @property
    def duration_steps(self) -> int:
        """Steps in the scenario's sim.duration."""
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def velocity_limits(self) -> npt.NDArray[np.float64]: ...
    @property
    def name(self) -> str: ...
    @property
    def state(self) -> dict[str, Any]:
        """time, step, q, qd, tcp, tcp_quaternion (x, y, z, w), goal, d_min,
        p_r, p_o, direction, link, part, s_p, ssm_margin, task_state,
        cycles, coworker_position, coworker_heading, coworker_speed,
        coworker_parts (16 x [a, b, radius])."""
    def observe(self) -> npt.NDArray[np.float64]:
        """q, qd, TCP error to the goal (3), P_r -> P_o (3), d_min, SSM margin."""
    def jacobian(self) -> npt.NDArray[np.float64]:
        """The tool's 6 x n Jacobian at the TCP (linear rows, then angular)."""
    def point_jacobian(self, link: str | int, point: Sequence[float]) -> npt.NDArray[np.float64]:
        """The 3 x n Jacobian of a world point on a link."""
    def summary(self) -> dict[str, Any]:
        """What summary.json holds for the steps since the start."""
    def render(self, camera: str = "iso", width: int | None = None, height: int | None = None) -> npt.NDArray[np.uint8]:
        """An RGB image (height x width x 3) from the offscreen renderer."""

class CellBatch:
    """n independent cells of one scenario, stepped together without the GIL."""

    def __init__(
        self,
        path: str,
        n: int,
        seeds: Sequence[int] | None = None,
        set: Mapping[str, Any] | None = None,
        text: str | None = None,
        threads: int = 0,
    ) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def velocity_limits(self) -> npt.NDArray[np.float64]: ...
    def reset(self, i: int | None = None, seed: int | None = None) -> None: ...
    def step(self, qdot: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.float64]:
        """One step of every cell (``qdot``: (n, dof) float64); each cell's d_min at the step's start."""
    def observe(self) -> npt.NDArray[np.float64]:
        """(n, 2 dof + 8): see Cell.observe."""
    def times(self) -> npt.NDArray[np.float64]: ...
    def q(self) -> npt.NDArray[np.float64]: ...
    def truncated(self) -> npt.NDArray[np.bool_]: ...
    def cycles(self) -> npt.NDArray[np.uint32]: ...
