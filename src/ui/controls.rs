//! The left panel: scenario, controller gains, terrain and view settings. Every change becomes
//! a `key=value` edit that the session validates and applies at the next step.

use std::ops::RangeInclusive;

use egui::Ui;

use super::{Host, PaintTool, Shared, UiState};
use crate::scenario::params::{self, Applies, MU, Param, Value};
use crate::scenario::{
    BUILTIN, BUILTIN_PREFIX, Kinds, PatchConfig, ReferenceKind, Scenario, controllers_for,
};
use crate::sim::Session;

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
    let suffix = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let response = ui
        .add(
            egui::Slider::new(&mut v, range)
                .text(label)
                .suffix(suffix)
                .logarithmic(log)
                // A value set outside the slider's range (in a file or by --set) shows as it is;
                // validation, not the slider, keeps it inside the table's range.
                .clamping(egui::SliderClamping::Never),
        )
        .on_hover_text(tip);
    (response.changed() && v.is_finite() && v != value).then_some(v)
}

/// The rows of `section` that the window offers for `s`: read by its kinds and its wheel law,
/// and with a slider, a switch or a choice. Rows that need a reset are offered too: their edit
/// waits for R.
pub fn control_rows(s: &Scenario, section: &str) -> Vec<&'static Param> {
    let kinds = Kinds::of(s);
    params::PARAMS
        .iter()
        .filter(|p| p.section() == section && p.belongs(kinds))
        .filter(|p| p.applies(kinds) == Applies::Used && p.read_under(s.terrain.law))
        .filter(|p| {
            p.slider.is_some() || matches!(p.default_for(kinds), Value::Flag(_) | Value::Choice(_))
        })
        .collect()
}

/// The velocity servo (docs/model.md E) runs only where a velocity command meets a plant with a servo.
pub fn servo_runs(s: &Scenario) -> bool {
    let velocity_command = match s.controller.kind.info().output {
        Some(signal) => signal == crate::scenario::Signal::Velocity,
        None => s.controller.signal == Some(crate::scenario::OpenLoopSignal::Velocity),
    };
    velocity_command && Kinds::of(s).plant_uses().servo
}

