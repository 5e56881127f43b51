//! Seed-000 differential-drive robot: the reduced dynamics in z = [v, ω] (docs/model.md A.1, A.4).

use glam::{DMat2, DVec2};

use crate::scenario::{DiffDriveConfig, RobotConfig, Scenario};

/// Builds a 2×2 matrix from its rows, the way docs/model.md writes matrices.
pub fn mat2_rows(r0: [f64; 2], r1: [f64; 2]) -> DMat2 {
    DMat2::from_cols(DVec2::new(r0[0], r1[0]), DVec2::new(r0[1], r1[1]))
}

/// The reduced model (A3)–(A13) of docs/model.md, evaluated for one parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffDriveModel {
    /// Platform mass without wheels, mc [kg].
    pub mc: f64,
    /// Wheel radius r [m].
    pub r: f64,
    /// Half track b [m].
    pub b: f64,
    /// Distance P0 → Pc, d [m].
    pub d: f64,
    /// Wheel spin inertia I_w [kg m²].
    pub iw: f64,
    /// Total mass m = mc + 2 mw (A3) [kg].
    pub m: f64,
    /// Inertia about P0, I = Ic + 2 mw (d² + b²) + 2 Im (A4) [kg m²].
    pub i: f64,
    /// Effective mass m̄ = m + 2 I_w / r² (A9) [kg].
    pub mbar: f64,
    /// Effective inertia Ī = I + 2 b² I_w / r² (A10) [kg m²].
    pub ibar: f64,
    /// Input matrix B = diag(1/m̄, 1/Ī) B̄ (A13), τ = [τ_right, τ_left].
    pub input: DMat2,
    /// Torque saturation τ_max [N m] (A15).
    pub tau_max: f64,
    /// Nominal ICR offset x₀ ahead of the reference point [m]: 0 on the diff drive, whose axle
    /// carries no lateral slip; the skid steer's `controller.x_icr` (docs/model.md O.1).
    pub x_icr: f64,
}

impl DiffDriveModel {
    /// Evaluates (A3)–(A13) for the robot of a scenario, with the platform mass and inertia
    /// given explicitly so that the S1 model error can replace them.
    pub fn new(robot: &DiffDriveConfig, mc: f64, ic: f64) -> Self {
        let (r, b, d) = (robot.r, robot.b, robot.d);
        let m = mc + 2.0 * robot.mw; // (A3)
        let i = ic + 2.0 * robot.mw * (d * d + b * b) + 2.0 * robot.im; // (A4)
        let mbar = m + 2.0 * robot.iw / (r * r); // (A9)
        let ibar = i + 2.0 * b * b * robot.iw / (r * r); // (A10)
        let bbar = mat2_rows([1.0 / r, 1.0 / r], [b / r, -b / r]); // (A11)
        let input = DMat2::from_diagonal(DVec2::new(1.0 / mbar, 1.0 / ibar)) * bbar; // (A13)
        Self {
            mc,
            r,
            b,
            d,
            iw: robot.iw,
            m,
            i,
            mbar,
            ibar,
            input,
            tau_max: robot.tau_max,
            x_icr: 0.0,
        }
    }

    /// The nominal model of a scenario's robot (the seed values unless overridden).
    pub fn nominal(robot: &DiffDriveConfig) -> Self {
        Self::new(robot, robot.mc, robot.ic)
    }

    /// The nominal model of a scenario's robot, with the skid steer's nominal ICR offset.
    pub fn of_scenario(s: &Scenario) -> Self {
        let model = Self::nominal_of(&s.robot);
        match s.robot {
            RobotConfig::SkidSteer(_) => Self {
                x_icr: s.controller.x_icr,
                ..model
            },
            RobotConfig::DiffDrive(_) => model,
        }
    }

    /// The nominal model of any robot: a skid-steering robot is taken as a diff-drive one with
    /// its mass and inertia at its centre of mass (d = 0), its half track c and the spin inertia
    /// of a side's two wheels, which roll on one spin: (O1), (O2) of docs/model.md.
    pub fn nominal_of(robot: &RobotConfig) -> Self {
        match robot {
            RobotConfig::DiffDrive(r) => Self::nominal(r),
            RobotConfig::SkidSteer(r) => Self::nominal(&DiffDriveConfig {
                mc: r.m,
                mw: 0.0,
                ic: r.i,
                iw: 2.0 * r.iw,
                im: 0.0,
                r: r.r,
                b: r.c,
                d: 0.0,
                tau_max: r.tau_max,
                caster_load: None,
                caster_x: None,
                free_speed: r.free_speed,
                motor_lag: r.motor_lag,
                rolling_resistance: r.rolling_resistance,
            }),
        }
    }

    /// B⁻¹ (A13).
    pub fn input_inverse(&self) -> DMat2 {
        self.input.inverse()
    }

    /// Known velocity coupling g(z) of (A12): [−(mc d/m̄) ω², (mc d/Ī) v ω]; with a nominal
    /// ICR offset x₀ (the skid steer, (O2)) the first also holds −(m x₀/m̄) ω².
    pub fn coupling(&self, z: DVec2) -> DVec2 {
        let first_moment = self.mc * self.d;
        DVec2::new(
            -(first_moment + self.m * self.x_icr) / self.mbar * z.y * z.y,
            first_moment / self.ibar * z.x * z.y,
        )
    }

    /// Wheel spin rates [θ̇_r, θ̇_l] that roll without slip at wheel-referred velocity z_w (A8).
    pub fn wheel_rates(&self, z_w: DVec2) -> [f64; 2] {
        [
            (z_w.x + self.b * z_w.y) / self.r,
            (z_w.x - self.b * z_w.y) / self.r,
        ]
    }

    /// T_m of (A6): maps wheel slip rates [ζ_r, ζ_l] to [ζ_v, ζ_ω].
    pub fn slip_map(&self) -> DMat2 {
        let (r, b) = (self.r, self.b);
        mat2_rows([r / 2.0, r / 2.0], [r / (2.0 * b), -r / (2.0 * b)])
    }

    /// Clips a torque pair to ±τ_max componentwise (A15).
    pub fn saturate(&self, tau: DVec2) -> DVec2 {
        tau.clamp(DVec2::splat(-self.tau_max), DVec2::splat(self.tau_max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::DiffDriveConfig;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn seed_values_match_spec_a() {
        let model = DiffDriveModel::nominal(&DiffDriveConfig::default());
        assert!(close(model.m, 32.0, 1e-12));
        assert!(close(model.i, 15.855, 1e-9));
        assert!(close(model.mbar, 32.44444, 1e-5));
        assert!(close(model.ibar, 15.865, 1e-9));
        let b = model.input;
        assert!(close(b.x_axis.x, 0.205479, 1e-6));
        assert!(close(b.x_axis.y, 0.063032, 1e-6));
        assert!(close(b.y_axis.y, -0.063032, 1e-6));
        let binv = model.input_inverse();
        assert!(close(binv.x_axis.x, 2.433333, 1e-6));
        assert!(close(binv.y_axis.x, 7.932500, 1e-6));
        assert!(close(binv.y_axis.y, -7.932500, 1e-6));
        // c_v = mc d / m̄ and c_ω = mc d / Ī of (A12).
        let g = model.coupling(DVec2::new(1.0, 1.0));
        assert!(close(-g.x, 0.277397, 1e-6));
        assert!(close(g.y, 0.567286, 1e-6));
    }
}
