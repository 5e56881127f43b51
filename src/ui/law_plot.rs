//! The friction-law plot: the wheels' law as μ-normalised force against slip, with each wheel's
//! operating point moving on it live (docs/model.md D and K).
//! - Law `slip`: |F| / μN = tanh((C/μ)|σ|) against |σ| = |s| / V, one curve per μ under a wheel.
//! - Law `tanh`: |F| / μN = tanh(k_f |s|) against |s| [m/s], the same curve for every μ.
//! - Law `peak`: |F| / μ_peak N = μ(|σ|) / μ_peak of (N3), one curve per surface under a wheel,
//!   so that a wheel past its peak sits on the falling side.

use egui::Color32;
use egui_plot::{AxisHints, Line, Plot, PlotPoints, Points};

use crate::plant::WheelState;
use crate::render::{palette, ticks};
use crate::scenario::{FrictionLawKind, Surface, TerrainConfig};

/// Points along each curve.
const CURVE_POINTS: usize = 120;

/// The colour of wheel `i`, as the slip plot draws its ζ_i.
fn wheel_color(i: usize) -> Color32 {
    [
        palette::ORANGE,
        palette::BLUE,
        palette::GREEN,
        palette::VERMILLION,
    ][i % 4]
}

/// A wheel's operating point (slip on the plot's axis, |F| / μN), where it carries load.
pub fn operating_point(law: FrictionLawKind, wheel: &WheelState) -> Option<[f64; 2]> {
    let (force, capacity, slip) = (wheel.force?, wheel.capacity?, wheel.slip_velocity?);
    if capacity <= 0.0 {
        return None;
    }
    let slip = slip[0].hypot(slip[1]);
    let x = match law {
        FrictionLawKind::Tanh => slip,
        FrictionLawKind::Slip | FrictionLawKind::Peak => slip / wheel.reference_speed?,
    };
    Some([x, force[0].hypot(force[1]) / capacity])
}

/// |F| / μN of the law at slip `x` (|σ| or |s|) on `surface` (μN: its μ_peak N).
pub fn normalised_force(terrain: &TerrainConfig, surface: &Surface, x: f64) -> f64 {
    let mu = surface.mu_peak;
    match terrain.law {
        FrictionLawKind::Tanh => (terrain.k_f * x).tanh(),
        _ if mu <= 0.0 => 0.0,
        FrictionLawKind::Slip => (surface.stiffness / mu * x).tanh(),
        FrictionLawKind::Peak => surface.curve(x) / mu,
    }
}

/// The distinct surfaces under the wheels, in the order of the wheels (one curve each for laws
/// `slip` and `peak`).
fn distinct_surfaces(wheels: &[WheelState]) -> Vec<Surface> {
    let mut out: Vec<Surface> = Vec::new();
    for surface in wheels.iter().filter_map(|w| w.surface) {
        if !out.contains(&surface) {
            out.push(surface);
        }
    }
    out
}

/// How a curve is named in the legend: its μ, and under `peak` its sliding μ.
fn curve_name(law: FrictionLawKind, s: &Surface) -> String {
    match law {
        FrictionLawKind::Tanh => "law".to_string(),
        FrictionLawKind::Slip => format!("μ = {}", s.mu_peak),
        FrictionLawKind::Peak => format!("μ = {}, μ_slide = {}", s.mu_peak, s.mu_slide),
    }
}

