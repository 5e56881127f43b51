//! One frame of the application, independent of where it is shown: run the egui overlay over
//! the session, then paint the scene into the area the overlay left for it.

use crate::render::scene::{self, RobotLayer};
use crate::render::{Mesh, OverlayPaint, Viewport, palette};
use crate::scenario;
use crate::ui::{self, UiState};

use crate::scenario::Scenario;
use crate::sim::{Session, SessionRecord};

/// A frame ready to render, and what egui asks of the platform.
pub struct Composition {
    /// egui's shapes and texture changes.
    pub egui: OverlayPaint,
    /// Cursor, clipboard and similar requests for the window.
    pub platform: egui::PlatformOutput,
    /// The scene's area in physical pixels.
    pub viewport: Viewport,
}

/// Keeps the egui context, the overlay's state and the scene mesh between frames.
pub struct Composer {
    /// egui's context.
    pub ctx: egui::Context,
    /// The overlay's state.
    pub ui: UiState,
    /// The scene triangles of the last frame.
    pub mesh: Mesh,
}

/// A file the user opened: a scenario, or a saved session replayed to its end.
enum Opened {
    Scenario(Box<Scenario>),
    Session(Box<Session>),
}

/// Reads an opened file: a session file (it has `until` or `[[edits]]`) is replayed bit for bit,
/// anything else is a scenario. The error names the file and the key.
fn open_file(name: &str, text: &str) -> Result<Opened, String> {
    let is_session = text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("until") || t.contains_key("edits"));
    if is_session {
        let record = SessionRecord::from_toml(name, text).map_err(|e| e.to_string())?;
        let session = Session::replay_record(&record).map_err(|e| format!("{name}: {e}"))?;
        Ok(Opened::Session(Box::new(session)))
    } else {
        scenario::from_file_text(name, text)
            .map(|s| Opened::Scenario(Box::new(s)))
            .map_err(|e| e.to_string())
    }
}

impl Composer {
    /// The view of a scenario just opened: its plots and layers, its camera, and where Share
    /// points (`origin`: the built-in and its edits, `None` for a file).
    fn opened(&mut self, session: &Session, origin: Option<(String, Vec<String>)>) {
        let s = &session.scenario;
        self.ui.save_path = format!("{}_edited.toml", s.name);
        let fresh = UiState::new(s);
        self.ui.plots = fresh.plots;
        self.ui.layers = fresh.layers;
        self.ui.open_request = true;
        self.ui.message = None;
        self.ui.share_link = None;
        self.ui.origin = origin;
    }

    /// A light, projector-friendly theme with animations off, so that frames are reproducible.
    pub fn new(scenario: &scenario::Scenario) -> Self {
        let ctx = egui::Context::default();
        ctx.set_theme(egui::Theme::Light);
        ctx.all_styles_mut(|style| {
            style.animation_time = 0.0;
        });
        Self {
            ctx,
            ui: UiState::new(scenario),
            mesh: Mesh::new(),
        }
    }

    /// Runs the overlay for `input`, then builds the scene mesh for the session's state.
    pub fn build(&mut self, input: egui::RawInput, session: &mut Session) -> Composition {
        self.ctx.set_zoom_factor(self.ui.ui_scale);
        let mut viewport = None;
        let ui_state = &mut self.ui;
        let output = self.ctx.run_ui(input, |ui| {
            viewport = Some(ui::draw(ui, ui_state, session));
        });
        let viewport = viewport.unwrap_or(Viewport {
            x: 0.0,
            y: 0.0,
            width: 1.0,
            height: 1.0,
        });
        self.handle_requests(session, &viewport);
        if self.ui.view_only && viewport.width > 1.0 {
            self.ui.camera.keep_in_view(session, &viewport);
        }
        self.ui.camera.follow(session);
        self.paint_scene(session, &viewport);
        let pixels_per_point = output.pixels_per_point;
        let primitives = self.ctx.tessellate(output.shapes, pixels_per_point);
        Composition {
            egui: OverlayPaint {
                primitives,
                textures: output.textures_delta,
                pixels_per_point,
            },
            platform: output.platform_output,
            viewport,
        }
    }

