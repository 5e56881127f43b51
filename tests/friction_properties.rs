//! Property tests of the implicit friction step (D9)–(D11), with rolling resistance (H3) and the
//! stiff law at rest (H3b), over random slip states, loads and μ.

use glam::DVec2;
use proptest::prelude::*;
use skidpad::plant::rapier::law::SmoothCoulomb;
use skidpad::plant::rapier::{Contact, FrictionStep};

fn contact(
    offset: (f64, f64),
    heading: f64,
    spin: usize,
    capacity: f64,
    k: f64,
) -> Contact<SmoothCoulomb> {
    Contact {
        offset: DVec2::new(offset.0, offset.1),
        forward: DVec2::from_angle(heading),
        radius: 0.15,
        spin,
        law: SmoothCoulomb { capacity, k },
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        // A fixed seed keeps CI deterministic; change it to explore new inputs.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5151_0002),
        ..ProptestConfig::default()
    })]

    /// The solve converges, takes energy out of the prediction, and u⁺ satisfies the momentum
    /// balance M (u⁺ − u*) = Σ G_iᵀ P_i + rolling impulses, with the impulses of the law at s⁺,
    /// that makes it the minimiser of (D9).
    #[test]
    fn friction_is_bounded_dissipative_and_balanced(
        v in prop::array::uniform2(-20.0f64..20.0),
        omega in -20.0f64..20.0,
        spins in prop::array::uniform2(-300.0f64..300.0),
        heading in -3.2f64..3.2,
        mu in 0.05f64..1.5,
        load in 1.0f64..200.0,
        k_f in prop::sample::select(vec![10.0, 100.0, 1000.0, 10_000.0]),
        rolling in 0.0f64..0.5,
        locked in any::<bool>(),
    ) {
        let contacts = [
            contact((0.1, -0.15), heading, 0, mu * load, k_f),
            contact((0.1, 0.15), heading, 1, mu * load * 0.7, 10_000.0),
        ];
        let step = FrictionStep {
            mass: 32.0,
            inertia: 12.0,
            spin_inertia: [0.005, 0.005],
            free: [!locked, true],
            rolling: [rolling, rolling],
            dt: 1e-3,
            contacts: &contacts,
        };
        let u_star = [v[0], v[1], omega, if locked { 0.0 } else { spins[0] }, spins[1]];
        let out = step.solve(u_star, u_star);
        let mut momentum = [0.0; 5];
        for (i, c) in contacts.iter().enumerate() {
            let p = out.impulses[i];
            momentum[0] += p.x;
            momentum[1] += p.y;
            momentum[2] += c.offset.perp_dot(p);
            momentum[3 + c.spin] -= c.radius * c.forward.dot(p);
        }
        for j in 0..2 {
            // (H3): the rolling-resistance impulse opposes the spin and never exceeds C_rr N r dt.
            let p = out.rolling_impulses[j];
            prop_assert!(p.abs() <= rolling * step.dt * (1.0 + 1e-12));
            prop_assert!(p * out.velocity[3 + j] <= 0.0);
            momentum[3 + j] += p;
        }
        prop_assert!(out.converged, "Newton did not converge");
        let m = [32.0, 32.0, 12.0, 0.005, 0.005];
        // Friction and rolling resistance only take energy out: the kinetic energy after the
        // step is at most that of the prediction u* (with locked spins left out).
        let energy = |u: &[f64; 5]| -> f64 {
            (0..5)
                .filter(|&k| !(locked && k == 3))
                .map(|k| 0.5 * m[k] * u[k] * u[k])
                .sum()
        };
        prop_assert!(
            energy(&out.velocity) <= energy(&u_star) * (1.0 + 1e-12) + 1e-12,
            "energy {} after against {} before",
            energy(&out.velocity),
            energy(&u_star)
        );
        for k in 0..3 {
            let lhs = m[k] * (out.velocity[k] - u_star[k]);
            prop_assert!((lhs - momentum[k]).abs() < 1e-7, "row {}: {} vs {}", k, lhs, momentum[k]);
        }
        if locked {
            prop_assert_eq!(out.velocity[3], 0.0);
        } else {
            let lhs = m[3] * (out.velocity[3] - u_star[3]);
            prop_assert!((lhs - momentum[3]).abs() < 1e-7);
        }
    }
}
