//! The stacked live plots: one shared time axis, min/max decimation per pixel column, units on
//! every axis.

use egui::Color32;
use egui_plot::{Axis, HLine, Legend, Line, Plot, PlotPoints, Span};

use crate::render::palette;
use crate::scenario::{ControllerKind, RobotConfig, Scenario};
use crate::sim::{Column as C, History, Series};

/// The plots a user can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    /// e_x, e_y, e_θ, e_pos.
    TrackingError,
    /// x_ICR with the axle band (−a, b).
    Icr,
    /// f̂ against f.
    Disturbance,
    /// τ_right, τ_left with their limits.
    Torque,
    /// |v_x ω| against Γ.
    Gamma,
    /// Wheel slips.
    Slip,
    /// The velocities the controller measured against the truth (H10).
    Velocity,
    /// The kinematic ESO's d̂1, d̂2 against the true slip and skid, with the traction flag (I).
    Kinematic,
}

impl PlotKind {
    /// Every plot, top to bottom.
    pub const ALL: [PlotKind; 8] = [
        Self::TrackingError,
        Self::Icr,
        Self::Disturbance,
        Self::Torque,
        Self::Gamma,
        Self::Slip,
        Self::Velocity,
        Self::Kinematic,
    ];

    /// Short name for the toggle buttons.
    pub fn short(self) -> &'static str {
        match self {
            Self::TrackingError => "error",
            Self::Icr => "x_ICR",
            Self::Disturbance => "disturbance",
            Self::Torque => "torque",
            Self::Gamma => "|v ω|",
            Self::Slip => "slip",
            Self::Velocity => "v measured",
            Self::Kinematic => "kinematic",
        }
    }

    /// Title with unit.
    pub fn title(self) -> &'static str {
        match self {
            Self::TrackingError => "tracking error [m, rad]",
            Self::Icr => "x_ICR [m]",
            Self::Disturbance => "disturbance: GESO estimate vs truth [m/s², rad/s²]",
            Self::Torque => "torque [N m]",
            Self::Gamma => "|v_x ω| [m/s²]",
            Self::Slip => "wheel slip ζ [rad/s]",
            Self::Velocity => "velocity: measured vs true [m/s, rad/s]",
            Self::Kinematic => "kinematic ESO: estimate vs truth [m/s]; shaded: traction flag",
        }
    }
}

fn series(kind: PlotKind) -> Vec<(&'static str, Series, Color32)> {
    use Series::Column;
    match kind {
        PlotKind::TrackingError => vec![
            ("e_x [m]", Column(C::EX), palette::ORANGE),
            ("e_y [m]", Column(C::EY), palette::BLUE),
            ("e_θ [rad]", Column(C::ETheta), palette::GREEN),
            ("e_pos [m]", Column(C::EPos), palette::INK),
        ],
        PlotKind::Icr => vec![("x_ICR", Column(C::XIcr), palette::PURPLE)],
        PlotKind::Disturbance => vec![
            ("f_v true", Column(C::FV), palette::ORANGE),
            ("f_v GESO", Column(C::FVHat), palette::BLUE),
            ("f_ω true", Column(C::FOmega), palette::VERMILLION),
            ("f_ω GESO", Column(C::FOmegaHat), palette::GREEN),
        ],
        PlotKind::Torque => vec![
            ("τ_right", Column(C::TauRight), palette::ORANGE),
            ("τ_left", Column(C::TauLeft), palette::BLUE),
        ],
        PlotKind::Gamma => vec![
            (
                "|v ω| measured",
                Series::AbsProduct(C::V, C::Omega),
                palette::ORANGE,
            ),
            ("|v ω| commanded", Column(C::GammaUsed), palette::BLUE),
        ],
        PlotKind::Slip => vec![
            ("ζ_1", Column(C::Slip1), palette::ORANGE),
            ("ζ_2", Column(C::Slip2), palette::BLUE),
            ("ζ_3", Column(C::Slip3), palette::GREEN),
            ("ζ_4", Column(C::Slip4), palette::VERMILLION),
        ],
        PlotKind::Velocity => vec![
            ("v true [m/s]", Column(C::V), palette::ORANGE),
            ("v measured [m/s]", Column(C::VMeas), palette::BLUE),
            ("ω true [rad/s]", Column(C::Omega), palette::VERMILLION),
            ("ω measured [rad/s]", Column(C::OmegaMeas), palette::GREEN),
        ],
        PlotKind::Kinematic => vec![
            (
                "d2 true (−v_lat)",
                Series::Negated(C::VLat),
                palette::ORANGE,
            ),
            ("d2 estimate", Column(C::D2Hat), palette::BLUE),
            (
                "d1 true (v_meas − v)",
                Column(C::VSlip),
                palette::VERMILLION,
            ),
            ("d1 estimate", Column(C::D1Hat), palette::GREEN),
        ],
    }
}

