//! The cascade velocity servo (E1)–(E4): it lets a velocity-level controller (oscillator,
//! Kanayama, open-loop velocities) drive a torque plant.

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::scenario::{RobotConfig, ServoConfig};

/// Gains of the servo; defaults from SPEC E for the skid-steering robot, and scaled to the
/// heavier diff-drive robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Apply the rate limiter (E2).
    pub rate_limiter: bool,
    /// Acceleration limit [m/s²] (E2).
    pub a_max: f64,
    /// Yaw-acceleration limit [rad/s²] (E2).
    pub alpha_max: f64,
    /// Outer proportional gains [v, ω] (E3).
    pub outer_kp: [f64; 2],
    /// Outer integral gains [v, ω] [1/s] (E3).
    pub outer_ki: [f64; 2],
    /// Outer integrator bounds [m/s, rad/s] (E3).
    pub outer_limit: [f64; 2],
    /// Effective track factor χ (E4).
    pub chi: f64,
    /// Inner proportional gain [N m s/rad] (E4).
    pub inner_kp: f64,
    /// Inner integral gain [N m/rad] (E4).
    pub inner_ki: f64,
    /// Inner integrator bound [N m] (E4).
    pub inner_limit: f64,
    /// Half track c, or b for the diff-drive robot [m].
    pub half_track: f64,
    /// Wheel radius [m].
    pub radius: f64,
    /// Torque limit [N m].
    pub tau_max: f64,
}

impl ServoGains {
    /// The servo gains of a scenario, with the robot's defaults for unset values.
    pub fn new(robot: &RobotConfig, c: &ServoConfig) -> Self {
        let defaults = match robot {
            RobotConfig::SkidSteer(r) => Self {
                rate_limiter: true,
                a_max: 6.0,
                alpha_max: 60.0,
                outer_kp: [0.5, 1.0],
                outer_ki: [5.0, 5.0],
                outer_limit: [1.0, 3.0],
                // χ = 2.3 for c = 0.034 m and 1.3 for c = 0.06 m (E4): interpolate linearly.
                chi: (2.3 + (r.c - 0.034) * (1.3 - 2.3) / (0.06 - 0.034)).clamp(1.0, 3.0),
                inner_kp: 0.02,
                inner_ki: 0.5,
                inner_limit: r.tau_max,
                half_track: r.c,
                radius: r.r,
                tau_max: r.tau_max,
            },
            // The diff-drive robot's wheels do not scrub sideways: χ = 1. Its explicit inner
            // loop is stable for K_p < 2 I_w / dt = 10 at 1 ms, so K_p = 5 [C].
            RobotConfig::DiffDrive(r) => Self {
                rate_limiter: true,
                a_max: 6.0,
                alpha_max: 60.0,
                outer_kp: [0.5, 1.0],
                outer_ki: [5.0, 5.0],
                outer_limit: [1.0, 3.0],
                chi: 1.0,
                inner_kp: 5.0,
                inner_ki: 50.0,
                inner_limit: r.tau_max,
                half_track: r.b,
                radius: r.r,
                tau_max: r.tau_max,
            },
        };
        Self {
            rate_limiter: c.rate_limiter.unwrap_or(defaults.rate_limiter),
            a_max: c.a_max.unwrap_or(defaults.a_max),
            alpha_max: c.alpha_max.unwrap_or(defaults.alpha_max),
            outer_kp: c.outer_kp.unwrap_or(defaults.outer_kp),
            outer_ki: c.outer_ki.unwrap_or(defaults.outer_ki),
            outer_limit: c.outer_limit.unwrap_or(defaults.outer_limit),
            chi: c.chi.unwrap_or(defaults.chi),
            inner_kp: c.inner_kp.unwrap_or(defaults.inner_kp),
            inner_ki: c.inner_ki.unwrap_or(defaults.inner_ki),
            inner_limit: c.inner_limit.unwrap_or(defaults.inner_limit),
            ..defaults
        }
    }
}

/// A velocity-level controller followed by the servo; outputs saturated torques
/// [τ_right, τ_left].
pub struct Servoed {
    inner: Box<dyn Controller>,
    gains: ServoGains,
    /// Rate-limited command (v̄, ω̄) (E2).
    limited: [f64; 2],
    /// Outer integrators (I_v, I_ω) (E3).
    outer: [f64; 2],
    /// Inner integrators per side [right, left] (E4).
    inner_integrators: [f64; 2],
    saturated: bool,
}

