//! Implicit per-wheel friction: one backward-Euler velocity step posed as a convex minimisation
//! and solved by damped Newton ((D3), (D9)–(D11) of docs/model.md), with the wheels' rolling
//! resistance (H3) as one more convex term on the spins. Each contact's law is a
//! [`ContactLaw`]: the solve needs its dissipation, force and stiffness, nothing more
//! ([`super::law`] has the laws).
//!
//! Unknowns u = [v_com,x, v_com,y, ω, w_0, w_1]: the chassis velocity (world frame) and the free
//! wheel spin rates. A locked or prescribed spin is a constant, not an unknown.

// Dense 5×5 linear algebra reads best with explicit row and column indices.
#![allow(clippy::needless_range_loop)]

use crate::math;
use glam::{DMat2, DVec2};

/// Spin states: diff-drive has one per wheel, skid-steer one per side.
pub const SPINS: usize = 2;
/// Most wheel contacts a robot has.
pub const MAX_CONTACTS: usize = 4;
const N: usize = 3 + SPINS;
/// Newton stops when no contact's slip changes by more than this [m/s] (D10).
const SLIP_TOLERANCE: f64 = 1e-9;
/// Newton iteration cap (D10).
const MAX_ITERATIONS: usize = 30;
/// Spin rate that regularises the rolling-resistance torque, tanh(w / 0.05) [rad/s] (H3).
pub const ROLLING_SPIN: f64 = 0.05;

/// A contact's friction over one step, as a function of its slip velocity s alone: convex
/// dissipation, so that the step is the convex problem (D9).
pub trait ContactLaw: Copy {
    /// The dissipation potential D(s) [W], convex, whose gradient is the force's magnitude
    /// and direction: the force on the chassis is −∇D.
    fn dissipation(&self, s: DVec2) -> f64;
    /// ∇D(s) [N] and its Jacobian ∂²D/∂s² [N s/m], symmetric and positive definite.
    fn force(&self, s: DVec2) -> (DVec2, DMat2);
}

/// One wheel-ground contact at the start of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<L> {
    /// Contact point relative to the centre of mass, world frame, r_i of (D9) [m].
    pub offset: DVec2,
    /// Rolling direction ê_x, world frame (unit).
    pub forward: DVec2,
    /// Wheel radius [m].
    pub radius: f64,
    /// Index of the spin state that turns this wheel (a caster has radius 0 and no spin).
    pub spin: usize,
    /// Its law over the step.
    pub law: L,
}

/// The data of one friction step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionStep<'a, L> {
    /// Chassis mass [kg].
    pub mass: f64,
    /// Chassis yaw inertia about the centre of mass [kg m²].
    pub inertia: f64,
    /// Spin inertia of each spin state [kg m²].
    pub spin_inertia: [f64; SPINS],
    /// Which spin states are unknowns (false: locked or prescribed).
    pub free: [bool; SPINS],
    /// Rolling-resistance torque of each spin state at speed, C_rr Σ N_i r [N m] (H3).
    pub rolling: [f64; SPINS],
    /// Step [s].
    pub dt: f64,
    /// The contacts (at most [`MAX_CONTACTS`]).
    pub contacts: &'a [Contact<L>],
}

/// Result of a friction step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionSolution {
    /// u⁺ = [v_com (2), ω, w_0, w_1].
    pub velocity: [f64; N],
    /// Friction impulse on the chassis at each contact, P_i of (D11) [N s].
    pub impulses: [DVec2; MAX_CONTACTS],
    /// Slip velocity s_i⁺ at each contact [m/s].
    pub slips: [DVec2; MAX_CONTACTS],
    /// Rolling-resistance impulse on each spin state, −dt C_rr N r tanh(w⁺/0.05) [N m s] (H3).
    pub rolling_impulses: [f64; SPINS],
    /// Newton iterations used.
    pub iterations: usize,
    /// Newton met its tolerance (D10); false if it hit the iteration cap or a singular step.
    pub converged: bool,
}

