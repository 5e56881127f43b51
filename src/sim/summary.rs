//! Running metrics of a run, for the CLI summary and sweeps.

use super::{Divergence, Row};
use crate::plant::SolverReport;

/// Accumulates the headline metrics of a run, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    torque_driven: bool,
    /// RMS and max errors count rows from this time on [s].
    from: f64,
    window_rows: u64,
    rows: u64,
    last_t: f64,
    final_e_pos: f64,
    sum_sq_e_pos: f64,
    max_e_pos: f64,
    saturated: u64,
    max_velocity_product: f64,
}

impl Summary {
    /// An empty summary; `torque_driven` says whether torques drive the plant, so that the
    /// share of steps whose torque hit its limit means something.
    pub fn new(torque_driven: bool) -> Self {
        Self {
            torque_driven,
            from: 0.0,
            window_rows: 0,
            rows: 0,
            last_t: 0.0,
            final_e_pos: 0.0,
            sum_sq_e_pos: 0.0,
            max_e_pos: 0.0,
            saturated: 0,
            max_velocity_product: 0.0,
        }
    }

    /// An empty summary for a scenario: saturation counts wherever torques drive the robot
    /// (not where the ideal skid-steer plant applies velocities), and the errors count from its
    /// `metric_from` on (from the start where the run ends before it).
    pub fn for_scenario(s: &crate::scenario::Scenario) -> Self {
        Self::new(super::command_signal(s) == crate::scenario::Signal::Torque)
            .with_window_from(s.error_window_from())
    }

    /// The same summary with its RMS and max errors over t ≥ `from` only, so that a start away
    /// from the reference does not count as tracking error.
    pub fn with_window_from(mut self, from: f64) -> Self {
        self.from = from;
        self
    }

    /// Start of the window of the RMS and max errors [s].
    pub fn window_from(&self) -> f64 {
        self.from
    }

    /// Adds one row.
    pub fn add(&mut self, row: &Row) {
        self.rows += 1;
        self.last_t = row.t;
        self.final_e_pos = row.e_pos;
        if row.t >= self.from - 1e-12 {
            self.window_rows += 1;
            self.sum_sq_e_pos += row.e_pos * row.e_pos;
            self.max_e_pos = self.max_e_pos.max(row.e_pos);
        }
        self.max_velocity_product = self.max_velocity_product.max((row.v * row.omega).abs());
        if row.torque_limited == Some(true) {
            self.saturated += 1;
        }
    }

    /// Rows seen.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Time of the last row [s].
    pub fn last_time(&self) -> f64 {
        self.last_t
    }

    /// Position error of the last row [m].
    pub fn final_position_error(&self) -> f64 {
        self.final_e_pos
    }

    /// RMS position error over the rows of the window [m].
    pub fn rms_position_error(&self) -> f64 {
        if self.window_rows == 0 {
            0.0
        } else {
            (self.sum_sq_e_pos / self.window_rows as f64).sqrt()
        }
    }

    /// Largest position error over the rows of the window [m].
    pub fn max_position_error(&self) -> f64 {
        self.max_e_pos
    }

    /// Percentage of rows whose torque the limit or the motor envelope cut (H1), or `None` for
    /// velocity-driven plants.
    pub fn saturation_percent(&self) -> Option<f64> {
        self.torque_driven
            .then(|| 100.0 * self.saturated as f64 / self.rows.max(1) as f64)
    }

    /// Largest measured |v ω| [m/s²].
    pub fn max_velocity_product(&self) -> f64 {
        self.max_velocity_product
    }
}

/// Runs `scenario` headless to its end, as `skidpad run` does, and returns the fields of
/// [`summary_json`] for it (the web page's numbers for `&t=`, docs/web.md).
pub fn run_summary(
    scenario: &crate::scenario::Scenario,
) -> serde_json::Map<String, serde_json::Value> {
    let mut summary = Summary::for_scenario(scenario);
    let mut sim = super::Sim::new(scenario);
    let started = web_time::Instant::now();
    let outcome = sim.run(|row| summary.add(row));
    let wall = started.elapsed().as_secs_f64();
    summary_json(
        &scenario.name,
        &summary,
        wall,
        &sim.solver_report(),
        outcome.err().as_ref(),
    )
}

/// The fields of a run's summary that `run --json` prints and Python's `run` returns, in SI
/// units: the metrics, the wall time, how the friction solve fared and any divergence.
pub fn summary_json(
    name: &str,
    s: &Summary,
    wall: f64,
    solver: &SolverReport,
    diverged: Option<&Divergence>,
) -> serde_json::Map<String, serde_json::Value> {
    use serde_json::Value;
    let fields: [(&str, Value); 13] = [
        ("scenario", name.into()),
        ("simulated_s", s.last_time().into()),
        ("wall_s", wall.into()),
        ("rows", s.rows().into()),
        ("metric_from_s", s.window_from().into()),
        ("final_e_pos_m", s.final_position_error().into()),
        ("rms_e_pos_m", s.rms_position_error().into()),
        ("max_e_pos_m", s.max_position_error().into()),
        ("saturation_percent", s.saturation_percent().into()),
        ("max_velocity_product_m_s2", s.max_velocity_product().into()),
        (
            "newton_iterations_per_step",
            (solver.steps > 0)
                .then(|| solver.iterations as f64 / solver.steps as f64)
                .into(),
        ),
        ("unconverged_steps", solver.unconverged.into()),
        ("diverged", diverged.map(ToString::to_string).into()),
    ];
    fields
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_three_rows() {
        let mut s = Summary::new(true);
        for (t, e, tau) in [(0.0, 3.0, 250.0), (0.1, 4.0, 10.0), (0.2, 0.0, -250.0)] {
            s.add(&Row {
                t,
                e_pos: e,
                v: 2.0,
                omega: -t,
                torque: Some([tau, 0.0]),
                torque_limited: Some(f64::abs(tau) >= 250.0),
                ..Default::default()
            });
        }
        assert_eq!(s.final_position_error(), 0.0);
        assert!((s.rms_position_error() - (25.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.max_position_error(), 4.0);
        assert!((s.saturation_percent().unwrap() - 200.0 / 3.0).abs() < 1e-9);
        assert!((s.max_velocity_product() - 0.4).abs() < 1e-12);
    }
}
