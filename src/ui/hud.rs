//! Drawn over the scene: the metre scale bar, the μ and slip legends, the HUD and the help.

use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, Ui, pos2, vec2};

use crate::render::scene::grid_spacing;
use crate::render::{Camera, palette};
use crate::sim::{SceneView, Session, SlopeView};

/// Scale bar, legends and HUD inside `rect` (the scene's area, in points).
pub fn show(ui: &Ui, rect: Rect, session: &Session, camera: &Camera) {
    let view = session.view();
    legends(ui, rect, camera, &view);
    state_box(ui, rect, session, &view);
}

/// The metre scale bar, the μ legend (where the plant has a μ map), the slip legend and
/// the downhill arrow of a slope inside `rect`: what even a scene-only frame keeps, so that it
/// can be read.
pub fn legends(ui: &Ui, rect: Rect, camera: &Camera, view: &SceneView) {
    let painter = ui.painter_at(rect);
    let ppp = ui.ctx().pixels_per_point() as f64;
    let font = FontId::proportional(13.0);
    // Scale bar: one grid spacing, bottom left.
    let metres = grid_spacing(camera.scale);
    let length = (metres * camera.scale / ppp) as f32;
    let start = pos2(rect.left() + 20.0, rect.bottom() - 24.0);
    let end = start + vec2(length, 0.0);
    let stroke = Stroke::new(3.0, palette::INK);
    painter.line_segment([start, end], stroke);
    painter.line_segment([start - vec2(0.0, 6.0), start + vec2(0.0, 6.0)], stroke);
    painter.line_segment([end - vec2(0.0, 6.0), end + vec2(0.0, 6.0)], stroke);
    let label = if metres >= 1.0 {
        format!("{metres} m")
    } else {
        format!("{} cm", metres * 100.0)
    };
    painter.text(
        start + vec2(length / 2.0, -8.0),
        Align2::CENTER_BOTTOM,
        label,
        font.clone(),
        palette::INK,
    );
    // μ colour bar, top right.
    let bar = Rect::from_min_size(
        pos2(rect.right() - 190.0, rect.top() + 14.0),
        vec2(150.0, 12.0),
    );
    if view.mu_map {
        gradient(&painter, bar, |t| {
            palette::mu_color(t * palette::MU_RANGE.1)
        });
        painter.text(
            bar.left_bottom() + vec2(0.0, 3.0),
            Align2::LEFT_TOP,
            "μ 0 ice",
            font.clone(),
            palette::INK,
        );
        painter.text(
            bar.right_bottom() + vec2(0.0, 3.0),
            Align2::RIGHT_TOP,
            "1.5 asphalt",
            font.clone(),
            palette::INK,
        );
    }
    // Slip legend.
    let slip = bar.translate(vec2(0.0, 40.0));
    gradient(&painter, slip, |t| {
        palette::slip_color(t * palette::SLIP_FULL)
    });
    painter.text(
        slip.left_bottom() + vec2(0.0, 3.0),
        Align2::LEFT_TOP,
        "slip 0",
        font.clone(),
        palette::INK,
    );
    painter.text(
        slip.right_bottom() + vec2(0.0, 3.0),
        Align2::RIGHT_TOP,
        "≥ 5 rad/s",
        font.clone(),
        palette::INK,
    );
    if let Some(slope) = view.slope {
        slope_arrow(&painter, slip.right_bottom() + vec2(0.0, 44.0), slope, font);
    }
}

/// An arrow pointing downhill on screen (the world's y is up), in a circle whose right edge is
/// at `at`, with the slope's angle and grade to its left.
fn slope_arrow(painter: &egui::Painter, at: Pos2, slope: SlopeView, font: FontId) {
    let centre = at - vec2(14.0, 0.0);
    let (s, c) = slope.downhill.sin_cos();
    let dir = vec2(c as f32, -s as f32);
    let stroke = Stroke::new(2.5, palette::INK);
    painter.circle_stroke(centre, 13.0, Stroke::new(1.0, palette::INK));
    let (tail, tip) = (centre - dir * 11.0, centre + dir * 11.0);
    painter.line_segment([tail, tip], stroke);
    let side = vec2(-dir.y, dir.x);
    for wing in [side, -side] {
        painter.line_segment([tip, tip - dir * 6.0 + wing * 4.5], stroke);
    }
    painter.text(
        centre - vec2(20.0, 0.0),
        Align2::RIGHT_CENTER,
        format!(
            "downhill, α = {:.1}° ({:.0} %)",
            slope.angle.to_degrees(),
            100.0 * slope.angle.tan()
        ),
        font,
        palette::INK,
    );
}

/// The robot's state, bottom right of `rect`.
fn state_box(ui: &Ui, rect: Rect, session: &Session, view: &SceneView) {
    let painter = ui.painter_at(rect);
    if let Some(row) = session.history().last() {
        let tracks = session
            .sim()
            .scenario()
            .controller
            .kind
            .info()
            .regulation
            .is_some();
        let slips: Vec<f64> = view.robot.wheels.iter().map(|w| w.slip).collect();
        let text = state_lines(&row, tracks, &slips).join("\n");
        let galley = painter.layout_no_wrap(text, FontId::monospace(12.0), palette::INK);
        let size = galley.size();
        let origin = pos2(rect.right() - size.x - 16.0, rect.bottom() - size.y - 16.0);
        painter.rect_filled(
            Rect::from_min_size(origin - vec2(6.0, 6.0), size + vec2(12.0, 12.0)),
            4.0,
            Color32::from_white_alpha(200),
        );
        painter.galley(origin, galley, palette::INK);
    }
}

