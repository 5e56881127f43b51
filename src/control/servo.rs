//! Velocity servos: they let a velocity-level controller (oscillator, Kanayama, open-loop
//! velocities) drive a torque plant (docs/model.md E).
//!
//! Both start with the rate limiter (E2). The skid-steering robot then runs the cascade of
//! (E3)–(E4): a body-velocity PI loop and a wheel-rate PI loop with the track factor χ. The
//! diff-drive robot has a known dynamic model (A12), and a wheel-rate loop explicit enough to be
//! stable at 1 ms (K_p < 2 I_w/dt) is far too weak for its 32 kg; it runs a model-based velocity
//! loop instead, τ = B⁻¹(ż̄ − g(z) − Λ(z − z̄)), the computed-torque law (A41) at the velocity level.

use glam::{DMat2, DVec2};

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::robot::DiffDriveModel;
use crate::scenario::{RobotConfig, Scenario, ServoConfig};

/// Gains of the cascade (E3)–(E4); defaults from docs/model.md E.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeGains {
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
    /// Half track c [m].
    pub half_track: f64,
    /// Wheel radius [m].
    pub radius: f64,
    /// Torque limit per side [N m].
    pub tau_max: f64,
}

/// The loop after the rate limiter.
#[derive(Debug, Clone)]
enum VelocityLoop {
    /// (E3)–(E4) with their integrators [I_v, I_ω] and [I_right, I_left].
    Cascade {
        gains: CascadeGains,
        outer: [f64; 2],
        inner: [f64; 2],
        saturated: bool,
    },
    /// Model-based velocity loop of the diff-drive robot.
    ModelBased {
        model: DiffDriveModel,
        lambda: DMat2,
    },
}

impl VelocityLoop {
    /// The loop of `robot` with the gains of `[servo]` and docs/model.md E's defaults; integrators at 0.
    fn new(robot: &RobotConfig, c: &ServoConfig) -> Self {
        match robot {
            RobotConfig::SkidSteer(r) => Self::Cascade {
                gains: CascadeGains {
                    outer_kp: c.outer_kp,
                    outer_ki: c.outer_ki,
                    outer_limit: c.outer_limit,
                    chi: c.chi.unwrap_or_else(|| default_chi(r.c)),
                    inner_kp: c.inner_kp,
                    inner_ki: c.inner_ki,
                    inner_limit: c.inner_limit.unwrap_or(r.tau_max),
                    half_track: r.c,
                    radius: r.r,
                    tau_max: r.tau_max,
                },
                outer: [0.0; 2],
                inner: [0.0; 2],
                saturated: false,
            },
            RobotConfig::DiffDrive(r) => Self::ModelBased {
                model: DiffDriveModel::nominal(r),
                lambda: DMat2::from_diagonal(DVec2::from(c.lambda)),
            },
        }
    }
}

/// A velocity-level controller followed by a servo; outputs saturated torques
/// [τ_right, τ_left].
pub struct Servoed {
    inner: Box<dyn Controller>,
    rate_limiter: bool,
    /// Acceleration limits [a_max, α_max] [m/s², rad/s²] (E2).
    limits: [f64; 2],
    /// Rate-limited command (v̄, ω̄) (E2).
    limited: [f64; 2],
    velocity_loop: VelocityLoop,
}

/// Whether the rate limiter (E2) runs, and its limits [a_max, α_max].
fn rate_limits(c: &ServoConfig) -> (bool, [f64; 2]) {
    (c.rate_limiter, [c.a_max, c.alpha_max])
}

/// χ = 2.3 for c = 0.034 m and 1.3 for c = 0.06 m (E4), interpolated linearly in c.
fn default_chi(c: f64) -> f64 {
    (2.3 + (c - 0.034) * (1.3 - 2.3) / (0.06 - 0.034)).clamp(1.0, 3.0)
}

impl Servoed {
    /// Wraps `inner` with the servo of `robot`, configured by `[servo]`; the rate limiter starts
    /// at the measured velocities (bumpless start).
    pub fn new(
        inner: Box<dyn Controller>,
        robot: &RobotConfig,
        c: &ServoConfig,
        initial: &Measurement,
    ) -> Self {
        let (rate_limiter, limits) = rate_limits(c);
        Self {
            inner,
            rate_limiter,
            limits,
            limited: [initial.v, initial.omega],
            velocity_loop: VelocityLoop::new(robot, c),
        }
    }

    /// (E2): moves (v̄, ω̄) towards the command by at most the limits; returns its rate.
    fn limit(&mut self, command: [f64; 2], dt: f64) -> [f64; 2] {
        let before = self.limited;
        self.limited = std::array::from_fn(|k| {
            if self.rate_limiter {
                let step = self.limits[k] * dt;
                before[k] + (command[k] - before[k]).clamp(-step, step)
            } else {
                command[k]
            }
        });
        std::array::from_fn(|k| (self.limited[k] - before[k]) / dt)
    }

