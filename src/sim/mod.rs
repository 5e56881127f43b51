//! The fixed-step simulation loop: plant, controller and reference, sampled every `dt`, with
//! divergence detection and one telemetry [`Row`] per step.

mod archive;
mod clock;
pub mod export;
mod history;
mod record;
mod run_log;
mod session;
mod summary;
mod telemetry;
mod view;

use crate::math;
pub use clock::Clock;
pub use export::{ColumnTable, CsvWriter, McapWriter, Selection, TableMark};
pub use history::{History, RECENT_ROWS, Series, decimate};
pub use record::{RecordedEdit, SessionRecord};
pub use run_log::RunLog;
pub use session::{MAX_STEPS_PER_FRAME, SPEED_FACTORS, Session, Speed, Status, Variant};
pub use summary::{Summary, run_summary, summary_json};
pub use telemetry::{COLUMNS, Column, ICR_MIN_YAW_RATE, Row};
pub use view::{ReferenceView, RobotView, SceneView, SlopeView, wheel_size};

use std::collections::VecDeque;
use std::fmt;

use crate::control::{
    self, Command, ControlOutput, Controller, Measurement, Reference, ReferenceSample,
};
use crate::plant::terrain::Terrain;
use crate::plant::{self, Plant, PlantTruth, SolverReport};
use crate::robot::{Outline, Sensors, TrueState};
use crate::scenario::{Kinds, ReferenceConfig, Scenario, ScenarioError, Signal};

/// Why a run stopped early: a state or command left its sane bounds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct Divergence {
    /// Simulated time of the last sane sample [s].
    pub t: f64,
    /// Name of the offending quantity (a telemetry column or command name).
    pub quantity: &'static str,
    /// Its value (NaN, infinite or beyond `bound`).
    pub value: f64,
    /// The bound it crossed.
    pub bound: f64,
    /// What a controller that failed said (a user's controller raised); `quantity` is then
    /// `"controller"`.
    pub cause: Option<String>,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(cause) = &self.cause {
            return write!(
                f,
                "stopped at t = {:.3} s: the controller failed: {cause}",
                self.t
            );
        }
        write!(
            f,
            "diverged at t = {:.3} s: {} = {}",
            self.t, self.quantity, self.value
        )?;
        if self.value.is_finite() {
            write!(f, " (beyond ±{})", self.bound)?;
        }
        Ok(())
    }
}

/// A deterministic fixed-step run of one scenario.
///
/// Each step the plant's true state is sensed; at every control sample (H11) the sensors build
/// the [`Measurement`] and the controller computes a command, which acts from the sample time plus
/// the actuation latency and is held until the next one takes over.
pub struct Sim {
    scenario: std::sync::Arc<Scenario>,
    plant: Box<dyn Plant>,
    /// The plant's true state at the next sample, taken once per step.
    state: TrueState,
    sensors: Sensors,
    controller: Box<dyn Controller>,
    /// Plant steps per control sample.
    steps_per_sample: u64,
    /// Actuation latency in plant steps.
    latency_steps: u64,
    /// Computed outputs waiting for their step, oldest first.
    pending: VecDeque<(u64, ControlOutput)>,
    /// The output acting now.
    acting: ControlOutput,
    /// The output of the latest control sample (it may not act yet: a latency).
    latest: ControlOutput,
    /// The measurement of the latest control sample: taken at the end of the step before it
    /// (the first one, at t = 0, when the run is built).
    measured: Measurement,
    /// Sum of the applied torques over the steps since the last control sample [N m s / dt].
    applied_sum: Option<[f64; 2]>,
    reference: Reference,
    clock: Clock,
    step_index: u64,
    total_steps: u64,
    /// The reference trajectory sampled for drawing.
    path: std::sync::Arc<ReferenceView>,
    /// Edits applied so far, with the step index before which each took effect.
    edits: Vec<(u64, String)>,
}

/// Whether an edit took effect at once or needs a restart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EditEffect {
    /// Applied; it acts from the next step on.
    Live,
    /// Valid, but it changes the robot, plant, reference or start: it needs a reset.
    NeedsReset,
}

/// What reaches the plant of `s`: the law's own command where the plant applies it, else (a
/// velocity law through the servo) the plant's input.
pub fn command_signal(s: &Scenario) -> Signal {
    let uses = Kinds::of(s).plant_uses();
    let law = control::signal_of(s);
    if !uses.servo && uses.takes(law) {
        law
    } else {
        uses.input
    }
}

