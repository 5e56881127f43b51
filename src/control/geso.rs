//! GESO-based robust velocity tracking (A31)–(A39), with the kinematic level and the traction rule
//! of docs/model.md I: with both off it is the seed's GESO.

use glam::{DMat2, DVec2};

use super::kanayama::{Compensation, KanayamaGains, compensated_command, pose_errors};
use super::kinematic_eso::KinematicEso;
use super::traction::{TractionGains, TractionRule};
use super::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use crate::robot::DiffDriveModel;
use crate::scenario::{RobotConfig, Scenario};

/// What docs/model.md I adds to the seed's GESO, from `[controller]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// The kinematic ESO (I1)–(I3) and its bandwidth ω_k [rad/s], or `None`.
    pub kinematic: Option<f64>,
    /// The k3·d̂2 term of (I3).
    pub skid_compensation: bool,
    /// The traction rule (I4)–(I7), or `None`.
    pub traction: Option<TractionGains>,
    /// Decay rate of f̂ and d̂ while the traction flag is up (I7) [1/s].
    pub estimate_decay: f64,
}

impl Levels {
    /// The seed's GESO: the dynamic level only.
    pub const SEED: Levels = Levels {
        kinematic: None,
        skid_compensation: false,
        traction: None,
        estimate_decay: 0.0,
    };

    /// The levels a scenario's `[controller]` switches on, for its robot.
    pub fn of(s: &Scenario) -> Self {
        let c = &s.controller;
        Self {
            kinematic: c.kinematic_level.then_some(c.omega_k),
            skid_compensation: c.skid_compensation,
            traction: c.traction_rule.then_some(TractionGains {
                omega_v: c.omega_v,
                slip_detect: c.slip_detect,
                slip_hold: c.slip_hold,
                detect_window: c.detect_window,
                left_first: matches!(s.robot, RobotConfig::SkidSteer(_)),
            }),
            estimate_decay: c.estimate_decay,
        }
    }
}

/// Disturbance compensation gain of (A37):
/// K_d = −[C_m (A − B K_x)⁻¹ B]⁻¹ C_m (A − B K_x)⁻¹ B_d.
/// It makes the output y_m = C_m z vanish in steady state under a constant disturbance.
pub fn disturbance_gain(a: DMat2, b: DMat2, kx: DMat2, c_m: DMat2, b_d: DMat2) -> DMat2 {
    let closed_inv = (a - b * kx).inverse();
    -(c_m * closed_inv * b).inverse() * c_m * closed_inv * b_d
}

/// Generalised extended state observer (A33)–(A35) with the composite law (A39).
#[derive(Debug, Clone)]
pub struct Geso {
    model: DiffDriveModel,
    gains: KanayamaGains,
    input_inv: DMat2,
    /// State feedback gain K_x = B⁻¹ Λ (A36).
    kx: DMat2,
    /// Disturbance compensation gain K_d (A37).
    kd: DMat2,
    /// Observer gains L1, L2 of (A33); (2 ω_o, ω_o²) by the bandwidth rule (A34).
    observer: (f64, f64),
    z_hat: DVec2,
    f_hat: DVec2,
    /// y_m and g(y_m) of the last sample, held over the period the observer integrates next;
    /// with the torque the controller asked for, used where no applied torque is measured.
    last: Option<(DVec2, DVec2, DVec2)>,
    levels: Levels,
    /// The kinematic ESO while `levels.kinematic` is on (made at its first sample).
    kinematic: Option<KinematicEso>,
    /// The traction rule while `levels.traction` is on (made at its first sample).
    traction: Option<TractionRule>,
}

impl Geso {
    /// A GESO controller on the nominal `model`, with poles Λ = diag(`lambda`) and observer
    /// bandwidth `omega_o`; the observer starts at ẑ = y_m(0), f̂ = 0 (A35).
    pub fn new(
        model: DiffDriveModel,
        gains: KanayamaGains,
        lambda: [f64; 2],
        omega_o: f64,
        initial: &Measurement,
    ) -> Self {
        let mut geso = Self {
            input_inv: model.input_inverse(),
            model,
            gains,
            kx: DMat2::ZERO,
            kd: DMat2::ZERO,
            observer: (0.0, 0.0),
            z_hat: DVec2::new(initial.v, initial.omega),
            f_hat: DVec2::ZERO,
            last: None,
            levels: Levels::SEED,
            kinematic: None,
            traction: None,
        };
        geso.set_gains(gains, lambda, omega_o);
        geso
    }

