//! The left panel: scenario, controller gains, terrain and view settings. Every change becomes
//! a `key=value` edit that the session validates and applies at the next step.

use std::ops::RangeInclusive;

use egui::Ui;

use super::{PaintTool, UiState};
use crate::app::Session;
use crate::control::{DEFAULT_LAMBDA, DEFAULT_OMEGA_O, KanayamaGains, OscillatorGains};
use crate::plant::rapier::DEFAULT_K_F;
use crate::robot::SEED_K_F;
use crate::scenario::{
    BUILTIN, ControllerKind, PatchConfig, PlantKind, RobotConfig, controllers_for,
};

/// One oscillator gain's slider: key, value, range, unit, tooltip, logarithmic.
struct Gain {
    key: &'static str,
    value: f64,
    range: RangeInclusive<f64>,
    unit: &'static str,
    tip: &'static str,
    log: bool,
}

impl Gain {
    fn new(
        key: &'static str,
        value: f64,
        range: RangeInclusive<f64>,
        unit: &'static str,
        tip: &'static str,
    ) -> Self {
        Self {
            key,
            value,
            range,
            unit,
            tip,
            log: false,
        }
    }

    fn log(self) -> Self {
        Self { log: true, ..self }
    }
}

/// A labelled slider with unit and tooltip; returns the new value when the user changed it.
fn slider(
    ui: &mut Ui,
    label: &str,
    value: f64,
    range: RangeInclusive<f64>,
    unit: &str,
    tip: &str,
    log: bool,
) -> Option<f64> {
    let mut v = value;
    let response = ui
        .add(
            egui::Slider::new(&mut v, range)
                .text(label)
                .suffix(unit)
                .logarithmic(log)
                .clamping(egui::SliderClamping::Always),
        )
        .on_hover_text(tip);
    (response.changed() && v.is_finite() && v != value).then_some(v)
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
    format!("[{}]", items.join(", "))
}

/// The `terrain.patches=[…]` edit that sets the whole patch list.
pub fn patches_edit(patches: &[PatchConfig]) -> String {
    let value = toml::Value::try_from(patches)
        .map(|v| v.to_string())
        .unwrap_or_else(|_| "[]".to_string());
    format!("terrain.patches={value}")
}

/// Draws the panel.
pub fn show(ui: &mut Ui, state: &mut UiState, session: &mut Session) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        scenario_section(ui, state, session);
        ui.separator();
        controller_section(ui, session);
        ui.separator();
        compare_section(ui, state, session);
        ui.separator();
        terrain_section(ui, state, session);
        ui.separator();
        view_section(ui, state, session);
    });
}

fn scenario_section(ui: &mut Ui, state: &mut UiState, session: &mut Session) {
    ui.heading("Scenario");
    let current = session.scenario.name.clone();
    egui::ComboBox::from_id_salt("scenario")
        .selected_text(&current)
        .width(ui.available_width() - 8.0)
        .show_ui(ui, |ui| {
            for (name, _) in BUILTIN {
                if ui.selectable_label(*name == current, *name).clicked() {
                    state.load_request = Some(name.to_string());
                }
            }
        });
    if !session.scenario.description.is_empty() {
        ui.label(egui::RichText::new(&session.scenario.description).small());
    }
    if !session.scenario.lesson.is_empty() {
        egui::Frame::group(ui.style())
            .fill(crate::render::palette::YELLOW.gamma_multiply(0.25))
            .show(ui, |ui| {
                ui.label(egui::RichText::new("Lesson").strong());
                ui.label(&session.scenario.lesson);
            });
    }
    ui.horizontal(|ui| {
        ui.label("save as");
        ui.text_edit_singleline(&mut state.save_path);
    });
    ui.horizontal(|ui| {
        if ui.button("Save TOML").clicked() {
            state.message = Some(save_scenario(session, &state.save_path));
        }
        if ui
            .button("Save session")
            .on_hover_text("the scenario with every edit, for replay")
            .clicked()
        {
            let path = state.save_path.replace(".toml", ".session.toml");
            state.message = Some(save_session(session, &path));
        }
        if ui.button("Export CSV").clicked() {
            let path = state.save_path.replace(".toml", ".csv");
            state.message = Some(export_csv(session, &path));
        }
        if ui.button("Screenshot (F12)").clicked() {
            state.screenshot_request = true;
        }
    });
    if session.reset_needed {
        ui.colored_label(
            crate::render::palette::VERMILLION,
            "Some edits change the robot or the start: press Reset (R) to apply them.",
        );
    }
}

