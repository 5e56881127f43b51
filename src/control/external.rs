//! The caller's own law: a controller that runs outside skidpad (a Python function, a test)
//! and hands its command in before each control sample.

use std::sync::{Arc, Mutex, PoisonError};

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::scenario::{Scenario, Signal};

/// Where the caller puts the command for the next control sample; shared with its
/// [`External`] controller.
#[derive(Debug, Clone, Default)]
pub struct CommandSlot(Arc<Mutex<[f64; 2]>>);

impl CommandSlot {
    /// Holds `command` from the next control sample on: torques [τ_right, τ_left] [N m], or
    /// body velocities [v, ω] [m/s, rad/s], as the controller's signal says.
    pub fn set(&self, command: [f64; 2]) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = command;
    }

    /// The command held now.
    pub fn get(&self) -> [f64; 2] {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A new slot holding the same command, shared with nothing.
    fn detached(&self) -> Self {
        Self(Arc::new(Mutex::new(self.get())))
    }
}

/// A law whose every command comes from its [`CommandSlot`]; it holds the last one given
/// (zeros before the first). A copy gets a slot of its own (see [`Controller::command_slot`]).
#[derive(Debug)]
pub struct External {
    signal: Signal,
    slot: CommandSlot,
}

impl External {
    /// A law that outputs `signal` from a new slot, which it returns too.
    pub fn new(signal: Signal) -> (Self, CommandSlot) {
        let slot = CommandSlot::default();
        (
            Self {
                signal,
                slot: slot.clone(),
            },
            slot,
        )
    }
}

impl Controller for External {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        Some(Box::new(Self {
            signal: self.signal,
            slot: self.slot.detached(),
        }))
    }

    fn command_slot(&self) -> Option<CommandSlot> {
        Some(self.slot.clone())
    }

    fn control(&mut self, _m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
        let value = self.slot.get();
        match self.signal {
            Signal::Torque => ControlOutput::command(Command::Torque(value)),
            Signal::Velocity => ControlOutput {
                velocity_command: Some(value),
                ..ControlOutput::command(Command::Velocity(value))
            },
        }
    }

    fn retune(&mut self, _s: &Scenario) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_outputs_what_the_slot_holds_in_its_signal() {
        let (mut law, slot) = External::new(Signal::Velocity);
        let m = Measurement::default();
        let r = ReferenceSample::default();
        assert_eq!(
            law.control(&m, &r, 0.01).command,
            Command::Velocity([0.0; 2])
        );
        slot.set([0.4, -0.2]);
        let out = law.control(&m, &r, 0.01);
        assert_eq!(out.command, Command::Velocity([0.4, -0.2]));
        assert_eq!(out.velocity_command, Some([0.4, -0.2]));
        let (mut law, slot) = External::new(Signal::Torque);
        slot.set([1.5, 2.5]);
        assert_eq!(
            law.control(&m, &r, 0.01).command,
            Command::Torque([1.5, 2.5])
        );
    }
}
