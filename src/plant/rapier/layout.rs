//! Where the wheels are and what they carry: the rapier robots of docs/model.md D.

use glam::DVec2;

use crate::robot::{DiffDriveModel, Outline};
use crate::scenario::{
    DiffDriveConfig, DisturbanceConfig, DriveTrain, RobotConfig, SkidSteerConfig,
};

use super::friction::SPINS;

/// One wheel in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Contact point relative to the body origin (the reference point) [m].
    pub position: DVec2,
    /// Spin state that turns it: 0 = right, 1 = left.
    pub spin: usize,
    /// Static normal load N_i on flat ground [N] (D2), (H4); a slope scales it by cos α (H5).
    pub normal: f64,
    /// Per-wheel factor on the terrain's μ (D2).
    pub mu_factor: f64,
}

/// The rigid body and wheels of one robot on the rapier plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Wheels, in telemetry order (diff-drive: right, left; skid-steer: 1–4 of docs/model.md B.1).
    pub wheels: Vec<Wheel>,
    /// Wheel radius [m].
    pub radius: f64,
    /// Inertia of each spin state [kg m²].
    pub spin_inertia: [f64; SPINS],
    /// Chassis mass [kg].
    pub mass: f64,
    /// Chassis yaw inertia about its centre of mass [kg m²].
    pub inertia: f64,
    /// Centre of mass relative to the body origin [m].
    pub com: DVec2,
    /// The motor envelope and rolling resistance of each spin state (H1)–(H3).
    pub drive: DriveTrain,
    /// Viscous loss β on each spin [N m s/rad] (D5).
    pub beta: f64,
    /// A caster placed behind P0 (H4): its position from the body origin and its normal load on
    /// flat ground [N]. It takes rolling resistance and no lateral force (it swivels).
    pub caster: Option<(DVec2, f64)>,
    /// Chassis outline relative to the body origin.
    pub outline: Outline,
}

impl Layout {
    /// The seed-000 robot (D1, D2): wheels at (0, ∓b) from P0, centre of mass m_c d / m behind
    /// it, inertia about it I − (m_c d)²/m, so that the inertia about P0 is I (A4). With the S1
    /// model error the true platform is heavier and the wheels have viscous loss.
    pub fn diff_drive(robot: &DiffDriveConfig, d: &DisturbanceConfig, g: f64) -> Self {
        let (model, beta) = if d.model_error {
            (
                DiffDriveModel::new(robot, d.true_mc, d.true_ic),
                d.true_beta,
            )
        } else {
            (DiffDriveModel::nominal(robot), 0.0)
        };
        let first_moment = model.mc * model.d;
        let weight = model.m * g;
        // (H4): a caster at x_c behind P0 carries m g l / x_c, l = m_c d / m; an explicit
        // caster_load overrides it.
        let l = first_moment / model.m;
        let caster_fraction = match (robot.caster_load, robot.caster_x) {
            (Some(load), _) => load,
            (None, Some(x)) => l / x,
            (None, None) => 0.0,
        };
        let normal = (1.0 - caster_fraction) * weight / 2.0;
        let wheel = |y: f64, spin: usize| Wheel {
            position: DVec2::new(0.0, y),
            spin,
            normal,
            mu_factor: 1.0,
        };
        Self {
            wheels: vec![wheel(-robot.b, 0), wheel(robot.b, 1)],
            radius: robot.r,
            spin_inertia: [robot.iw; SPINS],
            mass: model.m,
            inertia: model.i - first_moment * first_moment / model.m,
            com: DVec2::new(-first_moment / model.m, 0.0),
            drive: RobotConfig::DiffDrive(robot.clone()).drive_train(),
            beta,
            caster: robot
                .caster_x
                .map(|x| (DVec2::new(-x, 0.0), caster_fraction * weight)),
            outline: Outline::of(&RobotConfig::DiffDrive(robot.clone())),
        }
    }

    /// The seed-001 robot (D): wheels 1–4 at (−a, c), (b, c), (b, −c), (−a, −c) from the COM,
    /// loads from statics (B7); each side's two wheels share one spin of inertia 2 I_w. With the
    /// model error (docs/model.md O) it is heavier than the controllers think, and its spins
    /// have viscous loss.
    pub fn skid_steer(robot: &SkidSteerConfig, d: &DisturbanceConfig, g: f64) -> Self {
        let (a, b, c) = (robot.a, robot.b, robot.c);
        let (mass, inertia, beta) = if d.model_error {
            (d.true_m, d.true_i, d.true_beta)
        } else {
            (robot.m, robot.i, 0.0)
        };
        let rear = mass * g * b / (2.0 * (a + b)); // (B7)
        let front = mass * g * a / (2.0 * (a + b));
        let wheel = |x: f64, y: f64, spin: usize, normal: f64, i: usize| Wheel {
            position: DVec2::new(x, y),
            spin,
            normal,
            mu_factor: robot.mu_wheel[i],
        };
        Self {
            wheels: vec![
                wheel(-a, c, 1, rear, 0),
                wheel(b, c, 1, front, 1),
                wheel(b, -c, 0, front, 2),
                wheel(-a, -c, 0, rear, 3),
            ],
            radius: robot.r,
            spin_inertia: [2.0 * robot.iw; SPINS],
            mass,
            inertia,
            com: DVec2::ZERO,
            drive: RobotConfig::SkidSteer(robot.clone()).drive_train(),
            beta,
            caster: None,
            outline: Outline::of(&RobotConfig::SkidSteer(robot.clone())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_drive_mass_properties_reproduce_the_ideal_model() {
        let robot = DiffDriveConfig::default();
        let layout = Layout::diff_drive(&robot, &DisturbanceConfig::default(), 9.81);
        let model = DiffDriveModel::nominal(&robot);
        // First moment about P0 is m_c d, inertia about P0 is I (A4).
        assert!((layout.mass * -layout.com.x - model.mc * model.d).abs() < 1e-12);
        let about_p0 = layout.inertia + layout.mass * layout.com.length_squared();
        assert!((about_p0 - 15.855).abs() < 1e-9);
        assert!((layout.wheels[0].normal - 32.0 * 9.81 / 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_placed_caster_takes_the_statically_consistent_load() {
        // (H4): x_c = 0.45 m for the seed robot gives N_caster ≈ 0.63 m g, and the moments of
        // the three loads about the centre of mass balance.
        let robot = DiffDriveConfig {
            caster_x: Some(0.45),
            ..DiffDriveConfig::default()
        };
        let layout = Layout::diff_drive(&robot, &DisturbanceConfig::default(), 9.81);
        let weight = layout.mass * 9.81;
        let (at, caster) = layout.caster.expect("a placed caster");
        assert!(
            (caster / weight - 0.625).abs() < 1e-3,
            "{}",
            caster / weight
        );
        let wheels: f64 = layout.wheels.iter().map(|w| w.normal).sum();
        assert!((wheels + caster - weight).abs() < 1e-9);
        let moment = caster * (at.x - layout.com.x) + wheels * (0.0 - layout.com.x);
        assert!(moment.abs() < 1e-9, "moment about the COM {moment}");
    }

    #[test]
    fn skid_steer_loads_sum_to_the_weight() {
        let layout = Layout::skid_steer(
            &SkidSteerConfig::default(),
            &DisturbanceConfig::default(),
            9.81,
        );
        let total: f64 = layout.wheels.iter().map(|w| w.normal).sum();
        assert!((total - 9.81).abs() < 1e-12);
        assert_eq!(
            layout.wheels.iter().filter(|w| w.spin == 1).count(),
            2,
            "two left wheels"
        );
    }
}
