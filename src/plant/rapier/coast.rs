//! Steps with no obstacle near the chassis (docs/model.md D.5). Rapier's pipeline (broad and
//! narrow phase, islands, the staged solver) has nothing to do for a lone body, yet it is most
//! of a step's cost; [`coast`] moves the body as that pipeline would, operation for operation,
//! so a run gives the same bits either way, and [`Clearance`] says when a step may coast.

use glam::DVec2;
use rapier2d_f64::prelude::{IntegrationParameters, Pose, RigidBody, Rotation, Vector};

use crate::robot::Outline;
use crate::scenario::ObstacleConfig;

/// Room kept between the chassis's bounding circle and every obstacle's bounding box before a
/// step may coast [m]. Rapier pairs colliders whose boxes, grown by half its prediction
/// distance (0.02 m) each, overlap; this keeps the chassis well outside that, so rapier has
/// already dropped a pair (and its contact impulses) before the steps stop reaching it.
const ROOM: f64 = 0.1;
/// The reach of one step's motion is counted this many times over [-].
const REACH_STEPS: f64 = 4.0;

/// The obstacles' bounding boxes and the chassis's bounding circle about its reference point.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// [min, max] corners of each obstacle's axis-aligned bounding box, world frame [m].
    boxes: Vec<[DVec2; 2]>,
    /// Radius of a circle about the reference point that holds the chassis outline [m].
    radius: f64,
}

impl Clearance {
    /// The clearance of a chassis `outline` among `obstacles`.
    pub fn new(outline: &Outline, obstacles: &[ObstacleConfig]) -> Self {
        let boxes = obstacles
            .iter()
            .map(|o| match o {
                ObstacleConfig::Box {
                    center,
                    half_extents,
                    angle,
                } => {
                    let rotation = DVec2::from_angle(*angle);
                    let half = DVec2::from(*half_extents);
                    let extent = DVec2::new(
                        (rotation.x * half.x).abs() + (rotation.y * half.y).abs(),
                        (rotation.y * half.x).abs() + (rotation.x * half.y).abs(),
                    );
                    let c = DVec2::from(*center);
                    [c - extent, c + extent]
                }
                ObstacleConfig::Circle { center, radius } => {
                    let c = DVec2::from(*center);
                    [c - DVec2::splat(*radius), c + DVec2::splat(*radius)]
                }
            })
            .collect();
        let radius = DVec2::from(outline.center).length() + DVec2::from(outline.half).length();
        Self { boxes, radius }
    }

    /// Whether a step of `dt` from reference point `origin`, with the chassis moving at
    /// `speed` and turning at `yaw_rate`, stays clear of every obstacle by [`ROOM`] and
    /// [`REACH_STEPS`] steps' motion.
    pub fn is_clear(&self, origin: DVec2, speed: f64, yaw_rate: f64, dt: f64) -> bool {
        let reach =
            self.radius + ROOM + REACH_STEPS * dt * (speed.abs() + yaw_rate.abs() * self.radius);
        self.boxes.iter().all(|[min, max]| {
            let nearest = origin.clamp(*min, *max);
            origin.distance_squared(nearest) > reach * reach
        })
    }
}

/// Moves a lone dynamic `body` through one step as rapier's pipeline does (one solver
/// substep, no gravity, no user forces, no contacts or joints): the velocity gets the zero
/// force increment and the solver's speed caps, the centre of mass's pose the linearised
/// rotation (renormalised) and the translation v dt, and the velocity its damping. The body
/// keeps the same velocity and pose bits as a `PhysicsWorld::step` would leave it.
pub fn coast(body: &mut RigidBody, params: &IntegrationParameters) {
    let dt = params.dt;
    let local_com = body.local_center_of_mass();
    let pose = body.position().prepend_translation(local_com);
    // The solver adds each body's force increment, F m⁻¹ dt, zero here (it turns a −0 into 0).
    let mut linvel = body.linvel() + Vector::ZERO;
    let mut angvel = body.angvel() + 0.0;
    let max_linear = params.max_linear_velocity();
    let speed = linvel.length();
    if max_linear != f64::MAX && speed > max_linear {
        linvel *= max_linear / speed;
    }
    // Rapier caps a substep's turn at π/4 over the full step.
    let max_angular = std::f64::consts::FRAC_PI_4 * params.inv_dt();
    if angvel.abs() > max_angular {
        angvel = angvel.signum() * max_angular;
    }
    let turn = angvel * dt;
    let r = pose.rotation;
    let rotation = Rotation::from_cos_sin_unchecked(r.re - turn * r.im, r.im + turn * r.re);
    let com = Pose::from_parts(pose.translation + linvel * dt, rotation.normalize());
    let next = com.prepend_translation(-local_com);
    let linear_damping = 1.0 / (1.0 + dt * body.linear_damping());
    let angular_damping = 1.0 / (1.0 + dt * body.angular_damping());
    body.set_linvel(linvel * linear_damping, false);
    body.set_angvel(angvel * angular_damping, false);
    body.set_position(next, false);
}
