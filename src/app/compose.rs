//! One frame of the application, independent of where it is shown: run the egui overlay over
//! the session, then paint the scene into the area the overlay left for it.

use crate::render::scene::{self, RobotLayer};
use crate::render::{Mesh, OverlayPaint, Viewport, palette};
use crate::scenario;
use crate::ui::{self, UiState};

use crate::sim::Session;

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

impl Composer {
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
                    self.ui.save_path = format!("{}_edited.toml", s.name);
                    // The new scenario's view: its plots and layers.
                    let fresh = UiState::new(&s);
                    self.ui.plots = fresh.plots;
                    self.ui.layers = fresh.layers;
                    session.load(s);
                    self.ui.open_request = true;
                    self.ui.message = None;
                }
                Err(e) => self.ui.message = Some(e.to_string()),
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