impl Servoed {
    /// Wraps `inner`, starting the rate limiter at the measured velocities (bumpless start).
    pub fn new(inner: Box<dyn Controller>, gains: ServoGains, initial: &Measurement) -> Self {
        Self {
            inner,
            gains,
            limited: [initial.v, initial.omega],
            outer: [0.0; 2],
            inner_integrators: [0.0; 2],
            saturated: false,
        }
    }

    /// (E2)–(E4) for one step: velocity command → side torques.
    fn torques(&mut self, command: [f64; 2], m: &Measurement, dt: f64) -> [f64; 2] {
        let g = self.gains;
        // (E2) rate limiter
        let limits = [g.a_max * dt, g.alpha_max * dt];
        for k in 0..2 {
            self.limited[k] = if g.rate_limiter {
                self.limited[k] + (command[k] - self.limited[k]).clamp(-limits[k], limits[k])
            } else {
                command[k]
            };
        }
        // (E3) outer loop on the measured body velocities
        let errors = [self.limited[0] - m.v, self.limited[1] - m.omega];
        let set: [f64; 2] =
            std::array::from_fn(|k| self.limited[k] + g.outer_kp[k] * errors[k] + self.outer[k]);
        if !self.saturated {
            for k in 0..2 {
                self.outer[k] = (self.outer[k] + g.outer_ki[k] * errors[k] * dt)
                    .clamp(-g.outer_limit[k], g.outer_limit[k]);
            }
        }
        // (E4) inner wheel-rate loop per side, [right, left]
        let turn = g.chi * g.half_track * set[1];
        let targets = [(set[0] + turn) / g.radius, (set[0] - turn) / g.radius];
        let mut tau = [0.0; 2];
        let mut saturated = false;
        for j in 0..2 {
            let e = targets[j] - m.wheel_rates[j];
            let raw = g.inner_kp * e + self.inner_integrators[j];
            tau[j] = raw.clamp(-g.tau_max, g.tau_max);
            let clipped = raw.abs() > g.tau_max;
            saturated |= clipped;
            if !clipped || e * tau[j] < 0.0 {
                self.inner_integrators[j] = (self.inner_integrators[j] + g.inner_ki * e * dt)
                    .clamp(-g.inner_limit, g.inner_limit);
            }
        }
        self.saturated = saturated;
        tau
    }
}

impl Controller for Servoed {
    fn control(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> ControlOutput {
        let out = self.inner.control(m, r, dt);
        match out.command {
            Command::Velocity(v) => ControlOutput {
                command: Command::Torque(self.torques(v, m, dt)),
                ..out
            },
            Command::Torque(_) => out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::SkidSteerConfig;

    struct Constant([f64; 2]);

    impl Controller for Constant {
        fn control(&mut self, _m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
            ControlOutput::command(Command::Velocity(self.0))
        }
    }

    fn servo(rate_limiter: bool) -> Servoed {
        let robot = RobotConfig::SkidSteer(SkidSteerConfig::default());
        let config = ServoConfig {
            rate_limiter: Some(rate_limiter),
            ..Default::default()
        };
        Servoed::new(
            Box::new(Constant([1.0, 0.0])),
            ServoGains::new(&robot, &config),
            &Measurement::default(),
        )
    }

    #[test]
    fn the_rate_limiter_ramps_at_a_max() {
        let mut s = servo(true);
        for _ in 0..10 {
            s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        }
        assert!(
            (s.limited[0] - 10.0 * 6.0e-3).abs() < 1e-12,
            "v̄ = {}",
            s.limited[0]
        );
        let mut s = servo(false);
        s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        assert_eq!(
            s.limited[0], 1.0,
            "without the limiter the command passes through"
        );
    }

    #[test]
    fn a_forward_command_drives_both_sides_forward_within_the_limit() {
        let mut s = servo(false);
        let out = s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        let Command::Torque([right, left]) = out.command else {
            panic!("torque expected")
        };
        assert!(right > 0.0 && (right - left).abs() < 1e-15 && right <= 0.5);
    }
}