    /// A scene-only frame for `input`: the scene fills it, fitted to the scenario, with its scale
    /// bar and legends and no panels (for scene-only shots).
    pub fn build_scene_only(
        &mut self,
        input: egui::RawInput,
        session: &mut Session,
    ) -> Composition {
        let full = input.screen_rect.map_or(
            Viewport {
                x: 0.0,
                y: 0.0,
                width: 1.0,
                height: 1.0,
            },
            |r| Viewport {
                x: 0.0,
                y: 0.0,
                width: f64::from(r.width()),
                height: f64::from(r.height()),
            },
        );
        // Place the camera first, so that the legends' scale bar measures the camera that paints.
        self.ui.camera.open(session, &full);
        let ui_state = &self.ui;
        let view = session.view();
        let mut viewport = full;
        let output = self.ctx.run_ui(input, |ui| {
            viewport = ui::draw_scene_only(ui, ui_state, &view);
        });
        self.paint_scene(session, &viewport);
        let pixels_per_point = output.pixels_per_point;
        Composition {
            egui: OverlayPaint {
                primitives: self.ctx.tessellate(output.shapes, pixels_per_point),
                textures: output.textures_delta,
                pixels_per_point,
            },
            platform: output.platform_output,
            viewport,
        }
    }

    fn paint_scene(&mut self, session: &Session, viewport: &Viewport) {
        self.mesh.clear();
        let view = session.view();
        let mut robots = vec![RobotLayer {
            view: &view,
            trail: session.trail(),
            color: palette::ORANGE,
            ghost: false,
        }];
        let variant_view = session.variant().map(|v| v.view());
        if let (Some(v), Some(view)) = (session.variant(), variant_view.as_ref()) {
            robots.push(RobotLayer {
                view,
                trail: v.trail(),
                color: palette::VARIANT,
                ghost: true,
            });
        }
        scene::paint(
            &mut self.mesh,
            &robots,
            &self.ui.camera.camera,
            viewport,
            self.ui.layers,
        );
    }

    fn handle_requests(&mut self, session: &mut Session, viewport: &Viewport) {
        if let Some(name) = self.ui.load_request.take() {
            match scenario::load(&name, &[]) {
                Ok(s) => {
                    session.load(s);
                    self.opened(session, Some((name, Vec::new())));
                }
                Err(e) => self.ui.message = Some(e.to_string()),
            }
        }
        if let Some((name, text)) = self.ui.host.take_opened() {
            match open_file(&name, &text) {
                Ok(Opened::Scenario(s)) => {
                    session.load(*s);
                    self.opened(session, None);
                }
                Ok(Opened::Session(replayed)) => {
                    *session = *replayed;
                    self.opened(session, None);
                    self.ui.message = Some(format!(
                        "replayed the session {name} to t = {:.3} s",
                        session.time()
                    ));
                }
                Err(e) => self.ui.message = Some(e),
            }
        }
        if self.ui.open_request && viewport.width > 1.0 {
            self.ui.open_request = false;
            self.ui.camera.open(session, viewport);
        }
        if self.ui.fit_request && viewport.width > 1.0 {
            self.ui.fit_request = false;
            self.ui.camera.fit(session, viewport);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_opened_file_is_a_scenario_or_a_session_replayed_to_its_end() {
        let mut session = Session::new(scenario::load("seed000_s1", &[]).unwrap());
        session.run_until(0.2);
        session.edit("controller.omega_o=50".into());
        session.run_until(0.4);
        let record = session.record().to_toml().unwrap();
        match open_file("mine.session.toml", &record) {
            Ok(Opened::Session(replayed)) => {
                assert_eq!(replayed.time(), session.time());
                assert_eq!(
                    replayed.history().rows().last(),
                    session.history().rows().last()
                );
            }
            _ => panic!("the session did not open as a session"),
        }
        let text = session
            .scenario_toml()
            .unwrap()
            .replace("name = \"seed000_s1\"\n", "");
        match open_file("folder/mine.toml", &text) {
            Ok(Opened::Scenario(s)) => assert_eq!(s.name, "mine"),
            _ => panic!("the scenario did not open"),
        }
        let refused = open_file("bad.toml", "controller.kind = \"nope\"");
        assert!(
            matches!(&refused, Err(e) if e.contains("bad.toml") && e.contains("controller.kind")),
            "{:?}",
            refused.err()
        );
    }
}
