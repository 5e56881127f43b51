//! The egui overlay: top bar, controls, stacked plots, the scene's legends and the help.
//! [`draw`] builds one frame of it over a [`Session`] and reports where the scene is.

mod camera;
mod controls;
mod host;
mod hud;
mod law_plot;
mod plots;
mod top_bar;
mod tune_panel;

pub use camera::SceneCamera;
pub use controls::{
    control_rows, export_csv, export_mcap, patches_edit, save_scenario, save_session, servo_runs,
    shared,
};
pub use host::{Disk, Host, Shared};
pub use plots::PlotKind;
pub use tune_panel::TunePanel;

use egui::{Key, Rect, Sense};
use glam::DVec2;

use crate::render::Viewport;
use crate::render::palette;
use crate::render::scene::Layers;
use crate::scenario::{PatchConfig, PlantKind, RobotConfig, Scenario};
use crate::sim::{SceneView, Session, Summary};

/// Which patch shape a drag in the scene paints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaintTool {
    /// Dragging pans.
    None,
    /// Drag out a rectangle.
    Rect,
    /// Drag out a circle from its centre.
    Circle,
}

/// Time span of the plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeWindow {
    /// The last `n` seconds.
    Last(f64),
    /// The whole run so far.
    All,
}

/// Everything the overlay remembers between frames.
pub struct UiState {
    /// Show the side panels (H hides them for presenting).
    pub panels: bool,
    /// Only show a run that another thread steps (a watch window): no top bar, controls,
    /// shortcuts or tuner, and the plots wherever the window is wide enough for them.
    pub view_only: bool,
    /// Help window open (F1).
    pub help: bool,
    /// Optional scene layers.
    pub layers: Layers,
    /// The plots shown, top to bottom.
    pub plots: Vec<PlotKind>,
    /// The plots' time span.
    pub window: TimeWindow,
    /// The paint tool.
    pub paint: PaintTool,
    /// μ of a newly painted patch.
    pub paint_mu: f64,
    /// The surface of the next painted patch (docs/model.md N.2 or the scenario's own); `"none"`
    /// paints `paint_mu`.
    pub paint_surface: String,
    /// World point, and screen point, where the current paint drag started.
    paint_start: Option<(DVec2, egui::Pos2)>,
    /// Where "Save" writes.
    pub save_path: String,
    /// Result of the last save, export or screenshot.
    pub message: Option<String>,
    /// When the message was first shown (egui time) [s]: it fades after a few seconds.
    message_since: Option<f64>,
    /// Set when the user asked for a screenshot (F12 or the button).
    pub screenshot_request: bool,
    /// Set when the user asked for a share link (the Share button, or L in a page).
    pub share_request: bool,
    /// Set when the user asked to quit (Ctrl+Q).
    pub quit_request: bool,
    /// Set when the user picked another built-in scenario.
    pub load_request: Option<String>,
    /// Set when the camera should show the whole scenario (the "fit" button).
    pub fit_request: bool,
    /// Set when a scenario has just opened: the camera takes its opening view.
    pub open_request: bool,
    /// UI scale for projectors.
    pub ui_scale: f32,
    /// The camera over the scene.
    pub camera: SceneCamera,
    /// What the comparison's second robot changes, `key=value[; key=value]`.
    pub compare: String,
    /// The Tune panel and its search.
    pub tune: TunePanel,
    /// Where saved files go and opened ones come from: the file system, or a browser's page.
    pub host: Box<dyn Host>,
    /// The share link last made, shown until the next scenario (the web build).
    pub share_link: Option<String>,
    /// The built-in and the `key=value` edits the scenario opened with, for Share; `None` for
    /// a scenario from a file.
    pub origin: Option<(String, Vec<String>)>,
}

