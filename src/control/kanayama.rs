//! Kanayama-type kinematic tracking law (A27)–(A30), shared by the velocity-level controller and
//! by the outer loop of the GESO and computed-torque controllers.

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::math;
use crate::scenario::{ControllerConfig, Scenario};

/// Kinematic gains k1, k2, k3 of (A29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KanayamaGains(pub [f64; 3]);

impl KanayamaGains {
    /// The gains of a scenario (by default the recommended (1, 1, 2): ω_n = v_r, ζ = 1, docs/model.md A.7).
    pub fn from_config(c: &ControllerConfig) -> Self {
        Self(c.k)
    }
}

/// The velocity command z_c of (A29) and its time derivative (A30).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingCommand {
    /// z_c = [v_c, ω_c].
    pub z_c: [f64; 2],
    /// ż_c = [v̇_c, ω̇_c].
    pub z_c_dot: [f64; 2],
}

/// The pose errors E_p = (e1, e2, e3) of (A27) and the known part of their rates (A28) with μ = 0
/// and the measured velocities: f_i of (I1).
pub fn pose_errors(m: &Measurement, r: &ReferenceSample) -> ([f64; 3], [f64; 3]) {
    let (s, c) = math::sin_cos(m.pose[2]);
    let (dx, dy) = (r.pose[0] - m.pose[0], r.pose[1] - m.pose[1]);
    // (A27): E_p = T(φ)(q_r − q)
    let e = [c * dx + s * dy, -s * dx + c * dy, r.pose[2] - m.pose[2]];
    let (s3, c3) = math::sin_cos(e[2]);
    // (A28) with μ = 0, the known part f of (I1)
    let f = [
        m.omega * e[1] - m.v + r.v * c3,
        -m.omega * e[0] + r.v * s3,
        r.omega - m.omega,
    ];
    (e, f)
}

/// What the kinematic ESO of docs/model.md I.1 adds to the law: its estimates d̂ of (I2), and whether
/// the skid term k3·d̂2 of (I3) is on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Compensation {
    /// d̂1 [m/s], d̂2 [m/s], d̂3 [rad/s].
    pub d_hat: [f64; 3],
    /// Add k3·d̂2 to ω_c (I3).
    pub skid: bool,
}

/// Evaluates (A27)–(A30) with the measured velocities and μ = 0 (docs/model.md G.1.4).
pub fn tracking_command(
    m: &Measurement,
    r: &ReferenceSample,
    gains: KanayamaGains,
) -> TrackingCommand {
    compensated_command(m, r, gains, Compensation::default())
}

/// (A29)–(A30), or with estimates the compensated command (I3) with e' from the ESO's model
/// e_i' = f_i + d̂_i; with d̂ = 0 the two are the same.
pub fn compensated_command(
    m: &Measurement,
    r: &ReferenceSample,
    gains: KanayamaGains,
    compensation: Compensation,
) -> TrackingCommand {
    let [k1, k2, k3] = gains.0;
    let (e, f) = pose_errors(m, r);
    let d = compensation.d_hat;
    let (e1, e2, e3) = (e[0], e[1], e[2]);
    let (s3, c3) = math::sin_cos(e3);
    let e_dot: [f64; 3] = std::array::from_fn(|i| f[i] + d[i]);
    let skid = if compensation.skid { k3 * d[1] } else { 0.0 };
    // (A29), (I3)
    let v_c = r.v * c3 + k1 * e1 + d[0];
    let w_c = r.omega + r.v * (k2 * e2 + k3 * s3) + d[2] + skid;
    // (A30); the derivative of d̂ itself is left to the dynamic GESO (docs/model.md I.1)
    let v_c_dot = r.v_dot * c3 - r.v * s3 * e_dot[2] + k1 * e_dot[0];
    let w_c_dot =
        r.omega_dot + r.v_dot * (k2 * e2 + k3 * s3) + r.v * (k2 * e_dot[1] + k3 * c3 * e_dot[2]);
    TrackingCommand {
        z_c: [v_c, w_c],
        z_c_dot: [v_c_dot, w_c_dot],
    }
}

/// The kinematic law on its own: outputs z_c as a velocity command.
#[derive(Debug, Clone)]
pub struct Kanayama {
    gains: KanayamaGains,
}

impl Kanayama {
    /// A velocity-level tracking controller with the given gains.
    pub fn new(gains: KanayamaGains) -> Self {
        Self { gains }
    }
}

impl Controller for Kanayama {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        super::cloned(self)
    }

    fn control(&mut self, m: &Measurement, r: &ReferenceSample, _dt: f64) -> ControlOutput {
        let z_c = tracking_command(m, r, self.gains).z_c;
        ControlOutput {
            velocity_command: Some(z_c),
            ..ControlOutput::command(Command::Velocity(z_c))
        }
    }

    fn retune(&mut self, s: &Scenario) {
        self.gains = KanayamaGains::from_config(&s.controller);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_the_reference_the_command_is_the_feed_forward() {
        let r = ReferenceSample {
            pose: [1.0, 2.0, 0.7],
            v: 3.0,
            omega: 0.4,
            v_dot: 0.1,
            omega_dot: -0.2,
        };
        let m = Measurement {
            pose: r.pose,
            v: r.v,
            omega: r.omega,
            ..Default::default()
        };
        let cmd = tracking_command(&m, &r, KanayamaGains([1.0, 100.0, 10.0]));
        assert_eq!(cmd.z_c, [3.0, 0.4]);
        assert!((cmd.z_c_dot[0] - 0.1).abs() < 1e-15 && (cmd.z_c_dot[1] + 0.2).abs() < 1e-15);
    }

    #[test]
    fn a_robot_behind_the_reference_speeds_up() {
        let r = ReferenceSample {
            pose: [1.0, 0.0, 0.0],
            v: 1.0,
            ..Default::default()
        };
        let m = Measurement::default();
        let cmd = tracking_command(&m, &r, KanayamaGains([2.0, 1.0, 2.0]));
        assert_eq!(cmd.z_c[0], 1.0 + 2.0 * 1.0, "v_c = v_r cos e3 + k1 e1");
    }
}
