//! Turns a [`SceneView`] into pixel-space triangles: grid, patches, reference, obstacles, trail,
//! ICR, robot, wheels and friction arrows.

use glam::DVec2;

use super::camera::{Camera, Viewport};
use super::mesh::Mesh;
use super::palette;
use crate::scenario::{ObstacleConfig, PatchConfig};
use crate::sim::{ReferenceView, SceneView};

/// Which optional layers to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layers {
    /// The robot's past path.
    pub trail: bool,
    /// The ICR marker and its line to the robot.
    pub icr: bool,
    /// Per-wheel friction force arrows.
    pub forces: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            trail: true,
            icr: true,
            forces: false,
        }
    }
}

/// A robot to draw, with its colour (a second robot of a comparison gets another).
pub struct RobotLayer<'a> {
    /// The scene of this robot.
    pub view: &'a SceneView,
    /// Its trail, world points [m].
    pub trail: &'a [[f64; 2]],
    /// Trail and accent colour.
    pub color: egui::Color32,
    /// Drawn see-through, so that a robot under it (the base run under a compared variant)
    /// stays visible.
    pub ghost: bool,
}

/// The opacity of a ghost robot's chassis and wheels.
const GHOST: f32 = 0.35;

/// The grid spacing [m] that puts grid lines about 80 px apart: 1, 2 or 5 × 10^k.
pub fn grid_spacing(scale: f64) -> f64 {
    let raw = 80.0 / scale.max(1e-9);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * decade)
}

/// A world path in screen pixels, dropping points less than a pixel from the last one kept
/// (the last point is always kept), so that long trails cost what they show.
fn screen_path(points: &[[f64; 2]], camera: &Camera, view: &Viewport) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(points.len().min(4096));
    for (i, &p) in points.iter().enumerate() {
        let s = camera.to_screen(p, view);
        let last = i + 1 == points.len();
        if last || out.last().is_none_or(|q| q.distance_squared(s) >= 1.0) {
            out.push(s);
        }
    }
    out
}

/// Draws the world of `robots[0]` (ground, patches, obstacles, reference) and every robot.
pub fn paint(
    mesh: &mut Mesh,
    robots: &[RobotLayer],
    camera: &Camera,
    view: &Viewport,
    layers: Layers,
) {
    let Some(first) = robots.first() else { return };
    let world = first.view;
    let to_screen = |p: [f64; 2]| camera.to_screen(p, view);
    // Ground.
    let corners = [
        DVec2::new(view.x, view.y),
        DVec2::new(view.x + view.width, view.y),
        DVec2::new(view.x + view.width, view.y + view.height),
        DVec2::new(view.x, view.y + view.height),
    ];
    mesh.convex(&corners, palette::mu_color(world.base_mu));
    for (patch, &mu) in world.patches.iter().zip(&world.patch_mu) {
        paint_patch(mesh, patch, mu, camera, view);
    }
    paint_grid(mesh, camera, view);
    match world.reference.as_ref() {
        ReferenceView::Path(points) => {
            let pts = screen_path(points, camera, view);
            mesh.polyline(&pts, 2.0, palette::BLUE.gamma_multiply(0.8), false);
        }
        ReferenceView::Target(pose) => {
            let c = to_screen([pose[0], pose[1]]);
            let heading = DVec2::new(pose[2].cos(), -pose[2].sin());
            mesh.ring(c, 10.0, 2.0, palette::VERMILLION);
            mesh.polyline(
                &[c - DVec2::X * 16.0, c + DVec2::X * 16.0],
                1.5,
                palette::VERMILLION,
                false,
            );
            mesh.polyline(
                &[c - DVec2::Y * 16.0, c + DVec2::Y * 16.0],
                1.5,
                palette::VERMILLION,
                false,
            );
            mesh.arrow(c, c + heading * 28.0, 2.0, 8.0, palette::VERMILLION);
        }
    }
    for obstacle in &world.obstacles {
        paint_obstacle(mesh, obstacle, camera, view);
    }
    for robot in robots {
        paint_robot(mesh, robot, camera, view, layers);
    }
}

