//! Reference trajectories: pose and the velocity feed-forward a tracking law needs (docs/model.md A.5).

use crate::math;
use std::f64::consts::FRAC_PI_2;

use crate::scenario::ReferenceConfig;

/// The reference at one instant: pose and its body-frame velocity profile.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample {
    /// Reference pose [x_r, y_r, φ_r]; φ_r is continuous (never wrapped).
    pub pose: [f64; 3],
    /// Reference speed v_r [m/s] (A21).
    pub v: f64,
    /// Reference yaw rate ω_r [rad/s] (A21).
    pub omega: f64,
    /// dv_r/dt [m/s²] (A22).
    pub v_dot: f64,
    /// dω_r/dt [rad/s²] (A22).
    pub omega_dot: f64,
}

impl ReferenceSample {
    /// World-frame reference velocity [ẋ_r, ẏ_r].
    pub fn world_velocity(&self) -> [f64; 2] {
        let (s, c) = math::sin_cos(self.pose[2]);
        [self.v * c, self.v * s]
    }
}

/// A reference trajectory, evaluated in closed form at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    config: ReferenceConfig,
}

impl Reference {
    /// A reference for a scenario's `[reference]` section.
    pub fn new(config: &ReferenceConfig) -> Self {
        Self {
            config: config.clone(),
        }
    }

    /// The reference at time `t` [s].
    pub fn sample(&self, t: f64) -> ReferenceSample {
        match &self.config {
            ReferenceConfig::Ellipse(e) => {
                ellipse(e.center, e.semi_axes[0], e.semi_axes[1], e.rate, t)
            }
            ReferenceConfig::Circle(c) => {
                let angle = c.rate * t + 0.5 * c.ramp * t * t;
                let rate = c.rate + c.ramp * t;
                let (s, co) = math::sin_cos(angle);
                ReferenceSample {
                    pose: [
                        c.center[0] + c.radius * co,
                        c.center[1] + c.radius * s,
                        angle + FRAC_PI_2,
                    ],
                    v: c.radius * rate,
                    omega: rate,
                    v_dot: c.radius * c.ramp,
                    omega_dot: c.ramp,
                }
            }
            ReferenceConfig::Line(l) => {
                let (s, c) = math::sin_cos(l.heading);
                ReferenceSample {
                    pose: [
                        l.start[0] + l.speed * t * c,
                        l.start[1] + l.speed * t * s,
                        l.heading,
                    ],
                    v: l.speed,
                    ..Default::default()
                }
            }
            ReferenceConfig::Figure8(f) => figure8(f.center, f.size[0], f.size[1], f.rate, t),
            ReferenceConfig::Point(p) => ReferenceSample {
                pose: p.pose,
                ..Default::default()
            },
        }
    }
}

/// Ellipse x = cx + A cos(ωt), y = cy + B sin(ωt), counter-clockwise for ω > 0.
/// With A = 10, B = 6, ω = 1 this is exactly (A20)–(A22).
fn ellipse(center: [f64; 2], a: f64, b: f64, rate: f64, t: f64) -> ReferenceSample {
    let u = rate * t;
    let (s, c) = math::sin_cos(u);
    // Continuous heading (A20): the tangent's angle from the polar direction u + π/2 is
    // atan2((A − B) sin u cos u, A sin²u + B cos²u), whose second argument is always positive.
    let heading = u + FRAC_PI_2 + math::atan2((a - b) * s * c, a * s * s + b * c * c);
    let q = a * a * s * s + b * b * c * c; // |dp/du|²
    let v = rate * q.sqrt(); // (A21)
    let omega = a * b * rate.powi(3) / (v * v); // (A21): ω_r = A B ω³ / v_r²
    let v_dot = rate.powi(3) * (a * a - b * b) * s * c / v; // (A22)
    ReferenceSample {
        pose: [center[0] + a * c, center[1] + b * s, heading],
        v,
        omega,
        v_dot,
        omega_dot: -2.0 * omega * v_dot / v, // (A22)
    }
}

