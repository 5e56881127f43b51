//! The stacked live plots: one shared time axis, min/max decimation per pixel column, units on
//! every axis.

use egui::Color32;
use egui_plot::{Axis, AxisHints, HLine, Line, MarkerShape, Plot, PlotPoints, Points, Span};

use crate::render::palette;
use crate::render::ticks;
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
    /// The wheels' friction law against slip, with each wheel's operating point (D4), (K3).
    FrictionLaw,
}

impl PlotKind {
    /// Every plot, top to bottom.
    pub const ALL: [PlotKind; 9] = [
        Self::TrackingError,
        Self::Icr,
        Self::Disturbance,
        Self::Torque,
        Self::Gamma,
        Self::Slip,
        Self::Velocity,
        Self::Kinematic,
        Self::FrictionLaw,
    ];

    /// Its name: on its toggle button, in a scenario's `[view] plots` and in `shot --plots`.
    pub fn name(self) -> &'static str {
        crate::scenario::VIEW_PLOTS[self as usize]
    }

    /// The plot a view names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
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
            Self::FrictionLaw => "friction law: force share |F| / μN against slip, wheels now",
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
        PlotKind::FrictionLaw => Vec::new(),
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

/// The range x_ICR is drawn in [m]: wide enough around the axle band to see it, so that the
/// spikes of an undefined ICR (ω → 0) do not flatten it; samples beyond are marked at the edge.
fn icr_range(s: &Scenario) -> f64 {
    match &s.robot {
        RobotConfig::SkidSteer(r) => (4.0 * r.a.max(r.b)).max(0.15),
        RobotConfig::DiffDrive(_) => 0.5,
    }
}

/// Limits are drawn once the data come within this share of them.
const NEAR_LIMIT: f64 = 0.5;

/// The text size of a plot's legend [points].
const LEGEND_SIZE: f32 = 12.0;

/// A reference line or band of a plot: its legend name, colour and where it sits.
struct Guide {
    name: &'static str,
    color: Color32,
    at: GuideAt,
}

/// Where a guide is drawn.
enum GuideAt {
    /// A horizontal line at this value, dashed where `dashed`.
    Line { y: f64, dashed: bool },
    /// A shaded band of values.
    Band(f64, f64),
}

/// The reference lines and bands of a plot, from the scenario; `extent` is the largest |value|
/// of the data shown. They are named in the legend above the plot, never inside it.
fn guides(kind: PlotKind, s: &Scenario, extent: f64) -> Vec<Guide> {
    let line = |name, color, y, dashed| Guide {
        name,
        color,
        at: GuideAt::Line { y, dashed },
    };
    match (kind, &s.robot) {
        (PlotKind::Icr, RobotConfig::SkidSteer(r)) => vec![Guide {
            name: "shaded: between the axles (−a, b)",
            color: palette::GREEN,
            at: GuideAt::Band(-r.a, r.b),
        }],
        (PlotKind::Icr, RobotConfig::DiffDrive(_)) => {
            vec![line("the axle", palette::GREEN, 0.0, false)]
        }
        (PlotKind::Torque, _) => {
            // Scaled to the data: the limits only where the torques come near them.
            let tau = s.robot.drive_train().tau_stall;
            if extent >= NEAR_LIMIT * tau {
                vec![
                    line("±τ_max", palette::INK, tau, true),
                    line("", palette::INK, -tau, true),
                ]
            } else {
                Vec::new()
            }
        }
        (PlotKind::Gamma, robot) => {
            let mut out = Vec::new();
            if s.controller.kind == ControllerKind::Oscillator {
                out.push(line("Γ", palette::INK, s.controller.gamma, true));
            }
            if let RobotConfig::SkidSteer(r) = robot {
                let model = crate::robot::SkidSteerModel::new(r, &s.terrain);
                out.push(line(
                    "Γ_max (B10)",
                    palette::PURPLE,
                    model.gamma_max(),
                    false,
                ));
            }
            out
        }
        _ => Vec::new(),
    }
}

/// Draws `guides` into a plot, unnamed: the legend above the plot names them.
fn draw_guides(guides: &[Guide], plot: &mut egui_plot::PlotUi) {
    for g in guides {
        match g.at {
            GuideAt::Line { y, dashed } => {
                let line = HLine::new("", y).color(g.color).width(1.5);
                plot.hline(if dashed {
                    line.style(egui_plot::LineStyle::dashed_loose())
                } else {
                    line
                });
            }
            GuideAt::Band(lo, hi) => plot.span(
                Span::new("", lo..=hi)
                    .axis(Axis::Y)
                    .fill(g.color.gamma_multiply(0.15)),
            ),
        }
    }
}