/// Points on the reference path for drawing: at most 4000, at least every 0.05 s.
fn sample_path(scenario: &Scenario, reference: &Reference) -> ReferenceView {
    if let ReferenceConfig::Point(p) = &scenario.reference {
        return ReferenceView::Target(p.pose);
    }
    let n = ((scenario.duration / 0.05).ceil() as usize).clamp(2, 4000);
    ReferenceView::Path(
        (0..=n)
            .map(|i| {
                let pose = reference
                    .sample(scenario.duration * i as f64 / n as f64)
                    .pose;
                [pose[0], pose[1]]
            })
            .collect(),
    )
}

/// Commands beyond this magnitude count as diverged (torques [N m] or velocities).
const COMMAND_BOUND: f64 = 1e9;

impl Sim {
    /// Builds the run of a validated scenario at t = 0.
    pub fn new(scenario: &Scenario) -> Self {
        Self::with_controller(scenario, |m| control::build(scenario, m))
    }

    /// Builds the run with a controller of the caller's making (for experiments and tests);
    /// `make` receives the first measurement, at t = 0.
    pub fn with_controller(
        scenario: &Scenario,
        make: impl FnOnce(&Measurement) -> Box<dyn Controller>,
    ) -> Self {
        Self::with_plant(scenario, plant::build(scenario), make)
    }

    /// An independent copy of the run in its state now (plant, controller, sensors and their
    /// random streams, pending commands, clock), which steps exactly as this one would. Fails,
    /// saying why, where the controller cannot be copied (a law whose state lives outside
    /// skidpad). An external law's copy takes its commands from a slot of its own, holding the
    /// same command: [`Sim::command_slot`] gives it.
    pub fn try_clone(&self) -> Result<Sim, String> {
        let controller = self.controller.boxed_clone().ok_or_else(|| {
            "this run's controller keeps its state outside skidpad and cannot be copied".to_string()
        })?;
        Ok(Sim {
            scenario: self.scenario.clone(),
            plant: self.plant.boxed_clone(),
            state: self.state,
            sensors: self.sensors.clone(),
            controller,
            steps_per_sample: self.steps_per_sample,
            latency_steps: self.latency_steps,
            pending: self.pending.clone(),
            acting: self.acting,
            latest: self.latest,
            measured: self.measured,
            applied_sum: self.applied_sum,
            reference: self.reference.clone(),
            clock: self.clock,
            step_index: self.step_index,
            total_steps: self.total_steps,
            path: self.path.clone(),
            edits: self.edits.clone(),
        })
    }

    /// Where an external law in this run takes its commands; `None` for a built-in law.
    pub fn command_slot(&self) -> Option<control::CommandSlot> {
        self.controller.command_slot()
    }

    /// Builds the run with an external law in the place of the scenario's own, giving `signal`
    /// (one that [`control::accepts`]) through the servo where one runs, and taking each command
    /// from the returned slot.
    pub fn with_external(scenario: &Scenario, signal: Signal) -> (Self, control::CommandSlot) {
        let (law, slot) = control::External::new(signal);
        let sim = Self::with_controller(scenario, |m| control::drive(scenario, Box::new(law), m));
        (sim, slot)
    }

    /// Builds the run on a plant of the caller's making (for tests of what a controller reads).
    pub fn with_plant(
        scenario: &Scenario,
        plant: Box<dyn Plant>,
        make: impl FnOnce(&Measurement) -> Box<dyn Controller>,
    ) -> Self {
        let period = scenario.control_period();
        let initial = plant.state(0.0);
        let mut sensors = Sensors::new(&scenario.sensors, &scenario.robot, period, &initial);
        let measured = sensors.measure(0.0, &initial);
        let controller = make(&measured);
        let reference = Reference::new(&scenario.reference);
        // What acts before the first command arrives (a latency): nothing.
        let zero = match command_signal(scenario) {
            Signal::Velocity => Command::Velocity([0.0; 2]),
            Signal::Torque => Command::Torque([0.0; 2]),
        };
        Self {
            path: std::sync::Arc::new(sample_path(scenario, &reference)),
            scenario: std::sync::Arc::new(scenario.clone()),
            plant,
            state: initial,
            sensors,
            controller,
            steps_per_sample: (period / scenario.dt).round().max(1.0) as u64,
            latency_steps: (scenario.controller.latency / scenario.dt).round() as u64,
            pending: VecDeque::new(),
            acting: ControlOutput::command(zero),
            latest: ControlOutput::command(zero),
            measured,
            applied_sum: None,
            reference,
            clock: Clock::new(scenario.dt),
            step_index: 0,
            total_steps: (scenario.duration / scenario.dt).round() as u64,
            edits: Vec::new(),
        }
    }