/// The sliders and switches of one section, generated from the parameter table; each change
/// becomes a `key=value` edit.
/// `values` is `s` as a TOML tree, made once per frame for every section.
fn table_controls(
    ui: &mut Ui,
    s: &Scenario,
    values: &toml::Table,
    section: &str,
    edits: &mut Vec<String>,
) {
    let kinds = Kinds::of(s);
    for p in control_rows(s, section) {
        let tip = p.tooltip(kinds);
        // Reset rows say so where they are drawn, not only in the tooltip.
        let reset_label;
        let label = if p.live {
            p.labels[0]
        } else {
            reset_label = format!("{} (reset)", p.labels[0]);
            &reset_label
        };
        // A unit that differs by element or by mode ("N m or m/s") stays in the tooltip.
        let unit = if p.unit.contains(',') || p.unit.contains(" or ") {
            ""
        } else {
            p.unit
        };
        match (params::lookup(values, p.key), p.slider) {
            (Some(toml::Value::String(current)), _) => {
                let names = p.choices(s);
                ui.horizontal(|ui| {
                    ui.label(label).on_hover_text(&tip);
                    let mut pick = |ui: &mut Ui, name: &str| {
                        let response = ui.selectable_label(current == name, name);
                        if response.on_hover_text(&tip).clicked() && current != name {
                            edits.push(format!("{}={name}", p.key));
                        }
                    };
                    // A few names fit in a row; more (the surfaces) go in a menu, so that the
                    // panel keeps its width.
                    if names.len() <= 3 {
                        names.iter().for_each(|name| pick(ui, name));
                    } else {
                        egui::ComboBox::from_id_salt(p.key)
                            .selected_text(current.as_str())
                            .show_ui(ui, |ui| names.iter().for_each(|name| pick(ui, name)));
                    }
                });
            }
            (Some(toml::Value::Boolean(on)), _) => {
                let mut on = *on;
                if ui.checkbox(&mut on, label).on_hover_text(tip).changed() {
                    edits.push(format!("{}={on}", p.key));
                }
            }
            (Some(toml::Value::Float(v)), Some(range)) => {
                // Greyed while another key takes its place (a named surface brings its own μ).
                let set_aside = p.set_aside_in(values);
                let tip = match &set_aside {
                    Some(why) => format!("{why}. {tip}"),
                    None => tip,
                };
                let new = ui
                    .add_enabled_ui(set_aside.is_none(), |ui| {
                        slider(ui, label, *v, range.lo..=range.hi, unit, &tip, range.log)
                    })
                    .inner;
                if let Some(new) = new {
                    edits.push(format!("{}={new}", p.key));
                }
            }
            (Some(toml::Value::Array(items)), Some(range)) => {
                let mut values: Vec<f64> = items.iter().filter_map(toml::Value::as_float).collect();
                let mut changed = false;
                for (v, label) in values.iter_mut().zip(p.labels) {
                    if let Some(new) =
                        slider(ui, label, *v, range.lo..=range.hi, unit, &tip, range.log)
                    {
                        *v = new;
                        changed = true;
                    }
                }
                if changed {
                    edits.push(format!("{}={}", p.key, list(&values)));
                }
            }
            _ => {}
        }
    }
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
        let values = toml::Table::try_from(&session.scenario).unwrap_or_default();
        controller_section(ui, session, &values);
        ui.separator();
        reference_section(ui, session, &values);
        ui.separator();
        compare_section(ui, state, session);
        ui.separator();
        terrain_section(ui, state, session, &values);
        ui.separator();
        robot_section(ui, session, &values);
        ui.separator();
        view_section(ui, state);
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
        ui.label(egui::RichText::new(&session.scenario.description).size(12.0));
    }
    if !session.scenario.lesson.is_empty() {
        egui::Frame::group(ui.style())
            .fill(crate::render::palette::YELLOW.gamma_multiply(0.25))
            .show(ui, |ui| {
                ui.label(egui::RichText::new("Lesson").strong());
                ui.label(&session.scenario.lesson);
                ui.label(egui::RichText::new(driver_line(session)).strong());
                let link = if state.host.is_page() {
                    "Share (L) gives this lesson's link, with your edits".to_string()
                } else {
                    format!(
                        "in a browser: index.html?scenario={}",
                        session.scenario.name
                    )
                };
                ui.label(egui::RichText::new(link).size(11.0).weak());
            });
    }
    ui.horizontal(|ui| {
        ui.label("save as");
        ui.text_edit_singleline(&mut state.save_path);
    });
    ui.horizontal_wrapped(|ui| {
        if ui.button("Save TOML").clicked() {
            state.message = Some(save_scenario(session, &state.save_path, &*state.host));
        }
        if ui
            .button("Save session")
            .on_hover_text("the scenario with every edit, for replay")
            .clicked()
        {
            let path = state.save_path.replace(".toml", ".session.toml");
            state.message = Some(save_session(session, &path, &*state.host));
        }
        if ui.button("Export CSV").clicked() {
            let path = state.save_path.replace(".toml", ".csv");
            state.message = Some(export_csv(session, &path, &*state.host));
        }
        if ui
            .button("Export MCAP")
            .on_hover_text("for Foxglove, PlotJuggler or rerun")
            .clicked()
        {
            let path = state.save_path.replace(".toml", ".mcap");
            state.message = Some(export_mcap(session, &path, &*state.host));
        }
        if ui.button("Screenshot (F12)").clicked() {
            state.screenshot_request = true;
        }
        if state.host.is_page() {
            if ui
                .button("Open…")
                .on_hover_text("a scenario (.toml) or a saved session (.session.toml); or drop one on the page")
                .clicked()
            {
                state.host.pick_file();
            }
            if ui
                .button("Share (L)")
                .on_hover_text("a link to this page on this scenario and its edits, on the clipboard")
                .clicked()
            {
                state.share_request = true;
            }
        }
    });
    if let Some(link) = &state.share_link {
        ui.add(egui::TextEdit::singleline(&mut link.as_str()).desired_width(f32::INFINITY))
            .on_hover_text("copied to the clipboard; select it to copy again");
    }
    if session.reset_needed {
        ui.colored_label(
            crate::render::palette::VERMILLION,
            "Some edits change the robot or the start: press Reset (R) to apply them.",
        );
    }
}