impl UiState {
    /// Defaults: panels shown, the plots that suit the scenario, last 10 s.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            panels: true,
            view_only: false,
            help: false,
            layers: scenario
                .view
                .layers
                .as_ref()
                .map_or_else(Layers::default, |names| {
                    let on = |layer: &str| names.iter().any(|n| n == layer);
                    Layers {
                        trail: on("trail"),
                        icr: on("icr"),
                        forces: on("forces"),
                    }
                }),
            plots: scenario.view.plots.as_ref().map_or_else(
                || default_plots(scenario),
                |names| {
                    names
                        .iter()
                        .filter_map(|n| PlotKind::from_name(n))
                        .collect()
                },
            ),
            window: TimeWindow::Last(10.0),
            paint: PaintTool::None,
            paint_mu: 0.15,
            paint_surface: "none".to_string(),
            paint_start: None,
            save_path: format!("{}_edited.toml", scenario.name),
            message: None,
            message_since: None,
            screenshot_request: false,
            share_request: false,
            quit_request: false,
            load_request: None,
            fit_request: false,
            open_request: true,
            ui_scale: 1.0,
            camera: SceneCamera::default(),
            compare: default_compare(scenario),
            tune: TunePanel::default(),
            host: Box::new(Disk),
            share_link: None,
            origin: None,
        }
    }
}

/// The plots that show what a scenario is about, where it names none: velocities, slips and
/// torques for an open loop; the disturbance estimate (or with the kinematic level of docs/model.md I its
/// estimates) and torques for the diff-drive robot's tracking; the ICR and |v_x ω| for the
/// skid-steering one (and slips on rapier).
pub fn default_plots(s: &Scenario) -> Vec<PlotKind> {
    use crate::scenario::ControllerKind;
    use PlotKind::{
        Disturbance, FrictionLaw, Gamma, Icr, Kinematic, Slip, Torque, TrackingError, Velocity,
    };
    match (&s.robot, s.plant.kind, s.controller.kind) {
        // An open loop tracks nothing: what the wheels and the robot do is the point.
        (_, PlantKind::Rapier, ControllerKind::OpenLoop) => vec![Velocity, Slip, Torque],
        // Slip control (docs/model.md N.3): the wheels on the law's curve, and what it costs.
        (_, _, ControllerKind::SlipControl) => vec![Velocity, Slip, FrictionLaw, Torque],
        // The baseline estimates nothing: on rapier what the wheels do is the story.
        (RobotConfig::DiffDrive(_), PlantKind::Rapier, ControllerKind::ComputedTorque) => {
            vec![TrackingError, Slip, Torque]
        }
        (RobotConfig::DiffDrive(_), _, ControllerKind::Geso) if s.controller.kinematic_level => {
            vec![TrackingError, Kinematic, Torque]
        }
        (RobotConfig::DiffDrive(_), _, ControllerKind::Kanayama) => {
            vec![TrackingError, Velocity, Torque]
        }
        // The oscillator parks (docs/model.md B.9): the lateral acceleration, commanded and
        // done, against Γ; on rapier the motors that must follow it.
        (RobotConfig::DiffDrive(_), PlantKind::Ideal, ControllerKind::Oscillator) => {
            vec![TrackingError, Gamma]
        }
        (RobotConfig::DiffDrive(_), PlantKind::Rapier, ControllerKind::Oscillator) => {
            vec![TrackingError, Gamma, Torque]
        }
        (RobotConfig::DiffDrive(_), _, _) => vec![TrackingError, Disturbance, Torque],
        // The GESO on the skid steer (docs/model.md O): f̂ against f, d̂2 against the skid, x_ICR.
        (RobotConfig::SkidSteer(_), _, ControllerKind::Geso) if s.controller.kinematic_level => {
            vec![TrackingError, Icr, Disturbance, Kinematic]
        }
        (RobotConfig::SkidSteer(_), _, ControllerKind::Geso) => {
            vec![TrackingError, Icr, Disturbance]
        }
        (RobotConfig::SkidSteer(_), PlantKind::Ideal, _) => vec![TrackingError, Icr, Gamma],
        (RobotConfig::SkidSteer(_), PlantKind::Rapier, _) => vec![TrackingError, Icr, Gamma, Slip],
    }
}

/// The plots for a user's own law (`skidpad.open` with a controller), which has no estimates of
/// its own to show: what the robot measured against the truth on the diff drive, the ICR story on
/// the skid steer.
pub fn user_law_plots(s: &Scenario) -> Vec<PlotKind> {
    use PlotKind::{Torque, TrackingError, Velocity};
    match &s.robot {
        RobotConfig::DiffDrive(_) => vec![TrackingError, Velocity, Torque],
        RobotConfig::SkidSteer(_) => default_plots(s),
    }
}

