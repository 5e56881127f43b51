//! Parameter sweeps: every combination of a grid of `--vary` values, run headless in parallel,
//! one metrics row per run; deterministic shards for batch engines, and merging of shards.

mod assertion;
mod grid;
mod metrics;
mod provenance;

pub use assertion::{Assertion, Failure, broken};
pub use grid::{Grid, Shard, VARY_FORMS, Vary, first_repeated, positions};
pub use metrics::{
    Accumulator, Merged, Metric, SweepRow, Table, TableWriter, merge, read_rows, write_rows,
};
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
    let jobs = plan(base, grid, shard, &BTreeSet::new())?;
    run_jobs(jobs, &|| false, &mut |row| {
        progress();
        rows.push(row);
    });
    Ok(rows)
}

/// One combination of a sweep, ready to run.
pub struct Job {
    index: usize,
    values: Vec<f64>,
    scenario: Scenario,
}

/// The combinations of `shard` that are not `done`, each a validated scenario: a bad value
/// anywhere in the grid is found here, before any run or output.
pub fn plan(
    base: &Scenario,
    grid: &Grid,
    shard: Shard,
    done: &BTreeSet<usize>,
) -> Result<Vec<Job>, ScenarioError> {
    grid.combinations()
        .filter(|(index, _)| shard.contains(*index) && !done.contains(index))
        .map(|(index, values)| {
            let overrides = grid.overrides(&values);
            base.with_overrides(&overrides).map(|scenario| Job {
                index,
                values,
                scenario,
            })
        })
        .collect()
}

/// Runs `jobs` in parallel and hands each row to `on_row` in index order as soon as every
/// earlier one has finished, so that a table written from it is deterministic and a killed sweep
/// keeps what it finished. Once `stop` returns true no job starts and the runs in flight are
/// abandoned; the rows up to the first abandoned one are handed on, and those finished after it
/// are dropped (at most a run per thread), so that the table stays in index order and `--resume`
/// ends with the table an uninterrupted sweep writes.
pub fn run_jobs(
    jobs: Vec<Job>,
    stop: &(dyn Fn() -> bool + Sync),
    on_row: &mut dyn FnMut(SweepRow),
) {
    let order: Vec<usize> = jobs.iter().map(|job| job.index).collect();
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            jobs.into_par_iter().for_each_with(tx, |tx, job| {
                if let Some(row) = run_one(job, stop) {
                    // The receiver lives until every row is in.
                    let _ = tx.send(row);
                }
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
}

/// One run of a sweep.
/// One run of a sweep; `None` if `stop` ended it first.
fn run_one(job: Job, stop: &(dyn Fn() -> bool + Sync)) -> Option<SweepRow> {
    let mut metrics = metrics::Accumulator::new(&job.scenario);
    let mut sim = Sim::new(&job.scenario);
    let mut outcome = Ok(());
    while !sim.is_finished() && outcome.is_ok() {
        if sim.step_index().is_multiple_of(STOP_POLL) && stop() {
            return None;
        }
        outcome = sim.step().map(|row| metrics.add(&row));
    }
    Some(metrics.finish(job.index, job.values, outcome.err()))
}

/// A run asks whether to stop once every this many steps.
const STOP_POLL: u64 = 256;