/// What a share link opens: the built-in with its edits where they give exactly the current
/// scenario (a readable link), otherwise the whole scenario as TOML.
pub fn shared(session: &Session, origin: Option<&(String, Vec<String>)>) -> Result<Shared, String> {
    let text = session
        .scenario_toml()
        .map_err(|e| format!("cannot share: {e}"))?;
    if let Some((name, sets)) = origin {
        let mut sets = sets.clone();
        sets.extend(session.record().edits.into_iter().map(|e| e.edit));
        let same = crate::scenario::load(&format!("{BUILTIN_PREFIX}{name}"), &sets)
            .and_then(|s| s.to_toml())
            .is_ok_and(|t| t == text);
        if same {
            return Ok(Shared::Builtin {
                name: name.clone(),
                sets,
            });
        }
    }
    Ok(Shared::Toml(text))
}

/// Saves the scenario with its edits; the message says where or why not.
pub fn save_scenario(session: &Session, path: &str, host: &dyn Host) -> String {
    match session.scenario_toml() {
        Ok(text) => match host.save(path, text.into_bytes()) {
            Ok(at) => format!("saved {at}"),
            Err(e) => e,
        },
        Err(e) => format!("cannot save: {e}"),
    }
}

/// Saves the session record (start, edits, end time), which `skidpad replay` runs bit for bit.
pub fn save_session(session: &Session, path: &str, host: &dyn Host) -> String {
    match session.record().to_toml() {
        Ok(text) => match host.save(path, text.into_bytes()) {
            Ok(at) => format!("saved the session to {at}"),
            Err(e) => e,
        },
        Err(e) => format!("cannot save: {e}"),
    }
}

/// Saves the telemetry so far as CSV.
pub fn export_csv(session: &Session, path: &str, host: &dyn Host) -> String {
    let write = || -> Result<Vec<u8>, Box<dyn std::error::Error>> {
        let mut bytes = Vec::new();
        let mut w = crate::sim::CsvWriter::new(&mut bytes)?;
        for row in session.history().rows() {
            w.write(&row)?;
        }
        w.flush()?;
        drop(w);
        Ok(bytes)
    };
    let first = session.history().first_full_time().unwrap_or(0.0);
    let saved = write()
        .map_err(|e| format!("cannot export {path}: {e}"))
        .and_then(|bytes| host.save(path, bytes));
    match saved {
        Ok(at) if first > 0.0 => format!(
            "exported {} rows from t = {first:.1} s to {at} (older rows are kept only for the \
             plots; `skidpad run --csv` writes the whole run)",
            session.history().len()
        ),
        Ok(at) => format!("exported {} rows to {at}", session.history().len()),
        Err(e) => e,
    }
}

/// Saves the telemetry so far as MCAP, with the scenario attached.
pub fn export_mcap(session: &Session, path: &str, host: &dyn Host) -> String {
    let write = || -> Result<Vec<u8>, Box<dyn std::error::Error>> {
        let mut bytes = std::io::Cursor::new(Vec::new());
        let selection = crate::sim::Selection::default();
        let mut w = crate::sim::McapWriter::new(&mut bytes, &session.scenario, &selection)?;
        for row in session.history().rows() {
            w.write(&row)?;
        }
        w.finish()?;
        drop(w);
        Ok(bytes.into_inner())
    };
    let saved = write()
        .map_err(|e| format!("cannot export {path}: {e}"))
        .and_then(|bytes| host.save(path, bytes));
    match saved {
        Ok(at) => format!("exported {} rows to {at}", session.history().len()),
        Err(e) => e,
    }
}