    /// Applies a `key=value` edit between steps. Controller gains, the controller kind, terrain
    /// and servo values act from the next step on (the controller keeps its state unless its kind
    /// changes); anything else is validated and reported as needing a reset.
    pub fn apply_edit(&mut self, edit: &str) -> Result<EditEffect, ScenarioError> {
        let updated = self.scenario.with_overrides(&[edit.to_string()])?;
        let key = edit.split('=').next().unwrap_or("").trim();
        let live = ["controller", "terrain", "servo"]
            .iter()
            .any(|section| key == *section || key.starts_with(&format!("{section}.")));
        if !live {
            return Ok(EditEffect::NeedsReset);
        }
        if updated.controller.kind != self.scenario.controller.kind {
            self.controller = control::build(&updated, &self.measured);
        } else {
            self.controller.retune(&updated);
        }
        if updated.terrain != self.scenario.terrain {
            self.plant.set_terrain(&updated.terrain);
        }
        self.scenario = std::sync::Arc::new(updated);
        self.edits.push((self.step_index, edit.to_string()));
        Ok(EditEffect::Live)
    }

    /// The edits applied so far, each with the step index it took effect before.
    pub fn edits(&self) -> &[(u64, String)] {
        &self.edits
    }

    /// What the scene shows now; `icr` is the body-frame ICR of the last row, if any.
    pub fn view(&self, icr: Option<[f64; 2]>) -> SceneView {
        let t = self.time();
        let robot = RobotView {
            pose: self.state.pose,
            outline: Outline::of(&self.scenario.robot),
            wheels: self.plant.wheels(),
            wheel_size: wheel_size(&self.scenario.robot),
        };
        SceneView {
            t,
            icr: icr.map(|p| robot.to_world(p)),
            robot,
            reference: self.path.clone(),
            reference_now: self.reference.sample(t).pose,
            base_mu: Terrain::new(&self.scenario.terrain).base_mu(t),
            patches: self.scenario.terrain.patches.clone(),
            patch_mu: (self.scenario.terrain.patches.iter())
                .map(|p| self.scenario.terrain.patch_surface(p).mu_peak)
                .collect(),
            obstacles: self.scenario.obstacles.clone(),
            slope: SlopeView::of(&self.scenario.terrain),
            mu_map: Kinds::of(&self.scenario).plant_uses().patches,
        }
    }

    /// The scenario this run simulates.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Simulated time of the next sample [s].
    pub fn time(&self) -> f64 {
        self.clock.at(self.step_index)
    }

    /// Number of steps in the whole run; it records one more row, at t = duration.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Index of the next sample.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// True once the row at t = duration has been produced.
    pub fn is_finished(&self) -> bool {
        self.step_index > self.total_steps
    }

    /// Samples the current instant (sensors and control at a control sample, truth), returns its
    /// row and advances the plant by one step.
    pub fn step(&mut self) -> Result<Row, Divergence> {
        let t = self.time();
        let dt = self.scenario.dt;
        if let Some((quantity, value, bound)) = self.plant.beyond_bounds() {
            return Err(Divergence {
                t,
                quantity,
                value,
                bound,
                cause: None,
            });
        }
        let state = self.state;
        let r = self.reference.sample(t);
        if self.at_control_sample() {
            let period = dt * self.steps_per_sample as f64;
            let out = self.controller.control(&self.measured, &r, period);
            if let Some(cause) = self.controller.failure() {
                return Err(Divergence {
                    t,
                    quantity: "controller",
                    value: f64::NAN,
                    bound: 0.0,
                    cause: Some(cause),
                });
            }
            check_command(t, &out.command)?;
            self.latest = out;
            self.pending
                .push_back((self.step_index + self.latency_steps, out));
        }
        // (H11): a command acts from its sample time + L_a and is held until the next one.
        while let Some(&(from, out)) = self.pending.front() {
            if from > self.step_index {
                break;
            }
            self.acting = out;
            self.pending.pop_front();
        }
        let command = self.acting.command;
        let truth = self.plant.step(t, dt, &command);
        if let Some(tau) = truth.applied_torque {
            let sum = self.applied_sum.get_or_insert([0.0; 2]);
            sum[0] += tau[0];
            sum[1] += tau[1];
        }
        let row = make_row(t, &state, &self.measured, &r.pose, &self.acting, &truth);
        self.step_index += 1;
        self.state = self.plant.state(self.time());
        self.sensors.advance(&self.state, dt);
        if self.at_control_sample() && !self.is_finished() {
            self.measure();
        }
        Ok(row)
    }

