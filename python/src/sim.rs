//! `skidpad.Sim`: one run stepped from Python, one control period a call, with the scenario's
//! own controller or the caller's (`controller="external"`).

use std::sync::{Mutex, MutexGuard, PoisonError};

use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use skidpad::scenario::Signal;
use skidpad::sim::{COLUMNS, EditEffect, Selection};

use crate::engine::Runner;
use crate::env::{Rules, action_of, observation_array};
use crate::errors::{diverged, guard, scenario_error, warn_all};
use crate::measurement::{Measurement, ReferenceSample};
use crate::scenario::Scenario;
use crate::state::{RunKind, SimState};
use crate::values::{json_to_python, override_of};

/// The law of a run from `controller=` and `command=`: `None` for the scenario's own, or the
/// signal an external law gives (by default what the scenario's own law gives).
pub fn external_signal(
    scenario: &skidpad::scenario::Scenario,
    controller: Option<&str>,
    command: Option<&str>,
) -> PyResult<Option<Signal>> {
    let external = match controller {
        None | Some("scenario") => false,
        Some("external") => true,
        Some(other) => {
            return Err(scenario_error(format!(
                "controller={other:?}: allowed \"scenario\" (the scenario's own, the default) \
                 or \"external\" (yours, through step(command))"
            )));
        }
    };
    let signal = match command {
        None => skidpad::control::signal_of(scenario),
        Some(name) => signal_named(name, "command=")?,
    };
    if !external {
        return match command {
            None => Ok(None),
            Some(_) => Err(scenario_error(
                "command= applies to controller=\"external\" only",
            )),
        };
    }
    if !skidpad::control::accepts(scenario, signal) {
        return Err(scenario_error(format!(
            "command={:?}: the {} plant of {} takes {} only",
            signal_name(signal),
            skidpad::scenario::Kinds::of(scenario).plant.name(),
            scenario.name,
            signal_name(match signal {
                Signal::Torque => Signal::Velocity,
                Signal::Velocity => Signal::Torque,
            })
        )));
    }
    Ok(Some(signal))
}

/// The signal a `command_kind` names ("torque" or "velocity"); `what` names the argument in the
/// refusal.
pub fn signal_named(name: &str, what: &str) -> PyResult<Signal> {
    match name {
        "torque" => Ok(Signal::Torque),
        "velocity" => Ok(Signal::Velocity),
        other => Err(scenario_error(format!(
            "{what}{other:?}: allowed \"torque\" or \"velocity\""
        ))),
    }
}

/// What `Sim._env_step` returns.
type EnvStep<'py> = (
    Bound<'py, numpy::PyArray1<f32>>,
    f64,
    bool,
    bool,
    Option<String>,
);

/// Refuses a step of a run that is over: a divergence raises it again, the end says so.
fn ready(py: Python<'_>, runner: &Runner) -> PyResult<()> {
    if let Some(d) = runner.diverged() {
        return Err(diverged(py, d));
    }
    if runner.done() {
        return Err(PyRuntimeError::new_err(format!(
            "the run is over (t = {} s): reset() starts it again",
            runner.sim().scenario().duration
        )));
    }
    Ok(())
}

/// ", with the external law in torques" or the like, or "" for the scenario's own law.
fn describe_law(external: Option<Signal>) -> String {
    external.map_or_else(String::new, |s| {
        format!(" with an external law in {}", signal_name(s))
    })
}

/// The `command_kind` of a signal.
pub fn signal_name(signal: Signal) -> &'static str {
    match signal {
        Signal::Torque => "torque",
        Signal::Velocity => "velocity",
    }
}

/// A command from Python: two finite-or-not floats (the run itself refuses non-finite ones as a
/// divergence of the command, as it does for its own laws).
pub fn command_of(value: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    // A tuple of two floats is the common case, and the fastest to read.
    if let Ok((a, b)) = value.extract::<(f64, f64)>() {
        return Ok([a, b]);
    }
    let values: Vec<f64> = value.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "command: expected two numbers, got {}",
            value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        ))
    })?;
    match values.as_slice() {
        &[a, b] => Ok([a, b]),
        other => Err(PyTypeError::new_err(format!(
            "command: expected two numbers, got {}",
            other.len()
        ))),
    }
}

/// One simulation, stepped one control period per `step` call.
///
/// `Sim(sc)` runs the scenario's own controller and reproduces `skidpad run` bit for bit;
/// `Sim(sc, controller="external")` lets you give every command. Controllers see only the
/// `Measurement`; `truth()`, `row()` and `log()` are for plots and checks, not for control.
#[pyclass(module = "skidpad")]
pub struct Sim {
    kind: RunKind,
    runner: Mutex<Runner>,
}

impl Sim {
    /// The run, locked.
    pub fn runner(&self) -> MutexGuard<'_, Runner> {
        self.runner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn fresh(&self) -> Runner {
        self.kind.runner()
    }
}

