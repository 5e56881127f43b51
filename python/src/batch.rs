//! `skidpad.Batch`'s engine: N runs stepped together on Rust threads, each exactly the run it
//! would be alone (the runs share nothing, so the thread count cannot change a bit).

use std::sync::atomic::Ordering;
use std::sync::{Mutex, MutexGuard, PoisonError};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;

use skidpad::sim::Selection;

use crate::engine::Runner;
use crate::env::{Outcome, Rules, observation};
use crate::errors::guard;
use crate::measurement::{MEASUREMENT_FIELDS, Measurement, REFERENCE_FIELDS, ReferenceSample};
use crate::run::result_of;
use crate::scenario::Scenario;
use crate::signals::interruptible;
use crate::sim::{external_signal, signal_name};
use skidpad::scenario::Signal;

/// What `_Batch.env_step` returns.
type VectorStep<'py> = (
    Bound<'py, numpy::PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

/// N runs on a pool of Rust threads.
#[pyclass(module = "skidpad._skidpad", name = "_Batch")]
pub struct Batch {
    scenarios: Vec<skidpad::scenario::Scenario>,
    external: Option<Signal>,
    pool: rayon::ThreadPool,
    runners: Mutex<Vec<Runner>>,
}

impl Batch {
    fn runners(&self) -> MutexGuard<'_, Vec<Runner>> {
        self.runners.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The runs at t = 0; a stepped run keeps no log (its `rows` are the latest only).
    fn fresh(&self) -> Vec<Runner> {
        self.scenarios
            .iter()
            .map(|s| Runner::new(s, self.external, None))
            .collect()
    }

    fn measurements<'py>(py: Python<'py>, runners: &[Runner]) -> Bound<'py, PyArray2<f64>> {
        let values: Vec<f64> = runners
            .iter()
            .flat_map(|r| Measurement::values(r.sim().measurement()))
            .collect();
        matrix(py, values, MEASUREMENT_FIELDS.len())
    }
}

/// A row-major (N, width) float64 array.
fn matrix<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> Bound<'py, PyArray2<f64>> {
    let rows = values.len() / width;
    Array2::from_shape_vec((rows, width), values)
        .map(|a| a.into_pyarray(py))
        .unwrap_or_else(|_| Array2::<f64>::zeros((0, width)).into_pyarray(py))
}

#[pymethods]
impl Batch {
    #[new]
    #[pyo3(signature = (scenarios, controller=None, threads=None, command=None))]
    fn new(
        scenarios: Vec<PyRef<'_, Scenario>>,
        controller: Option<&str>,
        threads: Option<usize>,
        command: Option<&str>,
    ) -> PyResult<Self> {
        guard(|| {
            if scenarios.is_empty() {
                return Err(PyValueError::new_err("Batch: give at least one scenario"));
            }
            if threads == Some(0) {
                return Err(PyValueError::new_err(
                    "threads: at least 1 (None: one per core)",
                ));
            }
            let mut builder = rayon::ThreadPoolBuilder::new();
            if let Some(n) = threads {
                builder = builder.num_threads(n);
            }
            let pool = builder
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?;
            let signals: Vec<Option<Signal>> = scenarios
                .iter()
                .map(|s| external_signal(&s.inner, controller, command))
                .collect::<PyResult<_>>()?;
            if signals.windows(2).any(|w| w[0] != w[1]) {
                return Err(PyValueError::new_err(
                    "Batch: the runs give different commands (torques and velocities): give \
                     command=\"torque\" or \"velocity\", or batch them apart",
                ));
            }
            let mut batch = Self {
                scenarios: scenarios.iter().map(|s| s.inner.clone()).collect(),
                external: signals[0],
                pool,
                runners: Mutex::new(Vec::new()),
            };
            let runners = batch.fresh();
            batch.runners = Mutex::new(runners);
            Ok(batch)
        })
    }

