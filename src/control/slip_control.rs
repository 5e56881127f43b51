//! Slip control (docs/model.md N.3): a PI per side on the *measured* slip ratio, which brakes
//! (ABS) or drives (traction control) each side's wheels at a target slip.
//!
//! The measured slip ratio of a side is κ̂ = (r w_enc − v̂_w) / max(r |w_enc|, |v̂_w|, v_floor),
//! with w_enc the encoder rate and v̂_w = v̂_p ± b ω_g the side's ground speed: the ground speed of
//! the pose fixes (I4) plus the gyro's yaw. Truth is never read.

use super::ground_speed::GroundSpeed;
use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::scenario::{ControllerConfig, RobotConfig, Scenario};

/// Gains of the slip controller, from `[controller]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipGains {
    /// Target slip ratio κ* per side [right, left]: > 0 driving, < 0 braking (K8).
    pub target: [f64; 2],
    /// Proportional gain on the slip-ratio error [N m].
    pub kp: f64,
    /// Integral gain on the slip-ratio error [N m/s].
    pub ki: f64,
    /// Floor of the speed the slip ratio is divided by [m/s].
    pub speed_floor: f64,
    /// Bandwidth ω_v of the ground-speed observer (I4) [rad/s].
    pub omega_v: f64,
}

impl SlipGains {
    /// The gains of a scenario's controller section.
    pub fn from_config(c: &ControllerConfig) -> Self {
        Self {
            target: c.slip_target,
            kp: c.slip_kp,
            ki: c.slip_ki,
            speed_floor: c.slip_speed_floor,
            omega_v: c.omega_v,
        }
    }
}

/// The controller's state: the observer and each side's integral.
#[derive(Debug, Clone)]
pub struct SlipControl {
    gains: SlipGains,
    /// Wheel radius r and half track b [m], and the torque limit [N m].
    radius: f64,
    half_track: f64,
    torque_limit: f64,
    /// The measurement's wheel rates are [right, left] (diff drive) or [left, right] (skid steer).
    left_first: bool,
    ground: GroundSpeed,
    integral: [f64; 2],
}

impl SlipControl {
    /// The controller of a robot, starting at the first measurement `m`.
    pub fn new(gains: SlipGains, robot: &RobotConfig, m: &Measurement) -> Self {
        let (radius, half_track, left_first) = match robot {
            RobotConfig::DiffDrive(r) => (r.r, r.b, false),
            RobotConfig::SkidSteer(r) => (r.r, r.c, true),
        };
        Self {
            ground: GroundSpeed::new(gains.omega_v, m),
            gains,
            radius,
            half_track,
            torque_limit: robot.drive_train().tau_stall,
            left_first,
            integral: [0.0; 2],
        }
    }

    /// The encoder rates of each side [right, left] [rad/s].
    fn side_rates(&self, m: &Measurement) -> [f64; 2] {
        let [a, b] = m.wheel_rates;
        if self.left_first { [b, a] } else { [a, b] }
    }

    /// The measured slip ratio κ̂ of each side [right, left] at ground speed `ground` [m/s].
    fn measured_slip(&self, m: &Measurement, ground: f64) -> [f64; 2] {
        let rates = self.side_rates(m);
        let yaw = self.half_track * m.omega;
        let sides = [ground + yaw, ground - yaw];
        std::array::from_fn(|j| {
            let rim = self.radius * rates[j];
            let speed = rim.abs().max(sides[j].abs()).max(self.gains.speed_floor);
            (rim - sides[j]) / speed
        })
    }
}

impl Controller for SlipControl {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        super::cloned(self)
    }

    fn control(&mut self, m: &Measurement, _r: &ReferenceSample, dt: f64) -> ControlOutput {
        let ground = self.ground.update(m, dt);
        let kappa = self.measured_slip(m, ground);
        let g = self.gains;
        let limit = self.torque_limit;
        let rates = self.side_rates(m);
        let torque: [f64; 2] = std::array::from_fn(|j| {
            let error = g.target[j] - kappa[j];
            let asked = g.kp * error + g.ki * self.integral[j];
            // A brake (κ* < 0) only resists its wheel's turning (N.3): it slows the wheel to
            // rest and never spins it backwards, so a stopped robot stays stopped.
            let (lo, hi) = match (g.target[j] < 0.0, rates[j]) {
                (false, _) => (-limit, limit),
                (true, w) if w > 0.0 => (-limit, 0.0),
                (true, w) if w < 0.0 => (0.0, limit),
                (true, _) => (0.0, 0.0),
            };
            let out = asked.clamp(lo, hi);
            // Integrate only while the motor can still act on the error (no wind-up).
            if out == asked || asked.signum() != error.signum() {
                self.integral[j] += error * dt;
            }
            out
        });
        ControlOutput::command(Command::Torque(torque))
    }

    fn retune(&mut self, s: &Scenario) {
        self.gains = SlipGains::from_config(&s.controller);
        self.ground.retune(self.gains.omega_v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::DiffDriveConfig;

    #[test]
    fn the_measured_slip_is_the_rim_against_the_ground_speed_of_each_side() {
        let gains = SlipGains {
            target: [-0.1, -0.1],
            kp: 10.0,
            ki: 100.0,
            speed_floor: 0.1,
            omega_v: 40.0,
        };
        let robot = RobotConfig::DiffDrive(DiffDriveConfig::default());
        let c = SlipControl::new(gains, &robot, &Measurement::default());
        // 2 m/s over the ground, turning at 1 rad/s: the right side moves at 2.15 m/s; its rim
        // at 0.9 × that brakes at κ = −0.1, the left rim at 1.85 m/s rolls.
        let m = Measurement {
            omega: 1.0,
            wheel_rates: [0.9 * 2.15 / 0.15, 1.85 / 0.15],
            ..Measurement::default()
        };
        let [right, left] = c.measured_slip(&m, 2.0);
        assert!(
            (right + 0.1).abs() < 1e-12 && left.abs() < 1e-12,
            "{right}, {left}"
        );
        // At standstill the floor keeps it finite: a rim at 0.05 m/s reads 0.5.
        let still = Measurement {
            wheel_rates: [0.05 / 0.15; 2],
            ..Measurement::default()
        };
        assert!((c.measured_slip(&still, 0.0)[0] - 0.5).abs() < 1e-12);
    }
}
