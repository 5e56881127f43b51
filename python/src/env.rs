//! The Gymnasium environments' episode rules (docs/model.md J.3) in Rust: the observation from
//! what the sensors give, the reward from the telemetry's true errors, termination and
//! truncation. `Sim._env_step` applies them to one environment and `_Batch.env_step` to all N
//! of a vector environment in one call, so that an environment step costs about what the
//! plant's step does. `skidpad.gym.observe` is the same observation in NumPy, for reading.

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use skidpad::control::{Measurement, ReferenceSample};

use crate::engine::Runner;
use crate::sim::command_of;

/// Bounds of the observation's entries (`skidpad.gym.OBSERVATION_HIGH`): past ±1000 m, m/s or
/// rad/s (±10⁴ rad/s for the wheels) the run has diverged, and e_3 is wrapped.
pub const OBSERVATION_HIGH: [f32; 9] =
    [1e3, 1e3, std::f32::consts::PI, 1e3, 1e3, 1e3, 1e3, 1e4, 1e4];

/// The observation: the tracking errors of the *measured* pose in the robot's frame, and what
/// the sensors give; NaN (after a divergence) reads 0, and each entry is clipped to its bound.
pub fn observation(m: &Measurement, r: &ReferenceSample) -> [f32; 9] {
    let [x, y, theta] = m.pose;
    let (dx, dy) = (r.pose[0] - x, r.pose[1] - y);
    let (c, s) = (theta.cos(), theta.sin());
    let e3 = floored_remainder(
        r.pose[2] - theta + std::f64::consts::PI,
        2.0 * std::f64::consts::PI,
    ) - std::f64::consts::PI;
    let raw = [
        c * dx + s * dy,
        -s * dx + c * dy,
        e3,
        m.v,
        m.omega,
        r.v,
        r.omega,
        m.wheel_rates[0],
        m.wheel_rates[1],
    ];
    std::array::from_fn(|i| {
        let high = f64::from(OBSERVATION_HIGH[i]);
        let v = if raw[i].is_nan() { 0.0 } else { raw[i] };
        v.clamp(-high, high) as f32
    })
}

/// `a mod b` with the sign of `b`, as NumPy's `remainder`.
fn floored_remainder(a: f64, b: f64) -> f64 {
    let m = a % b;
    if m != 0.0 && (m < 0.0) != (b < 0.0) {
        m + b
    } else {
        m
    }
}

/// What one environment step gave.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// The observation at the next control sample.
    pub observation: [f32; 9],
    /// The reward of the period.
    pub reward: f64,
    /// The run diverged or lost the reference.
    pub terminated: bool,
    /// The run reached its duration.
    pub truncated: bool,
}

/// An environment's reward and termination constants.
#[pyclass(module = "skidpad._skidpad", name = "_EnvRules", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct Rules {
    /// robot.tau_max: the torque of a unit action [N m].
    tau_max: f64,
    /// e_pos beyond which an episode terminates [m].
    error_limit: f64,
    /// The weight of e_θ² against e_pos² [m²/rad²].
    theta_weight: f64,
    /// The weight of |a|².
    torque_cost: f64,
    /// The control period [s].
    dt: f64,
}

#[pymethods]
impl Rules {
    #[new]
    fn new(tau_max: f64, error_limit: f64, theta_weight: f64, torque_cost: f64, dt: f64) -> Self {
        Self {
            tau_max,
            error_limit,
            theta_weight,
            torque_cost,
            dt,
        }
    }
}

impl Rules {
    /// One control period of `runner` under the normalised action `action` (clipped to
    /// [−1, 1]²): the outcome, and the divergence that ended the run, if one did.
    pub fn step(&self, runner: &mut Runner, action: [f64; 2]) -> (Outcome, Option<String>) {
        let a = action.map(|u| u.clamp(-1.0, 1.0));
        let diverged = runner
            .step(Some([a[0] * self.tau_max, a[1] * self.tau_max]))
            .err()
            .map(|d| d.to_string());
        let (e_pos, e_theta) = runner
            .last_row()
            .map_or((f64::NAN, f64::NAN), |row| (row.e_pos, row.error[2]));
        let reward = -(e_pos * e_pos + self.theta_weight * (e_theta * e_theta)) * self.dt
            - self.torque_cost * (a[0] * a[0] + a[1] * a[1]) * self.dt;
        let terminated = diverged.is_some() || !e_pos.is_finite() || e_pos > self.error_limit;
        let outcome = Outcome {
            observation: observation(runner.sim().measurement(), &runner.sim().reference_now()),
            reward,
            terminated,
            truncated: runner.done() && !terminated,
        };
        (outcome, diverged)
    }
}

/// An action from Python: a float32 or float64 array of two, or any two numbers.
pub fn action_of(value: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    if let Ok(a) = value.extract::<PyReadonlyArray1<'_, f32>>()
        && let [u, v] = a.as_slice()?
    {
        return Ok([f64::from(*u), f64::from(*v)]);
    }
    if let Ok(a) = value.extract::<PyReadonlyArray1<'_, f64>>()
        && let [u, v] = a.as_slice()?
    {
        return Ok([*u, *v]);
    }
    command_of(value)
}

/// The observation as a float32 array of 9.
pub fn observation_array<'py>(py: Python<'py>, o: &[f32; 9]) -> Bound<'py, PyArray1<f32>> {
    PyArray1::from_slice(py, o)
}