/// The variant Compare offers first: another controller that fits the robot and plant (the
/// computed-torque baseline where the scenario runs something else, the GESO where it runs the
/// baseline), or, where none does, icy ground on a plant with friction and a coarser step on one
/// without.
pub fn default_compare(s: &Scenario) -> String {
    use crate::scenario::{ControllerKind, controllers_for};
    let fits = controllers_for(s.robot.kind(), s.plant.kind);
    [ControllerKind::ComputedTorque, ControllerKind::Geso]
        .into_iter()
        .filter(|k| *k != s.controller.kind && fits.contains(k))
        .map(|k| format!("controller.kind={}", k.name()))
        // A law that fits the robot but not the reference (a tracker with a fixed target) is no
        // variant to offer.
        .find(|variant| s.with_overrides(std::slice::from_ref(variant)).is_ok())
        .unwrap_or_else(|| match s.plant.kind {
            PlantKind::Rapier => "terrain.mu=0.15".to_string(),
            PlantKind::Ideal => format!("dt={}", 5.0 * s.dt),
        })
}

/// Window widths below which the controls and the plots panel collapse [points].
const PANELS_MIN_WIDTH: [f32; 2] = [760.0, 1000.0];
/// A view-only window's width below which its plots collapse [points].
const VIEW_ONLY_PLOTS_MIN_WIDTH: f32 = 600.0;

/// Builds the overlay for one frame and returns the scene's viewport in physical pixels.
pub fn draw(ui: &mut egui::Ui, state: &mut UiState, session: &mut Session) -> Viewport {
    let ctx = ui.ctx().clone();
    let controls = !state.view_only;
    if controls {
        shortcuts(&ctx, state, session);
        egui::Panel::top("top bar").show(ui, |ui| top_bar::show(ui, session, &mut state.tune.open));
    }
    // In a small window the panels give way first, so that the scene stays visible: the plots
    // below 1000 points of width, the controls below 760.
    let width = ctx.content_rect().width();
    let plots_width = if controls {
        PANELS_MIN_WIDTH[1]
    } else {
        VIEW_ONLY_PLOTS_MIN_WIDTH
    };
    if state.panels && controls && width >= PANELS_MIN_WIDTH[0] {
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(300.0)
            .max_size(width * 0.3)
            .show(ui, |ui| controls::show(ui, state, session));
    }
    if state.panels && width >= plots_width {
        egui::Panel::right("plots")
            .resizable(true)
            .default_size(460.0)
            .max_size(width * 0.4)
            .show(ui, |ui| plots_panel(ui, state, session));
    }
    let rect = egui::CentralPanel::no_frame()
        .show(ui, |ui| {
            let rect = ui.max_rect();
            scene_input(ui, rect, state, session);
            hud::show(ui, rect, session, &state.camera.camera);
            status_message(ui, rect, state);
            rect
        })
        .inner;
    if std::mem::take(&mut state.share_request) {
        match shared(session, state.origin.as_ref()) {
            Ok(what) => state.share_link = state.host.share(&what),
            Err(e) => state.message = Some(e),
        }
    }
    if controls {
        tune_panel::show(&ctx, &mut state.tune, session);
        hud::help(&ctx, &mut state.help);
    }
    viewport_of(rect, ctx.pixels_per_point())
}

/// The overlay of a scene-only frame: the scene fills the frame, with only its scale bar and
/// legends; returns the scene's viewport.
pub fn draw_scene_only(ui: &mut egui::Ui, state: &UiState, view: &SceneView) -> Viewport {
    let ctx = ui.ctx().clone();
    let rect = egui::CentralPanel::no_frame()
        .show(ui, |ui| {
            let rect = ui.max_rect();
            hud::legends(ui, rect, &state.camera.camera, view);
            rect
        })
        .inner;
    viewport_of(rect, ctx.pixels_per_point())
}

/// A status message stays this long, then fades over one more second [s].
const MESSAGE_SECONDS: f64 = 4.0;