    /// Velocity command → side torques for one step.
    fn torques(&mut self, command: [f64; 2], m: &Measurement, dt: f64) -> [f64; 2] {
        let rate = self.limit(command, dt);
        let limited = self.limited;
        match &mut self.velocity_loop {
            VelocityLoop::Cascade {
                gains,
                outer,
                inner,
                saturated,
            } => cascade(gains, outer, inner, saturated, limited, m, dt),
            VelocityLoop::ModelBased { model, lambda } => {
                let z = DVec2::new(m.v, m.omega);
                let target = DVec2::from(limited);
                let tau = model.input_inverse()
                    * (DVec2::from(rate) - model.coupling(z) - *lambda * (z - target));
                model.saturate(tau).to_array()
            }
        }
    }
}

/// (E3)–(E4) for one step.
fn cascade(
    g: &CascadeGains,
    outer: &mut [f64; 2],
    inner: &mut [f64; 2],
    saturated: &mut bool,
    limited: [f64; 2],
    m: &Measurement,
    dt: f64,
) -> [f64; 2] {
    // (E3) outer loop on the measured body velocities; its integrators freeze while a side
    // torque is saturated.
    let errors = [limited[0] - m.v, limited[1] - m.omega];
    let set: [f64; 2] = std::array::from_fn(|k| limited[k] + g.outer_kp[k] * errors[k] + outer[k]);
    if !*saturated {
        for k in 0..2 {
            outer[k] = (outer[k] + g.outer_ki[k] * errors[k] * dt)
                .clamp(-g.outer_limit[k], g.outer_limit[k]);
        }
    }
    // (E4) inner wheel-rate loop per side, [right, left]
    let turn = g.chi * g.half_track * set[1];
    let targets = [(set[0] + turn) / g.radius, (set[0] - turn) / g.radius];
    let mut tau = [0.0; 2];
    *saturated = false;
    for j in 0..2 {
        let e = targets[j] - m.wheel_rates[j];
        let raw = g.inner_kp * e + inner[j];
        tau[j] = raw.clamp(-g.tau_max, g.tau_max);
        let clipped = raw.abs() > g.tau_max;
        *saturated |= clipped;
        if !clipped || e * tau[j] < 0.0 {
            inner[j] = (inner[j] + g.inner_ki * e * dt).clamp(-g.inner_limit, g.inner_limit);
        }
    }
    tau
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

    fn retune(&mut self, s: &Scenario) {
        self.inner.retune(s);
        (self.rate_limiter, self.limits) = rate_limits(&s.servo);
        let fresh = VelocityLoop::new(&s.robot, &s.servo);
        match (&mut self.velocity_loop, fresh) {
            // Keep the integrators; take the new gains.
            (VelocityLoop::Cascade { gains, .. }, VelocityLoop::Cascade { gains: new, .. }) => {
                *gains = new;
            }
            (current, fresh) => *current = fresh,
        }
    }

    fn failure(&mut self) -> Option<String> {
        self.inner.failure()
    }

    fn command_slot(&self) -> Option<super::CommandSlot> {
        self.inner.command_slot()
    }

    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        Some(Box::new(Self {
            inner: self.inner.boxed_clone()?,
            rate_limiter: self.rate_limiter,
            limits: self.limits,
            limited: self.limited,
            velocity_loop: self.velocity_loop.clone(),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DiffDriveConfig, SkidSteerConfig};

    struct Constant([f64; 2]);

    impl Controller for Constant {
        fn control(&mut self, _m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
            ControlOutput::command(Command::Velocity(self.0))
        }

        fn retune(&mut self, _s: &Scenario) {}
    }

    fn servo(robot: RobotConfig, rate_limiter: bool) -> Servoed {
        let config = ServoConfig {
            rate_limiter,
            ..Default::default()
        };
        Servoed::new(
            Box::new(Constant([1.0, 0.0])),
            &robot,
            &config,
            &Measurement::default(),
        )
    }

    fn skid_steer() -> RobotConfig {
        RobotConfig::SkidSteer(SkidSteerConfig::default())
    }

    #[test]
    fn the_rate_limiter_ramps_at_a_max() {
        let mut s = servo(skid_steer(), true);
        for _ in 0..10 {
            s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        }
        assert!(
            (s.limited[0] - 10.0 * 6.0e-3).abs() < 1e-12,
            "v̄ = {}",
            s.limited[0]
        );
        let mut s = servo(skid_steer(), false);
        s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        assert_eq!(
            s.limited[0], 1.0,
            "without the limiter the command passes through"
        );
    }

    #[test]
    fn a_forward_command_drives_both_sides_forward_within_the_limit() {
        for robot in [
            skid_steer(),
            RobotConfig::DiffDrive(DiffDriveConfig::default()),
        ] {
            let mut s = servo(robot, false);
            let out = s.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
            let Command::Torque([right, left]) = out.command else {
                panic!("torque expected")
            };
            assert!(
                right > 0.0 && (right - left).abs() < 1e-12,
                "{right} vs {left}"
            );
        }
    }

    #[test]
    fn chi_matches_spec_e_at_its_two_track_widths() {
        assert!((default_chi(0.034) - 2.3).abs() < 1e-12);
        assert!((default_chi(0.06) - 1.3).abs() < 1e-12);
    }
}
