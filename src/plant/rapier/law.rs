//! The wheel-ground friction laws of the rapier plant (docs/model.md D and K).
//!
//! Within one step every contact obeys a regularised Coulomb law μN tanh(k|s|) ŝ with its own
//! gain k, frozen over the step (K5), so that the step stays the convex problem (D9) that
//! [`super::friction`] solves. A [`FrictionLaw`] says how that gain follows from the contact's
//! motion at the start of the step:
//! - [`TanhLaw`]: k_f while the contact slides, blending to k_rest at rest ((D4), (H3b));
//! - [`SlipLaw`]: k = min(C / (μ V), k_rest), which turns the law into one of slip ratio and slip
//!   angle with the slip stiffness C ((K1)–(K4));
//! - [`PeakLaw`]: the slip law under a capacity μ_c N that falls past the surface's peak, read
//!   from the contact's slip at the step's start ((N4), (N5)).

use crate::math;
use glam::{DMat2, DVec2};

use super::friction::{ContactLaw, log_cosh};
use crate::scenario::{FrictionLawKind, Surface, TerrainConfig};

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
    /// Friction coefficient μ_i under the contact (its surface's μ_peak, (N1)).
    pub mu: f64,
    /// The surface under the contact, scaled by the wheel's factor (N1).
    pub surface: Surface,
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
    /// A copy of the law, for a copy of the plant.
    fn boxed_clone(&self) -> Box<dyn FrictionLaw>;
}

impl Clone for Box<dyn FrictionLaw> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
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
    fn boxed_clone(&self) -> Box<dyn FrictionLaw> {
        Box::new(*self)
    }

    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb {
        SmoothCoulomb {
            capacity: motion.capacity,
            k: self.gain(motion.ground.length()),
        }
    }
}

/// The slip law (K1)–(K4): F = −μN tanh((C/μ)|σ|) σ̂ with σ = s / V, as (D4) with the gain
/// k = min(C / (μ V), k_rest); the slip stiffness C is the contact's surface's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipLaw {
    /// Floor v_eps of the reference speed (K1) [m/s].
    pub v_eps: f64,
    /// Cap k_rest on the gain (K4) [s/m].
    pub k_rest: f64,
}

impl SlipLaw {
    /// (K4) with the capacity `capacity` of coefficient `mu`: the gain min(C / (μ V), k_rest).
    fn contact(&self, motion: &ContactMotion, capacity: f64, mu: f64) -> SmoothCoulomb {
        let v = motion.reference_speed(self.v_eps);
        // μ = 0 gives C / 0 = ∞ and the cap: a contact of no capacity, whatever its gain.
        SmoothCoulomb {
            capacity,
            k: (motion.surface.stiffness / (mu * v)).min(self.k_rest),
        }
    }
}

impl FrictionLaw for SlipLaw {
    fn boxed_clone(&self) -> Box<dyn FrictionLaw> {
        Box::new(*self)
    }

    /// A named surface brings its own C; a bare μ has `terrain.slip_stiffness` (N1).
    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb {
        self.contact(motion, motion.capacity, motion.mu)
    }
}

/// The peak law (N1)–(N5): the slip law with the capacity μ_c N, μ_c = M(σ_e) of the surface's
/// envelope at the contact's slip when the step starts, σ_e = |s| / max(V, v_static).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakLaw {
    /// The slip law it scales (K1)–(K4).
    pub slip: SlipLaw,
    /// Floor v_static of the speed in σ_e (N4) [m/s].
    pub v_static: f64,
}

impl PeakLaw {
    /// μ_c of (N5): the envelope at σ_e of (N4).
    pub fn capacity_coefficient(&self, motion: &ContactMotion) -> f64 {
        let speed = motion.reference_speed(self.slip.v_eps).max(self.v_static);
        motion.surface.envelope(motion.slip().length() / speed)
    }
}

impl FrictionLaw for PeakLaw {
    fn boxed_clone(&self) -> Box<dyn FrictionLaw> {
        Box::new(*self)
    }

