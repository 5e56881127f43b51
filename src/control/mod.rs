//! Controllers: pure math from a [`Measurement`] and a [`ReferenceSample`] to a [`Command`].
//!
//! A controller never reads the plant. It sees what docs/model.md F lists (pose, body velocities, wheel
//! rates, time) and keeps its own state (observer, oscillator phase, scaled time).

mod computed_torque;
mod external;
mod geso;
mod ground_speed;
mod kanayama;
mod kinematic_eso;
mod open_loop;
mod oscillator;
mod reference;
mod servo;
mod slip_control;
mod traction;
mod user;

pub use computed_torque::ComputedTorque;
pub use external::{CommandSlot, External};
pub use geso::{Geso, Levels, disturbance_gain};
pub use kanayama::{
    Compensation, Kanayama, KanayamaGains, TrackingCommand, compensated_command, pose_errors,
    tracking_command,
};
pub use kinematic_eso::KinematicEso;
pub use open_loop::OpenLoop;
pub use oscillator::{Oscillator, OscillatorGains};
pub use reference::{Reference, ReferenceSample};
pub use servo::{CascadeGains, Servoed};
pub use slip_control::{SlipControl, SlipGains};
pub use traction::{TractionGains, TractionRule};
pub use user::{Knob, UserLaw};

use crate::robot::DiffDriveModel;
pub use crate::robot::{Command, Measurement};
use crate::scenario::{ControllerKind, Kinds, Scenario, Signal};

/// A command together with the controller internals that the telemetry records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// The command to apply over the next step.
    pub command: Command,
    /// Velocity command [v, ω]: z_c of (A29), or the kinematic controller's output.
    pub velocity_command: Option<[f64; 2]>,
    /// The GESO's disturbance estimate f̂ (A33).
    pub disturbance_estimate: Option<[f64; 2]>,
    /// The kinematic ESO's estimates d̂1, d̂2, d̂3 (I2).
    pub kinematic_estimate: Option<[f64; 3]>,
    /// The traction rule's flag: a wheel slides (I6).
    pub traction_flag: Option<bool>,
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
            kinematic_estimate: None,
            traction_flag: None,
            gamma_used: None,
        }
    }
}

/// A feedback law with internal state, sampled once per fixed step; `Send`, so that runs can
/// move between threads.
pub trait Controller: Send {
    /// Computes the command at `m.t` for reference `r`, then advances the controller's own state
    /// by `dt` assuming the command is held over the step.
    fn control(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> ControlOutput;
    /// Takes the gains of `s` (same controller kind), keeping the internal state: observer,
    /// oscillator phase, integrators. Used for live tuning between steps.
    fn retune(&mut self, s: &Scenario);
    /// Why the law could not give its last command (a user's controller that raised); the run
    /// stops there. The built-in laws never fail.
    fn failure(&mut self) -> Option<String> {
        None
    }
    /// An independent copy in the same state (observer, integrators, phase), or `None` for a
    /// law that cannot be copied (one whose state lives outside skidpad, such as a Python
    /// object's).
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        None
    }
    /// Where an external law takes its commands (a copy's is its own); `None` for every other.
    fn command_slot(&self) -> Option<CommandSlot> {
        None
    }
}

/// [`Controller::boxed_clone`] of a law that is `Clone`.
pub fn cloned<T: Controller + Clone + 'static>(law: &T) -> Option<Box<dyn Controller>> {
    Some(Box::new(law.clone()))
}

/// Builds the controller a (validated) scenario names. Where the plant has a velocity servo
/// (docs/model.md E) the law is wrapped in it; torque commands pass through it unchanged.
pub fn build(s: &Scenario, initial: &Measurement) -> Box<dyn Controller> {
    drive(s, law(s, initial), initial)
}

/// What the law of a (validated) scenario outputs: what an external law in its place gives too.
pub fn signal_of(s: &Scenario) -> Signal {
    match s.controller.kind.info().output {
        Some(signal) => signal,
        None => match OpenLoop::from_config(&s.controller, &s.robot).signal() {
            crate::scenario::OpenLoopSignal::Torque => Signal::Torque,
            crate::scenario::OpenLoopSignal::Velocity => Signal::Velocity,
        },
    }
}

/// True where a law giving `signal` can drive the plant of `s`: the plant takes it, or a servo
/// turns body velocities into its torques.
pub fn accepts(s: &Scenario, signal: Signal) -> bool {
    let uses = Kinds::of(s).plant_uses();
    uses.takes(signal) || (uses.servo && signal == Signal::Velocity)
}

/// The law a (validated) scenario names, without the servo.
fn law(s: &Scenario, initial: &Measurement) -> Box<dyn Controller> {
    let c = &s.controller;
    match c.kind {
        ControllerKind::Geso => Box::new(
            Geso::new(
                DiffDriveModel::of_scenario(s),
                KanayamaGains::from_config(c),
                c.lambda,
                c.omega_o,
                initial,
            )
            .with_levels(Levels::of(s)),
        ),
        ControllerKind::ComputedTorque => Box::new(ComputedTorque::new(
            DiffDriveModel::of_scenario(s),
            KanayamaGains::from_config(c),
            c.lambda,
        )),
        ControllerKind::Oscillator => Box::new(Oscillator::new(OscillatorGains::from_config(c))),
        ControllerKind::Kanayama => Box::new(Kanayama::new(KanayamaGains::from_config(c))),
        ControllerKind::OpenLoop => Box::new(OpenLoop::from_config(c, &s.robot)),
        ControllerKind::SlipControl => Box::new(SlipControl::new(
            SlipGains::from_config(c),
            &s.robot,
            initial,
        )),
    }
}

/// Lets `law` drive the plant of `s`: wrapped in the velocity servo (docs/model.md E) where the
/// plant has one, so that a velocity law drives a torque plant; as it is elsewhere.
pub fn drive(s: &Scenario, law: Box<dyn Controller>, initial: &Measurement) -> Box<dyn Controller> {
    if Kinds::of(s).plant_uses().servo {
        Box::new(Servoed::new(law, &s.robot, &s.servo, initial))
    } else {
        law
    }
}
