//! The signals between a plant and a controller, in the room both share: the robot's true motion
//! ([`TrueState`], which its sensors sense), what a controller reads ([`Measurement`]) and what
//! it asks ([`Command`]).
//! `plant` and `control` both import these and never each other.

/// The robot's true motion now: what its sensors sense, and the telemetry's truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrueState {
    /// Pose [x, y, θ] of the reference point; θ is not wrapped.
    pub pose: [f64; 3],
    /// Forward body velocity of the reference point over the ground [m/s].
    pub v: f64,
    /// Lateral velocity of the reference point in the body frame [m/s] (the skid velocity μ).
    pub v_lat: f64,
    /// Yaw rate [rad/s].
    pub omega: f64,
    /// Spin rates of the wheel spin states [rad/s]: diff-drive [right, left], skid-steer
    /// [right side, left side]; plants without wheel spins report the rolling rates or zeros.
    pub spins: [f64; 2],
}

/// What a controller reads of the plant: built by the robot's sensors (docs/model.md F, H.4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Time [s].
    pub t: f64,
    /// Pose [x, y, θ] of the reference point; θ is not wrapped.
    pub pose: [f64; 3],
    /// Forward body velocity of the reference point [m/s].
    pub v: f64,
    /// Yaw rate [rad/s].
    pub omega: f64,
    /// Wheel spin rates [rad/s]: diff-drive [right, left], skid-steer [left, right]; the ideal
    /// skid-steer plant has none and reports zeros.
    pub wheel_rates: [f64; 2],
    /// The torques the motors applied over the last control period, after the torque limit and
    /// the motor envelope (H1) [N m], as a motor-current reading gives them; `None` before the
    /// first period and where velocities drive the plant.
    pub applied_torque: Option<[f64; 2]>,
}

/// What a controller asks of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Drive torques [τ_right, τ_left] [N m], already saturated (A15).
    Torque([f64; 2]),
    /// Body velocities [v, ω] [m/s, rad/s].
    Velocity([f64; 2]),
}