/// Draws the status message over the scene, fading it out after [`MESSAGE_SECONDS`].
fn status_message(ui: &egui::Ui, rect: Rect, state: &mut UiState) {
    let Some(message) = &state.message else {
        state.message_since = None;
        return;
    };
    let now = ui.input(|i| i.time);
    let since = *state.message_since.get_or_insert(now);
    let age = now - since;
    if age > MESSAGE_SECONDS + 1.0 {
        state.message = None;
        state.message_since = None;
        return;
    }
    let alpha = (MESSAGE_SECONDS + 1.0 - age).clamp(0.0, 1.0) as f32;
    ui.painter().text(
        rect.left_top() + egui::vec2(12.0, 10.0),
        egui::Align2::LEFT_TOP,
        message,
        egui::FontId::proportional(14.0),
        palette::INK.gamma_multiply(alpha),
    );
    // Wake the idle window to fade it.
    ui.ctx()
        .request_repaint_after(std::time::Duration::from_millis(100));
}

/// An egui rectangle [points] as a viewport in physical pixels.
fn viewport_of(rect: Rect, pixels_per_point: f32) -> Viewport {
    let ppp = f64::from(pixels_per_point);
    Viewport {
        x: f64::from(rect.left()) * ppp,
        y: f64::from(rect.top()) * ppp,
        width: f64::from(rect.width()) * ppp,
        height: f64::from(rect.height()) * ppp,
    }
}

fn shortcuts(ctx: &egui::Context, state: &mut UiState, session: &mut Session) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    ctx.input(|i| {
        if i.key_pressed(Key::Space) {
            session.toggle_play();
        }
        if i.key_pressed(Key::ArrowRight) {
            session.step_once();
        }
        if i.key_pressed(Key::R) {
            session.reset();
        }
        if i.key_pressed(Key::F) {
            state.camera.follow = !state.camera.follow;
        }
        if i.key_pressed(Key::H) {
            state.panels = !state.panels;
        }
        if i.key_pressed(Key::F1) {
            state.help = !state.help;
        }
        if i.key_pressed(Key::T) {
            state.tune.open = !state.tune.open;
        }
        if i.key_pressed(Key::Escape) {
            state.help = false;
        }
        if i.key_pressed(Key::F12) {
            state.screenshot_request = true;
        }
        if i.key_pressed(Key::L) && state.host.is_page() {
            state.share_request = true;
        }
    });
    // The modifiers of the key event itself, not those at frame time: on a slow frame Ctrl may
    // already be up again when the frame that sees the Q press is built.
    if ctx.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, Key::Q)) {
        state.quit_request = true;
    }
}

