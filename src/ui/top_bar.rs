//! The top bar: scenario name, playback, speed, time, real-time factor and status.

use egui::{RichText, Ui};

use crate::render::palette;
use crate::sim::{SPEED_FACTORS, Session, Speed, Status};

/// Draws the bar; `tune` is whether the Tune panel is open.
pub fn show(ui: &mut Ui, session: &mut Session, tune: &mut bool) {
    ui.horizontal_centered(|ui| {
        ui.label(RichText::new("skidpad").strong());
        ui.label(format!("· {}", session.scenario.name));
        ui.separator();
        let play = if session.playing { "Pause" } else { "Play" };
        if ui.button(play).on_hover_text("space").clicked() {
            session.toggle_play();
        }
        if ui.button("Step").on_hover_text("right arrow key").clicked() {
            session.step_once();
        }
        if ui.button("Reset").on_hover_text("R").clicked() {
            session.reset();
        }
        ui.toggle_value(tune, "Tune")
            .on_hover_text("T: find gains that hold across friction and noise (model.md L)");
        ui.separator();
        let label = match session.speed {
            Speed::Factor(f) => format!("{f}×"),
            Speed::Fastest => "fastest".to_string(),
        };
        egui::ComboBox::from_id_salt("speed")
            .selected_text(label)
            .show_ui(ui, |ui| {
                for f in SPEED_FACTORS {
                    ui.selectable_value(&mut session.speed, Speed::Factor(f), format!("{f}×"));
                }
                ui.selectable_value(&mut session.speed, Speed::Fastest, "as fast as possible");
            });
        ui.separator();
        ui.monospace(format!("t = {:8.3} s", session.time()));
        // Time travel: release the slider to go back (or forward again) to that moment.
        let horizon = session.horizon().max(session.scenario.dt);
        let mut t = session.time();
        let response = ui
            .add(egui::Slider::new(&mut t, 0.0..=horizon).show_value(false))
            .on_hover_text("timeline: drag and release to travel back to that moment");
        if response.drag_stopped() || (response.changed() && !response.dragged()) {
            session.seek(t);
        }
        // The real-time factor is measured while playing; a paused or headless frame has none.
        let rtf = if session.measured_rtf > 0.0 {
            format!("RTF {:6.2}×", session.measured_rtf)
        } else {
            "RTF    –  ".to_string()
        };
        ui.monospace(rtf)
            .on_hover_text("real-time factor: simulated seconds per wall-clock second");
        ui.separator();
        let (text, color) = match &session.status {
            Status::Running => ("running".to_string(), palette::GREEN),
            Status::Paused => ("paused".to_string(), palette::ORANGE),
            Status::Finished => ("finished".to_string(), palette::BLUE),
            Status::Diverged(why) => (format!("{why}: press R to reset"), palette::VERMILLION),
        };
        ui.label(RichText::new(text).color(color).strong());
    });
}