/// Writes the scenario with its edits; the message says where or why not.
pub fn save_scenario(session: &Session, path: &str) -> String {
    match session.scenario_toml() {
        Ok(text) => match std::fs::write(path, text) {
            Ok(()) => format!("saved {path}"),
            Err(e) => format!("cannot save {path}: {e}"),
        },
        Err(e) => format!("cannot save: {e}"),
    }
}

/// Writes the session record (start, edits, end time), which `skidpad replay` runs bit for bit.
pub fn save_session(session: &Session, path: &str) -> String {
    match session.record().to_toml() {
        Ok(text) => match std::fs::write(path, text) {
            Ok(()) => format!("saved the session to {path}"),
            Err(e) => format!("cannot save {path}: {e}"),
        },
        Err(e) => format!("cannot save: {e}"),
    }
}

/// Writes the telemetry so far as CSV.
pub fn export_csv(session: &Session, path: &str) -> String {
    let write = || -> Result<(), Box<dyn std::error::Error>> {
        let file = std::fs::File::create(path)?;
        let mut w = crate::sim::CsvWriter::new(std::io::BufWriter::new(file))?;
        for row in session.history().rows() {
            w.write(&row)?;
        }
        w.flush()?;
        Ok(())
    };
    let first = session.history().first_full_time().unwrap_or(0.0);
    match write() {
        Ok(()) if first > 0.0 => format!(
            "exported {} rows from t = {first:.1} s to {path} (older rows are kept only for the \
             plots; `skidpad run --csv` writes the whole run)",
            session.history().len()
        ),
        Ok(()) => format!("exported {} rows to {path}", session.history().len()),
        Err(e) => format!("cannot export {path}: {e}"),
    }
}

