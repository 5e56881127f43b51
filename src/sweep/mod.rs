//! Parameter sweeps: every combination of a grid of `--vary` values, run headless in parallel,
//! one metrics row per run; deterministic shards for batch engines, and merging of shards.

mod grid;
mod metrics;
mod provenance;

pub use grid::{Grid, Shard, Vary};
pub use metrics::{Merged, Metric, SweepRow, Table, TableWriter, merge, read_rows, write_rows};
pub use provenance::Provenance;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::mpsc;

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
    let mut rows = Vec::new();
    run_streaming(base, grid, shard, &BTreeSet::new(), &mut |row| {
        progress();
        rows.push(row);
    })?;
    Ok(rows)
}

/// Runs the combinations of `shard` that are not `done`, in parallel, and hands each row to
/// `on_row` in index order as soon as every earlier one has finished, so that a table written
/// from it is deterministic and a killed sweep keeps what it finished.
pub fn run_streaming(
    base: &Scenario,
    grid: &Grid,
    shard: Shard,
    done: &BTreeSet<usize>,
    on_row: &mut dyn FnMut(SweepRow),
) -> Result<(), ScenarioError> {
    let jobs: Vec<(usize, Vec<f64>, Scenario)> = grid
        .combinations()
        .filter(|(index, _)| shard.contains(*index) && !done.contains(index))
        .map(|(index, values)| {
            let overrides = grid.overrides(&values);
            base.with_overrides(&overrides).map(|s| (index, values, s))
        })
        .collect::<Result<_, _>>()?;
    let order: Vec<usize> = jobs.iter().map(|(index, _, _)| *index).collect();
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            jobs.into_par_iter()
                .for_each_with(tx, |tx, (index, values, scenario)| {
                    // The receiver lives until every row is in.
                    let _ = tx.send(run_one(index, values, &scenario));
                });
        });
        let mut finished = BTreeMap::new();
        let mut next = 0;
        for row in rx {
            finished.insert(row.index, row);
            while let Some(row) = order.get(next).and_then(|i| finished.remove(i)) {
                on_row(row);
                next += 1;
            }
        }
    });
    Ok(())
}

/// One run of a sweep.
fn run_one(index: usize, values: Vec<f64>, scenario: &Scenario) -> SweepRow {
    let mut metrics = metrics::Accumulator::new(scenario);
    let outcome = Sim::new(scenario).run(|row| metrics.add(row));
    metrics.finish(index, values, outcome.err())
}
