//! Controllers: pure math from a [`Measurement`] and a [`ReferenceSample`] to a [`Command`].
//!
//! A controller never reads the plant. It sees what SPEC F lists (pose, body velocities, wheel
//! rates, time) and keeps its own state (observer, oscillator phase, scaled time).

mod computed_torque;
pub mod dixon;
mod geso;
mod kanayama;
mod open_loop;
mod oscillator;
mod reference;
mod servo;

pub use computed_torque::ComputedTorque;
pub use geso::{Geso, disturbance_gain};
pub use kanayama::{Kanayama, KanayamaGains, TrackingCommand, tracking_command};
pub use open_loop::OpenLoop;
pub use oscillator::{Oscillator, OscillatorGains};
pub use reference::{Reference, ReferenceSample};
pub use servo::{CascadeGains, DEFAULT_A_MAX, DEFAULT_ALPHA_MAX, Servoed};

use crate::robot::DiffDriveModel;
use crate::scenario::{ControllerKind, PlantKind, RobotConfig, Scenario};

/// What a controller reads of the plant (SPEC F).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Time [s].
    pub t: f64,
    /// Pose [x, y, θ] of the reference point; θ is not wrapped.
    pub pose: [f64; 3],
    /// Forward body velocity of the reference point [m/s].
    pub v: f64,
    /// Yaw rate [rad/s].
    pub omega: f64,
    /// Wheel spin rates [rad/s]: diff-drive [right, left], skid-steer [left, right]; the ideal
    /// skid-steer plant has none and reports zeros.
    pub wheel_rates: [f64; 2],
}

/// What a controller asks of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Drive torques [τ_right, τ_left] [N m], already saturated (A15).
    Torque([f64; 2]),
    /// Body velocities [v, ω] [m/s, rad/s].
    Velocity([f64; 2]),
}

/// A command together with the controller internals that the telemetry records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// The command to apply over the next step.
    pub command: Command,
    /// Velocity command [v, ω]: z_c of (A29), or the kinematic controller's output.
    pub velocity_command: Option<[f64; 2]>,
    /// The GESO's disturbance estimate f̂ (A33).
    pub disturbance_estimate: Option<[f64; 2]>,
    /// |v_x ω| after velocity scaling (B35) [m/s²].
    pub gamma_used: Option<f64>,
}

impl ControlOutput {
    /// An output with only a command.
    pub fn command(command: Command) -> Self {
        Self {
            command,
            velocity_command: None,
            disturbance_estimate: None,
            gamma_used: None,
        }
    }
}

/// A feedback law with internal state, sampled once per fixed step.
pub trait Controller {
    /// Computes the command at `m.t` for reference `r`, then advances the controller's own state
    /// by `dt` assuming the command is held over the step.
    fn control(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> ControlOutput;
    /// Takes the gains of `s` (same controller kind), keeping the internal state: observer,
    /// oscillator phase, integrators. Used for live tuning between steps.
    fn retune(&mut self, s: &Scenario);
}

/// Builds the controller a (validated) scenario names. On the rapier plant a velocity-level
/// controller is wrapped in the servo of SPEC E.
pub fn build(s: &Scenario, initial: &Measurement) -> Box<dyn Controller> {
    let c = &s.controller;
    let law: Box<dyn Controller> = match (&s.robot, c.kind) {
        (RobotConfig::DiffDrive(robot), ControllerKind::Geso) => Box::new(Geso::new(
            DiffDriveModel::nominal(robot),
            KanayamaGains::from_config(c),
            c.lambda.unwrap_or(DEFAULT_LAMBDA),
            c.omega_o.unwrap_or(DEFAULT_OMEGA_O),
            initial,
        )),
        (RobotConfig::DiffDrive(robot), ControllerKind::ComputedTorque) => {
            Box::new(ComputedTorque::new(
                DiffDriveModel::nominal(robot),
                KanayamaGains::from_config(c),
                c.lambda.unwrap_or(DEFAULT_LAMBDA),
            ))
        }
        (_, ControllerKind::Oscillator) => {
            Box::new(Oscillator::new(OscillatorGains::from_config(c)))
        }
        (_, ControllerKind::Kanayama) => Box::new(Kanayama::new(KanayamaGains::from_config(c))),
        (robot, _) => Box::new(OpenLoop::from_config(c, robot)),
    };
    if s.plant.kind == PlantKind::Rapier {
        Box::new(Servoed::new(law, &s.robot, &s.servo, initial))
    } else {
        law
    }
}

/// Default velocity-loop poles Λ = 20·I [1/s] (A36).
pub const DEFAULT_LAMBDA: [f64; 2] = [20.0, 20.0];
/// Default observer bandwidth ω_o = 100 rad/s (A34).
pub const DEFAULT_OMEGA_O: f64 = 100.0;