fn paint_grid(mesh: &mut Mesh, camera: &Camera, view: &Viewport) {
    let spacing = grid_spacing(camera.scale);
    let min = camera.to_world(DVec2::new(view.x, view.y + view.height), view);
    let max = camera.to_world(DVec2::new(view.x + view.width, view.y), view);
    let lines = ((max.x - min.x) / spacing) + ((max.y - min.y) / spacing);
    if !lines.is_finite() || lines > 2000.0 {
        return;
    }
    let mut x = (min.x / spacing).floor() * spacing;
    while x <= max.x {
        let a = camera.to_screen([x, min.y], view);
        let b = camera.to_screen([x, max.y], view);
        let width = if x.abs() < spacing * 1e-6 { 2.0 } else { 1.0 };
        mesh.polyline(&[a, b], width, palette::GRID, false);
        x += spacing;
    }
    let mut y = (min.y / spacing).floor() * spacing;
    while y <= max.y {
        let a = camera.to_screen([min.x, y], view);
        let b = camera.to_screen([max.x, y], view);
        let width = if y.abs() < spacing * 1e-6 { 2.0 } else { 1.0 };
        mesh.polyline(&[a, b], width, palette::GRID, false);
        y += spacing;
    }
}

fn paint_patch(mesh: &mut Mesh, patch: &PatchConfig, mu: f64, camera: &Camera, view: &Viewport) {
    let to_screen = |p: [f64; 2]| camera.to_screen(p, view);
    let fill = palette::mu_color(mu);
    let edge = palette::BLUE.gamma_multiply(0.5);
    let outline: Vec<DVec2> = match patch {
        PatchConfig::Rect { min, max, .. } => vec![
            to_screen([min[0], min[1]]),
            to_screen([max[0], min[1]]),
            to_screen([max[0], max[1]]),
            to_screen([min[0], max[1]]),
        ],
        PatchConfig::Circle { center, radius, .. } => {
            let c = to_screen(*center);
            let r = radius * camera.scale;
            mesh.disc(c, r, fill);
            mesh.ring(c, r, 1.5, edge);
            return;
        }
        PatchConfig::Polygon { points, .. } => points.iter().map(|&p| to_screen(p)).collect(),
    };
    mesh.polygon(&outline, fill);
    mesh.polyline(&outline, 1.5, edge, true);
}

fn paint_obstacle(mesh: &mut Mesh, obstacle: &ObstacleConfig, camera: &Camera, view: &Viewport) {
    match obstacle {
        ObstacleConfig::Box {
            center,
            half_extents,
            angle,
        } => {
            let (s, c) = angle.sin_cos();
            let corners: Vec<DVec2> = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                .iter()
                .map(|[u, v]| {
                    let (dx, dy) = (u * half_extents[0], v * half_extents[1]);
                    camera.to_screen(
                        [center[0] + c * dx - s * dy, center[1] + s * dx + c * dy],
                        view,
                    )
                })
                .collect();
            mesh.convex(&corners, palette::OBSTACLE);
        }
        ObstacleConfig::Circle { center, radius } => {
            mesh.disc(
                camera.to_screen(*center, view),
                radius * camera.scale,
                palette::OBSTACLE,
            );
        }
    }
}