    /// Recomputes K_x (A36), K_d (A37) and L (A34) for new gains.
    fn set_gains(&mut self, gains: KanayamaGains, lambda: [f64; 2], omega_o: f64) {
        self.gains = gains;
        self.kx = self.input_inv * DMat2::from_diagonal(DVec2::from(lambda)); // (A36)
        self.kd = disturbance_gain(
            DMat2::ZERO,
            self.model.input,
            self.kx,
            DMat2::IDENTITY,
            DMat2::IDENTITY,
        ); // (A37), which reduces to −B⁻¹ here (A38)
        self.observer = (2.0 * omega_o, omega_o * omega_o); // (A34)
    }

    /// The same controller with the levels of docs/model.md I that `levels` switches on.
    pub fn with_levels(mut self, levels: Levels) -> Self {
        self.set_levels(levels);
        self
    }

    fn set_levels(&mut self, levels: Levels) {
        self.levels = levels;
        match (levels.kinematic, self.kinematic.as_mut()) {
            (Some(omega_k), Some(eso)) => eso.retune(omega_k),
            (None, _) => self.kinematic = None,
            (Some(_), None) => {}
        }
        match (levels.traction, self.traction.as_mut()) {
            (Some(gains), Some(rule)) => rule.retune(gains),
            (None, _) => self.traction = None,
            (Some(_), None) => {}
        }
    }

    /// K_d as computed from the model by (A37).
    pub fn kd(&self) -> DMat2 {
        self.kd
    }

    /// Replaces K_d, for experiments such as a sign error.
    pub fn with_kd(mut self, kd: DMat2) -> Self {
        self.kd = kd;
        self
    }

    /// Replaces the bandwidth-rule observer gains (A34) by L1 = `l1`·I, L2 = `l2`·I; with
    /// `l2 = 0` the estimate f̂ stays 0 and the law reduces to state feedback.
    pub fn with_observer_gains(mut self, l1: f64, l2: f64) -> Self {
        self.observer = (l1, l2);
        self
    }

    /// Advances (A33) over `dt` with RK4, holding y_m and the known input u = B τ + g(y_m);
    /// while `decay` is given (the traction rule, I7) f̂ decays at that rate instead.
    fn advance_observer(&mut self, y: DVec2, u: DVec2, dt: f64, decay: Option<f64>) {
        let (l1, l2) = self.observer;
        let deriv = |z: DVec2, f: DVec2| {
            let f_dot = match decay {
                Some(rate) => -rate * f,
                None => l2 * (y - z),
            };
            (u + f + l1 * (y - z), f_dot)
        };
        let (z0, f0) = (self.z_hat, self.f_hat);
        let (k1z, k1f) = deriv(z0, f0);
        let (k2z, k2f) = deriv(z0 + 0.5 * dt * k1z, f0 + 0.5 * dt * k1f);
        let (k3z, k3f) = deriv(z0 + 0.5 * dt * k2z, f0 + 0.5 * dt * k2f);
        let (k4z, k4f) = deriv(z0 + dt * k3z, f0 + dt * k3f);
        self.z_hat = z0 + dt / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
        self.f_hat = f0 + dt / 6.0 * (k1f + 2.0 * k2f + 2.0 * k3f + k4f);
    }
}

impl Controller for Geso {
    fn boxed_clone(&self) -> Option<Box<dyn Controller>> {
        super::cloned(self)
    }

