//! `skidpad.Scenario`, `skidpad.scenarios()` and `skidpad.keys()`: scenarios loaded, overridden
//! and validated by the library, with the CLI's messages; the parameter table read from Rust.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use skidpad::scenario::{self, BUILTIN, Kinds, catalog};

use crate::errors::{guard, scenario_error, warn_all};
use crate::values::{self, json_to_python, overrides_of};

/// A validated scenario: a built-in name, a TOML file or TOML text, with `set` overrides applied
/// as `skidpad run --set` applies them.
///
/// `Scenario("ellipse_ice", set={"terrain.patches.0.mu": 0.08})`, `Scenario("my.toml")`,
/// `Scenario(toml="...")`. Bad input raises `skidpad.ScenarioError` naming the key and what
/// is allowed.
#[pyclass(module = "skidpad", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: scenario::Scenario,
}

#[pymethods]
impl Scenario {
    #[new]
    #[pyo3(signature = (source=None, *, set=None, toml=None))]
    fn new(
        py: Python<'_>,
        source: Option<std::path::PathBuf>,
        set: Option<&Bound<'_, PyDict>>,
        toml: Option<&str>,
    ) -> PyResult<Self> {
        guard(|| {
            let overrides = overrides_of(set)?;
            let loaded = match (source, toml) {
                (Some(source), None) => scenario::load(&source.to_string_lossy(), &overrides),
                (None, Some(text)) => scenario::parse("toml text", text, &overrides),
                (None, None) => scenario::parse("defaults", "", &overrides),
                (Some(_), Some(_)) => {
                    return Err(scenario_error(
                        "Scenario: give a built-in name or a path, or toml= text, not both",
                    ));
                }
            };
            let inner = loaded.map_err(scenario_error)?;
            warn_all(py, &inner.warnings())?;
            Ok(Self { inner })
        })
    }

    /// The value of a dotted key, as the run uses it: `sc["dt"]`, `sc["controller.omega_o"]`,
    /// `sc["terrain.patches.0.mu"]`. A key the scenario leaves unset gives the parameter table's
    /// default for its kinds, or None where that default is "none" (`controller.rate`: a sample
    /// every step); only a key that no scenario has (see `skidpad.keys()`) raises.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        guard(|| match self.inner.value(key).map_err(scenario_error)? {
            Some(value) => values::to_python(py, &value),
            None => Ok(py.None().into_bound(py)),
        })
    }

    /// A copy with more overrides: `sc.with_set({"controller.omega_o": 30.0})`.
    fn with_set(&self, py: Python<'_>, set: &Bound<'_, PyDict>) -> PyResult<Self> {
        guard(|| {
            let overrides = overrides_of(Some(set))?;
            let inner = self
                .inner
                .with_overrides(&overrides)
                .map_err(scenario_error)?;
            warn_all(py, &inner.warnings())?;
            Ok(Self { inner })
        })
    }

    /// The scenario as a TOML file holds it (every value that runs).
    fn to_toml(&self) -> PyResult<String> {
        guard(|| self.inner.to_toml().map_err(scenario_error))
    }

    /// The scenario as versioned text: what its file and edits wrote and which keys the user
    /// set, for another process. `Scenario.from_state` reads it back; pickling uses it.
    fn to_state(&self) -> PyResult<String> {
        guard(|| self.inner.to_state().map_err(scenario_error))
    }

    /// The scenario that `to_state` wrote, equal to it, edits included. Text of another
    /// skidpad version raises `ScenarioError`, which says to pass `to_toml()` instead.
    #[staticmethod]
    fn from_state(state: &str) -> PyResult<Self> {
        guard(|| {
            let inner = scenario::Scenario::from_state(state).map_err(scenario_error)?;
            Ok(Self { inner })
        })
    }

    /// Pickles (and deep-copies) as its state text: Ray, Dask, joblib and `multiprocessing`
    /// take a Scenario as an argument.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_state = slf.get_type().getattr("from_state")?;
        Ok((from_state, (slf.get().to_state()?,)))
    }

    /// Equal when every value that runs, the file's keys and the user's edits are.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// What it shows, in a sentence or two.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// Simulated duration [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    /// Plant step [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// Control period [s]: one command is held this long.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }

    /// The kinds: `{"robot": ..., "plant": ..., "controller": ..., "reference": ...}`.
    #[getter]
    fn kinds(&self) -> std::collections::BTreeMap<&'static str, &'static str> {
        kinds_map(Kinds::of(&self.inner))
    }

    fn __repr__(&self) -> String {
        let k = Kinds::of(&self.inner);
        format!(
            "Scenario({:?}: {} on the {} plant, {}, {} s at dt = {} s)",
            self.inner.name,
            k.robot.name(),
            k.plant.name(),
            k.controller.name(),
            self.inner.duration,
            self.inner.dt
        )
    }
}

/// The kind names of `k`.
fn kinds_map(k: Kinds) -> std::collections::BTreeMap<&'static str, &'static str> {
    [
        ("robot", k.robot.name()),
        ("plant", k.plant.name()),
        ("controller", k.controller.name()),
        ("reference", k.reference.name()),
    ]
    .into_iter()
    .collect()
}

/// The names of the built-in scenarios, in the order `skidpad scenarios` lists them.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    BUILTIN.iter().map(|(name, _)| *name).collect()
}

/// The parameter table as a list of dicts (key, for, default, min, max, unit, live, meaning),
/// as `skidpad keys --json` prints it: every row, or those that `scenario`, or the kinds named,
/// read.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, robot=None, plant=None, controller=None, reference=None))]
pub fn keys<'py>(
    py: Python<'py>,
    scenario: Option<&Scenario>,
    robot: Option<&str>,
    plant: Option<&str>,
    controller: Option<&str>,
    reference: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let kinds = match scenario {
            Some(s) => Some(Kinds::of(&s.inner)),
            None => catalog::kinds_named(&[
                ("robot", robot),
                ("plant", plant),
                ("controller", controller),
                ("reference", reference),
            ])
            .map_err(scenario_error)?,
        };
        json_to_python(py, &catalog::json(kinds))
    })
}
