//! How big a run is before it starts: its steps, an estimate of its time and of its CSV, and a
//! refusal past a limit unless `--force`, so that a typo in `dt` or `duration` does not start a
//! nine-hour run or fill a disk.

use anyhow::anyhow;

use skidpad::scenario::{PlantKind, Scenario};

use super::CliError;

/// Steps per second measured for one core (docs/maintainers.md, "Measured figures"): the ideal
/// plants and the rapier plant.
const IDEAL_STEPS_PER_S: f64 = 1.4e6;
const RAPIER_STEPS_PER_S: f64 = 2.5e5;
/// Bytes per CSV row of all columns: 578 for `seed000_s1` on the ideal plant (the writer
/// benchmark), 853 for `ellipse_ice` on rapier, whose wheel, slip and sensor columns are filled
/// (21.3 MB for 25 001 rows, 2026-12-22).
const IDEAL_CSV_BYTES_PER_ROW: f64 = 578.0;
const RAPIER_CSV_BYTES_PER_ROW: f64 = 853.0;
/// Past these a run needs `--force`.
const MAX_SECONDS: f64 = 3600.0;
const MAX_CSV_BYTES: f64 = 20e9;

/// The size of one run.
pub struct RunSize {
    /// Steps, with the row at t = duration.
    pub steps: u64,
    /// Estimated wall time on one core [s].
    pub seconds: f64,
    /// Estimated CSV size [bytes], keeping every `every`-th row.
    pub csv_bytes: f64,
}

impl RunSize {
    /// The size of `s` with every `every`-th row written.
    pub fn of(s: &Scenario, every: u64) -> Self {
        let steps = (s.duration / s.dt).round() as u64 + 1;
        let (rate, row_bytes) = match s.plant.kind {
            PlantKind::Ideal => (IDEAL_STEPS_PER_S, IDEAL_CSV_BYTES_PER_ROW),
            PlantKind::Rapier => (RAPIER_STEPS_PER_S, RAPIER_CSV_BYTES_PER_ROW),
        };
        Self {
            steps,
            seconds: steps as f64 / rate,
            csv_bytes: steps as f64 / every.max(1) as f64 * row_bytes,
        }
    }

    /// "20001 steps, about 0.014 s, CSV about 8.8 MB".
    pub fn describe(&self) -> String {
        format!(
            "{} steps, about {} of simulation, a full CSV about {}",
            self.steps,
            duration(self.seconds),
            bytes(self.csv_bytes)
        )
    }

    /// Refuses a run past the limits unless `force`; `csv` says whether a CSV is written.
    pub fn check(&self, csv: bool, force: bool) -> Result<(), CliError> {
        let too_long = self.seconds > MAX_SECONDS;
        let too_big = csv && self.csv_bytes > MAX_CSV_BYTES;
        if force || !(too_long || too_big) {
            return Ok(());
        }
        Err(CliError::BadInput(anyhow!(
            "this run is {}: past the limit of {} or a {} CSV. Check duration and dt, thin the \
             CSV with --every N, or add --force to run it anyway",
            self.describe(),
            duration(MAX_SECONDS),
            bytes(MAX_CSV_BYTES)
        )))
    }
}

fn duration(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.2} s")
    } else if s < 3600.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn bytes(b: f64) -> String {
    match b {
        b if b < 1e6 => format!("{:.0} kB", b / 1e3),
        b if b < 1e9 => format!("{:.1} MB", b / 1e6),
        b => format!("{:.1} GB", b / 1e9),
    }
}