#[pymethods]
impl Sim {
    #[new]
    #[pyo3(signature = (scenario, controller=None, *, command=None, record=true))]
    fn new(
        scenario: &Scenario,
        controller: Option<&str>,
        command: Option<&str>,
        record: bool,
    ) -> PyResult<Self> {
        guard(|| {
            let kind = RunKind {
                external: external_signal(&scenario.inner, controller, command)?,
                scenario: scenario.inner.clone(),
                record,
            };
            Ok(Self {
                runner: Mutex::new(kind.runner()),
                kind,
            })
        })
    }

    /// The whole state now, at this control sample: plant, controller, sensors and their
    /// random streams, clock, summary and log position. `restore(state)` comes back to it, as
    /// often as wanted; it pickles (versioned bytes). Taking and restoring one costs a few
    /// microseconds on `ellipse_ice`.
    fn snapshot(&self) -> PyResult<SimState> {
        guard(|| SimState::of(&self.kind, &self.runner()))
    }

    /// Goes back (or on) to `state`: the same commands then give the same rows, bit for bit.
    /// The log drops the rows after the state's. A state of another scenario, or one whose
    /// rows an earlier restore dropped, raises `ScenarioError`.
    fn restore(&self, state: &SimState) -> PyResult<()> {
        guard(|| {
            if state.kind != self.kind {
                return Err(scenario_error(format!(
                    "restore: this state belongs to a Sim of {:?}{}, not this one of {:?}{}: \
                     restore a state into a Sim made as the one it was taken from",
                    state.kind.scenario.name,
                    describe_law(state.kind.external),
                    self.kind.scenario.name,
                    describe_law(self.kind.external),
                )));
            }
            self.runner()
                .restore(&state.state())
                .map_err(|e| scenario_error(format!("restore: {e}")))
        })
    }

    /// An independent copy in the same state, with a copy of the log: stepping one leaves
    /// the other as it was.
    fn copy(&self) -> PyResult<Self> {
        guard(|| {
            let runner = self.runner().try_clone().map_err(scenario_error)?;
            Ok(Self {
                kind: self.kind.clone(),
                runner: Mutex::new(runner),
            })
        })
    }

    fn __copy__(&self) -> PyResult<Self> {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.copy()
    }

    /// Starts again at t = 0 (the edits made with `set` are dropped) and returns the first
    /// Measurement.
    fn reset(&self) -> PyResult<Measurement> {
        guard(|| {
            let fresh = self.fresh();
            let m = *fresh.sim().measurement();
            *self.runner() = fresh;
            Ok(Measurement { inner: m })
        })
    }

    /// The Measurement of the latest control sample: what the controller reads at the next
    /// `step`.
    fn measurement(&self) -> Measurement {
        Measurement {
            inner: *self.runner().sim().measurement(),
        }
    }

    /// The reference at the next control sample (its time is `t`).
    fn reference(&self) -> ReferenceSample {
        let runner = self.runner();
        ReferenceSample {
            t: runner.sim().time(),
            inner: runner.sim().reference_now(),
        }
    }

    /// Advances one control period and returns the Measurement at the next control sample.
    ///
    /// With `controller="external"`, `command` is held over the period: on the ideal diff-drive
    /// plant and the rapier plant with a torque law, wheel torques (τ_right, τ_left) [N m],
    /// cut at `robot.tau_max` and by the motor envelope; where the scenario's law gives
    /// velocities (the skid steer's oscillator, Kanayama, an open loop in velocities), body
    /// velocities (v [m/s], ω [rad/s]), which the velocity servo turns into torques on the
    /// rapier plant and the ideal skid-steer plant follows exactly. `command_kind` says which.
    /// With the scenario's own controller, give no command.
    ///
    /// Raises `skidpad.Diverged` where the run leaves its bounds (the rows up to it stay in
    /// `log()`), and RuntimeError once the run is over.
    #[pyo3(signature = (command=None))]
    fn step(&self, py: Python<'_>, command: Option<&Bound<'_, PyAny>>) -> PyResult<Measurement> {
        guard(|| {
            let command = match (self.kind.external.is_some(), command) {
                (true, Some(c)) => Some(command_of(c)?),
                (true, None) => {
                    return Err(PyTypeError::new_err(
                        "step(command): this Sim takes your commands (controller=\"external\")",
                    ));
                }
                (false, Some(_)) => {
                    return Err(PyTypeError::new_err(
                        "step(): this Sim runs the scenario's own controller; for yours, make \
                         it with Sim(scenario, controller=\"external\")",
                    ));
                }
                (false, None) => None,
            };
            let mut runner = self.runner();
            ready(py, &runner)?;
            let runner = &mut *runner;
            let outcome = if runner.sim().steps_per_sample() > 1 {
                py.detach(|| runner.step(command))
            } else {
                runner.step(command)
            };
            outcome.map_err(|d| diverged(py, &d))?;
            Ok(Measurement {
                inner: *runner.sim().measurement(),
            })
        })
    }

