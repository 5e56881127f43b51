//! `skidpad.open`: the window on the calling thread, with a Python object's `control` as the
//! law (docs/model.md J.4). Its `params` become sliders; an exception in `control` stops the
//! run with its text in the status line, and the window stays open.

use std::sync::{Arc, Mutex, PoisonError};

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;

use skidpad::app::Closed;
use skidpad::control::{Command, ControlOutput, Controller, Knob, UserLaw};
use skidpad::scenario::Signal;

use crate::errors::{guard, scenario_error};
use crate::measurement::{Measurement, ReferenceSample};
use crate::scenario::Scenario;
use crate::sim::{command_of, signal_name, signal_named};

/// The user's object as a law the window can build for each run.
struct PythonLaw {
    obj: Py<PyAny>,
    name: String,
    signal: Signal,
    /// (name, low, high) of each slider.
    params: Vec<(String, f64, f64)>,
    /// Where a Ctrl-C that `control` raised goes, for the window to close on.
    interrupt: Interrupt,
}

/// A signal's exception (KeyboardInterrupt), caught while the window runs.
type Interrupt = Arc<Mutex<Option<PyErr>>>;

/// "ValueError: the text" of a Python exception, printed with its traceback to stderr too.
fn describe(py: Python<'_>, e: &PyErr) -> String {
    e.print(py);
    let kind = e
        .get_type(py)
        .name()
        .map_or_else(|_| "Exception".to_string(), |n| n.to_string());
    format!("{kind}: {}", e.value(py))
}

impl PythonLaw {
    /// Reads the object's command kind and params; refuses what cannot work, naming it.
    fn new(
        obj: &Bound<'_, PyAny>,
        s: &skidpad::scenario::Scenario,
        interrupt: Interrupt,
    ) -> PyResult<Self> {
        if !obj.hasattr("control")? {
            return Err(scenario_error(
                "controller: the object needs a method control(m, r, dt) that returns a command",
            ));
        }
        let signal = match obj.getattr("command").ok() {
            None => skidpad::control::signal_of(s),
            Some(kind) => signal_named(&kind.extract::<String>()?, "controller.command = ")?,
        };
        if !skidpad::control::accepts(s, signal) {
            return Err(scenario_error(format!(
                "controller.command = {:?}: the plant of {} does not take it",
                signal_name(signal),
                s.name
            )));
        }
        let mut params = Vec::new();
        if let Ok(list) = obj.getattr("params") {
            for item in list.try_iter()? {
                let (name, low, high): (String, f64, f64) = item?.extract().map_err(|_| {
                    scenario_error("controller.params: each entry is (name, low, high)")
                })?;
                if !(low.is_finite() && high.is_finite() && low < high) {
                    return Err(scenario_error(format!(
                        "controller.params {name:?}: low < high, both finite (got {low}, {high})"
                    )));
                }
                if obj
                    .getattr(name.as_str())
                    .and_then(|v| v.extract::<f64>())
                    .is_err()
                {
                    return Err(scenario_error(format!(
                        "controller.params {name:?}: the object has no number of that name"
                    )));
                }
                params.push((name, low, high));
            }
        }
        Ok(Self {
            obj: obj.clone().unbind(),
            name: obj.get_type().name()?.to_string(),
            signal,
            params,
            interrupt,
        })
    }
}

impl UserLaw for PythonLaw {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn build(
        &self,
        _s: &skidpad::scenario::Scenario,
        _initial: &skidpad::control::Measurement,
    ) -> Box<dyn Controller> {
        Python::attach(|py| {
            let obj = self.obj.bind(py);
            // A fresh run: the object's own state starts again, where it says how.
            let failure = match obj.hasattr("reset") {
                Ok(true) => obj.call_method0("reset").err().map(|e| describe(py, &e)),
                _ => None,
            };
            Box::new(PythonController {
                obj: self.obj.clone_ref(py),
                signal: self.signal,
                failure,
                interrupt: self.interrupt.clone(),
            }) as Box<dyn Controller>
        })
    }

