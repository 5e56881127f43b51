//! The wheel-ground friction laws of the rapier plant (docs/model.md D and K).
//!
//! Within one step every contact obeys a regularised Coulomb law μN tanh(k|s|) ŝ with its own
//! gain k, frozen over the step (K5), so that the step stays the convex problem (D9) that
//! [`super::friction`] solves. A [`FrictionLaw`] says how that gain follows from the contact's
//! motion at the start of the step:
//! - [`TanhLaw`]: k_f while the contact slides, blending to k_rest at rest ((D4), (H3b));
//! - [`SlipLaw`]: k = min(C / (μ V), k_rest), which turns the law into one of slip ratio and slip
//!   angle with the slip stiffness C ((K1)–(K4)).

use crate::math;
use glam::{DMat2, DVec2};

use super::friction::{ContactLaw, log_cosh};
use crate::scenario::{FrictionLawKind, TerrainConfig};

/// Ground speed over which (H3b) blends a contact's gain from k_rest to k_f, v_st [m/s].
const REST_SPEED: f64 = 0.01;

/// One contact's law over one step: μN tanh(k|s|) ŝ, regularised Coulomb friction (D4) with a
/// frozen gain k (K5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothCoulomb {
    /// Friction capacity μ_i N_i [N].
    pub capacity: f64,
    /// Gain k_i [s/m].
    pub k: f64,
}

impl ContactLaw for SmoothCoulomb {
    fn dissipation(&self, s: DVec2) -> f64 {
        self.capacity / self.k * log_cosh(self.k * s.length())
    }

    /// μN tanh(k|s|) ŝ, and its Jacobian, which tends to μN k I as s → 0.
    fn force(&self, s: DVec2) -> (DVec2, DMat2) {
        let (capacity, k) = (self.capacity, self.k);
        let speed = s.length();
        if speed * k < 1e-9 {
            return (
                capacity * k * s,
                DMat2::from_diagonal(DVec2::splat(capacity * k)),
            );
        }
        let dir = s / speed;
        let tanh = math::tanh(k * speed);
        let sech2 = 1.0 - tanh * tanh;
        let outer = DMat2::from_cols(dir * dir.x, dir * dir.y);
        let weight =
            outer * (capacity * k * sech2) + (DMat2::IDENTITY - outer) * (capacity * tanh / speed);
        (capacity * tanh * dir, weight)
    }
}

/// What a law reads of a contact at the start of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactMotion {
    /// Ground velocity of the contact point v_p (D3), world frame [m/s].
    pub ground: DVec2,
    /// Rolling direction ê_x, world frame (unit).
    pub forward: DVec2,
    /// Rim speed r w [m/s]; 0 for a contact without a spin (a caster).
    pub rim: f64,
    /// Friction capacity μ_i N_i [N].
    pub capacity: f64,
    /// Friction coefficient μ_i under the contact.
    pub mu: f64,
}

impl ContactMotion {
    /// v_p in wheel axes: x along the rolling direction, y across it [m/s].
    pub fn ground_in_wheel_axes(&self) -> DVec2 {
        DVec2::new(
            self.ground.dot(self.forward),
            self.ground.dot(self.forward.perp()),
        )
    }

    /// The slip velocity s = v_p − r w ê_x (D3), wheel axes [m/s].
    pub fn slip(&self) -> DVec2 {
        self.ground_in_wheel_axes() - DVec2::new(self.rim, 0.0)
    }

    /// The reference speed V = max(r|w|, |v_px|, v_eps) of (K1) [m/s].
    pub fn reference_speed(&self, v_eps: f64) -> f64 {
        self.rim
            .abs()
            .max(self.ground.dot(self.forward).abs())
            .max(v_eps)
    }

    /// The slip σ = s / V of (K2): x = −κ (the bounded slip ratio, negated), y = tan α.
    pub fn slip_ratios(&self, v_eps: f64) -> DVec2 {
        self.slip() / self.reference_speed(v_eps)
    }
}

/// How a contact's gain follows from its motion at the start of a step.
pub trait FrictionLaw: Send + Sync + std::fmt::Debug {
    /// The law of a contact moving as `motion` over the next step (K5).
    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb;
}

/// (D4) with the rest stiffness of (H3b): the gain is k_f while the contact slides and rises to
/// k_rest as it comes to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TanhLaw {
    /// k_f of (D4) [s/m].
    pub k_f: f64,
    /// k_rest of (H3b) [s/m].
    pub k_rest: f64,
}

