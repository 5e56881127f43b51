//! Parameter sweeps: every combination of a grid of `--vary` values, run headless in parallel,
//! one metrics row per run; deterministic shards for batch engines, and merging of shards.

mod grid;
mod metrics;

pub use grid::{Grid, Shard, Vary};
pub use metrics::{Metric, SweepRow, merge, read_rows, write_rows};

use rayon::prelude::*;

use crate::scenario::{Scenario, ScenarioError};
use crate::sim::Sim;

/// Runs the combinations of `grid` that belong to `shard` (all with `Shard::ALL`), in parallel
/// on all cores; `progress` is called once per finished run. Rows come back in index order.
pub fn run(
    base: &Scenario,
    grid: &Grid,
    shard: Shard,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepRow>, ScenarioError> {
    let jobs: Vec<(usize, Vec<f64>, Scenario)> = grid
        .combinations()
        .filter(|(index, _)| shard.contains(*index))
        .map(|(index, values)| {
            let overrides = grid.overrides(&values);
            base.with_overrides(&overrides).map(|s| (index, values, s))
        })
        .collect::<Result<_, _>>()?;
    Ok(jobs
        .into_par_iter()
        .map(|(index, values, scenario)| {
            let row = run_one(index, values, &scenario);
            progress();
            row
        })
        .collect())
}

/// One run of a sweep.
fn run_one(index: usize, values: Vec<f64>, scenario: &Scenario) -> SweepRow {
    let mut metrics = metrics::Accumulator::new(scenario);
    let outcome = Sim::new(scenario).run(|row| metrics.add(row));
    metrics.finish(index, values, outcome.err())
}
