//! One shutdown path for every verb that writes: SIGINT (Ctrl-C) and SIGTERM (what a batch
//! system sends at its time limit) set a flag that the work loops poll between steps. The step
//! in progress finishes, the files are closed whole (the CSV on a full line, the MCAP with its
//! summary and footer), a message says where the run stopped, and the exit code is 128 + the
//! signal's number, as a shell reports a killed process. A second signal ends the process at
//! once, for a user who does not want to wait.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;

/// The last signal that arrived (0: none), shared with the handlers.
static RECEIVED: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// A signal that asked the process to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal(i32);

impl Signal {
    /// Its name, such as `SIGINT`.
    pub fn name(self) -> &'static str {
        match self.0 {
            SIGINT => "SIGINT",
            SIGTERM => "SIGTERM",
            _ => "a signal",
        }
    }

    /// The exit code of a process that stops for it: 130 for SIGINT, 143 for SIGTERM.
    pub fn exit_code(self) -> u8 {
        u8::try_from(128 + self.0).unwrap_or(u8::MAX)
    }
}

/// Catches SIGINT and SIGTERM from now on; called by a verb before it opens its first output.
/// Before that, a signal ends the process at once, which loses nothing. Calling it again is
/// harmless.
pub fn install() -> anyhow::Result<()> {
    if RECEIVED.get().is_some() {
        return Ok(());
    }
    let received = RECEIVED.get_or_init(|| Arc::new(AtomicUsize::new(0)));
    // A second signal, of either kind, finds `already` set and takes the default action.
    let already = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        flag::register_conditional_default(signal, Arc::clone(&already))?;
        flag::register(signal, Arc::clone(&already))?;
        flag::register_usize(signal, Arc::clone(received), signal as usize)?;
    }
    Ok(())
}

/// The signal that asked the process to stop, if one has arrived since `install`.
pub fn pending() -> Option<Signal> {
    let received = RECEIVED.get()?.load(Ordering::Relaxed);
    (received != 0).then(|| Signal(i32::try_from(received).unwrap_or(SIGINT)))
}
