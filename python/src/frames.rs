//! Frames of a `Sim` as `skidpad shot` draws them, for Gymnasium's `render_mode="rgb_array"`:
//! the same offscreen renderer and drawing code, on one GPU device opened at the first frame;
//! and for `render_mode="human"`, a window of its own that shows the run as it is stepped.

use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use skidpad::app::{Shooter, Watch};
use skidpad::sim::{Row, RunLog, Session};

use crate::errors::{guard, scenario_error};
use crate::sim::Sim;

/// The shortest wall time between two frames sent to a window (60 a second) [s].
const WINDOW_FRAME: Duration = Duration::from_micros(16_667);

/// What a run's frames are drawn from: the rows kept of its episode (for the trail and the
/// plots) with the episode's number, the renderer with the session it last drew, and the window.
#[pyclass(module = "skidpad._skidpad", name = "_Frames")]
pub struct Frames {
    track: Mutex<(u64, Option<RunLog>)>,
    shooter: Mutex<Option<Shooter>>,
    drawn: Mutex<Option<Drawn>>,
    window: Mutex<Option<Shown>>,
}

/// What a frame was drawn from: the episode's number and how many of its rows. The next frame
/// of the same episode takes on only the rows since, rather than a copy of them all.
#[derive(Clone, Copy)]
struct Sent {
    episode: u64,
    rows: usize,
}

/// The session the last `render` drew, and what it held.
struct Drawn {
    session: Session,
    sent: Sent,
}

/// A window, when it was last sent a frame, and what that frame held.
struct Shown {
    watch: Watch,
    at: Instant,
    sent: Sent,
}

impl Frames {
    /// A paused session on a copy of `sim` now, with the episode's rows kept so far.
    fn session_of(&self, sim: &Sim) -> PyResult<Session> {
        let copy = copy_of(sim)?;
        let track = lock(&self.track)
            .1
            .clone()
            .unwrap_or_else(|| RunLog::new(copy.scenario()));
        Ok(Session::resume(copy, track))
    }

    /// The episode kept now: its number and how many rows it has.
    fn now(&self) -> Sent {
        let track = lock(&self.track);
        Sent {
            episode: track.0,
            rows: track.1.as_ref().map_or(0, |t| t.history().len()),
        }
    }

    /// The rows kept since a frame that held `sent`, or `None` where that frame was of another
    /// episode; `sent` becomes what the episode holds now.
    fn rows_since(&self, sent: &mut Sent) -> Option<Vec<Row>> {
        let track = lock(&self.track);
        let history = track.1.as_ref().map(|t| t.history());
        let now = Sent {
            episode: track.0,
            rows: history.map_or(0, |h| h.len()),
        };
        let rows = (sent.episode == now.episode && sent.rows <= now.rows).then(|| {
            history.map_or_else(Vec::new, |h| {
                (sent.rows..now.rows).map(|i| h.row(i)).collect()
            })
        });
        *sent = now;
        rows
    }
}

/// A copy of `sim`'s simulation now, for a frame.
fn copy_of(sim: &Sim) -> PyResult<skidpad::sim::Sim> {
    sim.runner().sim().try_clone().map_err(scenario_error)
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Checks a frame size, naming the allowed range.
fn check_size(width: u32, height: u32) -> PyResult<()> {
    if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
        return Err(scenario_error(format!(
            "render size {width} × {height} px: allowed 16 to 8192 each"
        )));
    }
    Ok(())
}

#[pymethods]
impl Frames {
    #[new]
    fn new() -> Self {
        Self {
            track: Mutex::new((0, None)),
            shooter: Mutex::new(None),
            drawn: Mutex::new(None),
            window: Mutex::new(None),
        }
    }

    /// Keeps `sim`'s latest row (a new episode when `sim` is at its first row).
    fn keep(&self, sim: &Sim) {
        let runner = sim.runner();
        let mut track = lock(&self.track);
        let (episode, kept) = &mut *track;
        let scenario = runner.sim().scenario();
        let log = kept.get_or_insert_with(|| RunLog::new(scenario));
        if let Some(row) = runner.last_row() {
            if log.history().last().is_some_and(|last| last.t >= row.t) {
                *log = RunLog::new(scenario);
                *episode += 1;
            }
            log.keep(*row);
        }
    }

    /// Forgets the episode's rows: a new episode.
    fn clear(&self) {
        let mut track = lock(&self.track);
        *track = (track.0 + 1, None);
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
            check_size(width, height)?;
            let mut drawn = lock(&self.drawn);
            let drawn = match drawn.take() {
                Some(mut last) => match self.rows_since(&mut last.sent) {
                    Some(rows) => {
                        last.session.catch_up(copy_of(sim)?, &rows);
                        drawn.insert(last)
                    }
                    None => drawn.insert(Drawn {
                        session: self.session_of(sim)?,
                        sent: last.sent,
                    }),
                },
                None => drawn.insert(Drawn {
                    session: self.session_of(sim)?,
                    sent: self.now(),
                }),
            };
            let mut opened = lock(&self.shooter);
            let shooter = match opened.take() {
                Some(shooter) => opened.insert(shooter),
                None => opened.insert(py.detach(Shooter::new).map_err(|e| {
                    PyRuntimeError::new_err(format!("render: no GPU adapter for frames: {e}"))
                })?),
            };
            let image = py
                .detach(|| shooter.render(&mut drawn.session, [width, height], plots))
                .map_err(|e| PyRuntimeError::new_err(format!("render: {e}")))?;
            let rgb: Vec<u8> = image
                .pixels()
                .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
                .collect();
            let shape = [height as usize, width as usize, 3];
            Ok(PyArray1::from_vec(py, rgb).reshape(shape)?.into_any())
        })
    }

    /// Shows `sim` in a window of its own, opened at the first call at `width` × `height`
    /// pixels: the scene alone, or the overlay with its plots where `plots`. A frame goes to the
    /// window at most every 1/60 s of wall time, unless `now`. Returns false once the window's
    /// user has closed it (nothing is shown then).
    fn show(
        &self,
        py: Python<'_>,
        sim: &Sim,
        width: u32,
        height: u32,
        plots: bool,
        now: bool,
    ) -> PyResult<bool> {
        guard(|| {
            check_size(width, height)?;
            let mut window = lock(&self.window);
            if let Some(shown) = window.as_mut() {
                if !shown.watch.is_open() {
                    return Ok(false);
                }
                if !now && shown.at.elapsed() < WINDOW_FRAME {
                    return Ok(true);
                }
                shown.at = Instant::now();
                // A new episode goes whole; the same one sends only its rows since the last frame.
                return match self.rows_since(&mut shown.sent) {
                    Some(rows) => Ok(shown.watch.catch_up(copy_of(sim)?, &rows)),
                    None => Ok(shown.watch.show(self.session_of(sim)?)),
                };
            }
            let sent = self.now();
            let session = self.session_of(sim)?;
            let watch = py
                .detach(|| Watch::open([width, height], !plots, session))
                .map_err(|e| {
                    PyRuntimeError::new_err(format!(
                        "render_mode='human': {e} (without a display, render_mode='rgb_array' \
                         gives the frames as arrays)"
                    ))
                })?;
            *window = Some(Shown {
                watch,
                at: Instant::now(),
                sent,
            });
            Ok(true)
        })
    }

    /// Closes the window, if one is open.
    fn close_window(&self) {
        *lock(&self.window) = None;
    }

    /// Frames the window has drawn of the runs it was sent (0 without a window).
    fn window_frames(&self) -> u64 {
        lock(&self.window)
            .as_ref()
            .map_or(0, |shown| shown.watch.frames())
    }
}