/// One drawn series: its points over the window, split into those in range and those clamped.
struct Trace {
    name: &'static str,
    color: Color32,
    variant: bool,
    points: Vec<[f64; 2]>,
    off_scale: Vec<[f64; 2]>,
}

/// The traces of a plot: base and variant series, decimated; with `clamp` each value beyond
/// ±clamp is moved to the edge and marked.
fn traces(
    kind: PlotKind,
    history: &History,
    variant: Option<&History>,
    window: (f64, f64, usize),
    clamp: Option<f64>,
) -> Vec<Trace> {
    let (from, to, columns) = window;
    let mut out = Vec::new();
    for (name, quantity, color) in series(kind) {
        for (source, is_variant) in [(variant, true), (Some(history), false)] {
            let Some(source) = source else { continue };
            let mut points = source.decimate(from, to, columns, quantity);
            points.retain(|p| p[1].is_finite());
            let mut off_scale = Vec::new();
            if let Some(limit) = clamp {
                for p in &mut points {
                    if p[1].abs() > limit {
                        p[1] = p[1].signum() * limit;
                        off_scale.push(*p);
                    }
                }
            }
            out.push(Trace {
                name,
                color,
                variant: is_variant,
                points,
                off_scale,
            });
        }
    }
    out
}

/// The legend above a plot, where it covers no data: one coloured entry per series (a series
/// without data is greyed), one per reference line or band, and how a variant is drawn.
fn legend_row(ui: &mut egui::Ui, traces: &[Trace], guides: &[Guide], notes: &[&str]) {
    let entry = |ui: &mut egui::Ui, text: String, color: Color32| {
        ui.label(egui::RichText::new(text).color(color).size(LEGEND_SIZE));
    };
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 10.0;
        for t in traces.iter().filter(|t| !t.variant) {
            let color = if t.points.is_empty() {
                ui.visuals().weak_text_color()
            } else {
                t.color
            };
            entry(ui, format!("— {}", t.name), color);
        }
        for g in guides.iter().filter(|g| !g.name.is_empty()) {
            let mark = match g.at {
                GuideAt::Line { dashed: true, .. } => "- -",
                GuideAt::Line { dashed: false, .. } => "—",
                GuideAt::Band(..) => "",
            };
            entry(ui, format!("{mark} {}", g.name).trim().to_string(), g.color);
        }
        let weak = ui.visuals().text_color();
        for note in notes {
            entry(ui, (*note).to_string(), weak);
        }
        if traces.iter().any(|t| !t.off_scale.is_empty()) {
            entry(ui, "triangles at the edge: off scale".to_string(), weak);
        }
    });
}

/// Width reserved for the value labels, so that every plot of a stack starts at the same left
/// edge [px].
const VALUE_AXIS_WIDTH: f32 = 52.0;

/// What the plots draw from.
pub struct Sources<'a> {
    /// The run's telemetry.
    pub history: &'a History,
    /// A comparison's telemetry, drawn dashed.
    pub variant: Option<&'a History>,
    /// The scenario that runs.
    pub scenario: &'a Scenario,
    /// The wheels now, for the friction-law plot.
    pub wheels: &'a [crate::plant::WheelState],
}

