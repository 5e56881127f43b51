//! One frame: the scene mesh, then the egui overlay, into any target view. The window and the
//! offscreen renderer both draw through [`Renderer::render`].

use super::gpu::ScenePipeline;
use super::mesh::Mesh;

/// egui's output for one frame, ready to paint.
pub struct OverlayPaint {
    /// Tessellated shapes.
    pub primitives: Vec<egui::ClippedPrimitive>,
    /// Texture changes to apply before painting (taken from egui's output).
    pub textures: egui::TexturesDelta,
    /// Physical pixels per egui point.
    pub pixels_per_point: f32,
}

/// The scene pipeline and egui's renderer for one target format.
pub struct Renderer {
    scene: ScenePipeline,
    egui: egui_wgpu::Renderer,
}

/// The clear colour behind everything (the scene covers it where it draws).
const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.957,
    g: 0.961,
    b: 0.969,
    a: 1.0,
};

impl Renderer {
    /// Renderers for targets of `format`; `PREDICTABLE` egui options keep frames reproducible.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        Self {
            scene: ScenePipeline::new(device, format),
            egui: egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::PREDICTABLE),
        }
    }

    /// Draws `mesh` and then `overlay` into `target` of `size` pixels, and submits.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        size: [u32; 2],
        mesh: &Mesh,
        overlay: OverlayPaint,
    ) {
        let OverlayPaint {
            primitives,
            textures,
            pixels_per_point,
        } = overlay;
        self.set_textures(device, queue, &textures);
        self.scene.upload(device, queue, mesh, size);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point,
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        let mut commands =
            self.egui
                .update_buffers(device, queue, &mut encoder, &primitives, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("frame"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(CLEAR),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            self.scene.draw(&mut pass);
            self.egui.render(&mut pass, &primitives, &screen);
        }
        commands.push(encoder.finish());
        queue.submit(commands);
        self.free_textures(&textures);
    }

    /// Applies the texture changes of a frame that is not drawn (a surface that was lost, a
    /// window of no size): egui sends each change once, and a later change to a texture that
    /// was never made fails.
    pub fn keep_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        overlay: &OverlayPaint,
    ) {
        self.set_textures(device, queue, &overlay.textures);
        self.free_textures(&overlay.textures);
    }

    fn set_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        textures: &egui::TexturesDelta,
    ) {
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui.update_texture(device, queue, *id, delta);
            }
        }
    }

    fn free_textures(&mut self, textures: &egui::TexturesDelta) {
        for id in &textures.free {
            self.egui.free_texture(id);
        }
    }
}