fn paint_robot(
    mesh: &mut Mesh,
    layer: &RobotLayer,
    camera: &Camera,
    view: &Viewport,
    layers: Layers,
) {
    let robot = &layer.view.robot;
    let to_screen = |p: [f64; 2]| camera.to_screen(p, view);
    if layers.trail && layer.trail.len() > 1 {
        mesh.polyline(
            &screen_path(layer.trail, camera, view),
            2.0,
            layer.color,
            false,
        );
    }
    let origin = to_screen([robot.pose[0], robot.pose[1]]);
    if layers.icr
        && let Some(icr) = layer.view.icr
    {
        let p = to_screen(icr);
        if (p - origin).length() < 1e5 {
            mesh.polyline(
                &[origin, p],
                1.5,
                palette::PURPLE.gamma_multiply(0.7),
                false,
            );
            mesh.disc(p, 5.0, palette::PURPLE);
        }
    }
    let chassis: Vec<DVec2> = robot
        .outline
        .corners()
        .iter()
        .map(|&c| to_screen(robot.to_world(c)))
        .collect();
    let fill = if layer.ghost { GHOST } else { 1.0 };
    mesh.convex(&chassis, palette::INK.gamma_multiply(0.85 * fill));
    mesh.polyline(&chassis, 2.0, layer.color, true);
    // Heading: a triangle ahead of the reference point.
    let ahead = robot.outline.half[1];
    let nose = [
        to_screen(robot.to_world([ahead * 0.9, 0.0])),
        to_screen(robot.to_world([0.0, ahead * 0.5])),
        to_screen(robot.to_world([0.0, -ahead * 0.5])),
    ];
    mesh.convex(&nose, layer.color);
    let [length, width] = robot.wheel_size;
    for wheel in &robot.wheels {
        let [x, y] = wheel.position;
        let corners: Vec<DVec2> = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
            .iter()
            .map(|[u, v]| to_screen(robot.to_world([x + u * length, y + v * width])))
            .collect();
        mesh.convex(
            &corners,
            palette::slip_color(wheel.slip).gamma_multiply(fill),
        );
        if wheel.at_free_speed {
            // The motor has no torque left (H1): a red rim.
            mesh.polyline(&corners, 3.0, palette::VERMILLION, true);
        }
        if layers.forces
            && let (Some(force), Some(capacity)) = (wheel.force, wheel.capacity)
            && capacity > 0.0
        {
            // The friction circle maps to 60 px, so arrows compare with the traction limit.
            let from = to_screen(robot.to_world([x, y]));
            let d = DVec2::new(force[0], -force[1]) / capacity * 60.0;
            mesh.arrow(from, from + d, 2.0, 8.0, palette::GREEN);
        }
    }
    mesh.disc(origin, 3.0, layer.color);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The most opaque alpha of the robot's chassis fill: the vertices of the colour `INK`.
    fn chassis_alpha(ghost: bool) -> u8 {
        let scenario = crate::scenario::load("seed000_s1", &[]).unwrap();
        let view = crate::sim::Sim::new(&scenario).view(None);
        let layer = RobotLayer {
            view: &view,
            trail: &[],
            color: palette::ORANGE,
            ghost,
        };
        let mut mesh = Mesh::new();
        let viewport = Viewport {
            x: 0.0,
            y: 0.0,
            width: 640.0,
            height: 480.0,
        };
        paint_robot(
            &mut mesh,
            &layer,
            &Camera::default(),
            &viewport,
            Layers::default(),
        );
        let ink = palette::INK;
        mesh.vertices
            .iter()
            .filter(|v| {
                let [r, g, b, a] = v.color;
                let near = |c: u8, target: u8| {
                    (f32::from(c) * 255.0 / f32::from(a) - f32::from(target)).abs() <= 4.0
                };
                a > 0 && near(r, ink.r()) && near(g, ink.g()) && near(b, ink.b())
            })
            .map(|v| v.color[3])
            .max()
            .unwrap_or(0)
    }

    #[test]
    fn a_ghost_robot_lets_the_robot_under_it_show() {
        // A compared variant is drawn over the base run: its chassis must be see-through.
        let solid = chassis_alpha(false);
        let ghost = chassis_alpha(true);
        assert!(solid >= 200, "the base robot is opaque: {solid}");
        assert!(ghost <= 100, "the variant lets the base show: {ghost}");
    }

    #[test]
    fn grid_lines_are_about_80_px_apart() {
        for scale in [0.5, 3.0, 40.0, 1234.0] {
            let s = grid_spacing(scale);
            let px = s * scale;
            assert!(
                (80.0..200.0).contains(&px),
                "scale {scale}: {s} m = {px} px"
            );
            let mantissa = s / 10f64.powf(s.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{s}"
            );
        }
    }
}
