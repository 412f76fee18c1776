"""safecell in the Python process: human-robot collision avoidance in
industrial cells (Safeea & Neto's potential field, ISO/TS 15066 speed and
separation monitoring), at Rust speed.

* :class:`Cell`: one cell of a scenario, stepped by safecell's controller or
  by joint velocities from Python, read as NumPy arrays.
* :class:`CellBatch`: n independent cells stepped together without the GIL.
* :mod:`safecell.gym`: Gymnasium environments, registered as
  ``safecell/PickPlace-v0`` and ``safecell/Hold-v0`` when gymnasium is
  installed.

Frames and units: the world frame is the robot base's, Z up; metres,
seconds, radians (metres for prismatic joints).
"""

from ._safecell import Cell, CellBatch, ScenarioError, __version__, builtin_scenario

__all__ = ["Cell", "CellBatch", "ScenarioError", "builtin_scenario", "__version__"]

try:  # Gymnasium is optional: pip install "safecell[gym]".
    import gymnasium as _gymnasium
except ImportError:  # pragma: no cover - without gymnasium there is nothing to register
    _gymnasium = None

if _gymnasium is not None:
    for _id, _task in (("safecell/PickPlace-v0", "test3"), ("safecell/Hold-v0", "test1")):
        if _id not in _gymnasium.registry:
            _gymnasium.register(id=_id, entry_point="safecell.gym:SafeCellEnv", kwargs={"scenario": _task})
