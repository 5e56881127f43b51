//! The seed-000 reduced model (A3)–(A14) with the injection of A.6, integrated with RK4.
//!
//! State: [x, y, φ, v_w, ω_w]: the pose of P0 and the wheel-referred velocity z_w, which the
//! torques drive (A12). The body moves at z = z_w − ζ_vw(t) (A7) plus the lateral skid μ(t) (A8).
//! A velocity command sets z_w exactly instead (perfect velocity tracking, as the ideal skid
//! steer does, docs/model.md B.9), and only the pose is integrated.

use crate::math;
use glam::DVec2;

use super::rk4::rk4;
use super::{
    POSITION_BOUND, Plant, PlantTruth, SPEED_BOUND, SkidSlipInjection, WheelState, YAW_RATE_BOUND,
    first_beyond,
};
use crate::robot::DiffDriveModel;
use crate::robot::{Command, TrueState};
use crate::scenario::{DiffDriveConfig, DisturbanceConfig, InitialConfig, TerrainConfig};

/// The ideal differential-drive plant.
#[derive(Debug, Clone)]
pub struct IdealDiffDrive {
    /// The true dynamics (S1: heavier platform).
    true_model: DiffDriveModel,
    /// The controllers' model, against which the lumped disturbance f is defined (A14).
    nominal: DiffDriveModel,
    /// Viscous wheel friction β [N m s/rad] (S1).
    beta: f64,
    injection: Option<SkidSlipInjection>,
    state: [f64; 5],
}

impl IdealDiffDrive {
    /// The plant of a scenario: nominal parameters from `robot`, the S1 model error and the
    /// injection from `disturbance`, the start from `initial` (z_w(0) = [v, ω], (A26)).
    pub fn new(robot: &DiffDriveConfig, d: &DisturbanceConfig, initial: &InitialConfig) -> Self {
        let nominal = DiffDriveModel::nominal(robot);
        let (true_model, beta) = if d.model_error {
            (
                DiffDriveModel::new(robot, d.true_mc, d.true_ic),
                d.true_beta,
            )
        } else {
            (nominal.clone(), 0.0)
        };
        let [x, y, phi] = initial.pose;
        Self {
            true_model,
            nominal,
            beta,
            injection: d.enabled.then(|| SkidSlipInjection::new(d)),
            state: [x, y, phi, initial.v, initial.omega],
        }
    }

    /// The torque applied, or `None` under a velocity command.
    fn torque(&self, command: &Command) -> Option<DVec2> {
        match command {
            Command::Torque(tau) => Some(self.true_model.saturate(DVec2::from(*tau))),
            Command::Velocity(_) => None,
        }
    }

    /// [ζ_v, ζ_ω] and its time derivative (A6), (A25).
    fn slip_velocity(&self, t: f64) -> (DVec2, DVec2) {
        match &self.injection {
            Some(inj) => {
                let tm = self.true_model.slip_map();
                (
                    tm * DVec2::from(inj.slip(t)),
                    tm * DVec2::from(inj.slip_rate(t)),
                )
            }
            None => (DVec2::ZERO, DVec2::ZERO),
        }
    }

    fn skid(&self, t: f64) -> f64 {
        self.injection.as_ref().map_or(0.0, |inj| inj.skid(t))
    }

    /// ż_w = B τ_eff + g(z_w) with τ_eff,i = τ_i − β θ̇_i (A12, S1).
    fn wheel_acceleration(&self, z_w: DVec2, tau: DVec2) -> DVec2 {
        let rates = DVec2::from(self.true_model.wheel_rates(z_w));
        self.true_model.input * (tau - self.beta * rates) + self.true_model.coupling(z_w)
    }

    /// Actual body velocity z = z_w − ζ_vw (A7).
    fn body_velocity(&self, t: f64) -> DVec2 {
        DVec2::new(self.state[3], self.state[4]) - self.slip_velocity(t).0
    }

    /// The truth at time `t` while `command` is applied: under a velocity command, the wheels
    /// only (the ODE has no drive train to report).
    pub fn truth(&self, t: f64, command: &Command) -> PlantTruth {
        let z_w = DVec2::new(self.state[3], self.state[4]);
        let z = self.body_velocity(t);
        // (D7): ζ_i = θ̇_i − v_body(p_i)_x / r with wheels at (0, ∓b).
        let rates = self.true_model.wheel_rates(z_w);
        let (r, b) = (self.true_model.r, self.true_model.b);
        let limit = self.true_model.tau_max;
        let tau = self.torque(command);
        // (A14): f = ż − (B τ_applied + g(z)) in the nominal model.
        let f = tau.map(|tau| {
            let z_dot = self.wheel_acceleration(z_w, tau) - self.slip_velocity(t).1;
            z_dot - (self.nominal.input * tau + self.nominal.coupling(z))
        });
        PlantTruth {
            applied_torque: tau.map(|t| t.to_array()),
            torque_limited: tau.map(|tau| tau.abs().max_element() >= limit * (1.0 - 1e-12)),
            lumped_disturbance: f.map(|f| f.to_array()),
            slips: [
                Some(rates[0] - (z.x + b * z.y) / r),
                Some(rates[1] - (z.x - b * z.y) / r),
                None,
                None,
            ],
            wheel_rates: [Some(rates[0]), Some(rates[1]), None, None],
            ..PlantTruth::default()
        }
    }
}

impl Plant for IdealDiffDrive {
    fn boxed_clone(&self) -> Box<dyn Plant> {
        Box::new(self.clone())
    }

