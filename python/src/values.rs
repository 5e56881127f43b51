//! Values between Python and the scenario's TOML tree: a `set={key: value}` entry becomes the
//! `key=value` override the CLI's `--set` takes, and a scenario value comes back as a Python one.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::scenario_error;

/// The TOML value of a Python number, bool, string or list of them.
fn to_toml(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return match value.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(scenario_error(format!(
                "{key}: {value} is too large for a 64-bit integer"
            ))),
        };
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> =
            value.try_iter()?.map(|item| to_toml(key, &item?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    // numpy scalars and other numbers: anything that converts to a float.
    match value.extract::<f64>() {
        Ok(f) => Ok(toml::Value::Float(f)),
        Err(_) => Err(scenario_error(format!(
            "{key}: a value of type {} cannot be set: give a number, bool, string or list",
            value.get_type().name()?
        ))),
    }
}

/// `key=value` as `--set` takes it.
pub fn override_of(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if key.contains('=') || key.trim().is_empty() {
        return Err(scenario_error(format!(
            "{key:?}: a key is a dotted path such as controller.omega_o"
        )));
    }
    Ok(format!("{key}={}", to_toml(key, value)?))
}

/// The overrides of a `{key: value}` mapping, in its order.
pub fn overrides_of(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    set.iter()
        .map(|(key, value)| {
            let key: String = key
                .extract()
                .map_err(|_| scenario_error(format!("set: the key {key} is not a string")))?;
            override_of(&key, &value)
        })
        .collect()
}

/// A TOML value as Python: numbers, bools, strings, lists and dicts.
pub fn to_python<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// A JSON value as Python, through the `json` module (exact for every number).
pub fn json_to_python<'py>(
    py: Python<'py>,
    value: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?
        .call_method1("loads", (value.to_string(),))
}
