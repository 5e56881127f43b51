//! The application: composing a frame (the egui overlay of [`crate::ui`] over a
//! [`crate::sim::Session`], and the scene mesh), the offscreen [`Shooter`] and the winit window.
//! This is the only room that knows winit and the only one that imports `ui`.

mod compose;
pub mod golden;
pub mod rescue;
mod shot;
#[cfg(not(target_arch = "wasm32"))]
mod watch;
mod window;

pub use compose::{Composer, Composition};
pub use shot::Shooter;
#[cfg(not(target_arch = "wasm32"))]
pub use watch::Watch;
#[cfg(target_arch = "wasm32")]
pub use window::open_in_page;
pub use window::{Closed, Opening, WATCH, WindowError, open, open_with};
