//! One run as Python drives it: the library's [`skidpad::sim::Sim`], stepped one control
//! period at a time, with its telemetry table and summary kept as the CLI keeps them.

use std::sync::Arc;
use std::time::Instant;

use skidpad::control::CommandSlot;
use skidpad::scenario::{Scenario, Signal};
use skidpad::sim::{self, ColumnTable, Divergence, Row, Selection, Summary, TableMark};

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
    /// The external law's commands so far, one per control period, where the run keeps them
    /// for its snapshots ([`Runner::keeping_commands`]).
    history: Option<History>,
}

/// The commands an external law gave, one per control period, newest first. Snapshots taken
/// along the way share it, so that taking one copies nothing; a restore goes back to an
/// earlier list, which nothing changes.
#[derive(Clone, Default)]
pub struct History {
    newest: Option<Arc<Given>>,
    len: usize,
}

/// One command and the ones before it.
struct Given {
    command: [f64; 2],
    before: Option<Arc<Given>>,
}

impl Drop for Given {
    /// Unlinks the list one entry at a time: a recursive drop of a long run's list would
    /// overflow the stack.
    fn drop(&mut self) {
        let mut next = self.before.take();
        while let Some(entry) = next {
            next = match Arc::try_unwrap(entry) {
                Ok(mut only) => only.before.take(),
                Err(_) => None,
            };
        }
    }
}

impl History {
    fn push(&mut self, command: [f64; 2]) {
        self.newest = Some(Arc::new(Given {
            command,
            before: self.newest.take(),
        }));
        self.len += 1;
    }

    /// The commands, oldest first.
    pub fn to_vec(&self) -> Vec<[f64; 2]> {
        let mut out = Vec::with_capacity(self.len);
        let mut at = self.newest.as_deref();
        while let Some(given) = at {
            out.push(given.command);
            at = given.before.as_deref();
        }
        out.reverse();
        out
    }
}

/// A run's whole state at one control sample: what [`Runner::restore`] goes back to.
pub struct RunnerState {
    sim: sim::Sim,
    log: Option<TableMark>,
    /// The log itself, where the state brings its rows along (one rebuilt by a replay), so
    /// that it restores into a Sim that lacks them.
    rows: Option<ColumnTable>,
    summary: Summary,
    last_row: Option<Row>,
    diverged: Option<Divergence>,
    history: Option<History>,
}

impl RunnerState {
    /// Time of the next step [s].
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Plant steps taken.
    pub fn steps(&self) -> u64 {
        self.sim.step_index()
    }

    /// The live edits made so far, each with the step before which it took effect.
    pub fn edits(&self) -> &[(u64, String)] {
        self.sim.edits()
    }

    /// The external law's commands so far, oldest first.
    pub fn commands(&self) -> Vec<[f64; 2]> {
        self.history.as_ref().map_or_else(Vec::new, History::to_vec)
    }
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
            history: None,
        }
    }

    /// The same run, keeping its external law's commands, which a snapshot carries to another
    /// process (a `Sim`'s; a `Batch`'s runs keep none).
    pub fn keeping_commands(mut self) -> Self {
        self.history = Some(History::default());
        self
    }

    /// The whole state now: plant, controller, sensors and their random streams, the clock,
    /// the summary and the log position. Fails where the law cannot be copied.
    pub fn snapshot(&self) -> Result<RunnerState, String> {
        Ok(RunnerState {
            sim: self.sim.try_clone()?,
            log: self.log.as_ref().map(ColumnTable::mark),
            rows: None,
            summary: self.summary.clone(),
            last_row: self.last_row,
            diverged: self.diverged.clone(),
            history: self.history.clone(),
        })
    }

    /// The state now with the log's rows along: one that restores into any run of its kind.
    pub fn into_state(self) -> Result<RunnerState, String> {
        let mut state = self.snapshot()?;
        state.rows = self.log;
        Ok(state)
    }

    /// Goes back (or on) to `state`, which stays as it is for another restore. The log drops
    /// its rows after the state's, or takes the state's own; a state past this log's rows
    /// (an earlier restore dropped them, or another run's) is refused unless it brings them.
    pub fn restore(&mut self, state: &RunnerState) -> Result<(), String> {
        let sim = state.sim.try_clone()?;
        if let (Some(log), Some(mark)) = (self.log.as_mut(), &state.log) {
            match &state.rows {
                Some(rows) => *log = rows.clone(),
                None if log.rewind(mark) => {}
                None => {
                    return Err(format!(
                        "this state (t = {} s) is past this Sim's log, which holds its rows to \
                         t = {} s only (an earlier restore dropped the rest, or the state is \
                         another Sim's): restore states in the order you come back to them, \
                         or pass the state through pickle, which brings its rows",
                        state.time(),
                        self.sim.time()
                    ));
                }
            }
        }
        self.slot = sim.command_slot();
        self.sim = sim;
        self.summary = state.summary.clone();
        self.last_row = state.last_row;
        self.diverged = state.diverged.clone();
        self.history = state.history.clone();
        Ok(())
    }

    /// An independent run in the same state, with a copy of the log.
    pub fn try_clone(&self) -> Result<Runner, String> {
        let sim = self.sim.try_clone()?;
        Ok(Runner {
            slot: sim.command_slot(),
            sim,
            signal: self.signal,
            log: self.log.clone(),
            summary: self.summary.clone(),
            last_row: self.last_row,
            diverged: self.diverged.clone(),
            wall: self.wall,
            history: self.history.clone(),
        })
    }

    /// The run of `scenario` brought to `steps` plant steps again: the `edits` applied at their
    /// steps and, with an external law, one of `commands` per control period. What a state
    /// carried to another process is rebuilt from.
    pub fn replay(
        scenario: &Scenario,
        external: Option<Signal>,
        selection: Option<&Selection>,
        commands: &[[f64; 2]],
        edits: &[(u64, String)],
        steps: u64,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<Runner, String> {
        let mut runner = Runner::new(scenario, external, selection).keeping_commands();
        let mut edits = edits.iter().peekable();
        let mut commands = commands.iter();
        loop {
            let now = runner.sim.step_index();
            while let Some((_, edit)) = edits.next_if(|(at, _)| *at <= now) {
                runner
                    .sim
                    .apply_edit(edit)
                    .map_err(|e| format!("the edit {edit:?} no longer applies: {e}"))?;
            }
            if now >= steps || runner.done() {
                break;
            }
            if !keep_going() {
                return Err(format!(
                    "the replay was interrupted at step {now} of {steps}"
                ));
            }
            let command = match external {
                Some(_) => Some(*commands.next().ok_or("the state has too few commands")?),
                None => None,
            };
            // A divergence is part of the state: the replay ends where the run did.
            let _ = runner.step(command);
        }
        if runner.sim.step_index() != steps {
            return Err(format!(
                "the replay reached step {} of {steps}",
                runner.sim.step_index()
            ));
        }
        Ok(runner)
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
            if let Some(history) = self.history.as_mut() {
                history.push(command);
            }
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
