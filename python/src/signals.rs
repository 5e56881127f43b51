//! Long calls that Ctrl-C can stop: the work runs off the GIL on a thread of its own (and its
//! rayon pool), while the calling thread, Python's main thread where signals are handled, looks
//! for a pending signal every few milliseconds and raises the work's stop flag when one comes.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the calling thread looks for a signal.
const WATCH: Duration = Duration::from_millis(5);

/// Runs `work` with the GIL released, handing it a flag that turns true once Python has a
/// signal to raise (a Ctrl-C); returns what the work returns and that signal's exception. A
/// panic in the work reaches the caller as a panic (and `errors::guard` turns it into
/// `InternalError`).
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> (T, Option<PyErr>) {
    let stop = AtomicBool::new(false);
    let stop = &stop;
    py.detach(|| {
        std::thread::scope(|scope| {
            let (finished, is_finished) = mpsc::channel::<()>();
            let worker = scope.spawn(move || {
                let out = work(stop);
                let _ = finished.send(());
                out
            });
            let mut signal = None;
            // Ends on the worker's message, or on its panic (the sender is dropped unsent).
            while let Err(RecvTimeoutError::Timeout) = is_finished.recv_timeout(WATCH) {
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
            match worker.join() {
                Ok(out) => (out, signal),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    })
}