impl TanhLaw {
    /// (H3b): the gain of a contact whose ground speed is `speed` [m/s]:
    /// `k_f + (k_rest − k_f) (1 − u / v_st)²` below v_st, exactly `k_f` from v_st on, so that a
    /// sliding contact keeps the law of (D4). (An exponential blend, tried first, left 3.7 k_f
    /// at 3.6 cm/s with the default k_rest / k_f = 100.)
    pub fn gain(&self, speed: f64) -> f64 {
        let share = (1.0 - speed / REST_SPEED).max(0.0);
        self.k_f + (self.k_rest - self.k_f) * share * share
    }
}

impl FrictionLaw for TanhLaw {
    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb {
        SmoothCoulomb {
            capacity: motion.capacity,
            k: self.gain(motion.ground.length()),
        }
    }
}

/// The slip law (K1)–(K4): F = −μN tanh((C/μ)|σ|) σ̂ with σ = s / V, as (D4) with the gain
/// k = min(C / (μ V), k_rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipLaw {
    /// Slip stiffness C: force per unit load per unit slip (K3) [1/rad].
    pub stiffness: f64,
    /// Floor v_eps of the reference speed (K1) [m/s].
    pub v_eps: f64,
    /// Cap k_rest on the gain (K4) [s/m].
    pub k_rest: f64,
}

impl FrictionLaw for SlipLaw {
    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb {
        let v = motion.reference_speed(self.v_eps);
        // μ = 0 gives C / 0 = ∞ and the cap: a contact of no capacity, whatever its gain.
        SmoothCoulomb {
            capacity: motion.capacity,
            k: (self.stiffness / (motion.mu * v)).min(self.k_rest),
        }
    }
}

/// A placed caster's law under either wheel law: (D4) with (H3b), so that its rolling
/// resistance (H4) is the same whatever `terrain.law` says.
pub fn caster(terrain: &TerrainConfig) -> TanhLaw {
    TanhLaw {
        k_f: terrain.k_f,
        k_rest: terrain.k_rest,
    }
}

/// The wheel law a terrain names (`terrain.law`).
pub fn of(terrain: &TerrainConfig) -> Box<dyn FrictionLaw> {
    match terrain.law {
        FrictionLawKind::Tanh => Box::new(TanhLaw {
            k_f: terrain.k_f,
            k_rest: terrain.k_rest,
        }),
        FrictionLawKind::Slip => Box::new(SlipLaw {
            stiffness: terrain.slip_stiffness,
            v_eps: terrain.v_eps,
            k_rest: terrain.k_rest,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_at_rest_is_stiff_and_a_sliding_one_keeps_k_f() {
        let law = TanhLaw {
            k_f: 100.0,
            k_rest: 1e4,
        };
        assert_eq!(law.gain(0.0), 1e4);
        for speed in [0.01, 0.0101, 0.036, 0.046, 1.0] {
            assert_eq!(law.gain(speed), 100.0, "{speed} m/s");
        }
        let half = law.gain(0.005);
        assert!((half - (100.0 + 9900.0 * 0.25)).abs() < 1e-9, "{half}");
        // Monotone between.
        let k: Vec<f64> = (0..=10).map(|i| law.gain(0.001 * f64::from(i))).collect();
        assert!(k.windows(2).all(|w| w[1] <= w[0]), "{k:?}");
    }

    #[test]
    fn the_force_is_the_gradient_of_the_dissipation() {
        let law = SmoothCoulomb {
            capacity: 3.0,
            k: 40.0,
        };
        for s in [
            DVec2::new(0.01, -0.02),
            DVec2::new(1e-6, 0.0),
            DVec2::new(-0.3, 0.5),
        ] {
            let h = 1e-7;
            let numeric = DVec2::new(
                (law.dissipation(s + DVec2::X * h) - law.dissipation(s - DVec2::X * h)) / (2.0 * h),
                (law.dissipation(s + DVec2::Y * h) - law.dissipation(s - DVec2::Y * h)) / (2.0 * h),
            );
            let (force, _) = law.force(s);
            assert!(
                (force - numeric).length() < 1e-6 * (1.0 + force.length()),
                "{s}"
            );
        }
    }
}