    fn freeze(&self, motion: &ContactMotion) -> SmoothCoulomb {
        let mu_c = self.capacity_coefficient(motion);
        // Where there is no fall M = μ_peak exactly, and this is (K4) bit for bit (N-T8).
        let capacity = if mu_c == motion.mu {
            motion.capacity
        } else {
            motion.capacity * (mu_c / motion.mu)
        };
        self.slip.contact(motion, capacity, mu_c)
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
        FrictionLawKind::Slip => Box::new(slip_law(terrain)),
        FrictionLawKind::Peak => Box::new(PeakLaw {
            slip: slip_law(terrain),
            v_static: terrain.v_static,
        }),
    }
}

fn slip_law(terrain: &TerrainConfig) -> SlipLaw {
    SlipLaw {
        v_eps: terrain.v_eps,
        k_rest: terrain.k_rest,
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

    /// A contact on `surface` with load `load`, moving at `ground` with rim speed `rim`.
    fn motion(surface: Surface, load: f64, ground: DVec2, rim: f64) -> ContactMotion {
        ContactMotion {
            ground,
            forward: DVec2::X,
            rim,
            capacity: surface.mu_peak * load,
            mu: surface.mu_peak,
            surface,
        }
    }

    fn peak() -> PeakLaw {
        PeakLaw {
            slip: SlipLaw {
                v_eps: 1e-4,
                k_rest: 1e4,
            },
            v_static: 0.05,
        }
    }

    /// Deterministic states over slips from rolling to locked and spinning, and side slip.
    fn states() -> impl Iterator<Item = (DVec2, f64)> {
        (0..4000).map(|i| {
            let a = f64::from(i);
            let speed = 0.06 + 3.0 * (0.37 * a).sin().abs();
            let ground = speed * DVec2::from_angle(0.9 * (1.3 * a).sin());
            let rim = speed * 2.2 * (0.71 * a).cos();
            (ground, rim)
        })
    }

    #[test]
    fn without_a_fall_the_peak_law_freezes_to_the_slip_law_exactly() {
        // N-T1: μ_slide = μ_peak gives (K4) bit for bit.
        let flat = Surface {
            stiffness: 21.6,
            mu_peak: 0.8039,
            peak_slip: 0.1307,
            mu_slide: 0.8039,
        };
        let law = peak();
        for (ground, rim) in states() {
            let m = motion(flat, 122.6, ground, rim);
            assert_eq!(law.freeze(&m), law.slip.freeze(&m), "{ground} {rim}");
        }
    }

    #[test]
    fn the_peak_law_stays_inside_its_circle_dissipates_and_is_n3_when_steady() {
        // N-T1: |F| ≤ μ_c N ≤ μ_peak N, F·s ≤ 0, and with s⁺ = s the force is N μ(|σ|) of (N3).
        let law = peak();
        let load = 156.96;
        for (_, surface) in crate::scenario::SurfaceName::presets() {
            for (ground, rim) in states() {
                let m = motion(surface, load, ground, rim);
                let frozen = law.freeze(&m);
                assert!(frozen.capacity <= m.capacity * (1.0 + 1e-15));
                let s = m.slip();
                let (force, _) = frozen.force(s);
                assert!(force.length() <= frozen.capacity * (1.0 + 4e-16));
                // The force on the chassis is −∇D: it opposes the slip.
                assert!(-force.dot(s) <= 0.0);
                let speed = m.reference_speed(1e-4);
                if speed < law.v_static {
                    continue; // (N6): more grip there, tested below
                }
                let steady = load * surface.curve(s.length() / speed);
                assert!(
                    (force.length() - steady).abs() <= 1e-12 * steady.max(1e-300),
                    "{surface:?} at {s}: {} against {steady}",
                    force.length()
                );
            }
        }
    }

    #[test]
    fn below_v_static_a_contact_keeps_more_grip() {
        // (N6): a creeping contact reads the envelope at |s| / v_static < |σ|.
        let wet = crate::scenario::SurfaceName::WetAsphalt.preset().unwrap();
        let creeping = motion(wet, 100.0, DVec2::new(0.01, 0.0), 0.0);
        let mu_c = peak().capacity_coefficient(&creeping);
        assert!((mu_c - wet.envelope(0.2)).abs() < 1e-15, "{mu_c}");
        assert!(mu_c > wet.envelope(1.0));
    }
}
