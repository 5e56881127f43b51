//! `skidpad._skidpad`: the Python front of skidpad (docs/model.md J), the same simulation bit
//! for bit. The pure-Python package `skidpad` wraps it; every call that simulates more than one
//! step releases the GIL.

mod batch;
mod engine;
mod env;
mod errors;
mod frames;
mod measurement;
mod run;
mod scenario;
mod signals;
mod sim;
mod state;
mod values;
mod window;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _skidpad(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("Diverged", py.get_type::<errors::Diverged>())?;
    m.add("InternalError", py.get_type::<errors::InternalError>())?;
    m.add("COLUMNS", skidpad::sim::COLUMNS.to_vec())?;
    m.add(
        "UNITS",
        skidpad::sim::Column::ALL.map(|c| c.unit()).to_vec(),
    )?;
    m.add(
        "MEASUREMENT_FIELDS",
        measurement::MEASUREMENT_FIELDS.to_vec(),
    )?;
    m.add("REFERENCE_FIELDS", measurement::REFERENCE_FIELDS.to_vec())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<measurement::Measurement>()?;
    m.add_class::<measurement::ReferenceSample>()?;
    m.add_class::<sim::Sim>()?;
    m.add_class::<state::SimState>()?;
    m.add_class::<batch::Batch>()?;
    m.add_class::<frames::Frames>()?;
    m.add_class::<env::Rules>()?;
    m.add_function(wrap_pyfunction!(scenario::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::keys, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(window::open, m)?)?;
    Ok(())
}
