//! Drawing: the 2D camera, the anti-aliased scene mesh, the wgpu pipelines and the offscreen
//! target. Both the window and `skidpad shot` draw through [`FrameRenderer`].

pub mod camera;
mod frame;
mod gpu;
mod mesh;
mod offscreen;
pub mod palette;
pub mod scene;

pub use camera::{Camera, Viewport};
pub use frame::{EguiFrame, FrameRenderer};
pub use gpu::{DeviceLost, Gpu, GpuError, ScenePipeline};
pub use mesh::{Mesh, Vertex};
pub use offscreen::{FORMAT as OFFSCREEN_FORMAT, OffscreenTarget};