    fn control(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> ControlOutput {
        // (I4)–(I6): is a wheel sliding? Then the estimates decay instead of integrating (I7).
        let sliding = match (self.levels.traction, self.traction.as_mut()) {
            (Some(_), Some(rule)) => rule.update(m, dt),
            (Some(gains), None) => {
                let rule = TractionRule::new(gains, self.model.r, self.model.b, m);
                self.traction.insert(rule).sliding()
            }
            (None, _) => false,
        };
        let decay = sliding.then_some(self.levels.estimate_decay);
        // (A33) over the period that just ended, with y_m held and the torque the motors applied
        // then (A15), (H1): the envelope's cut is not a disturbance to estimate.
        if let Some((y_last, g_last, asked)) = self.last {
            let applied = m.applied_torque.map_or(asked, DVec2::from);
            self.advance_observer(y_last, self.model.input * applied + g_last, dt, decay);
        }
        // (I1)–(I3): the kinematic level compensates the pose errors' disturbances.
        let (e, f) = pose_errors(m, r);
        let compensation = match self.levels.kinematic {
            Some(omega_k) => Compensation {
                d_hat: self
                    .kinematic
                    .get_or_insert_with(|| KinematicEso::new(omega_k, e))
                    .estimates(),
                skid: self.levels.skid_compensation,
            },
            None => Compensation::default(),
        };
        if let Some(eso) = self.kinematic.as_mut() {
            eso.advance(e, f, dt, decay);
        }
        let track = compensated_command(m, r, self.gains, compensation);
        let (z_c, z_c_dot) = (DVec2::from(track.z_c), DVec2::from(track.z_c_dot));
        let y = DVec2::new(m.v, m.omega);
        let g = self.model.coupling(y);
        // (A39): τ = B⁻¹(ż_c − g(y_m)) − K_x(ẑ − z_c) + K_d f̂
        let tau =
            self.input_inv * (z_c_dot - g) - self.kx * (self.z_hat - z_c) + self.kd * self.f_hat;
        let asked = self.model.saturate(tau); // (A15)
        self.last = Some((y, g, asked));
        ControlOutput {
            command: Command::Torque(asked.to_array()),
            velocity_command: Some(track.z_c),
            disturbance_estimate: Some(self.f_hat.to_array()),
            kinematic_estimate: self.levels.kinematic.map(|_| compensation.d_hat),
            traction_flag: self.levels.traction.map(|_| sliding),
            gamma_used: None,
        }
    }

    fn retune(&mut self, s: &Scenario) {
        let c = &s.controller;
        self.set_gains(KanayamaGains::from_config(c), c.lambda, c.omega_o);
        self.set_levels(Levels::of(s));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::DiffDriveConfig;

    #[test]
    fn kd_by_a37_equals_a38() {
        let model = DiffDriveModel::nominal(&DiffDriveConfig::default());
        for lambda in [[20.0, 20.0], [5.0, 40.0], [1.0, 0.3]] {
            let geso = Geso::new(
                model.clone(),
                KanayamaGains::from_config(&crate::scenario::ControllerConfig::default()),
                lambda,
                100.0,
                &Measurement::default(),
            );
            let expected = -model.input_inverse(); // (A38): K_d = −B⁻¹, independent of Λ
            let diff = geso.kd() - expected;
            assert!(
                diff.abs().to_cols_array().iter().all(|&e| e < 1e-9),
                "Λ = {lambda:?}"
            );
        }
        // And the printed default values of docs/model.md.
        let kd = disturbance_gain(
            DMat2::ZERO,
            model.input,
            model.input_inverse() * 20.0,
            DMat2::IDENTITY,
            DMat2::IDENTITY,
        );
        assert!((kd.x_axis.x + 2.43333).abs() < 1e-5 && (kd.y_axis.x + 7.93250).abs() < 1e-5);
        assert!((kd.x_axis.y + 2.43333).abs() < 1e-5 && (kd.y_axis.y - 7.93250).abs() < 1e-5);
    }

    #[test]
    fn the_observer_integrates_the_applied_torque_not_the_asked_one() {
        // A robot held still (a wheel against a wall, or motors at their free speed cut to
        // nothing) while the controller asks for torque to catch up with a moving reference.
        let model = DiffDriveModel::nominal(&DiffDriveConfig::default());
        let run = |applied: Option<[f64; 2]>| {
            let mut geso = Geso::new(
                model.clone(),
                KanayamaGains::from_config(&crate::scenario::ControllerConfig::default()),
                [20.0, 20.0],
                100.0,
                &Measurement::default(),
            );
            let r = ReferenceSample {
                pose: [1.0, 0.0, 0.0],
                v: 1.0,
                omega: 0.0,
                v_dot: 0.0,
                omega_dot: 0.0,
            };
            let mut out = None;
            for k in 0..2000 {
                let m = Measurement {
                    t: f64::from(k) * 1e-3,
                    applied_torque: applied,
                    ..Measurement::default()
                };
                out = Some(geso.control(&m, &r, 1e-3));
            }
            DVec2::from(out.unwrap().disturbance_estimate.unwrap())
        };
        // Nothing was applied and nothing moved: there is no disturbance.
        let f_applied = run(Some([0.0, 0.0]));
        assert!(f_applied.length() < 1e-6, "f̂ = {f_applied:?}");
        // Integrating its own command, the observer calls the missing torque a disturbance.
        let f_asked = run(None);
        assert!(f_asked.x < -1.0, "f̂ = {f_asked:?}");
    }

    #[test]
    fn observer_converges_to_a_constant_disturbance() {
        // Plant ż = B τ + g(z) + f with constant f, open loop with τ = 0 and z held (y constant):
        // feed the observer y and u, and check f̂ → ẏ − u = −u for a stationary y.
        let model = DiffDriveModel::nominal(&DiffDriveConfig::default());
        let mut geso = Geso::new(
            model,
            KanayamaGains::from_config(&crate::scenario::ControllerConfig::default()),
            [20.0, 20.0],
            100.0,
            &Measurement::default(),
        );
        let u = DVec2::new(0.5, -0.25);
        for _ in 0..1000 {
            geso.advance_observer(DVec2::ZERO, u, 1e-3, None);
        }
        assert!((geso.f_hat + u).length() < 1e-6, "f̂ = {:?}", geso.f_hat);
    }
}
