//! Seed-001 four-wheel skid-steering robot: geometry, static loads and the stable-motion limit
//! (docs/model.md B.1–B.3).

use crate::math;
use crate::scenario::{SkidSteerConfig, TerrainConfig};

/// Lateral-friction model of the SSMR on uniform ground (B5)–(B7), (B10).
#[derive(Debug, Clone, PartialEq)]
pub struct SkidSteerModel {
    /// Mass m [kg].
    pub m: f64,
    /// Longitudinal wheel positions x_i from the COM [m]: −a, b, b, −a (B.1 numbering).
    pub wheel_x: [f64; 4],
    /// Friction coefficient μ_i of each wheel.
    pub mu: [f64; 4],
    /// Static normal load N_i of each wheel [N] (B7).
    pub normal: [f64; 4],
    /// Smoothing gain k_f of sgn(s) ≈ tanh(k_f s) [s/m] (B5).
    pub k_f: f64,
}

impl SkidSteerModel {
    /// Evaluates (B5)–(B7) for a scenario's robot on its terrain.
    pub fn new(robot: &SkidSteerConfig, terrain: &TerrainConfig) -> Self {
        let (a, b, m, g) = (robot.a, robot.b, robot.m, terrain.g);
        let rear = m * g * b / (2.0 * (a + b)); // (B7)
        let front = m * g * a / (2.0 * (a + b));
        Self {
            m,
            wheel_x: [-a, b, b, -a],
            mu: robot.mu_wheel.map(|k| k * terrain.mu),
            normal: [rear, front, front, rear],
            k_f: terrain.k_f,
        }
    }

    /// Resultant lateral friction force F_r [N] for lateral velocity v_y and yaw rate ω (B5)–(B6).
    pub fn lateral_force(&self, v_y: f64, omega: f64) -> f64 {
        (0..4).map(|i| self.wheel_force(i, v_y, omega)).sum()
    }

    /// The lateral friction F_li of wheel `i` [N] (B5), at its contact's lateral velocity (B6).
    fn wheel_force(&self, i: usize, v_y: f64, omega: f64) -> f64 {
        let v_yi = v_y + self.wheel_x[i] * omega; // (B6)
        self.mu[i] * self.normal[i] * math::tanh(self.k_f * v_yi) // (B5)
    }

    /// The turning resistance M_r = −a (F_l1 + F_l4) + b (F_l2 + F_l3) [N m] (B5): the moment of
    /// the wheels' lateral friction about the centre of mass.
    pub fn turning_moment(&self, v_y: f64, omega: f64) -> f64 {
        (0..4)
            .map(|i| self.wheel_x[i] * self.wheel_force(i, v_y, omega))
            .sum()
    }

    /// Stable-motion limit Γ_max = Σ μ_i N_i / m [m/s²] (B10).
    pub fn gamma_max(&self) -> f64 {
        (0..4).map(|i| self.mu[i] * self.normal[i]).sum::<f64>() / self.m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_loads_and_gamma_max_match_b7_b10() {
        let model = SkidSteerModel::new(&SkidSteerConfig::default(), &TerrainConfig::default());
        for n in model.normal {
            assert!((n - 2.4525).abs() < 1e-12, "N_i = m g / 4 for a = b");
        }
        assert!((model.gamma_max() - 8.829).abs() < 1e-9);
    }

    #[test]
    fn lateral_force_saturates_at_the_friction_sum() {
        let model = SkidSteerModel::new(&SkidSteerConfig::default(), &TerrainConfig::default());
        // Pure sideways sliding: every wheel pushes back with its full μ_i N_i.
        let f = model.lateral_force(10.0, 0.0);
        assert!((f - model.gamma_max() * model.m).abs() < 1e-9);
        assert_eq!(model.lateral_force(0.0, 0.0), 0.0);
    }
}