    /// One step of a Gymnasium environment (`skidpad.gym`): the normalised `action` under
    /// `rules`; (observation, reward, terminated, truncated, the divergence's message or None).
    fn _env_step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
        rules: &Rules,
    ) -> PyResult<EnvStep<'py>> {
        guard(|| {
            let action = action_of(action)?;
            let mut runner = self.runner();
            ready(py, &runner)?;
            let (outcome, diverged) = rules.step(&mut runner, action);
            Ok((
                observation_array(py, &outcome.observation),
                outcome.reward,
                outcome.terminated,
                outcome.truncated,
                diverged,
            ))
        })
    }

    /// Applies a live edit, as the window's sliders do: controller gains, terrain and servo
    /// values act from the next step on. Anything else needs a new run and raises
    /// `skidpad.ScenarioError`, as does a bad key or value.
    fn set(&self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let edit = override_of(key, value)?;
            let mut runner = self.runner();
            match runner.sim_mut().apply_edit(&edit).map_err(scenario_error)? {
                EditEffect::Live => warn_all(py, &runner.sim().scenario().warnings()),
                EditEffect::NeedsReset => Err(scenario_error(format!(
                    "{key}: not a live edit (it changes the robot, plant, reference or start): \
                     make a new Sim from scenario.with_set({{{key:?}: ...}})"
                ))),
            }
        })
    }

    /// The true state at the next step: pose (x, y, θ) [m, m, rad], v, v_lat [m/s], omega
    /// [rad/s] and the wheel spin states [rad/s]. Truth, for plots and checks: never for control.
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let runner = self.runner();
        let s = runner.sim().true_state();
        let d = PyDict::new(py);
        d.set_item("t", runner.sim().time())?;
        d.set_item("pose", (s.pose[0], s.pose[1], s.pose[2]))?;
        d.set_item("v", s.v)?;
        d.set_item("v_lat", s.v_lat)?;
        d.set_item("omega", s.omega)?;
        d.set_item("spins", (s.spins[0], s.spins[1]))?;
        Ok(d)
    }

    /// The latest telemetry row as {column: value} (NaN where the quantity does not apply), or
    /// None before the first step; the columns are the CSV's (`skidpad.COLUMNS`).
    fn row<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let runner = self.runner();
        let Some(row) = runner.last_row() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        for (name, cell) in COLUMNS.iter().zip(row.cells()) {
            d.set_item(*name, cell.unwrap_or(f64::NAN))?;
        }
        Ok(Some(d))
    }

    /// Every row so far as {column: float64 array}, the CSV's columns; `columns` picks some.
    #[pyo3(signature = (columns=None))]
    fn log<'py>(
        &self,
        py: Python<'py>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let wanted = match &columns {
                Some(list) => {
                    Some(Selection::parse(Some(&list.join(",")), 1).map_err(scenario_error)?)
                }
                None => None,
            };
            let runner = self.runner();
            let log = runner.log().ok_or_else(|| {
                PyRuntimeError::new_err("this Sim was made with record=False: it keeps no log")
            })?;
            let d = PyDict::new(py);
            for (column, values) in log.so_far() {
                if wanted.as_ref().is_none_or(|w| w.columns.contains(&column)) {
                    d.set_item(column.name(), values.to_vec().into_pyarray(py))?;
                }
            }
            Ok(d)
        })
    }

    /// The summary so far, with the fields of `skidpad run --json`.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &self.runner().summary_json())
    }

    /// True once the last row (t = duration) is made, or the run diverged.
    #[getter]
    fn done(&self) -> bool {
        self.runner().done()
    }

    /// Time of the next step [s].
    #[getter]
    fn t(&self) -> f64 {
        self.runner().sim().time()
    }

    /// "torque" or "velocity": what `step(command)` takes (see `step`).
    #[getter]
    fn command_kind(&self) -> &'static str {
        signal_name(self.runner().signal())
    }

    /// The command the law gave at the latest control sample, as `step(command)` takes it
    /// (in `command_kind`): feeding these back through `controller="external"` reproduces the
    /// run. `None` before the first step.
    #[getter]
    fn command(&self) -> Option<(f64, f64)> {
        let runner = self.runner();
        runner.last_row()?;
        let out = runner.sim().latest_output();
        let value = match (runner.signal(), out.command) {
            (Signal::Velocity, _) => out.velocity_command?,
            (Signal::Torque, skidpad::control::Command::Torque(tau)) => tau,
            (Signal::Torque, skidpad::control::Command::Velocity(_)) => return None,
        };
        Some((value[0], value[1]))
    }

    /// The control period [s]: how long one command is held.
    #[getter]
    fn period(&self) -> f64 {
        self.kind.scenario.control_period()
    }

    /// The scenario as it runs now, with the live edits made so far.
    #[getter]
    fn scenario(&self) -> Scenario {
        Scenario {
            inner: self.runner().sim().scenario().clone(),
        }
    }

    fn __repr__(&self) -> String {
        let runner = self.runner();
        format!(
            "Sim({:?}, controller={:?}, t={} s of {} s)",
            self.kind.scenario.name,
            if runner.is_external() {
                "external"
            } else {
                "scenario"
            },
            runner.sim().time(),
            self.kind.scenario.duration
        )
    }
}
