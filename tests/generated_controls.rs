//! The window's parameter sliders are generated from the parameter table: for every built-in
//! scenario, the sliders drawn are exactly the table's rows for its kinds, plus the view's own
//! (timeline, UI scale, and one μ per friction patch).

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use skidpad::scenario::{self, BUILTIN, Kinds, params::Value};
use skidpad::sim::Session;
use skidpad::ui::{UiState, control_rows, draw};

/// Sliders of the table for a scenario: one per element of each generated row.
fn table_sliders(s: &scenario::Scenario) -> usize {
    let kinds = Kinds::of(s);
    let sensors = s.sensors.kind == scenario::SensorKind::Onboard;
    ["controller", "servo", "terrain", "robot", "sensors"]
        .iter()
        .filter(|section| **section != "sensors" || sensors)
        .flat_map(|section| control_rows(s, section))
        .filter(|p| !matches!(p.default_for(kinds), Value::Flag(_)))
        .map(|p| p.labels.len())
        .sum()
}

#[test]
fn every_parameter_slider_comes_from_the_table() {
    for (name, _) in BUILTIN {
        let s = scenario::load(name, &[]).unwrap();
        let expected = table_sliders(&s) + 2 + s.terrain.patches.len();
        let mut session = Session::new(s.clone());
        let mut state = UiState::new(&s);
        let mut harness = Harness::builder()
            .with_size(egui::vec2(1280.0, 4000.0))
            .with_accessibility_check(false)
            .build_ui(|ui| {
                draw(ui, &mut state, &mut session);
            });
        harness.run();
        let sliders = harness.query_all_by_role(Role::Slider).count();
        assert_eq!(sliders, expected, "{name}: sliders drawn");
    }
}