fn controller_section(ui: &mut Ui, session: &mut Session) {
    ui.heading("Controller");
    let s = session.scenario.clone();
    let kinds = controllers_for(&s.robot, s.plant.kind);
    egui::ComboBox::from_id_salt("controller kind")
        .selected_text(s.controller.kind.name())
        .show_ui(ui, |ui| {
            for &kind in kinds {
                if ui
                    .selectable_label(kind == s.controller.kind, kind.name())
                    .clicked()
                {
                    session.edit(format!("controller.kind={}", kind.name()));
                }
            }
        });
    let c = &s.controller;
    let mut edits = Vec::new();
    match c.kind {
        ControllerKind::Geso | ControllerKind::ComputedTorque | ControllerKind::Kanayama => {
            let mut k = KanayamaGains::from_config(c).0;
            let tips = [
                "(A29): v_c = v_r cos e3 + k1 e1",
                "(A29): lateral gain",
                "(A29): heading gain",
            ];
            let ranges = [0.0..=20.0, 0.0..=200.0, 0.0..=50.0];
            let mut changed = false;
            for i in 0..3 {
                if let Some(v) = slider(
                    ui,
                    &format!("k{}", i + 1),
                    k[i],
                    ranges[i].clone(),
                    "",
                    tips[i],
                    false,
                ) {
                    k[i] = v;
                    changed = true;
                }
            }
            if changed {
                edits.push(format!("controller.k={}", list(&k)));
            }
        }
        _ => {}
    }
    if matches!(
        c.kind,
        ControllerKind::Geso | ControllerKind::ComputedTorque
    ) {
        let mut lambda = c.lambda.unwrap_or(DEFAULT_LAMBDA);
        let mut changed = false;
        for (i, name) in ["λ_v", "λ_ω"].iter().enumerate() {
            if let Some(v) = slider(
                ui,
                name,
                lambda[i],
                0.5..=200.0,
                " 1/s",
                "(A36): velocity-loop pole",
                true,
            ) {
                lambda[i] = v;
                changed = true;
            }
        }
        if changed {
            edits.push(format!("controller.lambda={}", list(&lambda)));
        }
    }
    if c.kind == ControllerKind::Geso {
        let limit = (1.0 / s.dt).min(1000.0);
        let w = c.omega_o.unwrap_or(DEFAULT_OMEGA_O);
        if let Some(v) = slider(
            ui,
            "ω_o",
            w,
            1.0..=limit,
            " rad/s",
            "(A34): observer bandwidth; ω_o·dt ≤ 1",
            true,
        ) {
            edits.push(format!("controller.omega_o={v}"));
        }
    }
    if c.kind == ControllerKind::Oscillator {
        let g = OscillatorGains::from_config(c);
        let rows = [
            Gain::new("k1", g.k1, 0.1..=20.0, " 1/s", "(B25): decay of z*"),
            Gain::new("k2", g.k2, 0.1..=20.0, " 1/s", "(B28): decay of z3"),
            Gain::new(
                "rho",
                g.rho,
                0.0..=5.0,
                " m/s",
                "(B28): disturbance bound ρ",
            ),
            Gain::new("eps3", g.eps3, 0.001..=5.0, "", "(B28): ε3").log(),
            Gain::new(
                "gamma",
                g.gamma,
                0.5..=100.0,
                " m/s²",
                "(B34): limit Γ on |v_x ω|",
            )
            .log(),
        ];
        for gain in rows {
            if let Some(v) = slider(
                ui, gain.key, gain.value, gain.range, gain.unit, gain.tip, gain.log,
            ) {
                edits.push(format!("controller.{}={v}", gain.key));
            }
        }
        let pairs = [
            (
                "phi0",
                "φ0",
                g.phi0,
                0.0..=5.0,
                "(B30): initial oscillator amplitudes",
            ),
            (
                "alpha",
                "α",
                g.alpha,
                0.0..=5.0,
                "(B30): amplitude decay rates [1/s]",
            ),
            ("eps", "ε", g.eps, 0.001..=1.0, "(B30): final amplitudes"),
        ];
        for (key, symbol, mut value, range, tip) in pairs {
            let mut changed = false;
            for (i, v) in value.iter_mut().enumerate() {
                let label = format!("{symbol}{}", i + 1);
                if let Some(new) = slider(ui, &label, *v, range.clone(), "", tip, false) {
                    *v = new;
                    changed = true;
                }
            }
            if changed {
                edits.push(format!("controller.{key}={}", list(&value)));
            }
        }
        let mut vs = g.velocity_scaling;
        if ui.checkbox(&mut vs, "velocity scaling (B35)").changed() {
            edits.push(format!("controller.velocity_scaling={vs}"));
        }
        let mut ts = g.time_scaling;
        if ui.checkbox(&mut ts, "time scaling (B36)").changed() {
            edits.push(format!("controller.time_scaling={ts}"));
        }
    }
    if c.kind == ControllerKind::OpenLoop {
        let mut value = c.value.unwrap_or([0.0, 0.0]);
        let mut changed = false;
        for (i, name) in ["right / v", "left / ω"].iter().enumerate() {
            if let Some(v) = slider(
                ui,
                name,
                value[i],
                -250.0..=250.0,
                "",
                "open-loop output: torque [N m] or velocity",
                false,
            ) {
                value[i] = v;
                changed = true;
            }
        }
        if changed {
            edits.push(format!("controller.value={}", list(&value)));
        }
    }
    if s.plant.kind == PlantKind::Rapier
        && matches!(
            c.kind,
            ControllerKind::Oscillator | ControllerKind::Kanayama | ControllerKind::OpenLoop
        )
    {
        servo_section(ui, &s.servo, &mut edits);
    }
    for edit in edits {
        session.edit(edit);
    }
    if let Some(error) = &session.edit_error {
        ui.colored_label(crate::render::palette::VERMILLION, error);
    }
}

/// The velocity servo's rate limiter (SPEC E), for velocity-level controllers on the rapier plant.
fn servo_section(ui: &mut Ui, servo: &crate::scenario::ServoConfig, edits: &mut Vec<String>) {
    ui.label(egui::RichText::new("velocity servo (SPEC E)").strong());
    let mut limiter = servo.rate_limiter.unwrap_or(true);
    if ui.checkbox(&mut limiter, "rate limiter (E2)").changed() {
        edits.push(format!("servo.rate_limiter={limiter}"));
    }
    let a = servo.a_max.unwrap_or(crate::control::DEFAULT_A_MAX);
    if let Some(v) = slider(
        ui,
        "a_max",
        a,
        0.1..=50.0,
        " m/s²",
        "(E2): acceleration limit",
        true,
    ) {
        edits.push(format!("servo.a_max={v}"));
    }
    let alpha = servo.alpha_max.unwrap_or(crate::control::DEFAULT_ALPHA_MAX);
    if let Some(v) = slider(
        ui,
        "α_max",
        alpha,
        1.0..=500.0,
        " rad/s²",
        "(E2): yaw-acceleration limit",
        true,
    ) {
        edits.push(format!("servo.alpha_max={v}"));
    }
}

