//! What a session keeps of one simulated robot's run: its telemetry history, trail and summary.

use super::{History, Row, SceneView, Sim, Summary};
use crate::scenario::Scenario;

/// Simulated time between trail points [s].
const TRAIL_SPACING: f64 = 0.01;

/// History, trail and running metrics of one robot.
#[derive(Debug, Clone)]
pub struct RunLog {
    history: History,
    trail: Vec<[f64; 2]>,
    summary: Summary,
}

impl RunLog {
    /// An empty log for a scenario's robot (its torque limit counts as saturation).
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            history: History::new(),
            trail: Vec::new(),
            summary: Summary::for_scenario(scenario),
        }
    }

    /// Records a row; a trail point every 10 ms of simulated time.
    pub fn keep(&mut self, row: Row) {
        let due = self
            .history
            .last()
            .is_none_or(|prev| (row.t / TRAIL_SPACING).floor() > (prev.t / TRAIL_SPACING).floor());
        if due {
            self.trail.push([row.pose[0], row.pose[1]]);
        }
        self.summary.add(&row);
        self.history.push(row);
    }

    /// Every row so far.
    pub fn history(&self) -> &History {
        &self.history
    }

    /// The trail, world points [m].
    pub fn trail(&self) -> &[[f64; 2]] {
        &self.trail
    }

    /// Running metrics.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// What the scene shows of `sim`, whose rows this log keeps (the ICR of its last row).
    pub fn view(&self, sim: &Sim) -> SceneView {
        sim.view(self.history.last().and_then(|r| r.icr))
    }
}
