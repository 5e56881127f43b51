//! Offscreen frames of a session: the same overlay and scene the window shows, rendered into a
//! texture and read back. `skidpad shot` and the image tests use it; so can anyone's own tests:
//!
//! ```no_run
//! use skidpad::app::Shooter;
//! use skidpad::sim::Session;
//!
//! let scenario = skidpad::scenario::load("seed000_s1", &[]).unwrap();
//! let mut session = Session::new(scenario);
//! session.run_until(5.0);
//! let mut shooter = Shooter::new().unwrap(); // honours WGPU_BACKEND and WGPU_ADAPTER_NAME
//! let image = shooter.render(&mut session, [1280, 720], true).unwrap();
//! image.save("seed000_s1_5s.png").unwrap();
//! ```

use super::Composer;
use crate::render::{Gpu, GpuError, OFFSCREEN_FORMAT, OffscreenTarget, OverlayPaint, Renderer};
use crate::sim::Session;

/// Passes run before the one that is read back, so that panels and plots settle their layout.
const WARM_UP_PASSES: usize = 3;

/// Renders sessions offscreen on one GPU device.
pub struct Shooter {
    gpu: Gpu,
    renderer: Renderer,
}

impl Shooter {
    /// Opens a device on the adapter `WGPU_BACKEND` / `WGPU_ADAPTER_NAME` choose (any by default).
    pub fn new() -> Result<Self, GpuError> {
        Self::with_instance(Gpu::instance())
    }

    /// Opens a device on one backend, such as `wgpu::Backends::GL`.
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        Self::with_instance(wgpu::Instance::new(desc))
    }

    fn with_instance(instance: wgpu::Instance) -> Result<Self, GpuError> {
        let gpu = Gpu::new(instance, None)?;
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT);
        Ok(Self { gpu, renderer })
    }

    /// "name (backend)" of the adapter in use.
    pub fn adapter_name(&self) -> String {
        self.gpu.adapter_name()
    }

    /// Any egui content alone, such as a chart, rendered offscreen at `size` pixels.
    pub fn render_ui(
        &mut self,
        size: [u32; 2],
        mut content: impl FnMut(&mut egui::Ui),
    ) -> Result<image::RgbaImage, String> {
        let target = OffscreenTarget::new(&self.gpu, size);
        let ctx = egui::Context::default();
        ctx.set_theme(egui::Theme::Light);
        ctx.all_styles_mut(|style| style.animation_time = 0.0);
        let mesh = crate::render::Mesh::new();
        for pass in 0..=WARM_UP_PASSES {
            let input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(size[0] as f32, size[1] as f32),
                )),
                time: Some(0.0),
                ..Default::default()
            };
            let output = ctx.run_ui(input, |ui| {
                egui::CentralPanel::default().show(ui, |ui| content(ui));
            });
            let frame = OverlayPaint {
                primitives: ctx.tessellate(output.shapes, output.pixels_per_point),
                textures: output.textures_delta,
                pixels_per_point: output.pixels_per_point,
            };
            if pass < WARM_UP_PASSES {
                target.draw(&self.gpu, &mut self.renderer, &mesh, frame);
            } else {
                return target.render(&self.gpu, &mut self.renderer, &mesh, frame);
            }
        }
        unreachable!("the last pass returns")
    }

    /// The frame the window would show for `session` at `size` pixels: the scene with the
    /// overlay and its plots, or the scene alone when `ui` is false.
    pub fn render(
        &mut self,
        session: &mut Session,
        size: [u32; 2],
        ui: bool,
    ) -> Result<image::RgbaImage, String> {
        let target = OffscreenTarget::new(&self.gpu, size);
        let mut builder = Composer::new(&session.scenario);
        builder.ui.panels = ui;
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size[0] as f32, size[1] as f32),
            )),
            time: Some(0.0),
            ..Default::default()
        };
        for pass in 0..=WARM_UP_PASSES {
            let frame = if ui {
                builder.build(input(), session)
            } else {
                builder.build_scene_only(input(), session)
            };
            if pass < WARM_UP_PASSES {
                target.draw(&self.gpu, &mut self.renderer, &builder.mesh, frame.egui);
            } else {
                return target.render(&self.gpu, &mut self.renderer, &builder.mesh, frame.egui);
            }
        }
        unreachable!("the last pass returns")
    }
}
