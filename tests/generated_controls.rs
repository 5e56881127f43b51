//! The window's parameter sliders are generated from the parameter table: for every built-in
//! scenario, the sliders drawn are exactly the table's rows for its kinds, plus the view's own
//! (timeline, UI scale, and one μ per friction patch).

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable};
use skidpad::scenario::{self, BUILTIN, Kinds, params::Value};
use skidpad::sim::Session;
use skidpad::ui::{UiState, control_rows, draw, servo_runs};

/// Sliders of the table for a scenario: one per element of each generated row.
fn table_sliders(s: &scenario::Scenario) -> usize {
    let kinds = Kinds::of(s);
    let sensors = s.sensors.kind == scenario::SensorKind::Onboard;
    ["controller", "servo", "terrain", "robot", "sensors"]
        .iter()
        .filter(|section| **section != "sensors" || sensors)
        .filter(|section| **section != "servo" || servo_runs(s))
        .flat_map(|section| control_rows(s, section))
        .filter(|p| !matches!(p.default_for(kinds), Value::Flag(_) | Value::Choice(_)))
        .map(|p| p.labels.len())
        .sum()
}

#[test]
fn every_parameter_slider_comes_from_the_table() {
    for (name, _) in BUILTIN {
        let s = scenario::load(name, &[]).unwrap();
        // One μ slider per patch that gives a bare μ (a surface patch has a menu instead).
        let bare = s
            .terrain
            .patches
            .iter()
            .filter(|p| p.ground().0.is_some())
            .count();
        let expected = table_sliders(&s) + 2 + bare;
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

/// The overlay of `scenario` (with `overrides`) drawn once at `size` points; returns the harness
/// and the scene's width in points.
fn drawn(name: &str, overrides: &[&str], size: [f32; 2]) -> (Harness<'static>, f32) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = scenario::load(name, &overrides).unwrap();
    let mut session = Session::new(s.clone());
    let mut state = UiState::new(&s);
    let width = std::rc::Rc::new(std::cell::Cell::new(0.0));
    let seen = width.clone();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(size[0], size[1]))
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            let view = draw(ui, &mut state, &mut session);
            seen.set(view.width as f32 / ui.ctx().pixels_per_point());
        });
    harness.run();
    (harness, width.get())
}

#[test]
fn in_a_small_window_the_panels_give_way_to_the_scene() {
    let (_, wide) = drawn("ellipse_ice", &[], [1280.0, 720.0]);
    assert!(wide > 400.0, "1280 × 720: the scene is {wide} points wide");
    let (_, small) = drawn("ellipse_ice", &[], [700.0, 450.0]);
    assert!(small > 600.0, "700 × 450: the scene is {small} points wide");
}

#[test]
fn a_value_beyond_its_slider_range_shows_as_it_is() {
    // terrain.k_f's slider runs 1–1000 s/m; the table allows up to 10 000.
    let (harness, _) = drawn("ellipse_ice", &["terrain.k_f=5000"], [1280.0, 4000.0]);
    let values: Vec<f64> = harness
        .query_all_by_role(Role::Slider)
        .filter_map(|n| n.accesskit_node().numeric_value())
        .collect();
    assert!(values.contains(&5000.0), "{values:?}");
}

#[test]
fn the_servo_sliders_show_only_where_a_servo_runs() {
    let has = |name: &str| {
        let (harness, _) = drawn(name, &[], [1280.0, 4000.0]);
        harness.query_all_by_label_contains("a_max").count() > 0
    };
    assert!(
        has("ssmr_rapier_gamma8"),
        "the oscillator drives through the servo"
    );
    assert!(!has("ellipse_ice"), "the GESO drives the torques itself");
}

