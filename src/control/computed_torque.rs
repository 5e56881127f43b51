//! Computed-torque ("feedback linearisation") baseline without a disturbance estimate (A41).

use glam::{DMat2, DVec2};

use super::kanayama::{KanayamaGains, tracking_command};
use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::robot::DiffDriveModel;
use crate::scenario::Scenario;

/// τ = B⁻¹(ż_c − g(y_m) − Λ(y_m − z_c)) (A41), saturated (A15).
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    model: DiffDriveModel,
    gains: KanayamaGains,
    lambda: DMat2,
}

impl ComputedTorque {
    /// A baseline controller on the nominal `model` with poles Λ = diag(`lambda`).
    pub fn new(model: DiffDriveModel, gains: KanayamaGains, lambda: [f64; 2]) -> Self {
        Self {
            model,
            gains,
            lambda: DMat2::from_diagonal(DVec2::from(lambda)),
        }
    }
}

impl Controller for ComputedTorque {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        super::cloned(self)
    }

    fn control(&mut self, m: &Measurement, r: &ReferenceSample, _dt: f64) -> ControlOutput {
        let track = tracking_command(m, r, self.gains);
        let (z_c, z_c_dot) = (DVec2::from(track.z_c), DVec2::from(track.z_c_dot));
        let y = DVec2::new(m.v, m.omega);
        let tau = self.model.input_inverse()
            * (z_c_dot - self.model.coupling(y) - self.lambda * (y - z_c)); // (A41)
        ControlOutput {
            velocity_command: Some(track.z_c),
            ..ControlOutput::command(Command::Torque(self.model.saturate(tau).to_array()))
        }
    }

    fn retune(&mut self, s: &Scenario) {
        let c = &s.controller;
        self.gains = KanayamaGains::from_config(c);
        let lambda = c.lambda;
        self.lambda = DMat2::from_diagonal(DVec2::from(lambda));
    }
}
