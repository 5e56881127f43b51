//! The Dixon transformation of the regulation error and the group operation of the auxiliary
//! system (docs/model.md B.4–B.5).

use crate::math;

/// a*ᵀ J b* with J = [[0, −1], [1, 0]] (B14): a2 b1 − a1 b2.
pub(super) fn cross_j(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[1] * b[0] - a[0] * b[1]
}

/// x = P(q̃, θ) q̃ (B12): x1 = θ̃, x2 = x̃ cos θ + ỹ sin θ, x3 = −x1 x2 + 2(x̃ sin θ − ỹ cos θ).
pub(super) fn transform(q_tilde: [f64; 3], theta: f64) -> [f64; 3] {
    let [xt, yt, tht] = q_tilde;
    let (s, c) = math::sin_cos(theta);
    let x1 = tht;
    let x2 = xt * c + yt * s;
    let s_ = xt * s - yt * c;
    [x1, x2, -x1 * x2 + 2.0 * s_]
}

#[cfg(test)]
mod tests {
    //! The inverse and the group law are not needed to run the controller; they check it.
    use super::*;

    /// The inverse of (B12), given the robot heading θ (B13).
    pub fn inverse(x: [f64; 3], theta: f64) -> [f64; 3] {
        let [x1, x2, x3] = x;
        let (s, c) = theta.sin_cos();
        let s_ = (x3 + x1 * x2) / 2.0;
        [x2 * c + s_ * s, x2 * s - s_ * c, x1]
    }

    /// The group operation a ∘ b (B18).
    pub fn compose(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[0] + b[0],
            a[1] + b[1],
            a[2] + b[2] + cross_j([a[0], a[1]], [b[0], b[1]]),
        ]
    }

    /// The group inverse a⁻¹ = −a (B18).
    pub fn group_inverse(a: [f64; 3]) -> [f64; 3] {
        a.map(|v| -v)
    }

    const SAMPLES: [[f64; 3]; 4] = [
        [0.0, 1.0, 0.0],
        [0.3, -2.0, 1.1],
        [-4.0, 0.5, -7.0],
        [1e-3, 2e-3, 12.0],
    ];

    fn assert_close(a: [f64; 3], b: [f64; 3]) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn dixon_transform_round_trips() {
        for q in SAMPLES {
            for theta in [0.0, 0.4, -2.0, 7.5] {
                assert_close(inverse(transform(q, theta), theta), q);
                assert_close(transform(inverse(q, theta), theta), q);
            }
        }
    }

    #[test]
    fn transform_of_the_seed_start() {
        // q̃ = (0, 1, 0) at θ = 0: x2 = 0, s_ = −1, x3 = −2.
        assert_close(transform([0.0, 1.0, 0.0], 0.0), [0.0, 0.0, -2.0]);
    }

    #[test]
    fn group_has_identity_and_inverse() {
        let zero = [0.0; 3];
        for a in SAMPLES {
            assert_close(compose(a, zero), a);
            assert_close(compose(zero, a), a);
            assert_close(compose(a, group_inverse(a)), zero);
            assert_close(compose(group_inverse(a), a), zero);
        }
        // Associativity, which makes it a group.
        let (a, b, c) = (SAMPLES[1], SAMPLES[2], SAMPLES[3]);
        assert_close(compose(compose(a, b), c), compose(a, compose(b, c)));
    }
}
