"""N simulations stepped together on Rust threads."""

from __future__ import annotations

from typing import List, Mapping, Optional, Sequence, Union

import numpy as np

from ._result import RunResult, _scenario
from ._skidpad import Scenario, _Batch


class Batch:
    """N simulations on a pool of Rust threads, each bit-identical to the same run alone, at any
    thread count.

    ``Batch(sc, vary=[{"terrain.patches.0.mu": 0.08}, {...}])`` runs one scenario per override
    set; ``Batch([sc1, sc2, ...])`` runs the scenarios given. ``controller="external"`` takes
    your commands in ``step(U)``, ``U`` of shape (N, 2) (see ``Sim.step`` for what a command is);
    ``command="torque"`` or ``"velocity"`` picks what those commands are where the plant takes
    either (default: what the scenario's own law gives); ``threads`` sets the pool (default: one
    per core).

    ``step`` returns the measurements at the next control sample, shape (N, 10), the fields of
    ``skidpad.MEASUREMENT_FIELDS``; runs that are done stay where they stopped (``done``,
    ``diverged``)."""

    def __init__(
        self,
        scenarios: Union[Scenario, str, Sequence[Union[Scenario, str]]],
        vary: Optional[Sequence[Mapping[str, object]]] = None,
        controller: Optional[str] = None,
        threads: Optional[int] = None,
        command: Optional[str] = None,
    ) -> None:
        if isinstance(scenarios, (Scenario, str)):
            base = _scenario(scenarios)
            runs = [base.with_set(dict(v)) for v in vary] if vary is not None else [base]
        else:
            if vary is not None:
                raise TypeError("vary= needs one scenario, not a list")
            runs = [_scenario(s) for s in scenarios]
        self.scenarios: List[Scenario] = runs
        self._inner = _Batch(runs, controller, threads, command)

    def __len__(self) -> int:
        return len(self.scenarios)

    def reset(self) -> np.ndarray:
        """Starts every run again at t = 0; the first measurements, shape (N, 10)."""
        return self._inner.reset()

    def reset_one(self, i: int, scenario: Optional[Scenario] = None):
        """Starts run ``i`` again (with ``scenario`` in its place, if given); its Measurement."""
        if scenario is not None:
            self.scenarios[i] = scenario
        return self._inner.reset_one(i, scenario)

    def step(self, commands: Optional[np.ndarray] = None, active: Optional[np.ndarray] = None) -> np.ndarray:
        """One control period for every run that is not done (and is ``active``, a bool mask of
        shape (N,), where given); measurements, shape (N, 10)."""
        if commands is not None:
            commands = np.ascontiguousarray(commands, dtype=np.float64)
        if active is not None:
            active = [bool(x) for x in np.asarray(active).reshape(len(self))]
        return self._inner.step(commands, active)

    def reference(self) -> np.ndarray:
        """Each run's reference at its next control sample, shape (N, 8)."""
        return self._inner.reference()

    def measurement(self) -> np.ndarray:
        """The measurements now, shape (N, 10)."""
        return self._inner.measurement()

    def run(self) -> List[RunResult]:
        """Runs every scenario from t = 0 to its end on the pool: one RunResult per run, as
        :func:`skidpad.run` gives (a diverged run has ``summary["diverged"]`` set). A Ctrl-C
        stops every run within a few milliseconds and raises ``KeyboardInterrupt``, whose
        ``.results`` holds each run's rows up to it."""
        try:
            runs = self._inner.run()
        except KeyboardInterrupt as e:
            partial = getattr(e, "partial", None)
            if partial is not None:
                e.results = [RunResult(summary, cols) for summary, cols in partial]
            raise
        return [RunResult(summary, cols) for summary, cols in runs]

    @property
    def done(self) -> np.ndarray:
        """True for each run that is done, shape (N,)."""
        return self._inner.done

    @property
    def diverged(self) -> List[Optional[str]]:
        """For each run, why it diverged, or None."""
        return self._inner.diverged

    @property
    def t(self) -> np.ndarray:
        """Each run's time [s], shape (N,)."""
        return self._inner.t

    @property
    def threads(self) -> int:
        """Threads on the pool."""
        return self._inner.threads

    @property
    def command_kinds(self) -> List[str]:
        """"torque" or "velocity" per run."""
        return self._inner.command_kinds

    def rows(self, columns: Sequence[str]) -> np.ndarray:
        """The named columns of each run's latest row, shape (N, len(columns)); truth, for
        rewards and plots (NaN before the first step)."""
        return self._inner.rows(list(columns))