    /// Senses the control sample that starts now: the measurement the controller reads at it,
    /// with the applied torques averaged over the period that just ended.
    fn measure(&mut self) {
        self.measured = self.sensors.measure(self.time(), &self.state);
        let steps = self.steps_per_sample as f64;
        self.measured.applied_torque = self
            .applied_sum
            .take()
            .map(|sum| sum.map(|tau| tau / steps));
    }

    /// True where the next step starts with a control sample.
    pub fn at_control_sample(&self) -> bool {
        self.step_index.is_multiple_of(self.steps_per_sample)
    }

    /// Plant steps per control sample.
    pub fn steps_per_sample(&self) -> u64 {
        self.steps_per_sample
    }

    /// The measurement of the latest control sample: at a control sample, what the controller
    /// reads at the next step.
    pub fn measurement(&self) -> &Measurement {
        &self.measured
    }

    /// The reference at the time of the next step.
    pub fn reference_now(&self) -> ReferenceSample {
        self.reference.sample(self.time())
    }

    /// The output of the latest control sample (before any latency lets it act).
    pub fn latest_output(&self) -> &ControlOutput {
        &self.latest
    }

    /// The plant's true state at the next step: truth, for telemetry and tests, never for control.
    pub fn true_state(&self) -> &TrueState {
        &self.state
    }

    /// How the plant's friction solve fared so far.
    pub fn solver_report(&self) -> SolverReport {
        self.plant.solver_report()
    }

    /// Runs to the end, handing every row to `on_row`; stops at the first divergence.
    pub fn run(&mut self, mut on_row: impl FnMut(&Row)) -> Result<(), Divergence> {
        while !self.is_finished() {
            on_row(&self.step()?);
        }
        Ok(())
    }
}

fn check_command(t: f64, command: &Command) -> Result<(), Divergence> {
    let (names, values) = match command {
        Command::Torque(tau) => (["tau_right", "tau_left"], tau),
        Command::Velocity(v) => (["v_cmd", "omega_cmd"], v),
    };
    for (quantity, &value) in names.into_iter().zip(values) {
        if !value.is_finite() || value.abs() > COMMAND_BOUND {
            return Err(Divergence {
                t,
                quantity,
                value,
                bound: COMMAND_BOUND,
                cause: None,
            });
        }
    }
    Ok(())
}

/// The row of one step: the truth (pose, velocities, errors), what the controller measured at its
/// last sample and the output acting now.
fn make_row(
    t: f64,
    state: &TrueState,
    m: &Measurement,
    reference: &[f64; 3],
    out: &ControlOutput,
    truth: &PlantTruth,
) -> Row {
    let error: [f64; 3] = std::array::from_fn(|i| state.pose[i] - reference[i]);
    Row {
        t,
        pose: state.pose,
        reference: *reference,
        error,
        e_pos: math::hypot(error[0], error[1]),
        v: state.v,
        v_lat: state.v_lat,
        omega: state.omega,
        icr: Row::icr_of(state.v, state.v_lat, state.omega),
        torque: truth.applied_torque,
        torque_limited: truth.torque_limited,
        velocity_command: out.velocity_command,
        disturbance: truth.lumped_disturbance,
        disturbance_estimate: out.disturbance_estimate,
        measured_pose: m.pose,
        measured_velocity: [m.v, m.omega],
        kinematic_estimate: out.kinematic_estimate,
        traction_flag: out.traction_flag,
        wheel_rates: truth.wheel_rates,
        mu: truth.mu,
        slips: truth.slips,
        gamma_used: out.gamma_used,
        slip_ratio: truth.slip_ratio,
        tan_alpha: truth.tan_alpha,
        mu_cap: truth.mu_cap,
    }
}
