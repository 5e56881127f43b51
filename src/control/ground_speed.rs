//! The ground speed of the reference point from the pose fixes (docs/model.md I4): a third-order
//! observer per world axis, p̂' = v̂ + 3 ω_v (p − p̂), v̂' = â + 3 ω_v² (p − p̂), â' = ω_v³ (p − p̂).
//! It reads the fixes, not the encoders, whose rates carry the very slip it is meant to reveal.

use crate::math;

use super::Measurement;

/// The observer's state, world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundSpeed {
    /// Bandwidth ω_v [rad/s].
    omega_v: f64,
    p_hat: [f64; 2],
    v_hat: [f64; 2],
    a_hat: [f64; 2],
}

impl GroundSpeed {
    /// An observer of bandwidth `omega_v` starting at the first measurement `m`: p̂ = p, v̂ along
    /// the heading at the measured speed, â = 0.
    pub fn new(omega_v: f64, m: &Measurement) -> Self {
        let (s, c) = math::sin_cos(m.pose[2]);
        Self {
            omega_v,
            p_hat: [m.pose[0], m.pose[1]],
            v_hat: [m.v * c, m.v * s],
            a_hat: [0.0; 2],
        }
    }

    /// Takes a new bandwidth, keeping the state.
    pub fn retune(&mut self, omega_v: f64) {
        self.omega_v = omega_v;
    }

    /// Advances over the control period `dt` that ended with `m`; returns the ground speed along
    /// the measured heading, v̂_p = v̂_x cos θ + v̂_y sin θ [m/s].
    pub fn update(&mut self, m: &Measurement, dt: f64) -> f64 {
        let w = self.omega_v;
        for i in 0..2 {
            let innovation = m.pose[i] - self.p_hat[i];
            self.p_hat[i] += dt * (self.v_hat[i] + 3.0 * w * innovation);
            self.v_hat[i] += dt * (self.a_hat[i] + 3.0 * w * w * innovation);
            self.a_hat[i] += dt * w * w * w * innovation;
        }
        let (s, c) = math::sin_cos(m.pose[2]);
        self.v_hat[0] * c + self.v_hat[1] * s
    }
}
