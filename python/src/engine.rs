//! One run as Python drives it: the library's [`skidpad::sim::Sim`], stepped one control
//! period at a time, with its telemetry table and summary kept as the CLI keeps them.

use std::time::Instant;

use skidpad::control::CommandSlot;
use skidpad::scenario::{Scenario, Signal};
use skidpad::sim::{self, ColumnTable, Divergence, Row, Selection, Summary};

/// Steps between two looks at whether a whole run should stop (a few ms of simulation).
pub const CHECK_EVERY: u64 = 1024;

/// A run, its log and its summary.
pub struct Runner {
    sim: sim::Sim,
    /// Where an external law takes its commands; `None` for the scenario's own controller.
    slot: Option<CommandSlot>,
    signal: Signal,
    log: Option<ColumnTable>,
    summary: Summary,
    last_row: Option<Row>,
    diverged: Option<Divergence>,
    /// Wall time spent stepping [s].
    wall: f64,
}

impl Runner {
    /// A run of `scenario` at t = 0 with an external law giving `external` (checked with
    /// [`skidpad::control::accepts`]) or with its own law, logging `selection` (or nothing).
    pub fn new(
        scenario: &Scenario,
        external: Option<Signal>,
        selection: Option<&Selection>,
    ) -> Self {
        let (sim, slot, signal) = match external {
            Some(signal) => {
                let (sim, slot) = sim::Sim::with_external(scenario, signal);
                (sim, Some(slot), signal)
            }
            None => (
                sim::Sim::new(scenario),
                None,
                skidpad::control::signal_of(scenario),
            ),
        };
        Self {
            sim,
            slot,
            signal,
            log: selection.map(ColumnTable::new),
            summary: Summary::for_scenario(scenario),
            last_row: None,
            diverged: None,
            wall: 0.0,
        }
    }

    /// The library's run.
    pub fn sim(&self) -> &sim::Sim {
        &self.sim
    }

    /// The library's run, for live edits.
    pub fn sim_mut(&mut self) -> &mut sim::Sim {
        &mut self.sim
    }

    /// True for a run with an external law.
    pub fn is_external(&self) -> bool {
        self.slot.is_some()
    }

    /// What the law outputs: torques or body velocities.
    pub fn signal(&self) -> Signal {
        self.signal
    }

    /// True once the last row is made or the run diverged.
    pub fn done(&self) -> bool {
        self.sim.is_finished() || self.diverged.is_some()
    }

    /// The divergence that stopped it.
    pub fn diverged(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// The latest row.
    pub fn last_row(&self) -> Option<&Row> {
        self.last_row.as_ref()
    }

    /// The log so far.
    pub fn log(&self) -> Option<&ColumnTable> {
        self.log.as_ref()
    }

    /// One control period: holds `command` (an external law's) and steps to the next control
    /// sample or the end. A run that is done does nothing.
    pub fn step(&mut self, command: Option<[f64; 2]>) -> Result<(), Divergence> {
        if let (Some(slot), Some(command)) = (&self.slot, command) {
            slot.set(command);
        }
        let started = Instant::now();
        let outcome = loop {
            if self.done() {
                break Ok(());
            }
            if let Err(d) = self.step_once() {
                break Err(d);
            }
            if self.sim.at_control_sample() {
                break Ok(());
            }
        };
        self.wall += started.elapsed().as_secs_f64();
        outcome
    }

    /// Steps to the end (or a divergence), asking `go_on` every [`CHECK_EVERY`] steps whether
    /// to continue (a Ctrl-C waiting in Python says no); the rows so far stay.
    pub fn run_to_end(&mut self, mut go_on: impl FnMut() -> bool) -> Result<(), Divergence> {
        let started = Instant::now();
        let mut outcome = Ok(());
        let mut steps = 0u64;
        while !self.done() {
            if let Err(d) = self.step_once() {
                outcome = Err(d);
            }
            steps += 1;
            if steps.is_multiple_of(CHECK_EVERY) && !go_on() {
                break;
            }
        }
        self.wall += started.elapsed().as_secs_f64();
        outcome
    }

    fn step_once(&mut self) -> Result<(), Divergence> {
        match self.sim.step() {
            Ok(row) => {
                self.summary.add(&row);
                if let Some(log) = self.log.as_mut() {
                    log.push(&row);
                }
                self.last_row = Some(row);
                Ok(())
            }
            Err(d) => {
                self.diverged = Some(d.clone());
                Err(d)
            }
        }
    }

    /// The summary as `run --json` prints it (without what only the CLI writes).
    pub fn summary_json(&self) -> serde_json::Value {
        serde_json::Value::Object(sim::summary_json(
            &self.sim.scenario().name,
            &self.summary,
            self.wall,
            &self.sim.solver_report(),
            self.diverged.as_ref(),
        ))
    }

    /// The log's columns, the last row included; consumes the run.
    pub fn into_columns(self) -> Vec<(sim::Column, Vec<f64>)> {
        self.log.map(ColumnTable::finish).unwrap_or_default()
    }
}
