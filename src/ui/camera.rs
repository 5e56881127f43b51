//! The camera over the scene: where it looks, whether it follows the robot, and fitting it to
//! a scenario. It belongs to the view, not to the simulation.

use glam::DVec2;

use crate::render::camera::SCALE_RANGE;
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

    /// The camera a scenario opens with: following the robot with `view.follow_span` metres
    /// across the scene where the scenario sets it, else showing the whole scenario.
    pub fn open(&mut self, session: &Session, view: &Viewport) {
        self.fit(session, view);
        let span = session.sim().scenario().view.follow_span;
        self.follow = span.is_some();
        if let Some(span) = span {
            let pose = session.view().robot.pose;
            self.camera.center = DVec2::new(pose[0], pose[1]);
            self.camera.scale = (view.width / span).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        }
    }

    /// Fits the view again (as [`Self::fit`]) once the robot has left it: for a window nobody
    /// steers, which shows a run another thread steps.
    pub fn keep_in_view(&mut self, session: &Session, view: &Viewport) {
        let pose = session.view().robot.pose;
        if !(pose[0].is_finite() && pose[1].is_finite()) || self.follow {
            return;
        }
        let at = self.camera.to_screen([pose[0], pose[1]], view);
        let inside = (view.x..=view.x + view.width).contains(&at.x)
            && (view.y..=view.y + view.height).contains(&at.y);
        if !inside {
            self.fit(session, view);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario;

    const VIEW: Viewport = Viewport {
        x: 0.0,
        y: 0.0,
        width: 800.0,
        height: 600.0,
    };

    /// `view.follow_span = 8` opens 8 m wide on the robot, following it; "fit" still shows
    /// the whole 30 m line, and a scenario without the key opens on everything.
    #[test]
    fn a_follow_span_opens_on_the_robot_and_fit_shows_the_whole_scenario() {
        let session = Session::new(scenario::load("hillside", &[]).unwrap());
        let mut camera = SceneCamera::default();
        camera.open(&session, &VIEW);
        assert!(camera.follow);
        assert_eq!(camera.camera.scale, 100.0, "800 px across 8 m");
        let [x, y, _] = session.view().robot.pose;
        assert_eq!(camera.camera.center, DVec2::new(x, y), "on the robot");
        assert!(x.hypot(y) < 0.01, "near the start");
        camera.fit(&session, &VIEW);
        assert!(
            camera.camera.scale < 800.0 / 30.0,
            "{}",
            camera.camera.scale
        );
        let level = Session::new(scenario::load("seed000_s1", &[]).unwrap());
        let mut camera = SceneCamera::default();
        camera.open(&level, &VIEW);
        assert!(!camera.follow);
    }

    /// A view nobody steers fits again once the robot has left it, and only then.
    #[test]
    fn keeping_the_robot_in_view_refits_only_when_it_left() {
        let session = Session::new(scenario::load("ellipse_ice", &[]).unwrap());
        let mut camera = SceneCamera::default();
        camera.open(&session, &VIEW);
        let opened = camera.camera;
        camera.keep_in_view(&session, &VIEW);
        assert_eq!(camera.camera, opened, "the robot is in view: nothing moves");
        // The same scene with the robot 40 m away, out of the view opened on the first.
        let away = Session::new(
            scenario::load("ellipse_ice", &["initial.pose=[40.0, 30.0, 0.0]".into()]).unwrap(),
        );
        let in_view = |c: &SceneCamera| {
            let at = c.camera.to_screen([40.0, 30.0], &VIEW);
            (0.0..=VIEW.width).contains(&at.x) && (0.0..=VIEW.height).contains(&at.y)
        };
        assert!(
            !in_view(&camera),
            "the robot is out of the view opened on the first"
        );
        camera.keep_in_view(&away, &VIEW);
        assert!(in_view(&camera), "and back in it");
        assert!(
            camera.camera.scale < opened.scale,
            "a wider view, reference and robot both"
        );
    }
}