/// Side by side: a second robot with other values, in its own world.
fn compare_section(ui: &mut Ui, state: &mut UiState, session: &mut Session) {
    ui.heading("Compare");
    ui.horizontal(|ui| {
        ui.label("variant");
        ui.text_edit_singleline(&mut state.compare)
            .on_hover_text("key=value overrides, separated by ';', e.g. controller.omega_o=10");
    });
    ui.horizontal(|ui| {
        if ui
            .button("Compare")
            .on_hover_text("restart both robots from t = 0")
            .clicked()
        {
            let overrides: Vec<String> = state
                .compare
                .split(';')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            if let Err(e) = session.compare(overrides) {
                session.edit_error = Some(e.to_string());
            }
        }
        if session.variant().is_some() && ui.button("Stop comparing").clicked() {
            session.stop_comparing();
        }
    });
    if let Some(v) = session.variant() {
        ui.colored_label(crate::app::VARIANT_COLOR, format!("variant: {}", v.label()));
        if let Some(why) = &v.diverged {
            ui.colored_label(crate::render::palette::VERMILLION, format!("variant {why}"));
        }
    }
}

fn terrain_section(ui: &mut Ui, state: &mut UiState, session: &mut Session) {
    ui.heading("Terrain");
    let t = session.scenario.terrain.clone();
    if let Some(v) = slider(
        ui,
        "μ ground",
        t.mu,
        0.0..=2.0,
        "",
        "friction coefficient outside the patches",
        false,
    ) {
        session.edit(format!("terrain.mu={v}"));
    }
    let default_k_f = match (&session.scenario.plant.kind, &session.scenario.robot) {
        (PlantKind::Rapier, _) => DEFAULT_K_F,
        (PlantKind::Ideal, RobotConfig::SkidSteer(_)) => SEED_K_F,
        (PlantKind::Ideal, RobotConfig::DiffDrive(_)) => DEFAULT_K_F,
    };
    if let Some(v) = slider(
        ui,
        "k_f",
        t.k_f.unwrap_or(default_k_f),
        1.0..=1000.0,
        " s/m",
        "(D4): smoothing of tanh(k_f s)",
        true,
    ) {
        session.edit(format!("terrain.k_f={v}"));
    }
    let mut patches = t.patches.clone();
    let mut changed = false;
    let mut remove = None;
    for (i, patch) in patches.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            let mu = match patch {
                PatchConfig::Rect { mu, .. }
                | PatchConfig::Circle { mu, .. }
                | PatchConfig::Polygon { mu, .. } => mu,
            };
            if let Some(v) = slider(
                ui,
                &format!("μ patch {}", i + 1),
                *mu,
                0.0..=2.0,
                "",
                "friction inside this patch",
                false,
            ) {
                *mu = v;
                changed = true;
            }
            if ui
                .small_button("delete")
                .on_hover_text("delete this patch")
                .clicked()
            {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        patches.remove(i);
        changed = true;
    }
    if changed {
        session.edit(patches_edit(&patches));
    }
    ui.horizontal(|ui| {
        ui.label("paint");
        ui.selectable_value(&mut state.paint, PaintTool::None, "off");
        ui.selectable_value(&mut state.paint, PaintTool::Rect, "rect");
        ui.selectable_value(&mut state.paint, PaintTool::Circle, "circle");
    });
    if state.paint != PaintTool::None {
        ui.add(egui::Slider::new(&mut state.paint_mu, 0.0..=2.0).text("μ of new patch"));
        ui.label(egui::RichText::new("drag in the scene to paint").small());
    }
    if session.scenario.plant.kind == PlantKind::Ideal && !t.patches.is_empty() {
        ui.label("patches act on the rapier plant only");
    }
}

fn view_section(ui: &mut Ui, state: &mut UiState, session: &mut Session) {
    ui.heading("View");
    ui.checkbox(&mut state.layers.trail, "trail");
    ui.checkbox(&mut state.layers.icr, "ICR");
    ui.checkbox(&mut state.layers.forces, "friction forces");
    ui.horizontal(|ui| {
        ui.checkbox(&mut session.follow, "follow (F)");
        if ui.button("fit").clicked() {
            state.fit_request = true;
        }
    });
    ui.add(egui::Slider::new(&mut state.ui_scale, 0.75..=2.5).text("UI scale"));
}