#[test]
fn a_patch_painted_while_paused_shows_at_once() {
    let s = scenario::load("ellipse_ice", &[]).unwrap();
    let mut session = Session::new(s.clone());
    let mut patches = s.terrain.patches.clone();
    patches.push(scenario::PatchConfig::Circle {
        mu: Some(0.05),
        surface: None,
        center: [0.0, 0.0],
        radius: 1.0,
    });
    session.edit(skidpad::ui::patches_edit(&patches));
    // No step has run: the simulation has not taken the edit yet, but the scene shows it.
    assert_eq!(session.view().patches, patches);
}

#[test]
fn a_drag_in_the_scene_paints_a_patch_of_the_chosen_surface() {
    let s = scenario::load("lesson_surfaces", &[]).unwrap();
    let session = std::rc::Rc::new(std::cell::RefCell::new(Session::new(s.clone())));
    let state = std::rc::Rc::new(std::cell::RefCell::new(UiState::new(&s)));
    state.borrow_mut().paint = skidpad::ui::PaintTool::Rect;
    state.borrow_mut().paint_surface = "snow".to_string();
    let (shared_session, shared_state) = (session.clone(), state.clone());
    let scene = std::rc::Rc::new(std::cell::Cell::new(egui::Pos2::ZERO));
    let centre = scene.clone();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            let view = draw(
                ui,
                &mut shared_state.borrow_mut(),
                &mut shared_session.borrow_mut(),
            );
            let ppp = f64::from(ui.ctx().pixels_per_point());
            let (x, y) = (
                (view.x + view.width / 2.0) / ppp,
                (view.y + view.height / 2.0) / ppp,
            );
            centre.set(egui::pos2(x as f32, y as f32));
        });
    harness.run();
    let (a, b) = (scene.get(), scene.get() + egui::vec2(80.0, 60.0));
    let pointer = |pos, pressed: Option<bool>| match pressed {
        None => egui::Event::PointerMoved(pos),
        Some(pressed) => egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        },
    };
    // Press at a, move through to b, release: one painted rectangle.
    let drag = |harness: &mut Harness<'_>| {
        for event in [
            pointer(a, None),
            pointer(a, Some(true)),
            pointer(a + egui::vec2(20.0, 15.0), None),
            pointer(b, None),
            pointer(b, Some(false)),
        ] {
            harness.input_mut().events.push(event);
            harness.run();
        }
    };
    drag(&mut harness);
    let patches = session.borrow().scenario.terrain.patches.clone();
    assert_eq!(patches.len(), 1, "{patches:?}");
    assert_eq!(patches[0].ground(), (None, Some("snow")));
    // Painted with a bare μ instead, the patch takes the slider's μ.
    state.borrow_mut().paint_surface = "none".to_string();
    state.borrow_mut().paint_mu = 0.2;
    drag(&mut harness);
    let patches = session.borrow().scenario.terrain.patches.clone();
    assert_eq!(patches.len(), 2, "{patches:?}");
    assert_eq!(patches[1].ground(), (Some(0.2), None));
}

#[test]
fn a_status_message_fades_after_a_few_seconds() {
    let s = scenario::load("seed000_s1", &[]).unwrap();
    let mut session = Session::new(s.clone());
    let state = std::rc::Rc::new(std::cell::RefCell::new(UiState::new(&s)));
    state.borrow_mut().message = Some("saved seed000_s1_edited.toml".into());
    let shared = state.clone();
    // Each step is a quarter of a second of egui time.
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .with_step_dt(0.25)
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            draw(ui, &mut shared.borrow_mut(), &mut session);
        });
    harness.run_steps(8);
    assert!(state.borrow().message.is_some(), "still shown after 2 s");
    harness.run_steps(16);
    assert!(state.borrow().message.is_none(), "gone after 6 s");
}

