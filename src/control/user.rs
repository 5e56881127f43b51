//! A law of the user's own in the window (a Python object through `skidpad.open`): how to
//! build it for a run, and the numbers it offers as sliders.

use super::{Controller, Measurement};
use crate::scenario::Scenario;

/// One number a user's law exposes, with the range of its slider.
#[derive(Debug, Clone, PartialEq)]
pub struct Knob {
    /// Its name (an attribute of the user's object).
    pub name: String,
    /// Lowest slider value.
    pub low: f64,
    /// Highest slider value.
    pub high: f64,
    /// The value now.
    pub value: f64,
}

/// A controller of the user's, which the window runs in place of the scenario's own.
pub trait UserLaw: Send + Sync {
    /// What the window calls it (the class name).
    fn name(&self) -> String;
    /// The law for a run of `s` from `initial` (a reset or a seek builds a new one).
    fn build(&self, s: &Scenario, initial: &Measurement) -> Box<dyn Controller>;
    /// The numbers it offers as sliders, with their values now.
    fn knobs(&self) -> Vec<Knob>;
    /// Sets one of them, live; the error says why it was refused.
    fn set_knob(&self, name: &str, value: f64) -> Result<(), String>;
}
