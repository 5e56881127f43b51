//! What a tuning run found and how it says so: the tuned scenario with its header, and the
//! per-condition report (docs/model.md L).

use std::fmt::Write as _;

use super::{Candidate, NEAR_BEST, Objective, Optimiser, Space, choose};
use crate::scenario::{Scenario, ScenarioError};

/// The settings of a tuning run, as its header records them.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The optimiser.
    pub optimiser: Optimiser,
    /// The budget of candidates.
    pub budget: usize,
    /// The seed of the optimiser's random numbers.
    pub seed: u64,
    /// The `--param` arguments, as given.
    pub params: Vec<String>,
    /// The `--over` arguments, as given.
    pub over: Vec<String>,
}

/// The candidates of a finished (or stopped) search, with the best and the chosen one.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every candidate in the order scored; the first is the scenario's own gains.
    pub candidates: Vec<Candidate>,
    /// Index of the best score.
    pub best: usize,
    /// Index of the candidate reported: the least aggressive within 2 % of the best.
    pub chosen: usize,
}

impl Outcome {
    /// The outcome of `candidates`; `None` if none has a finite score (all diverged).
    pub fn of(candidates: Vec<Candidate>) -> Option<Self> {
        let (best, chosen) = choose(&candidates)?;
        Some(Self {
            candidates,
            best,
            chosen,
        })
    }

    /// The scenario's own gains, scored.
    pub fn start(&self) -> &Candidate {
        &self.candidates[0]
    }

    /// The reported candidate.
    pub fn tuned(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }

    /// How many candidates lie within 2 % of the best.
    pub fn near_best(&self) -> usize {
        let limit = self.candidates[self.best].score * (1.0 + NEAR_BEST);
        self.candidates.iter().filter(|c| c.score <= limit).count()
    }

    /// `controller.omega_o=31.4, controller.lambda=12` of a candidate.
    pub fn describe(objective: &Objective, c: &Candidate) -> String {
        let values = objective.space.values(&c.y);
        let parts: Vec<String> = objective
            .space
            .knobs
            .iter()
            .zip(values)
            .map(|(k, v)| format!("{}={v}", k.key))
            .collect();
        parts.join(", ")
    }

    /// The tuned scenario: the base with the chosen candidate's values.
    pub fn tuned_scenario(&self, objective: &Objective) -> Result<Scenario, ScenarioError> {
        objective
            .base
            .with_overrides(&objective.space.overrides(&self.tuned().y))
    }

    /// The tuned scenario as a file: a comment header with the objective, the conditions, the
    /// aggregate, the budget, the seed and the version, then the TOML.
    pub fn tuned_toml(
        &self,
        objective: &Objective,
        settings: &Settings,
    ) -> Result<String, ScenarioError> {
        let toml = self.tuned_scenario(objective)?.to_toml()?;
        let mut h = String::new();
        let metric = objective.metric;
        let window = objective.base.error_window_from();
        let _ = writeln!(
            h,
            "# Tuned by skidpad {} (`skidpad tune`, docs/model.md L).",
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            h,
            "# objective: the {} over {} conditions of {} {} (t ≥ {window} s) = {}",
            objective.aggregate,
            objective.conditions.len(),
            metric.name(),
            metric.unit(),
            self.tuned().score
        );
        let conditions = if settings.over.is_empty() {
            "the scenario as it is".to_string()
        } else {
            settings.over.join("  ")
        };
        let _ = writeln!(h, "# conditions: {conditions}");
        let _ = writeln!(h, "# box: {}", settings.params.join("  "));
        let _ = writeln!(
            h,
            "# search: {}, budget {} candidates ({} scored), seed {}",
            settings.optimiser.name(),
            settings.budget,
            self.candidates.len(),
            settings.seed
        );
        let _ = writeln!(
            h,
            "# tuned: {} (the least aggressive of the {} candidates within 2 % of the best, {} at {})",
            Self::describe(objective, self.tuned()),
            self.near_best(),
            self.candidates[self.best].score,
            Self::describe(objective, &self.candidates[self.best])
        );
        let _ = writeln!(
            h,
            "# start: {} = {}",
            Self::describe(objective, self.start()),
            self.start().score
        );
        Ok(format!("{h}\n{toml}"))
    }

    /// The report: a header row, then one row per condition with the start's and the tuned
    /// candidate's metric (empty where the run diverged) and whether it diverged.
    pub fn report_rows(&self, objective: &Objective) -> Vec<Vec<String>> {
        let name = objective.metric.name();
        let mut rows = vec![vec![
            "condition".to_string(),
            "overrides".to_string(),
            format!("start_{name}"),
            "start_diverged".to_string(),
            format!("tuned_{name}"),
            "tuned_diverged".to_string(),
        ]];
        let cell = |v: f64| {
            if v.is_finite() {
                format!("{v}")
            } else {
                String::new()
            }
        };
        for (i, condition) in objective.conditions.iter().enumerate() {
            let (start, tuned) = (self.start().values[i], self.tuned().values[i]);
            rows.push(vec![
                i.to_string(),
                condition.join(" "),
                cell(start),
                u8::from(!start.is_finite()).to_string(),
                cell(tuned),
                u8::from(!tuned.is_finite()).to_string(),
            ]);
        }
        rows
    }

    /// Seconds the candidates' runs spent simulating, summed.
    pub fn sim_seconds(&self) -> f64 {
        self.candidates.iter().map(|c| c.sim_seconds).sum()
    }

    /// The sum of the chosen candidate's coordinates against the best's, to say how much less
    /// aggressive it is.
    pub fn aggressiveness(&self) -> (f64, f64) {
        (
            Space::aggressiveness(&self.tuned().y),
            Space::aggressiveness(&self.candidates[self.best].y),
        )
    }
}
