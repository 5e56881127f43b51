//! The motors between a torque command and the wheels: the quasi-static DC-motor envelope (H1)
//! and an optional electrical lag (H2), one per spin state.

use super::friction::SPINS;
use super::layout::Layout;
use crate::math;

/// A wheel within this fraction of its free speed counts as running at it (drawn red).
const AT_FREE_SPEED: f64 = 0.98;

/// What the motors give over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Torque each spin receives [N m].
    pub applied: [f64; SPINS],
    /// The lag state τ_applied of (H2) after the step.
    lag_state: [f64; SPINS],
    /// The envelope (H1) cut some command: the motors are saturated.
    pub limited: bool,
}

/// The motors of one robot, with the torque they apply now.
#[derive(Debug, Clone, PartialEq)]
pub struct Motors {
    tau_stall: f64,
    free_speed: f64,
    /// 1 − exp(−dt / T_e): the share of the gap to the limited command closed per step (H2).
    lag_gain: f64,
    /// I_w / dt of each spin: the torque that changes a spin by 1 rad/s in one step.
    step_inertia: [f64; SPINS],
    /// The electrical torque τ_applied of (H2), before the free-speed guard.
    torque: [f64; SPINS],
}

impl Motors {
    /// The motors of `layout` at a step of `dt`, carrying no torque.
    pub fn new(layout: &Layout, dt: f64) -> Self {
        let lag = layout.drive.motor_lag;
        Self {
            tau_stall: layout.drive.tau_stall,
            free_speed: layout.drive.free_speed,
            lag_gain: if lag > 0.0 {
                -math::exp_m1(-dt / lag)
            } else {
                1.0
            },
            step_inertia: layout.spin_inertia.map(|i| i / dt),
            torque: [0.0; SPINS],
        }
    }

    /// (H1): the most torque a motor gives at spin `w` in the direction of `tau`.
    fn envelope(&self, tau: f64, w: f64) -> f64 {
        let motoring = tau * w > 0.0;
        let limit = if motoring {
            self.tau_stall * (1.0 - w.abs() / self.free_speed).max(0.0)
        } else {
            self.tau_stall
        };
        tau.clamp(-limit, limit)
    }

    /// Applies `command` for one step at `spins`: (H1), then (H2), then a guard that keeps one
    /// explicit step from carrying a spin past its free speed under its own torque.
    pub fn apply(&mut self, command: [f64; SPINS], spins: [f64; SPINS]) -> Drive {
        let mut drive = Drive {
            applied: [0.0; SPINS],
            lag_state: self.torque,
            limited: false,
        };
        for j in 0..SPINS {
            let limited = self.envelope(command[j], spins[j]);
            let state = &mut drive.lag_state[j];
            *state += self.lag_gain * (limited - *state);
            // The spin may reach the free speed in the torque's direction, from any start: at
            // rest, and when reversing (w opposes the torque), there is more room, not none.
            let w = spins[j];
            let headroom = (self.free_speed - state.signum() * w).max(0.0) * self.step_inertia[j];
            drive.applied[j] = state.clamp(-headroom, headroom);
            let at_limit = command[j].abs() >= self.tau_stall * (1.0 - 1e-12);
            drive.limited |= at_limit || limited != command[j] || drive.applied[j] != *state;
        }
        self.torque = drive.lag_state;
        drive
    }

    /// True if a spin of `w` runs at the motor's free speed.
    pub fn at_free_speed(&self, w: f64) -> bool {
        w.abs() >= AT_FREE_SPEED * self.free_speed
    }
}