/// Which controller drives the robot, and whether it is the one the lesson is about.
pub(super) fn driver_line(session: &Session) -> String {
    let s = &session.scenario;
    let lesson = s.written_controller();
    let running = s.controller.kind;
    match session.user_law().map(|u| u.name()) {
        Some(name) => format!(
            "Driving: your controller {name}, in place of {} that this lesson is about",
            lesson.title()
        ),
        None if running != lesson => format!(
            "Driving: {} (controller.kind = {}), in place of {} that this lesson is about",
            running.title(),
            running.name(),
            lesson.title()
        ),
        None => format!(
            "Driving: {} (controller.kind = {})",
            running.title(),
            running.name()
        ),
    }
}

/// The sliders of the user's own law (`skidpad.open(sc, controller=obj)`), in place of the
/// built-in controller's gains.
fn user_law_section(ui: &mut Ui, session: &mut Session, name: &str) {
    ui.heading("Your controller");
    ui.label(name).on_hover_text(
        "your law, through skidpad.open; its params are live edits, replayed by a seek back",
    );
    for knob in session.knobs() {
        let log = knob.low > 0.0 && knob.high / knob.low >= 100.0;
        let tip = format!("{}: from {} to {}", knob.name, knob.low, knob.high);
        if let Some(v) = slider(
            ui,
            &knob.name,
            knob.value,
            knob.low..=knob.high,
            "",
            &tip,
            log,
        ) {
            session.set_knob(&knob.name, v);
        }
    }
}

fn controller_section(ui: &mut Ui, session: &mut Session, values: &toml::Table) {
    if let Some(name) = session.user_law().map(|u| u.name()) {
        user_law_section(ui, session, &name);
        if let Some(error) = &session.edit_error {
            ui.colored_label(crate::render::palette::VERMILLION, error);
        }
        return;
    }
    ui.heading("Controller");
    let s = session.scenario.clone();
    let kinds = controllers_for(s.robot.kind(), s.plant.kind);
    egui::ComboBox::from_id_salt("controller kind")
        .selected_text(s.controller.kind.name())
        .show_ui(ui, |ui| {
            for kind in kinds {
                if ui
                    .selectable_label(kind == s.controller.kind, kind.name())
                    .clicked()
                {
                    session.edit(format!("controller.kind={}", kind.name()));
                }
            }
        });
    let mut edits = Vec::new();
    table_controls(ui, &s, values, "controller", &mut edits);
    if servo_runs(&s) && !control_rows(&s, "servo").is_empty() {
        ui.label(egui::RichText::new("velocity servo (model.md E)").strong());
        table_controls(ui, &s, values, "servo", &mut edits);
    }
    for edit in edits {
        session.edit(edit);
    }
    edit_messages(ui, session);
}

/// The last edit's error (red) or warning (orange).
fn edit_messages(ui: &mut Ui, session: &Session) {
    if let Some(error) = &session.edit_error {
        ui.colored_label(crate::render::palette::VERMILLION, error);
    } else if let Some(warning) = &session.edit_warning {
        ui.colored_label(crate::render::palette::ORANGE, warning);
    }
}

/// The reference: its kind (those the controller can follow) and its numbers.
fn reference_section(ui: &mut Ui, session: &mut Session, values: &toml::Table) {
    let s = session.scenario.clone();
    ui.heading("Reference");
    let regulation = s.controller.kind.info().regulation;
    egui::ComboBox::from_id_salt("reference kind")
        .selected_text(s.reference.kind().name())
        .show_ui(ui, |ui| {
            for kind in ReferenceKind::ALL {
                if regulation.is_some_and(|r| r != kind.is_regulation()) {
                    continue;
                }
                if ui
                    .selectable_label(kind == s.reference.kind(), kind.name())
                    .on_hover_text("a new reference needs a reset (R)")
                    .clicked()
                {
                    session.edit(format!("reference.kind={}", kind.name()));
                }
            }
        });
    let mut edits = Vec::new();
    table_controls(ui, &s, values, "reference", &mut edits);
    for edit in edits {
        session.edit(edit);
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
        ui.colored_label(
            crate::render::palette::VARIANT,
            format!("variant: {}", v.label()),
        );
        if let Some(why) = &v.diverged {
            ui.colored_label(crate::render::palette::VERMILLION, format!("variant {why}"));
        }
        if let Some(why) = &v.refused {
            ui.colored_label(crate::render::palette::VERMILLION, format!("variant {why}"));
        }
    }
}

