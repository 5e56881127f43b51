"""The result of a whole run: its summary and its telemetry columns."""

from __future__ import annotations

from typing import Any, Iterable, Mapping, Optional, Union

import numpy as np

from . import _skidpad
from ._skidpad import Diverged, Scenario


class RunResult:
    """A finished run: ``summary`` holds the fields of ``skidpad run --json`` (SI units, the
    metrics over ``t >= metric_from_s``), ``columns`` the CSV's columns as float64 arrays with the
    CSV's names (NaN where a quantity does not apply), in the CSV's order."""

    def __init__(self, summary: Mapping[str, Any], columns: Iterable[tuple]) -> None:
        self.summary: dict = dict(summary)
        self.columns: dict = {name: values for name, values in columns}

    def __getitem__(self, column: str) -> np.ndarray:
        return self.columns[column]

    def __eq__(self, other: object) -> bool:
        """The same run: equal summaries but for the wall-clock time it took (``wall_s``), and
        equal columns, value for value (NaN equal to NaN: a column that does not apply matches
        itself)."""
        if not isinstance(other, RunResult):
            return NotImplemented
        untimed = lambda s: {k: v for k, v in s.items() if k != "wall_s"}  # noqa: E731
        return (
            untimed(self.summary) == untimed(other.summary)
            and self.columns.keys() == other.columns.keys()
            and all(np.array_equal(v, other.columns[k], equal_nan=True) for k, v in self.columns.items())
        )

    __hash__ = None  # mutable, like the dict and arrays it holds

    def __len__(self) -> int:
        first = next(iter(self.columns.values()), None)
        return 0 if first is None else len(first)

    def to_pandas(self):
        """The columns as a pandas DataFrame (pandas is an optional dependency)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - exercised only without pandas
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self.columns)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"RunResult({s.get('scenario')!r}: {s.get('simulated_s')} s simulated, "
            f"RMS e_pos {s.get('rms_e_pos_m'):.4g} m, {len(self)} rows)"
        )


def _scenario(scenario: Union[Scenario, str]) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else Scenario(scenario)


def run(
    scenario: Union[Scenario, str],
    columns: Optional[list] = None,
    every: int = 1,
    metric_from: Optional[float] = None,
) -> RunResult:
    """Runs a scenario to its end in Rust, with the GIL released.

    ``columns`` picks telemetry columns (default: all of ``skidpad.COLUMNS``), ``every`` keeps
    every N-th row (the last is always kept), ``metric_from`` [s] starts the RMS and max errors
    there, as ``skidpad run --metric-from`` does. A divergence raises ``skidpad.Diverged``
    whose ``.result`` holds the rows up to it; so does the ``KeyboardInterrupt`` of a Ctrl-C,
    which stops the run within a few milliseconds."""
    try:
        summary, cols = _skidpad.run(_scenario(scenario), columns, every, metric_from)
    except (Diverged, KeyboardInterrupt) as e:
        partial = getattr(e, "partial", None)
        if partial is not None:
            e.result = RunResult(*partial)
        raise
    return RunResult(summary, cols)