/// Draws the enabled plots over [from, to] seconds, sharing one linked time axis and cursor.
/// A variant's series are drawn dashed in the same colours (the legend above each plot says so).
/// The friction-law plot has slip, not time, on its axis.
pub fn show(ui: &mut egui::Ui, kinds: &[PlotKind], sources: Sources, from: f64, to: f64) {
    let Sources {
        history,
        variant,
        scenario,
        wheels,
    } = sources;
    let link = egui::Id::unique("skidpad time axis");
    let count = kinds.len().max(1) as f32;
    let height = ((ui.available_height() - 46.0 * count) / count).max(90.0);
    let columns = (ui.available_width() * ui.pixels_per_point()).max(50.0) as usize;
    for &kind in kinds {
        if kind == PlotKind::FrictionLaw {
            ui.label(egui::RichText::new(kind.title()).strong());
            super::law_plot::show(ui, &scenario.terrain, wheels, height);
            continue;
        }
        let clamp = (kind == PlotKind::Icr).then(|| icr_range(scenario));
        let traces = traces(kind, history, variant, (from, to, columns), clamp);
        let extent = traces
            .iter()
            .flat_map(|t| t.points.iter().map(|p| p[1].abs()))
            .fold(0.0, f64::max);
        ui.label(egui::RichText::new(kind.title()).strong());
        let guides = guides(kind, scenario, extent);
        let mut notes = Vec::new();
        if variant.is_some() {
            notes.push("solid: base, dashed: variant");
        }
        if kind == PlotKind::Kinematic {
            notes.push("shaded: the traction flag is up");
        }
        legend_row(ui, &traces, &guides, &notes);
        let x_labels = ticks::X.hide_below;
        let y_labels = ticks::Y.hide_below;
        let plot = Plot::new(kind.title())
            .height(height)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label("t [s]")
                    .label_spacing(x_labels..=x_labels + 8.0),
            ])
            .custom_y_axes(vec![
                AxisHints::new_y().label_spacing(y_labels..=y_labels + 4.0),
            ])
            .y_axis_min_width(VALUE_AXIS_WIDTH);
        ticks::fixed_axes(plot)
            .include_x(from)
            .include_x(to)
            .show(ui, |plot| {
                plot.set_plot_bounds_x(from..=to);
                if let Some(limit) = clamp {
                    plot.set_plot_bounds_y(-limit * 1.05..=limit * 1.05);
                }
                draw_guides(&guides, plot);
                if kind == PlotKind::Kinematic {
                    let flags =
                        history.decimate(from, to, columns, Series::Column(C::TractionFlag));
                    for (t0, t1) in flag_intervals(&flags) {
                        plot.span(
                            Span::new("", t0..=t1)
                                .axis(Axis::X)
                                .fill(palette::VERMILLION.gamma_multiply(0.15)),
                        );
                    }
                }
                for t in traces {
                    let label = if t.variant {
                        format!("{} variant", t.name)
                    } else {
                        t.name.to_string()
                    };
                    if !t.off_scale.is_empty() {
                        let (up, down): (Vec<[f64; 2]>, Vec<[f64; 2]>) =
                            t.off_scale.iter().partition(|p| p[1] > 0.0);
                        for (points, shape) in [(up, MarkerShape::Up), (down, MarkerShape::Down)] {
                            plot.points(
                                Points::new(format!("{label} off scale"), points)
                                    .shape(shape)
                                    .filled(true)
                                    .radius(3.0)
                                    .color(t.color),
                            );
                        }
                    }
                    if t.points.is_empty() {
                        continue;
                    }
                    let line = Line::new(label, PlotPoints::from(t.points))
                        .color(t.color)
                        .width(2.0);
                    plot.line(if t.variant {
                        line.style(egui_plot::LineStyle::dashed_dense())
                    } else {
                        line
                    });
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gamma_plot_names_its_limits_apart_from_the_measured_series() {
        let s = crate::scenario::load("seed001_gamma40", &[]).unwrap();
        let guides = guides(PlotKind::Gamma, &s, 50.0);
        let names: Vec<&str> = guides.iter().map(|g| g.name).collect();
        assert_eq!(names, ["Γ", "Γ_max (B10)"]);
        let measured = series(PlotKind::Gamma)
            .iter()
            .map(|(_, _, color)| *color)
            .collect::<Vec<_>>();
        for g in &guides {
            assert!(
                !measured.contains(&g.color),
                "{} drawn in a series' colour",
                g.name
            );
        }
        // The axle band of x_ICR is named in the legend too.
        let icr = guides_names(PlotKind::Icr, &s);
        assert_eq!(icr, ["shaded: between the axles (−a, b)"]);
    }

    fn guides_names(kind: PlotKind, s: &Scenario) -> Vec<&'static str> {
        guides(kind, s, 0.0).iter().map(|g| g.name).collect()
    }

    #[test]
    fn every_plot_has_the_view_name_of_its_place() {
        assert_eq!(PlotKind::ALL.len(), crate::scenario::VIEW_PLOTS.len());
        for kind in PlotKind::ALL {
            assert_eq!(PlotKind::from_name(kind.name()), Some(kind));
        }
    }
}
