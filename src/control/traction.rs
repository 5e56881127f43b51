//! The traction rule of docs/model.md I.3: detect that a wheel slides from what the robot measures, and
//! stop the disturbance estimates from winding up while it does.
//!
//! The ground speed of P0 comes from a third-order observer on the pose fixes (I4), not from the
//! encoders, whose rates carry the very slip to be revealed; the rim slip of each wheel is its
//! encoder rim speed against that ground speed (I5); a flag goes up while a rim slips faster than
//! `slip_detect` and stays up for `slip_hold` after (I6).

use std::collections::VecDeque;

use super::Measurement;
use super::ground_speed::GroundSpeed;

/// The gains of the rule, from `[controller]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionGains {
    /// Bandwidth ω_v of the ground-speed observer (I4) [rad/s].
    pub omega_v: f64,
    /// Rim slip that raises the flag, s_det (I6) [m/s].
    pub slip_detect: f64,
    /// Time the flag stays up after the slip falls below s_det, t_hold (I6) [s].
    pub slip_hold: f64,
    /// Window of the wheel rates for (I5) [s]; 0 = one control period.
    pub detect_window: f64,
    /// The measurement gives the wheel rates left first (the skid steer's order, docs/model.md
    /// O.3), not right first (the diff drive's).
    pub left_first: bool,
}

/// The rule's state: the observer, the recent wheel rates and the flag.
#[derive(Debug, Clone, PartialEq)]
pub struct TractionRule {
    gains: TractionGains,
    /// Wheel radius r and half track b [m].
    radius: f64,
    half_track: f64,
    /// The ground-speed observer (I4).
    ground: GroundSpeed,
    /// Encoder wheel rates of the last window, oldest first.
    rates: VecDeque<[f64; 2]>,
    /// Time left with the flag up [s].
    hold_left: f64,
    sliding: bool,
}

impl TractionRule {
    /// The rule for a robot of wheel radius `radius` and half track `half_track`, starting at the
    /// first measurement `m` (p̂ = p, v̂ along the heading at the measured speed, â = 0).
    pub fn new(gains: TractionGains, radius: f64, half_track: f64, m: &Measurement) -> Self {
        Self {
            ground: GroundSpeed::new(gains.omega_v, m),
            gains,
            radius,
            half_track,
            rates: VecDeque::new(),
            hold_left: 0.0,
            sliding: false,
        }
    }

    /// Takes new gains, keeping the state.
    pub fn retune(&mut self, gains: TractionGains) {
        self.gains = gains;
        self.ground.retune(gains.omega_v);
    }

    /// True while the flag is up.
    pub fn sliding(&self) -> bool {
        self.sliding
    }

    /// Advances the rule over the control period `dt` that ended with `m`; returns the flag.
    pub fn update(&mut self, m: &Measurement, dt: f64) -> bool {
        let ground = self.ground.update(m, dt); // (I4)
        // (I5) with the wheel rates averaged over the window
        let window = ((self.gains.detect_window / dt).round() as usize).max(1);
        self.rates.push_back(m.wheel_rates);
        while self.rates.len() > window {
            self.rates.pop_front();
        }
        let n = self.rates.len() as f64;
        let mean = |j: usize| self.rates.iter().map(|r| r[j]).sum::<f64>() / n;
        let yaw = self.half_track * m.omega;
        let (right, left) = if self.gains.left_first {
            (1, 0)
        } else {
            (0, 1)
        };
        let slip_right = self.radius * mean(right) - (ground + yaw);
        let slip_left = self.radius * mean(left) - (ground - yaw);
        // (I6)
        if slip_right.abs().max(slip_left.abs()) > self.gains.slip_detect {
            self.hold_left = self.gains.slip_hold;
            self.sliding = true;
        } else if self.hold_left > 0.0 {
            self.hold_left -= dt;
            self.sliding = self.hold_left > 0.0;
        } else {
            self.sliding = false;
        }
        self.sliding
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAINS: TractionGains = TractionGains {
        omega_v: 40.0,
        slip_detect: 0.15,
        slip_hold: 0.3,
        detect_window: 0.0,
        left_first: false,
    };

    /// A robot driving along x at 1 m/s whose wheels turn at `rim` m/s.
    fn drive(rule: &mut TractionRule, from: f64, to: f64, rim: f64) -> Vec<(f64, bool)> {
        let dt = 1e-3;
        let mut flags = Vec::new();
        let mut t = from;
        while t < to - 1e-12 {
            t += dt;
            let m = Measurement {
                t,
                pose: [t, 0.0, 0.0],
                v: rim,
                omega: 0.0,
                wheel_rates: [rim / 0.15; 2],
                applied_torque: None,
            };
            flags.push((t, rule.update(&m, dt)));
        }
        flags
    }

    #[test]
    fn a_spinning_wheel_raises_the_flag_which_holds_then_falls() {
        let start = Measurement {
            v: 1.0,
            ..Measurement::default()
        };
        let mut rule = TractionRule::new(GAINS, 0.15, 0.15, &start);
        // Rolling: the encoders agree with the ground speed of the fixes.
        assert!(drive(&mut rule, 0.0, 1.0, 1.0).iter().all(|(_, f)| !f));
        // Spinning at 1.5 m/s rim speed over 1 m/s ground: 0.5 m/s of slip.
        assert!(drive(&mut rule, 1.0, 1.5, 1.5).iter().all(|(_, f)| *f));
        // Grip again: the flag holds for 0.3 s, then falls.
        let after = drive(&mut rule, 1.5, 2.5, 1.0);
        let fell = after.iter().find(|(_, f)| !f).map(|(t, _)| *t).unwrap();
        assert!((fell - 1.8).abs() < 2e-3, "fell at {fell} s");
    }

    #[test]
    fn the_rim_slip_reads_each_side_in_the_order_the_robot_measures_it() {
        // Turning on the spot at 1 rad/s with half track 0.2 m, rolling: the right rim at
        // +0.2 m/s, the left at −0.2 m/s. A skid steer's encoders give them left first.
        let turning = |t: f64| Measurement {
            t,
            omega: 1.0,
            wheel_rates: [-0.2 / 0.15, 0.2 / 0.15],
            ..Measurement::default()
        };
        let flags = |left_first: bool| {
            let gains = TractionGains {
                left_first,
                slip_detect: 0.1,
                ..GAINS
            };
            let mut rule = TractionRule::new(gains, 0.15, 0.2, &turning(0.0));
            (1..200)
                .map(|k| rule.update(&turning(f64::from(k) * 1e-3), 1e-3))
                .collect::<Vec<_>>()
        };
        assert!(
            flags(true).iter().all(|f| !f),
            "rolling in the skid steer's order"
        );
        // Read right first, the same rates look like 0.4 m/s of slip on each side.
        assert!(flags(false).iter().all(|f| *f));
    }
}