    fn knobs(&self) -> Vec<Knob> {
        Python::attach(|py| {
            let obj = self.obj.bind(py);
            self.params
                .iter()
                .map(|(name, low, high)| Knob {
                    name: name.clone(),
                    low: *low,
                    high: *high,
                    value: obj
                        .getattr(name.as_str())
                        .and_then(|v| v.extract::<f64>())
                        .unwrap_or(f64::NAN),
                })
                .collect()
        })
    }

    fn set_knob(&self, name: &str, value: f64) -> Result<(), String> {
        Python::attach(|py| {
            self.obj
                .bind(py)
                .setattr(name, value)
                .map_err(|e| describe(py, &e))
        })
    }
}

/// One run's law: calls `obj.control(m, r, dt)` with the GIL held.
struct PythonController {
    obj: Py<PyAny>,
    signal: Signal,
    failure: Option<String>,
    interrupt: Interrupt,
}

impl Controller for PythonController {
    fn control(
        &mut self,
        m: &skidpad::control::Measurement,
        r: &skidpad::control::ReferenceSample,
        dt: f64,
    ) -> ControlOutput {
        let result = Python::attach(|py| -> Result<[f64; 2], String> {
            let call = || -> PyResult<[f64; 2]> {
                let m = Py::new(py, Measurement { inner: *m })?;
                let r = Py::new(
                    py,
                    ReferenceSample {
                        t: m.borrow(py).inner.t,
                        inner: *r,
                    },
                )?;
                let out = self.obj.bind(py).call_method1("control", (m, r, dt))?;
                command_of(&out)
            };
            call().map_err(|e| {
                if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                    // Python ran its Ctrl-C handler inside `control`: the window closes on it.
                    let why = "interrupted (KeyboardInterrupt)".to_string();
                    lock(&self.interrupt).get_or_insert(e);
                    why
                } else {
                    describe(py, &e)
                }
            })
        });
        let value = result.unwrap_or_else(|why| {
            self.failure.get_or_insert(why);
            [0.0; 2]
        });
        match self.signal {
            Signal::Torque => ControlOutput::command(Command::Torque(value)),
            Signal::Velocity => ControlOutput {
                velocity_command: Some(value),
                ..ControlOutput::command(Command::Velocity(value))
            },
        }
    }

    fn retune(&mut self, _s: &skidpad::scenario::Scenario) {}

    fn failure(&mut self) -> Option<String> {
        self.failure.take()
    }
}

fn lock(interrupt: &Interrupt) -> std::sync::MutexGuard<'_, Option<PyErr>> {
    interrupt.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Opens the window until it is closed; the `skidpad.open` wrapper checks the thread.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None))]
pub fn open(
    py: Python<'_>,
    scenario: &Scenario,
    controller: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    guard(|| {
        let caught: Interrupt = Arc::default();
        let user: Option<Arc<dyn UserLaw>> = match controller {
            Some(obj) => Some(Arc::new(PythonLaw::new(
                obj,
                &scenario.inner,
                caught.clone(),
            )?)),
            None => None,
        };
        let scenario = scenario.inner.clone();
        // The window runs on this (Python's main) thread, where Python handles signals: a
        // Ctrl-C closes it with its session saved, and is raised once it has closed.
        let interrupted = || {
            let mut caught = lock(&caught);
            if caught.is_none()
                && let Err(e) = Python::attach(|py| py.check_signals())
            {
                *caught = Some(e);
            }
            caught.is_some()
        };
        let closed = py
            .detach(|| skidpad::app::open_with(scenario, user, &interrupted))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let signal = lock(&caught).take();
        match (closed, signal) {
            (Closed::Interrupted(message), Some(e)) => {
                eprintln!("skidpad: {message}");
                e.value(py).setattr("rescued", message)?;
                Err(e)
            }
            _ => Ok(()),
        }
    })
}
