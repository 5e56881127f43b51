//! `skidpad.SimState`: the whole state of a `Sim` at one control sample, to go back to
//! (`Sim.restore`) for model-predictive control and search, and to carry to another process.
//!
//! In memory a state is a copy of the run, so that taking and restoring one costs microseconds.
//! Pickled it is versioned data, not memory: the scenario's state text, the live edits with
//! their steps and the external law's commands, from which the other side replays the run to
//! the same step, bit for bit.

use std::sync::atomic::Ordering;
use std::sync::{Mutex, MutexGuard, PoisonError};

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde::{Deserialize, Serialize};

use skidpad::scenario::{self, Signal};
use skidpad::sim::Selection;

use crate::engine::{Runner, RunnerState};
use crate::errors::{guard, scenario_error};
use crate::signals::interruptible;
use crate::sim::{signal_name, signal_named};

/// The version of [`SimState::to_bytes`]; bytes of another version are refused.
const VERSION: u32 = 1;

/// What a run is: a state restores only into a Sim of the same.
#[derive(Clone, PartialEq)]
pub struct RunKind {
    /// The scenario the Sim was made from (before its live edits, which the state holds).
    pub scenario: scenario::Scenario,
    /// The external law's signal, or `None` for the scenario's own controller.
    pub external: Option<Signal>,
    /// Whether the Sim keeps a log.
    pub record: bool,
}

impl RunKind {
    /// A new run of this kind at t = 0.
    pub fn runner(&self) -> Runner {
        let selection = Selection::default();
        Runner::new(
            &self.scenario,
            self.external,
            self.record.then_some(&selection),
        )
        .keeping_commands()
    }
}

/// The whole state of a `Sim` at one control sample: the plant, the controller, the sensors
/// and their random streams, the clock and the log position.
///
/// `state = sim.snapshot()`, then `sim.restore(state)` as often as wanted: the same commands
/// then give the same rows, bit for bit. It pickles as versioned bytes (`to_bytes`), from which
/// `SimState.from_bytes` replays the run; a state restores only into a Sim of its scenario.
#[pyclass(module = "skidpad", frozen)]
pub struct SimState {
    pub kind: RunKind,
    state: Mutex<RunnerState>,
}

/// The bytes' tree.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Carried {
    skidpad_sim_state: u32,
    scenario: String,
    external: String,
    record: bool,
    steps: u64,
    edits: Vec<(u64, String)>,
    commands: Vec<[f64; 2]>,
}

impl SimState {
    /// The state of `runner`, a run of `kind`.
    pub fn of(kind: &RunKind, runner: &Runner) -> PyResult<Self> {
        Ok(Self {
            kind: kind.clone(),
            state: Mutex::new(runner.snapshot().map_err(scenario_error)?),
        })
    }

    /// The state itself.
    pub fn state(&self) -> MutexGuard<'_, RunnerState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[pymethods]
impl SimState {
    /// Time of the next step [s].
    #[getter]
    fn t(&self) -> f64 {
        self.state().time()
    }

    /// The state as versioned bytes: the scenario, the live edits with their steps and the
    /// external law's commands, from which `from_bytes` replays the run.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        guard(|| {
            let state = self.state();
            let carried = Carried {
                skidpad_sim_state: VERSION,
                scenario: self.kind.scenario.to_state().map_err(scenario_error)?,
                external: self.kind.external.map_or("", signal_name).to_string(),
                record: self.kind.record,
                steps: state.steps(),
                edits: state.edits().to_vec(),
                commands: state.commands(),
            };
            let text = toml::to_string(&carried)
                .map_err(|e| scenario_error(format!("SimState: cannot write: {e}")))?;
            Ok(PyBytes::new(py, text.as_bytes()))
        })
    }

    /// The state that `to_bytes` wrote, the run replayed to its step. Bytes of another skidpad
    /// version raise `ScenarioError`; a Ctrl-C stops the replay with `KeyboardInterrupt`.
    #[staticmethod]
    fn from_bytes(py: Python<'_>, data: &[u8]) -> PyResult<Self> {
        guard(|| {
            let fail = |why: String| scenario_error(format!("SimState.from_bytes: {why}"));
            let text = std::str::from_utf8(data).map_err(|e| fail(e.to_string()))?;
            let carried: Carried = scenario::read_versioned(
                text,
                "skidpad_sim_state",
                VERSION,
                "make the state again with this version",
            )
            .map_err(fail)?;
            let kind = RunKind {
                scenario: scenario::Scenario::from_state(&carried.scenario)
                    .map_err(scenario_error)?,
                external: match carried.external.as_str() {
                    "" => None,
                    name => Some(signal_named(name, "external = ")?),
                },
                record: carried.record,
            };
            let selection = Selection::default();
            // Off the GIL, and stopped by a Ctrl-C: the state comes whole or not at all.
            let (replayed, signal) = interruptible(py, |stop| {
                Runner::replay(
                    &kind.scenario,
                    kind.external,
                    kind.record.then_some(&selection),
                    &carried.commands,
                    &carried.edits,
                    carried.steps,
                    &|| !stop.load(Ordering::Relaxed),
                )
            });
            if let Some(e) = signal {
                return Err(e);
            }
            let runner = replayed.map_err(fail)?;
            let state = runner.into_state().map_err(scenario_error)?;
            Ok(Self {
                kind,
                state: Mutex::new(state),
            })
        })
    }

    /// Pickles as `to_bytes`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let from_bytes = slf.get_type().getattr("from_bytes")?;
        Ok((from_bytes, (slf.get().to_bytes(slf.py())?,)))
    }

    fn __repr__(&self) -> String {
        format!(
            "SimState({:?} at t = {} s)",
            self.kind.scenario.name,
            self.state().time()
        )
    }
}