fn terrain_section(ui: &mut Ui, state: &mut UiState, session: &mut Session, values: &toml::Table) {
    ui.heading("Terrain");
    let s = session.scenario.clone();
    let uses = Kinds::of(&s).plant_uses();
    if !uses.friction {
        ui.label("this plant has no ground friction model (model.md A.4)");
        return;
    }
    let mut edits = Vec::new();
    table_controls(ui, &s, values, "terrain", &mut edits);
    for edit in edits {
        session.edit(edit);
    }
    if !uses.patches {
        return;
    }
    let t = &s.terrain;
    let mut patches = t.patches.clone();
    let mut changed = false;
    let mut remove = None;
    let names = t.surface_names();
    for (i, patch) in patches.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            let (mu, surface) = patch.ground_mut();
            if let Some(name) = surface {
                ui.label(format!("patch {}", i + 1));
                changed |= surface_menu(ui, ("patch surface", i), name, &names[1..]);
            } else if let Some(mu) = mu
                && let Some(v) = slider(
                    ui,
                    &format!("μ patch {}", i + 1),
                    *mu,
                    0.0..=2.0,
                    "",
                    &format!(
                        "friction coefficient inside this patch; allowed {}",
                        MU.describe("")
                    ),
                    false,
                )
            {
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
        ui.horizontal(|ui| {
            ui.label("new patch");
            surface_menu(ui, "paint surface", &mut state.paint_surface, &names);
        });
        if state.paint_surface == "none" {
            ui.add(egui::Slider::new(&mut state.paint_mu, 0.0..=2.0).text("μ of new patch"));
        }
        ui.label(egui::RichText::new("drag in the scene to paint").small());
    }
}

/// A menu of surface names (docs/model.md N.2 and the scenario's own); true when `current`
/// changed.
fn surface_menu(
    ui: &mut Ui,
    id: impl std::hash::Hash + std::fmt::Debug,
    current: &mut String,
    names: &[String],
) -> bool {
    let mut changed = false;
    egui::ComboBox::from_id_salt(id)
        .selected_text(current.as_str())
        .show_ui(ui, |ui| {
            for name in names {
                if ui.selectable_label(current == name, name).clicked() && current != name {
                    *current = name.clone();
                    changed = true;
                }
            }
        });
    changed
}

/// The drive train and the sensors (docs/model.md H): edits that take effect at the next reset (R).
fn robot_section(ui: &mut Ui, session: &mut Session, values: &toml::Table) {
    let s = session.scenario.clone();
    if control_rows(&s, "robot").is_empty() && control_rows(&s, "sensors").is_empty() {
        return;
    }
    ui.heading("Drive train and sensors");
    let mut edits = Vec::new();
    table_controls(ui, &s, values, "robot", &mut edits);
    if s.sensors.kind == crate::scenario::SensorKind::Onboard {
        ui.label(egui::RichText::new("onboard sensors (model.md H.4)").strong());
        table_controls(ui, &s, values, "sensors", &mut edits);
    } else {
        ui.label("ideal sensing: the controller reads the exact pose and velocity");
    }
    for edit in edits {
        session.edit(edit);
    }
}

fn view_section(ui: &mut Ui, state: &mut UiState) {
    ui.heading("View");
    ui.checkbox(&mut state.layers.trail, "trail");
    ui.checkbox(&mut state.layers.icr, "ICR");
    ui.checkbox(&mut state.layers.forces, "friction forces");
    ui.horizontal(|ui| {
        ui.checkbox(&mut state.camera.follow, "follow (F)");
        if ui.button("fit").clicked() {
            state.fit_request = true;
        }
    });
    ui.add(egui::Slider::new(&mut state.ui_scale, 0.75..=2.5).text("UI scale"));
}
