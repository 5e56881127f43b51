//! Open-loop commands: a constant pair, or a piecewise-constant schedule.

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::scenario::{ControllerConfig, OpenLoopSignal, RobotConfig, Scenario, ScheduleStep};

/// Outputs `value` until the first schedule step, then each step's value from its time on.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    signal: OpenLoopSignal,
    value: [f64; 2],
    schedule: Vec<ScheduleStep>,
}

impl OpenLoop {
    /// The open-loop controller of a scenario; torques by default on the diff-drive robot,
    /// velocities on the skid-steering one.
    pub fn from_config(c: &ControllerConfig, robot: &RobotConfig) -> Self {
        let default_signal = match robot {
            RobotConfig::DiffDrive(_) => OpenLoopSignal::Torque,
            RobotConfig::SkidSteer(_) => OpenLoopSignal::Velocity,
        };
        Self {
            signal: c.signal.unwrap_or(default_signal),
            value: c.value,
            schedule: c.schedule.clone().unwrap_or_default(),
        }
    }

    /// What it outputs.
    pub fn signal(&self) -> OpenLoopSignal {
        self.signal
    }

    fn value_at(&self, t: f64) -> [f64; 2] {
        self.schedule
            .iter()
            .rev()
            .find(|step| step.t <= t)
            .map_or(self.value, |step| step.value)
    }
}

impl Controller for OpenLoop {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        super::cloned(self)
    }

    fn control(&mut self, m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
        let value = self.value_at(m.t);
        match self.signal {
            OpenLoopSignal::Torque => ControlOutput::command(Command::Torque(value)),
            OpenLoopSignal::Velocity => ControlOutput {
                velocity_command: Some(value),
                ..ControlOutput::command(Command::Velocity(value))
            },
        }
    }

    fn retune(&mut self, s: &Scenario) {
        *self = Self::from_config(&s.controller, &s.robot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_is_piecewise_constant() {
        let config = ControllerConfig {
            value: [1.0, 1.0],
            schedule: Some(vec![
                ScheduleStep {
                    t: 2.0,
                    value: [5.0, 0.0],
                },
                ScheduleStep {
                    t: 4.0,
                    value: [0.0, -1.0],
                },
            ]),
            ..Default::default()
        };
        let ol = OpenLoop::from_config(&config, &RobotConfig::default());
        assert_eq!(ol.value_at(0.0), [1.0, 1.0]);
        assert_eq!(ol.value_at(2.0), [5.0, 0.0]);
        assert_eq!(ol.value_at(3.999), [5.0, 0.0]);
        assert_eq!(ol.value_at(10.0), [0.0, -1.0]);
    }
}