fn plots_panel(ui: &mut egui::Ui, state: &mut UiState, session: &Session) {
    ui.horizontal_wrapped(|ui| {
        let rapier = session.scenario.plant.kind == PlantKind::Rapier;
        for kind in PlotKind::ALL {
            if kind == PlotKind::FrictionLaw && !rapier {
                continue;
            }
            let mut on = state.plots.contains(&kind);
            let toggle = ui
                .toggle_value(&mut on, kind.name())
                .on_hover_text(kind.title());
            if toggle.changed() {
                if on {
                    state.plots.push(kind);
                    state
                        .plots
                        .sort_by_key(|k| PlotKind::ALL.iter().position(|a| a == k));
                } else {
                    state.plots.retain(|k| *k != kind);
                }
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("window");
        ui.selectable_value(&mut state.window, TimeWindow::Last(10.0), "last 10 s");
        ui.selectable_value(&mut state.window, TimeWindow::All, "all");
    });
    let now = session.time();
    let (from, to) = match state.window {
        TimeWindow::Last(span) => ((now - span).max(0.0), now.max(span)),
        TimeWindow::All => (0.0, now.max(1.0)),
    };
    if let Some(v) = session.variant() {
        comparison_table(ui, session.summary(), v.summary(), &v.label());
    }
    let variant = session.variant().map(|v| v.history());
    let scenario = session.sim().scenario();
    // The wheels now, for the friction-law plot alone: a view is built only when it is shown.
    let wheels = if state.plots.contains(&PlotKind::FrictionLaw) {
        session.view().robot.wheels
    } else {
        Vec::new()
    };
    plots::show(
        ui,
        &state.plots,
        plots::Sources {
            history: session.history(),
            variant,
            scenario,
            wheels: &wheels,
        },
        from,
        to,
    );
}

/// How a comparison row turns a summary into text.
type Metric = fn(&Summary) -> String;

/// Metrics of the two robots of a comparison, side by side.
fn comparison_table(ui: &mut egui::Ui, base: &Summary, other: &Summary, label: &str) {
    egui::Grid::new("comparison").striped(true).show(ui, |ui| {
        ui.label("");
        ui.colored_label(palette::ORANGE, "scenario");
        ui.colored_label(palette::VARIANT, label);
        ui.end_row();
        let rows: [(&str, Metric); 4] = [
            ("RMS error [m]", |s| {
                format!("{:.4}", s.rms_position_error())
            }),
            ("max error [m]", |s| {
                format!("{:.4}", s.max_position_error())
            }),
            ("error now [m]", |s| {
                format!("{:.4}", s.final_position_error())
            }),
            ("saturation [%]", |s| {
                s.saturation_percent()
                    .map_or("n/a".into(), |p| format!("{p:.2}"))
            }),
        ];
        for (name, value) in rows {
            ui.label(name);
            ui.monospace(value(base));
            ui.monospace(value(other));
            ui.end_row();
        }
    });
}

/// Pan (drag), zoom about the cursor (wheel), and paint patches.
fn scene_input(ui: &mut egui::Ui, rect: Rect, state: &mut UiState, session: &mut Session) {
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let view = viewport_of(rect, ui.ctx().pixels_per_point());
    let ppp = f64::from(ui.ctx().pixels_per_point());
    let to_px = |p: egui::Pos2| DVec2::new(f64::from(p.x) * ppp, f64::from(p.y) * ppp);
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0
            && let Some(cursor) = response.hover_pos()
        {
            let factor = (f64::from(scroll) * 0.002).exp();
            state.camera.camera.zoom_about(factor, to_px(cursor), &view);
        }
    }
    // The paint tool is off where the plant takes no patches.
    if !crate::scenario::Kinds::of(&session.scenario)
        .plant_uses()
        .patches
    {
        state.paint = PaintTool::None;
    }
    match state.paint {
        PaintTool::None => {
            if response.dragged() {
                let d = response.drag_delta();
                state
                    .camera
                    .camera
                    .pan(DVec2::new(f64::from(d.x), f64::from(d.y)) * ppp);
                state.camera.follow = false;
            }
        }
        tool => paint(ui, &response, tool, state, session, &view, to_px),
    }
}

fn paint(
    ui: &egui::Ui,
    response: &egui::Response,
    tool: PaintTool,
    state: &mut UiState,
    session: &mut Session,
    view: &Viewport,
    to_px: impl Fn(egui::Pos2) -> DVec2,
) {
    let world = |p: egui::Pos2| state.camera.camera.to_world(to_px(p), view);
    if response.drag_started()
        && let Some(p) = response.interact_pointer_pos()
    {
        state.paint_start = Some((world(p), p));
    }
    // The patch's outline follows the pointer while dragging.
    if response.dragged()
        && let (Some((_, anchor)), Some(p)) = (state.paint_start, response.interact_pointer_pos())
    {
        let stroke = egui::Stroke::new(2.0, palette::INK);
        let painter = ui.painter();
        match tool {
            PaintTool::Rect => painter.rect_stroke(
                Rect::from_two_pos(anchor, p),
                0.0,
                stroke,
                egui::StrokeKind::Middle,
            ),
            _ => painter.circle_stroke(anchor, anchor.distance(p), stroke),
        };
    }
    if response.drag_stopped()
        && let (Some((start, _)), Some(p)) =
            (state.paint_start.take(), response.interact_pointer_pos())
    {
        let end = world(p);
        let (mu, surface) = match state.paint_surface.as_str() {
            "none" => (Some(state.paint_mu), None),
            name => (None, Some(name.to_string())),
        };
        let patch = match tool {
            PaintTool::Rect => PatchConfig::Rect {
                mu,
                surface,
                min: start.min(end).to_array(),
                max: start.max(end).to_array(),
            },
            _ => PatchConfig::Circle {
                mu,
                surface,
                center: start.to_array(),
                radius: (end - start).length(),
            },
        };
        let mut patches = session.scenario.terrain.patches.clone();
        patches.push(patch);
        session.edit(patches_edit(&patches));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario;

    fn load(name: &str) -> Scenario {
        scenario::load(name, &[]).unwrap()
    }

    #[test]
    fn each_scenario_opens_on_plots_that_have_something_to_show() {
        // The baseline estimates no disturbance: on rapier its story is the wheels' slip.
        let circle = UiState::new(&load("circle_test")).plots;
        assert!(!circle.contains(&PlotKind::Disturbance), "{circle:?}");
        assert!(circle.contains(&PlotKind::Slip), "{circle:?}");
        // An open loop turning in place tracks no reference: no error plot.
        let turn = UiState::new(&load("lesson_turn_in_place")).plots;
        assert!(!turn.contains(&PlotKind::TrackingError), "{turn:?}");
        assert!(turn.contains(&PlotKind::Velocity) && turn.contains(&PlotKind::Icr));
        // The GESO keeps its estimate plot.
        let geso = UiState::new(&load("seed000_s1")).plots;
        assert!(geso.contains(&PlotKind::Disturbance), "{geso:?}");
    }

    /// A user's law that holds still: enough for the panel to name it.
    struct Still;

    impl crate::control::UserLaw for Still {
        fn name(&self) -> String {
            "Still".to_string()
        }
        fn build(
            &self,
            s: &Scenario,
            initial: &crate::control::Measurement,
        ) -> Box<dyn crate::control::Controller> {
            crate::control::build(
                &s.with_overrides(&["controller.kind=open_loop".into()])
                    .unwrap(),
                initial,
            )
        }
        fn knobs(&self) -> Vec<crate::control::Knob> {
            Vec::new()
        }
        fn set_knob(&self, _: &str, _: f64) -> Result<(), String> {
            Ok(())
        }
    }

    #[test]
    fn the_lesson_panel_names_the_controller_that_drives() {
        let mut session = crate::sim::Session::new(load("lesson_observer"));
        assert_eq!(
            controls::driver_line(&session),
            "Driving: the GESO (controller.kind = geso)"
        );
        session.edit("controller.kind=computed_torque".into());
        assert_eq!(session.scenario.controller.kind.name(), "computed_torque");
        assert_eq!(
            controls::driver_line(&session),
            "Driving: computed torque (controller.kind = computed_torque), in place of the \
             GESO that this lesson is about"
        );
        let user = crate::sim::Session::with_user_law(
            load("lesson_observer"),
            Some(std::sync::Arc::new(Still)),
        );
        assert_eq!(
            controls::driver_line(&user),
            "Driving: your controller Still, in place of the GESO that this lesson is about"
        );
    }

    #[test]
    fn compare_offers_a_variant_that_differs_from_the_base() {
        assert_eq!(
            default_compare(&load("seed000_s1")),
            "controller.kind=computed_torque"
        );
        assert_eq!(
            default_compare(&load("circle_test")),
            "controller.kind=geso"
        );
        // A fixed target takes no tracking torque law: a change of ground instead.
        assert_eq!(
            default_compare(&load("lesson_turn_in_place")),
            "terrain.mu=0.15"
        );
        // The skid steer's GESO against the same model without the observer.
        assert_eq!(
            default_compare(&load("ssmr_track")),
            "controller.kind=computed_torque"
        );
        for (name, _) in scenario::BUILTIN {
            let base = load(name);
            let variant = default_compare(&base);
            assert!(
                base.with_overrides(std::slice::from_ref(&variant)).is_ok(),
                "{name}: {variant} is refused"
            );
        }
    }

    #[test]
    fn the_mu_legend_shows_only_where_the_plant_reads_a_mu_map() {
        let view = |name: &str| crate::sim::Sim::new(&load(name)).view(None);
        assert!(view("ellipse_ice").mu_map);
        assert!(!view("seed000_s1").mu_map);
        assert!(!view("seed001_gamma40").mu_map);
    }
}
