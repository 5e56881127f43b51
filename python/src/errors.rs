//! The exceptions a caller sees: bad input, a divergence, and (never, we hope) a bug; a Rust
//! panic becomes `InternalError` rather than pyo3's `PanicException`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    skidpad,
    ScenarioError,
    PyValueError,
    "A scenario, key or value that skidpad refuses; the message is the CLI's, naming the key \
     and what is allowed."
);
create_exception!(
    skidpad,
    Diverged,
    PyRuntimeError,
    "The run left its sane bounds (or a controller failed): `.t` [s], `.quantity`, `.value`; \
     from `skidpad.run`, `.result` holds the rows up to it."
);
create_exception!(
    skidpad,
    InternalError,
    PyRuntimeError,
    "A bug in skidpad (a Rust panic); please report it with the call that raised it."
);

/// The `ScenarioError` of a scenario error (or any refusal of input).
pub fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// The `Diverged` of a divergence, with its time, quantity and value as attributes.
pub fn diverged(py: Python<'_>, d: &skidpad::sim::Divergence) -> PyErr {
    let err = Diverged::new_err(d.to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail but for memory.
    let _ = value.setattr("t", d.t);
    let _ = value.setattr("quantity", d.quantity);
    let _ = value.setattr("value", d.value);
    let _ = value.setattr("cause", d.cause.clone());
    err
}

/// Runs `f`, turning a panic into `InternalError` so that none reaches Python as
/// `PanicException`.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("(no message)");
        Err(InternalError::new_err(format!(
            "internal error in skidpad: {what}; please report it"
        )))
    })
}

/// Issues each of a scenario's `warnings` as a Python `UserWarning` at the caller's line: the
/// CLI's warnings, for keys the user set that the scenario's kinds do not read.
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for warning in warnings {
        let text = std::ffi::CString::new(warning.replace('\0', " ")).unwrap_or_default();
        PyErr::warn(py, &category, &text, 2)?;
    }
    Ok(())
}
