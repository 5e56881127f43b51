//! What the scene draws, as plain shapes in world coordinates: no rapier or wgpu types.

use crate::plant::WheelState;
use crate::robot::Outline;
use crate::scenario::{ObstacleConfig, PatchConfig, RobotConfig, TerrainConfig};

/// The reference as drawn: a path, or the target pose of a regulation task.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceView {
    /// Points along the whole reference trajectory [m].
    Path(Vec<[f64; 2]>),
    /// The target pose [x, y, θ].
    Target([f64; 3]),
}

/// The robot as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotView {
    /// Pose of the reference point [x, y, θ].
    pub pose: [f64; 3],
    /// Chassis rectangle in the body frame.
    pub outline: Outline,
    /// Wheels with slip and friction force.
    pub wheels: Vec<WheelState>,
    /// Wheel length (2 r) and width [m].
    pub wheel_size: [f64; 2],
}

impl RobotView {
    /// A world-frame point of the body frame.
    pub fn to_world(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.pose[2].sin_cos();
        [
            self.pose[0] + c * p[0] - s * p[1],
            self.pose[1] + s * p[0] + c * p[1],
        ]
    }
}

/// Everything the scene shows at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneView {
    /// Simulated time [s].
    pub t: f64,
    /// The robot.
    pub robot: RobotView,
    /// The reference trajectory or target (shared with the sim: a view copies no points).
    pub reference: std::sync::Arc<ReferenceView>,
    /// Where the reference is now [x, y, θ].
    pub reference_now: [f64; 3],
    /// ICR in world coordinates, when |ω| ≥ 0.05 rad/s.
    pub icr: Option<[f64; 2]>,
    /// The ground's μ outside patches, now.
    pub base_mu: f64,
    /// Friction patches.
    pub patches: Vec<PatchConfig>,
    /// The μ (a surface's μ_peak) inside each patch, in the order of `patches`.
    pub patch_mu: Vec<f64>,
    /// Walls and obstacles.
    pub obstacles: Vec<ObstacleConfig>,
    /// The ground's tilt, where it has one.
    pub slope: Option<SlopeView>,
    /// The plant reads a μ map of the ground (the rapier plant), so that the μ legend means
    /// something; the ideal plants have none.
    pub mu_map: bool,
}

/// The tilt of the ground (H5), drawn as a downhill arrow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeView {
    /// Slope angle α [rad].
    pub angle: f64,
    /// Downhill direction ψ in the world frame [rad].
    pub downhill: f64,
}

impl SlopeView {
    /// The tilt of `terrain`, or `None` on level ground.
    pub fn of(terrain: &TerrainConfig) -> Option<Self> {
        (terrain.slope_angle > 0.0).then_some(Self {
            angle: terrain.slope_angle,
            downhill: terrain.slope_direction,
        })
    }
}

/// Wheel length and width for drawing: 2 r long, 0.6 r wide (at least 1 cm).
pub fn wheel_size(robot: &RobotConfig) -> [f64; 2] {
    let r = match robot {
        RobotConfig::DiffDrive(r) => r.r,
        RobotConfig::SkidSteer(r) => r.r,
    };
    [2.0 * r, (0.6 * r).max(0.01)]
}