fn gradient(painter: &egui::Painter, rect: Rect, color: impl Fn(f64) -> Color32) {
    let steps = 30;
    for i in 0..steps {
        let t0 = i as f32 / steps as f32;
        let t1 = (i + 1) as f32 / steps as f32;
        let r = Rect::from_min_max(
            Pos2::new(rect.left() + t0 * rect.width(), rect.top()),
            Pos2::new(rect.left() + t1 * rect.width() + 0.5, rect.bottom()),
        );
        painter.rect_filled(r, 0.0, color(f64::from(t0 + t1) / 2.0));
    }
    painter.rect_stroke(
        rect,
        0.0,
        Stroke::new(1.0, palette::INK),
        egui::StrokeKind::Outside,
    );
}

/// The keyboard shortcuts.
pub const SHORTCUTS: [(&str, &str); 12] = [
    ("space", "play / pause"),
    ("Right arrow", "one step"),
    ("R", "reset (keeps the edits)"),
    ("F", "follow the robot"),
    ("H", "hide / show the panels"),
    ("T", "the Tune panel"),
    ("F1", "this help"),
    ("F12", "screenshot (PNG)"),
    ("L", "in a browser: a link to this scenario"),
    ("drag / wheel", "pan / zoom about the cursor"),
    ("Esc", "close this help"),
    ("Ctrl+Q", "quit"),
];

/// The help window.
pub fn help(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Help")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .anchor(Align2::CENTER_CENTER, vec2(0.0, 0.0))
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (key, what) in SHORTCUTS {
                    ui.monospace(key);
                    ui.label(what);
                    ui.end_row();
                }
            });
            ui.separator();
            ui.label("Sliders act at the next step. Edits of the robot or the start need a reset.");
            ui.label("Colours: ground by μ (ice pale blue to asphalt grey), wheels by slip.");
        });
}

/// The HUD's lines for `row`: velocities, the position error where the controller `tracks` a
/// reference (an open loop follows none, so its distance from one means nothing), and each
/// wheel's μ (from the telemetry: only plants with friction report it, D2), the μ_cap it works
/// under past a peak (N5), and slip.
fn state_lines(row: &crate::sim::Row, tracks: bool, slips: &[f64]) -> Vec<String> {
    let mut lines = vec![
        format!("v     {} m/s", signed(row.v, 3)),
        format!("ω     {} rad/s", signed(row.omega, 3)),
        format!("v_lat {} m/s", signed(row.v_lat, 3)),
    ];
    if tracks {
        lines.push(format!("e_pos {}", length(row.e_pos)));
    }
    for (i, slip) in slips.iter().enumerate() {
        // Past a peak (N5) the wheel works under less than μ: μ_cap says how much, where it
        // shows at the HUD's two decimals.
        let mu = match (
            row.mu.get(i).copied().flatten(),
            row.mu_cap.get(i).copied().flatten(),
        ) {
            (Some(mu), Some(cap)) if cap < mu - 0.005 => format!("μ {mu:.2} cap {cap:.2}  "),
            (Some(mu), _) => format!("μ {mu:.2}  "),
            _ => String::new(),
        };
        lines.push(format!("wheel {}: {mu}ζ {} rad/s", i + 1, signed(*slip, 2)));
    }
    lines
}

/// `value` with its sign and `decimals` decimals, in 7 characters; a value that rounds to zero
/// shows as +0, never −0.
fn signed(value: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    let value = if (value * scale).round() == 0.0 {
        0.0
    } else {
        value
    };
    format!("{value:+7.decimals$}")
}

/// A length in a unit that fits its size: mm below 0.1 m (a 0.3 mm tracking error reads
/// 0.30 mm, not 0.000 m), m above.
fn length(metres: f64) -> String {
    if metres.abs() < 0.1 {
        format!("{:6.2} mm", metres * 1e3)
    } else {
        format!("{metres:6.3} m")
    }
}

#[cfg(test)]
mod tests {
    use super::{length, signed, state_lines};
    use crate::sim::Row;

    #[test]
    fn the_hud_shows_a_tracking_error_in_its_unit_and_none_for_an_open_loop() {
        let row = Row {
            e_pos: 3.0e-4,
            v_lat: -0.0004,
            ..Row::default()
        };
        let tracking = state_lines(&row, true, &[0.0, -0.001]);
        assert!(
            tracking.iter().any(|l| l == "e_pos   0.30 mm"),
            "{tracking:?}"
        );
        assert!(tracking.iter().all(|l| !l.contains("-0.0")), "{tracking:?}");
        let open_loop = state_lines(&row, false, &[0.0, 0.0]);
        assert!(
            open_loop.iter().all(|l| !l.starts_with("e_pos")),
            "{open_loop:?}"
        );
    }

    #[test]
    fn a_wheel_past_its_peak_shows_the_coefficient_it_works_under() {
        let row = Row {
            mu: [Some(0.8039), Some(0.8039), None, None],
            mu_cap: [Some(0.51), Some(0.8039), None, None],
            ..Row::default()
        };
        let lines = state_lines(&row, false, &[5.0, 0.0]);
        assert!(
            lines[3].starts_with("wheel 1: μ 0.80 cap 0.51"),
            "{lines:?}"
        );
        assert!(lines[4].starts_with("wheel 2: μ 0.80  ζ"), "{lines:?}");
    }

    #[test]
    fn small_values_read_in_their_own_unit_and_never_as_minus_zero() {
        assert_eq!(length(3.0e-4).trim(), "0.30 mm");
        assert_eq!(length(0.0567).trim(), "56.70 mm");
        assert_eq!(length(2.548).trim(), "2.548 m");
        assert_eq!(signed(-0.0004, 3).trim(), "+0.000");
        assert_eq!(signed(-0.0006, 3).trim(), "-0.001");
        assert_eq!(signed(1.8, 3).trim(), "+1.800");
    }
}