/// Draws the plot, `height` points tall.
pub fn show(ui: &mut egui::Ui, terrain: &TerrainConfig, wheels: &[WheelState], height: f32) {
    let law = terrain.law;
    let points: Vec<Option<[f64; 2]>> = wheels.iter().map(|w| operating_point(law, w)).collect();
    let curves = match law {
        FrictionLawKind::Tanh => vec![terrain.bare_surface(terrain.mu)],
        _ => distinct_surfaces(wheels),
    };
    // Wide enough to see the curve bend over (tanh(3) = 0.995), a peak fall to its sliding
    // value, and every wheel's point.
    let bend = curves
        .iter()
        .map(|s| match law {
            FrictionLawKind::Tanh => 3.0 / terrain.k_f,
            FrictionLawKind::Slip => 3.0 * s.mu_peak.max(0.05) / s.stiffness,
            FrictionLawKind::Peak if s.mu_slide < s.mu_peak && s.onset() < 1.0 => 1.1,
            FrictionLawKind::Peak => 3.0 * s.mu_peak.max(0.05) / s.stiffness,
        })
        .fold(0.0, f64::max);
    let reach = points.iter().flatten().map(|p| p[0]).fold(0.0, f64::max);
    let x_max = bend.max(1.1 * reach).max(1e-9);
    let (x_label, law_text) = match law {
        FrictionLawKind::Tanh => (
            "|s| slip velocity [m/s]",
            format!("law tanh (D4): tanh(k_f |s|), k_f = {} s/m", terrain.k_f),
        ),
        FrictionLawKind::Slip => {
            let mus: Vec<String> = curves.iter().map(|s| format!("{}", s.mu_peak)).collect();
            (
                "|σ| slip (slip ratio, tan α)",
                format!(
                    "law slip (K3): tanh((C/μ) |σ|), C = {}; curves for μ = {} (steeper: lower μ)",
                    terrain.slip_stiffness,
                    mus.join(", ")
                ),
            )
        }
        FrictionLawKind::Peak => {
            let names: Vec<String> = curves.iter().map(|s| curve_name(law, s)).collect();
            (
                "|σ| slip (slip ratio, tan α)",
                format!(
                    "law peak (N3): rises as the slip law, falls past the peak to μ_slide; \
                     curves for {}",
                    names.join(", ")
                ),
            )
        }
    };
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 10.0;
        ui.label(egui::RichText::new(law_text).size(12.0));
        for (i, p) in points.iter().enumerate() {
            let color = if p.is_some() {
                wheel_color(i)
            } else {
                ui.visuals().weak_text_color()
            };
            ui.label(
                egui::RichText::new(format!("wheel {}", i + 1))
                    .color(color)
                    .size(12.0),
            );
        }
    });
    let x_labels = ticks::X.hide_below;
    let plot = Plot::new("friction law")
        .height(height)
        .custom_x_axes(vec![
            AxisHints::new_x()
                .label(x_label)
                .label_spacing(x_labels..=x_labels + 8.0),
        ])
        .custom_y_axes(vec![AxisHints::new_y().label("|F| / μN")]);
    ticks::fixed_axes(plot)
        .include_x(0.0)
        .include_x(x_max)
        .include_y(0.0)
        .include_y(1.05)
        .show(ui, |plot| {
            plot.set_plot_bounds_x(0.0..=x_max);
            plot.set_plot_bounds_y(0.0..=1.05);
            for surface in &curves {
                let curve: Vec<[f64; 2]> = (0..=CURVE_POINTS)
                    .map(|j| {
                        let x = x_max * j as f64 / CURVE_POINTS as f64;
                        [x, normalised_force(terrain, surface, x)]
                    })
                    .collect();
                plot.line(
                    Line::new(curve_name(law, surface), PlotPoints::from(curve))
                        .color(palette::INK)
                        .width(1.5),
                );
            }
            for (i, p) in points.iter().enumerate() {
                if let Some(p) = p {
                    plot.points(
                        Points::new(format!("wheel {}", i + 1), vec![*p])
                            .filled(true)
                            .radius(5.0)
                            .color(wheel_color(i)),
                    );
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn terrain(law: &str) -> TerrainConfig {
        let s = crate::scenario::load(
            "ssmr_rapier_gamma8",
            &[
                format!("terrain.law={law}"),
                "terrain.slip_stiffness=8".into(),
            ],
        )
        .unwrap();
        s.terrain
    }

    #[test]
    fn the_curves_are_the_laws_of_k3_and_d4() {
        let slip = terrain("slip");
        let half = slip.bare_surface(0.5);
        // (K3): small slip has the slope C / μ, and the curve saturates at 1.
        let x = 1e-6;
        let slope = normalised_force(&slip, &half, x) / x;
        assert!((slope - 8.0 / 0.5).abs() < 1e-6, "{slope}");
        assert!((normalised_force(&slip, &half, 10.0) - 1.0).abs() < 1e-12);
        let tanh = terrain("tanh");
        let slope = normalised_force(&tanh, &half, x) / x;
        assert!((slope - tanh.k_f).abs() < 1e-6 * tanh.k_f, "{slope}");
        // (N3): the same rise, then down to μ_slide / μ_peak = slide_ratio at |σ| = 1.
        let peak = terrain("peak");
        let bare = peak.bare_surface(0.5);
        let slope = normalised_force(&peak, &bare, x) / x;
        assert!((slope - 8.0 / 0.5).abs() < 1e-6, "{slope}");
        let slid = normalised_force(&peak, &bare, 1.0);
        assert!((slid - peak.slide_ratio).abs() < 1e-6, "{slid}");
    }

    #[test]
    fn a_wheel_on_the_curve_sits_at_its_slip_and_force_share() {
        let wheel = WheelState {
            force: Some([0.0, 3.0]),
            capacity: Some(6.0),
            slip_velocity: Some([0.03, -0.04]),
            reference_speed: Some(0.5),
            ..WheelState::default()
        };
        assert_eq!(
            operating_point(FrictionLawKind::Slip, &wheel),
            Some([0.1, 0.5])
        );
        assert_eq!(
            operating_point(FrictionLawKind::Tanh, &wheel),
            Some([0.05, 0.5])
        );
        let unloaded = WheelState {
            capacity: Some(0.0),
            ..wheel
        };
        assert_eq!(operating_point(FrictionLawKind::Slip, &unloaded), None);
        assert_eq!(
            operating_point(FrictionLawKind::Peak, &wheel),
            Some([0.1, 0.5])
        );
    }
}
