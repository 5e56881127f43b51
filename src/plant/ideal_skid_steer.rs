//! The seed-001 SSMR model with lateral friction (B1), (B4)–(B7), integrated with RK4.
//!
//! State: [X, Y, θ, v_y] and the body velocities [v_x, ω]. A velocity command is applied exactly
//! (perfect velocity tracking, as in the seed), and only v_y is dynamic. A torque command drives
//! v_x and ω through the dynamics (O1) of docs/model.md: the side torques against the turning
//! resistance M_r of the sliding wheels, the wheels rolling along their axes.

use glam::DVec2;

use super::rk4::rk4;
use super::{
    POSITION_BOUND, Plant, PlantTruth, SPEED_BOUND, WheelState, YAW_RATE_BOUND, first_beyond,
};
use crate::math;
use crate::robot::{Command, DiffDriveModel, SkidSteerModel, TrueState};
use crate::scenario::{
    DisturbanceConfig, InitialConfig, RobotConfig, SkidSteerConfig, TerrainConfig,
};

/// The ideal skid-steering plant.
#[derive(Debug, Clone)]
pub struct IdealSkidSteer {
    robot: SkidSteerConfig,
    model: SkidSteerModel,
    /// The velocity-level dynamics (O1) of the true robot: m̄, Ī, B and the torque limit.
    dynamics: DiffDriveModel,
    /// Viscous loss β on each side's spin [N m s/rad] (the model error of docs/model.md O).
    beta: f64,
    /// The controllers' nominal model, against which the lumped disturbance f is defined (O3).
    nominal: DiffDriveModel,
    state: [f64; 4],
    /// The body velocities now, [v_x, ω].
    velocity: [f64; 2],
}

impl IdealSkidSteer {
    /// The plant of a scenario, starting at `initial` with v_y(0) = 0 (B.8); `nominal` is the
    /// controllers' model, for the truth of f. Under `disturbance.model_error` the true robot is
    /// heavier and its spins have viscous loss; the controllers keep the nominal model.
    pub fn new(
        robot: &SkidSteerConfig,
        terrain: &TerrainConfig,
        disturbance: &DisturbanceConfig,
        initial: &InitialConfig,
        nominal: DiffDriveModel,
    ) -> Self {
        let [x, y, theta] = initial.pose;
        let (truth, beta) = if disturbance.model_error {
            let heavier = SkidSteerConfig {
                m: disturbance.true_m,
                i: disturbance.true_i,
                ..robot.clone()
            };
            (heavier, disturbance.true_beta)
        } else {
            (robot.clone(), 0.0)
        };
        Self {
            robot: robot.clone(),
            model: SkidSteerModel::new(&truth, terrain),
            dynamics: DiffDriveModel::nominal_of(&RobotConfig::SkidSteer(truth)),
            beta,
            nominal,
            state: [x, y, theta, 0.0],
            velocity: [initial.v, initial.omega],
        }
    }

    /// ż of (O1) at body velocities `z`, lateral velocity `v_y` and side torques `tau`, less
    /// the spins' viscous loss β w.
    fn acceleration(&self, z: DVec2, v_y: f64, tau: DVec2) -> DVec2 {
        let d = &self.dynamics;
        let tau = tau - self.beta * DVec2::from(d.wheel_rates(z));
        let (m_r, coriolis) = (
            self.model.turning_moment(v_y, z.y),
            DVec2::new(d.m * v_y * z.y / d.mbar, 0.0),
        );
        d.input * tau + coriolis - DVec2::new(0.0, m_r / d.ibar) // (O1)
    }

    /// The torque step: (O1) with the lateral equation (B4), RK4 over
    /// [X, Y, θ, v_y, v_x, ω]; the truth of f (O3) against the nominal model at the start.
    fn torque_step(&mut self, t: f64, dt: f64, asked: DVec2) -> PlantTruth {
        let tau = self.dynamics.saturate(asked); // (A15)
        let [x, y, theta, v_y] = self.state;
        let z = DVec2::from(self.velocity);
        let z_dot = self.acceleration(z, v_y, tau);
        let f = z_dot - (self.nominal.input * tau + self.nominal.coupling(z)); // (O3)
        let next = rk4([x, y, theta, v_y, z.x, z.y], t, dt, |_, s| {
            let (sin, cos) = math::sin_cos(s[2]);
            let (v_y, v_x, omega) = (s[3], s[4], s[5]);
            let a = self.acceleration(DVec2::new(v_x, omega), v_y, tau);
            [
                v_x * cos - v_y * sin, // (B1)
                v_x * sin + v_y * cos,
                omega,
                -v_x * omega - self.model.lateral_force(v_y, omega) / self.model.m, // (B4)
                a.x,
                a.y,
            ]
        });
        self.state = [next[0], next[1], next[2], next[3]];
        self.velocity = [next[4], next[5]];
        PlantTruth {
            applied_torque: Some(tau.to_array()),
            torque_limited: Some(tau != asked),
            lumped_disturbance: Some(f.to_array()),
            ..PlantTruth::default()
        }
    }
}

impl Plant for IdealSkidSteer {
    fn boxed_clone(&self) -> Box<dyn Plant> {
        Box::new(self.clone())
    }

    fn state(&self, _t: f64) -> TrueState {
        TrueState {
            pose: [self.state[0], self.state[1], self.state[2]],
            v: self.velocity[0],
            v_lat: self.state[3],
            omega: self.velocity[1],
            spins: [0.0, 0.0],
        }
    }

    /// Under a velocity command the seed's ODE has no wheels, drive train or friction to
    /// report; under torques, the applied torque and the lumped disturbance.
    fn step(&mut self, t: f64, dt: f64, command: &Command) -> PlantTruth {
        self.velocity = match command {
            Command::Velocity(v) => *v,
            Command::Torque(tau) => return self.torque_step(t, dt, DVec2::from(*tau)),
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
        let truth = SkidSteerConfig {
            m: self.model.m,
            ..self.robot.clone()
        };
        self.model = SkidSteerModel::new(&truth, terrain);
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
        let robot = SkidSteerConfig::default();
        let mut plant = IdealSkidSteer::new(
            &robot,
            &TerrainConfig::default(),
            &DisturbanceConfig::default(),
            &InitialConfig::default(),
            DiffDriveModel::nominal_of(&RobotConfig::SkidSteer(robot.clone())),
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