/// The intervals [t0, t1] where the traction flag is up, from decimated flag points.
fn flag_intervals(points: &[[f64; 2]]) -> Vec<(f64, f64)> {
    let mut intervals = Vec::new();
    let mut start = None;
    for p in points {
        match (p[1] > 0.5, start) {
            (true, None) => start = Some(p[0]),
            (false, Some(t0)) => {
                intervals.push((t0, p[0]));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(t0), Some(last)) = (start, points.last()) {
        intervals.push((t0, last[0]));
    }
    intervals
}

/// Horizontal reference lines and bands of a plot, from the scenario.
fn guides(kind: PlotKind, s: &Scenario, plot: &mut egui_plot::PlotUi) {
    let limit = |name: &str, y: f64| HLine::new(name, y).color(palette::VERMILLION).width(1.5);
    match (kind, &s.robot) {
        (PlotKind::Icr, RobotConfig::SkidSteer(r)) => plot.span(
            Span::new("axles (−a, b)", -r.a..=r.b)
                .axis(Axis::Y)
                .fill(palette::GREEN.gamma_multiply(0.15)),
        ),
        (PlotKind::Icr, RobotConfig::DiffDrive(_)) => {
            plot.hline(HLine::new("axle", 0.0).color(palette::GREEN).width(1.0));
        }
        (PlotKind::Torque, robot) => {
            let tau = match robot {
                RobotConfig::DiffDrive(r) => r.tau_max,
                RobotConfig::SkidSteer(r) => r.tau_max,
            };
            plot.hline(limit("+τ_max", tau));
            plot.hline(limit("−τ_max", -tau));
        }
        (PlotKind::Gamma, robot) => {
            if s.controller.kind == ControllerKind::Oscillator {
                plot.hline(limit("Γ", s.controller.gamma));
            }
            if let RobotConfig::SkidSteer(r) = robot {
                let model = crate::robot::SkidSteerModel::new(r, &s.terrain);
                plot.hline(
                    HLine::new("Γ_max (B10)", model.gamma_max())
                        .color(palette::PURPLE)
                        .width(1.0),
                );
            }
        }
        _ => {}
    }
}

/// Draws the enabled plots over [from, to] seconds, sharing one linked time axis and cursor.
/// A variant's series are drawn dashed in the same colours (the table above names it).
pub fn show(
    ui: &mut egui::Ui,
    kinds: &[PlotKind],
    history: &History,
    variant: Option<&History>,
    scenario: &Scenario,
    from: f64,
    to: f64,
) {
    let link = egui::Id::unique("skidpad time axis");
    let count = kinds.len().max(1) as f32;
    let height = ((ui.available_height() - 28.0 * count) / count).max(90.0);
    let columns = (ui.available_width() * ui.pixels_per_point()).max(50.0) as usize;
    for &kind in kinds {
        ui.label(egui::RichText::new(kind.title()).strong());
        Plot::new(kind.title())
            .height(height)
            .legend(Legend::default())
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_label("t [s]")
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .include_x(from)
            .include_x(to)
            .show(ui, |plot| {
                plot.set_plot_bounds_x(from..=to);
                guides(kind, scenario, plot);
                if kind == PlotKind::Kinematic {
                    let flags =
                        history.decimate(from, to, columns, Series::Column(C::TractionFlag));
                    for (i, (t0, t1)) in flag_intervals(&flags).into_iter().enumerate() {
                        // One legend entry for all the bands.
                        let name = if i == 0 { "traction flag" } else { "" };
                        plot.span(
                            Span::new(name, t0..=t1)
                                .axis(Axis::X)
                                .fill(palette::VERMILLION.gamma_multiply(0.15)),
                        );
                    }
                }
                for (name, quantity, color) in series(kind) {
                    if let Some(other) = variant {
                        let mut points = other.decimate(from, to, columns, quantity);
                        points.retain(|p| p[1].is_finite());
                        if !points.is_empty() {
                            plot.line(
                                Line::new(format!("{name} variant"), PlotPoints::from(points))
                                    .color(color)
                                    .width(2.0)
                                    .style(egui_plot::LineStyle::dashed_dense()),
                            );
                        }
                    }
                    let mut points = history.decimate(from, to, columns, quantity);
                    points.retain(|p| p[1].is_finite());
                    if !points.is_empty() {
                        plot.line(
                            Line::new(name, PlotPoints::from(points))
                                .color(color)
                                .width(2.0),
                        );
                    }
                }
            });
    }
}
