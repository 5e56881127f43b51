//! The kinematic level of the two-level GESO (docs/model.md I.1): an extended-state observer per pose
//! error channel, which estimates the longitudinal slip d1, the lateral skid d2 and the yaw slip
//! d3 that enter the pose errors (I1).

use crate::math;

/// Bounds on |d̂1|, |d̂2| [m/s] and |d̂3| [rad/s] (docs/model.md I.1).
const LIMITS: [f64; 3] = [0.5, 0.5, 3.0];

/// (I2) per channel: ê' = f + d̂ + l1 (e − ê), d̂' = l2 (e − ê), l1 = 2 ω_k, l2 = ω_k².
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicEso {
    omega_k: f64,
    e_hat: [f64; 3],
    d_hat: [f64; 3],
}

impl KinematicEso {
    /// An observer of bandwidth `omega_k` [rad/s] starting at ê = `e`, d̂ = 0.
    pub fn new(omega_k: f64, e: [f64; 3]) -> Self {
        Self {
            omega_k,
            e_hat: e,
            d_hat: [0.0; 3],
        }
    }

    /// Takes a new bandwidth, keeping the estimates.
    pub fn retune(&mut self, omega_k: f64) {
        self.omega_k = omega_k;
    }

    /// The estimates d̂ = (d̂1, d̂2, d̂3).
    pub fn estimates(&self) -> [f64; 3] {
        self.d_hat
    }

    /// Advances (I2) over `dt` with the measured errors `e` and known rates `f` held; while
    /// `decay` is given (the traction rule, I7) the estimates decay at that rate instead.
    pub fn advance(&mut self, e: [f64; 3], f: [f64; 3], dt: f64, decay: Option<f64>) {
        let (l1, l2) = (2.0 * self.omega_k, self.omega_k * self.omega_k);
        for i in 0..3 {
            let innovation = e[i] - self.e_hat[i];
            self.e_hat[i] += dt * (f[i] + self.d_hat[i] + l1 * innovation);
            self.d_hat[i] = match decay {
                Some(rate) => self.d_hat[i] * math::exp(-rate * dt),
                None => self.d_hat[i] + dt * l2 * innovation,
            }
            .clamp(-LIMITS[i], LIMITS[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_finds_a_constant_skid_and_decays_it_on_request() {
        // e2' = f2 + d2 with f2 = 0 and a true d2 = −0.05 m/s: e2 drifts, d̂2 follows.
        let mut eso = KinematicEso::new(10.0, [0.0; 3]);
        let dt = 1e-3;
        let mut e = [0.0; 3];
        for _ in 0..3000 {
            e[1] += dt * -0.05;
            eso.advance(e, [0.0; 3], dt, None);
        }
        assert!(
            (eso.estimates()[1] + 0.05).abs() < 1e-4,
            "{:?}",
            eso.estimates()
        );
        for _ in 0..300 {
            eso.advance(e, [0.0; 3], dt, Some(10.0));
        }
        let left = eso.estimates()[1] / -0.05;
        assert!((left - (-3.0f64).exp()).abs() < 0.01, "decayed to {left}");
    }
}
