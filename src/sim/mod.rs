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

pub use clock::Clock;
pub use export::{CsvWriter, McapWriter, Selection};
pub use history::{History, RECENT_ROWS, Series, decimate};
pub use record::{RecordedEdit, SessionRecord};
pub use run_log::RunLog;
pub use session::{MAX_STEPS_PER_FRAME, SPEED_FACTORS, Session, Speed, Status, Variant};
pub use summary::Summary;
pub use telemetry::{COLUMNS, Column, ICR_MIN_YAW_RATE, Row};
pub use view::{ReferenceView, RobotView, SceneView, wheel_size};

use std::fmt;

use crate::control::{self, Command, ControlOutput, Controller, Measurement, Reference};
use crate::plant::terrain::Terrain;
use crate::plant::{self, Plant, PlantTruth};
use crate::robot::Outline;
use crate::scenario::{ReferenceConfig, Scenario, ScenarioError};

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
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
pub struct Sim {
    scenario: Scenario,
    plant: Box<dyn Plant>,
    controller: Box<dyn Controller>,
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
        Self::with_controller(scenario, |plant| {
            control::build(scenario, &plant.measure(0.0))
        })
    }

    /// Builds the run with a controller of the caller's making (for experiments and tests);
    /// `make` receives the plant at t = 0.
    pub fn with_controller(
        scenario: &Scenario,
        make: impl FnOnce(&dyn Plant) -> Box<dyn Controller>,
    ) -> Self {
        let plant = plant::build(scenario);
        let controller = make(plant.as_ref());
        let reference = Reference::new(&scenario.reference);
        Self {
            path: std::sync::Arc::new(sample_path(scenario, &reference)),
            scenario: scenario.clone(),
            plant,
            controller,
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
            let m = self.plant.measure(self.time());
            self.controller = control::build(&updated, &m);
        } else {
            self.controller.retune(&updated);
        }
        if updated.terrain != self.scenario.terrain {
            self.plant.set_terrain(&updated.terrain);
        }
        self.scenario = updated;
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
        let m = self.plant.measure(t);
        let robot = RobotView {
            pose: m.pose,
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
            obstacles: self.scenario.obstacles.clone(),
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

    /// Samples the current instant (measurement, control, truth), returns its row and advances
    /// the plant by one step.
    pub fn step(&mut self) -> Result<Row, Divergence> {
        let t = self.time();
        let dt = self.scenario.dt;
        for (quantity, value, bound) in self.plant.state_bounds() {
            if !value.is_finite() || value.abs() > bound {
                return Err(Divergence {
                    t,
                    quantity,
                    value,
                    bound,
                });
            }
        }
        let m = self.plant.measure(t);
        let r = self.reference.sample(t);
        let out = self.controller.control(&m, &r, dt);
        check_command(t, &out.command)?;
        let truth = self.plant.truth(t, &out.command);
        let row = make_row(&m, &r.pose, &out, &truth);
        self.plant.step(t, dt, &out.command);
        self.step_index += 1;
        Ok(row)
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
            });
        }
    }
    Ok(())
}

fn make_row(m: &Measurement, reference: &[f64; 3], out: &ControlOutput, truth: &PlantTruth) -> Row {
    let error: [f64; 3] = std::array::from_fn(|i| m.pose[i] - reference[i]);
    Row {
        t: m.t,
        pose: m.pose,
        reference: *reference,
        error,
        e_pos: error[0].hypot(error[1]),
        v: m.v,
        v_lat: truth.v_lat,
        omega: m.omega,
        icr: Row::icr_of(m.v, truth.v_lat, m.omega),
        torque: truth.applied_torque,
        velocity_command: out.velocity_command,
        disturbance: truth.lumped_disturbance,
        disturbance_estimate: out.disturbance_estimate,
        mu_true: truth.v_lat,
        slips: truth.slips,
        gamma_used: out.gamma_used,
    }
}
