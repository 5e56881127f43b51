"""Type stubs of skidpad's Rust extension (units in the docstrings, SI throughout)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

COLUMNS: List[str]
"""The telemetry columns, in the CSV's order (docs/model.md F)."""
UNITS: List[str]
"""The SI unit of each column of COLUMNS ("" where it has none)."""
MEASUREMENT_FIELDS: List[str]
"""The entries of Measurement.array() and of Batch.step()'s rows."""
REFERENCE_FIELDS: List[str]
"""The entries of ReferenceSample.array() and of Batch.reference()'s rows."""
VERSION: str

class ScenarioError(ValueError):
    """A scenario, key or value that skidpad refuses; the message is the CLI's."""

class Diverged(RuntimeError):
    """The run left its sane bounds, or a controller failed."""

    t: float
    """Simulated time of the last sane sample [s]."""
    quantity: str
    """The column or command that left its bounds ("controller" for a failure)."""
    value: float
    cause: Optional[str]
    result: Any
    """From skidpad.run: the RunResult of the rows up to the divergence."""

class InternalError(RuntimeError):
    """A bug in skidpad (a Rust panic); please report it."""

Command = Union[Tuple[float, float], Sequence[float], npt.NDArray[np.float64]]

class Scenario:
    """A validated scenario: a built-in name, a TOML file or TOML text, with overrides."""

    def __init__(
        self,
        source: Union[str, PathLike, None] = None,
        *,
        set: Optional[Mapping[str, Any]] = None,
        toml: Optional[str] = None,
    ) -> None: ...
    def __getitem__(self, key: str) -> Any:
        """The value of a dotted key as the run uses it: sc["controller.omega_o"]."""
    def with_set(self, set: Mapping[str, Any]) -> "Scenario":
        """A copy with more overrides."""
    def to_toml(self) -> str: ...
    def to_state(self) -> str:
        """Versioned text of the scenario and its edits, for another process; pickling uses it."""
    @staticmethod
    def from_state(state: str) -> "Scenario":
        """The scenario to_state wrote, equal to it; another version raises ScenarioError."""
    def __eq__(self, other: object) -> bool: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float:
        """Simulated duration [s]."""
    @property
    def dt(self) -> float:
        """Plant step [s]."""
    @property
    def control_period(self) -> float:
        """How long one command is held [s]."""
    @property
    def kinds(self) -> Dict[str, str]: ...

class Measurement:
    """What the sensors give at one control sample: never the truth."""

    def __init__(
        self,
        t: float,
        pose: Tuple[float, float, float],
        v: float,
        omega: float,
        wheel_rates: Tuple[float, float] = (0.0, 0.0),
        applied_torque: Optional[Tuple[float, float]] = None,
    ) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    @property
    def t(self) -> float:
        """[s]"""
    @property
    def pose(self) -> Tuple[float, float, float]:
        """Measured (x [m], y [m], θ [rad])."""
    @property
    def v(self) -> float:
        """Measured forward velocity [m/s]."""
    @property
    def omega(self) -> float:
        """Measured yaw rate [rad/s]."""
    @property
    def wheel_rates(self) -> Tuple[float, float]:
        """Encoder rates [rad/s]."""
    @property
    def applied_torque(self) -> Optional[Tuple[float, float]]:
        """Torques applied over the last period [N m], or None."""
    def array(self) -> npt.NDArray[np.float64]:
        """The fields of MEASUREMENT_FIELDS as float64."""

class ReferenceSample:
    """The reference at one control sample."""

    def __init__(
        self,
        t: float,
        pose: Tuple[float, float, float],
        v: float,
        omega: float,
        v_dot: float = 0.0,
        omega_dot: float = 0.0,
    ) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    @property
    def t(self) -> float: ...
    @property
    def pose(self) -> Tuple[float, float, float]:
        """(x_r [m], y_r [m], θ_r [rad])."""
    @property
    def v(self) -> float:
        """v_r [m/s]."""
    @property
    def omega(self) -> float:
        """ω_r [rad/s]."""
    @property
    def v_dot(self) -> float:
        """dv_r/dt [m/s²]."""
    @property
    def omega_dot(self) -> float:
        """dω_r/dt [rad/s²]."""
    def array(self) -> npt.NDArray[np.float64]: ...