/// Lemniscate of Gerono x = cx + A sin u, y = cy + B sin u cos u, u = ωt. Its speed never vanishes,
/// and its heading turns by more than π on each lobe, so the heading is taken from two charts that
/// agree where they meet (u = π/2 + kπ), which keeps it continuous.
fn figure8(center: [f64; 2], a: f64, b: f64, rate: f64, t: f64) -> ReferenceSample {
    let u = rate * t;
    let (s, c) = math::sin_cos(u);
    let (s2, c2) = math::sin_cos(2.0 * u);
    // Derivatives with respect to t up to third order.
    let (w, w2, w3) = (rate, rate * rate, rate.powi(3));
    let d1 = [a * w * c, b * w * c2];
    let d2 = [-a * w2 * s, -2.0 * b * w2 * s2];
    let d3 = [-a * w3 * c, -4.0 * b * w3 * c2];
    let heading = if c >= 0.0 {
        math::atan2(d1[1], d1[0])
    } else {
        math::atan2(-d1[1], -d1[0]) - std::f64::consts::PI
    };
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let v2 = d1[0] * d1[0] + d1[1] * d1[1];
    let v = v2.sqrt();
    let v_dot = (d1[0] * d2[0] + d1[1] * d2[1]) / v;
    let omega = cross / v2;
    let cross_dot = d1[0] * d3[1] - d1[1] * d3[0];
    ReferenceSample {
        pose: [center[0] + a * s, center[1] + b * s * c, heading],
        v,
        omega,
        v_dot,
        omega_dot: cross_dot / v2 - 2.0 * omega * v_dot / v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{EllipseConfig, Figure8Config};
    use std::f64::consts::PI;

    fn seed_ellipse() -> Reference {
        Reference::new(&ReferenceConfig::Ellipse(EllipseConfig::default()))
    }

    #[test]
    fn seed_ellipse_matches_a20_a21() {
        let r = seed_ellipse().sample(0.0);
        assert_eq!(r.pose[0], 10.0);
        assert!(r.pose[1].abs() < 1e-15);
        assert!((r.pose[2] - PI / 2.0).abs() < 1e-15, "φ_r(0) = π/2");
        for t in [0.3, 1.0, 2.5, 4.0] {
            let r = seed_ellipse().sample(t);
            let v = (100.0 * t.sin().powi(2) + 36.0 * t.cos().powi(2)).sqrt();
            assert!((r.v - v).abs() < 1e-12);
            assert!((r.omega - 60.0 / (v * v)).abs() < 1e-12);
            assert!((r.v_dot - 64.0 * t.sin() * t.cos() / v).abs() < 1e-12);
        }
    }

    #[test]
    fn seed_heading_is_continuous_across_pi() {
        let reference = seed_ellipse();
        let dt = 1e-4;
        let mut t = PI - 0.05;
        let mut last = reference.sample(t).pose[2];
        while t < PI + 0.05 {
            t += dt;
            let now = reference.sample(t).pose[2];
            // |Δφ| ≤ ω_max dt with ω_max = 1.667 rad/s: no 2π jump.
            assert!(
                (now - last).abs() < 2.0 * dt,
                "jump of {} at t = {t}",
                now - last
            );
            last = now;
        }
        // After half a lap the heading has advanced by exactly π.
        assert!((reference.sample(PI).pose[2] - 1.5 * PI).abs() < 1e-12);
    }

    /// Checks v, ω, v̇, ω̇ against finite differences of the pose: a test of every closed form.
    fn check_derivatives(reference: &Reference, t_end: f64) {
        let h = 1e-5;
        let mut t = 0.05;
        while t < t_end {
            let (a, r, b) = (
                reference.sample(t - h),
                reference.sample(t),
                reference.sample(t + h),
            );
            let speed = ((b.pose[0] - a.pose[0]).hypot(b.pose[1] - a.pose[1])) / (2.0 * h);
            assert!((speed - r.v).abs() < 1e-5 * r.v.max(1.0), "v at t = {t}");
            let yaw = (b.pose[2] - a.pose[2]) / (2.0 * h);
            assert!(
                (yaw - r.omega).abs() < 1e-4,
                "ω at t = {t}: {yaw} vs {}",
                r.omega
            );
            assert!(
                ((b.v - a.v) / (2.0 * h) - r.v_dot).abs() < 1e-4,
                "v̇ at t = {t}"
            );
            assert!(
                ((b.omega - a.omega) / (2.0 * h) - r.omega_dot).abs() < 1e-3,
                "ω̇ at t = {t}"
            );
            t += 0.0731;
        }
    }

    #[test]
    fn ellipse_derivatives_agree_with_finite_differences() {
        check_derivatives(&seed_ellipse(), 2.0 * PI);
    }

    #[test]
    fn ramped_circle_is_consistent() {
        let reference = Reference::new(&ReferenceConfig::Circle(crate::scenario::CircleConfig {
            radius: 5.0,
            rate: 0.2,
            ramp: 0.05,
            center: [1.0, -1.0],
        }));
        check_derivatives(&reference, 8.0);
        let r = reference.sample(4.0);
        assert!((r.v - 5.0 * 0.4).abs() < 1e-12 && (r.omega - 0.4).abs() < 1e-12);
    }

    #[test]
    fn figure8_is_continuous_and_consistent() {
        let reference = Reference::new(&ReferenceConfig::Figure8(Figure8Config {
            rate: 1.0,
            ..Default::default()
        }));
        check_derivatives(&reference, 2.0 * PI);
        // The heading returns to its start after a full period (total turning is zero).
        let start = reference.sample(0.0).pose[2];
        assert!((reference.sample(2.0 * PI).pose[2] - start).abs() < 1e-9);
    }
}
