//! The injected skid and slip of seed 000 (A23)–(A25).

use crate::math;
use std::f64::consts::PI;

use crate::scenario::DisturbanceConfig;

/// Skid μ(t) and slips ζ_r(t), ζ_l(t): sinusoids under a C¹ window that ends at T_d.
#[derive(Debug, Clone, PartialEq)]
pub struct SkidSlipInjection {
    window: f64,
    skid: (f64, f64),
    slip: [(f64, f64); 2],
}

impl SkidSlipInjection {
    /// The injection a `[disturbance]` section describes (frequencies in Hz).
    pub fn new(d: &DisturbanceConfig) -> Self {
        let w = |hz: f64| 2.0 * PI * hz;
        Self {
            window: d.window,
            skid: (d.skid_amplitude, w(d.skid_frequency)),
            slip: [
                (d.slip_amplitude[0], w(d.slip_frequency[0])),
                (d.slip_amplitude[1], w(d.slip_frequency[1])),
            ],
        }
    }

    /// wd(t) and wd'(t) of (A23).
    fn window(&self, t: f64) -> (f64, f64) {
        if t < self.window {
            let k = PI / self.window;
            (0.5 * (1.0 + math::cos(k * t)), -0.5 * k * math::sin(k * t))
        } else {
            (0.0, 0.0)
        }
    }

    /// Lateral skid velocity μ(t) [m/s] (A24).
    pub fn skid(&self, t: f64) -> f64 {
        let (amp, w) = self.skid;
        amp * math::sin(w * t) * self.window(t).0
    }

    /// Slip rates [ζ_r, ζ_l] [rad/s] (A24).
    pub fn slip(&self, t: f64) -> [f64; 2] {
        let wd = self.window(t).0;
        self.slip.map(|(amp, w)| amp * math::sin(w * t) * wd)
    }

    /// Slip accelerations [ζ̇_r, ζ̇_l] [rad/s²] (A25).
    pub fn slip_rate(&self, t: f64) -> [f64; 2] {
        let (wd, wd_dot) = self.window(t);
        self.slip
            .map(|(amp, w)| amp * (w * math::cos(w * t) * wd + math::sin(w * t) * wd_dot))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_profile_and_its_derivative() {
        let inj = SkidSlipInjection::new(&DisturbanceConfig::default());
        // μ(t) = 0.3 sin(5πt) wd(t): at t = 0.1, wd = 0.5 (1 + cos(π/30)).
        let t: f64 = 0.1;
        let wd = 0.5 * (1.0 + (PI * t / 3.0).cos());
        assert!((inj.skid(t) - 0.3 * (5.0 * PI * t).sin() * wd).abs() < 1e-12);
        assert!((inj.slip(t)[1] - 0.8 * (6.0 * PI * t).sin() * wd).abs() < 1e-12);
        // ζ̇ matches a central difference, and everything is zero after T_d.
        let h = 1e-6;
        for t in [0.05, 1.3, 2.9] {
            for i in 0..2 {
                let fd = (inj.slip(t + h)[i] - inj.slip(t - h)[i]) / (2.0 * h);
                assert!((fd - inj.slip_rate(t)[i]).abs() < 1e-5);
            }
        }
        assert_eq!(inj.skid(3.0), 0.0);
        assert_eq!(inj.slip_rate(3.5), [0.0, 0.0]);
    }
}
