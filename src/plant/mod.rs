//! Plants: what integrates the robot between controller samples.
//!
//! The ideal plants are the seed papers' own ODE models (docs/model.md A.4 and B.2), integrated with RK4
//! at the scenario's step; the rapier plant (docs/model.md D, H) makes skid and slip happen. A plant reports
//! its [`TrueState`], from which the robot's sensors build what a controller reads
//! ([`Sensors`](crate::robot::Sensors)), and the [`PlantTruth`] that only the telemetry sees.

mod ideal_diff_drive;
mod ideal_skid_steer;
mod injection;
pub mod rapier;
mod rk4;
pub mod terrain;

pub use ideal_diff_drive::IdealDiffDrive;
pub use ideal_skid_steer::IdealSkidSteer;
pub use injection::SkidSlipInjection;
pub use rapier::RapierPlant;

use crate::robot::{Command, TrueState};
use crate::scenario::{PlantKind, RobotConfig, Scenario, Surface, TerrainConfig};

/// How the rapier plant's friction solve (D10) fared: its work, and how often it missed its
/// tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverReport {
    /// Steps solved.
    pub steps: u64,
    /// Newton iterations over all steps.
    pub iterations: u64,
    /// Steps whose Newton solve stopped before it converged.
    pub unconverged: u64,
    /// Time of the first such step [s].
    pub first: Option<f64>,
}

impl SolverReport {
    /// Counts a solved step and its Newton iterations.
    pub fn record(&mut self, iterations: usize) {
        self.steps += 1;
        self.iterations += iterations as u64;
    }

    /// Counts a step at `t` whose solve stopped after `iterations` without converging.
    pub fn record_failure(&mut self, t: f64, iterations: usize) {
        if self.first.is_none() {
            log::warn!(
                "t = {t:.3} s: the friction solve (D10) stopped after {iterations} Newton \
                 iterations without meeting its tolerance; the step used its last iterate"
            );
        }
        self.unconverged += 1;
        self.first.get_or_insert(t);
    }
}

/// Quantities a controller may not read, for telemetry and tests (docs/model.md D7–D8, F, H).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantTruth {
    /// The torques the wheels actually receive, after the motor envelope (H1, H2)
    /// [τ_right, τ_left] [N m].
    pub applied_torque: Option<[f64; 2]>,
    /// The torque limit or the motor envelope cut the command this step (H1).
    pub torque_limited: Option<bool>,
    /// The lumped disturbance f seen by a velocity controller, (A14) [m/s², rad/s²].
    pub lumped_disturbance: Option<[f64; 2]>,
    /// Wheel slip rates ζ_i [rad/s] (D7).
    pub slips: [Option<f64>; 4],
    /// True spin rate of each wheel [rad/s].
    pub wheel_rates: [Option<f64>; 4],
    /// Friction coefficient μ_i under each wheel (D2).
    pub mu: [Option<f64>; 4],
    /// Slip ratio κ_i = −σ_x,i of each wheel (K2), (K8).
    pub slip_ratio: [Option<f64>; 4],
    /// tan α_i = σ_y,i of each wheel (K2), (K8).
    pub tan_alpha: [Option<f64>; 4],
    /// The coefficient μ_c,i each wheel's law works under this step (N5).
    pub mu_cap: [Option<f64>; 4],
}

/// The first of `values`, each (name, value, bound), that is not finite or beyond its bound.
fn first_beyond<const N: usize>(
    values: [(&'static str, f64, f64); N],
) -> Option<(&'static str, f64, f64)> {
    values
        .into_iter()
        .find(|&(_, value, bound)| !value.is_finite() || value.abs() > bound)
}

/// A simulated robot that a controller drives; `Send`, so that runs can move between threads.
pub trait Plant: Send {
    /// The true motion at time `t`.
    fn state(&self, t: f64) -> TrueState;
    /// Integrates from `t` to `t + dt` with `command` held, and returns the truth at `t` before
    /// the step (what the row of time `t` reports): one call, so that a plant works out its
    /// contacts and drive train once a step.
    fn step(&mut self, t: f64, dt: f64, command: &Command) -> PlantTruth;
    /// The first state value that is not finite or beyond its sane bound, as (name, value,
    /// bound), for divergence detection.
    fn beyond_bounds(&self) -> Option<(&'static str, f64, f64)>;
    /// Takes new ground friction between steps (live tuning); plants without friction ignore it.
    fn set_terrain(&mut self, terrain: &TerrainConfig);
    /// What the scene draws of the robot: wheel contacts with their slip and friction force.
    fn wheels(&self) -> Vec<WheelState>;
    /// How the plant's own solver fared; plants without one never miss.
    fn solver_report(&self) -> SolverReport {
        SolverReport::default()
    }
    /// An independent copy in the same state, which steps exactly as this one would.
    fn boxed_clone(&self) -> Box<dyn Plant>;
}

/// One wheel as the scene draws it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelState {
    /// Contact point in the body frame, relative to the reference point [m].
    pub position: [f64; 2],
    /// Slip rate ζ (D7) [rad/s], 0 where the plant has no wheel spin.
    pub slip: f64,
    /// Friction force on the chassis, world frame [N] (rapier plant only).
    pub force: Option<[f64; 2]>,
    /// Friction capacity μN [N] (rapier plant only).
    pub capacity: Option<f64>,
    /// Slip velocity s⁺ at the end of the last step, world frame [m/s] (rapier plant only).
    pub slip_velocity: Option<[f64; 2]>,
    /// The reference speed V of (K1) at the start of the last step [m/s] (rapier plant only).
    pub reference_speed: Option<f64>,
    /// Friction coefficient μ_i under the wheel (D2) (rapier plant only).
    pub mu: Option<f64>,
    /// The coefficient its law worked under in the last step, μ_c,i (N5) (rapier plant only).
    pub mu_cap: Option<f64>,
    /// The surface under the wheel (N1) (rapier plant only).
    pub surface: Option<Surface>,
    /// The wheel runs at its motor's free speed (H1).
    pub at_free_speed: bool,
}

/// Builds the plant a validated scenario names.
pub fn build(s: &Scenario) -> Box<dyn Plant> {
    if s.plant.kind == PlantKind::Rapier {
        return Box::new(rapier::RapierPlant::new(s));
    }
    match &s.robot {
        RobotConfig::DiffDrive(robot) => {
            Box::new(IdealDiffDrive::new(robot, &s.disturbance, &s.initial))
        }
        RobotConfig::SkidSteer(robot) => Box::new(IdealSkidSteer::new(
            robot,
            &s.terrain,
            &s.disturbance,
            &s.initial,
            crate::robot::DiffDriveModel::of_scenario(s),
        )),
    }
}

/// Position bound beyond which a run counts as diverged [m].
pub const POSITION_BOUND: f64 = 1e5;
/// Speed bound beyond which a run counts as diverged [m/s].
pub const SPEED_BOUND: f64 = 1e3;
/// Yaw-rate bound beyond which a run counts as diverged [rad/s].
pub const YAW_RATE_BOUND: f64 = 1e3;