impl<L: ContactLaw> FrictionStep<'_, L> {
    fn mass_diagonal(&self) -> [f64; N] {
        [
            self.mass,
            self.mass,
            self.inertia,
            self.spin_inertia[0],
            self.spin_inertia[1],
        ]
    }

    /// s_i(u) of (D9), linear in u.
    fn slip(&self, c: &Contact<L>, u: &[f64; N]) -> DVec2 {
        DVec2::new(u[0], u[1]) + u[2] * c.offset.perp() - c.radius * u[3 + c.spin] * c.forward
    }

    /// s_i(Δu): how a change of u changes the slip.
    fn slip_change(&self, c: &Contact<L>, du: &[f64; N]) -> DVec2 {
        let spin = if self.free[c.spin] {
            du[3 + c.spin]
        } else {
            0.0
        };
        DVec2::new(du[0], du[1]) + du[2] * c.offset.perp() - c.radius * spin * c.forward
    }

    /// The objective of (D9).
    fn objective(&self, u: &[f64; N], u_star: &[f64; N]) -> f64 {
        let m = self.mass_diagonal();
        let kinetic: f64 = (0..N)
            .map(|k| 0.5 * m[k] * (u[k] - u_star[k]).powi(2))
            .sum();
        let dissipation: f64 = self
            .contacts
            .iter()
            .map(|c| c.law.dissipation(self.slip(c, u)))
            .sum::<f64>()
            + (0..SPINS)
                .filter(|&j| self.free[j])
                .map(|j| self.rolling[j] * ROLLING_SPIN * log_cosh(u[3 + j] / ROLLING_SPIN))
                .sum::<f64>();
        kinetic + self.dt * dissipation
    }

    /// Solves (D9)–(D10) for the prediction `u_star` (free spins already carry their torque
    /// impulse; fixed spins hold their constant), starting Newton at `guess` (the velocities
    /// of the last step are a good one), and returns u⁺ with the impulses of (D11).
    pub fn solve(&self, u_star: [f64; N], guess: [f64; N]) -> FrictionSolution {
        debug_assert!(self.contacts.len() <= MAX_CONTACTS);
        let m = self.mass_diagonal();
        let mut u = guess;
        for j in 0..SPINS {
            if !self.free[j] {
                u[3 + j] = u_star[3 + j];
            }
        }
        let mut value = self.objective(&u, &u_star);
        let mut iterations = 0;
        let mut converged = false;
        let mut previous_step = [0.0; N];
        while iterations < MAX_ITERATIONS {
            iterations += 1;
            let (grad, hess) = self.gradient_and_hessian(&u, &u_star, &m);
            let Some(step) = cholesky_solve(hess, grad.map(|g| -g)) else {
                break;
            };
            // Backtracking (Armijo) on the objective keeps the damped Newton step a descent step.
            let slope: f64 = (0..N).map(|k| grad[k] * step[k]).sum();
            let mut t = 1.0;
            let (mut next, mut next_value) = (u, value);
            while t > 1e-12 {
                next = std::array::from_fn(|k| u[k] + t * step[k]);
                next_value = self.objective(&next, &u_star);
                if next_value <= value + 1e-4 * t * slope {
                    break;
                }
                t *= 0.5;
            }
            // A step that reverses the last one is Newton zigzagging across a sharp bend of the
            // law (a contact near rest with a stiff k): along the line the objective is convex,
            // so shorter steps are tried while they lower it.
            let reverses: f64 = (0..N).map(|k| step[k] * previous_step[k]).sum();
            if reverses < 0.0 {
                while t > 1e-12 {
                    let shorter: [f64; N] = std::array::from_fn(|k| u[k] + 0.5 * t * step[k]);
                    let shorter_value = self.objective(&shorter, &u_star);
                    if shorter_value >= next_value {
                        break;
                    }
                    (next, next_value, t) = (shorter, shorter_value, 0.5 * t);
                }
            }
            previous_step = step;
            let moved: [f64; N] = std::array::from_fn(|k| next[k] - u[k]);
            (u, value) = (next, next_value);
            let largest = self
                .contacts
                .iter()
                .map(|c| self.slip_change(c, &moved).length())
                .fold(0.0, f64::max);
            if largest < SLIP_TOLERANCE {
                converged = true;
                break;
            }
        }
        let mut impulses = [DVec2::ZERO; MAX_CONTACTS];
        let mut slips = [DVec2::ZERO; MAX_CONTACTS];
        for (i, c) in self.contacts.iter().enumerate() {
            let s = self.slip(c, &u);
            slips[i] = s;
            impulses[i] = -self.dt * c.law.force(s).0; // (D11)
        }
        let rolling_impulses = std::array::from_fn(|j| {
            if self.free[j] {
                -self.dt * self.rolling[j] * math::tanh(u[3 + j] / ROLLING_SPIN) // (H3)
            } else {
                0.0
            }
        });
        FrictionSolution {
            velocity: u,
            impulses,
            slips,
            rolling_impulses,
            iterations,
            converged,
        }
    }

    /// Gradient and Hessian of the objective (D10); fixed spins get an identity row and a zero
    /// gradient, so that Newton leaves them where they are.
    fn gradient_and_hessian(
        &self,
        u: &[f64; N],
        u_star: &[f64; N],
        m: &[f64; N],
    ) -> ([f64; N], [[f64; N]; N]) {
        let mut grad: [f64; N] = std::array::from_fn(|k| m[k] * (u[k] - u_star[k]));
        let mut hess = [[0.0; N]; N];
        for (k, row) in hess.iter_mut().enumerate() {
            row[k] = m[k];
        }
        for c in self.contacts {
            let (force, weight) = c.law.force(self.slip(c, u));
            let cols = self.jacobian_columns(c);
            let weighted = cols.map(|col| self.dt * weight.mul_vec2(col));
            for a in 0..N {
                if cols[a] == DVec2::ZERO {
                    continue;
                }
                grad[a] += self.dt * cols[a].dot(force);
                for b in a..N {
                    hess[a][b] += cols[a].dot(weighted[b]);
                }
            }
        }
        for a in 0..N {
            for b in 0..a {
                hess[a][b] = hess[b][a];
            }
        }
        for j in 0..SPINS {
            if self.free[j] {
                // (H3): d/dw of dt R w0 ln cosh(w / w0) is dt R tanh(w / w0).
                let tanh = math::tanh(u[3 + j] / ROLLING_SPIN);
                grad[3 + j] += self.dt * self.rolling[j] * tanh;
                hess[3 + j][3 + j] +=
                    self.dt * self.rolling[j] * (1.0 - tanh * tanh) / ROLLING_SPIN;
            } else {
                let k = 3 + j;
                grad[k] = 0.0;
                for other in 0..N {
                    hess[k][other] = 0.0;
                    hess[other][k] = 0.0;
                }
                hess[k][k] = 1.0;
            }
        }
        (grad, hess)
    }

    /// Column k of G_i = ∂s_i/∂u_k, as a vector.
    fn jacobian_columns(&self, c: &Contact<L>) -> [DVec2; N] {
        let mut cols = [DVec2::ZERO; N];
        cols[0] = DVec2::X;
        cols[1] = DVec2::Y;
        cols[2] = c.offset.perp();
        if self.free[c.spin] && c.radius > 0.0 {
            cols[3 + c.spin] = -c.radius * c.forward;
        }
        cols
    }
}

