//! The robot's sensors (docs/model.md H.4): what turns the plant's true motion into the [`Measurement`]
//! a controller reads.
//!
//! `ideal` passes the truth through (the seed papers' set-up). `onboard` has what a real robot
//! has: wheel encoders (H6), a gyro with white noise and a drifting bias (H7), and a pose fix at
//! its own rate, with noise and latency (H8), dead-reckoned to the present between fixes (H9).
//! The velocity a controller sees is v from the encoders and ω from the gyro (H10), so wheel slip
//! is invisible to it. Every noise sample comes from one generator seeded by `sensors.seed`.

use crate::math;
use std::collections::VecDeque;
use std::f64::consts::TAU;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::io::{Measurement, TrueState};
use crate::scenario::{RobotConfig, SensorKind, SensorsConfig};

/// The sensors of one robot, with their state between control samples.
#[derive(Debug, Clone)]
pub struct Sensors {
    config: SensorsConfig,
    /// Wheel radius r [m], for v_m of (H10).
    radius: f64,
    /// Control period T_c [s]: the encoder window and the gyro's sample time.
    period: f64,
    rng: ChaCha8Rng,
    /// True wheel angles [rad], integrated from the plant's spin rates step by step.
    angles: [f64; 2],
    /// Encoder readings at the last sample: counts (CPR > 0) or the exact angle.
    readings: [f64; 2],
    /// Gyro bias b_g [rad/s] (H7).
    bias: f64,
    /// The controller's pose: the latest fix, dead-reckoned to now (H9).
    pose: [f64; 3],
    /// True poses of the last `latency + 1` samples, oldest first (H8).
    past_poses: VecDeque<[f64; 3]>,
    /// Measured (v, ω) of the last `latency` samples, oldest first, for re-propagating a fix.
    odometry: VecDeque<(f64, f64)>,
    /// Pose latency in control samples.
    latency: usize,
    /// Control samples between fixes (1: every sample).
    fix_every: u64,
    /// Index of the next control sample.
    sample: u64,
}

/// Nearest whole number of `unit`s in `value` (the validated ratios are whole to round-off).
fn whole(value: f64, unit: f64) -> u64 {
    (value / unit).round().max(0.0) as u64
}

impl Sensors {
    /// The sensors of `robot` as `config` describes them, sampled every `period` seconds, on a
    /// robot that starts at `initial` (its wheels turning steadily before t = 0).
    pub fn new(
        config: &SensorsConfig,
        robot: &RobotConfig,
        period: f64,
        initial: &TrueState,
    ) -> Self {
        let radius = match robot {
            RobotConfig::DiffDrive(r) => r.r,
            RobotConfig::SkidSteer(r) => r.r,
        };
        let fix_every = if config.pose_rate > 0.0 {
            whole(1.0 / config.pose_rate, period).max(1)
        } else {
            1
        };
        let mut sensors = Self {
            config: config.clone(),
            radius,
            period,
            rng: ChaCha8Rng::seed_from_u64(config.seed as u64),
            angles: [0.0; 2],
            readings: [0.0; 2],
            bias: 0.0,
            pose: initial.pose,
            past_poses: VecDeque::new(),
            odometry: VecDeque::new(),
            latency: whole(config.pose_latency, period) as usize,
            fix_every,
            sample: 0,
        };
        let before = initial.spins.map(|w| -w * period);
        sensors.readings = before.map(|angle| sensors.encoder(angle));
        sensors
    }

    /// Follows the wheels through one plant step of `dt` that ended at `state`.
    pub fn advance(&mut self, state: &TrueState, dt: f64) {
        for (angle, w) in self.angles.iter_mut().zip(state.spins) {
            *angle += w * dt;
        }
    }

    /// What the controller reads at the control sample `t` while the robot is at `state`.
    pub fn measure(&mut self, t: f64, state: &TrueState) -> Measurement {
        if self.config.kind == SensorKind::Ideal {
            return Measurement {
                t,
                pose: state.pose,
                v: state.v,
                omega: state.omega,
                wheel_rates: state.spins,
                applied_torque: None,
            };
        }
        let wheel_rates = self.encoder_rates();
        // (H10): v from the encoders, ω from the gyro.
        let v = self.radius * (wheel_rates[0] + wheel_rates[1]) / 2.0;
        let omega = self.gyro(state.omega);
        self.track_pose(state.pose, v, omega);
        self.sample += 1;
        Measurement {
            t,
            pose: self.pose,
            v,
            omega,
            wheel_rates,
            applied_torque: None,
        }
    }

