//! Frames of a `Sim` as `skidpad shot` draws them, for Gymnasium's `render_mode="rgb_array"`:
//! the same offscreen renderer and drawing code, on one GPU device opened at the first frame.

use std::sync::{Mutex, PoisonError};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use skidpad::app::Shooter;
use skidpad::sim::{RunLog, Session};

use crate::errors::{guard, scenario_error};
use crate::sim::Sim;

/// What a run's frames are drawn from: the rows kept of its episode (for the trail and the
/// plots) and the renderer.
#[pyclass(module = "skidpad._skidpad", name = "_Frames")]
pub struct Frames {
    track: Mutex<Option<RunLog>>,
    shooter: Mutex<Option<Shooter>>,
}

#[pymethods]
impl Frames {
    #[new]
    fn new() -> Self {
        Self {
            track: Mutex::new(None),
            shooter: Mutex::new(None),
        }
    }

    /// Keeps `sim`'s latest row (a new episode when `sim` is at its first row).
    fn keep(&self, sim: &Sim) {
        let runner = sim.runner();
        let mut track = self.track.lock().unwrap_or_else(PoisonError::into_inner);
        let scenario = runner.sim().scenario();
        let log = track.get_or_insert_with(|| RunLog::new(scenario));
        if let Some(row) = runner.last_row() {
            if log.history().last().is_some_and(|last| last.t >= row.t) {
                *log = RunLog::new(scenario);
            }
            log.keep(*row);
        }
    }

    /// Forgets the episode's rows.
    fn clear(&self) {
        *self.track.lock().unwrap_or_else(PoisonError::into_inner) = None;
    }

    /// The frame of `sim` now, `width` × `height` pixels, as an (height, width, 3) uint8 array:
    /// the scene, and the overlay with its plots where `plots`.
    fn render<'py>(
        &self,
        py: Python<'py>,
        sim: &Sim,
        width: u32,
        height: u32,
        plots: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
                return Err(scenario_error(format!(
                    "render size {width} × {height} px: allowed 16 to 8192 each"
                )));
            }
            let copy = sim.runner().sim().try_clone().map_err(scenario_error)?;
            let track = self
                .track
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .clone()
                .unwrap_or_else(|| RunLog::new(copy.scenario()));
            let mut session = Session::resume(copy, track);
            let mut opened = self.shooter.lock().unwrap_or_else(PoisonError::into_inner);
            let shooter = match opened.take() {
                Some(shooter) => opened.insert(shooter),
                None => opened.insert(py.detach(Shooter::new).map_err(|e| {
                    PyRuntimeError::new_err(format!("render: no GPU adapter for frames: {e}"))
                })?),
            };
            let image = py
                .detach(|| shooter.render(&mut session, [width, height], plots))
                .map_err(|e| PyRuntimeError::new_err(format!("render: {e}")))?;
            let rgb: Vec<u8> = image
                .pixels()
                .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
                .collect();
            let shape = [height as usize, width as usize, 3];
            Ok(PyArray1::from_vec(py, rgb).reshape(shape)?.into_any())
        })
    }
}
