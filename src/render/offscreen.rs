//! Rendering into a texture and reading it back as an RGBA image, for `skidpad shot`, F12
//! screenshots and image tests.

use super::gpu::Gpu;
use super::mesh::Mesh;
use super::renderer::{OverlayPaint, Renderer};

/// The texture format of offscreen frames: the same non-sRGB convention as the window.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An offscreen colour target.
pub struct OffscreenTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 2],
}

impl OffscreenTarget {
    /// A `size` pixel target on `gpu`.
    pub fn new(gpu: &Gpu, size: [u32; 2]) -> Self {
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Self {
            texture,
            view,
            size,
        }
    }

    /// Size in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Renders a frame into the target without reading it back (warm-up passes).
    pub fn draw(&self, gpu: &Gpu, renderer: &mut Renderer, mesh: &Mesh, overlay: OverlayPaint) {
        renderer.render(
            &gpu.device,
            &gpu.queue,
            &self.view,
            self.size,
            mesh,
            overlay,
        );
    }

    /// Renders a frame and reads it back.
    pub fn render(
        &self,
        gpu: &Gpu,
        renderer: &mut Renderer,
        mesh: &Mesh,
        overlay: OverlayPaint,
    ) -> Result<image::RgbaImage, String> {
        self.draw(gpu, renderer, mesh, overlay);
        Self::read_texture(gpu, &self.texture, FORMAT)
    }

    /// Copies a rendered RGBA8 or BGRA8 texture into an RGBA image.
    pub fn read_texture(
        gpu: &Gpu,
        texture: &wgpu::Texture,
        format: wgpu::TextureFormat,
    ) -> Result<image::RgbaImage, String> {
        let (width, height) = (texture.width(), texture.height());
        // Rows of a texture-to-buffer copy are padded to 256 bytes.
        let padded_row = (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        gpu.queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            // The receiver waits below; a send can only fail if it is gone.
            let _ = sender.send(result);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("the GPU did not finish the frame: {e}"))?;
        receiver
            .recv()
            .map_err(|e| format!("readback was dropped: {e}"))?
            .map_err(|e| format!("cannot read the frame back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| format!("cannot map the readback buffer: {e}"))?;
        let row = (width * 4) as usize;
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut pixels = Vec::with_capacity(row * height as usize);
        for chunk in data.chunks(padded_row as usize) {
            for px in chunk[..row].chunks_exact(4) {
                if bgra {
                    pixels.extend_from_slice(&[px[2], px[1], px[0], px[3]]);
                } else {
                    pixels.extend_from_slice(px);
                }
            }
        }
        drop(data);
        buffer.unmap();
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| "the readback has the wrong size".to_string())
    }
}
