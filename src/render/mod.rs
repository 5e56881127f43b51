//! Drawing: the 2D camera, the anti-aliased scene mesh, the wgpu pipelines and the offscreen
//! target. Both the window and `skidpad shot` draw through [`Renderer`].

pub mod camera;
mod gpu;
mod mesh;
mod offscreen;
pub mod palette;
mod renderer;
pub mod scene;
pub mod ticks;

pub use camera::{Camera, Viewport};
pub use gpu::{DeviceLost, Gpu, GpuError, ScenePipeline};
pub use mesh::{Mesh, Vertex};
pub use offscreen::{FORMAT as OFFSCREEN_FORMAT, OffscreenTarget};
pub use renderer::{OverlayPaint, Renderer};