/// ln cosh(x), without overflow for large |x|.
pub(super) fn log_cosh(x: f64) -> f64 {
    let a = x.abs();
    if a > 20.0 {
        // ln(1 + e^{-2a}) < 5e-18 here: below the round-off of a.
        return a - std::f64::consts::LN_2;
    }
    a + math::ln_1p(math::exp(-2.0 * a)) - std::f64::consts::LN_2
}

/// Solves H x = b for a symmetric positive-definite H; `None` if H is not positive definite.
fn cholesky_solve(h: [[f64; N]; N], b: [f64; N]) -> Option<[f64; N]> {
    let mut l = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let sum: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = h[i][i] - sum;
                if d <= 0.0 || !d.is_finite() {
                    return None;
                }
                l[i][j] = d.sqrt();
            } else {
                l[i][j] = (h[i][j] - sum) / l[j][j];
            }
        }
    }
    let mut y = [0.0; N];
    for i in 0..N {
        let sum: f64 = (0..i).map(|k| l[i][k] * y[k]).sum();
        y[i] = (b[i] - sum) / l[i][i];
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let sum: f64 = (i + 1..N).map(|k| l[k][i] * x[k]).sum();
        x[i] = (y[i] - sum) / l[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::super::law::SmoothCoulomb;
    use super::*;

    #[test]
    fn log_cosh_is_stable_and_exact() {
        assert!((log_cosh(0.5) - 0.5f64.cosh().ln()).abs() < 1e-15);
        assert!((log_cosh(-3.0) - 3.0f64.cosh().ln()).abs() < 1e-14);
        assert!((log_cosh(1e6) - (1e6 - std::f64::consts::LN_2)).abs() < 1e-6);
    }

    #[test]
    fn cholesky_solves_an_spd_system() {
        let mut h = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                h[i][j] = 1.0 / (1.0 + i as f64 + j as f64);
            }
            h[i][i] += 1.0;
        }
        let x_true = [1.0, -2.0, 0.5, 3.0, -1.0];
        let b: [f64; N] = std::array::from_fn(|i| (0..N).map(|j| h[i][j] * x_true[j]).sum());
        let x = cholesky_solve(h, b).unwrap();
        for i in 0..N {
            assert!((x[i] - x_true[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_sliding_block_with_locked_wheels_loses_mu_n_dt_per_step() {
        // One contact under the COM, spin locked, sliding fast: the impulse is the full μ N dt.
        let contacts = [Contact {
            offset: DVec2::ZERO,
            forward: DVec2::X,
            radius: 0.1,
            spin: 0,
            law: SmoothCoulomb {
                capacity: 9.81,
                k: 100.0,
            },
        }];
        let step = FrictionStep {
            mass: 1.0,
            inertia: 1.0,
            spin_inertia: [1e-3, 1e-3],
            free: [false, false],
            rolling: [0.0; SPINS],
            dt: 1e-3,
            contacts: &contacts,
        };
        let out = step.solve([5.0, 0.0, 0.0, 0.0, 0.0], [5.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((out.velocity[0] - (5.0 - 9.81e-3)).abs() < 1e-9);
        assert!((out.impulses[0].x + 9.81e-3).abs() < 1e-9);
        assert_eq!(out.velocity[3], 0.0, "a locked spin stays put");
        assert!(out.converged);
    }

    #[test]
    fn a_solve_that_cannot_step_says_it_did_not_converge() {
        // A massless chassis with no contact on its rows: the Hessian is singular.
        let step = FrictionStep {
            mass: 0.0,
            inertia: 0.0,
            spin_inertia: [1e-3, 1e-3],
            free: [true, true],
            rolling: [0.0; SPINS],
            dt: 1e-3,
            contacts: &[] as &[Contact<SmoothCoulomb>],
        };
        let out = step.solve([1.0, 0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(!out.converged);
    }
}