    fn state(&self, t: f64) -> TrueState {
        let z = self.body_velocity(t);
        let z_w = DVec2::new(self.state[3], self.state[4]);
        TrueState {
            pose: [self.state[0], self.state[1], self.state[2]],
            v: z.x,
            v_lat: self.skid(t),
            omega: z.y,
            spins: self.true_model.wheel_rates(z_w),
        }
    }

    fn step(&mut self, t: f64, dt: f64, command: &Command) -> PlantTruth {
        let tau = self.torque(command);
        if let Command::Velocity([v, omega]) = *command {
            // Perfect velocity tracking: the wheels turn at the commanded rates.
            (self.state[3], self.state[4]) = (v, omega);
        }
        let truth = self.truth(t, command);
        self.state = rk4(self.state, t, dt, |t, s| {
            let z_w = DVec2::new(s[3], s[4]);
            let z = z_w - self.slip_velocity(t).0;
            let mu = self.skid(t);
            let (sin, cos) = math::sin_cos(s[2]);
            let acc = tau.map_or(DVec2::ZERO, |tau| self.wheel_acceleration(z_w, tau));
            // (A8)
            [
                z.x * cos - mu * sin,
                z.x * sin + mu * cos,
                z.y,
                acc.x,
                acc.y,
            ]
        });
        truth
    }

    fn beyond_bounds(&self) -> Option<(&'static str, f64, f64)> {
        let [x, y, phi, v, w] = self.state;
        first_beyond([
            ("x", x, POSITION_BOUND),
            ("y", y, POSITION_BOUND),
            ("theta", phi, POSITION_BOUND),
            ("v", v, SPEED_BOUND),
            ("omega", w, YAW_RATE_BOUND),
        ])
    }

    fn set_terrain(&mut self, _terrain: &TerrainConfig) {}

    fn wheels(&self) -> Vec<WheelState> {
        let truth = self.truth(0.0, &Command::Torque([0.0, 0.0]));
        let b = self.true_model.b;
        [(-b, truth.slips[0]), (b, truth.slips[1])]
            .map(|(y, slip)| WheelState {
                position: [0.0, y],
                slip: slip.unwrap_or(0.0),
                ..Default::default()
            })
            .to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still_robot(d: &DisturbanceConfig) -> IdealDiffDrive {
        IdealDiffDrive::new(&DiffDriveConfig::default(), d, &InitialConfig::default())
    }

    #[test]
    fn equal_torques_accelerate_straight_at_two_tau_over_r_mbar() {
        let mut plant = still_robot(&DisturbanceConfig::default());
        let tau = 10.0;
        let dt = 1e-3;
        for n in 0..1000 {
            plant.step(n as f64 * dt, dt, &Command::Torque([tau, tau]));
        }
        let m = plant.state(1.0);
        let model = DiffDriveModel::nominal(&DiffDriveConfig::default());
        let a = 2.0 * tau / (model.r * model.mbar); // (A12) with ω = 0
        assert!((m.v - a).abs() < 1e-9, "v = {} vs a t = {a}", m.v);
        assert!((m.pose[0] - 0.5 * a).abs() < 1e-9 && m.pose[1] == 0.0 && m.omega == 0.0);
    }

    #[test]
    fn exact_model_without_injection_has_no_disturbance() {
        let mut plant = still_robot(&DisturbanceConfig::default());
        let cmd = Command::Torque([30.0, -10.0]);
        for n in 0..500 {
            plant.step(n as f64 * 1e-3, 1e-3, &cmd);
        }
        let f = plant.truth(0.5, &cmd).lumped_disturbance.unwrap();
        assert!(f[0].abs() < 1e-12 && f[1].abs() < 1e-12, "f = {f:?}");
    }

    #[test]
    fn injected_slip_shows_up_as_wheel_slip_d7() {
        let d = DisturbanceConfig {
            enabled: true,
            ..Default::default()
        };
        let plant = still_robot(&d);
        let t = 0.37;
        let truth = plant.truth(t, &Command::Torque([0.0, 0.0]));
        let inj = SkidSlipInjection::new(&d);
        assert!((truth.slips[0].unwrap() - inj.slip(t)[0]).abs() < 1e-12);
        assert!((truth.slips[1].unwrap() - inj.slip(t)[1]).abs() < 1e-12);
        assert_eq!(plant.state(t).v_lat, inj.skid(t));
    }

    #[test]
    fn a_velocity_command_is_applied_exactly_on_a_circle() {
        // Without injection the pose follows the unicycle: a circle of radius v/ω about (0, v/ω).
        let mut plant = still_robot(&DisturbanceConfig::default());
        let (v, w, dt) = (0.4, 0.8, 1e-3);
        for n in 0..2000 {
            plant.step(n as f64 * dt, dt, &Command::Velocity([v, w]));
        }
        let s = plant.state(2.0);
        let (radius, angle) = (v / w, w * 2.0);
        let expect = [radius * angle.sin(), radius * (1.0 - angle.cos()), angle];
        for i in 0..3 {
            assert!(
                (s.pose[i] - expect[i]).abs() < 1e-12,
                "{:?} vs {expect:?}",
                s.pose
            );
        }
        assert_eq!((s.v, s.omega), (v, w));
        let truth = plant.truth(2.0, &Command::Velocity([v, w]));
        assert_eq!(truth.applied_torque, None);
        assert_eq!(truth.lumped_disturbance, None);
    }
}
