//! The camera over the scene: where it looks, whether it follows the robot, and fitting it to
//! a scenario. It belongs to the view, not to the simulation.

use glam::DVec2;

use crate::render::{Camera, Viewport};
use crate::scenario::{ObstacleConfig, PatchConfig};
use crate::sim::{ReferenceView, Session};

/// The scene's camera and its follow mode.
#[derive(Debug, Clone, Default)]
pub struct SceneCamera {
    /// World-to-screen mapping.
    pub camera: Camera,
    /// Keep the robot in the middle of the view.
    pub follow: bool,
}

impl SceneCamera {
    /// Points the camera at the whole scenario: the reference, the robot's start and the patches.
    pub fn fit(&mut self, session: &Session, view: &Viewport) {
        let scene = session.view();
        let mut points: Vec<[f64; 2]> = match scene.reference.as_ref() {
            ReferenceView::Path(p) => p.clone(),
            ReferenceView::Target(t) => vec![[t[0], t[1]]],
        };
        points.push([scene.robot.pose[0], scene.robot.pose[1]]);
        for patch in &scene.patches {
            match patch {
                PatchConfig::Rect { min, max, .. } => points.extend([*min, *max]),
                PatchConfig::Circle { center, radius, .. } => points.extend([
                    [center[0] - radius, center[1] - radius],
                    [center[0] + radius, center[1] + radius],
                ]),
                PatchConfig::Polygon { points: p, .. } => points.extend(p.iter().copied()),
            }
        }
        for obstacle in &scene.obstacles {
            let (c, [hx, hy]) = match obstacle {
                ObstacleConfig::Box {
                    center,
                    half_extents,
                    ..
                } => (*center, [half_extents[0].hypot(half_extents[1]); 2]),
                ObstacleConfig::Circle { center, radius } => (*center, [*radius; 2]),
            };
            points.extend([[c[0] - hx, c[1] - hy], [c[0] + hx, c[1] + hy]]);
        }
        if let ReferenceView::Target(_) = scene.reference.as_ref() {
            // Regulation moves little: keep at least a 2 m box around it.
            let c = points[0];
            points.push([c[0] - 1.0, c[1] - 1.0]);
            points.push([c[0] + 1.0, c[1] + 1.0]);
        }
        let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            min = min.min(DVec2::from(*p));
            max = max.max(DVec2::from(*p));
        }
        if min.is_finite() && max.is_finite() {
            self.camera.fit(min, max, view, 40.0);
        }
    }

    /// Keeps the robot centred while `follow` is on.
    pub fn follow(&mut self, session: &Session) {
        if self.follow
            && let Some(row) = session.history().last()
            && row.pose[0].is_finite()
            && row.pose[1].is_finite()
        {
            self.camera.center = DVec2::new(row.pose[0], row.pose[1]);
        }
    }
}
