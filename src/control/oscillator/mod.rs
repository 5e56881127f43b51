//! Tunable-oscillator practical stabiliser of the skid-steering robot, with velocity and time
//! scaling (docs/model.md B.4–B.7, (B11)–(B36)).

use crate::math;
use glam::DVec2;

mod dixon;

use dixon::{cross_j, transform};

use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::scenario::{ControllerConfig, Scenario};

/// Gains of the oscillator stabiliser (defaults from docs/model.md B.8, in the parameter table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillatorGains {
    /// Decay rate of z* (B25) [1/s].
    pub k1: f64,
    /// Decay rate of z3 (B28) [1/s].
    pub k2: f64,
    /// Disturbance bound ρ (B28) [m/s].
    pub rho: f64,
    /// Young's-inequality weight ε3 (B28).
    pub eps3: f64,
    /// Initial amplitudes φ_i0 (B30).
    pub phi0: [f64; 2],
    /// Amplitude decay rates α_i (B30) [1/s].
    pub alpha: [f64; 2],
    /// Final amplitudes ε_i (B30).
    pub eps: [f64; 2],
    /// Initial phase ξ(0), unit length (B23).
    pub xi0: [f64; 2],
    /// Limit Γ on |v_x ω| (B34) [m/s²].
    pub gamma: f64,
    /// Apply the velocity scaling (B35).
    pub velocity_scaling: bool,
    /// Run the oscillator in scaled time (B33), (B36).
    pub time_scaling: bool,
}

impl OscillatorGains {
    /// The gains of a scenario (B.8's by default); ξ(0) is normalised.
    pub fn from_config(c: &ControllerConfig) -> Self {
        let [a, b] = c.xi0;
        let norm = math::hypot(a, b);
        Self {
            k1: c.k1,
            k2: c.k2,
            rho: c.rho,
            eps3: c.eps3,
            phi0: c.phi0,
            alpha: c.alpha,
            eps: c.eps,
            xi0: [a / norm, b / norm],
            gamma: c.gamma,
            velocity_scaling: c.velocity_scaling,
            time_scaling: c.time_scaling,
        }
    }
}

/// The stabiliser's state: the oscillator phase ξ and the scaled time τ_s.
#[derive(Debug, Clone)]
pub struct Oscillator {
    gains: OscillatorGains,
    xi: DVec2,
    tau_s: f64,
}

impl Oscillator {
    /// A stabiliser at τ_s = 0 with ξ = ξ(0).
    pub fn new(gains: OscillatorGains) -> Self {
        Self {
            xi: DVec2::from(gains.xi0),
            tau_s: 0.0,
            gains,
        }
    }

    /// Φ(τ_s) and dΦ/dτ_s of (B30).
    fn amplitudes(&self) -> (DVec2, DVec2) {
        let g = &self.gains;
        let decay = |i: usize| g.phi0[i] * math::exp(-g.alpha[i] * self.tau_s);
        let phi = DVec2::new(decay(0) + g.eps[0], decay(1) + g.eps[1]);
        let phi_dot = DVec2::new(-g.alpha[0] * decay(0), -g.alpha[1] * decay(1));
        (phi, phi_dot)
    }
}

impl Controller for Oscillator {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        crate::control::cloned(self)
    }

    fn control(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> ControlOutput {
        let g = self.gains;
        let theta = m.pose[2];
        let q_tilde = [
            m.pose[0] - r.pose[0],
            m.pose[1] - r.pose[1],
            m.pose[2] - r.pose[2],
        ]; // (B11), θ̃ not wrapped (docs/model.md G.1.1)
        let x = transform(q_tilde, theta); // (B12)
        let x_star = DVec2::new(x[0], x[1]);
        let (phi, phi_dot) = self.amplitudes(); // (B30)
        let xi = self.xi;
        let xd = phi * xi; // (B22)
        let z_star = x_star + xd; // (B20)
        let z3 = x[2] + cross_j(x_star.to_array(), xd.to_array());
        let [xr_dot, yr_dot] = r.world_velocity();
        let (s, c) = math::sin_cos(theta);
        let f = 2.0 * (-s * xr_dot + c * yr_dot + r.omega * x[1]); // (B16)
        let robust = g.k2 + g.rho * g.rho / (4.0 * g.eps3); // (B28)
        let numerator = robust * z3
            + 2.0 * g.k1 * cross_j(xd.to_array(), x_star.to_array())
            + xi.x * xi.y * (phi.y * phi_dot.x - phi.x * phi_dot.y)
            + f;
        let u_bar = numerator / (phi.x * phi.y * xi.length_squared()); // (B29)
        let xd_dot = phi_dot * xi + u_bar * phi * DVec2::new(-xi.y, xi.x); // (B24)
        let u = -g.k1 * z_star - xd_dot; // (B25)
        let s_ = q_tilde[0] * s - q_tilde[1] * c;
        let omega = u.x + r.omega; // (B32)
        let v_x = u.y + omega * s_ + xr_dot * c + yr_dot * s;
        // (B34)–(B35): scale both velocities so that |v_x ω| ≤ Γ.
        let demand = (v_x * omega).abs();
        let kappa = if g.velocity_scaling && demand > g.gamma {
            (g.gamma / demand).sqrt()
        } else {
            1.0
        };
        let command = [kappa * v_x, kappa * omega];
        // (B33), (B36): the oscillator and the gain schedule run in scaled time.
        let rate = if g.time_scaling { kappa } else { 1.0 };
        self.xi = DVec2::from_angle(rate * u_bar * dt).rotate(xi); // exact: keeps |ξ| (G.1.3)
        self.tau_s += rate * dt;
        ControlOutput {
            velocity_command: Some(command),
            gamma_used: Some((command[0] * command[1]).abs()),
            ..ControlOutput::command(Command::Velocity(command))
        }
    }

    fn retune(&mut self, s: &Scenario) {
        self.gains = OscillatorGains::from_config(&s.controller);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_caps_the_velocity_product_at_gamma() {
        let mut osc = Oscillator::new(OscillatorGains {
            gamma: 0.5,
            ..OscillatorGains::from_config(&ControllerConfig::default())
        });
        let m = Measurement {
            pose: [0.0, 1.0, 0.0],
            ..Default::default()
        };
        let out = osc.control(&m, &ReferenceSample::default(), 1e-3);
        let gamma = out.gamma_used.unwrap();
        assert!((gamma - 0.5).abs() < 1e-12, "scaled |v_x ω| = {gamma}");
        assert!(osc.tau_s < 1e-3, "time runs slower while scaled");
        assert!((osc.xi.length() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn at_the_target_with_settled_oscillator_the_command_is_small() {
        // With x = 0 and τ_s large, Φ → ε: the robot only dithers at amplitude ε.
        let mut osc = Oscillator::new(OscillatorGains::from_config(&ControllerConfig::default()));
        osc.tau_s = 100.0;
        let out = osc.control(&Measurement::default(), &ReferenceSample::default(), 1e-3);
        let Command::Velocity([v, w]) = out.command else {
            panic!("velocity command expected")
        };
        assert!(v.abs() < 1.0 && w.abs() < 1.0, "v = {v}, ω = {w}");
    }
}