#[test]
fn the_friction_law_is_switched_from_the_terrain_controls_and_acts_at_once() {
    let s = scenario::load("ssmr_rapier_gamma8", &[]).unwrap();
    let session = std::rc::Rc::new(std::cell::RefCell::new(Session::new(s.clone())));
    let mut state = UiState::new(&s);
    let shared = session.clone();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 4000.0))
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            draw(ui, &mut state, &mut shared.borrow_mut());
        });
    harness.run();
    // Under tanh the terrain offers k_f, not the slip law's C.
    assert!(harness.query_all_by_label("k_f").count() > 0);
    assert_eq!(harness.query_all_by_label("C").count(), 0);
    // "slip" is also a plot's toggle, in the right panel: the law's is the one on the left.
    let law_button = harness
        .query_all_by_label("slip")
        .min_by(|a, b| {
            let x = |n: &egui_kittest::Node| n.accesskit_node().bounding_box().unwrap().x0;
            x(a).total_cmp(&x(b))
        })
        .expect("a slip button");
    law_button.click();
    harness.run();
    session.borrow_mut().step_once();
    harness.run();
    let law = session.borrow().sim().scenario().terrain.law;
    assert_eq!(
        law,
        scenario::FrictionLawKind::Slip,
        "a live edit, no reset"
    );
    assert!(harness.query_all_by_label("C").count() > 0);
    assert_eq!(harness.query_all_by_label("k_f").count(), 0);
}

#[test]
fn a_named_surface_greys_the_ground_mu_and_a_surface_patch_has_a_menu_for_its_slider() {
    let snow_patch = r#"terrain.patches=[{shape="rect", surface="snow", min=[1.0, -1.0], max=[2.0, 1.0]}, {shape="circle", mu=0.3, center=[-1.0, 0.0], radius=0.5}]"#;
    for (surface, greyed) in [("dry_asphalt", true), ("none", false)] {
        let set = format!("terrain.surface={surface}");
        let (mut harness, _) = drawn("lesson_surfaces", &[&set, snow_patch], [1280.0, 4000.0]);
        harness.run();
        let ground = harness
            .query_all_by_role(Role::Slider)
            .find(|n| {
                n.accesskit_node()
                    .label()
                    .is_some_and(|l| l.contains("μ ground"))
            })
            .expect("the ground's μ slider is drawn");
        assert_eq!(
            ground.accesskit_node().is_disabled(),
            greyed,
            "terrain.surface = {surface}"
        );
        // The snow patch has its surface menu under its name, the bare one its slider.
        assert!(
            harness.query_by_label_contains("patch 1").is_some(),
            "terrain.surface = {surface}"
        );
        let patch_sliders = harness
            .query_all_by_role(Role::Slider)
            .filter(|n| {
                n.accesskit_node()
                    .label()
                    .is_some_and(|l| l.contains("μ patch"))
            })
            .count();
        assert_eq!(patch_sliders, 1, "one bare-μ patch");
    }
}

#[test]
fn a_view_only_overlay_shows_the_plots_and_no_control() {
    // A watch window (Gymnasium's render_mode="human" with plots): the run is stepped elsewhere.
    // (sliders, a Play button, the error plot) of ellipse_ice's overlay at 1100 × 650 points.
    let drawn = |view_only: bool| {
        let s = scenario::load("ellipse_ice", &[]).unwrap();
        let mut session = Session::new(s.clone());
        let mut state = UiState::new(&s);
        state.view_only = view_only;
        let mut harness = Harness::builder()
            .with_size(egui::vec2(1100.0, 650.0))
            .with_accessibility_check(false)
            .build_ui(move |ui| {
                draw(ui, &mut state, &mut session);
            });
        harness.run();
        (
            harness.query_all_by_role(Role::Slider).count(),
            harness.query_by_label("Play").is_some(),
            harness.query_by_label_contains("tracking error").is_some(),
        )
    };
    let (sliders, play, plots) = drawn(false);
    assert!(
        sliders > 5 && play && plots,
        "the window: {sliders} sliders, Play, plots"
    );
    assert_eq!(drawn(true), (0, false, true), "view only: the plots alone");
}
