//! One candidate's score (docs/model.md L): its gains run under every condition, in parallel on
//! rayon, and the metric of each run is aggregated; a diverged run counts as +∞.

use web_time::Instant;

use rayon::prelude::*;

use super::{Aggregate, Space};
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::Sim;
use crate::sweep::{Accumulator, Metric};

/// What a tuning run minimises.
#[derive(Debug, Clone)]
pub struct Objective {
    /// The scenario whose gains move.
    pub base: Scenario,
    /// The box.
    pub space: Space,
    /// The `--set` overrides of each condition.
    pub conditions: Vec<Vec<String>>,
    /// The metric of one run.
    pub metric: Metric,
    /// How the conditions combine.
    pub aggregate: Aggregate,
}

/// One candidate, scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its coordinates in the box.
    pub y: Vec<f64>,
    /// The metric under each condition; +∞ where the run diverged.
    pub values: Vec<f64>,
    /// The aggregate of `values`.
    pub score: f64,
    /// How many of its runs diverged.
    pub diverged: usize,
    /// Seconds its runs spent simulating, summed over the conditions.
    pub sim_seconds: f64,
}

impl Objective {
    /// The objective, checked: the scenario of every condition must load at both corners of
    /// the box, so that a bad key or value is found before any run (the error names it).
    pub fn new(
        base: Scenario,
        space: Space,
        conditions: Vec<Vec<String>>,
        metric: Metric,
        aggregate: Aggregate,
    ) -> Result<Self, ScenarioError> {
        let objective = Self {
            base,
            space,
            conditions,
            metric,
            aggregate,
        };
        for y in [0.0, 1.0] {
            let corner = vec![y; objective.space.dim()];
            for c in 0..objective.conditions.len() {
                objective.scenario(&corner, c)?;
            }
        }
        Ok(objective)
    }

    /// The scenario of coordinates `y` under condition `c`.
    pub fn scenario(&self, y: &[f64], c: usize) -> Result<Scenario, ScenarioError> {
        let mut overrides = self.space.overrides(y);
        overrides.extend(self.conditions[c].iter().cloned());
        self.base.with_overrides(&overrides)
    }

    /// Runs coordinates `y` under every condition and scores them. A value the scenario
    /// refuses inside the box (a limit that couples two keys) scores +∞, as a divergence does.
    pub fn evaluate(&self, y: &[f64]) -> Candidate {
        let mut scored = self.evaluate_all(&[y.to_vec()]);
        scored.remove(0)
    }

    /// [`Self::evaluate`] for several candidates at once: every (candidate, condition) run is
    /// one task on rayon, so that the cores stay busy when the conditions are fewer than they.
    /// The candidates come back in the order given, each exactly as it scores alone.
    pub fn evaluate_all(&self, ys: &[Vec<f64>]) -> Vec<Candidate> {
        let conditions = self.conditions.len();
        let runs: Vec<RunScore> = (0..ys.len() * conditions)
            .into_par_iter()
            .map(|task| self.run_of(&ys[task / conditions], task % conditions))
            .collect();
        ys.iter()
            .enumerate()
            .map(|(i, y)| self.candidate(y, &runs[i * conditions..(i + 1) * conditions]))
            .collect()
    }

    /// The run of coordinates `y` under condition `c`.
    pub fn run_of(&self, y: &[f64], c: usize) -> RunScore {
        match self.scenario(y, c) {
            Ok(s) => self.run(&s),
            Err(_) => RunScore {
                value: f64::INFINITY,
                diverged: true,
                seconds: 0.0,
            },
        }
    }

    /// The candidate at `y` from its runs, one per condition in order.
    pub fn candidate(&self, y: &[f64], runs: &[RunScore]) -> Candidate {
        let values: Vec<f64> = runs.iter().map(|r| r.value).collect();
        Candidate {
            y: y.to_vec(),
            score: self.aggregate.of(&values),
            diverged: runs.iter().filter(|r| r.diverged).count(),
            sim_seconds: runs.iter().map(|r| r.seconds).sum(),
            values,
        }
    }

    /// One run of a scenario.
    fn run(&self, s: &Scenario) -> RunScore {
        let started = Instant::now();
        let mut metrics = Accumulator::new(s);
        let outcome = Sim::new(s).run(|row| metrics.add(row));
        let diverged = outcome.is_err();
        let row = metrics.finish(0, Vec::new(), outcome.err());
        let value = if diverged {
            f64::INFINITY
        } else {
            self.metric.of(&row).unwrap_or(f64::INFINITY)
        };
        RunScore {
            value,
            diverged,
            seconds: started.elapsed().as_secs_f64(),
        }
    }
}

/// One run of a candidate under one condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunScore {
    /// Its metric, or +∞ where it diverged.
    pub value: f64,
    /// Whether it diverged (or its scenario was refused).
    pub diverged: bool,
    /// The seconds it took.
    pub seconds: f64,
}
