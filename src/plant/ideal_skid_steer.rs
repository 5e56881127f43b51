//! The seed-001 kinematic SSMR model with lateral friction (B1), (B4)–(B7), integrated with RK4.
//!
//! State: [X, Y, θ, v_y]. The commanded v_x and ω are applied exactly (perfect velocity tracking,
//! as in the seed); only the lateral velocity v_y is dynamic.

use super::rk4::rk4;
use super::{
    POSITION_BOUND, Plant, PlantTruth, SPEED_BOUND, WheelState, YAW_RATE_BOUND, first_beyond,
};
use crate::math;
use crate::robot::SkidSteerModel;
use crate::robot::{Command, TrueState};
use crate::scenario::{InitialConfig, SkidSteerConfig, TerrainConfig};

/// The ideal skid-steering plant.
#[derive(Debug, Clone)]
pub struct IdealSkidSteer {
    robot: SkidSteerConfig,
    model: SkidSteerModel,
    state: [f64; 4],
    /// The velocities currently applied, [v_x, ω].
    velocity: [f64; 2],
}

impl IdealSkidSteer {
    /// The plant of a scenario, starting at `initial` with v_y(0) = 0 (B.8).
    pub fn new(robot: &SkidSteerConfig, terrain: &TerrainConfig, initial: &InitialConfig) -> Self {
        let [x, y, theta] = initial.pose;
        Self {
            robot: robot.clone(),
            model: SkidSteerModel::new(robot, terrain),
            state: [x, y, theta, 0.0],
            velocity: [initial.v, initial.omega],
        }
    }
}

impl Plant for IdealSkidSteer {
    fn state(&self, _t: f64) -> TrueState {
        TrueState {
            pose: [self.state[0], self.state[1], self.state[2]],
            v: self.velocity[0],
            v_lat: self.state[3],
            omega: self.velocity[1],
            spins: [0.0, 0.0],
        }
    }

    /// The seed's ODE has no wheels, drive train or friction to report.
    fn step(&mut self, t: f64, dt: f64, command: &Command) -> PlantTruth {
        self.velocity = match command {
            Command::Velocity(v) => *v,
            Command::Torque(_) => {
                debug_assert!(
                    false,
                    "validation pairs this plant with velocity controllers"
                );
                [0.0, 0.0]
            }
        };
        let [v_x, omega] = self.velocity;
        let model = &self.model;
        self.state = rk4(self.state, t, dt, |_, s| {
            let (sin, cos) = math::sin_cos(s[2]);
            let v_y = s[3];
            [
                v_x * cos - v_y * sin, // (B1)
                v_x * sin + v_y * cos,
                omega,
                -v_x * omega - model.lateral_force(v_y, omega) / model.m, // (B4)
            ]
        });
        PlantTruth::default()
    }

    fn beyond_bounds(&self) -> Option<(&'static str, f64, f64)> {
        let [x, y, theta, v_y] = self.state;
        first_beyond([
            ("x", x, POSITION_BOUND),
            ("y", y, POSITION_BOUND),
            ("theta", theta, POSITION_BOUND),
            ("v_lat", v_y, SPEED_BOUND),
            ("v", self.velocity[0], SPEED_BOUND),
            ("omega", self.velocity[1], YAW_RATE_BOUND),
        ])
    }

    fn set_terrain(&mut self, terrain: &TerrainConfig) {
        self.model = SkidSteerModel::new(&self.robot, terrain);
    }

    fn wheels(&self) -> Vec<WheelState> {
        let c = self.robot.c;
        self.model
            .wheel_x
            .iter()
            .zip([c, c, -c, -c])
            .map(|(&x, y)| WheelState {
                position: [x, y],
                ..Default::default()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_turn_below_the_limit_settles_inside_the_axles() {
        // m |v_x ω| = 0.4 N is below |F_C| = 0.981 N (B10): v_y settles where F_r balances
        // m v_x ω with the ICR strictly between the axles, −a < x_ICR = −v_y/ω < b.
        let mut plant = IdealSkidSteer::new(
            &SkidSteerConfig::default(),
            &TerrainConfig::default(),
            &InitialConfig::default(),
        );
        let cmd = Command::Velocity([0.2, 2.0]);
        for n in 0..5000 {
            plant.step(n as f64 * 1e-3, 1e-3, &cmd);
        }
        let v_y = plant.state(5.0).v_lat;
        let residual = -0.2 * 2.0 - plant.model.lateral_force(v_y, 2.0) / plant.model.m;
        assert!(residual.abs() < 1e-6, "v_y has not settled: {residual}");
        let x_icr = -v_y / 2.0;
        assert!(x_icr > -0.039 && x_icr < 0.039, "x_ICR = {x_icr}");
    }
}
