"""skidpad: wheeled robots that skid and slip, from Python.

The same simulation as the ``skidpad`` command, bit for bit: the plant, the sensors and the
built-in controllers all run in Rust. Bring your own controller through
``Sim(scenario, controller="external")``, run whole scenarios with :func:`run`, step many at
once with :class:`Batch`, or train an agent on ``skidpad/Tracking-v0`` and
``skidpad/Regulation-v0`` (Gymnasium, where it is installed). The model is described in the
repository's ``docs/model.md``.
"""

from __future__ import annotations

from ._skidpad import (
    COLUMNS,
    MEASUREMENT_FIELDS,
    REFERENCE_FIELDS,
    UNITS,
    VERSION,
    Diverged,
    InternalError,
    Measurement,
    ReferenceSample,
    Scenario,
    ScenarioError,
    Sim,
    SimState,
    keys,
    scenarios,
)
from ._batch import Batch
from ._result import RunResult, run
from ._window import open  # noqa: A004

__version__ = VERSION

__all__ = [
    "COLUMNS",
    "MEASUREMENT_FIELDS",
    "REFERENCE_FIELDS",
    "UNITS",
    "Batch",
    "Diverged",
    "InternalError",
    "Measurement",
    "ReferenceSample",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Sim",
    "SimState",
    "keys",
    "open",
    "run",
    "scenarios",
]

try:  # Gymnasium is optional: register the environments where it is installed.
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # pragma: no cover - exercised only without gymnasium
    pass
else:
    from . import gym as _gym

    _gym.register_envs()