    /// (H6): the reading of an encoder at wheel angle `angle`: whole counts, or the angle itself.
    fn encoder(&self, angle: f64) -> f64 {
        let cpr = self.config.encoder_cpr;
        if cpr > 0.0 {
            (angle * cpr / TAU).floor()
        } else {
            angle
        }
    }

    /// (H6): the wheel rates over the last control period, from the change of the readings.
    fn encoder_rates(&mut self) -> [f64; 2] {
        let cpr = self.config.encoder_cpr;
        let per_reading = if cpr > 0.0 { TAU / cpr } else { 1.0 };
        std::array::from_fn(|j| {
            let reading = self.encoder(self.angles[j]);
            let rate = (reading - self.readings[j]) * per_reading / self.period;
            self.readings[j] = reading;
            rate
        })
    }

    /// (H7): ω_g = ω + b_g + n_g, then the bias takes one step of its random walk.
    fn gyro(&mut self, omega: f64) -> f64 {
        let noise = self.config.gyro_noise * self.normal();
        let measured = omega + self.bias + noise;
        self.bias += self.config.gyro_bias_walk * self.period.sqrt() * self.normal();
        measured
    }

    /// (H8), (H9): a fix of the pose `latency` samples ago when one is due, propagated to now
    /// with the odometry since; dead reckoning with (v, ω) otherwise.
    fn track_pose(&mut self, truth: [f64; 3], v: f64, omega: f64) {
        self.past_poses.push_back(truth);
        if self.past_poses.len() > self.latency + 1 {
            self.past_poses.pop_front();
        }
        if self.sample > 0 {
            self.odometry.push_back((v, omega));
            if self.odometry.len() > self.latency {
                self.odometry.pop_front();
            }
        }
        if self.sample.is_multiple_of(self.fix_every) {
            let then = self.past_poses.front().copied().unwrap_or(truth);
            let (xy, theta) = (self.config.pose_noise_xy, self.config.pose_noise_theta);
            let noise = [
                xy * self.normal(),
                xy * self.normal(),
                theta * self.normal(),
            ];
            self.pose = std::array::from_fn(|i| then[i] + noise[i]);
            for &(v, omega) in &self.odometry {
                self.pose = dead_reckon(self.pose, v, omega, self.period);
            }
        } else {
            self.pose = dead_reckon(self.pose, v, omega, self.period);
        }
    }

    /// A standard normal sample (Box–Muller on two uniforms in (0, 1]).
    fn normal(&mut self) -> f64 {
        let mut uniform =
            || ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64);
        let (u1, u2) = (uniform(), uniform());
        (-2.0 * math::ln(u1)).sqrt() * math::cos(TAU * u2)
    }
}

/// (H9): one period `dt` of unicycle dead reckoning with (v, ω), at the mid-period heading.
fn dead_reckon(pose: [f64; 3], v: f64, omega: f64, dt: f64) -> [f64; 3] {
    let heading = pose[2] + 0.5 * omega * dt;
    [
        pose[0] + v * dt * math::cos(heading),
        pose[1] + v * dt * math::sin(heading),
        pose[2] + omega * dt,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn onboard() -> SensorsConfig {
        SensorsConfig {
            kind: SensorKind::Onboard,
            ..SensorsConfig::default()
        }
    }

    #[test]
    fn dead_reckoning_follows_a_circle() {
        // v = 1, ω = 1 for 2π s: a unit circle back to the start.
        let mut pose = [0.0, 0.0, 0.0];
        let dt = 1e-3;
        for _ in 0..(TAU / dt).round() as usize {
            pose = dead_reckon(pose, 1.0, 1.0, dt);
        }
        assert!(pose[0].hypot(pose[1]) < 1e-3, "{pose:?}");
    }

    #[test]
    fn exact_encoders_see_the_rolling_rate_and_the_gyro_is_exact_without_noise() {
        let robot = RobotConfig::default();
        let state = TrueState {
            spins: [10.0, 6.0],
            omega: 0.4,
            ..TrueState::default()
        };
        // A 5 ms control period over five 1 ms plant steps.
        let mut sensors = Sensors::new(&onboard(), &robot, 5e-3, &state);
        assert_eq!(sensors.measure(0.0, &state).wheel_rates, [10.0, 6.0]);
        for _ in 0..5 {
            sensors.advance(&state, 1e-3);
        }
        let m = sensors.measure(5e-3, &state);
        assert_eq!(m.omega, 0.4);
        assert!(
            (m.wheel_rates[0] - 10.0).abs() < 1e-9,
            "{:?}",
            m.wheel_rates
        );
        assert!(
            (m.v - 0.15 * 8.0).abs() < 1e-9,
            "v_m = r (w_R + w_L) / 2: {}",
            m.v
        );
    }
}
