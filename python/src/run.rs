//! `skidpad.run`: a whole run in Rust with the GIL released, returned as the summary of
//! `skidpad run --json` and the CSV's columns as float64 arrays.

use std::sync::atomic::Ordering;

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyList;

use skidpad::sim::Selection;

use crate::engine::Runner;
use crate::errors::{diverged, guard, scenario_error};
use crate::scenario::Scenario;
use crate::signals::interruptible;
use crate::values::json_to_python;

/// The selection of `columns` and `every`, refused with the CLI's words.
pub fn selection_of(columns: Option<Vec<String>>, every: u64) -> PyResult<Selection> {
    Selection::parse(columns.map(|c| c.join(",")).as_deref(), every).map_err(|e| {
        scenario_error(
            e.replace("--columns", "columns")
                .replace("--every", "every"),
        )
    })
}

/// A finished run as (summary, [(column, array)]), in the order of the CSV.
pub fn result_of<'py>(py: Python<'py>, runner: Runner) -> PyResult<Bound<'py, PyAny>> {
    let summary = json_to_python(py, &runner.summary_json())?;
    let columns = PyList::empty(py);
    for (column, values) in runner.into_columns() {
        columns.append((column.name(), values.into_pyarray(py)))?;
    }
    Ok((summary, columns).into_pyobject(py)?.into_any())
}

/// Runs a scenario to its end in Rust; the `skidpad.run` wrapper makes the result. A divergence
/// or a signal (Ctrl-C) raises, with the rows so far in the exception's `partial`.
#[pyfunction]
#[pyo3(signature = (scenario, columns=None, every=1, metric_from=None))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    columns: Option<Vec<String>>,
    every: u64,
    metric_from: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let selection = selection_of(columns, every)?;
        let scenario = match metric_from {
            Some(t) => scenario
                .inner
                .with_overrides(&[format!("metric_from={t:?}")])
                .map_err(scenario_error)?,
            None => scenario.inner.clone(),
        };
        let mut runner = Runner::new(&scenario, None, Some(&selection));
        // A Ctrl-C (or any signal Python handles) stops the run between steps.
        let (outcome, signal) = interruptible(py, |stop| {
            runner.run_to_end(|| !stop.load(Ordering::Relaxed))
        });
        let error = match signal {
            Some(e) => Some(e),
            None => outcome.err().map(|d| diverged(py, &d)),
        };
        let result = result_of(py, runner)?;
        match error {
            None => Ok(result),
            Some(e) => {
                e.value(py).setattr("partial", result)?;
                Err(e)
            }
        }
    })
}
