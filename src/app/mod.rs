//! The application: a [`Session`] (simulation, history, playback, camera) and the frame that
//! the window and the offscreen renderer draw from it.

mod frame;
mod shot;
mod window;

pub use frame::{Frame, FrameBuilder};
pub use shot::Shooter;
pub use window::{WindowError, open};