class Sim:
    """One simulation, stepped one control period per call."""

    def __init__(
        self,
        scenario: Scenario,
        controller: Optional[Literal["scenario", "external"]] = None,
        *,
        command: Optional[Literal["torque", "velocity"]] = None,
        record: bool = True,
    ) -> None: ...
    def reset(self) -> Measurement: ...
    def snapshot(self) -> SimState:
        """The whole state now: plant, controller, sensors and their streams, clock, log position."""
    def restore(self, state: SimState) -> None:
        """Back (or on) to state: the same commands then give the same rows, bit for bit."""
    def copy(self) -> "Sim":
        """An independent copy in the same state, with a copy of the log."""
    def measurement(self) -> Measurement: ...
    def reference(self) -> ReferenceSample: ...
    def step(self, command: Optional[Command] = None) -> Measurement:
        """One control period; the command is torques [N m] or (v [m/s], ω [rad/s])."""
    def set(self, key: str, value: Any) -> None: ...
    def truth(self) -> Dict[str, Any]: ...
    def row(self) -> Optional[Dict[str, float]]: ...
    def log(self, columns: Optional[Sequence[str]] = None) -> Dict[str, npt.NDArray[np.float64]]: ...
    def summary(self) -> Dict[str, Any]: ...
    @property
    def done(self) -> bool: ...
    @property
    def t(self) -> float:
        """Time of the next step [s]."""
    @property
    def command_kind(self) -> Literal["torque", "velocity"]: ...
    @property
    def command(self) -> Optional[Tuple[float, float]]: ...
    @property
    def period(self) -> float:
        """Control period [s]."""
    @property
    def scenario(self) -> Scenario: ...

class SimState:
    """The whole state of a Sim at one control sample; pickles as versioned bytes."""

    @property
    def t(self) -> float:
        """Time of the next step [s]."""
    def to_bytes(self) -> bytes:
        """The scenario, the live edits and the external law's commands, to replay elsewhere."""
    @staticmethod
    def from_bytes(data: bytes) -> "SimState":
        """The state to_bytes wrote, the run replayed; another version raises ScenarioError, and
        a Ctrl-C stops the replay with KeyboardInterrupt (no state, nothing half made)."""

class _Batch:
    def __init__(
        self,
        scenarios: Sequence[Scenario],
        controller: Optional[str] = None,
        threads: Optional[int] = None,
        command: Optional[str] = None,
    ) -> None: ...
    def reset(self) -> npt.NDArray[np.float64]: ...
    def reset_one(self, i: int, scenario: Optional[Scenario] = None) -> Measurement: ...
    def step(
        self,
        commands: Optional[npt.NDArray[np.float64]] = None,
        active: Optional[List[bool]] = None,
    ) -> npt.NDArray[np.float64]: ...
    def reference(self) -> npt.NDArray[np.float64]: ...
    def rows(self, columns: List[str]) -> npt.NDArray[np.float64]: ...
    def measurement(self) -> npt.NDArray[np.float64]: ...
    def run(self) -> List[Tuple[Dict[str, Any], List[Tuple[str, npt.NDArray[np.float64]]]]]: ...
    @property
    def done(self) -> npt.NDArray[np.bool_]: ...
    @property
    def diverged(self) -> List[Optional[str]]: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def threads(self) -> int: ...
    @property
    def command_kinds(self) -> List[str]: ...
    def __len__(self) -> int: ...

def scenarios() -> List[str]:
    """The built-in scenario names."""

def keys(
    scenario: Optional[Scenario] = None,
    *,
    robot: Optional[str] = None,
    plant: Optional[str] = None,
    controller: Optional[str] = None,
    reference: Optional[str] = None,
) -> List[Dict[str, Any]]:
    """The parameter table, as `skidpad keys --json` prints it."""

def run(
    scenario: Scenario,
    columns: Optional[List[str]] = None,
    every: int = 1,
    metric_from: Optional[float] = None,
) -> Tuple[Dict[str, Any], List[Tuple[str, npt.NDArray[np.float64]]]]: ...
def open(scenario: Scenario, controller: Optional[Any] = None) -> None: ...