    /// Starts every run again at t = 0; returns the first measurements, shape (N, 10).
    fn reset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let fresh = self.fresh();
        let m = Self::measurements(py, &fresh);
        *self.runners() = fresh;
        m
    }

    /// Starts run `i` again at t = 0, with `scenario` if given; returns its first measurement.
    #[pyo3(signature = (i, scenario=None))]
    fn reset_one(
        &mut self,
        i: usize,
        scenario: Option<PyRef<'_, Scenario>>,
    ) -> PyResult<Measurement> {
        guard(|| {
            if i >= self.scenarios.len() {
                return Err(PyIndexError::new_err(format!(
                    "run {i}: the batch has {} runs",
                    self.scenarios.len()
                )));
            }
            if let Some(s) = scenario {
                self.scenarios[i] = s.inner.clone();
            }
            let fresh = Runner::new(&self.scenarios[i], self.external, None);
            let m = *fresh.sim().measurement();
            self.runners()[i] = fresh;
            Ok(Measurement { inner: m })
        })
    }

    /// Advances every run that is not done by one control period, on the pool, and returns the
    /// measurements at the next control sample, shape (N, 10) (`skidpad.MEASUREMENT_FIELDS`).
    /// With `controller="external"`, `commands` has shape (N, 2), one command per run;
    /// `active` (N flags) leaves the runs it marks false where they are.
    #[pyo3(signature = (commands=None, active=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        commands: Option<PyReadonlyArray2<'py, f64>>,
        active: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let n = self.scenarios.len();
            let active = active.unwrap_or_else(|| vec![true; n]);
            if active.len() != n {
                return Err(PyValueError::new_err(format!(
                    "active: {n} flags expected, got {}",
                    active.len()
                )));
            }
            let commands: Vec<Option<[f64; 2]>> = match (self.external.is_some(), commands) {
                (true, Some(u)) => {
                    let u = u.as_array();
                    if u.shape() != [n, 2] {
                        return Err(PyValueError::new_err(format!(
                            "commands: shape ({n}, 2) expected, got {:?}",
                            u.shape()
                        )));
                    }
                    u.rows().into_iter().map(|r| Some([r[0], r[1]])).collect()
                }
                (true, None) => {
                    return Err(PyTypeError::new_err(
                        "step(commands): this batch takes your commands, shape (N, 2)",
                    ));
                }
                (false, Some(_)) => {
                    return Err(PyTypeError::new_err(
                        "step(): this batch runs the scenarios' own controllers",
                    ));
                }
                (false, None) => vec![None; n],
            };
            let mut runners = self.runners();
            let runners_ref: &mut Vec<Runner> = &mut runners;
            py.detach(|| {
                self.pool.install(|| {
                    runners_ref
                        .par_iter_mut()
                        .zip(commands)
                        .zip(active)
                        .filter(|(_, on)| *on)
                        .for_each(|((r, c), _)| {
                            // A divergence is kept in the run (see `diverged`).
                            let _ = r.step(c);
                        });
                });
            });
            Ok(Self::measurements(py, &runners))
        })
    }

    /// One step of a vector environment (`skidpad.gym.SkidpadVectorEnv`) in one call, the GIL
    /// released: the runs in `resets` start again with their new scenarios (the autoreset),
    /// every other run takes its row of the normalised `actions` (N, 2) under `rules`. Returns
    /// the observations (N, 9) float32, rewards (N,), terminated (N,) and truncated (N,); a
    /// run that was reset reads its first observation, reward 0 and neither flag.
    fn env_step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        rules: &Rules,
        resets: Vec<(usize, PyRef<'py, Scenario>)>,
    ) -> PyResult<VectorStep<'py>> {
        guard(|| {
            let n = self.scenarios.len();
            let u = actions.as_array();
            if u.shape() != [n, 2] || self.external != Some(Signal::Torque) {
                return Err(PyValueError::new_err(format!(
                    "env_step: actions of shape ({n}, 2) for a batch of torque-driven runs, got \
                     {:?}",
                    u.shape()
                )));
            }
            let mut fresh = vec![false; n];
            for (i, scenario) in &resets {
                if *i >= n {
                    return Err(PyIndexError::new_err(format!(
                        "reset {i}: the batch has {n} runs"
                    )));
                }
                self.scenarios[*i] = scenario.inner.clone();
                fresh[*i] = true;
            }
            let actions: Vec<[f64; 2]> = u.rows().into_iter().map(|r| [r[0], r[1]]).collect();
            let (scenarios, external, rules) = (&self.scenarios, self.external, *rules);
            let mut runners = self.runners();
            let runners_ref: &mut Vec<Runner> = &mut runners;
            let outcomes: Vec<Outcome> = py.detach(|| {
                self.pool.install(|| {
                    runners_ref
                        .par_iter_mut()
                        .enumerate()
                        .map(|(i, r)| {
                            if fresh[i] {
                                *r = Runner::new(&scenarios[i], external, None);
                                let sim = r.sim();
                                return Outcome {
                                    observation: observation(
                                        sim.measurement(),
                                        &sim.reference_now(),
                                    ),
                                    reward: 0.0,
                                    terminated: false,
                                    truncated: false,
                                };
                            }
                            let mut outcome = rules.step(r, actions[i]).0;
                            // As NumPy's nan_to_num: a vector env's rewards stay finite.
                            outcome.reward = match outcome.reward {
                                x if x.is_nan() => 0.0,
                                x => x.clamp(f64::MIN, f64::MAX),
                            };
                            outcome
                        })
                        .collect()
                })
            });
            let observations: Vec<f32> = outcomes.iter().flat_map(|o| o.observation).collect();
            let observations = Array2::from_shape_vec((n, 9), observations)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py);
            Ok((
                observations,
                outcomes
                    .iter()
                    .map(|o| o.reward)
                    .collect::<Vec<_>>()
                    .into_pyarray(py),
                outcomes
                    .iter()
                    .map(|o| o.terminated)
                    .collect::<Vec<_>>()
                    .into_pyarray(py),
                outcomes
                    .iter()
                    .map(|o| o.truncated)
                    .collect::<Vec<_>>()
                    .into_pyarray(py),
            ))
        })
    }

    /// The references at each run's next control sample, shape (N, 8)
    /// (`skidpad.REFERENCE_FIELDS`).
    fn reference<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let runners = self.runners();
        let values: Vec<f64> = runners
            .iter()
            .flat_map(|r| ReferenceSample::values(r.sim().time(), &r.sim().reference_now()))
            .collect();
        matrix(py, values, REFERENCE_FIELDS.len())
    }

    /// The named columns of each run's latest row, shape (N, len(columns)); NaN before the
    /// first step and where a quantity does not apply. Truth, for rewards and plots.
    fn rows<'py>(
        &self,
        py: Python<'py>,
        columns: Vec<String>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let picked: Vec<usize> = columns
                .iter()
                .map(|name| {
                    skidpad::sim::Column::from_name(name)
                        .map(|c| c as usize)
                        .ok_or_else(|| {
                            crate::errors::scenario_error(format!(
                                "columns: no column `{name}`; the columns are {}",
                                skidpad::sim::COLUMNS.join(", ")
                            ))
                        })
                })
                .collect::<PyResult<_>>()?;
            let runners = self.runners();
            let values: Vec<f64> = runners
                .iter()
                .flat_map(|r| {
                    let cells = r.last_row().map(|row| row.cells());
                    picked
                        .iter()
                        .map(move |&i| cells.and_then(|c| c[i]).unwrap_or(f64::NAN))
                })
                .collect();
            Ok(matrix(py, values, picked.len().max(1)))
        })
    }

    /// The measurements now, shape (N, 10).
    fn measurement<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Self::measurements(py, &self.runners())
    }

    /// Runs every scenario from t = 0 to its end on the pool, logging every row, apart from
    /// the runs that `step` advances; one (summary, columns) per run, as `run`'s. A Ctrl-C
    /// raises `KeyboardInterrupt` with those of the rows so far in its `partial`.
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guard(|| {
            if self.external.is_some() {
                return Err(PyTypeError::new_err(
                    "run(): a batch with controller=\"external\" is stepped with step(commands)",
                ));
            }
            let selection = Selection::default();
            let mut runs: Vec<Runner> = self
                .scenarios
                .iter()
                .map(|s| Runner::new(s, None, Some(&selection)))
                .collect();
            let runs_ref = &mut runs;
            // A Ctrl-C stops every run between steps; each keeps its rows so far.
            let ((), signal) = interruptible(py, |stop| {
                self.pool.install(|| {
                    runs_ref.par_iter_mut().for_each(|r| {
                        // A divergence is in the run's summary.
                        let _ = r.run_to_end(|| !stop.load(Ordering::Relaxed));
                    });
                });
            });
            let list = PyList::empty(py);
            for runner in runs {
                list.append(result_of(py, runner)?)?;
            }
            match signal {
                None => Ok(list),
                Some(e) => {
                    e.value(py).setattr("partial", list)?;
                    Err(e)
                }
            }
        })
    }

    /// True for each run that is done (its end, or a divergence), shape (N,).
    #[getter]
    fn done<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let flags: Vec<bool> = self.runners().iter().map(Runner::done).collect();
        flags.into_pyarray(py)
    }

    /// For each run, the divergence that stopped it (its message), or None.
    #[getter]
    fn diverged(&self) -> Vec<Option<String>> {
        self.runners()
            .iter()
            .map(|r| r.diverged().map(ToString::to_string))
            .collect()
    }

    /// The time of each run's next step [s], shape (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t: Vec<f64> = self.runners().iter().map(|r| r.sim().time()).collect();
        t.into_pyarray(py)
    }

    /// The number of threads on the pool.
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// "torque" or "velocity" for each run: what its command is.
    #[getter]
    fn command_kinds(&self) -> Vec<&'static str> {
        self.runners()
            .iter()
            .map(|r| signal_name(r.signal()))
            .collect()
    }

    /// The number of runs.
    fn __len__(&self) -> usize {
        self.scenarios.len()
    }
}
